//! The synthesised leg: its three four-bars in series ([`crate::topology::FOURBARS`]),
//! solved at any hip angle.
//!
//! Each four-bar's input angle comes from the joint angles the four-bars before it made
//! ([`crate::topology::FourBarSpec::input_angle`]); its output rocker sets the next
//! joint ([`crate::topology::FourBarSpec::output_joint`]).
//!
//! Entry points: [`LegLinkage::solve`], [`LegLinkage::pose_world`].

use crate::fourbar::FourBarPose;
use crate::leg::{GearModel, Posture, Segments, pose};
use crate::synthesis::Synthesised;
use crate::topology::{FOURBARS, FourBarSpec};
pub use crate::topology::{FourBarName, FourBarPins, WorldPose};
use nalgebra::Point2;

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
    /// Solves the three four-bars in series at a hip angle; `None` where one fails to
    /// assemble or toggles.
    pub fn solve(&self, hip_rad: f64) -> Option<LinkageState> {
        let c = &self.gear.crouch;
        let mut posture = *c;
        posture.hip_rad = hip_rad;
        let mut rate_in = 1.0;
        let mut rates = [0.0; 3];
        let mut poses: [Option<FourBarPose>; 3] = [None; 3];
        for (i, spec) in FOURBARS.iter().enumerate() {
            let s = &self.fourbars[i];
            let phi = spec.input_angle(s.phi1_rad, &posture, c);
            let psi = s.psi(phi)?;
            let mut p = s.fourbar.solve(phi, s.branch)?;
            p.psi_rad = psi;
            let g = s.fourbar.ratio_at(&p)?;
            posture.set(spec.output, spec.output_joint(psi, s.psi1_rad, c));
            // dθ_out/dθ_hip = (dθ_out/dψ)(dψ/dφ)(dφ/dθ_in)(dθ_in/dθ_hip) = σ·g·σ·rate_in.
            rate_in *= g;
            rates[i] = rate_in;
            poses[i] = Some(p);
        }
        let [Some(k), Some(a), Some(t)] = poses else { return None };
        Some(LinkageState { posture, fourbars: [k, a, t], rates })
    }

    /// Leg pose and every four-bar pin in the leg frame, at a solved state.
    pub fn pose_world(&self, st: &LinkageState) -> WorldPose {
        let leg = pose(&self.segments, &st.posture);
        let mut pins = [FourBarPins { o_in: leg.tmt, o_out: leg.tmt, a: leg.tmt, b: leg.tmt }; 3];
        for (i, spec) in FOURBARS.iter().enumerate() {
            let iso = spec.frame(&leg);
            let p = &st.fourbars[i];
            let s = &self.fourbars[i];
            pins[i] = FourBarPins {
                o_in: iso * Point2::origin(),
                o_out: iso * Point2::new(s.fourbar.d_m, 0.0),
                a: iso * p.a_pin,
                b: iso * p.b_pin,
            };
        }
        WorldPose { leg, pins }
    }

    /// Link lengths [a, b, c] of each four-bar, m.
    pub fn link_lengths(&self) -> [[f64; 3]; 3] {
        self.fourbars.map(|s| [s.fourbar.a_m, s.fourbar.b_m, s.fourbar.c_m])
    }
}
