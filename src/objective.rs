//! The leg-level objectives of `[linkage] objective` and the trade-off front.
//!
//! Two-position synthesis leaves three free choices per four-bar (a, φ₁, t), nine for
//! the leg. The `joints` objective spends them on the worst joint error, over each
//! four-bar's candidate set of optima ([`crate::synthesis`], [`crate::pipeline::search`]).
//! The others start from that leg (and from the four-bars' own leg, when it is another)
//! and search the nine together ([`refine`]) for what the gear model specifies of the jump:
//!
//! | objective | figure minimised (against the gear model) |
//! |---|---|
//! | `body` | Cg path deviation (mm) + body pitch deviation (°), the largest over the stroke |
//! | `takeoff` | toe-flat take-off (massless, thesis eq. 3.20): direction error (°) + 2 × V⁻ error (%) |
//! | `jump` | simulated take-off, every part's mass, at the design's hold: angle error (°) / 2 + speed error (%) |
//!
//! Both postures stay exact (the construction), and the limits (link lengths, μ, no
//! branch defect), the joint bound `max_error` and the interference rules (the sampled
//! check of the whole leg with the search's margin) are exact penalties: a candidate is
//! only taken when it breaks none of them. The search is a block search (each four-bar's
//! three choices over a grid, then Nelder–Mead, the others held), then Nelder–Mead over
//! the nine choices from the `joints` leg (the `jump` objective from the `takeoff`
//! optimum as well, without the block search), restarted at shrinking steps. Each
//! Nelder–Mead evaluation stops once its cost is known to be past what the simplex
//! needs ([`crate::numeric::nelder_mead_bounded`]: the same run, point for point). Its
//! figures are sampled at [`RefineSettings::samples`] hip angles and the result is
//! re-measured on the dense verification by the pipeline, which keeps the `joints` leg
//! when the refined one is not better on its own figure or breaks a check the `joints`
//! leg passes; when only the whole-stroke interference check stands in its way, the search
//! runs once more with a stricter sampled penalty ([`RefineSettings::interference_pair_by_pair`],
//! every hip of the figures, twice the margin) and takes that leg if it passes. The take-off
//! condition of the `takeoff` objective is the mixed position–velocity one: exact at
//! both postures, the instantaneous ratios at the extended posture as the gear model's,
//! which makes the toe-flat take-off vector the gear model's; where a bound stops it,
//! the nearest feasible leg, with the bounds that bind ([`Refined::binding`]).
//!
//! [`front`] traces the trade-off between the worst joint error and the take-off
//! direction error: the toe-flat direction error minimised under a joint bound ε for ε
//! from the `joints` leg's error to `max_error`, each step started from the one before.
//!
//! Entry points: [`refine`], [`figures`], [`front`].

use crate::design::{Design, Objective};
use crate::interference::{Layout, geometry_of_pose};
use crate::kinematics::FOURBARS;
use crate::kinematics::LegLinkage;
use crate::kinematics::{LegPose, pose};
use crate::numeric::nelder_mead_bounded;
use crate::numeric::wrap_pi;
use crate::parts::Parts;
use crate::synthesis::{Choice, Limits, Synthesised, Task, construct, grid_choices, violation};
use crate::takeoff::{Kinematics, estimate};

/// Settings of the leg-level search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefineSettings {
    /// Hip intervals over the stroke at which the figures and the joint bound are sampled.
    pub samples: usize,
    /// Hip intervals of the sampled interference penalty.
    pub interference_samples: usize,
    /// Extra clearance the sampled interference penalty keeps, m.
    pub interference_margin_m: f64,
    /// Whether a candidate may keep what its start intrudes into that clearance pair by
    /// pair (each pair of parts at each hip no more than the start's), rather than in
    /// sum (the whole no more than the start's, so that less of one contact can pay for
    /// another).
    pub interference_pair_by_pair: bool,
    /// Slack kept under the joint bound, rad, so that the sampled bound holds densely.
    pub joint_slack_rad: f64,
    /// How far under the start's sampled error a joint the start already breaks is held,
    /// rad (0: at it; the search's second try when the dense check saw such a joint rise).
    pub broken_joint_margin_rad: f64,
    /// Objective evaluations of each Nelder–Mead stage of the nine together, after the
    /// block search (the objectives that do not simulate).
    pub evals_per_stage: usize,
    /// Objective evaluations of each Nelder–Mead stage of a simulated objective (each a
    /// simulation).
    pub simulated_evals_per_stage: usize,
    /// Objective evaluations of each stage of the toe-flat search a simulated objective's
    /// second start comes from.
    pub toe_flat_evals_per_stage: usize,
    /// Rounds of the block search over the three four-bars (the objectives that do not
    /// simulate).
    pub block_rounds: usize,
    /// Objective evaluations of each of the block search's Nelder–Mead runs: the first
    /// and the smaller restart after it.
    pub block_evals: [usize; 2],
    /// The grid over a four-bar's (a, φ₁, t) the block search ranks its starts on.
    pub block_grid: [usize; 3],
    /// The block search's Nelder–Mead runs from the best distinct grid points (besides
    /// the one from where the four-bar is).
    pub block_starts: usize,
}

impl Default for RefineSettings {
    fn default() -> Self {
        RefineSettings {
            samples: 48,
            interference_samples: crate::interference::SEARCH_SAMPLES,
            interference_margin_m: crate::interference::SEARCH_MARGIN_M,
            interference_pair_by_pair: false,
            joint_slack_rad: 0.02f64.to_radians(),
            broken_joint_margin_rad: 0.0,
            evals_per_stage: 1500,
            // The budgets below were chosen on the 24 generated designs of
            // tests/no_worse.rs and the templates, each with each objective
            // (docs/performance.md): the coarser block grid with two starts finds better
            // `body` and `takeoff` legs in sum than a 6 × 18 × 12 grid with six did, in
            // 0.6 of the time; `jump`'s 170 simulations a stage (from 250) and its
            // toe-flat start's 500 evaluations a stage (from 1500) take 0.68 of its time.
            simulated_evals_per_stage: 170,
            toe_flat_evals_per_stage: 500,
            block_rounds: 2,
            block_evals: [400, 200],
            block_grid: [4, 12, 8],
            block_starts: 2,
        }
    }
}

impl RefineSettings {
    /// The leg-level search of `--effort quick`: one round of the block search instead
    /// of two, its Nelder–Mead runs of 150 and 75 evaluations instead of 400 and 200,
    /// and a third of the evaluations of each stage of the nine together (for `jump`, a
    /// third of the simulations and of its toe-flat start's evaluations). The same
    /// figures and bounds, so its legs are real legs; the full search may find a better
    /// one.
    pub fn quick() -> RefineSettings {
        RefineSettings {
            evals_per_stage: 500,
            simulated_evals_per_stage: 57,
            toe_flat_evals_per_stage: 167,
            block_rounds: 1,
            block_evals: [150, 75],
            ..Self::default()
        }
    }
}

/// The gear model's take-off figures, the reference of the `takeoff` and `jump` objectives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// Toe-flat (massless): V⁻ m/s and its direction, °.
    pub toe_flat: Option<(f64, f64)>,
    /// Simulated, every part's mass: speed m/s and angle, ° (when it lifts off).
    pub simulated: Option<(f64, f64)>,
}

impl Reference {
    /// The gear model's figures for a design.
    pub fn of(design: &Design) -> Reference {
        Reference {
            toe_flat: estimate(design, Kinematics::Gear, &Parts::for_gear(design), false)
                .map(|t| (t.speed_minus_mps, t.angle_deg)),
            simulated: simulated(design, None),
        }
    }
}

/// The simulated take-off (every part's mass, the design's hold) of the gear model
/// (`None`) or a linkage: speed m/s and angle °, when it lifts off.
pub fn simulated(design: &Design, linkage: Option<&LegLinkage>) -> Option<(f64, f64)> {
    simulated_at(design, linkage, Grade::Full)
}

/// How finely a take-off is simulated.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Grade {
    /// As every figure the tool reports: [`crate::jump::TABLE_NODES`] table nodes, the
    /// integrator at [`crate::jump::RTOL`] and [`crate::jump::ATOL`].
    Full,
    /// The leg-level search's candidates: a table of [`SEARCH_TABLE_NODES`] nodes with
    /// the parts' rates from its own nodes ([`crate::jump::Rates::Stencil`]), the
    /// integrator at [`SEARCH_TOLERANCES`], events located to [`SEARCH_EVENT_TIME_S`],
    /// no samples recorded and no flight after lift-off to the hip's stop (the
    /// take-off's figures come from its events, not its samples, and end at lift-off).
    /// On the templates' legs the speed is within 3e-6 of the full simulation's,
    /// relative, and the angle within 2e-5° (the test
    /// `the_searchs_simulations_are_the_full_simulations_to_a_hair`). The table and the
    /// integrator alone took a simulation of the rook's leg from 2.15 to 0.93 ms; the
    /// events, the stop and the stencil took the `jump` run a further 0.84× and 0.87×.
    /// The search's leg is measured in full.
    Search,
}

/// Nodes of the kinematic table of [`Grade::Search`].
const SEARCH_TABLE_NODES: usize = 151;
/// Relative and absolute tolerance of [`Grade::Search`]'s integrator.
const SEARCH_TOLERANCES: (f64, f64) = (1e-7, 1e-9);
/// Time to which [`Grade::Search`] locates an event, s (the full simulation's
/// [`crate::jump::EVENT_TIME_S`] is 1e-12 s).
const SEARCH_EVENT_TIME_S: f64 = 1e-9;

/// [`simulated`] at a grade.
fn simulated_at(design: &Design, linkage: Option<&LegLinkage>, grade: Grade) -> Option<(f64, f64)> {
    use crate::jump::{Ending, Model, Rates, Settings, TABLE_NODES, Table, simulate};
    let model = linkage.map_or(Model::Gear, Model::Linkage);
    let mut settings = Settings::of(design);
    let (nodes, rates) = match grade {
        Grade::Full => (TABLE_NODES, Rates::Central),
        Grade::Search => {
            settings.tolerances = SEARCH_TOLERANCES;
            settings.event_time_s = SEARCH_EVENT_TIME_S;
            settings.sample_dt_s = f64::INFINITY;
            settings.follow_to_stop = false;
            (SEARCH_TABLE_NODES, Rates::Stencil)
        }
    };
    let table = Table::with_nodes(design, model, true, nodes, rates)?;
    let j = simulate(design, &table, &settings).ok()?;
    (j.ending == Ending::LiftOff).then(|| (j.speed_mps(), j.angle_deg()))
}

