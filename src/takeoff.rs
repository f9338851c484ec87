//! Take-off estimates (thesis eqs. 3.8, 3.9, 3.20, 3.22; docs/jump.md), spring sizing, and
//! static stability.
//!
//! Energy balance from the crouch to the extended posture, the spring unstretched at
//! the extended hip angle:
//!
//! ½k(Δθ_hip)² = ½ θ̇² Σ (m_i |J_i|² + I_i J_ω,i²) + Σ m_i g (z_i,ext − z_i,crouch)
//!
//! where θ̇ is the hip rate at the extended posture, J_i = d(com_i)/dθ_hip and
//! J_ω,i = d(angle_i)/dθ_hip there. As the thesis does it (eq. 3.20) only the body
//! counts (massless segments). The massed estimate counts every part of the
//! [`Parts`] through its own Jacobian. The gear model's Jacobians come from its
//! ratios. The linkage's come from its instantaneous ratios (and, for the parts, from
//! central differences along its path).
//!
//! Then V⁻ = |J_Cg| |θ̇|, its direction from +x (eq. 3.22; above 90° it points
//! backward), V⁺ = m_B/(m_B + m_L)·V⁻ (eq. 3.8; for the massed estimate, the total
//! momentum over the total mass), and ω⁺ from the angular momentum about the whole
//! robot's Cg (eq. 3.9): I_B ω_B⁻ + m_B (r_B − r_G) × V⁻ = I_G ω⁺. Angular velocities are
//! CCW positive in the leg frame (x forward, z up).
//!
//! Entry points: [`estimate`], [`stability`].

use crate::design::Design;
use crate::kinematics::{FourBarPins, LegLinkage, WorldPose};
use crate::kinematics::{Posture, jacobians, pose, spring_for_speed};
use crate::parts::Parts;
use nalgebra::Vector2;

pub use crate::kinematics::G_MPS2;

/// Which kinematics an estimate follows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kinematics<'a> {
    /// The ideal gear model.
    Gear,
    /// The synthesised linkage.
    Linkage(&'a LegLinkage),
}

/// One take-off estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Takeoff {
    /// Spring used, N·m/rad.
    pub spring_nm_per_rad: f64,
    /// Body velocity at the extended posture, m/s (leg frame).
    pub v_minus_mps: Vector2<f64>,
    /// |V⁻|, m/s.
    pub speed_minus_mps: f64,
    /// Direction of V⁻ from +x, degrees.
    pub angle_deg: f64,
    /// Take-off speed after the momentum transfer, m/s.
    pub v_plus_mps: f64,
    /// Body pitch rate before the transition, rad/s (CCW +).
    pub omega_body_minus_radps: f64,
    /// Angular velocity after the transition, rad/s (CCW +).
    pub omega_plus_radps: f64,
    /// Hip rate at the extended posture, rad/s.
    pub hip_rate_radps: f64,
    /// The spring that gives the target take-off speed V⁺, N·m/rad.
    pub spring_for_target_nm_per_rad: Option<f64>,
}

/// A kinematics' state at a hip angle: its pose, its posture and its instantaneous
/// ratios, from one solve of the linkage.
fn state_at(k: Kinematics, design: &Design, hip_rad: f64) -> Option<(WorldPose, Posture, [f64; 3])> {
    match k {
        Kinematics::Gear => {
            let posture = design.gear.posture_at(hip_rad);
            let leg = pose(&design.segments, &posture);
            let o = leg.tmt;
            let w = WorldPose { leg, pins: [FourBarPins { o_in: o, o_out: o, a: o, b: o }; 3] };
            Some((w, posture, design.gear.ratios()))
        }
        Kinematics::Linkage(l) => l.solve(hip_rad).map(|st| (l.pose_world(&st), st.posture, st.rates)),
    }
}

/// A pose along the kinematics at a hip angle.
fn world_at(k: Kinematics, design: &Design, hip_rad: f64) -> Option<WorldPose> {
    state_at(k, design, hip_rad).map(|(w, _, _)| w)
}

