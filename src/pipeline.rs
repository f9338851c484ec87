//! The whole job on one design: synthesis of the three four-bars, then verification.
//!
//! Entry point: [`analyse`]. The exporters and the report read the [`Analysis`].

use crate::design::Design;
use crate::interference::{
    DEFAULT_TOLERANCE_M, Layout, SearchScene, StrokeCheck, check_stroke, linkage_geometry, search_geometry,
};
use crate::linkage::{FourBarName, LegLinkage};
use crate::mass::MassLayout;
use crate::synthesis::{Limits, Outcome, Schedule, SearchSettings, Synthesised, synthesise_seeded};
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
            search_interference_samples: 24,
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

/// One try of the joint search: four-bars that fail, worst error, outcomes, steered.
type Attempt = (usize, f64, [Option<Outcome>; 3], [bool; 3]);

/// How many of the knee four-bar's distinct optima the joint search tries (see [`analyse`]).
pub const MAX_KNEE_TRIES: usize = 3;

/// The search's sampled interference scene for four-bar `fb` against the four-bars `made`.
fn scene_for(
    design: &Design,
    fb: FourBarName,
    made: &[Option<Synthesised>; 3],
    opts: &Options,
    hips: &[f64],
) -> SearchScene {
    let mut present = made.map(|m| m.is_some());
    present[fb.index()] = true;
    let base: Vec<_> = hips.iter().filter_map(|&h| search_geometry(design, made, h)).collect();
    SearchScene::new(Layout::new(design, present), fb, base, opts.search_interference_margin_m)
}

/// Whether a candidate is clear of the leg and the four-bars `made` in the sampled check.
fn candidate_clear(
    design: &Design,
    fb: FourBarName,
    made: &[Option<Synthesised>; 3],
    s: &Synthesised,
    opts: &Options,
    hips: &[f64],
) -> bool {
    !design.linkage.interference_in_search
        || scene_for(design, fb, made, opts, hips).violation(design, s) == 0.0
}

/// The input four-bar `fb` really gets from the four-bars upstream of it (made), and the
/// output the gear model wants, over the stroke; `None` for the knee four-bar (driven by
/// the hip itself) or when an upstream four-bar is missing or fails to assemble.
fn schedule_for(
    design: &Design,
    fb: FourBarName,
    made: &[Option<Synthesised>; 3],
    search: &SearchSettings,
) -> Option<Schedule> {
    let upstream: &[FourBarName] = match fb {
        FourBarName::Knee => return None,
        FourBarName::Ankle => &[FourBarName::Knee],
        FourBarName::Tmt => &[FourBarName::Knee, FourBarName::Ankle],
    };
    let ups: Vec<(FourBarName, Synthesised)> =
        upstream.iter().map(|u| made[u.index()].map(|s| (*u, s))).collect::<Option<_>>()?;
    let g = &design.gear;
    let c = g.crouch;
    let at = |f: f64| {
        let hip = g.hip_at_fraction(f);
        let mut posture = c;
        posture.hip_rad = hip;
        for (up, s) in &ups {
            let phi = s.phi1_rad + up.sign() * (posture.get(up.input()) - c.get(up.input()));
            let psi = s.psi(phi)?;
            posture.set(up.output(), c.get(up.output()) + up.sign() * (psi - s.psi1_rad));
        }
        let dphi = fb.sign() * (posture.get(fb.input()) - c.get(fb.input()));
        let dpsi = fb.sign() * (g.posture_at(hip).get(fb.output()) - c.get(fb.output()));
        Some((dphi, dpsi))
    };
    Schedule::from_fn(at, &[search.coarse_samples, search.fine_samples, search.final_samples])
}