/// A leg's figures against the gear model, at `samples` hip intervals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figures {
    /// Worst error of knee, ankle and tmt, rad.
    pub joints_rad: [f64; 3],
    /// Largest Cg distance, m.
    pub cg_deviation_m: f64,
    /// Largest body pitch difference, rad.
    pub pitch_deviation_rad: f64,
    /// Toe-flat take-off: (V⁻ error %, direction error °).
    pub toe_flat: Option<(f64, f64)>,
    /// Simulated take-off: (speed error %, angle error °), when both lift off.
    pub simulated: Option<(f64, f64)>,
}

impl Figures {
    /// The worst of the three joint errors, rad.
    pub fn worst_joint_rad(&self) -> f64 {
        self.joints_rad.iter().copied().fold(0.0, f64::max)
    }

    /// The figure an objective minimises (see the module doc); `None` when it is
    /// undefined (no take-off).
    pub fn of(&self, objective: Objective) -> Option<f64> {
        match objective {
            Objective::Joints => Some(self.worst_joint_rad().to_degrees()),
            Objective::Body => Some(self.cg_deviation_m * 1e3 + self.pitch_deviation_rad.to_degrees()),
            Objective::Takeoff => self.toe_flat.map(|(v, a)| a.abs() + 2.0 * v.abs()),
            Objective::Jump => self.simulated.map(|(v, a)| a.abs() / 2.0 + v.abs()),
        }
    }
}

/// What [`Stroke::measure`] calls at each hip: (the hip's index, the leg's state there,
/// what the stroke has measured so far, the leg's pose there when the stroke made it);
/// `false` ends the stroke.
type HipVisit<'a> =
    dyn FnMut(usize, &crate::kinematics::LinkageDirections, &SoFar, Option<&LegPose>) -> bool + 'a;

/// What a leg's figures need of the gear model, sampled once.
struct Stroke {
    hips: Vec<f64>,
    /// Each hip's direction (cos, sin), for the leg solved in directions.
    hip_units: Vec<nalgebra::Vector2<f64>>,
    ideal: Vec<crate::kinematics::Posture>,
    gear_cg: Vec<nalgebra::Point2<f64>>,
    gear_body: Vec<f64>,
}

impl Stroke {
    fn new(design: &Design, samples: usize) -> Stroke {
        let g = &design.gear;
        let n = samples.max(2);
        let hips: Vec<f64> = (0..=n).map(|k| g.hip_at_fraction(k as f64 / n as f64)).collect();
        let ideal: Vec<_> = hips.iter().map(|&h| g.posture_at(h)).collect();
        let poses: Vec<_> = ideal.iter().map(|p| pose(&design.segments, p)).collect();
        Stroke {
            hip_units: hips.iter().map(|&h| crate::kinematics::unit(h)).collect(),
            hips,
            gear_cg: poses.iter().map(|p| p.cg).collect(),
            gear_body: poses.iter().map(|p| p.dir.body_rad).collect(),
            ideal,
        }
    }

    /// Joint errors, Cg and pitch deviations, hip by hip. `each(k, state, so_far, pose)`
    /// sees the leg's state at each hip `hips[k]`, in the order `order` gives (every
    /// index once; `None`: in order), with what the hips visited so far have measured and
    /// the leg's pose there when `body` has made it, and ends the stroke there by
    /// returning `false`. The figures are largest values, so the order does not change a
    /// bit of them. The Cg and pitch deviations are only measured when `body` is set (NaN
    /// otherwise).
    fn measure(
        &self,
        leg: &LegLinkage,
        body: bool,
        order: Option<&[usize]>,
        held: Option<&Held>,
        each: &mut HipVisit,
    ) -> Result<SoFar, Cut> {
        let mut m = SoFar::NONE;
        let n = self.hips.len();
        let turns = leg.direction_turns();
        for j in 0..n {
            let k = order.map_or(j, |o| o[j]);
            let st = match held {
                // The four-bars held solved once for the stroke: the rest from there.
                Some(h) => h.at[k].as_ref().and_then(|up| leg.solve_directions_after(up, &turns, h.n)),
                None => leg.solve_directions_upto(self.hips[k], self.hip_units[k], &turns, 3),
            }
            .ok_or(Cut::Unassembled)?;
            let (here, pose) = self.at(&leg.segments, k, &st, body);
            m = m.and(&here);
            if !each(k, &st, &m, pose.as_ref()) {
                return Err(Cut::Stopped);
            }
        }
        if !body {
            (m.cg_m, m.pitch_rad) = (f64::NAN, f64::NAN);
        }
        Ok(m)
    }

    /// What hip `hips[k]` alone measures of a leg in state `st`, and the leg's pose when
    /// `body` asks for it (of the leg's segments, so that the interference penalty can
    /// place the leg's parts from it).
    fn at(
        &self,
        segments: &crate::kinematics::Segments,
        k: usize,
        st: &crate::kinematics::LinkageDirections,
        body: bool,
    ) -> (SoFar, Option<LegPose>) {
        let mut m = SoFar::NONE;
        let posture = &st.pins.posture;
        for (i, j) in crate::kinematics::Joint::DRIVEN.into_iter().enumerate() {
            m.joints_rad[i] = (posture.get(j) - self.ideal[k].get(j)).abs();
        }
        let p = body.then(|| st.pose(segments));
        if let Some(p) = &p {
            m.cg_m = (p.cg - self.gear_cg[k]).norm();
            m.pitch_rad = wrap_pi(p.dir.body_rad - self.gear_body[k]).abs();
        }
        (m, p)
    }
}

/// The leg's parts at hip `h` as the leg-level search places them: solved in
/// directions ([`LegLinkage::solve_directions_upto`], `turns` the leg's own), its pose
/// made from them. The penalty's hips that are among the figures' take these bits from
/// the figures' states ([`Stroke::measure`]).
fn placed_at(
    leg: &LegLinkage,
    turns: &crate::kinematics::DirectionTurns,
    h: f64,
) -> Option<crate::interference::LegGeometry> {
    let st = leg.solve_directions_upto(h, crate::kinematics::unit(h), turns, 3)?;
    Some(geometry_of_pose(leg, st.pose(&leg.segments), &st.pins, h))
}

/// The leg solved at each hip of a [`Stroke`] as far as its first `n` four-bars
/// ([`LegLinkage::solve_pins_upto`]), for a search that holds them and changes the others:
/// the stroke then solves only the rest ([`LegLinkage::solve_pins_after`]), to the bit.
struct Held {
    n: usize,
    at: Vec<Option<crate::kinematics::LinkageDirections>>,
}

impl Held {
    /// The first `n` four-bars of `leg` at the stroke's hips; `None` for n = 0, which
    /// holds nothing.
    fn of(stroke: &Stroke, leg: &LegLinkage, n: usize) -> Option<Held> {
        let turns = leg.direction_turns();
        (n > 0).then(|| Held {
            n,
            at: stroke
                .hips
                .iter()
                .zip(&stroke.hip_units)
                .map(|(&h, &u)| leg.solve_directions_upto(h, u, &turns, n))
                .collect(),
        })
    }
}

/// What a stroke has measured up to a hip: the largest joint errors, rad, Cg distance, m,
/// and body pitch difference, rad.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SoFar {
    joints_rad: [f64; 3],
    cg_m: f64,
    pitch_rad: f64,
}

impl SoFar {
    /// Nothing measured yet.
    const NONE: SoFar = SoFar { joints_rad: [0.0; 3], cg_m: 0.0, pitch_rad: 0.0 };

    /// The largest of each figure of the two (`f64::max`: the same bits in either order).
    fn and(&self, o: &SoFar) -> SoFar {
        SoFar {
            joints_rad: std::array::from_fn(|i| self.joints_rad[i].max(o.joints_rad[i])),
            cg_m: self.cg_m.max(o.cg_m),
            pitch_rad: self.pitch_rad.max(o.pitch_rad),
        }
    }
}

/// Why a stroke's measurement ended before its last hip.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Cut {
    /// The leg does not assemble at a hip.
    Unassembled,
    /// The caller ended it.
    Stopped,
}

/// The figures of a leg against the gear model at `samples` hip intervals; the
/// simulated take-off only when `simulate` is set (it costs a simulation).
pub fn figures(
    design: &Design,
    leg: &LegLinkage,
    reference: &Reference,
    samples: usize,
    simulate: bool,
) -> Option<Figures> {
    figures_on(
        design,
        leg,
        reference,
        &Stroke::new(design, samples),
        &Parts::for_gear(design),
        Wants { body: true, toe_flat: true, simulated: simulate },
    )
}

/// Which of a leg's figures to measure; the joint errors always are. A figure left out
/// is NaN (the Cg and pitch deviations) or `None` (the take-offs).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Wants {
    /// The Cg and pitch deviations.
    body: bool,
    /// The toe-flat take-off.
    toe_flat: bool,
    /// The simulated take-off (it costs a simulation).
    simulated: bool,
}

impl Wants {
    /// The joint errors alone.
    const JOINTS: Wants = Wants { body: false, toe_flat: false, simulated: false };
}

fn figures_on(
    design: &Design,
    leg: &LegLinkage,
    reference: &Reference,
    stroke: &Stroke,
    gear_parts: &Parts,
    wants: Wants,
) -> Option<Figures> {
    let m = stroke.measure(leg, wants.body, None, None, &mut |_, _, _, _| true).ok()?;
    Some(partial(
        &m,
        if wants.toe_flat { toe_flat_of(design, leg, reference, gear_parts) } else { None },
        if wants.simulated { simulated_of(design, leg, reference, Grade::Full) } else { None },
    ))
}

