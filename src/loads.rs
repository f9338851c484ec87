//! The loads on the leg's pins (docs/loads.md): Newton–Euler for every rigid body of
//! the linkage at every instant of a given motion.
//!
//! **Model.** The leg is eight planar rigid bodies (the body, thigh, shin, foot, toe and
//! the three couplers), each the sum of its parts ([`Parts`]: mass at its bar's midpoint,
//! inertia about it; the body's mass at its Cg). Ten pins join them: the four joints
//! (hip, knee, ankle, Tmt) and each four-bar's horn pins A and B ([`PINS`]). The motion is
//! the jump's q = (θ_hip, x, z, β) with q̇ and q̈ ([`crate::jump`]); a part's centre of
//! mass is p = X + R(β) r(θ) and its angle β + α(θ), so
//!
//! p̈ = Ẍ + R(β) [θ̈ r′ + θ̇² r″ + 2 β̇ θ̇ J r′ + β̈ J r − β̇² r],  ω̇ = β̈ + θ̈ α′ + θ̇² α″
//!
//! (J a quarter turn; r′, r″, α′, α″ by central differences of the linkage's closed-form
//! pose). Each body gives three equations (forces, moment about the toe frame's origin):
//! 24 in all. The unknowns are the 20 pin force components, the ground's wrench on the toe
//! (force and moment: 3) and the torque between body and thigh at the hip (the spring, a
//! hold or the stop: 1): 24. The linkage is statically determinate, so the square system
//! has one solution wherever the linkage is not at a dead point; the ground wrench and the
//! hip torque it gives are those of the simulation (a test holds them to it).
//!
//! **Impacts.** At the velocity level the same system, with each part's momentum change
//! for its m·p̈ and no gravity, gives every pin's impulse and the stop's. A rigid stop's
//! force is an impulse; a stop of rotational stiffness k (`[actuator] stop_stiffness`)
//! turns it into a half sine: the hip's relative rate Δθ̇ is taken up against the
//! effective inertia I = Λ/Δθ̇ (Λ the stop's impulse on θ), so the stop torque peaks at
//! Δθ̇ √(k I), and every pin's force peaks at its impulse × that peak / Λ (the motion is
//! unchanged by the short impact, so every force in it is in proportion).
//!
//! Entry points: [`Kinematics`], [`Kinematics::solve`], [`Kinematics::solve_impulse`],
//! [`PINS`], [`pin_loads`].

use crate::design::Design;
use crate::jump::{Jump, Sample, StopImpact, perp, rot};
use crate::kinematics::LegLinkage;
use crate::kinematics::{Anchor, CHAIN, CHAIN_JOINTS, FOURBARS, FourBarName, Rigid, WorldPose};
use crate::parts::Parts;
use crate::takeoff::G_MPS2;
use nalgebra::Vector2;

/// The size of an instant's system: as many unknowns (each pin's force, the ground's
/// wrench and the hip torque) as equations (each body's force and moment balance).
const UNKNOWNS: usize = 3 * BODIES.len();

/// The rigid bodies, in the order of the equations.
pub const BODIES: [Rigid; 8] = [
    Rigid::Body,
    Rigid::Thigh,
    Rigid::Shin,
    Rigid::Foot,
    Rigid::Toe,
    Rigid::Coupler(FourBarName::Knee),
    Rigid::Coupler(FourBarName::Ankle),
    Rigid::Coupler(FourBarName::Tmt),
];

/// One pin: where it is and the two bodies it joins; its force is the one on `first`
/// from `second`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pin {
    /// Its anchor.
    pub anchor: Anchor,
    /// The body its force acts on.
    pub first: Rigid,
    /// The body that exerts it (and takes the opposite force).
    pub second: Rigid,
}

/// The ten pins: the joints from the hip down, then each four-bar's A and B.
pub const PINS: [Pin; 10] = {
    const fn joint(i: usize) -> Pin {
        let a = match CHAIN_JOINTS[i] {
            crate::kinematics::Joint::Hip => Anchor::Hip,
            crate::kinematics::Joint::Knee => Anchor::Knee,
            crate::kinematics::Joint::Ankle => Anchor::Ankle,
            crate::kinematics::Joint::Tmt => Anchor::Tmt,
        };
        Pin { anchor: a, first: CHAIN[i], second: CHAIN[i + 1] }
    }
    const fn a(i: usize) -> Pin {
        let s = &FOURBARS[i];
        Pin { anchor: Anchor::PinA(s.name), first: s.input_body, second: Rigid::Coupler(s.name) }
    }
    const fn b(i: usize) -> Pin {
        let s = &FOURBARS[i];
        Pin { anchor: Anchor::PinB(s.name), first: Rigid::Coupler(s.name), second: s.output_body }
    }
    [joint(0), joint(1), joint(2), joint(3), a(0), b(0), a(1), b(1), a(2), b(2)]
};

