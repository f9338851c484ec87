//! Verification of the synthesised leg against the gear model (docs/synthesis.md#verification).
//!
//! The hip is swept from crouch to extended; at each sample the three four-bars are
//! solved in series ([`LegLinkage::solve`]) and every joint is compared with the gear
//! model. Per joint: the ideal ratio, the worst error and where, the RMS error, the
//! error at the stand posture and the range of the instantaneous ratio dθ_i/dθ_hip; for
//! the leg, the largest distance between the Cg of the linkage and of the gear model.
//! Per four-bar: the exact transmission-angle range and the link lengths, against the
//! design's limits.
//!
//! Entry point: [`verify`].

use crate::design::Design;
use crate::failure::{Failure, Link};
use crate::kinematics::LegLinkage;
use crate::kinematics::{FOURBARS, FourBarName, FourBarSpec};
use crate::kinematics::{Joint, pose};
use crate::synthesis::Limits;

/// Default number of hip samples (docs/synthesis.md#verification asks for at least 200).
pub const DEFAULT_SAMPLES: usize = 2000;

/// One driven joint against the gear model.
#[derive(Debug, Clone, PartialEq)]
pub struct JointCheck {
    /// The joint.
    pub joint: Joint,
    /// R_i of the gear model.
    pub ideal_ratio: f64,
    /// Largest |θ_linkage − θ_gear|, rad.
    pub worst_error_rad: f64,
    /// The hip angle where it occurs, rad.
    pub worst_at_hip_rad: f64,
    /// RMS of the error over the samples, rad.
    pub rms_error_rad: f64,
    /// θ_linkage − θ_design at the stand posture's hip angle, rad (against the stand
    /// posture as given, so an off-gear stand shows here).
    pub stand_error_rad: Option<f64>,
    /// Smallest instantaneous ratio dθ_i/dθ_hip over the stroke.
    pub ratio_min: f64,
    /// Largest.
    pub ratio_max: f64,
}

/// One four-bar against the limits.
#[derive(Debug, Clone, PartialEq)]
pub struct FourBarCheck {
    /// Which.
    pub name: FourBarName,
    /// Exact μ range over the stroke, rad (`None` when it fails to assemble).
    pub mu_range_rad: Option<(f64, f64)>,
}

/// The verification of one leg.
#[derive(Debug, Clone, PartialEq)]
pub struct Verification {
    /// Hip samples used (plus the stand posture).
    pub samples: usize,
    /// knee, ankle, tmt.
    pub joints: Vec<JointCheck>,
    /// knee, ankle, tmt.
    pub fourbars: Vec<FourBarCheck>,
    /// Largest Cg distance between linkage and gear model, m.
    pub cg_deviation_m: f64,
    /// Where, rad of hip.
    pub cg_deviation_at_hip_rad: f64,
    /// Largest deviation of the body's pitch from the gear model's, rad.
    pub pitch_deviation_rad: f64,
    /// The instantaneous ratios dθ/dθ_hip of knee, ankle and tmt at the extended
    /// posture, against the gear model's: linkage / gear − 1 (`None` where it does not
    /// assemble there). All zero: the toe-flat take-off vector is the gear model's.
    pub extended_rate_errors: Option<[f64; 3]>,
    /// The hip angle where it is largest, rad.
    pub pitch_deviation_at_hip_rad: f64,
    /// Each broken bound.
    pub failures: Vec<Failure>,
}

impl Verification {
    /// Whether every bound holds.
    pub fn passed(&self) -> bool {
        self.failures.is_empty()
    }
}

/// The synthesis limits of one four-bar of a design.
pub fn limits(design: &Design, spec: &FourBarSpec) -> Limits {
    design.fourbar(spec).limits
}