/// The toe-flat take-off against the gear model's: (V⁻ error %, direction error °).
fn toe_flat_of(
    design: &Design,
    leg: &LegLinkage,
    reference: &Reference,
    gear_parts: &Parts,
) -> Option<(f64, f64)> {
    // The massless toe-flat estimate's V⁻ does not depend on the parts (only ω⁺ does).
    let (v0, a0) = reference.toe_flat?;
    let t = estimate(design, Kinematics::Linkage(leg), gear_parts, false)?;
    Some(((t.speed_minus_mps / v0 - 1.0) * 100.0, wrap_deg(t.angle_deg - a0)))
}

/// The simulated take-off against the gear model's: (speed error %, angle error °).
fn simulated_of(
    design: &Design,
    leg: &LegLinkage,
    reference: &Reference,
    grade: Grade,
) -> Option<(f64, f64)> {
    let (v0, a0) = reference.simulated?;
    let (v, a) = simulated_at(design, Some(leg), grade)?;
    Some(((v / v0 - 1.0) * 100.0, wrap_deg(a - a0)))
}

fn wrap_deg(x: f64) -> f64 {
    wrap_pi(x.to_radians()).to_degrees()
}

/// What the leg-level search minimises: an objective, or the toe-flat direction error
/// alone (the front).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Goal {
    Objective(Objective),
    ToeFlatDirection,
    SimulatedAngle,
}

impl Goal {
    fn figure(self, f: &Figures) -> Option<f64> {
        match self {
            Goal::Objective(o) => f.of(o),
            Goal::ToeFlatDirection => f.toe_flat.map(|(_, a)| a.abs()),
            Goal::SimulatedAngle => f.simulated.map(|(_, a)| a.abs()),
        }
    }

    fn simulates(self) -> bool {
        matches!(self, Goal::Objective(Objective::Jump) | Goal::SimulatedAngle)
    }

    /// The figures [`Goal::figure`] reads.
    fn wants(self) -> Wants {
        match self {
            Goal::Objective(Objective::Joints) => Wants::JOINTS,
            Goal::Objective(Objective::Body) => Wants { body: true, ..Wants::JOINTS },
            Goal::Objective(Objective::Takeoff) | Goal::ToeFlatDirection => {
                Wants { toe_flat: true, ..Wants::JOINTS }
            }
            Goal::Objective(Objective::Jump) | Goal::SimulatedAngle => {
                Wants { simulated: true, ..Wants::JOINTS }
            }
        }
    }
}

/// One bound's share of a candidate's penalty, by name (for [`Refined::binding`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Penalty {
    /// Link lengths, μ (relative length and rad).
    limits: f64,
    /// Joint errors above the bound, rad.
    joints: f64,
    /// Interference (sampled), m relative to the shortest segment.
    interference: f64,
}

impl Penalty {
    fn total(&self) -> f64 {
        self.limits + self.joints + self.interference
    }
}

/// Weight of the exact penalty, figure units per unit of violation.
const WEIGHT: f64 = 1e4;
/// Cost of a candidate that cannot be built or does not assemble.
const INFEASIBLE: f64 = 1e7;

/// The figures of what a stroke has measured, with the take-offs.
fn partial(m: &SoFar, toe_flat: Option<(f64, f64)>, simulated: Option<(f64, f64)>) -> Figures {
    Figures {
        joints_rad: m.joints_rad,
        cg_deviation_m: m.cg_m,
        pitch_deviation_rad: m.pitch_rad,
        toe_flat,
        simulated,
    }
}

/// The cost of a figure and a penalty. A figure that is undefined (no lift-off) costs as
/// much as a large error.
fn cost(figure: Option<f64>, p: &Penalty) -> f64 {
    figure.unwrap_or(1e3) + WEIGHT * p.total()
}

/// The leg-level search problem.
struct Problem<'a> {
    design: &'a Design,
    tasks: [Task; 3],
    limits: [Limits; 3],
    joint_bound_rad: [f64; 3],
    /// [`RefineSettings::broken_joint_margin_rad`].
    broken_joint_margin_rad: f64,
    /// What the start breaks already (limits, interference in sum): only more than that
    /// counts.
    allowance: (f64, f64),
    /// With [`RefineSettings::interference_pair_by_pair`]: what the start intrudes into
    /// the interference penalty's clearance, pair by pair ([`Layout::intrusion_parts`]) at
    /// each of the penalty's hips (indexed by the stroke's hip where they are shared, else
    /// by the penalty's own); only more than that counts, pair by pair.
    allowed: Option<Vec<Vec<f64>>>,
    stroke: Stroke,
    interference: Option<(Layout, Vec<f64>, f64)>,
    /// Which of the stroke's hips are the interference penalty's (all of its hips are,
    /// in order, when its samples divide the stroke's), so that the leg is solved there once.
    interference_at_stroke: Option<Vec<bool>>,
    reference: Reference,
    gear_parts: Parts,
    goal: Goal,
    d_ref_m: f64,
}

