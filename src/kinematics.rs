//! The leg as a kinematic chain in the sagittal plane: its joints, segments and
//! postures, the gear model, the topology tables that place the three four-bars in it,
//! and the synthesised linkage solved in series (docs/conventions.md).
//!
//! ## The leg and the gear model
//!
//! x forward, z up, origin at the Tmt joint; the toe lies on the ground from the Tmt
//! joint to x = l_toe. Absolute segment directions, CCW from +x:
//!
//! ```text
//! δ_foot  = θ_tmt
//! δ_shin  = δ_foot  − θ_ankle
//! δ_thigh = δ_shin  + θ_knee
//! δ_body  = δ_thigh − θ_hip
//! ```
//!
//! Entry points: [`GearModel`] (θ_i = θ_i,crouch + R_i (θ_hip − θ_hip,crouch)),
//! [`pose`] (every joint and the Cg for a posture), [`jacobians`] (dCg/dθ_hip and
//! dδ_body/dθ_hip for given instantaneous ratios).
//!
//! ## The topology
//!
//! The leg's topology as data: which rigid bodies there are, which segment each
//! four-bar stands on, which joints are its pivots, which bodies its horns are fixed to,
//! the sign of its stroke, its default layer, and the points of the leg its parts hang
//! between. Every other module reads these tables; none matches on a four-bar's name to
//! recover geometry.
//!
//! | four-bar | ground  | O_in  | O_out | σ  | input horn on | output horn on | layer |
//! |----------|---------|-------|-------|----|---------------|----------------|-------|
//! | `knee`   | thigh   | hip   | knee  | −1 | body          | shin           | +1    |
//! | `ankle`  | shin    | knee  | ankle | +1 | thigh         | foot           | −1    |
//! | `tmt`    | foot    | ankle | tmt   | −1 | shin          | toe            | +1    |
//!
//! In each four-bar's frame (origin O_in, x toward O_out, CCW positive) the rocker angles
//! are φ = φ₁ + σ(θ_in − θ_in,crouch) and ψ = ψ₁ + σ(θ_out − θ_out,crouch) (docs/conventions.md: the
//! thesis designs turn the `knee` and `tmt` rockers CCW and the `ankle` rockers CW).
//! The four-bars are in series in table order: each one's input joint is the output
//! joint of the one before it.
//!
//! Adding a joint or a segment means editing [`FOURBARS`], [`SEGMENTS`] and the enums
//! here (and the design schema that names them).
//!
//! Entry points: [`FOURBARS`], [`SEGMENTS`], [`FourBarSpec`], [`Anchor`], [`Rigid`].
//!
//! ## The linkage in series
//!
//! The synthesised leg: its three four-bars in series ([`FOURBARS`]),
//! solved at any hip angle.
//!
//! Each four-bar's input angle comes from the joint angles the four-bars before it made
//! ([`FourBarSpec::input_angle`]); its output rocker sets the next
//! joint ([`FourBarSpec::output_joint`]).
//!
//! Entry points: [`LegLinkage::solve`], [`LegLinkage::pose_world`].
//!
//! For the leg-level searches, which solve a leg at every hip of the stroke for each of
//! thousands of candidates, [`LegLinkage::solve_directions_upto`] solves it in
//! directions: each four-bar's input direction is turned from the joint that drives it
//! and each joint's from its output rocker, and [`LinkageDirections::pose`] makes the pose from
//! them, without the sine and cosine of each angle (the same legs to rounding).

use crate::fourbar::FourBarPose;
use crate::synthesis::{Synthesised, Task};
use nalgebra::{Isometry2, Point2, Vector2};
use serde::Serialize;
use std::fmt;

/// The four joints, in the order of the chain from the body down.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Joint {
    /// Thigh–body.
    Hip,
    /// Shin–thigh.
    Knee,
    /// Foot–shin.
    Ankle,
    /// Toe–foot.
    Tmt,
}

impl Joint {
    /// The three driven joints, in the order the four-bars drive them.
    pub const DRIVEN: [Joint; 3] = [Joint::Knee, Joint::Ankle, Joint::Tmt];

    /// Lower-case name, as in design.toml and the outputs.
    pub fn name(self) -> &'static str {
        match self {
            Joint::Hip => "hip",
            Joint::Knee => "knee",
            Joint::Ankle => "ankle",
            Joint::Tmt => "tmt",
        }
    }
}

/// Joint angles θ of one posture, radians (the thesis's table values).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Posture {
    /// θ_hip, rad.
    pub hip_rad: f64,
    /// θ_knee, rad.
    pub knee_rad: f64,
    /// θ_ankle, rad.
    pub ankle_rad: f64,
    /// θ_tmt, rad.
    pub tmt_rad: f64,
}

impl Posture {
    /// The angle of one joint, rad.
    pub fn get(&self, j: Joint) -> f64 {
        match j {
            Joint::Hip => self.hip_rad,
            Joint::Knee => self.knee_rad,
            Joint::Ankle => self.ankle_rad,
            Joint::Tmt => self.tmt_rad,
        }
    }

    /// Sets one joint's angle, rad.
    pub fn set(&mut self, j: Joint, v_rad: f64) {
        match j {
            Joint::Hip => self.hip_rad = v_rad,
            Joint::Knee => self.knee_rad = v_rad,
            Joint::Ankle => self.ankle_rad = v_rad,
            Joint::Tmt => self.tmt_rad = v_rad,
        }
    }
}

/// Segment lengths, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segments {
    /// Tmt joint to toe tip, m.
    pub toe_m: f64,
    /// Tmt joint to ankle (tarsometatarsus), m.
    pub foot_m: f64,
    /// Ankle to knee, m.
    pub shin_m: f64,
    /// Knee to hip, m.
    pub thigh_m: f64,
    /// Hip to the body's Cg, m.
    pub hip_cg_m: f64,
    /// Tmt joint back to the heel's contact, m (0: the Tmt joint is the rear contact).
    pub heel_m: f64,
}

/// The ideal gear model: every joint turns in a fixed ratio to the hip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GearModel {
    /// Crouch posture (0 % extension).
    pub crouch: Posture,
    /// Extended posture (100 %).
    pub extended: Posture,
}

