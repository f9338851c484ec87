//! The whole job on one design: synthesis of the three four-bars, then verification.
//!
//! Entry point: [`analyse`]. The exporters and the report read the [`Analysis`].
//! [`search`] stops short of the analysis, at the leg and the checks that rank it (a
//! sweep's point). For trying other legs of one design (a sweep's warm starts): [`Candidate`] (a leg
//! with the checks that rank it, [`LegRank`]), made from given four-bars
//! ([`Candidate::of_linkage`]) or searched locally from given starts ([`search_from`]).

use crate::design::Design;
use crate::failure::Failure;
pub use crate::interference::plate_stack;
use crate::interference::{DEFAULT_TOLERANCE_M, Layout, SearchScene, StrokeCheck, search_geometry};
use crate::jump::JumpError;
use crate::kinematics::Joint;
use crate::kinematics::{FOURBARS, FourBarSpec};
use crate::kinematics::{LegLinkage, series_posture};
use crate::objective::{RefineSettings, Refined, refine};
use crate::parts::Parts;
use crate::stack::Stack;
use crate::synthesis::{
    ALTERNATIVES_WITHIN, Choice, Effort, Limits, Outcome, Schedule, SearchSettings, Synthesised, Task,
    polish_seeded, synthesise_seeded, violation,
};
use crate::takeoff::{Kinematics, Stability, Takeoff, estimate, estimate_at, stability};
use crate::verify::{DEFAULT_SAMPLES, Verification, verify};
use rayon::prelude::*;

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
    /// The leg-level search of the objectives other than `joints`.
    pub refine: RefineSettings,
}

impl Options {
    /// The default options with the searches of `effort`: the four-bars' and the
    /// leg-level one's.
    pub fn with_effort(effort: Effort) -> Options {
        let refine = match effort {
            Effort::Full => RefineSettings::default(),
            Effort::Quick => RefineSettings::quick(),
        };
        Options { search: effort.settings(), refine, ..Options::default() }
    }
}

impl Default for Options {
    fn default() -> Self {
        Options {
            search: SearchSettings::default(),
            samples: DEFAULT_SAMPLES,
            interference_tolerance_m: DEFAULT_TOLERANCE_M,
            search_interference_samples: crate::interference::SEARCH_SAMPLES,
            search_interference_margin_m: crate::interference::SEARCH_MARGIN_M,
            refine: RefineSettings::default(),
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
    /// The search settings the leg was found with.
    pub search: SearchSettings,
    /// The synthesised leg.
    pub linkage: LegLinkage,
    /// The search outcome of each four-bar.
    pub outcomes: Vec<Outcome>,
    /// Verification against the gear model.
    pub verification: Verification,
    /// The leg as plates in layers.
    pub stack: Stack,
    /// Its bill of materials.
    pub bom: crate::bom::Bom,
    /// The whole-stroke interference check of the stack's plates.
    pub interference: StrokeCheck,
    /// Per four-bar: whether the search had to steer around interference.
    pub interference_steered: [bool; 3],
    /// Take-off estimates and stability.
    pub takeoff: TakeoffAnalysis,
    /// The linkage along the stroke.
    pub path: StrokePath,
    /// The joints' errors and the transmission angles along the stroke, finely sampled.
    pub error_curves: ErrorCurves,
    /// The simulated take-off.
    pub jump: JumpAnalysis,
    /// The leg-level search, for an objective other than `joints`.
    pub refined: Option<Refined>,
    /// The pins' loads in every load case ([`crate::loads`]), from the massed linkage's
    /// jump; `None` where it could not be simulated or the linkage is at a dead point.
    pub loads: Option<crate::loads::PinLoads>,
    /// The strength check of every part and pin under those loads ([`crate::strength`]);
    /// `None` where there are no loads or the material's strength is not known.
    pub strength: Option<crate::strength::Strength>,
}

/// A candidate's massed take-off and landing and its strength check ([`Candidate::massed`]).
#[derive(Debug, Clone)]
pub struct MassedRuns {
    /// The take-off.
    pub jump: Result<JumpRun, JumpError>,
    /// The landing.
    pub landing: Result<crate::jump::landing::Landing, JumpError>,
    /// The strength check, where there are loads and a material.
    pub strength: Option<crate::strength::Strength>,
}

/// The simulated take-off of gear model and linkage, massless and massed (the same four
/// as [`TakeoffAnalysis`]), at the design's hold or the one solved for its target angle.
/// Each is the run, or why it could not be made.
#[derive(Debug, Clone, PartialEq)]
pub struct JumpAnalysis {
    /// Gear model, only the body massive (the leg's mass joins at the transition).
    pub gear: Result<JumpRun, JumpError>,
    /// Gear model, every segment massive.
    pub gear_massed: Result<JumpRun, JumpError>,
    /// Linkage, only the body massive.
    pub linkage: Result<JumpRun, JumpError>,
    /// Linkage, every part massive.
    pub linkage_massed: Result<JumpRun, JumpError>,
    /// The landing of the linkage with every part's mass (`[landing]`, docs/landing.md).
    pub landing: Result<crate::jump::landing::Landing, JumpError>,
}

/// One simulated take-off and, with `[jump] target_angle_deg`, how its hold was found.
#[derive(Debug, Clone, PartialEq)]
pub struct JumpRun {
    /// The simulation.
    pub jump: crate::jump::Jump,
    /// The hold solved for the target angle, s, when one was asked for and found.
    pub solved_delay_s: Option<f64>,
    /// Why no hold reaches the target angle, when none does.
    pub unreachable: Option<String>,
}

impl JumpAnalysis {
    /// The four runs with their names, as in report.json.
    pub fn named(&self) -> [(&'static str, &Result<JumpRun, JumpError>); 4] {
        [
            ("gear", &self.gear),
            ("gear_massed", &self.gear_massed),
            ("linkage", &self.linkage),
            ("linkage_massed", &self.linkage_massed),
        ]
    }
}

impl JumpAnalysis {
    /// The hold at the crouch of the take-off the outputs report (the linkage with every
    /// part's mass), s: the one solved for `[jump] target_angle_deg` when one was found,
    /// else `[jump] delay_s`. The MJCF carries it, so that a simulator reproduces that
    /// take-off as written.
    pub fn hold_s(&self, design: &Design) -> f64 {
        match &self.linkage_massed {
            Ok(run) => run.solved_delay_s.unwrap_or(run.jump.delay_s),
            Err(_) => design.jump.delay_s,
        }
    }
}

/// Simulates the take-off of gear model and linkage, massless and massed.
pub fn jump_analysis(design: &Design, linkage: &LegLinkage) -> JumpAnalysis {
    jump_analysis_with(design, linkage, None)
}

/// [`jump_analysis`] with the massed linkage's take-off and landing made already, when
/// they are.
fn jump_analysis_with(design: &Design, linkage: &LegLinkage, made: Option<MassedPair<'_>>) -> JumpAnalysis {
    use crate::jump::Model;
    let run = |model: Model, massed: bool| jump_run(design, model, massed);
    let lk = Model::Linkage(linkage);
    // The massed linkage's take-off and landing share its table.
    let massed = || match made {
        Some((jump, landing)) => (jump.clone(), landing.clone()),
        None => massed_runs(design, linkage),
    };
    // Five independent simulations, side by side.
    let ((gear, gear_massed), (linkage, (linkage_massed, landing))) = rayon::join(
        || rayon::join(|| run(Model::Gear, false), || run(Model::Gear, true)),
        || rayon::join(|| run(lk, false), massed),
    );
    JumpAnalysis { gear, gear_massed, linkage, linkage_massed, landing }
}

/// A massed take-off and landing, made already.
type MassedPair<'a> = (&'a Result<JumpRun, JumpError>, &'a Result<crate::jump::landing::Landing, JumpError>);

/// The massed linkage's take-off and landing, side by side on one table.
pub fn massed_runs(
    design: &Design,
    linkage: &LegLinkage,
) -> (Result<JumpRun, JumpError>, Result<crate::jump::landing::Landing, JumpError>) {
    match crate::jump::Table::new(design, crate::jump::Model::Linkage(linkage), true) {
        Some(t) => rayon::join(
            || jump_run_on(design, &t),
            || crate::jump::landing::land(design, &t, &design.landing),
        ),
        None => (Err(JumpError::NoTable), Err(JumpError::NoTable)),
    }
}

/// The pins' loads and the strength check of a linkage from its massed take-off and
/// landing ([`crate::loads`], [`crate::strength`]).
pub fn loads_and_strength(
    design: &Design,
    linkage: &LegLinkage,
    jump: &Result<JumpRun, JumpError>,
    landing: &Result<crate::jump::landing::Landing, JumpError>,
) -> (Option<crate::loads::PinLoads>, Option<crate::strength::Strength>) {
    let loads = jump.as_ref().ok().and_then(|run| {
        crate::loads::pin_loads(
            design,
            linkage,
            &run.jump,
            landing.as_ref().ok(),
            design.actuator.stop_stiffness_nm_per_rad,
        )
    });
    let strength = loads.as_ref().and_then(|l| crate::strength::check(design, linkage, l));
    (loads, strength)
}

/// One simulated take-off of a model, massless or massed, at the design's hold or the
/// one solved for its target angle; the error says why it cannot be simulated.
fn jump_run(design: &Design, model: crate::jump::Model, massed: bool) -> Result<JumpRun, JumpError> {
    let table = crate::jump::Table::new(design, model, massed).ok_or(JumpError::NoTable)?;
    jump_run_on(design, &table)
}

/// [`jump_run`] on a table already made.
fn jump_run_on(design: &Design, table: &crate::jump::Table) -> Result<JumpRun, JumpError> {
    use crate::jump::{DelaySolve, Settings, simulate, solve_delay};
    let settings = Settings::of(design);
    match design.jump.target_angle_rad {
        Some(target) => match solve_delay(design, table, target)? {
            DelaySolve::Found(d, j) => Ok(JumpRun { jump: *j, solved_delay_s: Some(d), unreachable: None }),
            DelaySolve::Unreachable(why) => {
                let jump = simulate(design, table, &settings)?;
                Ok(JumpRun { jump, solved_delay_s: None, unreachable: Some(why) })
            }
        },
        None => {
            Ok(JumpRun { jump: simulate(design, table, &settings)?, solved_delay_s: None, unreachable: None })
        }
    }
}

/// Points along the stroke at which [`StrokePath`] is sampled (intervals).
pub const PATH_INTERVALS: usize = 200;

/// The linkage along the stroke, [`PATH_INTERVALS`] + 1 hip angles from the crouch
/// (where it assembles): joint angles, the URDF's coupler joints, and the body speed of
/// the massed linkage estimate when the hip reaches each angle.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StrokePath {
    /// Hip angles, rad.
    pub hip_rad: Vec<f64>,
    /// knee, ankle, tmt angles, rad.
    pub joints_rad: [Vec<f64>; 3],
    /// Positions of the coupler joints (coupler angle to its input segment, continued
    /// from the crouch), rad.
    pub coupler_joints_rad: [Vec<f64>; 3],
    /// Body speed of the massed linkage estimate, m/s.
    pub body_speed_massed_mps: Vec<Option<f64>>,
    /// Transmission angle of each four-bar (knee, ankle, tmt), rad.
    pub mu_rad: [Vec<f64>; 3],
    /// The linkage's pose at each hip angle (joints, Cg, pins), in the leg frame.
    pub poses: Vec<crate::kinematics::WorldPose>,
    /// The closest checked pair of parts (the ground included) at each hip angle: the
    /// two names and their signed distance, m; `None` where the parts cannot be placed.
    pub closest: Vec<Option<([String; 2], f64)>>,
}

/// Intervals of [`ErrorCurves`]: the error plot's resolution.
pub const ERROR_CURVE_INTERVALS: usize = 400;

/// Each joint's error against the gear model and each four-bar's transmission angle at
/// [`ERROR_CURVE_INTERVALS`] + 1 hip angles from the crouch (where the linkage
/// assembles): the curves of error.svg.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ErrorCurves {
    /// Hip angles, rad.
    pub hip_rad: Vec<f64>,
    /// knee, ankle, tmt: linkage less gear model, rad.
    pub error_rad: [Vec<f64>; 3],
    /// knee, ankle, tmt four-bars' transmission angle μ, rad.
    pub mu_rad: [Vec<f64>; 3],
}

/// The error curves of a leg ([`ErrorCurves`]).
pub fn error_curves(design: &Design, linkage: &LegLinkage) -> ErrorCurves {
    let mut c = ErrorCurves::default();
    let n = ERROR_CURVE_INTERVALS;
    for k in 0..=n {
        let h = design.gear.hip_at_fraction(k as f64 / n as f64);
        let Some(st) = linkage.solve(h) else { continue };
        let ideal = design.gear.posture_at(h);
        c.hip_rad.push(h);
        for (i, j) in Joint::DRIVEN.into_iter().enumerate() {
            c.error_rad[i].push(st.posture.get(j) - ideal.get(j));
            c.mu_rad[i].push(st.fourbars[i].mu_rad);
        }
    }
    c
}

/// Take-off estimates of gear model and linkage, massless and massed, and stability.
#[derive(Debug, Clone, PartialEq)]
pub struct TakeoffAnalysis {
    /// The hip spring every simulation and robot description uses, N·m/rad
    /// ([`crate::design::Design::hip_spring_nm_per_rad`]); `None`: the design gives none.
    pub spring_nm_per_rad: Option<f64>,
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
    /// The linkage's parts.
    pub layout: Parts,
    /// The gear model's parts (its segments and body, no linkage).
    pub gear_layout: Parts,
}

/// How two legs of one design compare ([`Candidate::rank`]): the one with fewer
/// interferences over the stroke first (none is best), then the one nearer to meeting
/// the limits (0 when it meets them), then the smaller worst joint error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegRank {
    /// Interferences over the stroke (pairs of parts, each over a run of hip angles).
    pub interferences: usize,
    /// How far the four-bars are from the design's limits (link lengths, transmission
    /// angle), summed ([`crate::synthesis::violation`]): 0 when they meet them all.
    pub limit_violation: f64,
    /// The largest of the joints' worst errors, rad.
    pub worst_joint_error_rad: f64,
}