impl<'a> Problem<'a> {
    fn new(
        design: &'a Design,
        reference: &Reference,
        settings: &RefineSettings,
        goal: Goal,
        joint_bound_rad: f64,
    ) -> Problem<'a> {
        let g = &design.gear;
        let interference = design.linkage.interference_in_search.then(|| {
            let n = settings.interference_samples.max(1);
            let hips: Vec<f64> = (0..=n).map(|k| g.hip_at_fraction(k as f64 / n as f64)).collect();
            (Layout::new(design, [true; 3]), hips, settings.interference_margin_m)
        });
        let tasks = design.fourbars.map(|f| f.task);
        let stroke = Stroke::new(design, settings.samples);
        let interference_at_stroke = interference.as_ref().and_then(|(_, hips, _)| {
            let mut at = vec![false; stroke.hips.len()];
            let mut from = 0;
            for h in hips {
                let k = from + stroke.hips[from..].iter().position(|s| s.to_bits() == h.to_bits())?;
                at[k] = true;
                from = k + 1;
            }
            Some(at)
        });
        Problem {
            design,
            tasks,
            limits: design.fourbars.map(|f| f.limits),
            joint_bound_rad: [joint_bound_rad - settings.joint_slack_rad; 3],
            broken_joint_margin_rad: settings.broken_joint_margin_rad,
            allowance: (0.0, 0.0),
            allowed: settings.interference_pair_by_pair.then(Vec::new),
            stroke,
            interference,
            interference_at_stroke,
            reference: *reference,
            gear_parts: Parts::for_gear(design),
            goal,
            d_ref_m: tasks.iter().map(|t| t.d_m).fold(f64::INFINITY, f64::min),
        }
    }

    /// Lets a candidate break what the start `x0` breaks already, and no more: a joint
    /// over the bound may stay as far over it, limits and interference as far off.
    fn allow(&mut self, x0: &[f64; 9]) {
        if let Some(leg) = self.leg(x0)
            && let Some(f) =
                figures_on(self.design, &leg, &self.reference, &self.stroke, &self.gear_parts, Wants::JOINTS)
        {
            for i in 0..3 {
                self.joint_bound_rad[i] =
                    self.joint_bound_rad[i].max(f.joints_rad[i] + 1e-9 - self.broken_joint_margin_rad);
            }
        }
        if let (_, _, Some(p)) = self.evaluate(x0) {
            self.allowance = (p.limits, if self.allowed.is_some() { 0.0 } else { p.interference });
        }
        if self.allowed.is_none() {
            return;
        }
        if let (Some(leg), Some((layout, hips, margin))) = (self.leg(x0), &self.interference) {
            let turns = leg.direction_turns();
            let parts = |h: f64| {
                let mut v = Vec::new();
                layout.intrusion_parts(&placed_at(&leg, &turns, h)?, *margin, &mut v)?;
                Some(v)
            };
            // By the penalty's hip slots (see `allowed`); none when the start cannot be placed.
            let allowed: Option<Vec<Vec<f64>>> = match &self.interference_at_stroke {
                Some(at) => self
                    .stroke
                    .hips
                    .iter()
                    .zip(at)
                    .map(|(&h, &on)| if on { parts(h) } else { Some(Vec::new()) })
                    .collect(),
                None => hips.iter().map(|&h| parts(h)).collect(),
            };
            if let Some(a) = allowed {
                self.allowed = Some(a);
            }
        }
    }

    /// What the start is allowed to intrude at the penalty's hip slot `k` (see
    /// [`Problem::allowed`]).
    fn allowed_at(&self, k: usize) -> &[f64] {
        self.allowed.as_ref().and_then(|a| a.get(k)).map_or(&[], |v| v.as_slice())
    }

    fn leg(&self, x: &[f64; 9]) -> Option<LegLinkage> {
        let mut fbs = [None; 3];
        for i in 0..3 {
            let ch = Choice { a_m: x[3 * i], phi1_rad: x[3 * i + 1], t_m: x[3 * i + 2] };
            if !(ch.a_m > 0.0) {
                return None;
            }
            fbs[i] = Some(construct(&self.tasks[i], &ch)?);
        }
        let [Some(k), Some(a), Some(t)] = fbs else { return None };
        Some(LegLinkage { segments: self.design.segments, gear: self.design.gear, fourbars: [k, a, t] })
    }

    /// (cost, figure, penalty); the figure is `None` for a candidate that cannot be measured.
    fn evaluate(&self, x: &[f64; 9]) -> (f64, Option<f64>, Option<Penalty>) {
        self.evaluate_in(x, f64::INFINITY, None)
    }

    /// [`Problem::evaluate`] for [`nelder_mead_bounded`]: once a lower bound of the cost
    /// reaches `above` (when `above` ≤ [`INFEASIBLE`]), it stops and returns that bound,
    /// with no figure and no penalty. The bound is the figure and the penalties of the
    /// hips measured so far (each a largest value or a sum of terms ≥ 0, so it can only
    /// grow); the toe-flat take-off is measured before the stroke, the simulated one after
    /// it. The stroke's hips are visited in `order` (`None`: the stroke's own; see
    /// [`Problem::visit_order`]), which changes where it stops and not a bit of a cost it
    /// runs on to: the figures are largest values, and the interference penalty is summed
    /// in the stroke's order once the stroke is done. While it is under way the bound takes
    /// the sum so far in the order visited, lowered by far more (10⁻⁹ of it) than that
    /// sum's rounding can differ from the stroke-order one (n·ε), so that it stays a lower
    /// bound. The cost of a candidate it does not stop at is the same bits as the whole
    /// evaluation's.
    fn evaluate_in(
        &self,
        x: &[f64; 9],
        above: f64,
        order: Option<&[usize]>,
    ) -> (f64, Option<f64>, Option<Penalty>) {
        self.evaluate_held(x, above, order, None)
    }

    /// [`Problem::evaluate_in`] with the leg's first four-bars solved over the stroke
    /// once (`held`, made from a point with the same choices for them as `x`): the same
    /// bits.
    fn evaluate_held(
        &self,
        x: &[f64; 9],
        above: f64,
        order: Option<&[usize]>,
        held: Option<&Held>,
    ) -> (f64, Option<f64>, Option<Penalty>) {
        let Some(leg) = self.leg(x) else { return (INFEASIBLE * 10.0, None, None) };
        let mut limits = 0.0;
        for (s, lim) in leg.fourbars.iter().zip(&self.limits) {
            match violation(s, lim) {
                Some(v) => limits += v,
                None => return (INFEASIBLE, None, None),
            }
        }
        let limits = (limits - self.allowance.0).max(0.0);
        let wants = self.goal.wants();
        let toe_flat = if wants.toe_flat {
            toe_flat_of(self.design, &leg, &self.reference, &self.gear_parts)
        } else {
            None
        };
        let stops = above <= INFEASIBLE;
        // The interference penalty at its hips: from the states the figures solve the leg
        // in where its hips are among theirs, else solved again after the stroke.
        let shared = self.interference.as_ref().zip(self.interference_at_stroke.as_ref());
        let mut intrusions = vec![0.0; if shared.is_some() { self.stroke.hips.len() } else { 0 }];
        let (mut so_far, mut placed, mut bound) = (0.0, true, f64::NAN);
        let mut each =
            |k: usize, st: &crate::kinematics::LinkageDirections, m: &SoFar, p: Option<&LegPose>| {
                if let Some(((layout, _, margin), at)) = shared
                    && at[k]
                {
                    // The pose the body's figures made, when they made it: the same bits.
                    let p = p.copied().unwrap_or_else(|| st.pose(&leg.segments));
                    let g = geometry_of_pose(&leg, p, &st.pins, self.stroke.hips[k]);
                    match layout.intrusion_beyond(&g, *margin, self.allowed_at(k)) {
                        Some(d) => {
                            intrusions[k] = d / self.d_ref_m;
                            so_far += intrusions[k];
                        }
                        None => {
                            placed = false;
                            return false;
                        }
                    }
                }
                if stops {
                    bound = self.floor(limits, toe_flat, m, so_far * (1.0 - 1e-9));
                    if bound >= above {
                        return false;
                    }
                }
                true
            };
        let m = match self.stroke.measure(&leg, wants.body, order, held, &mut each) {
            Ok(m) => m,
            Err(Cut::Stopped) if placed => return (bound, None, None),
            Err(_) => return (INFEASIBLE, None, None),
        };
        // In the stroke's order (the hips the penalty does not sample hold 0).
        let mut interference = intrusions.iter().fold(0.0, |sum, d| sum + d);
        if let Some((layout, hips, margin)) = &self.interference
            && shared.is_none()
        {
            let turns = leg.direction_turns();
            for (q, &h) in hips.iter().enumerate() {
                match placed_at(&leg, &turns, h)
                    .and_then(|g| layout.intrusion_beyond(&g, *margin, self.allowed_at(q)))
                {
                    Some(d) => interference += d / self.d_ref_m,
                    None => return (INFEASIBLE, None, None),
                }
            }
        }
        if wants.simulated && stops {
            let bound = self.floor(limits, toe_flat, &m, interference);
            if bound >= above {
                return (bound, None, None);
            }
        }
        let simulated = if wants.simulated {
            simulated_of(self.design, &leg, &self.reference, Grade::Search)
        } else {
            None
        };
        let p = self.penalty(limits, &m, interference);
        let figure = self.goal.figure(&partial(&m, toe_flat, simulated));
        (cost(figure, &p), figure, Some(p))
    }

    /// The penalty of what a stroke has measured, with the limits' share and the
    /// interference so far.
    fn penalty(&self, limits: f64, m: &SoFar, interference: f64) -> Penalty {
        Penalty {
            limits,
            joints: m.joints_rad.iter().zip(&self.joint_bound_rad).map(|(e, b)| (e - b).max(0.0)).sum(),
            interference: (interference - self.allowance.1).max(0.0),
        }
    }

    /// A lower bound of the cost from what a stroke has measured: before the simulation,
    /// the simulated figure is only known to be ≥ 0.
    fn floor(&self, limits: f64, toe_flat: Option<(f64, f64)>, m: &SoFar, interference: f64) -> f64 {
        let figure = if self.goal.wants().simulated {
            Some(0.0)
        } else {
            self.goal.figure(&partial(m, toe_flat, None))
        };
        cost(figure, &self.penalty(limits, m, interference))
    }

    /// An order of the stroke's hips for [`Problem::evaluate_in`], from the leg at `x`:
    /// greedily, the hip that raises its lower bound of the cost the most, then the rest by
    /// how near their joint errors come to the bound, nearest first (ties in the stroke's
    /// order). Points near `x` tend to have their largest errors at the same hips, so
    /// their evaluations stop sooner. `None` when the leg at `x` cannot be measured.
    fn visit_order(&self, x: &[f64; 9]) -> Option<Vec<usize>> {
        let leg = self.leg(x)?;
        let body = self.goal.wants().body;
        let shared = self.interference.as_ref().zip(self.interference_at_stroke.as_ref());
        let mut hips = Vec::with_capacity(self.stroke.hips.len());
        let turns = leg.direction_turns();
        for (k, &h) in self.stroke.hips.iter().enumerate() {
            // As the evaluation solves and places the leg.
            let st = leg.solve_directions_upto(h, self.stroke.hip_units[k], &turns, 3)?;
            let d = match shared {
                Some(((layout, _, margin), at)) if at[k] => {
                    layout.intrusion_beyond(
                        &geometry_of_pose(&leg, st.pose(&leg.segments), &st.pins, h),
                        *margin,
                        self.allowed_at(k),
                    )? / self.d_ref_m
                }
                _ => 0.0,
            };
            let (m, _) = self.stroke.at(&leg.segments, k, &st, body);
            let near = (0..3).map(|i| m.joints_rad[i] / self.joint_bound_rad[i]).fold(0.0, f64::max);
            hips.push((k, m, d, near));
        }
        let (mut m, mut d) = (SoFar::NONE, 0.0);
        let mut order = Vec::with_capacity(hips.len());
        let mut floor = self.floor(0.0, None, &m, d);
        loop {
            let mut best: Option<(usize, f64)> = None;
            for (i, (_, mk, dk, _)) in hips.iter().enumerate() {
                let f = self.floor(0.0, None, &m.and(mk), d + dk);
                if f > floor && best.is_none_or(|b| f > b.1) {
                    best = Some((i, f));
                }
            }
            let Some((i, f)) = best else { break };
            let (k, mk, dk, _) = hips.remove(i);
            (m, d, floor) = (m.and(&mk), d + dk, f);
            order.push(k);
        }
        hips.sort_by(|p, q| q.3.total_cmp(&p.3).then(p.0.cmp(&q.0)));
        order.extend(hips.iter().map(|h| h.0));
        Some(order)
    }

    /// Block coordinate search: each four-bar in turn, the others held, searched
    /// globally over its three choices (the grid of [`grid_choices`], then
    /// Nelder–Mead from the best distinct grid points and from where it is, each run of
    /// `evals_per_run` evaluations and a smaller restart), `rounds` times over the three.
    /// (best point, its cost, evaluations.)
    fn block_search(
        &self,
        x0: [f64; 9],
        rounds: usize,
        grid: [usize; 3],
        starts: usize,
        evals_per_run: [usize; 2],
    ) -> ([f64; 9], f64, usize) {
        use rayon::prelude::*;
        let (mut x, mut v) = (x0, self.evaluate(&x0).0);
        let mut evals = 1;
        for _ in 0..rounds {
            for i in 0..3 {
                let task = &self.tasks[i];
                let base = x;
                let with = |b: [f64; 3]| {
                    let mut y = base;
                    y[3 * i..3 * i + 3].copy_from_slice(&b);
                    y
                };
                // Four-bar i alone changes: the ones before it are solved over the stroke once.
                let held = self.leg(&base).and_then(|leg| Held::of(&self.stroke, &leg, i));
                let held = held.as_ref();
                let points: Vec<[f64; 3]> = grid_choices(task, &self.limits[i], grid)
                    .into_iter()
                    .map(|c| [c.a_m, c.phi1_rad, c.t_m])
                    .collect();
                let mut scored: Vec<(f64, [f64; 3])> =
                    points.par_iter().map(|b| (self.screen(&with(*b), i, held), *b)).collect();
                evals += scored.len();
                scored.sort_by(|p, q| p.0.total_cmp(&q.0));
                let mut from: Vec<[f64; 3]> = vec![[x[3 * i], x[3 * i + 1], x[3 * i + 2]]];
                for (_, b) in &scored {
                    if from.len() > starts {
                        break;
                    }
                    let far = from.iter().all(|f| {
                        (f[0] / b[0]).ln().abs() > 0.2
                            || wrap_pi(f[1] - b[1]).abs() > 0.3
                            || (f[2] - b[2]).abs() > 0.2 * task.d_m
                    });
                    if far {
                        from.push(*b);
                    }
                }
                let step = [0.1 * task.d_m, 0.15, 0.1 * task.d_m];
                let runs: Vec<([f64; 3], f64, usize)> = from
                    .par_iter()
                    .map(|b| {
                        let order = self.visit_order(&with(*b));
                        let mut f = |y: &[f64; 3], above: f64| {
                            self.evaluate_held(&with(*y), above, order.as_deref(), held).0
                        };
                        let [first, then] = evals_per_run;
                        let (y, c, n) = nelder_mead_bounded(&mut f, *b, step, first);
                        let small = [step[0] * 0.1, step[1] * 0.1, step[2] * 0.1];
                        let (y2, c2, n2) = nelder_mead_bounded(&mut f, y, small, then);
                        if c2 < c { (y2, c2, n + n2) } else { (y, c, n + n2) }
                    })
                    .collect();
                for (y, c, n) in runs {
                    evals += n;
                    if c < v {
                        v = c;
                        x = base;
                        x[3 * i..3 * i + 3].copy_from_slice(&y);
                    }
                }
            }
        }
        (x, v, evals)
    }

    /// The cost for ranking grid points of four-bar `i`: a candidate that breaks its own
    /// limits is ranked by how far, without measuring the leg.
    fn screen(&self, x: &[f64; 9], i: usize, held: Option<&Held>) -> f64 {
        let ch = Choice { a_m: x[3 * i], phi1_rad: x[3 * i + 1], t_m: x[3 * i + 2] };
        match construct(&self.tasks[i], &ch).and_then(|s| violation(&s, &self.limits[i])) {
            None => INFEASIBLE,
            Some(v) if v > 0.0 => INFEASIBLE / 10.0 * (1.0 + v),
            Some(_) => self.evaluate_held(x, f64::INFINITY, None, held).0,
        }
    }

    /// Nelder–Mead from x0, restarted at shrinking steps; (best point, its cost, evaluations).
    fn minimise(&self, x0: [f64; 9], evals_per_stage: usize, scales: &[f64]) -> ([f64; 9], f64, usize) {
        let (mut x, mut v) = (x0, self.evaluate(&x0).0);
        let mut evals = 1;
        for &scale in scales {
            let order = self.visit_order(&x);
            let mut f = |x: &[f64; 9], above: f64| self.evaluate_in(x, above, order.as_deref()).0;
            let mut step = [0.0; 9];
            for i in 0..3 {
                let d = self.tasks[i].d_m;
                step[3 * i] = scale * d;
                step[3 * i + 1] = scale;
                step[3 * i + 2] = scale * d;
            }
            let (xn, vn, n) = nelder_mead_bounded(&mut f, x, step, evals_per_stage);
            evals += n;
            if vn < v {
                x = xn;
                v = vn;
            }
        }
        (x, v, evals)
    }
}