/// The gear model's pose at a hip angle (the four-bar pins, which it has none of, at the Tmt joint).
pub fn gear_pose(design: &Design, hip_rad: f64) -> WorldPose {
    world_at(Kinematics::Gear, design, hip_rad).expect("the gear model is defined everywhere")
}

fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// The take-off estimate for a kinematics; `massed`: every part in the energy balance.
/// `None` where the kinematics fails at the postures or no spring can be had.
pub fn estimate(design: &Design, k: Kinematics, layout: &Parts, massed: bool) -> Option<Takeoff> {
    estimate_at(design, k, layout, massed, design.gear.extended.hip_rad)
}

/// The same energy balance from the crouch to any hip angle of the stroke: the state
/// of the extension when the hip reaches `hip_rad` (the take-off figures are those at
/// the extended posture).
pub fn estimate_at(
    design: &Design,
    k: Kinematics,
    layout: &Parts,
    massed: bool,
    hip_rad: f64,
) -> Option<Takeoff> {
    let g = &design.gear;
    let (hc, rest) = (g.crouch.hip_rad, g.extended.hip_rad);
    let he = hip_rad;
    // Spring energy released from the crouch to here: ½k[(θc − θrest)² − (θ − θrest)²].
    let stroke_sq = (hc - rest).powi(2) - (he - rest).powi(2);
    let mb = design.masses.body_kg;
    let ib = design.masses.body_inertia_kgm2;
    let (w_ext, p_ext, rates_ext) = state_at(k, design, he)?;
    let j = jacobians(&design.segments, &p_ext, rates_ext);
    let w_cr = world_at(k, design, hc)?;

    // Per part: (mass, inertia, J_com, J_angle, Δz), the body first; and each moving
    // leg part's Cg at the extended posture (the angular momentum below reads it).
    let mut terms: Vec<(f64, f64, Vector2<f64>, f64, f64)> =
        vec![(mb, ib, j.cg_m_per_rad, j.body_per_hip, w_ext.leg.cg.y - w_cr.leg.cg.y)];
    let mut part_com_ext = Vec::new();
    if massed {
        let h = 1e-6;
        let (wp, wm) = (world_at(k, design, he + h)?, world_at(k, design, he - h)?);
        for p in layout.moving_leg_parts() {
            let (a, b) = (layout.place(p, &wp), layout.place(p, &wm));
            let jc = (a.com - b.com) / (2.0 * h);
            let ja = crate::numeric::wrap_pi(a.angle_rad - b.angle_rad) / (2.0 * h);
            let com_ext = layout.com_of(p, &w_ext);
            let dz = com_ext.y - layout.com_of(p, &w_cr).y;
            terms.push((p.mass_kg, p.inertia_kgm2, jc, ja, dz));
            part_com_ext.push(com_ext);
        }
    }
    let inertia: f64 = terms.iter().map(|(m, i, jc, ja, _)| m * jc.norm_squared() + i * ja * ja).sum();
    let pe: f64 = terms.iter().map(|(m, _, _, _, dz)| m * G_MPS2 * dz).sum();

    // Hip rate for a spring; θ̇ < 0 while the hip angle falls toward the extended posture.
    let sign = if rest < hc { -1.0 } else { 1.0 };
    let rate_for = |kk: f64| {
        let e = kk * stroke_sq - 2.0 * pe;
        (e > 0.0).then(|| sign * (e / inertia).sqrt())
    };
    let m_total = mb + design.masses.leg_kg;
    // Linear momentum and V⁺ for a hip rate.
    let v_plus_for = |rate: f64| -> f64 {
        if massed {
            let p: Vector2<f64> = terms.iter().map(|(m, _, jc, _, _)| *m * *jc * rate).sum();
            p.norm() / m_total
        } else {
            mb / m_total * j.cg_m_per_rad.norm() * rate.abs()
        }
    };
    let target = design.actuator.target_takeoff_speed_mps;
    // V⁺ ∝ |θ̇|: the rate that gives the target, then the spring for that rate.
    let spring_for_target = target.map(|vt| spring_for_speed(vt, v_plus_for(1.0), inertia, pe, stroke_sq));
    let kk = design.actuator.spring_nm_per_rad.or(spring_for_target)?;
    let rate = rate_for(kk)?;
    let v = j.cg_m_per_rad * rate;
    let omega_body = j.body_per_hip * rate;

    // Angular momentum about the whole robot's Cg at the extended posture (eq. 3.9).
    let rg = layout.total_com(&w_ext);
    let mut i_g = 0.0;
    for p in &layout.parts {
        let pl = layout.place(p, &w_ext);
        i_g += p.inertia_kgm2 + p.mass_kg * (pl.com - rg).norm_squared();
    }
    let mut l_before = ib * omega_body + mb * cross(w_ext.leg.cg - rg, v);
    for ((m, i, jc, ja, _), com) in terms[1..].iter().zip(&part_com_ext) {
        l_before += i * (ja * rate) + m * cross(com - rg, jc * rate);
    }
    Some(Takeoff {
        spring_nm_per_rad: kk,
        v_minus_mps: v,
        speed_minus_mps: v.norm(),
        angle_deg: v.y.atan2(v.x).to_degrees(),
        v_plus_mps: v_plus_for(rate),
        omega_body_minus_radps: omega_body,
        omega_plus_radps: l_before / i_g,
        hip_rate_radps: rate,
        spring_for_target_nm_per_rad: spring_for_target,
    })
}