impl LegRank {
    /// Whether this leg is better than `other`: fewer interferences; else as many and
    /// nearer the limits by more than `by`; else as near and with a worst joint error
    /// smaller by more than `by` (rad). (`by` = 0: better at all.)
    pub fn better_than(&self, other: &LegRank, by: f64) -> bool {
        if self.interferences != other.interferences {
            return self.interferences < other.interferences;
        }
        if self.limit_violation != other.limit_violation {
            return self.limit_violation < other.limit_violation - by;
        }
        self.worst_joint_error_rad < other.worst_joint_error_rad - by
    }

    /// The rank of the leg of `fourbars` in `design`, from its verification and its
    /// whole-stroke interference check.
    fn of(design: &Design, fourbars: &[Synthesised; 3], v: &Verification, i: &StrokeCheck) -> LegRank {
        let nan_high = |e: f64| if e.is_nan() { f64::INFINITY } else { e };
        LegRank {
            interferences: i.interference.len(),
            limit_violation: fourbars
                .iter()
                .zip(&FOURBARS)
                .map(|(s, spec)| {
                    crate::synthesis::violation(s, &design.fourbar(spec).limits).unwrap_or(f64::INFINITY)
                })
                .sum(),
            worst_joint_error_rad: v.joints.iter().map(|j| nan_high(j.worst_error_rad)).fold(0.0, f64::max),
        }
    }

    /// Whether the four-bars meet every limit.
    pub fn within_limits(&self) -> bool {
        self.limit_violation == 0.0
    }
}

impl Analysis {
    /// Whether every check passed.
    pub fn passed(&self) -> bool {
        self.failures().is_empty()
    }

    /// Every broken bound.
    pub fn failures(&self) -> Vec<Failure> {
        let mut f = failures(&self.outcomes, &self.verification, &self.interference);
        f.extend(simulation_failure(&self.jump.linkage_massed));
        if let Some(s) = &self.strength {
            f.extend(s.failures(&self.design));
        }
        f
    }

    /// What is worth telling the designer that breaks no check: the design's own warnings,
    /// then what the analysis found (figures that could not be computed, take-offs that
    /// could not be simulated or that leave the ground moving down).
    pub fn warnings(&self) -> Vec<String> {
        let mut w = self.design.warnings.clone();
        // A pinned plate's hole wants at least its own diameter of wall to the edge.
        let fab = &self.design.fabrication;
        let hole_m = fab.pin_diameter_m + fab.pin_fit_m - fab.kerf_m;
        let wall_m = (fab.link_width_m - hole_m) / 2.0;
        if wall_m < hole_m {
            w.push(format!(
                "the holes' walls are {:.2} mm, {:.2} × the hole's Ø{:.2} (link_width {:.1} mm): pinned plates usually want a wall of 1 to 2 hole diameters; fabrication.link_width = {:.1} gives one diameter",
                wall_m * 1e3,
                wall_m / hole_m,
                hole_m * 1e3,
                fab.link_width_m * 1e3,
                (3.0 * hole_m * 1e3 * 10.0).ceil() / 10.0
            ));
        }
        if let Some(e) = Effort::of(&self.search).filter(|e| *e != Effort::Full) {
            w.push(format!(
                "a {} search found this leg: the full search may find a better one; run without --effort before you fabricate",
                e.name()
            ));
        }
        for c in self.interference.clearances.iter().filter(|c| !c.min_m.is_finite()) {
            w.push(format!(
                "{} × {}: no distance was measured over the stroke (the part is exempt along its whole length at its pin, or could not be placed)",
                c.parts[0], c.parts[1]
            ));
        }
        if let Some(k) = self.takeoff.spring_nm_per_rad {
            let t = &self.takeoff;
            let missing: Vec<&str> = [
                ("gear", &t.gear),
                ("linkage", &t.linkage),
                ("gear, massed", &t.gear_massed),
                ("linkage, massed", &t.linkage_massed),
            ]
            .into_iter()
            .filter_map(|(n, e)| e.is_none().then_some(n))
            .collect();
            if !missing.is_empty() {
                w.push(format!(
                    "no toe-flat take-off estimate for {}: the spring ({k:.3e} N·m/rad) cannot drive the leg from the crouch to the extended posture against gravity",
                    missing.join("; ")
                ));
            }
        }
        let p = &self.path;
        if let Some(k) = p.body_speed_massed_mps.iter().position(Option::is_none) {
            w.push(format!(
                "the stroke's massed body speeds stop at hip {:.2}°: from there on the spring cannot drive the leg against gravity",
                p.hip_rad[k].to_degrees()
            ));
        }
        // The toe-flat estimate against the simulation, where the design rests on the
        // estimate: the spring sized for a target speed by it, or the objective `takeoff`.
        let relies = if self.design.actuator.spring_nm_per_rad.is_none()
            && self.design.actuator.target_takeoff_speed_mps.is_some()
        {
            Some("the spring is sized for target_takeoff_speed by it")
        } else if self.design.linkage.objective == crate::design::Objective::Takeoff {
            Some("objective = \"takeoff\" searched the leg on it")
        } else {
            None
        };
        if let (Some(why), Some(est), Ok(sim)) =
            (relies, &self.takeoff.linkage_massed, &self.jump.linkage_massed)
            && sim.jump.ending == crate::jump::Ending::LiftOff
            && (sim.jump.angle_deg() - est.angle_deg).abs() > 5.0
        {
            w.push(format!(
                "the simulated take-off leaves at {:.1}° and {:.2} m/s, but the toe-flat estimate says {:.1}° and {:.2} m/s, and {why}: the leg tips about its toe before lift-off, so design with the simulated figures",
                sim.jump.angle_deg(),
                sim.jump.speed_mps(),
                est.angle_deg,
                est.v_plus_mps
            ));
        }
        for (name, run) in self.jump.named() {
            match run {
                Err(JumpError::NoSpring) if name == "gear" => w.push(format!("no take-off is simulated: {}", JumpError::NoSpring)),
                Err(JumpError::NoSpring) => {}
                Err(e) => w.push(format!("the take-off ({name}) cannot be simulated: {e}")),
                Ok(r) if r.jump.ending == crate::jump::Ending::Failed && name != "linkage_massed" => w.push(format!(
                    "the take-off simulation ({name}) failed: {}",
                    r.jump.failure.as_deref().unwrap_or("the integrator stopped")
                )),
                Ok(r) if r.jump.ending == crate::jump::Ending::Fell => {
                    if let Some(g) = &r.jump.grounded {
                        w.push(format!(
                            "the take-off ({name}) ends before lift-off: {} comes down onto the ground {}; the simulation models the heel and toe-tip contacts alone, so nothing after that is simulated (a shorter hold, or a toe that reaches past the Cg, keeps the leg up)",
                            g.part,
                            crate::jump::from_release(g.t_s)
                        ));
                    }
                }
                Ok(r) if r.jump.ending == crate::jump::Ending::LiftOff && r.jump.v_mps.y < 0.0 => w.push(format!(
                    "the simulated take-off ({name}) leaves the ground moving down ({:.1}° from +x, {:.3} m/s): the spring is too weak to throw the robot up",
                    r.jump.angle_deg(),
                    r.jump.speed_mps()
                )),
                Ok(_) => {}
            }
        }
        w
    }
}