/// The leg-level problem of an objective as a function of the nine choices (knee,
/// ankle, tmt; each a, φ₁, t), for checking a search against an independent global
/// method (`examples/global_check.rs`): the figure at [`RefineSettings::samples`] hip
/// intervals (a simulated one as the search simulates its candidates, coarser than the
/// reported figures) plus the exact penalties of [`refine`] (limits, the joint bound,
/// the sampled interference check), with nothing allowed.
pub struct LegProblem<'a> {
    problem: Problem<'a>,
}

impl<'a> LegProblem<'a> {
    /// The problem of `objective` on `design`.
    pub fn new(design: &'a Design, objective: Objective, settings: &RefineSettings) -> LegProblem<'a> {
        let reference = Reference::of(design);
        let goal = Goal::Objective(objective);
        LegProblem { problem: Problem::new(design, &reference, settings, goal, design.linkage.max_error_rad) }
    }

    /// The cost of a point: the figure plus the penalties (a large constant where the
    /// leg cannot be built or does not assemble).
    pub fn cost(&self, x: &[f64; 9]) -> f64 {
        self.problem.evaluate(x).0
    }

    /// The figure of a point and whether it breaks no bound.
    pub fn figure(&self, x: &[f64; 9]) -> Option<(f64, bool)> {
        let (_, f, p) = self.problem.evaluate(x);
        Some((f?, p?.total() == 0.0))
    }

    /// The four-bars of a point, when they can be built.
    pub fn fourbars(&self, x: &[f64; 9]) -> Option<[Synthesised; 3]> {
        self.problem.leg(x).map(|l| l.fourbars)
    }

    /// The box the nine choices are searched in: for each four-bar, a between the link
    /// limits, φ₁ round the circle, t over ±(longest link + d), as the four-bar search's.
    pub fn bounds(&self) -> [(f64, f64); 9] {
        let mut b = [(0.0, 0.0); 9];
        for i in 0..3 {
            let (lim, d) = (&self.problem.limits[i], self.problem.tasks[i].d_m);
            b[3 * i] = (lim.min_link_m.max(1e-6 * d), lim.max_link_m);
            b[3 * i + 1] = (-std::f64::consts::PI, std::f64::consts::PI);
            b[3 * i + 2] = (-(lim.max_link_m + d), lim.max_link_m + d);
        }
        b
    }

    /// The nine choices of a leg.
    pub fn point(fourbars: &[Synthesised; 3]) -> [f64; 9] {
        choices(fourbars)
    }
}

fn choices(fbs: &[Synthesised; 3]) -> [f64; 9] {
    let mut x = [0.0; 9];
    for (i, s) in fbs.iter().enumerate() {
        x[3 * i] = s.choice.a_m;
        x[3 * i + 1] = s.choice.phi1_rad;
        x[3 * i + 2] = s.choice.t_m;
    }
    x
}

/// The outcome of the leg-level search.
#[derive(Debug, Clone, PartialEq)]
pub struct Refined {
    /// The leg to use: the search's when it is adopted, else the start.
    pub fourbars: [Synthesised; 3],
    /// Whether the search's leg replaced the start.
    pub adopted: bool,
    /// The objective's figure of the start (dense samples).
    pub figure_before: Option<f64>,
    /// The search's leg's figure (dense samples), adopted or not.
    pub figure_after: Option<f64>,
    /// Objective evaluations spent.
    pub evaluations: usize,
    /// The bounds the search's leg sits on, in words (what stops the figure going lower).
    pub binding: Vec<String>,
    /// Why the search's leg was not adopted, when it was not.
    pub rejected: Option<String>,
}

/// The checks a leg fails ([`crate::failure::Failure::check`]): the verification's
/// bounds and, when the design asks for it, the whole-stroke interference check of the
/// leg as built (its plate stack solved, [`crate::interference::plate_stack`]: the check
/// the leg's analysis reports).
fn failed_checks(design: &Design, leg: &LegLinkage, verify_samples: usize, tolerance_m: f64) -> Vec<String> {
    checked(design, leg, verify_samples, tolerance_m).0
}

/// How far above the joints leg's error a joint it already breaks may come on the dense
/// check, rad: where the search holds that joint at its bound, the dense check can see it
/// higher by a hair (under this on the 24 generated designs of tests/no_worse.rs; far
/// below the report's 1e-4°).
const JOINT_RISE_RAD: f64 = 1e-7;

/// The first joint `base` breaks (above `max_error`) whose dense worst error (`joints`,
/// rad) comes higher than `base`'s by more than [`JOINT_RISE_RAD`], and by how much, rad.
fn broken_joint_rise(design: &Design, base: &[f64; 3], joints: &[f64; 3]) -> Option<(usize, f64)> {
    let bound = design.linkage.max_error_rad;
    (0..3)
        .find(|&k| base[k] > bound && joints[k] > base[k] + JOINT_RISE_RAD)
        .map(|k| (k, joints[k] - base[k]))
}

/// The checks a leg fails, as [`failed_checks`] names them, and the worst error of each
/// of its driven joints on the same dense verification, rad.
fn checked(
    design: &Design,
    leg: &LegLinkage,
    verify_samples: usize,
    tolerance_m: f64,
) -> (Vec<String>, [f64; 3]) {
    let v = crate::verify::verify(design, leg, verify_samples);
    let mut joints = [0.0; 3];
    for (j, c) in joints.iter_mut().zip(&v.joints) {
        *j = c.worst_error_rad;
    }
    let mut out: Vec<String> = v.failures.iter().map(|f| f.check()).collect();
    if design.linkage.interference_in_search {
        // Checked in the search's own layers (`Layout::new`), a leg whose plates the
        // stack moves apart (the rook's, its tmt coupler a layer past the knee's four-bar)
        // was held to contacts its analysis does not have.
        let parts = Parts::for_linkage(design, leg.link_lengths());
        let (_, i) = crate::interference::plate_stack(design, leg, &parts, tolerance_m);
        out.extend(i.interference.iter().map(|f| format!("interference {} {}", f.parts[0], f.parts[1])));
    }
    out.sort();
    out.dedup();
    (out, joints)
}

/// Searches the three four-bars together from `start` for `objective` (see the module
/// doc), under the design's joint bound `max_error`. The search's leg is re-measured at
/// `verify_samples` hip intervals and checked over the whole stroke (interference to
/// `tolerance_m`); it is adopted when its figure is lower than the start's, it fails no
/// check `rules` (the joints leg: `start` itself, or the leg the objective's other start
/// was searched from) passes, and no joint `rules` breaks already comes higher on the
/// dense check. When only the whole-stroke interference check rejects it, the search runs
/// once more with the stricter sampled penalty (every hip of the figures, twice the
/// margin, [`RefineSettings::interference_pair_by_pair`]); when a broken joint rose, once
/// more with that joint held under the start's error by twice the rise
/// ([`RefineSettings::broken_joint_margin_rad`]). That leg is judged the same way.
pub fn refine(
    design: &Design,
    start: &[Synthesised; 3],
    rules: &[Synthesised; 3],
    objective: Objective,
    settings: &RefineSettings,
    verify_samples: usize,
    tolerance_m: f64,
) -> Refined {
    let goal = Goal::Objective(objective);
    let reference = Reference::of(design);
    let (mut x, mut evaluations, mut binding) =
        search(design, &reference, start, goal, design.linkage.max_error_rad, settings);
    let leg_of =
        |f: &[Synthesised; 3]| LegLinkage { segments: design.segments, gear: design.gear, fourbars: *f };
    let dense_figure = |f: &[Synthesised; 3]| {
        figures(design, &leg_of(f), &reference, verify_samples, goal.simulates())
            .and_then(|x| goal.figure(&x))
    };
    let before = dense_figure(start);
    let (rules_fails, rules_joints) = checked(design, &leg_of(rules), verify_samples, tolerance_m);
    // Why a searched leg is not adopted, if it is not; whether only the whole-stroke
    // interference check stands in its way; and how far a joint the joints leg breaks
    // already rose on the dense check (0 when none did), rad.
    let judge = |x: &[Synthesised; 3], after: Option<f64>| -> (Option<String>, bool, f64) {
        match (before, after) {
            (_, None) => {
                (Some("the search's leg has no figure (it does not take off)".to_string()), false, 0.0)
            }
            (Some(b), Some(a)) if a >= b => {
                (Some(format!("no lower figure than the joints leg's ({b:.4})")), false, 0.0)
            }
            _ => {
                let (fx, joints) = checked(design, &leg_of(x), verify_samples, tolerance_m);
                // A joint the joints leg already breaks may stay as broken, no more (the
                // search bounds it at its sampled hips; the dense check sees between them).
                if let Some((k, rise_rad)) = broken_joint_rise(design, &rules_joints, &joints) {
                    let why = format!(
                        "its {} joint's error rises above the joints leg's ({:.4}° against {:.4}°)",
                        crate::kinematics::Joint::DRIVEN[k].name(),
                        joints[k].to_degrees(),
                        rules_joints[k].to_degrees()
                    );
                    return (Some(why), false, rise_rad);
                }
                let new: Vec<&String> = fx.iter().filter(|c| !rules_fails.contains(c)).collect();
                let only_interference = new.iter().all(|c| c.starts_with("interference "));
                let why = (!new.is_empty()).then(|| {
                    format!(
                        "it fails checks the joints leg passes: {}",
                        new.iter().map(|c| c.as_str()).collect::<Vec<_>>().join(", ")
                    )
                });
                (why, only_interference, 0.0)
            }
        }
    };
    let mut after = dense_figure(&x);
    let (mut rejected, only_interference, rise_rad) = judge(&x, after);
    // The second try, when only the sampled checks let the leg through.
    let stricter = if rejected.is_none() {
        None
    } else if rise_rad > 0.0 {
        // The search holds a joint the start already breaks at the start's error on its
        // sampled hips, and the dense check saw it rise between them: hold that joint
        // under it by twice the rise.
        Some(RefineSettings { broken_joint_margin_rad: 2.0 * rise_rad, ..*settings })
    } else if only_interference {
        // The sampled interference penalty let a contact through: between its hips, or
        // paid for by less of a contact the start has. The penalty at every hip of the
        // figures, twice the margin and the start's intrusions allowed pair by pair.
        Some(RefineSettings {
            interference_samples: settings.samples.max(settings.interference_samples),
            interference_margin_m: 2.0 * settings.interference_margin_m,
            interference_pair_by_pair: true,
            ..*settings
        })
    } else {
        None
    };
    if let Some(stricter) = stricter {
        // Search again so, and take that leg if it passes.
        let (x2, n2, binding2) =
            search(design, &reference, start, goal, design.linkage.max_error_rad, &stricter);
        evaluations += n2;
        let after2 = dense_figure(&x2);
        if judge(&x2, after2).0.is_none() {
            (x, after, binding, rejected) = (x2, after2, binding2, None);
        }
    }
    Refined {
        fourbars: if rejected.is_none() { x } else { *start },
        adopted: rejected.is_none(),
        figure_before: before,
        figure_after: after,
        evaluations,
        binding,
        rejected,
    }
}

/// The leg-level search for a goal under a joint bound from `start`: (the leg,
/// evaluations, the bounds it sits on).
fn search(
    design: &Design,
    reference: &Reference,
    start: &[Synthesised; 3],
    goal: Goal,
    joint_bound_rad: f64,
    settings: &RefineSettings,
) -> ([Synthesised; 3], usize, Vec<String>) {
    let mut problem = Problem::new(design, reference, settings, goal, joint_bound_rad);
    let x0 = choices(start);
    problem.allow(&x0);
    let (c0, _, p0) = problem.evaluate(&x0);
    let (scales, evals): (&[f64], usize) = if goal.simulates() {
        (&[0.02, 0.005], settings.simulated_evals_per_stage)
    } else {
        (&[0.1, 0.03, 0.01, 0.003], settings.evals_per_stage)
    };
    // From one start: (the point, its cost and penalty, evaluations).
    let from = |s: [f64; 9]| {
        let (s, mut n) = if goal.simulates() {
            (s, 0)
        } else {
            let (y, _, n) = problem.block_search(
                s,
                settings.block_rounds,
                settings.block_grid,
                settings.block_starts,
                settings.block_evals,
            );
            (y, n)
        };
        let (x, _, m) = problem.minimise(s, evals, scales);
        n += m;
        let (c, _, p) = problem.evaluate(&x);
        (x, c, p, n)
    };
    // The starts side by side (each its own run, so the same bits on any threads): the
    // leg itself, and for a simulated goal the toe-flat optimum, most of the way to the
    // simulated one and cheap.
    let (first, second) = rayon::join(
        || from(x0),
        || {
            goal.simulates().then(|| {
                let mut tf = Problem::new(
                    design,
                    reference,
                    settings,
                    Goal::Objective(Objective::Takeoff),
                    joint_bound_rad,
                );
                tf.allow(&x0);
                let (x, _, n) = tf.minimise(x0, settings.toe_flat_evals_per_stage, &[0.1, 0.03, 0.01]);
                let (x, c, p, m) = from(x);
                (x, c, p, n + m)
            })
        },
    );
    let mut evaluations = 1;
    let mut best = (x0, c0, p0);
    for (x, c, p, n) in [Some(first), second].into_iter().flatten() {
        evaluations += n;
        // Only a candidate that breaks no bound replaces the best so far (or one that
        // breaks less, when that itself breaks one).
        let clean = p.is_some_and(|p| p.total() == 0.0);
        let best_clean = best.2.is_some_and(|p| p.total() == 0.0);
        if (clean && (!best_clean || c < best.1)) || (!best_clean && c < best.1) {
            best = (x, c, p);
        }
    }
    let fourbars = problem.leg(&best.0).map_or(*start, |l| l.fourbars);
    let binding = binding(&problem, &best.0);
    (fourbars, evaluations, binding)
}

/// The bounds a result sits on: each bound is loosened by a little in turn and the
/// figure re-measured a few steps away; a bound whose loosening lets the figure fall
/// binds. Reported in words with the slack it has.
fn binding(problem: &Problem, x: &[f64; 9]) -> Vec<String> {
    let Some(leg) = problem.leg(x) else { return vec![] };
    let mut out = Vec::new();
    let d = &problem.design.linkage;
    for (spec, (s, lim)) in FOURBARS.iter().zip(leg.fourbars.iter().zip(&problem.limits)) {
        if let Some((lo, hi)) = s.transmission_range() {
            let slack =
                (lo - lim.min_transmission_rad).min(std::f64::consts::PI - lim.min_transmission_rad - hi);
            if slack < 0.2f64.to_radians() {
                out.push(format!(
                    "{} four-bar: transmission angle at its bound ({:.1}°)",
                    spec.label,
                    lim.min_transmission_rad.to_degrees()
                ));
            }
        }
        for (name, len) in
            [("input horn", s.fourbar.a_m), ("output horn", s.fourbar.b_m), ("coupler", s.fourbar.c_m)]
        {
            if len > lim.max_link_m * 0.995 {
                out.push(format!(
                    "{} four-bar: {name} at max_link ({:.1} mm = {} × {:.1} mm)",
                    spec.label,
                    lim.max_link_m * 1e3,
                    d.max_link_ratio,
                    s.task.d_m * 1e3
                ));
            }
            if len < lim.min_link_m * 1.005 {
                out.push(format!(
                    "{} four-bar: {name} at the shortest makeable link ({:.1} mm)",
                    spec.label,
                    lim.min_link_m * 1e3
                ));
            }
        }
    }
    if let Some(f) = figures_on(
        problem.design,
        &leg,
        &problem.reference,
        &problem.stroke,
        &problem.gear_parts,
        Wants::JOINTS,
    ) {
        for ((j, e), b) in
            crate::kinematics::Joint::DRIVEN.iter().zip(f.joints_rad).zip(problem.joint_bound_rad)
        {
            if e > b - 0.05f64.to_radians() {
                out.push(format!(
                    "{} joint error at max_error ({:.2}°)",
                    j.name(),
                    problem.design.linkage.max_error_rad.to_degrees()
                ));
            }
        }
    }
    if let Some((layout, hips, margin)) = &problem.interference {
        // Within 0.1 mm of the clearance plus margin somewhere.
        let turns = leg.direction_turns();
        let near = hips
            .iter()
            .filter_map(|&h| placed_at(&leg, &turns, h).and_then(|g| layout.intrusion(&g, margin + 0.1e-3)))
            .any(|d| d > 0.0);
        if near {
            out.push(format!(
                "interference: parts within 0.1 mm of the clearance ({:.1} mm) + margin ({:.1} mm)",
                problem.design.fabrication.clearance_m * 1e3,
                margin * 1e3
            ));
        }
    }
    out
}

/// One point of the trade-off front.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontPoint {
    /// Where it comes from: `front-toe-flat` or `front-simulated` (a step of the ε sweep
    /// minimising that direction error) or an objective's name.
    pub source: String,
    /// The joint bound it was searched under, rad.
    pub bound_rad: f64,
    /// The leg.
    pub fourbars: [Synthesised; 3],
    /// Its figures (dense hip samples, simulated take-off included).
    pub figures: Figures,
    /// Checks it fails: the verification's bounds and the whole-stroke interference.
    pub failed_checks: Vec<String>,
}