/// One four-bar: the unconstrained search, then, if its optimum interferes with the leg
/// or the four-bars `made`, a search steered clear of it (seeded with that optimum).
/// Returns the outcome and whether it was steered.
fn make_fourbar(
    design: &Design,
    fb: FourBarName,
    made: &[Option<Synthesised>; 3],
    opts: &Options,
    hips: &[f64],
) -> Result<(Outcome, bool), PipelineError> {
    let task = fb.task(&design.segments, &design.gear);
    let lim = limits(design, fb);
    let sched = if design.linkage.in_series { schedule_for(design, fb, made, &opts.search) } else { None };
    let o = synthesise_seeded(&task, &lim, &opts.search, &|_: &Synthesised| 0.0, &[], sched.as_ref())
        .ok_or(PipelineError::NoCandidate(fb.name()))?;
    if !design.linkage.interference_in_search {
        return Ok((o, false));
    }
    let scene = scene_for(design, fb, made, opts, hips);
    let extra = |s: &Synthesised| scene.violation(design, s) / task.d_m;
    if extra(&o.best) == 0.0 {
        return Ok((o, false));
    }
    let o2 =
        synthesise_seeded(&task, &lim, &opts.search.constrained(), &extra, &[o.best.choice], sched.as_ref())
            .ok_or(PipelineError::NoCandidate(fb.name()))?;
    Ok((if o2.feasible || !o.feasible { o2 } else { Outcome { feasible: false, ..o } }, true))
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
    // The knee four-bar first; the ankle and tmt four-bars are made against it (the
    // knee and tmt share a layer). The knee has mirror-image optima of equal error, and
    // the one the search happens to rank first can leave the tmt no room: then its next
    // distinct optima are tried (at most MAX_KNEE_TRIES in all), and the first
    // combination that is clean wins; if none is, the least bad.
    let knee = make_fourbar(design, FourBarName::Knee, &[None; 3], opts, &hips)?;
    let mut knee_options = vec![(knee.0.clone(), knee.1)];
    for (e, alt) in &knee.0.alternatives {
        if knee_options.len() >= MAX_KNEE_TRIES {
            break;
        }
        // An alternative as good as the best (to 2 %) that is itself clear of the leg.
        if *e <= knee.0.worst_error_rad * 1.02 + 1e-6
            && candidate_clear(design, FourBarName::Knee, &[None; 3], alt, opts, &hips)
        {
            let mut o = knee.0.clone();
            o.best = *alt;
            o.worst_error_rad = *e;
            knee_options.push((o, knee.1));
        }
    }
    // (four-bars that fail, worst error, outcomes, steered)
    let mut best_attempt: Option<Attempt> = None;
    // Made alone (not in series), the ankle four-bar meets the knee's parts only when they
    // share a layer: otherwise it is the same for every knee option.
    let layers = design.linkage.layers;
    let ankle_alone = if layers[1] != layers[0] && !design.linkage.in_series {
        Some(make_fourbar(design, FourBarName::Ankle, &[None; 3], opts, &hips)?)
    } else {
        None
    };
    for (ko, ksteer) in knee_options {
        let mut made: [Option<Synthesised>; 3] = [Some(ko.best), None, None];
        let mut outcomes: [Option<Outcome>; 3] = [Some(ko), None, None];
        let mut steered = [ksteer, false, false];
        for fb in [FourBarName::Ankle, FourBarName::Tmt] {
            let (o, st) = match (&ankle_alone, fb) {
                (Some(a), FourBarName::Ankle) => a.clone(),
                _ => make_fourbar(design, fb, &made, opts, &hips)?,
            };
            made[fb.index()] = Some(o.best);
            steered[fb.index()] = st;
            outcomes[fb.index()] = Some(o);
        }
        let outs: Vec<&Outcome> = outcomes.iter().flatten().collect();
        let bad =
            outs.iter().filter(|o| !o.feasible || o.worst_error_rad > design.linkage.max_error_rad).count();
        let worst = outs.iter().map(|o| o.worst_error_rad).fold(0.0, f64::max);
        let better = best_attempt.as_ref().is_none_or(|(b, w, _, _)| bad < *b || (bad == *b && worst < *w));
        if better {
            best_attempt = Some((bad, worst, outcomes, steered));
        }
        if bad == 0 {
            break;
        }
    }
    let (_, _, outcomes, steered) = best_attempt.expect("at least one attempt");
    let outcomes: Vec<Outcome> = outcomes.into_iter().map(|o| o.expect("every four-bar is made")).collect();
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