/// The failed check of a take-off simulation that stopped before the jump ended.
pub fn simulation_failure(run: &Result<JumpRun, JumpError>) -> Option<Failure> {
    let r = run.as_ref().ok()?;
    (r.jump.ending == crate::jump::Ending::Failed).then(|| Failure::Simulation {
        reason: r.jump.failure.clone().unwrap_or_else(|| "the integrator stopped".into()),
    })
}

/// Every bound a leg breaks: a search that could not meet its limits, the verification's
/// failures, and every interference over the stroke.
fn failures(outcomes: &[Outcome], verification: &Verification, interference: &StrokeCheck) -> Vec<Failure> {
    let mut f = Vec::new();
    for (o, spec) in outcomes.iter().zip(&FOURBARS) {
        if !o.feasible {
            f.push(Failure::SearchInfeasible { fourbar: spec.name });
        }
    }
    f.extend(verification.failures.iter().cloned());
    for i in &interference.interference {
        f.push(Failure::Interference {
            parts: i.parts.clone(),
            hip_from_rad: i.hip_from_rad,
            hip_to_rad: i.hip_to_rad,
            depth_m: i.depth_m,
        });
    }
    f
}

/// One try of the joint search: four-bars that fail, worst error, outcomes, steered.
type Attempt = (usize, f64, [Option<Outcome>; 3], [bool; 3]);

/// How many of the knee four-bar's distinct optima the joint search tries (see [`analyse`]).
pub const MAX_KNEE_TRIES: usize = 3;

/// How many options of each four-bar the leg is made from: its best and its distinct
/// optima as good, to [`ALTERNATIVES_WITHIN`] (see [`search`]).
pub const MAX_OPTIONS: usize = 3;

/// The share of `max_link` of the tighter design whose legs are candidates too when the
/// knee four-bar had to be steered clear of the leg, the best leg fails, or its errors
/// add (see `candidate_legs`).
pub const RUNG: f64 = 0.8;

/// The share of `max_link` of a second tighter design whose legs are candidates too when
/// the best leg fails for want of room (see `candidate_legs`): the longest links that
/// leave the leg room, between the design's and the [`RUNG`]'s.
pub const HALF_RUNG: f64 = 0.9;

/// A leg whose worst joint error is past this many times its four-bars' largest own
/// error has their errors adding in its joints, not cancelling (the ankle joint's error
/// is the knee four-bar's and the ankle four-bar's together): its design tries the
/// [`RUNG`]. (1.5: between a joint of one four-bar's error and one of two equal errors
/// added, 2.)
pub const ADDING: f64 = 1.5;

/// How many of the legs of the candidate sets are checked whole, best tally first,
/// when the best has an interference the search's sampled check missed.
pub const MAX_CHECKED: usize = 3;

/// Hip intervals at which [`Tally`] samples the joints' errors in series.
const TALLY_SAMPLES: usize = 200;

/// How a leg (or its first four-bars) ranks in the search's candidate sets: the
/// four-bars that break a limit or the search's sampled interference check and the
/// joints over `max_error`, fewest first; then the worst joint error in series, sampled
/// at [`TALLY_SAMPLES`] hip intervals. A leg's tally is never below the tally of its
/// first four-bars: a four-bar downstream adds a joint, and changes none before it.
/// `unclear` counts the four-bars that meet the limits and break only the sampled
/// check, which with its margin is stricter than the whole-stroke check a leg is
/// finally judged by (see [`search`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Tally {
    bad: usize,
    unclear: usize,
    worst_joint_rad: f64,
}

impl Tally {
    /// The tally of the first four-bars of a leg, in series order.
    fn of(design: &Design, outcomes: &[&Outcome]) -> Tally {
        let made: Vec<(&FourBarSpec, &Synthesised)> =
            FOURBARS.iter().zip(outcomes).map(|(spec, o)| (spec, &o.best)).collect();
        let mut worst = [0.0_f64; 3];
        let g = &design.gear;
        for k in 0..=TALLY_SAMPLES {
            let hip = g.hip_at_fraction(k as f64 / TALLY_SAMPLES as f64);
            let ideal = g.posture_at(hip);
            let Some(p) = series_posture(g, &made, hip) else {
                return Tally { bad: usize::MAX, unclear: 0, worst_joint_rad: f64::INFINITY };
            };
            for (i, j) in Joint::DRIVEN.into_iter().enumerate().take(made.len()) {
                worst[i] = worst[i].max((p.get(j) - ideal.get(j)).abs());
            }
        }
        let over = worst.iter().filter(|&&e| e > design.linkage.max_error_rad).count();
        let unclear = FOURBARS
            .iter()
            .zip(outcomes)
            .filter(|(spec, o)| !o.feasible && violation(&o.best, &design.fourbar(spec).limits) == Some(0.0))
            .count();
        Tally {
            bad: outcomes.iter().filter(|o| !o.feasible).count() + over,
            unclear,
            worst_joint_rad: worst.iter().copied().fold(0.0, f64::max),
        }
    }

    /// The tally the leg has when the four-bars only the sampled check marks
    /// ([`Tally::unclear`]) are clear after all (the whole-stroke check's verdict).
    fn cleared(&self) -> Tally {
        Tally { bad: self.bad - self.unclear, unclear: 0, ..*self }
    }

    fn cmp(&self, other: &Tally) -> std::cmp::Ordering {
        self.bad.cmp(&other.bad).then(self.worst_joint_rad.total_cmp(&other.worst_joint_rad))
    }
}

/// A four-bar's options for the leg: its outcome `o` (steered or not), then at most
/// [`MAX_OPTIONS`] − 1 of its distinct optima as good that are themselves clear of the
/// leg and the four-bars `made`, each as an outcome of its own.
fn options_of(
    design: &Design,
    spec: &FourBarSpec,
    made: &[Option<Synthesised>; 3],
    (o, steered): (Outcome, bool),
    opts: &Options,
    hips: &[f64],
) -> Vec<(Outcome, bool)> {
    let lim = design.fourbar(spec).limits;
    let mut out = vec![(o.clone(), steered)];
    for (e, alt) in &o.alternatives {
        if out.len() >= MAX_OPTIONS {
            break;
        }
        if *e <= o.worst_error_rad * ALTERNATIVES_WITHIN.0 + ALTERNATIVES_WITHIN.1
            && candidate_clear(design, spec, made, alt, opts, hips)
        {
            out.push((outcome_of(*alt, &lim, &opts.search, o.evaluations), steered));
        }
    }
    out
}

/// The search's sampled interference scene for four-bar `fb` against the four-bars `made`.
fn scene_for(
    design: &Design,
    spec: &FourBarSpec,
    made: &[Option<Synthesised>; 3],
    opts: &Options,
    hips: &[f64],
) -> SearchScene {
    let mut present = made.map(|m| m.is_some());
    present[spec.name.index()] = true;
    let base: Vec<_> = hips.iter().filter_map(|&h| search_geometry(design, made, h)).collect();
    SearchScene::new(design, Layout::new(design, present), spec.name, base, opts.search_interference_margin_m)
}

/// Whether a candidate is clear of the leg and the four-bars `made` in the sampled check.
fn candidate_clear(
    design: &Design,
    spec: &FourBarSpec,
    made: &[Option<Synthesised>; 3],
    s: &Synthesised,
    opts: &Options,
    hips: &[f64],
) -> bool {
    !design.linkage.interference_in_search
        || scene_for(design, spec, made, opts, hips).violation(s, f64::INFINITY) == 0.0
}

/// The input four-bar `fb` really gets from the four-bars upstream of it (made), and the
/// output the gear model wants, over the stroke; `None` for the knee four-bar (driven by
/// the hip itself) or when an upstream four-bar is missing or fails to assemble.
fn schedule_for(
    design: &Design,
    spec: &FourBarSpec,
    made: &[Option<Synthesised>; 3],
    search: &SearchSettings,
) -> Option<Schedule> {
    if spec.upstream().is_empty() {
        return None;
    }
    let ups: Vec<(&FourBarSpec, Synthesised)> =
        spec.upstream().iter().map(|u| made[u.name.index()].map(|s| (u, s))).collect::<Option<_>>()?;
    let ups: Vec<(&FourBarSpec, &Synthesised)> = ups.iter().map(|(u, s)| (*u, s)).collect();
    let g = &design.gear;
    let c = g.crouch;
    let at = |f: f64| {
        let hip = g.hip_at_fraction(f);
        let posture = series_posture(g, &ups, hip)?;
        let dphi = spec.sign * (posture.get(spec.input) - c.get(spec.input));
        let dpsi = spec.sign * (g.posture_at(hip).get(spec.output) - c.get(spec.output));
        Some((dphi, dpsi))
    };
    Schedule::from_fn(at, &[search.coarse_samples, search.fine_samples, search.final_samples])
}

/// The unconstrained searches a study has made, for the points that pose them again: a
/// sweep over one segment leaves the other four-bars' tasks, and so their unconstrained
/// searches, as they were. Keyed by the bits of the task, the limits and the search
/// settings, so a search found here is the one that would be made. Holds at most
/// [`FreeSearches::CAP`] searches (about 1 KB each), then makes the rest afresh.
#[derive(Debug, Default)]
pub struct FreeSearches {
    done: std::sync::Mutex<std::collections::HashMap<Vec<u64>, Option<Outcome>>>,
}

impl FreeSearches {
    /// How many searches it holds at most.
    pub const CAP: usize = 4096;

    fn key(task: &Task, limits: &Limits, s: &SearchSettings) -> Vec<u64> {
        let Task { d_m, dphi_rad, dpsi_rad } = *task;
        let Limits { min_link_m, max_link_m, min_transmission_rad } = *limits;
        let mut k: Vec<u64> = [d_m, dphi_rad, dpsi_rad, min_link_m, max_link_m, min_transmission_rad]
            .map(f64::to_bits)
            .to_vec();
        k.extend(s.bits());
        k
    }

    /// How many searches it holds.
    pub fn len(&self) -> usize {
        self.done.lock().map_or(0, |m| m.len())
    }

    /// Whether it holds none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The search for `key`, made by `make` unless it is held.
    fn get_or_make(&self, key: Vec<u64>, make: impl FnOnce() -> Option<Outcome>) -> Option<Outcome> {
        let held = self.done.lock().map(|m| m.get(&key).cloned()).unwrap_or(None);
        if let Some(o) = held {
            return o;
        }
        // Made outside the lock: two points may make the same search at once, and both
        // get the same bits.
        let o = make();
        if let Ok(mut m) = self.done.lock()
            && m.len() < Self::CAP
        {
            m.insert(key, o.clone());
        }
        o
    }
}

/// The unconstrained search of one four-bar (against its schedule, when it has one).
fn free_search(
    design: &Design,
    spec: &FourBarSpec,
    opts: &Options,
    sched: Option<&Schedule>,
) -> Option<Outcome> {
    let task = design.fourbar(spec).task;
    synthesise_seeded(
        &task,
        &design.fourbar(spec).limits,
        &opts.search,
        &|_: &Synthesised, _| 0.0,
        &[],
        sched,
    )
}