impl GearModel {
    /// The gear model through two postures.
    pub fn new(crouch: Posture, extended: Posture) -> GearModel {
        GearModel { crouch, extended }
    }

    /// Hip stroke θ_hip,extended − θ_hip,crouch, rad (negative in the thesis designs).
    pub fn hip_stroke_rad(&self) -> f64 {
        self.extended.hip_rad - self.crouch.hip_rad
    }

    /// R_i = Δθ_i / Δθ_hip between crouch and extended.
    pub fn ratio(&self, j: Joint) -> f64 {
        (self.extended.get(j) - self.crouch.get(j)) / self.hip_stroke_rad()
    }

    /// The ratios of knee, ankle and tmt.
    pub fn ratios(&self) -> [f64; 3] {
        Joint::DRIVEN.map(|j| self.ratio(j))
    }

    /// The posture on the gear line at a hip angle.
    pub fn posture_at(&self, hip_rad: f64) -> Posture {
        let dh = hip_rad - self.crouch.hip_rad;
        let mut p = self.crouch;
        p.hip_rad = hip_rad;
        for j in Joint::DRIVEN {
            p.set(j, self.crouch.get(j) + self.ratio(j) * dh);
        }
        p
    }

    /// The hip angle at a fraction of the stroke (0 crouch, 1 extended).
    pub fn hip_at_fraction(&self, f: f64) -> f64 {
        self.crouch.hip_rad + f * self.hip_stroke_rad()
    }
}

/// Absolute segment directions δ, rad, CCW from +x.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Directions {
    /// Tmt → ankle.
    pub foot_rad: f64,
    /// Ankle → knee.
    pub shin_rad: f64,
    /// Knee → hip.
    pub thigh_rad: f64,
    /// Hip → Cg.
    pub body_rad: f64,
}

/// Absolute directions of a posture (docs/conventions.md).
pub fn directions(p: &Posture) -> Directions {
    let foot = p.tmt_rad;
    let shin = foot - p.ankle_rad;
    let thigh = shin + p.knee_rad;
    let body = thigh - p.hip_rad;
    Directions { foot_rad: foot, shin_rad: shin, thigh_rad: thigh, body_rad: body }
}

/// Unit vector at an angle.
#[inline]
pub fn unit(angle_rad: f64) -> Vector2<f64> {
    let (s, c) = angle_rad.sin_cos();
    Vector2::new(c, s)
}

/// Positions of the joints and the Cg in the leg frame (x forward, z up, Tmt at the origin), m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegPose {
    /// Segment directions.
    pub dir: Directions,
    /// Toe tip (x = l_toe on the ground).
    pub toe_tip: Point2<f64>,
    /// Tmt joint (origin).
    pub tmt: Point2<f64>,
    /// Ankle.
    pub ankle: Point2<f64>,
    /// Knee.
    pub knee: Point2<f64>,
    /// Hip.
    pub hip: Point2<f64>,
    /// Body's centre of mass.
    pub cg: Point2<f64>,
}

impl LegPose {
    /// The position of a joint.
    pub fn joint(&self, j: Joint) -> Point2<f64> {
        match j {
            Joint::Hip => self.hip,
            Joint::Knee => self.knee,
            Joint::Ankle => self.ankle,
            Joint::Tmt => self.tmt,
        }
    }
}

/// Every joint and the Cg at a posture.
pub fn pose(s: &Segments, p: &Posture) -> LegPose {
    let dir = directions(p);
    let tmt = Point2::origin();
    let ankle = tmt + s.foot_m * unit(dir.foot_rad);
    let knee = ankle + s.shin_m * unit(dir.shin_rad);
    let hip = knee + s.thigh_m * unit(dir.thigh_rad);
    let cg = hip + s.hip_cg_m * unit(dir.body_rad);
    LegPose { dir, toe_tip: Point2::new(s.toe_m, 0.0), tmt, ankle, knee, hip, cg }
}

/// Rates of the segment directions with respect to the hip angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectionRates {
    /// dδ_foot/dθ_hip.
    pub foot: f64,
    /// dδ_shin/dθ_hip.
    pub shin: f64,
    /// dδ_thigh/dθ_hip.
    pub thigh: f64,
    /// dδ_body/dθ_hip.
    pub body: f64,
}

/// Segment direction rates from the instantaneous joint ratios dθ_i/dθ_hip (knee, ankle, tmt).
pub fn direction_rates(ratios: [f64; 3]) -> DirectionRates {
    let [rk, ra, rt] = ratios;
    let foot = rt;
    let shin = foot - ra;
    let thigh = shin + rk;
    let body = thigh - 1.0;
    DirectionRates { foot, shin, thigh, body }
}

/// The leg's Jacobians at a posture for given instantaneous ratios.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jacobians {
    /// dCg/dθ_hip, m/rad.
    pub cg_m_per_rad: Vector2<f64>,
    /// dδ_body/dθ_hip (the body's pitch rate per hip rate).
    pub body_per_hip: f64,
    /// Direction rates of every segment.
    pub rates: DirectionRates,
}

/// Standard gravity, m/s².
pub const G_MPS2: f64 = 9.80665;

/// The hip spring, N·m/rad, of the energy balance from the crouch to the extended
/// posture (thesis eq. 3.20, inverted) that gives a take-off speed `target_mps`:
/// ½k·`stroke_sq` = ½θ̇²·`inertia_kgm2` + `pe_j`, where θ̇ = `target_mps` / `unit_mps`
/// and `unit_mps` is the take-off speed at a unit hip rate.
pub fn spring_for_speed(target_mps: f64, unit_mps: f64, inertia_kgm2: f64, pe_j: f64, stroke_sq: f64) -> f64 {
    let rate = target_mps / unit_mps;
    (rate * rate * inertia_kgm2 + 2.0 * pe_j) / stroke_sq
}

