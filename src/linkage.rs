//! The leg's three four-bars in series: which joints and segments each one spans, how
//! joint angles map onto rocker angles, and the synthesised leg solved at any hip angle.
//!
//! | four-bar | ground  | O_in  | O_out | σ  | input / output joint |
//! |----------|---------|-------|-------|----|----------------------|
//! | `knee`   | thigh   | hip   | knee  | −1 | hip / knee           |
//! | `ankle`  | shin    | knee  | ankle | +1 | knee / ankle         |
//! | `tmt`    | foot    | ankle | tmt   | −1 | ankle / tmt          |
//!
//! In each four-bar's frame (origin O_in, x toward O_out, CCW positive) the rocker angles
//! are φ = φ₁ + σ(θ_in − θ_in,crouch) and ψ = ψ₁ + σ(θ_out − θ_out,crouch) (SPEC §2: the
//! thesis designs turn the `knee` and `tmt` rockers CCW and the `ankle` rockers CW).
//!
//! Entry points: [`FourBarName`], [`LegLinkage::solve`], [`LegLinkage::pose_world`].

use crate::fourbar::FourBarPose;
use crate::leg::{GearModel, Joint, LegPose, Posture, Segments, pose};
use crate::synthesis::{Synthesised, Task};
use nalgebra::{Isometry2, Point2};
use serde::Serialize;

/// The three four-bars.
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

impl FourBarName {
    /// All three, in series order.
    pub const ALL: [FourBarName; 3] = [FourBarName::Knee, FourBarName::Ankle, FourBarName::Tmt];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            FourBarName::Knee => "knee",
            FourBarName::Ankle => "ankle",
            FourBarName::Tmt => "tmt",
        }
    }

    /// Index 0, 1, 2.
    pub fn index(self) -> usize {
        self as usize
    }

    /// Input joint (pivot O_in).
    pub fn input(self) -> Joint {
        match self {
            FourBarName::Knee => Joint::Hip,
            FourBarName::Ankle => Joint::Knee,
            FourBarName::Tmt => Joint::Ankle,
        }
    }

    /// Output joint (pivot O_out).
    pub fn output(self) -> Joint {
        match self {
            FourBarName::Knee => Joint::Knee,
            FourBarName::Ankle => Joint::Ankle,
            FourBarName::Tmt => Joint::Tmt,
        }
    }

    /// σ: rocker angle change per joint angle change.
    pub fn sign(self) -> f64 {
        match self {
            FourBarName::Ankle => 1.0,
            _ => -1.0,
        }
    }

    /// Name of the ground segment.
    pub fn ground(self) -> &'static str {
        match self {
            FourBarName::Knee => "thigh",
            FourBarName::Ankle => "shin",
            FourBarName::Tmt => "foot",
        }
    }

    /// Name of the part the input horn is rigid with.
    pub fn input_part(self) -> &'static str {
        match self {
            FourBarName::Knee => "body",
            FourBarName::Ankle => "thigh",
            FourBarName::Tmt => "shin",
        }
    }

    /// Name of the part the output horn is rigid with.
    pub fn output_part(self) -> &'static str {
        match self {
            FourBarName::Knee => "shin",
            FourBarName::Ankle => "foot",
            FourBarName::Tmt => "toe",
        }
    }

    /// Ground length d, m.
    pub fn ground_length_m(self, s: &Segments) -> f64 {
        match self {
            FourBarName::Knee => s.thigh_m,
            FourBarName::Ankle => s.shin_m,
            FourBarName::Tmt => s.foot_m,
        }
    }

    /// The synthesis task this four-bar must meet for a gear model.
    pub fn task(self, s: &Segments, g: &GearModel) -> Task {
        let sg = self.sign();
        Task {
            d_m: self.ground_length_m(s),
            dphi_rad: sg * (g.extended.get(self.input()) - g.crouch.get(self.input())),
            dpsi_rad: sg * (g.extended.get(self.output()) - g.crouch.get(self.output())),
        }
    }

    /// Placement of the four-bar frame in the leg frame at a leg pose: origin at O_in,
    /// x toward O_out.
    pub fn frame(self, p: &LegPose) -> Isometry2<f64> {
        let (o_in, o_out) = match self {
            FourBarName::Knee => (p.hip, p.knee),
            FourBarName::Ankle => (p.knee, p.ankle),
            FourBarName::Tmt => (p.ankle, p.tmt),
        };
        let v = o_out - o_in;
        Isometry2::new(o_in.coords, v.y.atan2(v.x))
    }
}

/// The synthesised leg: one four-bar per driven joint.
#[derive(Debug, Clone, PartialEq)]
pub struct LegLinkage {
    /// Segment lengths.
    pub segments: Segments,
    /// The gear model the four-bars were made for.
    pub gear: GearModel,
    /// `knee`, `ankle`, `tmt`.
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

impl LegLinkage {
    /// Solves the three four-bars in series at a hip angle; `None` where one fails to
    /// assemble or toggles.
    pub fn solve(&self, hip_rad: f64) -> Option<LinkageState> {
        let c = &self.gear.crouch;
        let mut posture = *c;
        posture.hip_rad = hip_rad;
        let mut rate_in = 1.0;
        let mut rates = [0.0; 3];
        let mut poses = [None; 3];
        for fb in FourBarName::ALL {
            let s = &self.fourbars[fb.index()];
            let sg = fb.sign();
            let phi = s.phi1_rad + sg * (posture.get(fb.input()) - c.get(fb.input()));
            let psi = s.psi(phi)?;
            let mut p = s.fourbar.solve(phi, s.branch)?;
            p.psi_rad = psi;
            let g = s.fourbar.ratio_at(&p)?;
            posture.set(fb.output(), c.get(fb.output()) + sg * (psi - s.psi1_rad));
            // dθ_out/dθ_hip = (dθ_out/dψ)(dψ/dφ)(dφ/dθ_in)(dθ_in/dθ_hip) = σ·g·σ·rate_in.
            rate_in *= g;
            rates[fb.index()] = rate_in;
            poses[fb.index()] = Some(p);
        }
        Some(LinkageState { posture, fourbars: poses.map(|p| p.expect("solved")), rates })
    }

    /// Leg pose and every four-bar pin in the leg frame, at a solved state.
    pub fn pose_world(&self, st: &LinkageState) -> WorldPose {
        let leg = pose(&self.segments, &st.posture);
        let pins = FourBarName::ALL.map(|fb| {
            let iso = fb.frame(&leg);
            let p = &st.fourbars[fb.index()];
            let s = &self.fourbars[fb.index()];
            FourBarPins {
                o_in: iso * Point2::origin(),
                o_out: iso * Point2::new(s.fourbar.d_m, 0.0),
                a: iso * p.a_pin,
                b: iso * p.b_pin,
            }
        });
        WorldPose { leg, pins }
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

/// The whole leg in the leg frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldPose {
    /// Joints and Cg.
    pub leg: LegPose,
    /// Pins of `knee`, `ankle`, `tmt`.
    pub pins: [FourBarPins; 3],
}