impl Pin {
    /// Its name, as the parts sheet names its hole (`knee`, `knee A`, …).
    pub fn name(&self) -> String {
        self.anchor.hole_name().unwrap_or_default()
    }
}

/// Step of the central differences in θ, rad.
const FD_RAD: f64 = 1e-4;

/// A massive part's place in the toe frame and its rates per hip angle.
#[derive(Debug, Clone, Copy)]
struct PartKin {
    body: usize,
    mass_kg: f64,
    inertia_kgm2: f64,
    r: Vector2<f64>,
    r1: Vector2<f64>,
    r2: Vector2<f64>,
    a1: f64,
    a2: f64,
}

/// The linkage's kinematics at one hip angle: every massive part, every pin, and the hip's
/// relative rotation per θ.
#[derive(Debug, Clone)]
pub struct Kinematics {
    parts: Vec<PartKin>,
    /// Pin positions in the toe frame, m (order of [`PINS`]).
    pins: [Vector2<f64>; 10],
    /// d(α_thigh − α_body)/dθ: the hip torque τ on the thigh does work τ·this per dθ.
    hip_rate: f64,
}

/// The forces of one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrenches {
    /// Each pin's force on its `first` body, world frame, N (an impulse: N·s).
    pub pins: [Vector2<f64>; 10],
    /// The ground's force on the toe, N.
    pub ground_n: Vector2<f64>,
    /// The ground's moment on the toe about the toe frame's origin, N·m.
    pub ground_moment_nm: f64,
    /// The hip torque on θ (generalised force: the spring, a hold or the stop), N·m.
    pub hip_nm: f64,
    /// Each pin's place, world frame, from the toe frame's origin, m (where the forces act).
    pub pin_at_m: [Vector2<f64>; 10],
}

#[inline]
fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

fn body_index(r: Rigid) -> usize {
    BODIES.iter().position(|b| *b == r).unwrap_or(0)
}

impl Kinematics {
    /// The kinematics of a linkage's massed layout at a hip angle; `None` where the
    /// linkage does not assemble within the difference step (`FD_RAD`, 1e-4 rad) of it.
    pub fn at(linkage: &LegLinkage, parts: &Parts, hip_rad: f64) -> Option<Kinematics> {
        let pose = |th: f64| -> Option<WorldPose> { linkage.pose_at(th) };
        let (wm, w0, wp) = (pose(hip_rad - FD_RAD)?, pose(hip_rad)?, pose(hip_rad + FD_RAD)?);
        let h = FD_RAD;
        let mut out = Vec::new();
        let angle = |p: &crate::parts::Part, w: &WorldPose| parts.place(p, w).angle_rad;
        for p in parts.parts.iter().filter(|p| p.mass_kg > 0.0) {
            let (rm, r0, rp) =
                (parts.com_of(p, &wm).coords, parts.com_of(p, &w0).coords, parts.com_of(p, &wp).coords);
            let (am, a0, ap) = (angle(p, &wm), angle(p, &w0), angle(p, &wp));
            let (dm, dp) = (crate::numeric::wrap_pi(a0 - am), crate::numeric::wrap_pi(ap - a0));
            out.push(PartKin {
                body: body_index(p.rigid),
                mass_kg: p.mass_kg,
                inertia_kgm2: p.inertia_kgm2,
                r: r0,
                r1: (rp - rm) / (2.0 * h),
                r2: (rp - 2.0 * r0 + rm) / (h * h),
                a1: (dm + dp) / (2.0 * h),
                a2: (dp - dm) / (h * h),
            });
        }
        let pins = std::array::from_fn(|i| PINS[i].anchor.at(&w0, parts.heel_m).coords);
        let thigh_body = |w: &WorldPose| {
            let d = w.leg.hip - w.leg.knee;
            d.y.atan2(d.x) - w.leg.dir.body_rad
        };
        let hip_rate = crate::numeric::wrap_pi(thigh_body(&wp) - thigh_body(&wm)) / (2.0 * h);
        Some(Kinematics { parts: out, pins, hip_rate })
    }