/// One four-bar: the unconstrained search, then, if its optimum interferes with the leg
/// or the four-bars `made`, a search steered clear of it (seeded with that optimum).
/// Returns the outcome and whether it was steered.
///
/// `free` is the four-bar's unconstrained search when it has no schedule (it then
/// depends on the four-bar alone, and [`analyse`] makes it once, up front).
fn make_fourbar(
    design: &Design,
    spec: &FourBarSpec,
    made: &[Option<Synthesised>; 3],
    opts: &Options,
    hips: &[f64],
    free: Option<&Outcome>,
    in_series: bool,
) -> Result<(Outcome, bool), PipelineError> {
    let task = design.fourbar(spec).task;
    let lim = design.fourbar(spec).limits;
    let sched = if in_series { schedule_for(design, spec, made, &opts.search) } else { None };
    let o = match free.filter(|_| sched.is_none()) {
        Some(o) => o.clone(),
        None => {
            free_search(design, spec, opts, sched.as_ref()).ok_or(PipelineError::NoCandidate(spec.label))?
        }
    };
    steer(design, spec, made, opts, hips, o, &|extra, seed| {
        synthesise_seeded(&task, &lim, &opts.search.constrained(), extra, &[*seed], sched.as_ref())
    })
}

/// A four-bar's unconstrained outcome `o`, steered clear of the leg and the four-bars
/// `made` when the design asks for it and `o`'s optimum meets them: `search(extra,
/// seed)` searches again with the interference penalty `extra`, from `o`'s optimum.
/// The steered outcome is kept unless it is infeasible where `o` was not (then `o`
/// stays, marked infeasible). Returns the outcome and whether it was steered.
fn steer(
    design: &Design,
    spec: &FourBarSpec,
    made: &[Option<Synthesised>; 3],
    opts: &Options,
    hips: &[f64],
    o: Outcome,
    search: &dyn Fn(&crate::synthesis::Extra, &Choice) -> Option<Outcome>,
) -> Result<(Outcome, bool), PipelineError> {
    if !design.linkage.interference_in_search {
        return Ok((o, false));
    }
    let d_m = design.fourbar(spec).task.d_m;
    let scene = scene_for(design, spec, made, opts, hips);
    let extra = |s: &Synthesised, stop: f64| scene.violation(s, stop * d_m) / d_m;
    if extra(&o.best, f64::INFINITY) == 0.0 {
        return Ok((o, false));
    }
    let o2 = search(&extra, &o.best.choice).ok_or(PipelineError::NoCandidate(spec.label))?;
    Ok((if o2.feasible || !o.feasible { o2 } else { Outcome { feasible: false, ..o } }, true))
}

/// Synthesises and verifies a design.
pub fn analyse(design: &Design, opts: &Options) -> Result<Analysis, PipelineError> {
    let (leg, refined) = search(design, opts, None)?;
    Ok(leg.analysis(refined))
}

/// The leg [`analyse`] finds for a design, with the checks that rank it, and the
/// leg-level search of an objective other than `joints` (whose legs it holds already):
/// the rest of the analysis still to make. With `memo`, the unconstrained searches are
/// taken from it where it holds them (a study's earlier points), and kept in it. With
/// `[linkage] paired`, the leg is made from the four-bars' candidate sets
/// (`candidate_legs`); without, from each four-bar's own best.
pub fn search(
    design: &Design,
    opts: &Options,
    memo: Option<&FreeSearches>,
) -> Result<(Candidate, Option<Refined>), PipelineError> {
    if design.linkage.paired { search_paired(design, opts, memo) } else { search_own(design, opts, memo) }
}

/// [`search`] with `[linkage] paired`: the leg from the four-bars' candidate sets (see
/// `candidate_legs`).
fn search_paired(
    design: &Design,
    opts: &Options,
    memo: Option<&FreeSearches>,
) -> Result<(Candidate, Option<Refined>), PipelineError> {
    let knee_label = FOURBARS[0].label;
    // The four-bars' first searches, made once: for the candidate legs, and for the leg
    // of `paired = false` an objective's search may start from.
    let searches = first_searches(design, opts, memo, &search_hips(design, opts))?;
    let (own, mut legs) = candidate_legs_from(design, opts, memo, Rungs::Every, true, searches.clone())?;
    // The legs by tally, each checked whole (its verification and its plate stack's
    // whole-stroke interference check, which the sampled check of the search can miss)
    // until one is clean: at most MAX_CHECKED, then the four-bars' own leg.
    let own = own.ok_or(PipelineError::NoCandidate(knee_label))?;
    legs.sort_by(|x, y| x.0.cmp(&y.0));
    // A leg already checked whole as it was made is not checked again.
    let build = |l: &Leg| l.2.as_deref().cloned().unwrap_or_else(|| checked_whole(design, opts, &l.1));
    // First the legs that rank better once the sampled check is left out (a four-bar
    // that meets the limits and only comes within the search's margin of the leg
    // somewhere): one clean over the whole stroke beats every leg after it, and its
    // four-bars are then taken as meeting every rule, as the whole-stroke check says.
    let first = legs.first().map(|f| f.0.cleared());
    let mut relaxed: Vec<&Leg> = legs
        .iter()
        .filter(|l| first.is_some_and(|f| l.0.unclear > 0 && l.0.cleared().cmp(&f).is_lt()))
        .collect();
    relaxed.sort_by(|x, y| x.0.cleared().cmp(&y.0.cleared()));
    let mut chosen: Option<Candidate> = None;
    for l in relaxed.into_iter().take(MAX_CHECKED) {
        let mut c = build(l);
        if !c.stack.solved {
            break;
        }
        if c.rank.interferences == 0 {
            for (o, spec) in c.outcomes.iter_mut().zip(&FOURBARS) {
                o.feasible = violation(&o.best, &design.fourbar(spec).limits) == Some(0.0);
            }
            chosen = Some(c);
            break;
        }
    }
    let strict: Vec<&Leg> =
        if chosen.is_some() { vec![] } else { legs.iter().take(MAX_CHECKED).chain([&own]).collect() };
    for leg in strict {
        let c = build(leg);
        // A leg whose plates no stack of MAX_LAYERS layers keeps apart cost the stack
        // solver its every layer count (a minute on the hardening's extreme designs):
        // the legs after it are not tried.
        let unsolved = !c.stack.solved;
        if chosen.as_ref().is_none_or(|b| c.rank.better_than(&b.rank, 0.0)) {
            chosen = Some(c);
        }
        if unsolved || chosen.as_ref().is_some_and(|b| b.rank.interferences == 0) {
            break;
        }
    }
    let Some(mut chosen) = chosen else { return Err(PipelineError::NoCandidate(knee_label)) };
    // A leg clean over the whole stroke meets every rule: a four-bar that met its limits
    // and was marked only by the sampled check is feasible, as for the relaxed legs above.
    if chosen.rank.interferences == 0 {
        for (o, spec) in chosen.outcomes.iter_mut().zip(&FOURBARS) {
            o.feasible = violation(&o.best, &design.fourbar(spec).limits) == Some(0.0);
        }
    }
    let objective = design.linkage.objective;
    // The other objectives search from the joints leg, and from the leg of `paired =
    // false` (each four-bar's own best, [`own_fourbars`]) when that is another (its
    // errors add where the joints leg's cancel, which the take-off and the body may
    // want): the lower figure of the two wins, so the figure is never worse than
    // `paired = false` gives.
    let refined = (objective != crate::design::Objective::Joints).then(|| {
        // Each search's leg keeps the joints leg's rules: it fails no check the joints leg
        // passes, and no joint the joints leg breaks comes higher.
        let rules = &chosen.linkage.fourbars;
        let from = |start: &[Synthesised; 3]| {
            refine(design, start, rules, objective, &opts.refine, opts.samples, opts.interference_tolerance_m)
        };
        // The two searches side by side (each is its own, whatever the threads).
        let (r, r2) = rayon::join(
            || from(&chosen.linkage.fourbars),
            || {
                let (own, _) = own_fourbars_from(design, opts, searches).ok()?;
                let own_leg = [own[0].best, own[1].best, own[2].best];
                (own_leg != chosen.linkage.fourbars).then(|| from(&own_leg))
            },
        );
        let Some(r2) = r2 else { return r };
        let figure = |r: &Refined| if r.adopted { r.figure_after } else { r.figure_before };
        match (figure(&r), figure(&r2), r.figure_before) {
            (Some(a), Some(b), Some(before)) if b < a && b < before => {
                Refined { adopted: true, figure_before: r.figure_before, ..r2 }
            }
            _ => r,
        }
    });
    if let Some(r) = refined.as_ref().filter(|r| r.adopted) {
        let mut outcomes = chosen.outcomes.clone();
        for (i, (o, s)) in outcomes.iter_mut().zip(r.fourbars).enumerate() {
            adopt(o, s, &design.fourbars[i].limits, &opts.search);
        }
        return Ok((Candidate::new(design, opts, outcomes, chosen.steered), refined));
    }
    Ok((chosen, refined))
}

/// Of the `new` legs that only the sampled check marks (every four-bar they fail meets
/// its limits, `Tally::unclear`), the best, when it would beat `before` (the best leg so
/// far) as a clean leg: checked whole (`Candidate::new`: the plate stack and its
/// whole-stroke interference check), and given the tally of a clean leg if it is clean.
/// The pairs after it whose tally it beats are then left out, as they are for a clean
/// leg: the relaxed legs the design's search checks whole in the end
/// (`search_paired`) are checked here as soon as they are made. On 75 designs the legs
/// are the same bytes, and 70 of them take 0.88–0.91× the processor time
/// (docs/performance.md).
fn check_unclear_whole(design: &Design, opts: &Options, new: &mut [Leg], before: Option<Tally>) {
    let best = (0..new.len())
        .filter(|&i| new[i].0.unclear > 0 && new[i].0.bad == new[i].0.unclear)
        .filter(|&i| before.is_none_or(|b| new[i].0.cleared().cmp(&b).is_lt()))
        .min_by(|&x, &y| new[x].0.cleared().cmp(&new[y].0.cleared()));
    let Some(i) = best else { return };
    let c = checked_whole(design, opts, &new[i].1);
    if c.stack.solved && c.rank.interferences == 0 {
        new[i].0 = new[i].0.cleared();
    }
    new[i].2 = Some(Box::new(c));
}

/// A leg of the candidate sets checked whole: its verification, its plate stack and the
/// stack's whole-stroke interference check (`Candidate::new`).
fn checked_whole(design: &Design, opts: &Options, leg: &[(Outcome, bool); 3]) -> Candidate {
    Candidate::new(design, opts, leg.iter().map(|l| l.0.clone()).collect(), leg.clone().map(|l| l.1))
}