/// The spring [`spring_for_speed`] sizes on the gear model with massless segments (only
/// the body counts, as in thesis eq. 3.20; V⁺ = m_B / m_total · V⁻ by eq. 3.8), the
/// spring unstretched at the extended hip angle. `None` where that spring cannot even
/// lift the body to the extended posture.
pub fn gear_spring_for_speed(
    segments: &Segments,
    gear: &GearModel,
    body_kg: f64,
    body_inertia_kgm2: f64,
    total_kg: f64,
    target_mps: f64,
) -> Option<f64> {
    let (hc, rest) = (gear.crouch.hip_rad, gear.extended.hip_rad);
    let stroke_sq = (hc - rest).powi(2);
    let extended = gear.posture_at(rest);
    let j = jacobians(segments, &extended, gear.ratios());
    let dz = pose(segments, &extended).cg.y - pose(segments, &gear.posture_at(hc)).cg.y;
    let inertia =
        body_kg * j.cg_m_per_rad.norm_squared() + body_inertia_kgm2 * j.body_per_hip * j.body_per_hip;
    let pe = body_kg * G_MPS2 * dz;
    let k = spring_for_speed(target_mps, body_kg / total_kg * j.cg_m_per_rad.norm(), inertia, pe, stroke_sq);
    (k * stroke_sq - 2.0 * pe > 0.0).then_some(k)
}

/// dCg/dθ_hip and dδ_body/dθ_hip at a posture, for instantaneous ratios dθ_i/dθ_hip.
/// For the gear model the ratios are [`GearModel::ratios`].
pub fn jacobians(s: &Segments, p: &Posture, ratios: [f64; 3]) -> Jacobians {
    let d = directions(p);
    let r = direction_rates(ratios);
    let perp = |a: f64| {
        let (sn, c) = a.sin_cos();
        Vector2::new(-sn, c)
    };
    let cg = s.foot_m * r.foot * perp(d.foot_rad)
        + s.shin_m * r.shin * perp(d.shin_rad)
        + s.thigh_m * r.thigh * perp(d.thigh_rad)
        + s.hip_cg_m * r.body * perp(d.body_rad);
    Jacobians { cg_m_per_rad: cg, body_per_hip: r.body, rates: r }
}

#[cfg(test)]
mod leg_tests {
    use super::*;

    fn deg(h: f64, k: f64, a: f64, t: f64) -> Posture {
        Posture {
            hip_rad: h.to_radians(),
            knee_rad: k.to_radians(),
            ankle_rad: a.to_radians(),
            tmt_rad: t.to_radians(),
        }
    }

    /// Thesis Table 5.3.
    fn rook() -> (Segments, GearModel, Posture) {
        let s = Segments {
            toe_m: 0.054,
            foot_m: 0.069,
            shin_m: 0.102,
            thigh_m: 0.053,
            hip_cg_m: 0.075,
            heel_m: 0.0,
        };
        let g = GearModel::new(deg(164.0, 150.0, 140.0, 160.0), deg(54.0, 40.0, 30.0, 110.0));
        (s, g, deg(76.0, 62.0, 52.0, 120.0))
    }

    #[test]
    fn table_5_3_ratios() {
        let (_, g, _) = rook();
        let r = g.ratios();
        assert!((r[0] - 1.0).abs() < 1e-12);
        assert!((r[1] - 1.0).abs() < 1e-12);
        assert!((r[2] - 50.0 / 110.0).abs() < 1e-12);
    }

    #[test]
    fn jacobian_matches_finite_difference() {
        let (s, g, st) = rook();
        let j = jacobians(&s, &st, g.ratios());
        let h = 1e-6;
        let p1 = pose(&s, &g.posture_at(st.hip_rad + h)).cg;
        let p0 = pose(&s, &g.posture_at(st.hip_rad - h)).cg;
        let fd = (p1 - p0) / (2.0 * h);
        assert!((fd - j.cg_m_per_rad).norm() < 1e-9);
    }
}

/// The three four-bars, in series order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FourBarName {
    /// Drives the knee from the hip; ground: thigh.
    Knee,
    /// Drives the ankle from the knee; ground: shin.
    Ankle,
    /// Drives the Tmt from the ankle; ground: foot.
    Tmt,
}

/// The rigid bodies of the mechanism.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Rigid {
    /// The body (root of the robot descriptions).
    Body,
    /// Thigh.
    Thigh,
    /// Shin.
    Shin,
    /// Foot (tarsometatarsus).
    Foot,
    /// Toe (on the ground).
    Toe,
    /// A four-bar's coupler.
    Coupler(FourBarName),
}

/// A point of the leg that parts are drawn between and pins sit at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// Heel contact (x = −heel).
    Heel,
    /// Toe tip.
    ToeTip,
    /// Tmt joint.
    Tmt,
    /// Ankle.
    Ankle,
    /// Knee.
    Knee,
    /// Hip.
    Hip,
    /// Body Cg.
    Cg,
    /// Input horn pin of a four-bar.
    PinA(FourBarName),
    /// Output horn pin of a four-bar.
    PinB(FourBarName),
}

/// One row of the four-bar table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FourBarSpec {
    /// Which four-bar.
    pub name: FourBarName,
    /// Lower-case name, as in design.toml and the outputs.
    pub label: &'static str,
    /// The segment it stands on (its ground link).
    pub ground: Rigid,
    /// Input joint (pivot O_in).
    pub input: Joint,
    /// Output joint (pivot O_out).
    pub output: Joint,
    /// The rigid body the input horn is fixed to.
    pub input_body: Rigid,
    /// The rigid body the output horn is fixed to.
    pub output_body: Rigid,
    /// σ: rocker angle change per joint angle change.
    pub sign: f64,
    /// Layer of its horns and coupler unless the design says otherwise.
    pub default_layer: i64,
}

/// The four-bars, in series order (index = [`FourBarName::index`]).
pub const FOURBARS: [FourBarSpec; 3] = [
    FourBarSpec {
        name: FourBarName::Knee,
        label: "knee",
        ground: Rigid::Thigh,
        input: Joint::Hip,
        output: Joint::Knee,
        input_body: Rigid::Body,
        output_body: Rigid::Shin,
        sign: -1.0,
        default_layer: 1,
    },
    FourBarSpec {
        name: FourBarName::Ankle,
        label: "ankle",
        ground: Rigid::Shin,
        input: Joint::Knee,
        output: Joint::Ankle,
        input_body: Rigid::Thigh,
        output_body: Rigid::Foot,
        sign: 1.0,
        default_layer: -1,
    },
    FourBarSpec {
        name: FourBarName::Tmt,
        label: "tmt",
        ground: Rigid::Foot,
        input: Joint::Ankle,
        output: Joint::Tmt,
        input_body: Rigid::Shin,
        output_body: Rigid::Toe,
        sign: -1.0,
        default_layer: 1,
    },
];