/// Static stability of one posture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stability {
    /// Body Cg x at the posture as designed, m.
    pub cg_x_m: f64,
    /// Body Cg x where the linkage puts it at that hip angle, m.
    pub linkage_cg_x_m: f64,
    /// Whole robot's Cg x (body and every leg part, linkage), m.
    pub total_cg_x_m: f64,
    /// Whether the verdict counts the leg mass (the design gives `[mass.parts]`).
    pub counts_leg_mass: bool,
    /// Distance of the judged Cg inside the contact span [−heel, toe], m (negative outside).
    pub margin_m: f64,
    /// Whether it stands.
    pub stable: bool,
    /// The verdict.
    pub verdict: Verdict,
}

/// What a posture does when held still.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The Cg is inside the contact span with room to spare.
    Stable,
    /// Inside, but within [`MARGINAL_M`] of an edge (the tilt & jump crouch sits here on purpose).
    Marginal,
    /// The Cg is ahead of the toe tip: it tips forward.
    TipsForward,
    /// The Cg is behind the heel contact: it tips backward.
    TipsBackward,
}

/// Margin under which a stable posture is called marginal, m.
pub const MARGINAL_M: f64 = 2e-3;

/// Stability at a posture: the body Cg as designed is judged, or the whole robot's Cg
/// on the linkage when the design gives the leg's mass layout.
pub fn stability(
    design: &Design,
    linkage: &LegLinkage,
    layout: &Parts,
    posture: &Posture,
) -> Option<Stability> {
    let w = world_at(Kinematics::Linkage(linkage), design, posture.hip_rad)?;
    let cg_x = pose(&design.segments, posture).cg.x;
    let total = layout.total_com(&w).x;
    let counts = design.masses.parts_kg.iter().any(Option::is_some);
    let x = if counts { total } else { cg_x };
    let (back, front) = (-design.segments.heel_m, design.segments.toe_m);
    let margin = (x - back).min(front - x);
    let verdict = if margin > 0.0 {
        if margin < MARGINAL_M { Verdict::Marginal } else { Verdict::Stable }
    } else if x > front {
        Verdict::TipsForward
    } else {
        Verdict::TipsBackward
    };
    Some(Stability {
        cg_x_m: cg_x,
        linkage_cg_x_m: w.leg.cg.x,
        total_cg_x_m: total,
        counts_leg_mass: counts,
        margin_m: margin,
        stable: margin > 0.0,
        verdict,
    })
}
