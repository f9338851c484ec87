//! The whole job on one design: synthesis of the three four-bars, then verification.
//!
//! Entry point: [`analyse`]. The exporters and the report read the [`Analysis`].

use crate::design::Design;
use crate::interference::{
    DEFAULT_TOLERANCE_M, Layout, SearchScene, StrokeCheck, check_stroke, linkage_geometry, search_geometry,
};
use crate::linkage::{FourBarName, LegLinkage};
use crate::mass::MassLayout;
use crate::synthesis::{Limits, Outcome, SearchSettings, Synthesised, synthesise};
use crate::takeoff::{Kinematics, Stability, Takeoff, estimate, link_lengths, stability};
use crate::verify::{DEFAULT_SAMPLES, Verification, verify};

/// How the job runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Search settings for each four-bar.
    pub search: SearchSettings,
    /// Hip samples of the verification.
    pub samples: usize,
    /// Accuracy of the whole-stroke interference check, m.
    pub interference_tolerance_m: f64,
    /// Hip samples of the interference penalty inside the search.
    pub search_interference_samples: usize,
    /// Extra clearance the search keeps, m, so that its sampled check errs on the safe side.
    pub search_interference_margin_m: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            search: SearchSettings::default(),
            samples: DEFAULT_SAMPLES,
            interference_tolerance_m: DEFAULT_TOLERANCE_M,
            search_interference_samples: 48,
            search_interference_margin_m: 0.3e-3,
        }
    }
}

/// Why the job could not produce a linkage at all.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PipelineError {
    /// The construction is degenerate for every choice (no candidate could be built).
    #[error("{0} four-bar: no candidate could be constructed (degenerate task)")]
    NoCandidate(&'static str),
}

/// Everything the job found.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// The design.
    pub design: Design,
    /// The synthesised leg.
    pub linkage: LegLinkage,
    /// The search outcome of each four-bar.
    pub outcomes: Vec<Outcome>,
    /// Verification against the gear model.
    pub verification: Verification,
    /// The whole-stroke interference check.
    pub interference: StrokeCheck,
    /// Per four-bar: whether the search had to steer around interference.
    pub interference_steered: [bool; 3],
    /// Take-off estimates and stability.
    pub takeoff: TakeoffAnalysis,
}

/// Take-off estimates of gear model and linkage, massless and massed, and stability.
#[derive(Debug, Clone, PartialEq)]
pub struct TakeoffAnalysis {
    /// Gear model, massless segments (thesis eq. 3.20).
    pub gear: Option<Takeoff>,
    /// Linkage, massless segments.
    pub linkage: Option<Takeoff>,
    /// Gear model with every segment's mass and inertia.
    pub gear_massed: Option<Takeoff>,
    /// Linkage with every part's mass and inertia.
    pub linkage_massed: Option<Takeoff>,
    /// Stability of the linkage at crouch, stand (if given) and extended.
    pub stability: Vec<(&'static str, Stability)>,
    /// The linkage's mass layout.
    pub layout: MassLayout,
}

impl Analysis {
    /// Whether every check passed.
    pub fn passed(&self) -> bool {
        self.failures().is_empty()
    }