    /// The forces at an instant of a motion: q, q̇, q̈ as [`crate::jump::Sample`] gives
    /// them. `None` at a dead point of the linkage (the system is singular).
    pub fn solve(&self, q: &[f64; 4], qd: &[f64; 4], qdd: &[f64; 4]) -> Option<Wrenches> {
        let beta = q[3];
        let (thd, bd) = (qd[0], qd[3]);
        let (thdd, xdd, bdd) = (qdd[0], Vector2::new(qdd[1], qdd[2]), qdd[3]);
        let g = Vector2::new(0.0, -G_MPS2);
        // Each part's m(p̈ − g) and I ω̇ − (r × m g) about the toe origin, world frame.
        let load = |p: &PartKin| {
            let local = p.r1 * thdd + p.r2 * thd * thd + perp(p.r1) * (2.0 * bd * thd) + perp(p.r) * bdd
                - p.r * bd * bd;
            let acc = xdd + rot(beta, local);
            let f = p.mass_kg * (acc - g);
            let wdot = bdd + p.a1 * thdd + p.a2 * thd * thd;
            (f, cross(rot(beta, p.r), f) + p.inertia_kgm2 * wdot)
        };
        self.system(q, load)
    }

    /// The impulses of an impact at q from q̇⁻ to q̇⁺ (each part's momentum change; no
    /// gravity). `None` at a dead point.
    pub fn solve_impulse(&self, q: &[f64; 4], before: &[f64; 4], after: &[f64; 4]) -> Option<Wrenches> {
        let beta = q[3];
        let dv: [f64; 4] = std::array::from_fn(|i| after[i] - before[i]);
        let load = |p: &PartKin| {
            let dvel = Vector2::new(dv[1], dv[2]) + rot(beta, p.r1 * dv[0] + perp(p.r) * dv[3]);
            let f = p.mass_kg * dvel;
            (f, cross(rot(beta, p.r), f) + p.inertia_kgm2 * (dv[3] + p.a1 * dv[0]))
        };
        self.system(q, load)
    }

    /// Assembles and solves the 24 equations for the parts' loads (force, moment about
    /// the toe frame's origin, world frame).
    fn system(&self, q: &[f64; 4], load: impl Fn(&PartKin) -> (Vector2<f64>, f64)) -> Option<Wrenches> {
        let beta = q[3];
        // On the stack, solved by `numeric::lu_solve`: nalgebra's LU to the bit, without
        // a heap matrix per instant (thousands of instants a run).
        let mut k = [[0.0; UNKNOWNS]; UNKNOWNS];
        let mut rhs = [0.0; UNKNOWNS];
        for p in &self.parts {
            let (f, m) = load(p);
            rhs[3 * p.body] += f.x;
            rhs[3 * p.body + 1] += f.y;
            rhs[3 * p.body + 2] += m;
        }
        // Pin forces: +f on `first`, −f on `second`, at the pin.
        for (i, pin) in PINS.iter().enumerate() {
            let at = rot(beta, self.pins[i]);
            for (body, sign) in [(body_index(pin.first), 1.0), (body_index(pin.second), -1.0)] {
                k[3 * body][2 * i] += sign;
                k[3 * body + 1][2 * i + 1] += sign;
                // Moment of (fx, fz) at `at`: at.x fz − at.y fx.
                k[3 * body + 2][2 * i] += -sign * at.y;
                k[3 * body + 2][2 * i + 1] += sign * at.x;
            }
        }
        // The ground's wrench on the toe.
        let toe = body_index(Rigid::Toe);
        k[3 * toe][20] = 1.0;
        k[3 * toe + 1][21] = 1.0;
        k[3 * toe + 2][22] = 1.0;
        // The hip torque: τ on the thigh, −τ on the body; τ = Q_θ / hip_rate.
        if self.hip_rate.abs() < 1e-9 {
            return None;
        }
        let (thigh, body) = (body_index(Rigid::Thigh), body_index(Rigid::Body));
        k[3 * thigh + 2][23] = 1.0 / self.hip_rate;
        k[3 * body + 2][23] = -1.0 / self.hip_rate;
        let x = crate::numeric::lu_solve(k, rhs)?;
        if !x.iter().all(|v| v.is_finite()) {
            return None;
        }
        Some(Wrenches {
            pins: std::array::from_fn(|i| Vector2::new(x[2 * i], x[2 * i + 1])),
            ground_n: Vector2::new(x[20], x[21]),
            ground_moment_nm: x[22],
            hip_nm: x[23],
            pin_at_m: std::array::from_fn(|i| rot(beta, self.pins[i])),
        })
    }
}