/// Which tighter designs' legs [`candidate_legs`] adds to a design's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Rungs {
    /// None.
    None,
    /// The rungs of a leg that fails for want of room only ([`HALF_RUNG`], [`RUNG`]).
    WhereRoomFails,
    /// Those, and the [`RUNG`] of a steered knee or of errors that add.
    Every,
    /// No branch and bound at all: only the leg made from the tmt's end
    /// ([`from_the_tmt_end`]), for the transmission rung's tighter design.
    TmtEnd,
}

impl Rungs {
    /// The rungs the tighter design's own search adds: a leg that fails for want of room
    /// tries shorter links at the rung below too, and no further.
    fn below(self) -> Rungs {
        match self {
            Rungs::Every => Rungs::WhereRoomFails,
            Rungs::WhereRoomFails | Rungs::None | Rungs::TmtEnd => Rungs::None,
        }
    }
}

/// The best tally among legs, if any.
fn best_tally(legs: &[Leg]) -> Option<Tally> {
    legs.iter().map(|l| l.0).min_by(|x, y| x.cmp(y))
}

/// A knee option and an ankle option of the candidate sets: their tally, the two, and the
/// knee option's index.
type Pair = (Tally, [(Outcome, bool); 2], usize);

/// A leg of the candidate sets: its tally, each four-bar's outcome and whether it was
/// steered, and the leg checked whole when it has been (by [`check_unclear_whole`], for
/// the design the leg was made for), so that it is not checked twice.
type Leg = (Tally, [(Outcome, bool); 3], Option<Box<Candidate>>);

/// The legs of the four-bars' candidate sets that the branch and bound of [`search`]
/// makes, and the leg of each four-bar's first option (the four-bars' own leg). With
/// `rung` ([`Rungs`]), the legs of tighter designs are added, each with every `max_link`
/// at a share of its own: their four-bars meet this design's bounds too, and keep further
/// in from the leg. At [`RUNG`] when the knee had to be steered clear of the leg or the
/// best leg's four-bars' errors add in its joints ([`ADDING`]); at [`HALF_RUNG`] and
/// [`RUNG`] when the best leg fails (a four-bar past a limit or the sampled check, or a
/// joint past `max_error`) where the four-bars' unconstrained optima make a leg that
/// passes: for want of room. (Made in series, a design has no unconstrained optima of
/// its ankle and tmt four-bars to tell that by, and its failing leg tries no rung.)
fn candidate_legs(
    design: &Design,
    opts: &Options,
    memo: Option<&FreeSearches>,
    rung: Rungs,
    share_tmt: bool,
) -> Result<(Option<Leg>, Vec<Leg>), PipelineError> {
    let hips = search_hips(design, opts);
    if rung == Rungs::TmtEnd {
        let mut legs = Vec::new();
        from_the_tmt_end(design, opts, &hips, &free_searches(design, opts, memo), &mut legs)?;
        return Ok((None, legs));
    }
    let first = first_searches(design, opts, memo, &hips)?;
    candidate_legs_from(design, opts, memo, rung, share_tmt, first)
}

/// [`candidate_legs`] from the design's [`first_searches`], made already.
fn candidate_legs_from(
    design: &Design,
    opts: &Options,
    memo: Option<&FreeSearches>,
    rung: Rungs,
    share_tmt: bool,
    (free, knee, ankle_alone): FirstSearches,
) -> Result<(Option<Leg>, Vec<Leg>), PipelineError> {
    let hips = search_hips(design, opts);
    // The knee four-bar first; the ankle and tmt four-bars are made against it (the
    // knee and tmt share a layer). A four-bar often has optima of equal error (mirror
    // images, for one): one may leave the next four-bar no room, and the errors of one
    // may cancel those of the four-bar before it in the joint downstream where another
    // adds to them. The leg is made from up to MAX_OPTIONS of each four-bar's options.
    let [knee_spec, ankle_spec, tmt_spec] = &FOURBARS;
    let in_series = design.linkage.in_series;
    let steered_knee = knee.1;
    let knee_options = options_of(design, knee_spec, &[None; 3], knee, opts, &hips);
    // The leg from the four-bars' candidate sets: each four-bar's best and its distinct
    // optima as good (to ALTERNATIVES_WITHIN), paired where their errors cancel in the
    // joints downstream. The knee's and the ankle's options are paired first and ranked
    // by the worst of the knee and ankle joints' errors, which no tmt four-bar can
    // lower: the pairs are then taken in that order, each with its tmt options, until
    // no pair left can beat the best leg (a branch and bound on the candidate sets).
    // Each knee option's ankle options come from two searches (stages): the ankle's own
    // (or the one shared by every knee option), and, made alone, the one in series with
    // the knee option. Each pair is a knee option and one of its ankle options.
    let ankle_stage = |k: usize, series: bool| -> Result<Vec<Pair>, PipelineError> {
        let ko = &knee_options[k];
        let made = [Some(ko.0.best), None, None];
        let ankle = if series {
            make_fourbar(design, ankle_spec, &made, opts, &hips, None, true)?
        } else {
            match &ankle_alone {
                Some(a) => a.clone(),
                None => make_fourbar(design, ankle_spec, &made, opts, &hips, free[1].as_ref(), in_series)?,
            }
        };
        Ok(options_of(design, ankle_spec, &made, ankle, opts, &hips)
            .into_iter()
            .map(|ao| (Tally::of(design, &[&ko.0, &ao.0]), [ko.clone(), ao], k))
            .collect())
    };
    let stages: Vec<(usize, bool)> = (0..knee_options.len())
        .flat_map(|k| std::iter::once((k, false)).chain((!in_series).then_some((k, true))))
        .collect();
    let mut legs: Vec<Leg> = Vec::new();
    // The tmt four-bar's own options, made against a pair, meet the ankle's parts only
    // when they share a layer, and the ankle changes the search's scene only there and
    // where it fails to assemble (a sample dropped): otherwise they are those of every
    // pair with the same knee option, made once ([`tmt_shared_across_ankles`]).
    let mut tmt_of_knee: Vec<Option<Vec<(Outcome, bool)>>> = Vec::new();
    // One pair's legs: its tmt options, each a leg, unless a leg so far is as good as the
    // pair lets any leg be.
    let process = |pair: &Pair,
                   legs: &mut Vec<Leg>,
                   tmt_of_knee: &mut Vec<Option<Vec<(Outcome, bool)>>>|
     -> Result<(), PipelineError> {
        let (tally, [ko, ao], k) = pair;
        if best_tally(legs).is_some_and(|b| tally.cmp(&b).is_ge()) {
            return Ok(());
        }
        let from = legs.len();
        let made = [Some(ko.0.best), Some(ao.0.best), None];
        let shared = share_tmt && tmt_shared_across_ankles(design, &ao.0.best, &hips);
        let memo_hit = if shared { tmt_of_knee.get(*k).cloned().flatten() } else { None };
        let tmt_options = match memo_hit {
            Some(t) => t,
            None => {
                let tmt = make_fourbar(design, tmt_spec, &made, opts, &hips, free[2].as_ref(), in_series)?;
                let t = options_of(design, tmt_spec, &made, tmt, opts, &hips);
                if shared {
                    if tmt_of_knee.len() <= *k {
                        tmt_of_knee.resize(*k + 1, None);
                    }
                    tmt_of_knee[*k] = Some(t.clone());
                }
                t
            }
        };
        // Whether the tmt four-bar made alone found room (an option within `max_error`),
        // and whether it was steered clear of the leg to find it.
        let room = tmt_options.iter().any(|t| t.0.worst_error_rad <= design.linkage.max_error_rad);
        let steered = tmt_options.first().is_some_and(|t| t.1);
        for to in tmt_options {
            let leg = Tally::of(design, &[&ko.0, &ao.0, &to.0]);
            legs.push((leg, [ko.clone(), ao.clone(), to], None));
        }
        // The tmt four-bar searched in series too, unless a leg is already as good as the
        // pair lets any leg be, or the tmt made alone found no room even unconstrained.
        // The search in series meets the same knee and leg (the ankle changes only the
        // input it is driven by). Where the one alone was steered clear of them and found
        // no tmt within `max_error`, the one in series takes a second look, on the
        // coarser grid of [`SearchSettings::second_look`]: the finer grid's best points
        // can all lie where the parts meet, and its starts then find no room (on the
        // rook, against the first knee option: 27.3° alone, 11.515° in series; on the
        // coarser grid 0.798°, a leg clean over the whole stroke).
        let looked_again = steered && !room;
        // Made in series (`in_series`), the tmt's own search is the one in series: only
        // its second look is left to make.
        let in_series_too = if in_series { looked_again } else { room || looked_again };
        if in_series_too && best_tally(legs).is_none_or(|b| tally.cmp(&b).is_lt()) {
            let second = Options { search: opts.search.second_look(), ..*opts };
            let search = if room { opts } else { &second };
            let free_tmt = free[2].as_ref().filter(|_| in_series);
            let o = make_fourbar(design, tmt_spec, &made, search, &hips, free_tmt, true)?;
            for to in options_of(design, tmt_spec, &made, o, opts, &hips) {
                let leg = Tally::of(design, &[&ko.0, &ao.0, &to.0]);
                legs.push((leg, [ko.clone(), ao.clone(), to], None));
            }
        }
        // A leg of this pair that only the sampled check marks, and that would beat every
        // leg so far, is checked whole now: clean, it bounds the pairs after it as a clean
        // leg does.
        let before = best_tally(&legs[..from]);
        check_unclear_whole(design, opts, &mut legs[from..], before);
        Ok(())
    };
    // The pair of each four-bar's first option goes first: its first leg is the leg of
    // the four-bars' own searches, which every other must beat. The other pairs follow,
    // ranked by the worst of the knee and ankle joints' errors (ties in the order they
    // are made: knee option, stage, ankle option). A knee option's tally alone bounds
    // every pair of its stages, so a stage is searched only when its turn in that order
    // comes (a pair of it could come no sooner) and a leg so far does not already match
    // the bound; otherwise its pairs would all be passed over. On the rook this leaves
    // out three of the four ankle searches: the first pair's leg is at its knee
    // four-bar's own error.
    let mut first = ankle_stage(stages[0].0, stages[0].1)?;
    let rest = first.split_off(1);
    process(&first[0], &mut legs, &mut tmt_of_knee)?;
    // What comes next: a pair to take, or a stage to search (keyed by its knee option's
    // bound and its first pair's place).
    enum Next {
        Pair(Box<Pair>),
        Stage(usize, bool),
    }
    let mut queue: Vec<(Tally, (usize, bool, usize), Next)> = rest
        .into_iter()
        .enumerate()
        .map(|(j, p)| (p.0, (stages[0].0, stages[0].1, j + 1), Next::Pair(Box::new(p))))
        .chain(
            stages[1..]
                .iter()
                .map(|&(k, s)| (Tally::of(design, &[&knee_options[k].0]), (k, s, 0), Next::Stage(k, s))),
        )
        .collect();
    while let Some(i) =
        (0..queue.len()).min_by(|&x, &y| queue[x].0.cmp(&queue[y].0).then(queue[x].1.cmp(&queue[y].1)))
    {
        let (bound, _, next) = queue.remove(i);
        match next {
            Next::Pair(pair) => process(&pair, &mut legs, &mut tmt_of_knee)?,
            Next::Stage(k, series) => {
                if best_tally(&legs).is_some_and(|b| bound.cmp(&b).is_ge()) {
                    continue;
                }
                let made = ankle_stage(k, series)?;
                queue.extend(
                    made.into_iter().enumerate().map(|(j, p)| (p.0, (k, series, j), Next::Pair(Box::new(p)))),
                );
            }
        }
    }
    let own = legs.first().cloned();
    if rung != Rungs::None {
        from_the_tmt_end(design, opts, &hips, &free, &mut legs)?;
    }
    // A leg that fails here may pass with shorter links, when it is the room that fails
    // it: a looser bound's longer knee can leave the tmt no room the tighter bound's knee
    // leaves it (docs/synthesis.md). It is the room when the four-bars' unconstrained
    // optima (the interference left out) make a leg that passes; where they do not, the
    // tasks themselves are past the bounds, and shorter links cannot help.
    let free_leg: Option<Vec<&Outcome>> = free.iter().map(Option::as_ref).collect();
    let best = legs.iter().min_by(|x, y| x.0.cmp(&y.0));
    let failing =
        best.is_some_and(|b| b.0.bad > 0) && free_leg.is_some_and(|f| Tally::of(design, &f).bad == 0);
    // And where the best leg's four-bars' errors add in its joints: the pairs the
    // shorter links give can cancel there.
    let adding = best.is_some_and(|b| {
        let own = b.1.iter().map(|l| l.0.worst_error_rad).fold(0.0, f64::max);
        b.0.worst_joint_rad > ADDING * own
    });
    // Where the leg fails for want of room, the longest links that leave it some are
    // wanted: the half rung too.
    let rungs: &[f64] = match rung {
        Rungs::None => &[],
        _ if failing => &[HALF_RUNG, RUNG],
        Rungs::Every if steered_knee || adding => &[RUNG],
        _ => &[],
    };
    let link_rungs = rungs.iter().map(|&share| {
        let mut tighter = design.clone();
        for f in &mut tighter.fourbars {
            f.limits.max_link_m = (f.limits.max_link_m * share).max(f.limits.min_link_m);
        }
        tighter
    });
    // A four-bar of ratio ±1 is exact as any parallelogram whose transmission stays
    // within the bound: below the tightest such bound its exact options are a continuum
    // (any horn, a range of crouch angles), and which of them leaves the next four-bar
    // room is the search's luck. The design at that tightest bound holds the exact
    // options of best transmission: its leg made from the tmt's end is a candidate too
    // (its whole candidate sets cost 1.8–2.2× the time of the design's on the rook's μ ≥
    // 30° designs, and gave no leg better than that one on any of them).
    let exact_rungs = if rung == Rungs::Every { exact_transmission_rungs(design) } else { Vec::new() };
    let transmission_rungs = exact_rungs.into_iter().map(|mu_rad| {
        let mut tighter = design.clone();
        for f in &mut tighter.fourbars {
            f.limits.min_transmission_rad = f.limits.min_transmission_rad.max(mu_rad);
        }
        tighter
    });
    // (The link rungs' tighter designs search their candidate sets; the transmission
    // rung's only make the leg from the tmt's end.)
    let tighter = link_rungs.map(|d| (d, rung.below())).chain(transmission_rungs.map(|d| (d, Rungs::TmtEnd)));
    for (tighter, kind) in tighter {
        if let Ok((_, more)) = candidate_legs(&tighter, opts, memo, kind, share_tmt) {
            for (_, leg, _) in more {
                let outcomes: Vec<&Outcome> = leg.iter().map(|l| &l.0).collect();
                // (Checked whole, if at all, for the tighter design: not kept.)
                legs.push((Tally::of(design, &outcomes), leg, None));
            }
        }
    }
    Ok((own, legs))
}