/// One rigid segment of the leg: a bar between two anchors, with the pins it carries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentSpec {
    /// The rigid body.
    pub rigid: Rigid,
    /// Name in the outputs.
    pub name: &'static str,
    /// One end of its bar.
    pub from: Anchor,
    /// The other end.
    pub to: Anchor,
    /// The joints that pin it to its neighbours.
    pub pins: &'static [Anchor],
}

/// The leg's segments, from the ground up, then the body's hip → Cg strut.
pub const SEGMENTS: [SegmentSpec; 5] = [
    SegmentSpec {
        rigid: Rigid::Toe,
        name: "toe",
        from: Anchor::Heel,
        to: Anchor::ToeTip,
        pins: &[Anchor::Tmt],
    },
    SegmentSpec {
        rigid: Rigid::Foot,
        name: "foot",
        from: Anchor::Tmt,
        to: Anchor::Ankle,
        pins: &[Anchor::Tmt, Anchor::Ankle],
    },
    SegmentSpec {
        rigid: Rigid::Shin,
        name: "shin",
        from: Anchor::Ankle,
        to: Anchor::Knee,
        pins: &[Anchor::Ankle, Anchor::Knee],
    },
    SegmentSpec {
        rigid: Rigid::Thigh,
        name: "thigh",
        from: Anchor::Knee,
        to: Anchor::Hip,
        pins: &[Anchor::Knee, Anchor::Hip],
    },
    SegmentSpec { rigid: Rigid::Body, name: "body", from: Anchor::Hip, to: Anchor::Cg, pins: &[Anchor::Hip] },
];

/// The rigid bodies that are leg segments (and the body), in chain order from the root:
/// body, thigh, shin, foot, toe; each is joined to the one before it by [`CHAIN_JOINTS`].
pub const CHAIN: [Rigid; 5] = [Rigid::Body, Rigid::Thigh, Rigid::Shin, Rigid::Foot, Rigid::Toe];

/// The joint between each chain body and the one before it: hip, knee, ankle, tmt.
pub const CHAIN_JOINTS: [Joint; 4] = [Joint::Hip, Joint::Knee, Joint::Ankle, Joint::Tmt];

/// The sign of y about which each of [`CHAIN_JOINTS`] turns in the robot descriptions, so
/// that its position is θ of docs/conventions.md (the URDF's and the MJCF's one table).
pub const CHAIN_JOINT_AXIS_Y: [f64; 4] = [-1.0, 1.0, -1.0, 1.0];

impl FourBarName {
    /// All three, in series order.
    pub const ALL: [FourBarName; 3] = [FourBarName::Knee, FourBarName::Ankle, FourBarName::Tmt];

    /// Its row of [`FOURBARS`].
    pub fn spec(self) -> &'static FourBarSpec {
        &FOURBARS[self as usize]
    }

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        self.spec().label
    }

    /// Index 0, 1, 2 (series order).
    pub fn index(self) -> usize {
        self as usize
    }

    /// Name of the ground segment.
    pub fn ground(self) -> &'static str {
        self.spec().ground.segment_name()
    }

    /// The synthesis task this four-bar must meet for a gear model.
    pub fn task(self, s: &Segments, g: &GearModel) -> Task {
        self.spec().task(s, g)
    }
}

impl fmt::Display for FourBarName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FourBarSpec {
    /// Ground length d, m: the length of its ground segment.
    pub fn ground_length_m(&self, s: &Segments) -> f64 {
        self.ground.length_m(s)
    }

    /// The synthesis task: the signed rocker strokes from crouch to extended.
    pub fn task(&self, s: &Segments, g: &GearModel) -> Task {
        let sg = self.sign;
        Task {
            d_m: self.ground_length_m(s),
            dphi_rad: sg * (g.extended.get(self.input) - g.crouch.get(self.input)),
            dpsi_rad: sg * (g.extended.get(self.output) - g.crouch.get(self.output)),
        }
    }

    /// The input rocker's angle φ at a posture: φ₁ + σ(θ_in − θ_in,crouch).
    #[inline]
    pub fn input_angle(&self, phi1_rad: f64, posture: &Posture, crouch: &Posture) -> f64 {
        phi1_rad + self.sign * (posture.get(self.input) - crouch.get(self.input))
    }

    /// The output joint's angle for an output rocker angle ψ: θ_out,crouch + σ(ψ − ψ₁).
    #[inline]
    pub fn output_joint(&self, psi_rad: f64, psi1_rad: f64, crouch: &Posture) -> f64 {
        crouch.get(self.output) + self.sign * (psi_rad - psi1_rad)
    }

    /// Placement of the four-bar frame in the leg frame at a leg pose: origin at O_in,
    /// x toward O_out.
    pub fn frame(&self, p: &LegPose) -> Isometry2<f64> {
        let (o_in, o_out) = (p.joint(self.input), p.joint(self.output));
        let v = o_out - o_in;
        let n = v.norm();
        Isometry2::from_parts(
            nalgebra::Translation2::from(o_in.coords),
            nalgebra::UnitComplex::from_cos_sin_unchecked(v.x / n, v.y / n),
        )
    }

    /// The four-bars before this one in the series (whose outputs drive its input).
    pub fn upstream(&self) -> &'static [FourBarSpec] {
        &FOURBARS[..self.name.index()]
    }
}

impl Rigid {
    /// The link name in the robot descriptions.
    pub fn name(self) -> String {
        match self {
            Rigid::Coupler(f) => format!("{}_coupler", f.name()),
            r => r.segment_name().to_string(),
        }
    }

    /// The segment's name (a coupler's is "coupler").
    pub fn segment_name(self) -> &'static str {
        match self {
            Rigid::Body => "body",
            Rigid::Thigh => "thigh",
            Rigid::Shin => "shin",
            Rigid::Foot => "foot",
            Rigid::Toe => "toe",
            Rigid::Coupler(_) => "coupler",
        }
    }

    /// The segment's length (joint to joint; the toe from the heel to its tip; the body
    /// hip to Cg), m; 0 for a coupler.
    pub fn length_m(self, s: &Segments) -> f64 {
        match self {
            Rigid::Toe => s.toe_m + s.heel_m,
            Rigid::Foot => s.foot_m,
            Rigid::Shin => s.shin_m,
            Rigid::Thigh => s.thigh_m,
            Rigid::Body => s.hip_cg_m,
            Rigid::Coupler(_) => 0.0,
        }
    }
}

