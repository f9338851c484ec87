//! Broken checks as values: which check, which part or joint, the value and the bound.
//! They are rendered in words in one place ([`Failure`]'s `Display`), for report.json's
//! `failures` and the readable report.
//!
//! Entry point: [`Failure`].

use crate::kinematics::FourBarName;
use crate::kinematics::Joint;
use std::fmt;

/// Which link of a four-bar.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Link {
    /// The input horn (a).
    InputHorn,
    /// The output horn (b).
    OutputHorn,
    /// The coupler (c).
    Coupler,
}

impl Link {
    /// Words for reports.
    pub fn label(self) -> &'static str {
        match self {
            Link::InputHorn => "input horn",
            Link::OutputHorn => "output horn",
            Link::Coupler => "coupler",
        }
    }
}

/// One broken check.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// The search found no candidate that meets every limit.
    SearchInfeasible {
        /// Which four-bar.
        fourbar: FourBarName,
    },
    /// The linkage does not assemble at some hip angle of the stroke.
    NotAssembled {
        /// The first hip angle where it fails, rad.
        hip_rad: f64,
    },
    /// A joint strays further from the gear model than `max_error`.
    JointError {
        /// Which joint.
        joint: Joint,
        /// Worst error, rad.
        worst_rad: f64,
        /// Where, rad of hip.
        at_hip_rad: f64,
        /// The bound, rad.
        bound_rad: f64,
    },
    /// A four-bar does not assemble over its whole stroke.
    FourBarNotAssembled {
        /// Which four-bar.
        fourbar: FourBarName,
    },
    /// The transmission angle leaves [min, π − min].
    Transmission {
        /// Which four-bar.
        fourbar: FourBarName,
        /// Least μ, rad.
        min_rad: f64,
        /// Largest μ, rad.
        max_rad: f64,
        /// The bound `min_transmission`, rad.
        bound_rad: f64,
    },
    /// The extended posture lies on the other assembly branch.
    BranchDefect {
        /// Which four-bar.
        fourbar: FourBarName,
    },
    /// A link is shorter than 3 × pin_diameter.
    LinkTooShort {
        /// Which four-bar.
        fourbar: FourBarName,
        /// Which link.
        link: Link,
        /// Its length, m.
        length_m: f64,
        /// The least makeable length, m.
        bound_m: f64,
    },
    /// A link is longer than max_link × d.
    LinkTooLong {
        /// Which four-bar.
        fourbar: FourBarName,
        /// Which link.
        link: Link,
        /// Its length, m.
        length_m: f64,
        /// The longest allowed, m.
        bound_m: f64,
    },
    /// Two parts (or a part and the ground) come closer than the clearance.
    Interference {
        /// The two parts (`ground` for the ground).
        parts: [String; 2],
        /// Hip angle where it starts, rad.
        hip_from_rad: f64,
        /// Where it ends, rad.
        hip_to_rad: f64,
        /// Worst intrusion into the clearance, m.
        depth_m: f64,
    },
    /// The take-off simulation of the linkage with every part's mass (the one the
    /// verdict rests on) stopped before the jump ended.
    Simulation {
        /// Why, as the simulation says it.
        reason: String,
    },
    /// A part or pin is weaker than the safety factor asks ([`crate::strength`]).
    Weak {
        /// The part (`ankle_coupler`) or pin (`knee B pin`).
        part: String,
        /// Its material.
        material: String,
        /// What it does at its capacity (`buckles`).
        verb: &'static str,
        /// Its capacity, N.
        capacity_n: f64,
        /// The load, N.
        load_n: f64,
        /// The load case.
        case: &'static str,
        /// capacity / load.
        factor: f64,
        /// `safety_factor`.
        bound: f64,
        /// What would hold it.
        fix: String,
    },
}

impl Failure {
    /// The check it breaks, without its figures: the same for two legs that break the
    /// same check by different amounts.
    pub fn check(&self) -> String {
        match self {
            Failure::SearchInfeasible { fourbar } => format!("search {fourbar}"),
            Failure::NotAssembled { .. } => "assembly".into(),
            Failure::JointError { joint, .. } => format!("joint {}", joint.name()),
            Failure::FourBarNotAssembled { fourbar } => format!("assembly {fourbar}"),
            Failure::Transmission { fourbar, .. } => format!("transmission {fourbar}"),
            Failure::BranchDefect { fourbar } => format!("branch {fourbar}"),
            Failure::LinkTooShort { fourbar, link, .. } => format!("short {fourbar} {}", link.label()),
            Failure::LinkTooLong { fourbar, link, .. } => format!("long {fourbar} {}", link.label()),
            Failure::Interference { parts, .. } => format!("interference {} {}", parts[0], parts[1]),
            Failure::Simulation { .. } => "simulation".into(),
            Failure::Weak { part, .. } => format!("strength {part}"),
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::SearchInfeasible { fourbar } => {
                write!(f, "{fourbar} four-bar: the search found no candidate that meets every limit")
            }
            Failure::NotAssembled { hip_rad } => write!(
                f,
                "the linkage does not assemble at hip = {:.2}° (and possibly elsewhere)",
                hip_rad.to_degrees()
            ),
            Failure::JointError { joint, worst_rad, at_hip_rad, bound_rad } => write!(
                f,
                "{}: worst error {:.3}° at hip {:.2}° exceeds max_error {:.3}°",
                joint.name(),
                worst_rad.to_degrees(),
                at_hip_rad.to_degrees(),
                bound_rad.to_degrees()
            ),
            Failure::FourBarNotAssembled { fourbar } => {
                write!(f, "{fourbar} four-bar: does not assemble over the whole stroke")
            }
            Failure::Transmission { fourbar, min_rad, max_rad, bound_rad } => write!(
                f,
                "{fourbar} four-bar: transmission angle {:.2}°–{:.2}° leaves [{:.1}°, {:.1}°]",
                min_rad.to_degrees(),
                max_rad.to_degrees(),
                bound_rad.to_degrees(),
                180.0 - bound_rad.to_degrees()
            ),
            Failure::BranchDefect { fourbar } => {
                write!(f, "{fourbar} four-bar: branch defect (the extended posture is on the other branch)")
            }
            Failure::LinkTooShort { fourbar, link, length_m, bound_m } => write!(
                f,
                "{fourbar} four-bar: {} {:.2} mm is shorter than 3 × pin_diameter = {:.2} mm",
                link.label(),
                length_m * 1e3,
                bound_m * 1e3
            ),
            Failure::LinkTooLong { fourbar, link, length_m, bound_m } => write!(
                f,
                "{fourbar} four-bar: {} {:.2} mm is longer than max_link × d = {:.2} mm",
                link.label(),
                length_m * 1e3,
                bound_m * 1e3
            ),
            Failure::Interference { parts, hip_from_rad, hip_to_rad, depth_m } => write!(
                f,
                "interference: {} and {} from hip {:.2}° to {:.2}°, {:.3} mm into the clearance",
                parts[0],
                parts[1],
                hip_from_rad.to_degrees(),
                hip_to_rad.to_degrees(),
                depth_m * 1e3
            ),
            Failure::Simulation { reason } => {
                write!(f, "the take-off simulation (linkage, every part's mass) failed: {reason}")
            }
            Failure::Weak { part, material, verb, capacity_n, load_n, case, factor, bound, fix } => write!(
                f,
                "{part} ({material}) {verb} at {capacity_n:.0} N; the {case} gives {load_n:.0} N, a factor of {factor:.2} below safety_factor {bound}: {fix}"
            ),
        }
    }
}