/// The leg made the other way round: the tmt four-bar's own optimum first, the knee
/// steered clear of it, then the ankle clear of both, added to `legs`. The tmt is then as
/// good as it can be alone; where the knee's and the ankle's four-bars have room to give
/// (a continuum of exact parallelograms, at ratio ±1 with room in the transmission
/// bound), they give it without losing anything. The tmt is kept unsteered: where the
/// sampled check, with its margin, marks it against the leg, the leg is checked whole at
/// once. Tried where the best leg so far fails or is worse than the knee four-bar's own
/// error, which bounds every leg's knee joint. Its horns are wherever the room was, as
/// short as the limits let them be: it is kept only where it is the best leg so far and
/// its parts survive its own jump and landing (the joints' ranking knows no loads; on the
/// rook at μ ≥ 30° it once took a 12.6 mm ankle horn whose coupler's pull buckled the
/// shin).
fn from_the_tmt_end(
    design: &Design,
    opts: &Options,
    hips: &[f64],
    free: &[Option<Outcome>],
    legs: &mut Vec<Leg>,
) -> Result<(), PipelineError> {
    let [knee_spec, ankle_spec, tmt_spec] = &FOURBARS;
    let knee_bound =
        free[0].as_ref().map(|o| o.worst_error_rad * ALTERNATIVES_WITHIN.0 + ALTERNATIVES_WITHIN.1);
    let (Some(tmt_free), Some(bound)) = (free[2].as_ref(), knee_bound) else { return Ok(()) };
    if !design.linkage.interference_in_search
        || design.linkage.in_series
        || best_tally(legs).is_some_and(|b| b.bad == 0 && b.worst_joint_rad <= bound)
    {
        return Ok(());
    }
    let knee = make_fourbar(
        design,
        knee_spec,
        &[None, None, Some(tmt_free.best)],
        opts,
        hips,
        free[0].as_ref(),
        false,
    )?;
    let made = [Some(knee.0.best), None, Some(tmt_free.best)];
    let ankle = make_fourbar(design, ankle_spec, &made, opts, hips, free[1].as_ref(), false)?;
    let made = [Some(knee.0.best), Some(ankle.0.best), None];
    let clear = candidate_clear(design, tmt_spec, &made, &tmt_free.best, opts, hips);
    let tmt = (Outcome { feasible: tmt_free.feasible && clear, ..tmt_free.clone() }, false);
    let leg = Tally::of(design, &[&knee.0, &ankle.0, &tmt.0]);
    let from = legs.len();
    let before = best_tally(legs);
    legs.push((leg, [knee, ankle, tmt], None));
    check_unclear_whole(design, opts, &mut legs[from..], before);
    // Kept only where it is the best leg so far: it is then the one to hold to its loads
    // (a leg behind the best is no candidate the best does not already beat).
    if before.is_some_and(|b| legs[from].0.cmp(&b).is_ge()) {
        legs.truncate(from);
        return Ok(());
    }
    let mut c =
        legs[from].2.as_deref().cloned().unwrap_or_else(|| checked_whole(design, opts, &legs[from].1));
    if c.held_to_its_loads() {
        legs[from].2 = Some(Box::new(c));
    } else {
        legs.truncate(from);
    }
    Ok(())
}

/// The tightest transmission bounds, rad, at which a four-bar of the design whose output
/// turns as far as its input (ratio ±1) is still exact, where the design's own bound is
/// looser: a parallelogram's transmission angle is its output horn's angle to the ground,
/// so its range is |Δψ| wide, and at best centred on a right angle, from π/2 − |Δψ|/2.
/// Each value once, ascending.
fn exact_transmission_rungs(design: &Design) -> Vec<f64> {
    let mut out: Vec<f64> = design
        .fourbars
        .iter()
        .filter(|f| (f.task.dpsi_rad.abs() - f.task.dphi_rad.abs()).abs() <= 1e-12 * f.task.dphi_rad.abs())
        .map(|f| (std::f64::consts::FRAC_PI_2 - f.task.dpsi_rad.abs() / 2.0, f.limits.min_transmission_rad))
        .filter(|&(mu, own)| mu > own && mu > 0.0)
        .map(|(mu, _)| mu)
        .collect();
    out.sort_by(f64::total_cmp);
    out.dedup();
    out
}

/// Whether the tmt four-bar's own search against a pair is the same for every ankle
/// option `ankle` of its knee option: the tmt is not made in series (no schedule), the
/// ankle four-bar's parts are in another layer than the tmt's (the sampled check only
/// measures parts of one layer against each other), and the ankle assembles at every hip
/// of the check (a hip where a four-bar does not assemble is left out of the scene).
fn tmt_shared_across_ankles(design: &Design, ankle: &Synthesised, hips: &[f64]) -> bool {
    let [_, ankle_spec, _] = &FOURBARS;
    let layers = design.linkage.layers;
    let c = &design.gear.crouch;
    !design.linkage.in_series
        && layers[1] != layers[2]
        && hips.iter().all(|&h| {
            let phi = ankle_spec.input_angle(ankle.phi1_rad, &design.gear.posture_at(h), c);
            ankle.fourbar.solve(phi, ankle.branch).is_some()
        })
}

/// The unconstrained searches of the four-bars without a schedule (the knee always, the
/// others unless in series): they depend on their four-bar alone, and are made once, side
/// by side, up front (from `memo` where it holds them).
fn free_searches(design: &Design, opts: &Options, memo: Option<&FreeSearches>) -> Vec<Option<Outcome>> {
    let in_series = design.linkage.in_series;
    FOURBARS
        .par_iter()
        .map(|spec| {
            (!in_series || spec.upstream().is_empty())
                .then(|| {
                    let make = || free_search(design, spec, opts, None);
                    match memo {
                        Some(m) => {
                            let task = design.fourbar(spec).task;
                            m.get_or_make(
                                FreeSearches::key(&task, &design.fourbar(spec).limits, &opts.search),
                                make,
                            )
                        }
                        None => make(),
                    }
                })
                .flatten()
        })
        .collect()
}