impl Anchor {
    /// The anchor of a joint.
    pub fn joint(j: Joint) -> Anchor {
        match j {
            Joint::Hip => Anchor::Hip,
            Joint::Knee => Anchor::Knee,
            Joint::Ankle => Anchor::Ankle,
            Joint::Tmt => Anchor::Tmt,
        }
    }

    /// The point in the leg frame at a pose.
    pub fn at(self, w: &WorldPose, heel_m: f64) -> Point2<f64> {
        match self {
            Anchor::PinA(f) => w.pins[f.index()].a,
            Anchor::PinB(f) => w.pins[f.index()].b,
            other => other.at_partial(&w.leg, &[None; 3], heel_m).unwrap_or(w.leg.tmt),
        }
    }

    /// The point where only some four-bars exist yet (`None`: that four-bar's pin).
    pub fn at_partial(
        self,
        l: &LegPose,
        pins: &[Option<FourBarPins>; 3],
        heel_m: f64,
    ) -> Option<Point2<f64>> {
        Some(match self {
            Anchor::Heel => Point2::new(-heel_m, 0.0),
            Anchor::ToeTip => l.toe_tip,
            Anchor::Tmt => l.tmt,
            Anchor::Ankle => l.ankle,
            Anchor::Knee => l.knee,
            Anchor::Hip => l.hip,
            Anchor::Cg => l.cg,
            Anchor::PinA(f) => pins[f.index()]?.a,
            Anchor::PinB(f) => pins[f.index()]?.b,
        })
    }

    /// A pin's name on the drawings (`None` for points that carry no hole).
    pub fn hole_name(self) -> Option<String> {
        match self {
            Anchor::Heel | Anchor::ToeTip | Anchor::Cg => None,
            Anchor::Tmt => Some("Tmt".into()),
            Anchor::Ankle => Some("ankle".into()),
            Anchor::Knee => Some("knee".into()),
            Anchor::Hip => Some("hip".into()),
            Anchor::PinA(f) => Some(format!("{} A", f.name())),
            Anchor::PinB(f) => Some(format!("{} B", f.name())),
        }
    }
}

/// The four pins of a four-bar in the leg frame, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FourBarPins {
    /// Input pivot (a joint).
    pub o_in: Point2<f64>,
    /// Output pivot (a joint).
    pub o_out: Point2<f64>,
    /// Input horn pin.
    pub a: Point2<f64>,
    /// Output horn pin.
    pub b: Point2<f64>,
}

/// The whole leg in the leg frame: joints, Cg and every four-bar's pins.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldPose {
    /// Joints and Cg.
    pub leg: LegPose,
    /// Pins of the four-bars, in series order.
    pub pins: [FourBarPins; 3],
}

#[cfg(test)]
mod topology_tests {
    use super::*;

    /// Both templates' legs, as the analysis makes them.
    fn template_legs() -> Vec<(&'static str, LegLinkage)> {
        ["rook", "rook-initial"]
            .map(|name| {
                let text = crate::templates::template(name).expect("the template");
                let design = crate::design::Design::from_toml_str(text, name).expect("the design");
                let an =
                    crate::pipeline::analyse(&design, &crate::pipeline::Options::default()).expect("its leg");
                (name, an.linkage)
            })
            .into()
    }

    #[test]
    fn solve_pins_is_solve_where_the_parts_are() {
        // LegLinkage::solve_pins against LegLinkage::solve on both templates' legs, to the
        // bit, over the stroke and 3 rad past either end (where a leg may stop
        // assembling); and solve_pins split after its first n four-bars (solve_pins_upto,
        // then solve_pins_after) against solve_pins whole, for every n.
        let (mut solved, mut not) = (0, 0);
        // Hips where the first n four-bars already fail, n = 1, 2: the split is None there.
        let mut upstream_fails = [0; 3];
        for (name, leg) in &template_legs() {
            let (from, to) = (leg.gear.crouch.hip_rad, leg.gear.extended.hip_rad);
            for k in 0..=4000 {
                let hip = from - 3.0 + (to - from + 6.0) * k as f64 / 4000.0;
                let (full, lean) = (leg.solve(hip), leg.solve_pins(hip));
                assert_eq!(full.map(|st| st.pins()), lean, "{name}, hip {hip}");
                for n in 0..=3 {
                    let upto = leg.solve_pins_upto(hip, n);
                    if let Some(fails) = upstream_fails.get_mut(n).filter(|_| upto.is_none()) {
                        *fails += 1;
                    }
                    assert_eq!(
                        upto.and_then(|u| leg.solve_pins_after(&u, n)),
                        lean,
                        "{name}, hip {hip}, split after {n}"
                    );
                }
                if let (Some(st), Some(p)) = (full, lean) {
                    assert_eq!(leg.pose_world(&st), leg.pose_of(&p));
                    solved += 1;
                } else {
                    not += 1;
                }
            }
        }
        // Both branches are met: the rook's leg assembles at every hip here, the initial
        // rook's stops assembling past its stroke, already in its first two four-bars.
        assert!(solved > 0 && not > 0, "{solved} solved, {not} not");
        assert!(upstream_fails[2] > 0, "{upstream_fails:?}");
    }