/// The trade-off between the worst joint error and the take-off direction error.
#[derive(Debug, Clone, PartialEq)]
pub struct Front {
    /// The ε sweep, tightest bound first, then the four objectives' legs.
    pub points: Vec<FrontPoint>,
}

/// Whether point `i` of `pts` (x, y pairs, both minimised) is dominated by another:
/// one as good on both (to `tie`) and better by more than `tie` on one.
pub fn dominated(pts: &[(f64, f64)], i: usize, tie: f64) -> bool {
    let (x, y) = pts[i];
    pts.iter()
        .enumerate()
        .any(|(j, &(u, v))| j != i && u <= x + tie && v <= y + tie && (u < x - tie || v < y - tie))
}

impl Front {
    /// (worst joint error °, |direction error| °) of every point, the direction error
    /// picked from its (speed, direction) figures (∞ where there is none).
    fn series(&self, pick: impl Fn(&Figures) -> Option<(f64, f64)>) -> Vec<(f64, f64)> {
        let at = |p: &FrontPoint| pick(&p.figures).map_or(f64::INFINITY, |t| t.1.abs());
        self.points.iter().map(|p| (p.figures.worst_joint_rad().to_degrees(), at(p))).collect()
    }

    /// (worst joint error °, |toe-flat direction error| °) of every point.
    pub fn toe_flat(&self) -> Vec<(f64, f64)> {
        self.series(|f| f.toe_flat)
    }