/// The searches every leg of a design starts from: the unconstrained searches of the
/// four-bars without a schedule, the knee four-bar (steered clear of the leg when it
/// must be), and the ankle four-bar when it is made alone; (free searches, knee, ankle).
fn first_searches(
    design: &Design,
    opts: &Options,
    memo: Option<&FreeSearches>,
    hips: &[f64],
) -> Result<FirstSearches, PipelineError> {
    let [knee_spec, ankle_spec, _] = &FOURBARS;
    let free = free_searches(design, opts, memo);
    let in_series = design.linkage.in_series;
    // Made alone (not in series), the ankle four-bar meets the knee's parts only when they
    // share a layer: otherwise it is the same for every knee option, and is made beside
    // the knee.
    let layers = design.linkage.layers;
    let ankle_is_alone = layers[1] != layers[0] && !in_series;
    let (knee, ankle_alone) = rayon::join(
        || make_fourbar(design, knee_spec, &[None; 3], opts, hips, free[0].as_ref(), false), // nothing upstream of the knee
        || {
            ankle_is_alone.then(|| {
                make_fourbar(design, ankle_spec, &[None; 3], opts, hips, free[1].as_ref(), in_series)
            })
        },
    );
    Ok((free, knee?, ankle_alone.transpose()?))
}

/// The free searches, the knee and the lone ankle of [`first_searches`].
type FirstSearches = (Vec<Option<Outcome>>, (Outcome, bool), Option<(Outcome, bool)>);

/// [`search`] without `[linkage] paired`: each four-bar's own best, the knee's distinct
/// optima tried in turn until the leg is clean.
fn search_own(
    design: &Design,
    opts: &Options,
    memo: Option<&FreeSearches>,
) -> Result<(Candidate, Option<Refined>), PipelineError> {
    let (mut outcomes, steered) = own_fourbars(design, opts, memo)?;
    let objective = design.linkage.objective;
    let refined = (objective != crate::design::Objective::Joints).then(|| {
        let start = [outcomes[0].best, outcomes[1].best, outcomes[2].best];
        refine(design, &start, &start, objective, &opts.refine, opts.samples, opts.interference_tolerance_m)
    });
    if let Some(r) = refined.as_ref().filter(|r| r.adopted) {
        for (i, (o, s)) in outcomes.iter_mut().zip(r.fourbars).enumerate() {
            adopt(o, s, &design.fourbars[i].limits, &opts.search);
        }
    }
    Ok((Candidate::new(design, opts, outcomes, steered), refined))
}

/// The leg of [`search_own`] before an objective's leg-level search: each four-bar's
/// own best, the knee's distinct optima tried in turn; (outcomes, steered).
fn own_fourbars(
    design: &Design,
    opts: &Options,
    memo: Option<&FreeSearches>,
) -> Result<(Vec<Outcome>, [bool; 3]), PipelineError> {
    let first = first_searches(design, opts, memo, &search_hips(design, opts))?;
    own_fourbars_from(design, opts, first)
}