    #[test]
    fn the_leg_solved_in_directions_is_the_leg_solved_in_angles() {
        // LegLinkage::solve_directions_upto (each direction turned from the one before)
        // against solve_pins (each the sine and cosine of its angle), the independent
        // construction, on both templates' legs over the stroke and 3 rad past either end:
        // `None` at the same hips (but within 1e-9 rad of where a four-bar stops
        // assembling), the joint angles within 1e-12 rad, each joint's direction within
        // 1e-12 of the unit vector at its angle, and the pose from the directions
        // (LinkageDirections::pose) within 1e-12 m of pose's; split after its first n four-bars,
        // the same bits as whole.
        let (mut compared, mut none) = (0, 0);
        for (name, leg) in &template_legs() {
            let turns = leg.direction_turns();
            let (from, to) = (leg.gear.crouch.hip_rad, leg.gear.extended.hip_rad);
            for k in 0..=4000 {
                let hip = from - 3.0 + (to - from + 6.0) * k as f64 / 4000.0;
                let whole = leg.solve_directions_upto(hip, unit(hip), &turns, 3);
                for n in 0..=3 {
                    let split = leg
                        .solve_directions_upto(hip, unit(hip), &turns, n)
                        .and_then(|u| leg.solve_directions_after(&u, &turns, n));
                    assert_eq!(split, whole, "{name}, hip {hip}, split after {n}");
                }
                let (angles, dirs) = match (leg.solve_pins(hip), whole) {
                    (Some(a), Some(d)) => (a, d),
                    (a, d) => {
                        // Only at an assembly limit: a hair away, both agree.
                        let near = [-1e-9, 1e-9].iter().any(|e| {
                            leg.solve_pins(hip + e).is_some()
                                != leg.solve_directions_upto(hip + e, unit(hip + e), &turns, 3).is_some()
                        });
                        assert!(a.is_none() == d.is_none() || near, "{name}, hip {hip}");
                        none += 1;
                        continue;
                    }
                };
                let p = &dirs.pins.posture;
                for (j, u) in [(Joint::Hip, 0), (Joint::Knee, 1), (Joint::Ankle, 2), (Joint::Tmt, 3)] {
                    assert!((p.get(j) - angles.posture.get(j)).abs() < 1e-12, "{name}, hip {hip}, {j:?}");
                    assert!((dirs.units[u] - unit(p.get(j))).norm() < 1e-12, "{name}, hip {hip}, {j:?}");
                }
                for i in 0..3 {
                    let ((a0, b0), (a1, b1)) = (angles.pins[i], dirs.pins.pins[i]);
                    assert!(
                        (a0 - a1).norm() < 1e-12 && (b0 - b1).norm() < 1e-12,
                        "{name}, hip {hip}, pins {i}"
                    );
                }
                let (x, y) = (pose(&leg.segments, &angles.posture), dirs.pose(&leg.segments));
                for (q, r) in [(x.ankle, y.ankle), (x.knee, y.knee), (x.hip, y.hip), (x.cg, y.cg)] {
                    assert!((q - r).norm() < 1e-12, "{name}, hip {hip}: {q:?} against {r:?}");
                }
                compared += 1;
            }
        }
        assert!(compared > 0 && none > 0, "{compared} compared, {none} not assembled");
    }

    #[test]
    fn the_series_is_chained() {
        // Each four-bar's input joint is the output joint of the one before it, and its
        // input horn is fixed to the body on the far side of its input joint.
        for w in FOURBARS.windows(2) {
            assert_eq!(w[0].output, w[1].input);
            assert_eq!(w[1].input_body, w[0].ground);
        }
        for (i, f) in FOURBARS.iter().enumerate() {
            assert_eq!(f.name.index(), i);
            assert_eq!(f.upstream().len(), i);
        }
    }
}

/// The synthesised leg: one four-bar per driven joint.
#[derive(Debug, Clone, PartialEq)]
pub struct LegLinkage {
    /// Segment lengths.
    pub segments: Segments,
    /// The gear model the four-bars were made for.
    pub gear: GearModel,
    /// In series order ([`FOURBARS`]).
    pub fourbars: [Synthesised; 3],
}

/// The linkage solved at one hip angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkageState {
    /// The joint angles the linkage makes.
    pub posture: Posture,
    /// Each four-bar's position, in its own frame.
    pub fourbars: [FourBarPose; 3],
    /// Instantaneous ratios dθ_i/dθ_hip of knee, ankle, tmt.
    pub rates: [f64; 3],
}

impl LinkageState {
    /// Where the state puts the parts.
    pub fn pins(&self) -> LinkagePins {
        LinkagePins { posture: self.posture, pins: self.fourbars.map(|p| (p.a_pin, p.b_pin)) }
    }
}

/// The linkage at one hip angle as far as where its parts are: [`LinkageState`] without
/// the coupler angles, μ and the rates ([`LegLinkage::solve_pins`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkagePins {
    /// The joint angles the linkage makes.
    pub posture: Posture,
    /// Each four-bar's horn pins A and B, in its own frame.
    pub pins: [(Point2<f64>, Point2<f64>); 3],
}

/// The direction (cos θ, sin θ) of each joint angle of a posture: hip, knee, ankle, tmt.
pub type JointUnits = [Vector2<f64>; 4];

/// A joint's place in [`JointUnits`].
#[inline]
fn unit_slot(j: Joint) -> usize {
    match j {
        Joint::Hip => 0,
        Joint::Knee => 1,
        Joint::Ankle => 2,
        Joint::Tmt => 3,
    }
}

/// Direction `z` turned by the angle of direction `w` (`sign` > 0) or back by it (< 0):
/// the product of the two as complex numbers, `w` conjugated for the turn back.
#[inline]
fn turn(z: Vector2<f64>, w: Vector2<f64>, sign: f64) -> Vector2<f64> {
    let wy = sign * w.y;
    Vector2::new(z.x * w.x - z.y * wy, z.x * wy + z.y * w.x)
}

/// What a leg turns by when it is solved in directions ([`LegLinkage::solve_directions_upto`]):
/// four-bar i's input direction is `input[i]` turned by σ·θ_in (φ = φ₁ + σ(θ_in − θ_in,crouch)),
/// its output joint's direction `output[i]` turned by σ·ψ (θ_out = θ_out,crouch + σ(ψ − ψ₁)),
/// and `crouch` holds the joints' directions at the crouch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectionTurns {
    input: [Vector2<f64>; 3],
    output: [Vector2<f64>; 3],
    crouch: JointUnits,
}

/// [`LinkagePins`] with the direction of each joint angle it makes ([`JointUnits`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkageDirections {
    /// The joint angles and the pins.
    pub pins: LinkagePins,
    /// The joint angles' directions, to rounding (cos θ, sin θ).
    pub units: JointUnits,
}