    /// (worst joint error °, |simulated angle error| °) of every point.
    pub fn simulated(&self) -> Vec<(f64, f64)> {
        self.series(|f| f.simulated)
    }
}

/// Traces the front of a design from its `joints` leg: `steps` joint bounds from that
/// leg's worst joint error to `max_error`, and the `body`, `takeoff` and `jump`
/// objectives' legs. Every point is measured at `verify_samples` hip intervals.
pub fn front(
    design: &Design,
    joints_leg: &[Synthesised; 3],
    steps: usize,
    settings: &RefineSettings,
    verify_samples: usize,
    tolerance_m: f64,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Front {
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let reference = Reference::of(design);
    let measure = |fbs: &[Synthesised; 3]| {
        let leg = LegLinkage { segments: design.segments, gear: design.gear, fourbars: *fbs };
        figures(design, &leg, &reference, verify_samples, true)
    };
    let failed = |fbs: &[Synthesised; 3]| {
        let leg = LegLinkage { segments: design.segments, gear: design.gear, fourbars: *fbs };
        failed_checks(design, &leg, verify_samples, tolerance_m)
    };
    let Some(base) = measure(joints_leg) else { return Front { points: vec![] } };
    let e0 = base.worst_joint_rad();
    let e1 = design.linkage.max_error_rad.max(e0);
    let n = steps.max(2);
    let bounds: Vec<f64> = (0..n).map(|k| e0 + (e1 - e0) * k as f64 / (n - 1) as f64).collect();
    // Two ε sweeps of n steps and three objectives.
    let (done, total) = (AtomicUsize::new(0), 2 * n + 3);
    let tick = || progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
    // Each ε sweep runs in order, each step from the one before; the objectives beside them.
    let sweep = |goal: Goal, source: &str| {
        let mut pts = Vec::new();
        let mut at = *joints_leg;
        for &b in &bounds {
            // The tightest bound is the joints leg's own error: keep the slack out of it.
            let s = RefineSettings { joint_slack_rad: 0.0, ..*settings };
            let (fbs, _, _) = search(design, &reference, &at, goal, b + 1e-9, &s);
            tick();
            at = fbs;
            if let Some(f) = measure(&fbs) {
                pts.push(FrontPoint {
                    source: source.into(),
                    bound_rad: b,
                    fourbars: fbs,
                    figures: f,
                    failed_checks: failed(&fbs),
                });
            }
        }
        pts
    };
    let objectives = || -> Vec<FrontPoint> {
        [Objective::Body, Objective::Takeoff, Objective::Jump]
            .par_iter()
            .filter_map(|&o| {
                let r = refine(design, joints_leg, joints_leg, o, settings, verify_samples, tolerance_m);
                tick();
                measure(&r.fourbars).map(|f| FrontPoint {
                    source: o.name().into(),
                    bound_rad: design.linkage.max_error_rad,
                    fourbars: r.fourbars,
                    figures: f,
                    failed_checks: failed(&r.fourbars),
                })
            })
            .collect()
    };
    let ((mut points, simulated), others) = rayon::join(
        || {
            rayon::join(
                || sweep(Goal::ToeFlatDirection, "front-toe-flat"),
                || sweep(Goal::SimulatedAngle, "front-simulated"),
            )
        },
        objectives,
    );
    points.extend(simulated);
    points.insert(
        0,
        FrontPoint {
            source: "joints".into(),
            bound_rad: e0,
            fourbars: *joints_leg,
            figures: base,
            failed_checks: failed(joints_leg),
        },
    );
    points.extend(others);
    Front { points }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_penalty_from_the_figures_states_is_the_penalty_solved_again() {
        // The interference penalty takes the leg's states at its hips from the figures'
        // samples (k/24 = 2k/48 to the bit): the cost of every point is then the cost with
        // the leg solved again at the penalty's hips, to the bit. Points about the rook's
        // joints leg, moved by up to 10 % of d and 0.1 rad, so that some intrude.
        let Rook { design, x0, reference, settings } = rook();
        let goal = Goal::Objective(Objective::Body);
        let shared = Problem::new(&design, &reference, &settings, goal, design.linkage.max_error_rad);
        let mut solved_again =
            Problem::new(&design, &reference, &settings, goal, design.linkage.max_error_rad);
        assert!(shared.interference_at_stroke.is_some(), "the penalty's hips are among the figures'");
        solved_again.interference_at_stroke = None;
        let mut intruding = 0;
        for (k, x) in points_about(&design, &x0, 60, 0.1).iter().enumerate() {
            let (a, b) = (shared.evaluate(x), solved_again.evaluate(x));
            assert_eq!(a.0.to_bits(), b.0.to_bits(), "point {k}: {a:?} against {b:?}");
            assert_eq!(a.2, b.2, "point {k}");
            if a.2.is_some_and(|p| p.interference > 0.0) {
                intruding += 1;
            }
        }
        assert!(intruding > 0, "no point intrudes: the penalty is not tested");
    }

    #[test]
    fn a_broken_joint_that_comes_higher_on_the_dense_check_breaks_the_rule() {
        // rook-initial's joints leg breaks its ankle joint (6.68° against max_error 4°,
        // docs/synthesis.md). The same leg with the ankle four-bar's input turned by
        // ±0.01 rad moves that joint's error; the rule is broken exactly where the dense
        // verification (an independent walk of 2000 hips) puts it higher than the joints
        // leg's, and the leg itself keeps it.
        let text = crate::templates::template("rook-initial").expect("the rook-initial template");
        let design = Design::from_toml_str(text, "rook-initial.toml").expect("rook-initial");
        let opts = crate::pipeline::Options::default();
        let base = crate::pipeline::analyse(&design, &opts).expect("its leg").linkage.fourbars;
        let leg =
            |f: &[Synthesised; 3]| LegLinkage { segments: design.segments, gear: design.gear, fourbars: *f };
        let joints =
            |f: &[Synthesised; 3]| checked(&design, &leg(f), opts.samples, opts.interference_tolerance_m).1;
        let ankle = |f: &[Synthesised; 3]| {
            crate::verify::verify(&design, &leg(f), opts.samples).joints[1].worst_error_rad
        };
        let (j0, e0) = (joints(&base), ankle(&base));
        assert!(e0 > design.linkage.max_error_rad, "the ankle is not broken: {}", e0.to_degrees());
        assert_eq!(broken_joint_rise(&design, &j0, &j0), None);
        let mut raised = 0;
        for dphi in [-0.01, 0.01] {
            let mut turned = base;
            turned[1].phi1_rad += dphi;
            let e = ankle(&turned);
            let rise = broken_joint_rise(&design, &j0, &joints(&turned));
            if e > e0 + JOINT_RISE_RAD {
                raised += 1;
                let (k, by) = rise.expect("the ankle rose, yet the rule holds");
                assert_eq!(k, 1, "the ankle is joint 1");
                assert!((by - (e - e0)).abs() < 1e-12, "the rise {by} against {}", e - e0);
            }
        }
        assert!(raised >= 1, "no turn raised the ankle's error");
    }

    #[test]
    fn the_searchs_simulations_are_the_full_simulations_to_a_hair() {
        // The simulated objectives' candidates are simulated coarser (Grade::Search) than
        // every figure the tool reports (Grade::Full, the simulation held to MuJoCo in
        // tests/clients): on both templates' joints legs and points about the rook's,
        // the two take off together, at speeds within 1e-5 of each other (relative) and
        // angles within 1e-4°. Measured: 2.7e-6 and 1.2e-5° at most. A table of 101
        // nodes misses the speed (5.3e-5: the search's figure, |angle|/2 + |speed %|,
        // would be off by 0.005, where legs differ by less).
        let Rook { design, x0, .. } = rook();
        let text = crate::templates::template("rook-initial").expect("the rook-initial template");
        let initial = Design::from_toml_str(text, "rook-initial.toml").expect("rook-initial");
        let an = crate::pipeline::analyse(&initial, &crate::pipeline::Options::default()).expect("its leg");
        let mut legs: Vec<(&Design, [Synthesised; 3])> = vec![(&initial, an.linkage.fourbars)];
        let problem = LegProblem::new(&design, Objective::Jump, &RefineSettings::default());
        let mut points = points_about(&design, &x0, 30, 0.05);
        points.push(x0);
        legs.extend(points.iter().filter_map(|x| Some((&design, problem.fourbars(x)?))));
        let (mut flown, mut speed, mut angle) = (0, 0.0f64, 0.0f64);
        for (k, (d, fbs)) in legs.iter().enumerate() {
            let leg = LegLinkage { segments: d.segments, gear: d.gear, fourbars: *fbs };
            let full = simulated_at(d, Some(&leg), Grade::Full);
            let coarse = simulated_at(d, Some(&leg), Grade::Search);
            assert_eq!(full.is_some(), coarse.is_some(), "leg {k}: {full:?} against {coarse:?}");
            if let (Some((v, a)), Some((vc, ac))) = (full, coarse) {
                flown += 1;
                speed = speed.max((vc / v - 1.0).abs());
                angle = angle.max((ac - a).abs());
            }
        }
        eprintln!(
            "{flown} of {} legs lift off; speed within {speed:e}, angle within {angle:e} deg",
            legs.len()
        );
        assert!(flown >= 10, "only {flown} legs lift off");
        assert!(speed < 1e-5 && angle < 1e-4, "speed {speed:e}, angle {angle:e} deg");
    }

    /// The rook, its joints leg's nine choices, its reference and the default settings.
    struct Rook {
        design: Design,
        x0: [f64; 9],
        reference: Reference,
        settings: RefineSettings,
    }

    fn rook() -> Rook {
        let text = crate::templates::template("rook").expect("the rook template");
        let design = Design::from_toml_str(text, "rook.toml").expect("the rook");
        let an = crate::pipeline::analyse(&design, &crate::pipeline::Options::default()).expect("its leg");
        let x0 = choices(&an.linkage.fourbars);
        Rook { reference: Reference::of(&design), settings: RefineSettings::default(), design, x0 }
    }

    /// Points about the rook's joints leg, moved by up to `by` of d and `by` rad.
    fn points_about(design: &Design, x0: &[f64; 9], n: usize, by: f64) -> Vec<[f64; 9]> {
        (0..n)
            .map(|k| {
                let mut x = *x0;
                for (i, v) in x.iter_mut().enumerate() {
                    let scale = if i % 3 == 1 { by } else { by * design.fourbars[i / 3].task.d_m };
                    *v += scale * ((k * 9 + i) as f64 * 0.618_033_988_75).fract().mul_add(2.0, -1.0);
                }
                x
            })
            .collect()
    }

    #[test]
    fn pair_by_pair_a_candidate_keeps_no_more_of_each_contact_than_its_start() {
        // With `interference_pair_by_pair`, the penalty is what each pair of parts intrudes
        // at each hip beyond what the start intrudes there, summed: computed here again
        // from the pairs' intrusions themselves (Layout::intrusion_parts). It is at least
        // the penalty in sum, where less of one contact can pay for another, and the start
        // itself costs nothing. The start: a point about the rook's joints leg that
        // intrudes.
        let Rook { design, x0, reference, settings } = rook();
        let goal = Goal::Objective(Objective::Body);
        let bound = design.linkage.max_error_rad;
        let by_pair_settings = RefineSettings { interference_pair_by_pair: true, ..settings };
        let mut by_pair = Problem::new(&design, &reference, &by_pair_settings, goal, bound);
        let mut in_sum = Problem::new(&design, &reference, &settings, goal, bound);
        let start = points_about(&design, &x0, 60, 0.1)
            .into_iter()
            .find(|x| in_sum.evaluate(x).2.is_some_and(|p| p.interference > 0.0))
            .expect("a point about the leg that intrudes");
        by_pair.allow(&start);
        in_sum.allow(&start);
        assert_eq!(by_pair.evaluate(&start).2.map(|p| p.interference), Some(0.0));
        let (layout, hips, margin) = by_pair.interference.as_ref().expect("the penalty");
        let parts = |x: &[f64; 9]| -> Option<Vec<Vec<f64>>> {
            let leg = by_pair.leg(x)?;
            hips.iter()
                .map(|&h| {
                    let mut v = Vec::new();
                    layout.intrusion_parts(&placed_at(&leg, &leg.direction_turns(), h)?, *margin, &mut v)?;
                    Some(v)
                })
                .collect()
        };
        let allowed = parts(&start).expect("the start's intrusions");
        let (mut compared, mut stricter) = (0, 0);
        for x in points_about(&design, &start, 80, 0.05) {
            let (Some(p), Some(q), Some(d)) = (by_pair.evaluate(&x).2, in_sum.evaluate(&x).2, parts(&x))
            else {
                continue;
            };
            let beyond: f64 = d
                .iter()
                .zip(&allowed)
                .map(|(dk, ak)| dk.iter().zip(ak).map(|(u, v)| (u - v).max(0.0)).sum::<f64>())
                .sum::<f64>()
                / by_pair.d_ref_m;
            assert!(
                (p.interference - beyond).abs() <= 1e-9 * beyond.max(1e-12),
                "{} against {beyond}",
                p.interference
            );
            assert!(
                p.interference >= q.interference * (1.0 - 1e-9),
                "{} against {}",
                p.interference,
                q.interference
            );
            stricter += (p.interference > q.interference * (1.0 + 1e-6)) as usize;
            compared += 1;
        }
        assert!(compared >= 40 && stricter > 0, "{compared} points, {stricter} stricter");
    }

    #[test]
    fn a_stopped_evaluation_bounds_the_cost_and_one_that_runs_on_is_the_cost() {
        // The contract of numeric::nelder_mead_bounded, which makes its runs the plain
        // Nelder–Mead's point for point: asked with `above`, an evaluation returns either
        // the cost itself (the same bits) or a value ≥ `above` that is at most the cost.
        let Rook { design, x0, reference, settings } = rook();
        let goals = [
            (Goal::Objective(Objective::Body), 40),
            (Goal::Objective(Objective::Takeoff), 40),
            (Goal::ToeFlatDirection, 20),
            (Goal::Objective(Objective::Jump), 6),
        ];
        for (goal, n) in goals {
            let problem = Problem::new(&design, &reference, &settings, goal, design.linkage.max_error_rad);
            let (mut stopped, mut ran) = (0, 0);
            // The stroke's order, the search's (from x0) and the stroke's reversed.
            let visit = problem.visit_order(&x0);
            let stroke_order: Vec<usize> = (0..problem.stroke.hips.len()).collect();
            assert!(visit.as_ref().is_some_and(|v| *v != stroke_order), "{goal:?}: {visit:?}");
            let reversed: Vec<usize> = (0..problem.stroke.hips.len()).rev().collect();
            for (k, x) in points_about(&design, &x0, n, 0.05).iter().enumerate() {
                let full = problem.evaluate(x);
                for (f, order) in [0.0, 0.5, 0.9, 0.999, 1.0, 1.001, 2.0, f64::INFINITY]
                    .into_iter()
                    .flat_map(|f| [(f, None), (f, visit.clone()), (f, Some(reversed.clone()))])
                {
                    let above = full.0 * f;
                    let cut = problem.evaluate_in(x, above, order.as_deref());
                    if full.2.is_some() && cut.2.is_none() {
                        assert!(
                            cut.0 >= above && cut.0 <= full.0,
                            "{goal:?} point {k}: {cut:?}, {above}, {full:?}"
                        );
                        stopped += 1;
                    } else {
                        assert_eq!(cut.0.to_bits(), full.0.to_bits(), "{goal:?} point {k} at {above}");
                        assert_eq!((cut.1, cut.2), (full.1, full.2), "{goal:?} point {k}");
                        ran += 1;
                    }
                }
            }
            assert!(stopped > 0 && ran > 0, "{goal:?}: {stopped} stopped, {ran} ran on");
        }
    }

    #[test]
    fn holding_the_four_bars_before_one_is_the_same_evaluation() {
        // The block search's evaluation with the four-bars before four-bar i solved over
        // the stroke once (Held, from the rook's joints leg) against the evaluation that
        // solves the whole leg at every hip: the same bits, stopped or not, at points that
        // move four-bar i alone (by up to 10 % of d and 0.1 rad, so that some intrude or
        // fail to assemble), with the hips in the stroke's order and in the search's.
        let Rook { design, x0, reference, settings } = rook();
        let goal = Goal::Objective(Objective::Body);
        let problem = Problem::new(&design, &reference, &settings, goal, design.linkage.max_error_rad);
        let leg = problem.leg(&x0).expect("the joints leg");
        assert!(Held::of(&problem.stroke, &leg, 0).is_none(), "nothing to hold before the knee");
        let (mut compared, mut cut) = (0, 0);
        for i in 1..3 {
            let held = Held::of(&problem.stroke, &leg, i).expect("four-bars to hold");
            assert_eq!(held.n, i);
            let visit = problem.visit_order(&x0);
            for p in points_about(&design, &x0, 40, 0.1) {
                let mut y = x0;
                y[3 * i..3 * i + 3].copy_from_slice(&p[3 * i..3 * i + 3]);
                let full = problem.evaluate(&y);
                for above in [f64::INFINITY, full.0, full.0 * 0.9] {
                    for order in [None, visit.as_deref()] {
                        let (a, b) = (
                            problem.evaluate_in(&y, above, order),
                            problem.evaluate_held(&y, above, order, Some(&held)),
                        );
                        assert_eq!(a.0.to_bits(), b.0.to_bits(), "four-bar {i}, {y:?}, above {above}");
                        assert_eq!(a.1.map(f64::to_bits), b.1.map(f64::to_bits));
                        assert_eq!(a.2, b.2);
                        cut += usize::from(a.2.is_none());
                        compared += 1;
                    }
                }
            }
        }
        assert!(cut > 0 && cut < compared, "{cut} of {compared} stopped or failed");
    }

    #[test]
    fn the_bounded_search_is_the_plain_search_point_for_point() {
        // Nelder–Mead over the stopping evaluation (its hips in the stroke's order and in
        // the search's) against Nelder–Mead over the whole one, from the rook's joints leg
        // for the body objective: the same point, to the bit.
        let Rook { design, x0, reference, settings } = rook();
        let goal = Goal::Objective(Objective::Body);
        let problem = Problem::new(&design, &reference, &settings, goal, design.linkage.max_error_rad);
        let step: [f64; 9] =
            std::array::from_fn(|i| if i % 3 == 1 { 0.05 } else { 0.05 * design.fourbars[i / 3].task.d_m });
        let plain = crate::numeric::nelder_mead(&mut |x: &[f64; 9]| problem.evaluate(x).0, x0, step, 400);
        for order in [None, problem.visit_order(&x0)] {
            let bounded = nelder_mead_bounded(
                &mut |x: &[f64; 9], above| problem.evaluate_in(x, above, order.as_deref()).0,
                x0,
                step,
                400,
            );
            assert_eq!(plain.0.map(f64::to_bits), bounded.0.map(f64::to_bits), "{order:?}");
            assert_eq!((plain.1.to_bits(), plain.2), (bounded.1.to_bits(), bounded.2), "{order:?}");
        }
        assert!(plain.1 < problem.evaluate(&x0).0, "the search moved nowhere: the test tests nothing");
    }
}