    /// Every broken bound, in words.
    pub fn failures(&self) -> Vec<String> {
        let mut f = Vec::new();
        for (o, fb) in self.outcomes.iter().zip(FourBarName::ALL) {
            if !o.feasible {
                f.push(format!(
                    "{} four-bar: the search found no candidate that meets every limit",
                    fb.name()
                ));
            }
        }
        f.extend(self.verification.failures.iter().cloned());
        for i in &self.interference.interference {
            f.push(format!(
                "interference: {} and {} from hip {:.2}° to {:.2}°, {:.3} mm into the clearance",
                i.parts[0],
                i.parts[1],
                i.hip_from_rad.to_degrees(),
                i.hip_to_rad.to_degrees(),
                i.depth_m * 1e3
            ));
        }
        f
    }
}

/// The synthesis limits of one four-bar of a design.
pub fn limits(design: &Design, fb: FourBarName) -> Limits {
    Limits {
        min_link_m: 3.0 * design.fabrication.pin_diameter_m,
        max_link_m: design.linkage.max_link_ratio * fb.ground_length_m(&design.segments),
        min_transmission_rad: design.linkage.min_transmission_rad,
    }
}

/// Synthesises and verifies a design.
pub fn analyse(design: &Design, opts: &Options) -> Result<Analysis, PipelineError> {
    let g = &design.gear;
    let hips: Vec<f64> = (0..=opts.search_interference_samples)
        .map(|k| g.hip_at_fraction(k as f64 / opts.search_interference_samples.max(1) as f64))
        .collect();
    let mut made: [Option<Synthesised>; 3] = [None; 3];
    let mut outcomes = Vec::with_capacity(3);
    let mut steered = [false; 3];
    for fb in FourBarName::ALL {
        let task = fb.task(&design.segments, g);
        let lim = limits(design, fb);
        let mut o = synthesise(&task, &lim, &opts.search, &|_: &Synthesised| 0.0)
            .ok_or(PipelineError::NoCandidate(fb.name()))?;
        if design.linkage.interference_in_search {
            let mut present = made.map(|m| m.is_some());
            present[fb.index()] = true;
            let base: Vec<_> = hips.iter().filter_map(|&h| search_geometry(design, &made, h)).collect();
            let scene =
                SearchScene::new(Layout::new(design, present), fb, base, opts.search_interference_margin_m);
            let extra = |s: &Synthesised| scene.violation(design, s) / task.d_m;
            if extra(&o.best) > 0.0 {
                steered[fb.index()] = true;
                let o2 = synthesise(&task, &lim, &opts.search, &extra)
                    .ok_or(PipelineError::NoCandidate(fb.name()))?;
                // Keep the steered result unless it found nothing better than the original.
                if o2.feasible || !o.feasible {
                    o = o2;
                } else {
                    o.feasible = false;
                }
            }
        }
        made[fb.index()] = Some(o.best);
        outcomes.push(o);
    }
    let linkage = LegLinkage {
        segments: design.segments,
        gear: design.gear,
        fourbars: [outcomes[0].best, outcomes[1].best, outcomes[2].best],
    };
    let verification = verify(design, &linkage, opts.samples);
    let layout = Layout::new(design, [true; 3]);
    let interference = check_stroke(
        &layout,
        g.crouch.hip_rad,
        g.extended.hip_rad,
        &|h| linkage_geometry(&linkage, h),
        opts.interference_tolerance_m,
    );
    let takeoff = takeoff_analysis(design, &linkage);
    Ok(Analysis {
        design: design.clone(),
        linkage,
        outcomes,
        verification,
        interference,
        interference_steered: steered,
        takeoff,
    })
}

/// Take-off estimates and stability of a synthesised leg.
pub fn takeoff_analysis(design: &Design, linkage: &LegLinkage) -> TakeoffAnalysis {
    let gear_layout = MassLayout::for_gear(design);
    let layout = MassLayout::for_linkage(design, link_lengths(linkage));
    let lk = Kinematics::Linkage(linkage);
    let mut postures = vec![("crouch", design.gear.crouch)];
    if let Some(s) = design.stand {
        postures.push(("stand", s));
    }
    postures.push(("extended", design.gear.extended));
    TakeoffAnalysis {
        gear: estimate(design, Kinematics::Gear, &gear_layout, false),
        linkage: estimate(design, lk, &layout, false),
        gear_massed: estimate(design, Kinematics::Gear, &gear_layout, true),
        linkage_massed: estimate(design, lk, &layout, true),
        stability: postures
            .into_iter()
            .filter_map(|(n, p)| stability(design, linkage, &layout, &p).map(|s| (n, s)))
            .collect(),
        layout,
    }
}