impl LinkageDirections {
    /// [`pose`] of its posture from its joints' directions: the same joint angles and, to
    /// rounding, the same points, with the segments' directions turned from the joints'
    /// rather than taken as the sine and cosine of each sum.
    pub fn pose(&self, s: &Segments) -> LegPose {
        let (p, u) = (&self.pins.posture, &self.units);
        let dir = directions(p);
        // foot = θ_tmt, shin = foot − θ_ankle, thigh = shin + θ_knee, body = thigh − θ_hip.
        let foot = u[3];
        let shin = turn(foot, u[2], -1.0);
        let thigh = turn(shin, u[1], 1.0);
        let body = turn(thigh, u[0], -1.0);
        let tmt = Point2::origin();
        let ankle = tmt + s.foot_m * foot;
        let knee = ankle + s.shin_m * shin;
        let hip = knee + s.thigh_m * thigh;
        let cg = hip + s.hip_cg_m * body;
        LegPose { dir, toe_tip: Point2::new(s.toe_m, 0.0), tmt, ankle, knee, hip, cg }
    }
}

/// Solves the four-bars `made` in series at a hip angle, starting from the crouch, and
/// returns the posture they make (joints of missing four-bars stay at the crouch).
/// `None` where one fails to assemble.
pub fn series_posture(
    gear: &GearModel,
    made: &[(&FourBarSpec, &Synthesised)],
    hip_rad: f64,
) -> Option<Posture> {
    let c = &gear.crouch;
    let mut posture = *c;
    posture.hip_rad = hip_rad;
    for (spec, s) in made {
        let phi = spec.input_angle(s.phi1_rad, &posture, c);
        let psi = s.psi(phi)?;
        posture.set(spec.output, spec.output_joint(psi, s.psi1_rad, c));
    }
    Some(posture)
}

impl LegLinkage {
    /// The three four-bars in series at a hip angle, from the crouch: `each(i, φ, ψ, A, B)`
    /// sees four-bar `i`'s input angle, its output angle taken about the ideal output (as
    /// [`Synthesised::psi`] takes it, the same bits, without solving twice) and its pins,
    /// and refuses it with `None`. The posture they make; `None` where one does not
    /// assemble or is refused.
    #[inline]
    fn series(
        &self,
        hip_rad: f64,
        each: impl FnMut(usize, f64, f64, Point2<f64>, Point2<f64>) -> Option<()>,
    ) -> Option<Posture> {
        self.series_over(self.start(hip_rad), 0..3, each)
    }

    /// Where the series starts at a hip angle: the crouch with that hip.
    #[inline]
    fn start(&self, hip_rad: f64) -> Posture {
        Posture { hip_rad, ..self.gear.crouch }
    }

    /// [`LegLinkage::series`] over the four-bars `range` only, from the posture the
    /// four-bars before it make: the loop split in two is the loop whole, to the bit.
    #[inline]
    fn series_over(
        &self,
        mut posture: Posture,
        range: std::ops::Range<usize>,
        mut each: impl FnMut(usize, f64, f64, Point2<f64>, Point2<f64>) -> Option<()>,
    ) -> Option<Posture> {
        let c = &self.gear.crouch;
        for i in range {
            let spec = &FOURBARS[i];
            let s = &self.fourbars[i];
            let phi = spec.input_angle(s.phi1_rad, &posture, c);
            let (psi_solved, a_pin, b_pin) = s.fourbar.pins(phi, s.branch)?;
            let ideal = s.ideal_psi(phi);
            let psi = ideal + crate::numeric::wrap_pi(psi_solved - ideal);
            each(i, phi, psi, a_pin, b_pin)?;
            posture.set(spec.output, spec.output_joint(psi, s.psi1_rad, c));
        }
        Some(posture)
    }

    /// Solves the three four-bars in series at a hip angle; `None` where one fails to
    /// assemble or toggles.
    pub fn solve(&self, hip_rad: f64) -> Option<LinkageState> {
        let mut rate_in = 1.0;
        let mut rates = [0.0; 3];
        let mut poses: [Option<FourBarPose>; 3] = [None; 3];
        let posture = self.series(hip_rad, |i, phi, psi, a_pin, b_pin| {
            let f = &self.fourbars[i].fourbar;
            let p = f.pose_of_pins(phi, psi, a_pin, b_pin)?;
            // dθ_out/dθ_hip = (dθ_out/dψ)(dψ/dφ)(dφ/dθ_in)(dθ_in/dθ_hip) = σ·g·σ·rate_in.
            rate_in *= f.ratio_at(&p)?;
            rates[i] = rate_in;
            poses[i] = Some(p);
            Some(())
        })?;
        let [Some(k), Some(a), Some(t)] = poses else { return None };
        Some(LinkageState { posture, fourbars: [k, a, t], rates })
    }

    /// [`LegLinkage::solve`] as far as where the parts are ([`LinkagePins`]): the same
    /// bits, and `None` exactly where `solve` is `None`, without the coupler angles, μ and
    /// the rates (an atan2, an acos and two sines a four-bar). For the searches, which
    /// only place the leg.
    pub fn solve_pins(&self, hip_rad: f64) -> Option<LinkagePins> {
        self.solve_pins_upto(hip_rad, 3)
    }

    /// [`LegLinkage::solve_pins`] as far as its first `n` four-bars (n ≤ 3): the posture
    /// they make (the later joints at the crouch) and their pins (the later ones at the
    /// origin). For a search that holds them and changes the four-bars after them: from
    /// it, [`LegLinkage::solve_pins_after`] gives `solve_pins`'s bits. `None` where one of
    /// them fails where `solve_pins` fails.
    pub fn solve_pins_upto(&self, hip_rad: f64, n: usize) -> Option<LinkagePins> {
        let start =
            LinkagePins { posture: self.start(hip_rad), pins: [(Point2::origin(), Point2::origin()); 3] };
        self.pins_over(start, 0..n.min(3))
    }

    /// [`LegLinkage::solve_pins`] from what [`LegLinkage::solve_pins_upto`] gave for its
    /// first `n` four-bars at the same hip (made with these four-bars there): the same
    /// bits, and `None` exactly where `solve_pins` is `None`.
    pub fn solve_pins_after(&self, upto: &LinkagePins, n: usize) -> Option<LinkagePins> {
        self.pins_over(*upto, n.min(3)..3)
    }