/// Sweeps the hip over `samples` intervals from crouch to extended (plus the stand
/// posture) and checks the leg against the design's bounds.
pub fn verify(design: &Design, leg: &LegLinkage, samples: usize) -> Verification {
    let n = samples.max(200);
    let g = &design.gear;
    let lim = &design.linkage;
    let mut failures = Vec::new();

    let mut worst = [0.0_f64; 3];
    let mut worst_at = [g.crouch.hip_rad; 3];
    let mut sum_sq = [0.0_f64; 3];
    let mut rmin = [f64::INFINITY; 3];
    let mut rmax = [f64::NEG_INFINITY; 3];
    let mut cg_dev = 0.0_f64;
    let mut cg_at = g.crouch.hip_rad;
    let (mut pitch_dev, mut pitch_at) = (0.0_f64, g.crouch.hip_rad);
    let mut failed_at: Option<f64> = None;
    let mut count = 0usize;
    for k in 0..=n {
        let hip = g.hip_at_fraction(k as f64 / n as f64);
        let Some(st) = leg.solve(hip) else {
            failed_at.get_or_insert(hip);
            continue;
        };
        count += 1;
        let ideal = g.posture_at(hip);
        for (i, j) in Joint::DRIVEN.into_iter().enumerate() {
            let e = st.posture.get(j) - ideal.get(j);
            sum_sq[i] += e * e;
            if e.abs() > worst[i] {
                worst[i] = e.abs();
                worst_at[i] = hip;
            }
            rmin[i] = rmin[i].min(st.rates[i]);
            rmax[i] = rmax[i].max(st.rates[i]);
        }
        let (pl, pg) = (pose(&design.segments, &st.posture), pose(&design.segments, &ideal));
        let d = (pl.cg - pg.cg).norm();
        if d > cg_dev {
            cg_dev = d;
            cg_at = hip;
        }
        // The body's pitch: e_tmt − e_ankle + e_knee of the joint errors.
        let b = crate::numeric::wrap_pi(pl.dir.body_rad - pg.dir.body_rad).abs();
        if b > pitch_dev {
            pitch_dev = b;
            pitch_at = hip;
        }
    }
    if let Some(h) = failed_at {
        failures.push(Failure::NotAssembled { hip_rad: h });
    }

    let stand = design.stand.and_then(|sp| leg.solve(sp.hip_rad).map(|st| (sp, st)));
    let joints: Vec<JointCheck> = Joint::DRIVEN
        .into_iter()
        .enumerate()
        .map(|(i, j)| JointCheck {
            joint: j,
            ideal_ratio: g.ratio(j),
            worst_error_rad: worst[i],
            worst_at_hip_rad: worst_at[i],
            rms_error_rad: (sum_sq[i] / count.max(1) as f64).sqrt(),
            stand_error_rad: stand.map(|(sp, st)| st.posture.get(j) - sp.get(j)),
            ratio_min: rmin[i],
            ratio_max: rmax[i],
        })
        .collect();
    for jc in &joints {
        if jc.worst_error_rad > lim.max_error_rad {
            failures.push(Failure::JointError {
                joint: jc.joint,
                worst_rad: jc.worst_error_rad,
                at_hip_rad: jc.worst_at_hip_rad,
                bound_rad: lim.max_error_rad,
            });
        }
    }

    let min_link = 3.0 * design.fabrication.pin_diameter_m;
    let fourbars: Vec<FourBarCheck> = FOURBARS
        .iter()
        .map(|spec| {
            let fb = spec.name;
            let s = &leg.fourbars[fb.index()];
            let mu = s.transmission_range();
            let m = lim.min_transmission_rad;
            match mu {
                None => failures.push(Failure::FourBarNotAssembled { fourbar: fb }),
                Some((lo, hi)) => {
                    // A hair of slack for the search's boundary optimum.
                    let tol = 1e-9;
                    if lo < m - tol || hi > std::f64::consts::PI - m + tol {
                        failures.push(Failure::Transmission {
                            fourbar: fb,
                            min_rad: lo,
                            max_rad: hi,
                            bound_rad: m,
                        });
                    }
                }
            }
            if s.branch_defect {
                failures.push(Failure::BranchDefect { fourbar: fb });
            }
            let max_link = lim.max_link_ratio * s.task.d_m;
            for (link, x) in [
                (Link::InputHorn, s.fourbar.a_m),
                (Link::OutputHorn, s.fourbar.b_m),
                (Link::Coupler, s.fourbar.c_m),
            ] {
                if x < min_link * (1.0 - 1e-9) {
                    failures.push(Failure::LinkTooShort {
                        fourbar: fb,
                        link,
                        length_m: x,
                        bound_m: min_link,
                    });
                }
                if x > max_link * (1.0 + 1e-9) {
                    failures.push(Failure::LinkTooLong { fourbar: fb, link, length_m: x, bound_m: max_link });
                }
            }
            FourBarCheck { name: fb, mu_range_rad: mu }
        })
        .collect();

    Verification {
        samples: n,
        joints,
        fourbars,
        cg_deviation_m: cg_dev,
        cg_deviation_at_hip_rad: cg_at,
        pitch_deviation_rad: pitch_dev,
        pitch_deviation_at_hip_rad: pitch_at,
        extended_rate_errors: leg.solve(g.extended.hip_rad).map(|st| {
            let r = g.ratios();
            [0, 1, 2].map(|i| st.rates[i] / r[i] - 1.0)
        }),
        failures,
    }
}