/// [`own_fourbars`] from the design's [`first_searches`], made already.
fn own_fourbars_from(
    design: &Design,
    opts: &Options,
    (free, knee, ankle_alone): FirstSearches,
) -> Result<(Vec<Outcome>, [bool; 3]), PipelineError> {
    let hips = search_hips(design, opts);
    // The knee four-bar first; the ankle and tmt four-bars are made against it (the
    // knee and tmt share a layer). The knee has mirror-image optima of equal error, and
    // the one the search happens to rank first can leave the tmt no room: then its next
    // distinct optima are tried (at most MAX_KNEE_TRIES in all), and the first
    // combination that is clean wins; if none is, the least bad.
    let [knee_spec, ankle_spec, tmt_spec] = &FOURBARS;
    let in_series = design.linkage.in_series;
    let mut knee_options = vec![(knee.0.clone(), knee.1)];
    for (e, alt) in &knee.0.alternatives {
        if knee_options.len() >= MAX_KNEE_TRIES {
            break;
        }
        // An alternative as good as the best (to 2 %, as every alternative is) that is
        // itself clear of the leg.
        if *e <= knee.0.worst_error_rad * ALTERNATIVES_WITHIN.0 + ALTERNATIVES_WITHIN.1
            && candidate_clear(design, knee_spec, &[None; 3], alt, opts, &hips)
        {
            let mut o = knee.0.clone();
            o.best = *alt;
            o.worst_error_rad = *e;
            knee_options.push((o, knee.1));
        }
    }
    // (four-bars that fail, worst error, outcomes, steered)
    let mut best_attempt: Option<Attempt> = None;
    for (ko, ksteer) in knee_options {
        let mut made: [Option<Synthesised>; 3] = [Some(ko.best), None, None];
        let mut outcomes: [Option<Outcome>; 3] = [Some(ko), None, None];
        let mut steered = [ksteer, false, false];
        for spec in [ankle_spec, tmt_spec] {
            let i = spec.name.index();
            let (o, st) = match &ankle_alone {
                Some(a) if i == ankle_spec.name.index() => a.clone(),
                _ => make_fourbar(design, spec, &made, opts, &hips, free[i].as_ref(), in_series)?,
            };
            made[i] = Some(o.best);
            steered[i] = st;
            outcomes[i] = Some(o);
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
    let Some((_, _, [Some(k), Some(a), Some(t)], steered)) = best_attempt else {
        return Err(PipelineError::NoCandidate(knee_spec.label));
    };
    Ok((vec![k, a, t], steered))
}

/// The hip angles of the search's sampled interference check.
fn search_hips(design: &Design, opts: &Options) -> Vec<f64> {
    let n = opts.search_interference_samples;
    (0..=n).map(|k| design.gear.hip_at_fraction(k as f64 / n.max(1) as f64)).collect()
}

/// The checks that rank a leg ([`LegRank`]): its verification, and its plate stack with
/// the stack's whole-stroke interference check, side by side.
fn mechanism_checks(
    design: &Design,
    opts: &Options,
    linkage: &LegLinkage,
) -> (Verification, (Stack, StrokeCheck)) {
    rayon::join(
        || verify(design, linkage, opts.samples),
        || {
            let parts = Parts::for_linkage(design, linkage.link_lengths());
            plate_stack(design, linkage, &parts, opts.interference_tolerance_m)
        },
    )
}

/// A leg with the checks that rank it ([`LegRank`]), the rest of its analysis still to
/// make: for trying many legs of one design and analysing only the one kept.
#[derive(Debug, Clone)]
pub struct Candidate {
    design: Design,
    search: SearchSettings,
    outcomes: Vec<Outcome>,
    steered: [bool; 3],
    linkage: LegLinkage,
    verification: Verification,
    stack: Stack,
    interference: StrokeCheck,
    /// Its massed take-off and landing and the loads and strength check from them, once
    /// made ([`Candidate::held_to_its_loads`]): the analysis takes them from here.
    massed: Option<Box<Massed>>,
    /// The leg's rank.
    pub rank: LegRank,
}

/// A leg's massed take-off and landing, and the pins' loads and the strength check from
/// them ([`massed_runs`], [`loads_and_strength`]).
#[derive(Debug, Clone)]
struct Massed {
    jump: Result<JumpRun, JumpError>,
    landing: Result<crate::jump::landing::Landing, JumpError>,
    loads: Option<crate::loads::PinLoads>,
    strength: Option<crate::strength::Strength>,
}

impl Massed {
    fn of(design: &Design, linkage: &LegLinkage) -> Massed {
        let (jump, landing) = massed_runs(design, linkage);
        let (loads, strength) = loads_and_strength(design, linkage, &jump, &landing);
        Massed { jump, landing, loads, strength }
    }
}

impl Candidate {
    fn new(design: &Design, opts: &Options, outcomes: Vec<Outcome>, steered: [bool; 3]) -> Candidate {
        let linkage = LegLinkage {
            segments: design.segments,
            gear: design.gear,
            fourbars: [outcomes[0].best, outcomes[1].best, outcomes[2].best],
        };
        let (verification, (stack, interference)) = mechanism_checks(design, opts, &linkage);
        let rank = LegRank::of(design, &linkage.fourbars, &verification, &interference);
        Candidate {
            design: design.clone(),
            search: opts.search,
            outcomes,
            steered,
            linkage,
            verification,
            stack,
            interference,
            massed: None,
            rank,
        }
    }

    /// Whether every part survives the leg's own massed take-off and landing (and the
    /// take-off does not fail), made once and kept for the analysis.
    fn held_to_its_loads(&mut self) -> bool {
        let m = self.massed.get_or_insert_with(|| Box::new(Massed::of(&self.design, &self.linkage)));
        simulation_failure(&m.jump).is_none()
            && m.strength.as_ref().is_none_or(|s| s.failing().next().is_none())
    }

    /// The leg of given four-bars (a neighbouring design's, say): each four-bar's
    /// outcome as a search would report it (its dense error, and whether it meets this
    /// design's limits). Nothing is searched.
    pub fn of_linkage(design: &Design, opts: &Options, fourbars: [Synthesised; 3]) -> Candidate {
        let outcomes = fourbars
            .iter()
            .zip(&FOURBARS)
            .map(|(s, spec)| outcome_of(*s, &design.fourbar(spec).limits, &opts.search, 0))
            .collect();
        Candidate::new(design, opts, outcomes, [false; 3])
    }

    /// Every bound the leg breaks (as [`Analysis::failures`]).
    pub fn failures(&self) -> Vec<Failure> {
        failures(&self.outcomes, &self.verification, &self.interference)
    }

    /// The leg's four-bars.
    pub fn fourbars(&self) -> [Synthesised; 3] {
        self.linkage.fourbars
    }

    /// The worst error of each joint against the gear model, rad (knee, ankle, tmt).
    pub fn joint_errors_rad(&self) -> [f64; 3] {
        [0, 1, 2].map(|i| self.verification.joints[i].worst_error_rad)
    }

    /// Each four-bar's transmission-angle range over the stroke, rad.
    pub fn mu_ranges_rad(&self) -> [Option<(f64, f64)>; 3] {
        [0, 1, 2].map(|i| self.verification.fourbars[i].mu_range_rad)
    }

    /// Interferences over the stroke.
    pub fn interferences(&self) -> usize {
        self.interference.interference.len()
    }

    /// The take-off estimate of the linkage with massless segments: what
    /// [`Analysis::takeoff`]`.linkage` holds, without the other estimates.
    pub fn takeoff_estimate(&self) -> Option<Takeoff> {
        let layout = Parts::for_linkage(&self.design, self.linkage.link_lengths());
        estimate(&self.design, Kinematics::Linkage(&self.linkage), &layout, false)
    }

    /// The take-off and the landing of the linkage with every part's mass, and the
    /// strength check on their loads: what [`Analysis::jump`]`.linkage_massed`,
    /// `.landing` and [`Analysis::strength`] hold.
    pub fn massed(&self) -> MassedRuns {
        match self.massed.as_deref() {
            Some(m) => {
                MassedRuns { jump: m.jump.clone(), landing: m.landing.clone(), strength: m.strength.clone() }
            }
            None => {
                let Massed { jump, landing, strength, .. } = Massed::of(&self.design, &self.linkage);
                MassedRuns { jump, landing, strength }
            }
        }
    }

    /// The whole analysis of the leg: the take-off estimates, the stroke path and the
    /// simulated jumps added.
    pub fn analysis(self, refined: Option<Refined>) -> Analysis {
        let (design, linkage) = (&self.design, self.linkage);
        let ((takeoff, (path, error_curves)), jump) = rayon::join(
            || {
                let mut takeoff = takeoff_analysis(design, &linkage);
                let plates = Layout::of_stack(design, &takeoff.layout, &self.stack);
                takeoff.layout = self.stack.layered(&takeoff.layout);
                let path = stroke_path(design, &linkage, &takeoff.layout, &plates);
                (takeoff, (path, error_curves(design, &linkage)))
            },
            || jump_analysis_with(design, &linkage, self.massed.as_deref().map(|m| (&m.jump, &m.landing))),
        );
        let bom = crate::bom::Bom::of(design, &self.stack, takeoff.spring_nm_per_rad);
        let (loads, strength) = match self.massed {
            Some(m) => (m.loads, m.strength),
            None => loads_and_strength(design, &linkage, &jump.linkage_massed, &jump.landing),
        };
        Analysis {
            strength,
            loads,
            bom,
            design: self.design,
            search: self.search,
            linkage,
            outcomes: self.outcomes,
            verification: self.verification,
            stack: self.stack,
            interference: self.interference,
            interference_steered: self.steered,
            takeoff,
            path,
            error_curves,
            jump,
            refined,
        }
    }
}

/// The leg searched locally from `seeds` (one choice per four-bar, knee, ankle, tmt;
/// a neighbouring design's optimum, say): each four-bar is polished from its seed
/// ([`polish_seeded`]), against the four-bars upstream of it when the design is in
/// series, and polished again with the interference penalty when its optimum meets the
/// leg or the four-bars made before it, as [`analyse`] steers its searches. The
/// leg-level objectives other than `joints` are not run.
pub fn search_from(design: &Design, opts: &Options, seeds: &[Choice; 3]) -> Result<Candidate, PipelineError> {
    let hips = search_hips(design, opts);
    let mut made: [Option<Synthesised>; 3] = [None; 3];
    let mut outcomes = Vec::with_capacity(3);
    let mut steered = [false; 3];
    for (i, spec) in FOURBARS.iter().enumerate() {
        let task = design.fourbar(spec).task;
        let lim = design.fourbar(spec).limits;
        let sched =
            if design.linkage.in_series { schedule_for(design, spec, &made, &opts.search) } else { None };
        let polish = |extra: &crate::synthesis::Extra, seed: &Choice| {
            polish_seeded(&task, &lim, &opts.search, extra, seed, sched.as_ref())
        };
        let o = polish(&|_: &Synthesised, _| 0.0, &seeds[i]).ok_or(PipelineError::NoCandidate(spec.label))?;
        let (o, st) = steer(design, spec, &made, opts, &hips, o, &polish)?;
        steered[i] = st;
        made[i] = Some(o.best);
        outcomes.push(o);
    }
    Ok(Candidate::new(design, opts, outcomes, steered))
}

/// A four-bar as a search's outcome: its own structural error over the final samples,
/// whether it meets the limits, no alternatives.
fn outcome_of(s: Synthesised, lim: &Limits, search: &SearchSettings, evaluations: usize) -> Outcome {
    let (err, at) =
        crate::synthesis::structural_error(&s, search.final_samples).unwrap_or((f64::INFINITY, 0.0));
    Outcome {
        best: s,
        worst_error_rad: err,
        worst_at_fraction: at,
        feasible: crate::synthesis::violation(&s, lim) == Some(0.0),
        evaluations,
        alternatives: Vec::new(),
        series_error_rad: None,
    }
}

/// Makes a four-bar of the leg-level search an outcome's best: its own structural
/// error, feasibility on the limits, no alternatives.
fn adopt(o: &mut Outcome, s: Synthesised, lim: &Limits, search: &SearchSettings) {
    *o = outcome_of(s, lim, search, o.evaluations);
}

/// The linkage along the stroke (see [`StrokePath`]).
pub fn stroke_path(design: &Design, linkage: &LegLinkage, layout: &Parts, plates: &Layout) -> StrokePath {
    let mut p = StrokePath::default();
    let parts = plates;
    // The same branch of angle as the URDF's self-check and limits: next to the crouch value.
    let base = crate::frames::crouch_pose(linkage)
        .map(|w| FOURBARS.map(|s| crate::frames::coupler_angle(s.name, &w)));
    for k in 0..=PATH_INTERVALS {
        let h = design.gear.hip_at_fraction(k as f64 / PATH_INTERVALS as f64);
        let Some(st) = linkage.solve(h) else { continue };
        p.hip_rad.push(h);
        for (i, j) in Joint::DRIVEN.into_iter().enumerate() {
            p.joints_rad[i].push(st.posture.get(j));
        }
        let w = linkage.pose_world(&st);
        for (i, fb) in st.fourbars.iter().enumerate() {
            p.mu_rad[i].push(fb.mu_rad);
        }
        let g = crate::interference::LegGeometry {
            leg: w.leg,
            fourbars: w.pins.map(Some),
            heel_m: linkage.segments.heel_m,
            hip_rad: h,
        };
        p.closest.push(parts.closest(&g));
        p.poses.push(w);
        for spec in &FOURBARS {
            let i = spec.name.index();
            let raw = crate::frames::coupler_angle(spec.name, &w);
            let b = base.map_or(raw, |b| b[i]);
            p.coupler_joints_rad[i].push(b + crate::numeric::wrap_pi(raw - b));
        }
        let v = if k == 0 {
            Some(0.0)
        } else {
            estimate_at(design, Kinematics::Linkage(linkage), layout, true, h).map(|t| t.speed_minus_mps)
        };
        p.body_speed_massed_mps.push(v);
    }
    p
}

/// Take-off estimates and stability of a synthesised leg.
pub fn takeoff_analysis(design: &Design, linkage: &LegLinkage) -> TakeoffAnalysis {
    let gear_layout = Parts::for_gear(design);
    let layout = Parts::for_linkage(design, linkage.link_lengths());
    let lk = Kinematics::Linkage(linkage);
    let mut postures = vec![("crouch", design.gear.crouch)];
    if let Some(s) = design.stand {
        postures.push(("stand", s));
    }
    postures.push(("extended", design.gear.extended));
    let gear = estimate(design, Kinematics::Gear, &gear_layout, false);
    TakeoffAnalysis {
        spring_nm_per_rad: design.hip_spring_nm_per_rad,
        gear,
        linkage: estimate(design, lk, &layout, false),
        gear_massed: estimate(design, Kinematics::Gear, &gear_layout, true),
        linkage_massed: estimate(design, lk, &layout, true),
        stability: postures
            .into_iter()
            .filter_map(|(n, p)| stability(design, linkage, &layout, &p).map(|s| (n, s)))
            .collect(),
        layout,
        gear_layout,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tmt_shared_across_ankles_gives_the_legs_made_pair_by_pair() {
        // The tmt's own options made once per knee option where the ankle cannot change
        // its search (tmt_shared_across_ankles) against the same made for every pair:
        // the same legs, bit for bit, on the templates and on designs from the rook with
        // other segments and bounds (the client tests' gen-a and gen-b among them).
        let rook = crate::templates::template("rook").unwrap();
        let variants: Vec<(String, String)> = vec![
            ("rook".into(), rook.to_string()),
            ("rook-initial".into(), crate::templates::template("rook-initial").unwrap().to_string()),
            ("gen-a".into(), rook.replace("foot = 69", "foot = 62").replace("shin = 102", "shin = 96")),
            (
                "gen-b".into(),
                rook.replace("toe = 54", "toe = 48")
                    .replace("foot = 69", "foot = 72")
                    .replace("shin = 102", "shin = 98"),
            ),
            ("mu-45".into(), rook.replace("min_transmission = 40", "min_transmission = 45")),
            (
                "ml-2.4".into(),
                rook.replace("max_link = 1.5", "max_link = 2.4")
                    .replace("min_transmission = 40", "min_transmission = 45"),
            ),
        ];
        let opts = Options::default();
        let mut shared_any = false;
        for (name, text) in variants {
            assert!(name.starts_with("rook") || text != rook, "{name}: the edit did not apply");
            let d = Design::from_toml_str(&text, &format!("{name}.toml")).unwrap();
            let a = candidate_legs(&d, &opts, None, Rungs::Every, true).unwrap();
            let b = candidate_legs(&d, &opts, None, Rungs::Every, false).unwrap();
            // The legs, and which of them were checked whole as they were made.
            let strip = |(own, legs): &(Option<Leg>, Vec<Leg>)| {
                let one = |l: &Leg| (l.0, l.1.clone(), l.2.is_some());
                (own.as_ref().map(one), legs.iter().map(one).collect::<Vec<_>>())
            };
            assert_eq!(strip(&a), strip(&b), "{name}");
            let hips = search_hips(&d, &opts);
            shared_any |= a.1.iter().any(|l| tmt_shared_across_ankles(&d, &l.1[1].0.best, &hips));
        }
        assert!(shared_any, "the sharing never applied");
    }

    #[test]
    fn the_transmission_rung_is_the_tightest_bound_a_parallelogram_meets() {
        // The rook's knee and ankle turn as far as the hip (110°, ratio 1): below
        // μ ≥ 35° they are exact as a continuum of parallelograms, at 40° (the template)
        // no parallelogram meets the bound, and there is no rung.
        let rook = crate::templates::template("rook").unwrap();
        let d = Design::from_toml_str(rook, "rook.toml").unwrap();
        assert!(exact_transmission_rungs(&d).is_empty());
        let loose = rook.replace("min_transmission = 40", "min_transmission = 30");
        let d = Design::from_toml_str(&loose, "rook-30.toml").unwrap();
        let rungs = exact_transmission_rungs(&d);
        assert_eq!(rungs.len(), 1, "{rungs:?}");
        // An independent check: the parallelogram (a = b, c = d) whose input turns
        // 110° from 35° keeps its exact transmission range (FourBar::transmission_range,
        // from the cosine rule) at 35–145°, the rung and its mirror, and a crouch
        // angle 1° either side breaks the rung.
        let fb = crate::fourbar::FourBar { a_m: 0.04, b_m: 0.04, c_m: 0.053, d_m: 0.053 };
        let stroke = 110f64.to_radians();
        for (phi1_deg, within) in [(35.0, true), (34.0, false), (36.0, false)] {
            let phi1 = f64::to_radians(phi1_deg);
            let (lo, hi) = fb.transmission_range(phi1, phi1 + stroke).unwrap();
            let meets = lo >= rungs[0] - 1e-12 && hi <= std::f64::consts::PI - rungs[0] + 1e-12;
            assert_eq!(meets, within, "φ₁ {phi1_deg}°: μ {:.6}–{:.6}°", lo.to_degrees(), hi.to_degrees());
        }
        assert!((rungs[0].to_degrees() - 35.0).abs() < 1e-12);
    }
}