    /// The series of [`LegLinkage::solve_pins`] over the four-bars `range`, from `start`.
    #[inline]
    fn pins_over(&self, start: LinkagePins, range: std::ops::Range<usize>) -> Option<LinkagePins> {
        let mut pins = start.pins;
        let posture = self.series_over(start.posture, range, |i, _, psi, a_pin, b_pin| {
            pins[i] = (a_pin, b_pin);
            self.fourbars[i].fourbar.ratio_exists(psi, a_pin, b_pin).then_some(())
        })?;
        Some(LinkagePins { posture, pins })
    }

    /// The turns of [`LegLinkage::solve_directions_upto`] for these four-bars.
    pub fn direction_turns(&self) -> DirectionTurns {
        let c = &self.gear.crouch;
        DirectionTurns {
            input: std::array::from_fn(|i| {
                unit(self.fourbars[i].phi1_rad - FOURBARS[i].sign * c.get(FOURBARS[i].input))
            }),
            output: std::array::from_fn(|i| {
                unit(c.get(FOURBARS[i].output) - FOURBARS[i].sign * self.fourbars[i].psi1_rad)
            }),
            crouch: [c.hip_rad, c.knee_rad, c.ankle_rad, c.tmt_rad].map(unit),
        }
    }

    /// [`LegLinkage::solve_pins_upto`] in directions, from the hip's `hip_unit` (unit(hip)):
    /// each four-bar's input direction is turned from the joint that drives it, and its
    /// output joint's direction from its output rocker's ([`FourBar::pins_at`]), rather
    /// than each taken as the sine and cosine of an angle. The angles, pins and the
    /// cases where it is `None` are `solve_pins_upto`'s to rounding (`turns` from
    /// [`LegLinkage::direction_turns`]).
    ///
    /// [`FourBar::pins_at`]: crate::fourbar::FourBar::pins_at
    pub fn solve_directions_upto(
        &self,
        hip_rad: f64,
        hip_unit: Vector2<f64>,
        turns: &DirectionTurns,
        n: usize,
    ) -> Option<LinkageDirections> {
        let [_, knee, ankle, tmt] = turns.crouch;
        let start = LinkageDirections {
            pins: LinkagePins {
                posture: self.start(hip_rad),
                pins: [(Point2::origin(), Point2::origin()); 3],
            },
            units: [hip_unit, knee, ankle, tmt],
        };
        self.directions_over(start, turns, 0..n.min(3))
    }

    /// [`LegLinkage::solve_directions_upto`] of all three from what it gave for the first
    /// `n` at the same hip (with these four-bars there): the same bits as all three at once.
    pub fn solve_directions_after(
        &self,
        upto: &LinkageDirections,
        turns: &DirectionTurns,
        n: usize,
    ) -> Option<LinkageDirections> {
        self.directions_over(*upto, turns, n.min(3)..3)
    }

    /// The series of [`LegLinkage::solve_directions_upto`] over the four-bars `range`.
    #[inline]
    fn directions_over(
        &self,
        start: LinkageDirections,
        turns: &DirectionTurns,
        range: std::ops::Range<usize>,
    ) -> Option<LinkageDirections> {
        let c = &self.gear.crouch;
        let LinkageDirections { pins: LinkagePins { mut posture, mut pins }, mut units } = start;
        for i in range {
            let (spec, s) = (&FOURBARS[i], &self.fourbars[i]);
            // φ as an angle for the output's unwrapping, its direction turned.
            let phi = spec.input_angle(s.phi1_rad, &posture, c);
            let u_phi = turn(turns.input[i], units[unit_slot(spec.input)], spec.sign);
            let at = s.fourbar.pins_at((u_phi.x, u_phi.y), s.branch)?;
            let ideal = s.ideal_psi(phi);
            let psi = ideal + crate::numeric::wrap_pi(at.psi_rad - ideal);
            if !s.fourbar.ratio_exists(psi, at.a_pin, at.b_pin) {
                return None;
            }
            pins[i] = (at.a_pin, at.b_pin);
            posture.set(spec.output, spec.output_joint(psi, s.psi1_rad, c));
            units[unit_slot(spec.output)] = turn(turns.output[i], at.rocker_dir, spec.sign);
        }
        Some(LinkageDirections { pins: LinkagePins { posture, pins }, units })
    }

    /// Leg pose and every four-bar pin in the leg frame, at a solved state.
    pub fn pose_world(&self, st: &LinkageState) -> WorldPose {
        self.pose_of(&st.pins())
    }

    /// [`LegLinkage::pose_world`] at the hip angle, from [`LegLinkage::solve_pins`].
    pub fn pose_at(&self, hip_rad: f64) -> Option<WorldPose> {
        self.solve_pins(hip_rad).map(|p| self.pose_of(&p))
    }

    /// Leg pose and every four-bar pin in the leg frame, where the parts are.
    pub fn pose_of(&self, at: &LinkagePins) -> WorldPose {
        self.pose_of_leg(pose(&self.segments, &at.posture), at)
    }

    /// [`LegLinkage::pose_of`] with the leg's pose at `at` already made ([`pose`] of its
    /// posture): the same bits.
    #[inline]
    pub fn pose_of_leg(&self, leg: LegPose, at: &LinkagePins) -> WorldPose {
        let mut pins = [FourBarPins { o_in: leg.tmt, o_out: leg.tmt, a: leg.tmt, b: leg.tmt }; 3];
        for (i, spec) in FOURBARS.iter().enumerate() {
            let iso = spec.frame(&leg);
            let (a, b) = at.pins[i];
            let s = &self.fourbars[i];
            pins[i] = FourBarPins {
                o_in: iso * Point2::origin(),
                o_out: iso * Point2::new(s.fourbar.d_m, 0.0),
                a: iso * a,
                b: iso * b,
            };
        }
        WorldPose { leg, pins }
    }

    /// Link lengths [a, b, c] of each four-bar, m.
    pub fn link_lengths(&self) -> [[f64; 3]; 3] {
        self.fourbars.map(|s| [s.fourbar.a_m, s.fourbar.b_m, s.fourbar.c_m])
    }
}