/// A load case the pins are checked in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadCase {
    /// The crouch, held against the spring (by the stop or a latch), at rest.
    CrouchHold,
    /// Along the take-off simulation, from the start of the hold to lift-off.
    TakeOff,
    /// The hip reaching its extended stop (an impact, with the stop's stiffness).
    StopImpact,
    /// Along the landing simulation, from touch-down (`[landing]`).
    Landing,
    /// A landing's hip reaching its crouch stop (an impact, with the stop's stiffness).
    CrouchStop,
}

impl LoadCase {
    /// Its name in the outputs.
    pub fn name(self) -> &'static str {
        match self {
            LoadCase::CrouchHold => "crouch hold",
            LoadCase::TakeOff => "take-off",
            LoadCase::StopImpact => "stop impact",
            LoadCase::Landing => "landing",
            LoadCase::CrouchStop => "landing crouch stop",
        }
    }
}

/// One pin's worst force in one load case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CasePeak {
    /// The case.
    pub case: LoadCase,
    /// The instant, s from the release.
    pub t_s: f64,
    /// Every pin's force at that case's worst instant for this pin, N (world frame).
    pub force_n: Vector2<f64>,
}

/// The stop's impact as the pins see it.
#[derive(Debug, Clone, PartialEq)]
pub struct StopLoads {
    /// When, s from the release.
    pub t_s: f64,
    /// Whether it came in flight (after lift-off).
    pub in_flight: bool,
    /// Each pin's place at the impact, world frame, from the toe frame's origin, m.
    pub pin_at_m: [Vector2<f64>; 10],
    /// The stop's rotational stiffness used for the peaks, N·m/rad.
    pub stiffness_nm_per_rad: f64,
    /// The hip's rate taken up, rad/s.
    pub hip_rate_radps: f64,
    /// The stop's impulse on θ, N·m·s.
    pub impulse_nms: f64,
    /// The effective inertia at the hip, kg·m².
    pub inertia_kgm2: f64,
    /// Peak stop torque, N·m.
    pub peak_torque_nm: f64,
    /// How long the stop takes to stop the hip (half a period), s.
    pub duration_s: f64,
    /// Each pin's impulse, N·s (world frame).
    pub pin_impulses_ns: [Vector2<f64>; 10],
    /// Each pin's peak force, N (world frame, at the peak).
    pub pin_peaks_n: [Vector2<f64>; 10],
}

/// The pins' loads over the load cases.
#[derive(Debug, Clone, PartialEq)]
pub struct PinLoads {
    /// The forces at rest in the crouch, held.
    pub crouch_hold: Wrenches,
    /// Every recorded instant of the take-off, one per sample of the jump: (t s, the
    /// forces; `None` at a dead point).
    pub takeoff: Series,
    /// The stop's impact, when the jump reaches the stop.
    pub stop: Option<StopLoads>,
    /// Every recorded instant of the landing, one per sample: (t s from touch-down, the
    /// forces); empty where the landing could not be simulated.
    pub landing: Series,
    /// The landing's crouch-stop impact, when the hip reaches it.
    pub crouch_stop: Option<StopLoads>,
}

/// The forces at every instant of a simulated motion: (t s, the forces; `None` at a dead
/// point).
pub type Series = Vec<(f64, Option<Wrenches>)>;

/// The forces at every sample of a simulated motion.
fn series(linkage: &LegLinkage, parts: &Parts, samples: &[Sample]) -> Series {
    use rayon::prelude::*;
    // Each sample's solve is its own (thousands of them): side by side, in chunks, in order.
    samples
        .par_iter()
        .with_min_len(64)
        .map(|s| {
            let w = s
                .qdd
                .iter()
                .all(|v| v.is_finite())
                .then(|| Kinematics::at(linkage, parts, s.q[0])?.solve(&s.q, &s.qd, &s.qdd))
                .flatten();
            (s.t_s, w)
        })
        .collect()
}

/// The worst instant of one pin along a series.
fn series_peak(series: &[(f64, Option<Wrenches>)], i: usize) -> Option<(f64, Vector2<f64>)> {
    series
        .iter()
        .filter_map(|(t, w)| Some((*t, w.as_ref()?.pins[i])))
        .max_by(|a, b| a.1.norm().total_cmp(&b.1.norm()))
}

impl PinLoads {
    /// Each pin's worst case: (pin index, the case's peak) over every case, largest first
    /// within a pin; one row per pin and case.
    pub fn peaks(&self) -> Vec<(usize, CasePeak)> {
        (0..PINS.len()).flat_map(|i| self.pin_peaks(i).into_iter().map(move |p| (i, p))).collect()
    }

    /// One pin's peak in each case (the rows of [`PinLoads::peaks`] of that pin).
    fn pin_peaks(&self, i: usize) -> Vec<CasePeak> {
        let mut out =
            vec![CasePeak { case: LoadCase::CrouchHold, t_s: f64::NAN, force_n: self.crouch_hold.pins[i] }];
        for (case, ser) in [(LoadCase::TakeOff, &self.takeoff), (LoadCase::Landing, &self.landing)] {
            if let Some((t, f)) = series_peak(ser, i) {
                out.push(CasePeak { case, t_s: t, force_n: f });
            }
        }
        for (case, stop) in [(LoadCase::StopImpact, &self.stop), (LoadCase::CrouchStop, &self.crouch_stop)] {
            if let Some(s) = stop {
                out.push(CasePeak { case, t_s: s.t_s, force_n: s.pin_peaks_n[i] });
            }
        }
        out
    }

    /// One pin's worst force over every case.
    pub fn worst(&self, pin: usize) -> Option<CasePeak> {
        self.pin_peaks(pin).into_iter().max_by(|a, b| a.force_n.norm().total_cmp(&b.force_n.norm()))
    }
}

/// The pins' loads of a linkage's massed jump (the design's hold) and landing
/// (`stop_stiffness` for the stops' peaks). `None` where the linkage is at a dead point
/// in the crouch.
pub fn pin_loads(
    design: &Design,
    linkage: &LegLinkage,
    jump: &Jump,
    landing: Option<&crate::jump::landing::Landing>,
    stop_stiffness_nm_per_rad: f64,
) -> Option<PinLoads> {
    let parts = Parts::for_linkage(design, linkage.link_lengths());
    let hc = design.gear.crouch.hip_rad;
    let rest = Kinematics::at(linkage, &parts, hc)?;
    let q0 = [hc, 0.0, design.fabrication.link_width_m / 2.0, 0.0];
    let crouch_hold = rest.solve(&q0, &[0.0; 4], &[0.0; 4])?;
    let (takeoff, landing_series) = rayon::join(
        || series(linkage, &parts, &jump.samples),
        || landing.map_or(vec![], |l| series(linkage, &parts, &l.run.samples)),
    );
    let stop =
        jump.stop_impact.as_ref().and_then(|imp| stop_loads(linkage, &parts, imp, stop_stiffness_nm_per_rad));
    let crouch_stop = landing
        .and_then(|l| l.crouch_impact.as_ref())
        .and_then(|imp| stop_loads(linkage, &parts, imp, stop_stiffness_nm_per_rad));
    Some(PinLoads { crouch_hold, takeoff, stop, landing: landing_series, crouch_stop })
}

fn stop_loads(linkage: &LegLinkage, parts: &Parts, imp: &StopImpact, k: f64) -> Option<StopLoads> {
    let kin = Kinematics::at(linkage, parts, imp.q[0])?;
    let w = kin.solve_impulse(&imp.q, &imp.qd_before, &imp.qd_after)?;
    let dth = imp.qd_before[0] - imp.qd_after[0];
    // The stop's impulse on θ opposes the hip's rate: Λ = −w.hip_nm has the sign of Δθ̇.
    let lambda = -w.hip_nm;
    if dth.abs() < 1e-12 || lambda / dth <= 0.0 {
        return None;
    }
    let inertia = lambda / dth;
    let peak = dth.abs() * (k * inertia).sqrt();
    let ratio = peak / lambda.abs();
    Some(StopLoads {
        t_s: imp.t_s,
        in_flight: imp.in_flight,
        pin_at_m: w.pin_at_m,
        stiffness_nm_per_rad: k,
        hip_rate_radps: dth,
        impulse_nms: lambda,
        inertia_kgm2: inertia,
        peak_torque_nm: peak,
        duration_s: std::f64::consts::PI * (inertia / k).sqrt(),
        pin_impulses_ns: w.pins,
        pin_peaks_n: std::array::from_fn(|i| w.pins[i] * ratio),
    })
}
