//! Two-position graphical synthesis of one four-bar, and the search over its free choices.
//!
//! The construction (docs/synthesis.md), in the four-bar's frame (O_in at the origin, O_out = (d, 0)):
//!
//! 1. A₁ = a·u(φ₁), A₂ = a·u(φ₁ + Δφ);
//! 2. invert about the output pivot: A₂′ = rotate A₂ about O_out by −Δψ;
//! 3. B₁ = M + t·n on the perpendicular bisector of A₁A₂′ (M its midpoint, n its unit normal);
//! 4. b = |O_out B₁|, ψ₁ = ∠(B₁ − O_out), c = |A₁B₁|.
//!
//! Both postures are then exact: B₂ = rotate B₁ about O_out by Δψ is at distance c from A₂.
//!
//! The free choices (a, φ₁, t) are searched ([`synthesise`]): a coarse grid, then
//! Nelder–Mead from the best starts, then a polish with more samples of the best that
//! meet every rule (sequential linear programming on the minimax, then a small
//! Nelder–Mead simplex; a polished point past a rule its start met is drawn back to the
//! last point that meets them). The objective
//! is the worst structural error |ψ(φ) − ψ_ideal(φ)| over the stroke, ψ_ideal linear in φ;
//! the constraints (assembly over the whole stroke, no branch defect, transmission angle,
//! makeable link lengths, and any extra check such as interference) enter as an exact
//! penalty, and only a candidate that meets all of them strictly is returned as feasible.
//! The search is deterministic: the same task gives the same bits.
//!
//! Entry points: [`construct`], [`structural_error`], [`synthesise`].

use crate::fourbar::{Branch, FourBar};
use crate::numeric::wrap_pi;
use crate::numeric::{NelderMead, nelder_mead_bounded, simplex_max};
use nalgebra::{Point2, Rotation2, Vector2};
use rayon::prelude::*;
use std::f64::consts::PI;

/// What one four-bar must do: its ground length and the signed rocker strokes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Task {
    /// Ground link d (the segment), m.
    pub d_m: f64,
    /// Input rocker stroke Δφ, crouch → extended, rad (signed).
    pub dphi_rad: f64,
    /// Output rocker stroke Δψ, crouch → extended, rad (signed).
    pub dpsi_rad: f64,
}

impl Task {
    /// The ratio the four-bar must make, Δψ/Δφ.
    pub fn ratio(&self) -> f64 {
        self.dpsi_rad / self.dphi_rad
    }
}

/// The input a four-bar really gets from the four-bars before it in the chain, and the
/// output the gear model wants, sampled over the stroke: for each sample, (Δφ, Δψ_wanted)
/// in the four-bar's frame, from the crouch. A four-bar searched against its schedule
/// minimises the error of its output joint in series, where the errors of the four-bars
/// before it can be cancelled rather than added to.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    /// Per resolution n: for each interior sample, (cos Δφ, sin Δφ, cos Δψ, sin Δψ).
    levels: Vec<(usize, Vec<[f64; 4]>)>,
}

impl Schedule {
    /// Samples `at(f)` at the interior fractions k/n, k = 1 … n − 1, for every n of
    /// `resolutions`; `None` if any sample fails.
    pub fn from_fn(at: impl Fn(f64) -> Option<(f64, f64)>, resolutions: &[usize]) -> Option<Schedule> {
        let mut levels = Vec::new();
        for &n in resolutions {
            let v: Option<Vec<_>> = (1..n)
                .map(|k| {
                    at(k as f64 / n as f64).map(|(dphi, dpsi)| {
                        let ((sp, cp), (ss, cs)) = (dphi.sin_cos(), dpsi.sin_cos());
                        [cp, sp, cs, ss]
                    })
                })
                .collect();
            levels.push((n, v?));
        }
        Some(Schedule { levels })
    }

    fn samples(&self, n: usize) -> &[[f64; 4]] {
        // The finest level not above n (the levels are made for the search's sample counts).
        let mut best = &self.levels[0];
        for l in &self.levels {
            if l.0 <= n && l.0 >= best.0 {
                best = l;
            }
        }
        &best.1
    }

    /// The worst error of a four-bar against the schedule, at the level for `n` samples.
    /// As in [`Synthesised::for_each_sampled_error`], without trigonometry per sample: the
    /// input and the wanted output directions are the precomputed offsets turned by φ₁
    /// and ψ₁.
    pub fn worst_error(&self, s: &Synthesised, n: usize) -> Option<f64> {
        self.worst_error_until(s, n, f64::INFINITY).map(|(w, _)| w)
    }

    /// [`Schedule::worst_error`] that may stop once the worst so far is past `stop_rad`:
    /// (that worst, false); (the worst, true) when every sample was seen.
    fn worst_error_until(&self, s: &Synthesised, n: usize, stop_rad: f64) -> Option<(f64, bool)> {
        let stop_ratio = stop_ratio(stop_rad);
        let mut worst = WorstAngle::new();
        let done = self.legs_while(s, n, |k, legs| {
            worst.sample(k, legs);
            worst.below(stop_ratio, stop_rad)
        })?;
        Some((worst.finish().0, done))
    }

    /// The walk over the schedule's samples at the level for `n`: `each(k, (sin, cos))`,
    /// the legs of the error's angle, until it returns false. `Some(true)` when every
    /// sample was seen, `Some(false)` when `each` stopped it, `None` where the four-bar
    /// fails to assemble at a sample before that. No trigonometry per sample: the input
    /// and the wanted output directions are the precomputed offsets turned by φ₁ and ψ₁.
    #[inline]
    fn legs_while(
        &self,
        s: &Synthesised,
        n: usize,
        mut each: impl FnMut(usize, (f64, f64)) -> bool,
    ) -> Option<bool> {
        let f = &s.fourbar;
        let (s1, c1) = s.phi1_rad.sin_cos();
        let (t1, d1) = s.psi1_rad.sin_cos();
        let sigma = s.branch.sign();
        for (k, &[cp, sp, cs, ss]) in self.samples(n).iter().enumerate() {
            let (c, sn) = (c1 * cp - s1 * sp, s1 * cp + c1 * sp);
            let (pc, ps) = (d1 * cs - t1 * ss, t1 * cs + d1 * ss);
            if !each(k, error_sine_cosine(f, sigma, (c, sn), (pc, ps))?) {
                return Some(false);
            }
        }
        Some(true)
    }
}

/// The hot kernel of the search: the signed angle from a wanted output direction
/// (cos, sin) to the output rocker's direction at an input direction (cos φ, sin φ), on
/// branch σ, as the two legs of the angle, (sin, cos) up to one positive factor: the
/// error is atan2 of them. `None` where the linkage does not assemble. The rocker's
/// direction is v·cos β + σ·v⊥·sin β with v = A − O_out; no trigonometry at all.
#[inline]
fn error_sine_cosine(
    f: &FourBar,
    sigma: f64,
    (c, s): (f64, f64),
    (pc, ps): (f64, f64),
) -> Option<(f64, f64)> {
    let (a, b, cl, d) = (f.a_m, f.b_m, f.c_m, f.d_m);
    let (vx, vy) = (a * c - d, a * s);
    let r_sq = vx * vx + vy * vy;
    let r = r_sq.sqrt();
    let cos_beta = (b * b + r_sq - cl * cl) / (2.0 * b * r);
    if !(cos_beta.abs() <= 1.0) || !(r > 0.0) {
        return None;
    }
    let sin_beta = sigma * (1.0 - cos_beta * cos_beta).sqrt();
    let (ux, uy) = (vx / r, vy / r);
    let (dx, dy) = (ux * cos_beta - uy * sin_beta, uy * cos_beta + ux * sin_beta);
    Some((pc * dy - ps * dx, pc * dx + ps * dy))
}

/// The largest |error| of a run of samples, found without an atan2 per sample: below
/// 90° the angle grows with |sin|/cos, so only the winner's angle is taken (the same
/// value the per-sample atan2 gives at that sample). Samples at 90° or more (cos ≤ 0)
/// take their atan2 at once; they beat every sample below.
#[derive(Debug, Clone, Copy)]
struct WorstAngle {
    ratio: f64,
    legs: (f64, f64),
    at: usize,
    big: f64,
    big_at: usize,
}

impl WorstAngle {
    #[inline]
    fn new() -> WorstAngle {
        WorstAngle { ratio: 0.0, legs: (0.0, 1.0), at: 0, big: 0.0, big_at: 0 }
    }

    /// Sample `k`, its legs (sin, cos) as from [`error_sine_cosine`].
    #[inline]
    fn sample(&mut self, k: usize, (y, x): (f64, f64)) {
        if x > 0.0 {
            let r = y.abs() / x;
            if r > self.ratio {
                self.ratio = r;
                self.legs = (y, x);
                self.at = k;
            }
        } else {
            let a = y.atan2(x).abs();
            if a > self.big {
                self.big = a;
                self.big_at = k;
            }
        }
    }

    /// Whether the worst so far is still at most the stop ([`stop_ratio`] of it, and it).
    #[inline]
    fn below(&self, stop_ratio: f64, stop_rad: f64) -> bool {
        self.ratio <= stop_ratio && self.big <= stop_rad
    }

    /// The largest |error|, rad, and the sample it is at (0 when every error is 0).
    #[inline]
    fn finish(&self) -> (f64, usize) {
        if self.big > 0.0 { (self.big, self.big_at) } else { (self.legs.0.atan2(self.legs.1).abs(), self.at) }
    }
}

/// The |sin|/cos a walk with [`WorstAngle`] stops past, for a stop angle: below 90° the
/// angle grows with the ratio; a hair over tan(stop), so that a stop is surely past it
/// after the rounding of atan2.
#[inline]
fn stop_ratio(stop_rad: f64) -> f64 {
    if stop_rad < PI / 2.0 { stop_rad.tan() * (1.0 + 1e-12) } else { f64::INFINITY }
}

/// Bounds the synthesis must respect.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Shortest makeable horn or coupler, m.
    pub min_link_m: f64,
    /// Longest allowed horn or coupler, m.
    pub max_link_m: f64,
    /// μ must stay in [min, π − min], rad.
    pub min_transmission_rad: f64,
}

/// The free choices of the construction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Choice {
    /// Input rocker length a, m.
    pub a_m: f64,
    /// Input rocker angle at the crouch φ₁, rad.
    pub phi1_rad: f64,
    /// Place of B₁ along the perpendicular bisector of A₁A₂′, m from its midpoint.
    pub t_m: f64,
}

/// The points of the graphical construction, four-bar frame, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Construction {
    /// Input pin at the crouch.
    pub a1: Point2<f64>,
    /// Input pin at the extended posture.
    pub a2: Point2<f64>,
    /// A₂ inverted about O_out by −Δψ.
    pub a2_inv: Point2<f64>,
    /// Midpoint of A₁A₂′ (on the bisector).
    pub mid: Point2<f64>,
    /// Unit direction of the perpendicular bisector.
    pub bisector: Vector2<f64>,
    /// Output pin at the crouch.
    pub b1: Point2<f64>,
    /// Output pin at the extended posture.
    pub b2: Point2<f64>,
}

/// A four-bar made by the construction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Synthesised {
    /// The task it was made for.
    pub task: Task,
    /// The choices that made it.
    pub choice: Choice,
    /// Link lengths.
    pub fourbar: FourBar,
    /// φ₁, rad.
    pub phi1_rad: f64,
    /// ψ₁, rad.
    pub psi1_rad: f64,
    /// Assembly branch at the crouch.
    pub branch: Branch,
    /// Whether the extended posture lies on the other branch (a branch defect).
    pub branch_defect: bool,
    /// The construction's points.
    pub construction: Construction,
}

/// `Rotation2::new(−Δψ)` and `Rotation2::new(Δψ)`, the same bits: a search builds
/// thousands of four-bars of one task, so the last task's pair is kept (one a thread).
#[inline]
fn task_turns(dpsi_rad: f64) -> [Rotation2<f64>; 2] {
    use std::cell::Cell;
    thread_local! {
        static LAST: Cell<Option<(u64, [Rotation2<f64>; 2])>> = const { Cell::new(None) };
    }
    LAST.with(|last| match last.get() {
        Some((bits, turns)) if bits == dpsi_rad.to_bits() => turns,
        _ => {
            let turns = [Rotation2::new(-dpsi_rad), Rotation2::new(dpsi_rad)];
            last.set(Some((dpsi_rad.to_bits(), turns)));
            turns
        }
    })
}

/// Builds the four-bar for a choice, or `None` for degenerate geometry
/// (A₁ = A₂′, B₁ on a pivot, non-finite numbers).
pub fn construct(task: &Task, ch: &Choice) -> Option<Synthesised> {
    let o_out = Point2::new(task.d_m, 0.0);
    let u = |a: f64| Vector2::new(a.cos(), a.sin());
    let a1 = Point2::origin() + ch.a_m * u(ch.phi1_rad);
    let a2 = Point2::origin() + ch.a_m * u(ch.phi1_rad + task.dphi_rad);
    let [back, forth] = task_turns(task.dpsi_rad);
    let a2_inv = o_out + back * (a2 - o_out);
    let chord = a2_inv - a1;
    let len = chord.norm();
    if !(len > 1e-12 * task.d_m) {
        return None;
    }
    let mid = Point2::from((a1.coords + a2_inv.coords) * 0.5);
    let bisector = Vector2::new(-chord.y, chord.x) / len;
    let b1 = mid + ch.t_m * bisector;
    let rb = b1 - o_out;
    let b_m = rb.norm();
    let c_m = (b1 - a1).norm();
    if !(b_m > 0.0 && c_m > 0.0 && ch.a_m > 0.0) {
        return None;
    }
    let b2 = o_out + forth * rb;
    let branch = FourBar::branch_of(o_out, a1, b1)?;
    let branch_ext = FourBar::branch_of(o_out, a2, b2);
    let fourbar = FourBar { a_m: ch.a_m, b_m, c_m, d_m: task.d_m };
    if !fourbar.is_valid() {
        return None;
    }
    Some(Synthesised {
        task: *task,
        choice: *ch,
        fourbar,
        phi1_rad: ch.phi1_rad,
        psi1_rad: rb.y.atan2(rb.x),
        branch,
        branch_defect: branch_ext != Some(branch),
        construction: Construction { a1, a2, a2_inv, mid, bisector, b1, b2 },
    })
}

impl Synthesised {
    /// The ideal output angle (linear in the input) at input φ.
    #[inline]
    pub fn ideal_psi(&self, phi_rad: f64) -> f64 {
        self.psi1_rad + self.task.ratio() * (phi_rad - self.phi1_rad)
    }

    /// Input angle at a fraction of the stroke.
    #[inline]
    pub fn phi_at(&self, f: f64) -> f64 {
        self.phi1_rad + f * self.task.dphi_rad
    }

    /// Output angle ψ on the tracked branch, unwrapped next to the ideal, or `None`.
    #[inline]
    pub fn psi(&self, phi_rad: f64) -> Option<f64> {
        let ideal = self.ideal_psi(phi_rad);
        self.fourbar.output_angle(phi_rad, self.branch).map(|p| ideal + wrap_pi(p - ideal))
    }

    /// Structural error ψ − ψ_ideal at input φ, rad.
    #[inline]
    pub fn error(&self, phi_rad: f64) -> Option<f64> {
        let ideal = self.ideal_psi(phi_rad);
        self.fourbar.output_angle(phi_rad, self.branch).map(|p| wrap_pi(p - ideal))
    }

    /// The structural errors at the interior samples φ₁ + Δφ·k/n, k = 1 … n − 1, or
    /// `None` where it fails to assemble at one.
    ///
    /// The hot loop of the search, so without trigonometry per sample. The sample
    /// directions u(φ_k) and the ideal output directions u(ψ_ideal,k) are stepped by
    /// rotation. The output rocker's direction is v̂·cos β + σ·v̂⊥·sin β, with
    /// v = A − O_out. The error is the signed angle from the ideal direction to it.
    /// The result agrees with [`Synthesised::error`] to rounding.
    pub fn for_each_sampled_error(&self, n: usize, mut each: impl FnMut(f64)) -> Option<()> {
        self.sampled_legs_while(n, |_, (y, x)| {
            each(y.atan2(x));
            true
        })
        .map(|_| ())
    }

    /// The kernel's walk over the interior samples: `each(k, (sin, cos))` for k = 1 …
    /// n − 1, the legs of the error's angle (see [`error_sine_cosine`]), until it returns
    /// false. `Some(true)` when every sample was seen, `Some(false)` when `each` stopped
    /// the walk, `None` where the linkage fails to assemble at a sample before that.
    #[inline]
    fn sampled_legs_while(&self, n: usize, mut each: impl FnMut(usize, (f64, f64)) -> bool) -> Option<bool> {
        let f = &self.fourbar;
        let step = self.task.dphi_rad / n as f64;
        let (sd, cd) = step.sin_cos();
        let (si, ci) = (self.task.ratio() * step).sin_cos();
        let (mut s, mut c) = (self.phi1_rad + step).sin_cos();
        let (mut ps, mut pc) = (self.psi1_rad + self.task.ratio() * step).sin_cos();
        let sigma = self.branch.sign();
        for k in 1..n {
            if !each(k, error_sine_cosine(f, sigma, (c, s), (pc, ps))?) {
                return Some(false);
            }
            (s, c) = (s * cd + c * sd, c * cd - s * sd);
            (ps, pc) = (ps * ci + pc * si, pc * ci - ps * si);
        }
        Some(true)
    }

    /// The largest |structural error| at the interior samples of
    /// [`Synthesised::for_each_sampled_error`] and its sample k (1 … n − 1; 0 when every
    /// error is 0), or `None` where it fails to assemble at one.
    pub fn worst_sampled_error(&self, n: usize) -> Option<(f64, usize)> {
        self.worst_sampled_error_until(n, f64::INFINITY).map(|(w, at, _)| (w, at))
    }

    /// [`Synthesised::worst_sampled_error`] that may stop as soon as the worst so far is
    /// past `stop_rad`: then (that worst, where, false); (worst, where, true) when every
    /// sample was seen.
    fn worst_sampled_error_until(&self, n: usize, stop_rad: f64) -> Option<(f64, usize, bool)> {
        let stop_ratio = stop_ratio(stop_rad);
        let mut worst = WorstAngle::new();
        let done = self.sampled_legs_while(n, |k, legs| {
            worst.sample(k, legs);
            worst.below(stop_ratio, stop_rad)
        })?;
        let (w, at) = worst.finish();
        Some((w, at, done))
    }

    /// The exact transmission-angle range over the stroke.
    pub fn transmission_range(&self) -> Option<(f64, f64)> {
        self.fourbar.transmission_range(self.phi1_rad, self.phi1_rad + self.task.dphi_rad)
    }
}

/// The worst structural error over the stroke and where it is (stroke fraction in [0, 1]),
/// from `samples` even samples refined by golden-section search about the worst; `None`
/// where the linkage fails to assemble at a sample.
pub fn structural_error(s: &Synthesised, samples: usize) -> Option<(f64, f64)> {
    let n = samples.max(2);
    structural_error_from(s, n, s.worst_sampled_error(n)?)
}

/// [`structural_error`] over `n` samples from the worst of its interior samples
/// (`Synthesised::worst_sampled_error(n)`): the ends, and the refinement about the worst.
fn structural_error_from(s: &Synthesised, n: usize, (mut worst, mut at): (f64, usize)) -> Option<(f64, f64)> {
    // The interior samples on the fast kernel; the ends are exact by construction but
    // checked all the same.
    for end in [0, n] {
        let e = s.error(s.phi_at(end as f64 / n as f64))?.abs();
        if e > worst {
            worst = e;
            at = end;
        }
    }
    if worst == 0.0 {
        return Some((0.0, 0.0));
    }
    // Golden-section maximisation of |e| in the bracket around the worst sample.
    let h = 1.0 / n as f64;
    let (mut lo, mut hi) = (((at as f64) - 1.0) * h, ((at as f64) + 1.0) * h);
    lo = lo.max(0.0);
    hi = hi.min(1.0);
    let (xb, neg) = crate::numeric::golden_section_min(
        |x: f64| -s.error(s.phi_at(x)).map_or(0.0, f64::abs),
        lo,
        hi,
        60,
        1e-12,
    );
    let fb = -neg;
    Some(if fb > worst { (fb, xb) } else { (worst, at as f64 * h) })
}

/// How far a four-bar is from meeting the limits: 0 when it meets them all.
/// Lengths count relative to d, angles in radians.
pub fn violation(s: &Synthesised, limits: &Limits) -> Option<f64> {
    let [mu_lo, mu_hi, links @ ..] = limit_excesses(s, limits)?;
    let mut v = mu_lo.max(0.0) + mu_hi.max(0.0);
    for x in links.chunks_exact(2) {
        v += (x[0].max(0.0) + x[1].max(0.0)) / s.task.d_m;
    }
    Some(v)
}

/// How far a four-bar is past each limit (≤ 0 inside it): μ's two bounds, rad, then each
/// link's (a, b, c) shortest and longest, m. `None` for a branch defect or where μ's range
/// does not exist.
fn limit_excesses(s: &Synthesised, limits: &Limits) -> Option<[f64; 8]> {
    if s.branch_defect {
        return None;
    }
    let (mu_min, mu_max) = s.transmission_range()?;
    let m = limits.min_transmission_rad;
    let f = &s.fourbar;
    Some([
        m - mu_min,
        mu_max - (PI - m),
        limits.min_link_m - f.a_m,
        f.a_m - limits.max_link_m,
        limits.min_link_m - f.b_m,
        f.b_m - limits.max_link_m,
        limits.min_link_m - f.c_m,
        f.c_m - limits.max_link_m,
    ])
}

/// How far a four-bar is inside each limit, in [`violation`]'s units (radians, lengths
/// over d): [`limit_excesses`] with the lengths over d, the limits' left-hand sides
/// g ≤ 0; [`violation`] is the sum of their positive parts. `None` where [`violation`] is.
fn limit_margins(s: &Synthesised, limits: &Limits) -> Option<[f64; 8]> {
    let mut g = limit_excesses(s, limits)?;
    for x in &mut g[2..] {
        *x /= s.task.d_m;
    }
    Some(g)
}

/// The outcome of a search.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The best four-bar found.
    pub best: Synthesised,
    /// Its worst structural error, rad (dense samples, refined).
    pub worst_error_rad: f64,
    /// Where (stroke fraction).
    pub worst_at_fraction: f64,
    /// Whether it meets every limit and the extra check.
    pub feasible: bool,
    /// Objective evaluations spent.
    pub evaluations: usize,
    /// Other distinct feasible optima found, best first (ranking error, four-bar): those
    /// within [`ALTERNATIVES_WITHIN`] of the best's ranking error.
    pub alternatives: Vec<(f64, Synthesised)>,
    /// When searched against a [`Schedule`]: the worst error of its output joint in series, rad.
    pub series_error_rad: Option<f64>,
}

/// How far from the best an outcome's alternatives may be: (factor, plus rad). An
/// alternative's ranking error is at most factor × the best's + plus.
pub const ALTERNATIVES_WITHIN: (f64, f64) = (1.02, 1e-6);

/// Search settings; the defaults suit the thesis designs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchSettings {
    /// Grid points in a, φ₁ and t.
    pub grid: [usize; 3],
    /// Starts taken from the grid into Nelder–Mead.
    pub starts: usize,
    /// Objective evaluations of each coarse Nelder–Mead run.
    pub coarse_evals: usize,
    /// The coarse evaluations after which the runs are compared: a run whose best point
    /// has come within `merge_radius` grid steps of a better run's (in each of a, φ₁ and
    /// t) stops there, the better going on alone ([`runs_to_stop`]). At or past
    /// `coarse_evals`, no run stops early.
    pub merge_after: usize,
    /// How near two coarse runs' best points must be, in grid steps, for the worse to stop.
    pub merge_radius: f64,
    /// How many of the coarse optima are polished.
    pub polished: usize,
    /// Error samples over the stroke during the coarse stages.
    pub coarse_samples: usize,
    /// Error samples during the refinement.
    pub fine_samples: usize,
    /// Samples for the reported worst error.
    pub final_samples: usize,
    /// The Nelder–Mead runs after the polish's linear programming steps: their simplex
    /// sizes as fractions of the grid's step, each about the best point so far.
    pub polish_scales: &'static [f64],
    /// Objective evaluations of each of those runs.
    pub polish_evals: usize,
}

impl SearchSettings {
    /// The settings for a search with a constraint the unconstrained optimum breaks
    /// (interference): half as many starts again (the penalty makes basins of its own)
    /// and twice the polished optima. (Twice the starts gave no better legs: on the 24
    /// generated designs of tests/no_worse.rs their worst joint errors summed 83.871°
    /// against 83.836° with these, for 4 fewer coarse runs a search.)
    pub fn constrained(&self) -> SearchSettings {
        SearchSettings { starts: self.starts * 3 / 2, polished: self.polished * 2, ..*self }
    }

    /// The settings of a second look where a search steered clear of the leg found no
    /// four-bar within `max_error`: the coarser 4 × 12 × 8 grid (the leg-level search's
    /// block grid), whose points lie elsewhere than the finer grid's, so that its best
    /// distinct points start the coarse runs in other basins.
    pub fn second_look(&self) -> SearchSettings {
        SearchSettings { grid: [4, 12, 8], ..*self }
    }

    /// Every setting as bits, for keying searches by their settings (every field: a
    /// field added to the settings must be added here, or this does not compile).
    pub fn bits(&self) -> Vec<u64> {
        let SearchSettings {
            grid,
            starts,
            coarse_evals,
            merge_after,
            merge_radius,
            polished,
            coarse_samples,
            fine_samples,
            final_samples,
            polish_scales,
            polish_evals,
        } = *self;
        let counts = [
            starts,
            coarse_evals,
            merge_after,
            polished,
            coarse_samples,
            fine_samples,
            final_samples,
            polish_evals,
        ];
        let mut k: Vec<u64> = grid.iter().chain(&counts).map(|&n| n as u64).collect();
        k.push(merge_radius.to_bits());
        // The restarts' count first, so two schedules cannot run into the fields after them.
        k.push(polish_scales.len() as u64);
        k.extend(polish_scales.iter().map(|x| x.to_bits()));
        k
    }

    /// The quick search for exploring a design space (`--effort quick`): a lighter
    /// polish (on 48 samples, for the best coarse optimum only, its Nelder–Mead run of
    /// 150 evaluations) and half the coarse evaluations (compared after 100, within half a
    /// grid step: its runs move less far before they are compared). It keeps the grid and the starts,
    /// which find the basins clear of interference. About 0.85 of the time of a whole
    /// rook run (docs/studies.md: the checks and the files are the same work, and the full search's
    /// polish by linear programming is cheap already); its legs are real legs,
    /// verified like any other, but the full search may find a better one.
    pub fn quick() -> SearchSettings {
        SearchSettings {
            coarse_evals: 200,
            merge_after: 100,
            merge_radius: 0.5,
            polished: 1,
            coarse_samples: 16,
            fine_samples: 48,
            polish_scales: &[0.01],
            polish_evals: 150,
            ..SearchSettings::default()
        }
    }
}

/// How hard the search works: the named [`SearchSettings`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Effort {
    /// The whole search ([`SearchSettings::default`]): the figures the tool stands by.
    Full,
    /// The quick search ([`SearchSettings::quick`]), for exploring.
    Quick,
}

impl Effort {
    /// Both, in the order of the documentation.
    pub const ALL: [Effort; 2] = [Effort::Full, Effort::Quick];

    /// The effort of a name ([`Effort::name`]).
    pub fn from_name(name: &str) -> Option<Effort> {
        Effort::ALL.into_iter().find(|e| e.name() == name)
    }

    /// Its name on the command line and in the reports.
    pub fn name(self) -> &'static str {
        match self {
            Effort::Full => "full",
            Effort::Quick => "quick",
        }
    }

    /// Its search settings.
    pub fn settings(self) -> SearchSettings {
        match self {
            Effort::Full => SearchSettings::default(),
            Effort::Quick => SearchSettings::quick(),
        }
    }

    /// The effort whose settings these are; `None` for settings of one's own.
    pub fn of(settings: &SearchSettings) -> Option<Effort> {
        Effort::ALL.into_iter().find(|e| e.settings() == *settings)
    }
}

impl Default for SearchSettings {
    fn default() -> Self {
        SearchSettings {
            grid: [6, 18, 12],
            starts: 8,
            coarse_evals: 400,
            merge_after: 150,
            merge_radius: 0.3,
            polished: 2,
            coarse_samples: 24,
            fine_samples: 96,
            final_samples: 4000,
            polish_scales: &[0.003],
            polish_evals: 300,
        }
    }
}

/// Which of a multistart's runs stop, from each run's best point and value so far: taken
/// from the best value up (ties by the run's place), a run stops when a run before it
/// has its best point within `radius` grid `step`s in every coordinate (φ₁ the short way
/// round). Both are in one basin then, and the better run finds its optimum alone.
pub fn runs_to_stop(bests: &[([f64; 3], f64)], step: [f64; 3], radius: f64) -> Vec<bool> {
    let mut order: Vec<usize> = (0..bests.len()).collect();
    order.sort_by(|&i, &j| bests[i].1.total_cmp(&bests[j].1).then(i.cmp(&j)));
    let near = |x: &[f64; 3], y: &[f64; 3]| {
        (x[0] - y[0]).abs() <= radius * step[0]
            && wrap_pi(x[1] - y[1]).abs() <= radius * step[1]
            && (x[2] - y[2]).abs() <= radius * step[2]
    };
    let mut stop = vec![false; bests.len()];
    for (rank, &i) in order.iter().enumerate() {
        stop[i] = order[..rank].iter().any(|&k| near(&bests[k].0, &bests[i].0));
    }
    stop
}

/// An extra check on a candidate (interference, for one): `extra(s, stop)` is how far `s`
/// breaks it, 0 when it meets it. It may stop early once it knows the measure exceeds
/// `stop`, and return what it has summed so far (anything above `stop`); with
/// `stop = f64::INFINITY` it must return the whole measure.
pub type Extra<'a> = dyn Fn(&Synthesised, f64) -> f64 + Sync + 'a;

/// Weight of the exact penalty on the limits, per radian (or per unit of length/d).
const PENALTY: f64 = 50.0;

/// Objective: worst error (rad) over `samples`, plus the penalty on the limits and on
/// the extra check. Non-assembly or a branch defect costs a large constant plus how far
/// out of range the lengths are, so the search can still climb out.
///
/// The extra check (the dear part: the interference scene) is left out when the rest
/// already reaches `above` (see [`nelder_mead_bounded`]); `f64::INFINITY` asks for the
/// true value.
#[allow(clippy::too_many_arguments)]
fn objective(
    task: &Task,
    limits: &Limits,
    ch: &Choice,
    samples: usize,
    smooth: bool,
    extra: &Extra,
    schedule: Option<&Schedule>,
    above: f64,
) -> f64 {
    const INFEASIBLE: f64 = 1e3;
    if !(ch.a_m > 0.0) {
        return INFEASIBLE * 10.0;
    }
    let Some(s) = construct(task, ch) else { return INFEASIBLE * 10.0 };
    let Some(v) = violation(&s, limits) else { return INFEASIBLE };
    let base = PENALTY * v;
    // A candidate already at the bar on its penalty alone costs at least that: the
    // samples need not be walked. (Only below INFEASIBLE: a sample that fails to
    // assemble would cost that instead.)
    let bar = if above <= INFEASIBLE { above - base } else { f64::INFINITY };
    if bar <= 0.0 {
        return base;
    }
    if let Some(sch) = schedule {
        // In series: the worst error of the output joint (no smoothing needed for the
        // ranking; the p-norm stage uses the same measure).
        let Some(worst) = sch.worst_error(&s, samples) else { return INFEASIBLE };
        return with_extra(worst + base, v, &s, extra, above);
    }
    let worst = if smooth {
        // The 8-norm of the error: a smooth stand-in for the maximum that lets the
        // simplex travel along the valleys the kinks of the maximum would stop it in.
        let m = (samples - 1) as f64;
        let stop = if bar.is_finite() { bar.powi(8) * m * (1.0 + 1e-9) } else { f64::INFINITY };
        let norm = |stop: f64| {
            let mut sum_p = 0.0_f64;
            let done = s.sampled_legs_while(samples, |_, (y, x)| {
                let e = y.atan2(x);
                // e⁸ by squaring: the same bits as powi(8), without its library call.
                let e2 = e * e;
                let e4 = e2 * e2;
                sum_p += e4 * e4;
                sum_p <= stop
            })?;
            Some(((sum_p / m).powf(1.0 / 8.0), done))
        };
        match norm(stop) {
            Some((w, true)) => w,
            // Stopped past the bar, unless the rounding of the root left it short.
            Some((w, false)) if w + base >= above => return w + base,
            Some((_, false)) => match norm(f64::INFINITY) {
                Some((w, _)) => w,
                None => return INFEASIBLE,
            },
            None => return INFEASIBLE,
        }
    } else {
        match s.worst_sampled_error_until(samples, bar) {
            Some((w, _, true)) => w,
            Some((w, _, false)) if w + base >= above => return w + base,
            Some((_, _, false)) => match s.worst_sampled_error(samples) {
                Some((w, _)) => w,
                None => return INFEASIBLE,
            },
            None => return INFEASIBLE,
        }
    };
    with_extra(worst + base, v, &s, extra, above)
}

/// A candidate's cost with the penalty on the extra check added, when it meets the
/// limits (violation `v` = 0): only as far as it takes to reach `above`.
#[inline]
fn with_extra(cost: f64, v: f64, s: &Synthesised, extra: &Extra, above: f64) -> f64 {
    if v != 0.0 || cost >= above {
        return cost;
    }
    // The check may stop once the cost is surely at `above` (a hair past it, for the
    // rounding of the division and the sum).
    let stop = if above.is_finite() { (above - cost) / PENALTY * (1.0 + 1e-9) } else { f64::INFINITY };
    let e = extra(s, stop);
    let total = cost + PENALTY * e;
    // A value short of the bar must be the whole sum. A stopped one is past `stop` in
    // the check's own units, which the change of units can round to a hair below it:
    // anything that near the stop is asked for again, whole.
    if total < above && stop.is_finite() && e >= stop * (1.0 - 1e-6) {
        return cost + PENALTY * extra(s, f64::INFINITY);
    }
    total
}

/// The box the search covers: (shortest a, longest a, the half-span of t), m.
fn search_box(task: &Task, limits: &Limits) -> (f64, f64, f64) {
    let lo = limits.min_link_m.max(1e-6 * task.d_m);
    let hi = limits.max_link_m.max(lo * 1.0001);
    (lo, hi, hi + task.d_m)
}

/// The search's coarse grid of `[na, nφ, nt]` cell centres: a log-spaced between the
/// link limits, φ₁ round the circle, t over ±(longest link + d); a-major order.
pub fn grid_choices(task: &Task, limits: &Limits, [na, np, nt]: [usize; 3]) -> Vec<Choice> {
    let (lo, hi, t_span) = search_box(task, limits);
    let mut out = Vec::with_capacity(na * np * nt);
    for ia in 0..na {
        let a_m = lo * (hi / lo).powf((ia as f64 + 0.5) / na as f64);
        for ip in 0..np {
            let phi1_rad = -PI + 2.0 * PI * (ip as f64 + 0.5) / np as f64;
            for it in 0..nt {
                let t_m = -t_span + 2.0 * t_span * (it as f64 + 0.5) / nt as f64;
                out.push(Choice { a_m, phi1_rad, t_m });
            }
        }
    }
    out
}

/// Searches (a, φ₁, t) for the four-bar of least worst structural error that meets the
/// limits and for which `extra` (a violation measure, 0 when satisfied) is 0.
///
/// Returns `None` only when no candidate could even be constructed.
pub fn synthesise(task: &Task, limits: &Limits, settings: &SearchSettings, extra: &Extra) -> Option<Outcome> {
    synthesise_seeded(task, limits, settings, extra, &[], None)
}

/// [`synthesise`] with extra starting points tried before the grid's best (for
/// instance the unconstrained optimum, when a constraint is added).
pub fn synthesise_seeded(
    task: &Task,
    limits: &Limits,
    settings: &SearchSettings,
    extra: &Extra,
    seeds: &[Choice],
    schedule: Option<&Schedule>,
) -> Option<Outcome> {
    Search::new(task, limits, settings, extra, schedule)?.run(seeds)
}

/// A local search from `seed` alone: [`synthesise_seeded`]'s polish from it, then the
/// same final choice between the polished point and the seed. For warm starts from a
/// neighbouring design's optimum: a fraction of the work of a whole search.
pub fn polish_seeded(
    task: &Task,
    limits: &Limits,
    settings: &SearchSettings,
    extra: &Extra,
    seed: &Choice,
    schedule: Option<&Schedule>,
) -> Option<Outcome> {
    let search = Search::new(task, limits, settings, extra, schedule)?;
    let ((_, polished), evaluations) = search.polish(seed);
    search.finish(&[&polished, seed], evaluations)
}

/// One search's problem: the task, its limits, the settings, the extra check and the
/// schedule (in series), and the scale of its simplices (the grid's cells).
struct Search<'a> {
    task: &'a Task,
    limits: &'a Limits,
    settings: &'a SearchSettings,
    extra: &'a Extra<'a>,
    schedule: Option<&'a Schedule>,
    step: [f64; 3],
}

/// The bisection steps that draw a polished point back to the rules
/// ([`Search::drawn_back`]): to 2⁻³⁰ of the way the polish went.
const RESTORE_STEPS: usize = 30;

/// The point a fraction `f` of the way from `x` to `y`.
fn lerp3(x: &[f64; 3], y: &[f64; 3], f: f64) -> [f64; 3] {
    std::array::from_fn(|i| x[i] + f * (y[i] - x[i]))
}

/// A choice from the search's coordinates (a, φ₁, t).
fn at(x: &[f64; 3]) -> Choice {
    Choice { a_m: x[0], phi1_rad: x[1], t_m: x[2] }
}

/// The search's coordinates (a, φ₁, t) of a choice: [`at`]'s inverse.
fn coords(ch: &Choice) -> [f64; 3] {
    [ch.a_m, ch.phi1_rad, ch.t_m]
}

impl<'a> Search<'a> {
    /// The search of a task, or `None` when the task cannot be searched (a ground
    /// segment of no length, or an input turn that is zero or not finite).
    fn new(
        task: &'a Task,
        limits: &'a Limits,
        settings: &'a SearchSettings,
        extra: &'a Extra<'a>,
        schedule: Option<&'a Schedule>,
    ) -> Option<Search<'a>> {
        if !(task.d_m > 0.0 && task.dphi_rad.is_finite() && task.dpsi_rad.is_finite() && task.dphi_rad != 0.0)
        {
            return None;
        }
        let (lo, hi, t_span) = search_box(task, limits);
        let [na, np, nt] = settings.grid;
        let step = [(hi / lo).powf(1.0 / na as f64).ln() * hi * 0.5, PI / np as f64, t_span / nt as f64];
        Some(Search { task, limits, settings, extra, schedule, step })
    }

    /// The objective of this search: a choice at a sample count, smoothed or not, asked
    /// up to a bar (see [`objective`]).
    fn cost(&self, ch: &Choice, samples: usize, smooth: bool, above: f64) -> f64 {
        objective(self.task, self.limits, ch, samples, smooth, self.extra, self.schedule, above)
    }

    /// The whole search: grid, Nelder–Mead from the best distinct starts (`seeds`
    /// first), the polish of the best few, and the final choice.
    fn run(&self, seeds: &[Choice]) -> Option<Outcome> {
        let settings = self.settings;
        let step = self.step;

        // Stage 1: grid. Each point: (cost, choice).
        let mut grid: Vec<(f64, Choice)> = grid_choices(self.task, self.limits, settings.grid)
            .into_par_iter()
            .map(|ch| (self.cost(&ch, settings.coarse_samples, false, f64::INFINITY), ch))
            .collect();
        let mut evaluations = grid.len();
        grid.sort_by(|x, y| x.0.total_cmp(&y.0));

        // Stage 2: Nelder–Mead from the best distinct starts.
        let mut starts: Vec<Choice> = seeds.to_vec();
        let wanted = settings.starts + seeds.len();
        for (_, ch) in &grid {
            if starts.len() >= wanted {
                break;
            }
            let distinct = starts.iter().all(|s| {
                (s.a_m - ch.a_m).abs() > 0.5 * step[0]
                    || wrap_pi(s.phi1_rad - ch.phi1_rad).abs() > 1.5 * step[1]
                    || (s.t_m - ch.t_m).abs() > 1.5 * step[2]
            });
            if distinct {
                starts.push(*ch);
            }
        }
        // The starts are independent: run them in parallel, collect in start order
        // (the same bits as a serial run). After `merge_after` evaluations, a run that has
        // come into a better run's basin stops (the two would polish to one optimum).
        let coarse_cost = |x: &[f64; 3], above: f64| self.cost(&at(x), settings.coarse_samples, true, above);
        let mut walks: Vec<NelderMead<3>> =
            starts.par_iter().map(|st| NelderMead::new(&mut { coarse_cost }, coords(st), step)).collect();
        let mut going = vec![true; walks.len()];
        let checkpoint = Some(settings.merge_after).filter(|&n| n < settings.coarse_evals);
        for budget in checkpoint.into_iter().chain([settings.coarse_evals]) {
            walks.par_iter_mut().zip(&going).filter(|(_, go)| **go).for_each(|(w, _)| {
                w.run(&mut { coarse_cost }, budget);
            });
            if budget < settings.coarse_evals {
                let bests: Vec<([f64; 3], f64)> = walks.iter().map(NelderMead::best).collect();
                for (go, stop) in going.iter_mut().zip(runs_to_stop(&bests, step, settings.merge_radius)) {
                    *go &= !stop;
                }
            }
        }
        let runs: Vec<((f64, Choice), usize)> = walks
            .par_iter()
            .map(|w| {
                let ch = at(&w.best().0);
                // Rank the local optima by the true objective (the maximum, not the p-norm).
                ((self.cost(&ch, settings.coarse_samples, false, f64::INFINITY), ch), w.evaluations())
            })
            .collect();
        evaluations += runs.iter().map(|r| r.1).sum::<usize>();
        let mut coarse: Vec<(f64, Choice)> = runs.into_iter().map(|r| r.0).collect();
        coarse.sort_by(|x, y| x.0.total_cmp(&y.0));
        // Stage 3: polish the best few with more samples: the best that meet every rule
        // (the final choice takes no other, and a polish keeps to the rules only from a
        // start that meets them), or the best few when none does.
        let meeting: Vec<&Choice> = coarse
            .iter()
            .filter(|(_, ch)| self.meets_every_rule(&coords(ch)))
            .take(settings.polished)
            .map(|(_, ch)| ch)
            .collect();
        let to_polish: Vec<&Choice> = if meeting.is_empty() {
            coarse.iter().take(settings.polished).map(|(_, ch)| ch).collect()
        } else {
            meeting
        };
        let polished: Vec<((f64, Choice), usize)> = to_polish.par_iter().map(|ch| self.polish(ch)).collect();
        evaluations += polished.iter().map(|r| r.1).sum::<usize>();
        let mut refined: Vec<(f64, Choice)> = polished.into_iter().map(|r| r.0).collect();
        refined.sort_by(|x, y| x.0.total_cmp(&y.0));

        // Final: the best candidate that meets every limit strictly, by its dense error.
        // The coarse local optima stay candidates too: they are the other basins.
        let candidates: Vec<&Choice> = refined
            .iter()
            .chain(coarse.iter())
            .chain(grid.iter().take(settings.starts))
            .map(|(_, ch)| ch)
            .collect();
        self.finish(&candidates, evaluations)
    }

    /// The polish of one local optimum `ch` at the fine samples: sequential linear
    /// programming on the minimax problem ([`Search::polish_linear`]), then Nelder–Mead
    /// from its point with a simplex of each of the settings' `polish_scales` of the
    /// grid's step ([`Search::polish_penalised`]), the point drawn back to the rules
    /// where it ends past one `ch` meets ([`Search::drawn_back`]). Returns (cost,
    /// choice) and the evaluations spent.
    fn polish(&self, ch: &Choice) -> ((f64, Choice), usize) {
        let x0 = coords(ch);
        let (mut x, mut v, mut evals) = self.polish_penalised(&x0);
        // The polish minimises the penalised cost, whose optimum can lie a hair past a
        // limit or into the clearance (where the penalty's weight is below the constraint's
        // price), and the final choice takes only a point that meets every rule: from a
        // start that meets them, the polished point is drawn back along the way it came to
        // the last point that does.
        if let Some(back) = self.drawn_back(&x0, &x) {
            x = back;
            v = self.fine_cost(&x, f64::INFINITY);
            evals += RESTORE_STEPS + 1;
        }
        ((v, at(&x)), evals)
    }

    /// [`Search::polish`] of the penalised cost alone, from `x0`: (point, cost,
    /// evaluations).
    fn polish_penalised(&self, x0: &[f64; 3]) -> ([f64; 3], f64, usize) {
        let mut g = |x: &[f64; 3], above: f64| self.fine_cost(x, above);
        let x0 = *x0;
        let f0 = g(&x0, f64::INFINITY);
        let (mut x, mut v, mut evals) = self.polish_linear(x0, f0, &mut g);
        evals += 1;
        // Then Nelder–Mead from it: the linear model's forward differences lose their edge
        // where several kinks of the minimax meet, and a small simplex about the point
        // still moves it on there.
        for &scale in self.settings.polish_scales {
            let small = self.step.map(|s| s * scale);
            let (xn, vn, n) = nelder_mead_bounded(&mut g, x, small, self.settings.polish_evals);
            evals += n;
            if vn <= v {
                x = xn;
                v = vn;
            }
        }
        (x, v, evals)
    }

    /// A polished point `x` that breaks a rule its start `x0` meets, drawn back along the
    /// line from `x0` to the last point that meets every rule (bisection, to 2⁻³⁰ of the
    /// way); `None` when `x` meets them, or `x0` does not.
    fn drawn_back(&self, x0: &[f64; 3], x: &[f64; 3]) -> Option<[f64; 3]> {
        if self.meets_every_rule(x) || !self.meets_every_rule(x0) {
            return None;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..RESTORE_STEPS {
            let mid = 0.5 * (lo + hi);
            if self.meets_every_rule(&lerp3(x0, x, mid)) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(lerp3(x0, x, lo))
    }

    /// The polish's cost at `x`: the fine samples, unsmoothed, asked up to `above`.
    fn fine_cost(&self, x: &[f64; 3], above: f64) -> f64 {
        self.cost(&at(x), self.settings.fine_samples, false, above)
    }

    /// Whether the four-bar at `x` meets every limit and the extra check, as the final
    /// choice asks ([`Search::finish`]).
    fn meets_every_rule(&self, x: &[f64; 3]) -> bool {
        construct(self.task, &at(x))
            .is_some_and(|s| violation(&s, self.limits) == Some(0.0) && self.clear(&s))
    }

    /// Whether `s` meets the extra check (interference, in a steered search) whole.
    fn clear(&self, s: &Synthesised) -> bool {
        (self.extra)(s, f64::INFINITY) == 0.0
    }

    /// The legs (sin, cos) of the errors the fine cost takes the largest |·| of, into
    /// `legs` (each up to a positive factor, as [`error_sine_cosine`] gives them), and the
    /// limits' margins ([`limit_margins`]) of the four-bar at `x`; `None` where it cannot
    /// be built or does not assemble.
    fn linear_model_at(&self, x: &[f64; 3], legs: &mut Vec<(f64, f64)>) -> Option<[f64; 8]> {
        let s = construct(self.task, &at(x))?;
        let margins = limit_margins(&s, self.limits)?;
        let n = self.settings.fine_samples;
        legs.clear();
        let mut keep = |_, l| {
            legs.push(l);
            true
        };
        match self.schedule {
            Some(sch) => sch.legs_while(&s, n, &mut keep)?,
            None => s.sampled_legs_while(n, &mut keep)?,
        };
        Some(margins)
    }

    /// A polish of `x` (its cost `fx`) by sequential linear programming on the minimax
    /// problem of the fine samples (Chebyshev's view: at a minimax optimum a few
    /// samples' errors equioscillate, and a linear model of them finds the step to it in
    /// a few iterations where a simplex takes hundreds of evaluations). At each point the
    /// signed sampled errors and the limits' margins ([`limit_margins`]) are linearised by
    /// forward differences. The linear programme ([`simplex_max`]) takes the step within
    /// a trust box of `radius` grid steps that lowers the largest |error| plus
    /// [`PENALTY`] × the limits' violation the most, letting no limit break further; the
    /// step is taken when the true cost (`g`: the penalties and the extra check, which the
    /// model leaves out) falls, and the box grows or shrinks with how well the model
    /// predicted the fall. Deterministic: the same point gives the same bits. Returns the
    /// best point, its cost and the evaluations spent (a sample walk each).
    fn polish_linear(
        &self,
        mut x: [f64; 3],
        mut fx: f64,
        g: &mut dyn FnMut(&[f64; 3], f64) -> f64,
    ) -> ([f64; 3], f64, usize) {
        const ITERATIONS: usize = 40;
        const H: f64 = 1e-7;
        // The programme's columns: the step in grid steps as p − q (p, q ≥ 0), u the fall
        // of the largest |error|, and r_l the fall of limit l's violation (at most the
        // violation: [`PENALTY`] per unit, as in the cost).
        const COLS: usize = 7 + 8;
        let mut evals = 0;
        let mut radius = 0.1;
        let (mut l0, mut l1) = (Vec::new(), Vec::new());
        let (mut e0, mut e1): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
        let mut jac: [Vec<f64>; 3] = Default::default();
        let mut grads = [[0.0; 8]; 3];
        let mut margins = [0.0; 8];
        let mut fresh = false;
        let (mut a, mut b) = (Vec::new(), Vec::new());
        let mut rows: Vec<(usize, f64)> = Vec::new();
        let mut objective = [0.0; COLS];
        objective[6] = 1.0;
        for c in &mut objective[7..] {
            *c = PENALTY;
        }
        for _ in 0..ITERATIONS {
            if !fresh {
                let Some(m0) = self.linear_model_at(&x, &mut l0) else { break };
                evals += 1;
                e0.clear();
                e0.extend(l0.iter().map(|&(y, x)| y.atan2(x)));
                for i in 0..3 {
                    let mut xp = x;
                    xp[i] += H * self.step[i];
                    let Some(m1) = self.linear_model_at(&xp, &mut l1) else { return (x, fx, evals) };
                    evals += 1;
                    e1.clear();
                    e1.extend(l1.iter().map(|&(y, x)| y.atan2(x)));
                    jac[i].clear();
                    jac[i].extend(e0.iter().zip(&e1).map(|(p, q)| (q - p) / H));
                    for l in 0..8 {
                        grads[i][l] = (m1[l] - m0[l]) / H;
                    }
                }
                margins = m0;
                fresh = true;
            }
            let z0 = e0.iter().fold(0.0_f64, |m, e| m.max(e.abs()));
            if z0 == 0.0 {
                break;
            }
            // The samples' rows: those within half the largest error first, then any the
            // step found breaks (cutting planes), until the step breaks none: the
            // programme of every sample's rows, both signs, at a fraction of its size.
            rows.clear();
            rows.extend(
                e0.iter().enumerate().filter(|(_, e)| e.abs() >= 0.5 * z0).map(|(k, &e)| (k, e.signum())),
            );
            let mut solved = None;
            for _ in 0..2 * e0.len() {
                a.clear();
                b.clear();
                let mut row = |gr: [f64; 3], col: usize, rhs: f64| {
                    let mut r = [0.0; COLS];
                    r[..3].copy_from_slice(&gr);
                    for i in 0..3 {
                        r[3 + i] = -gr[i];
                    }
                    r[col] = 1.0;
                    a.extend(r);
                    b.push(rhs.max(0.0));
                };
                for &(k, sg) in &rows {
                    // sg·(e + J·dx) ≤ z0 − u
                    row([jac[0][k], jac[1][k], jac[2][k]].map(|v| sg * v), 6, z0 - sg * e0[k]);
                }
                for l in 0..8 {
                    let gl = [grads[0][l], grads[1][l], grads[2][l]];
                    if margins[l] + gl.iter().map(|v| v.abs()).sum::<f64>() * radius > 0.0 {
                        // g + G·dx ≤ g⁺ − r_l
                        row(gl, 7 + l, -margins[l]);
                    }
                }
                for col in 0..COLS {
                    if col == 6 {
                        continue;
                    }
                    let mut r = [0.0; COLS];
                    r[col] = 1.0;
                    a.extend(r);
                    b.push(if col < 6 { radius } else { margins[col - 7].max(0.0) });
                }
                let Some(y) = simplex_max(&objective, &a, &b, 500) else { break };
                let z = z0 - y[6];
                let before = rows.len();
                for (k, &e) in e0.iter().enumerate() {
                    let at = e + (0..3).map(|i| jac[i][k] * (y[i] - y[3 + i])).sum::<f64>();
                    if at.abs() > z + 1e-12 * z0 && !rows.contains(&(k, at.signum())) {
                        rows.push((k, at.signum()));
                    }
                }
                if rows.len() == before {
                    solved = Some(y);
                    break;
                }
            }
            let Some(y) = solved else { break };
            let fall = y[6] + PENALTY * y[7..].iter().sum::<f64>();
            if !(fall > 1e-12 * z0) {
                break;
            }
            let xn = std::array::from_fn(|i| x[i] + (y[i] - y[3 + i]) * self.step[i]);
            let fnew = g(&xn, fx);
            evals += 1;
            if fnew < fx {
                let rho = (fx - fnew) / fall;
                x = xn;
                fx = fnew;
                fresh = false;
                if rho > 0.5 {
                    radius = (radius * 2.0_f64).min(1.0);
                } else if rho < 0.1 {
                    radius *= 0.5;
                }
            } else {
                radius *= 0.25;
            }
            if radius < 1e-7 {
                break;
            }
        }
        (x, fx, evals)
    }

    /// The search's last stage: of `candidates`, the best that meets every limit strictly
    /// (and the extra check), by its dense error; the distinct feasible others within
    /// [`ALTERNATIVES_WITHIN`] of it become the outcome's alternatives.
    ///
    /// The dense error is the dear part, so it is measured whole only where it can
    /// matter. The first feasible candidate (in order: the polished optima come first)
    /// sets a bar, [`ALTERNATIVES_WITHIN`] of its error; every other candidate's dense
    /// walk stops once it is past the bar, and a candidate past it can be neither the
    /// best nor an alternative (a candidate's error is at least the worst of its samples).
    /// Nor can a candidate that breaks a limit, once a feasible one exists. So the outcome
    /// is the one of scoring every candidate whole, which is what happens when no
    /// candidate is feasible.
    fn finish(&self, candidates: &[&Choice], evaluations: usize) -> Option<Outcome> {
        let n = self.settings.final_samples.max(2);
        let built: Vec<(usize, Synthesised, bool)> = candidates
            .par_iter()
            .enumerate()
            .filter_map(|(i, ch)| {
                let s = construct(self.task, ch)?;
                Some((i, s, violation(&s, self.limits) == Some(0.0)))
            })
            .collect();
        let clear = |s: &Synthesised| self.clear(s);
        // (ranking error, and own structural error and where when they are known), or None
        // past `stop` (or where it does not assemble). Against a schedule the ranking error
        // is the series walk's, and the own structural error (another dense walk and its
        // refinement) is made only for a candidate that is kept (`own`).
        let score = |s: &Synthesised, stop: f64| -> Option<(f64, Option<(f64, f64)>)> {
            match self.schedule {
                Some(sch) => {
                    let (rank, done) = sch.worst_error_until(s, n, stop)?;
                    done.then_some((rank, None))
                }
                None => {
                    let (w, at, done) = s.worst_sampled_error_until(n, stop)?;
                    if !done {
                        return None;
                    }
                    let (err, at) = structural_error_from(s, n, (w, at))?;
                    Some((err, Some((err, at))))
                }
            }
        };
        // The own structural error of a scored candidate; `None` where it does not
        // assemble over its own stroke (such a candidate is passed over, as if never scored).
        let own = |s: &Synthesised, known: Option<(f64, f64)>| known.or_else(|| structural_error(s, n));
        // (index, feasible, ranking error, own structural error and where if known, four-bar)
        type Scored = (usize, bool, f64, Option<(f64, f64)>, Synthesised);
        let first = built.iter().filter(|(_, s, ok)| *ok && clear(s)).find_map(|(i, s, _)| {
            let (r, known) = score(s, f64::INFINITY)?;
            own(s, known).map(|e| (*i, true, r, Some(e), *s))
        });
        let mut scored: Vec<Scored> = match first {
            Some(first) => {
                let (factor, plus) = ALTERNATIVES_WITHIN;
                // A hair over the bar, for the rounding of the walk.
                let stop = (first.2 * factor + plus) * (1.0 + 1e-9);
                let rest: Vec<Scored> = built
                    .par_iter()
                    .filter(|(i, _, ok)| *ok && *i > first.0)
                    .filter_map(|(i, s, _)| {
                        let (r, known) = score(s, stop)?;
                        clear(s).then_some((*i, true, r, known, *s))
                    })
                    .collect();
                std::iter::once(first).chain(rest).collect()
            }
            None => built
                .par_iter()
                .filter_map(|(i, s, ok)| {
                    let feasible = *ok && clear(s);
                    score(s, f64::INFINITY).map(|(r, known)| (*i, feasible, r, known, *s))
                })
                .collect(),
        };
        // Feasible first, then by error; ties keep their order (deterministic).
        scored.sort_by(|x, y| y.1.cmp(&x.1).then(x.2.total_cmp(&y.2)).then(x.0.cmp(&y.0)));
        // The best is the first whose own structural error is made; the alternatives are
        // those after it within the bar of its ranking error, each distinct from the best
        // and from the alternatives before it, its own error made only for it.
        let mut rest = scored.into_iter();
        let (feasible, rank, (err, at), best) =
            rest.by_ref().find_map(|(_, f, r, known, s)| own(&s, known).map(|e| (f, r, e, s)))?;
        // Distinct feasible optima: pins A₁ or B₁ apart by more than 5 % of d.
        let (factor, plus) = ALTERNATIVES_WITHIN;
        let mut alternatives: Vec<(f64, Synthesised)> = Vec::new();
        for (_, f, e, known, s) in rest.filter(|x| x.2 <= rank * factor + plus) {
            let distinct = |o: &Synthesised| {
                (o.construction.a1 - s.construction.a1).norm() > 0.05 * self.task.d_m
                    || (o.construction.b1 - s.construction.b1).norm() > 0.05 * self.task.d_m
            };
            if f && distinct(&best)
                && alternatives.iter().all(|(_, o)| distinct(o))
                && own(&s, known).is_some()
            {
                alternatives.push((e, s));
            }
        }
        Some(Outcome {
            best,
            worst_error_rad: err,
            worst_at_fraction: at,
            feasible,
            evaluations,
            alternatives,
            series_error_rad: self.schedule.map(|_| rank),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rook's knee, a four-bar of ratio 0.45, and one of negative strokes at ratio
    /// 1.54: the tasks the search's unit tests range over.
    fn three_tasks() -> [Task; 3] {
        [
            rook_knee(),
            Task { d_m: 0.069, dphi_rad: 110f64.to_radians(), dpsi_rad: 50f64.to_radians() },
            Task { d_m: 0.102, dphi_rad: -81.25f64.to_radians(), dpsi_rad: -125f64.to_radians() },
        ]
    }

    fn rook_knee() -> Task {
        Task { d_m: 0.053, dphi_rad: 110f64.to_radians(), dpsi_rad: 110f64.to_radians() }
    }

    #[test]
    fn a_run_in_a_better_runs_basin_stops() {
        let step = [0.002, 0.1, 0.004];
        let (pi, r) = (std::f64::consts::PI, 0.3);
        let bests = [
            ([0.03, 1.0, 0.01], 2.0),
            // Within 0.3 steps of run 0 in every coordinate, and better: run 0 stops.
            ([0.03 + 0.2 * 0.002, 1.0 - 0.25 * 0.1, 0.01 + 0.1 * 0.004], 1.0),
            ([0.04, 2.0, 0.02], 3.0),
            // Across ±π from each other (0.02 rad apart, a fifth of a step): the worse stops.
            ([0.05, pi - 0.01, 0.0], 0.5),
            ([0.05, -pi + 0.01, 0.0], 0.6),
            // Run 2's point and value again: the later run stops.
            ([0.04, 2.0, 0.02], 3.0),
            // 0.31 steps from run 1 in t alone: it goes on.
            ([0.03 + 0.2 * 0.002, 1.0 - 0.25 * 0.1, 0.01 + 0.41 * 0.004], 1.5),
        ];
        assert_eq!(runs_to_stop(&bests, step, r), [true, false, false, false, true, true, false]);
        // A radius of 0 stops only a run on the very point of a better one.
        assert_eq!(runs_to_stop(&bests, step, 0.0), [false, false, false, false, false, true, false]);
    }

    #[test]
    fn construction_is_exact_at_both_postures() {
        let task = rook_knee();
        let s = construct(&task, &Choice { a_m: 0.03, phi1_rad: 2.0, t_m: 0.01 }).unwrap();
        assert!(((s.construction.a2 - s.construction.b2).norm() - s.fourbar.c_m).abs() < 1e-15);
        assert!(s.error(s.phi_at(0.0)).unwrap().abs() < 1e-12);
        if !s.branch_defect {
            assert!(s.error(s.phi_at(1.0)).unwrap().abs() < 1e-12);
        }
    }

    #[test]
    fn the_worst_sample_is_the_largest_of_the_per_sample_errors() {
        // Against the per-sample atan2 of for_each_sampled_error: the same value, at the
        // same sample, on a grid of choices that includes errors past 90° (cos ≤ 0).
        let task = Task { d_m: 0.069, dphi_rad: 125f64.to_radians(), dpsi_rad: 56.25f64.to_radians() };
        let mut checked = [0usize; 2];
        for ch in grid_choices(
            &task,
            &Limits { min_link_m: 9e-3, max_link_m: 0.2, min_transmission_rad: 0.7 },
            [6, 18, 12],
        ) {
            let Some(s) = construct(&task, &ch) else { continue };
            let mut all = Vec::new();
            if s.for_each_sampled_error(64, |e| all.push(e.abs())).is_none() {
                assert!(s.worst_sampled_error(64).is_none());
                continue;
            }
            let (w, at) = s.worst_sampled_error(64).unwrap();
            let max = all.iter().copied().fold(0.0, f64::max);
            assert!((w - max).abs() <= 4.0 * f64::EPSILON * max, "{w} vs {max}");
            if max > 0.0 {
                assert!((all[at - 1] - max).abs() <= 4.0 * f64::EPSILON * max);
            }
            checked[usize::from(max > PI / 2.0)] += 1;
        }
        assert!(checked[0] > 50 && checked[1] > 5, "{checked:?}");
    }

    #[test]
    fn sampled_errors_agree_with_the_closed_form() {
        let task = Task { d_m: 0.069, dphi_rad: 125f64.to_radians(), dpsi_rad: 56.25f64.to_radians() };
        let s = construct(&task, &Choice { a_m: 0.05, phi1_rad: 1.9, t_m: 0.03 }).unwrap();
        let n = 50;
        let mut fast = Vec::new();
        s.for_each_sampled_error(n, |e| fast.push(e)).unwrap();
        assert_eq!(fast.len(), n - 1);
        for (k, e) in fast.iter().enumerate() {
            let exact = s.error(s.phi_at((k + 1) as f64 / n as f64)).unwrap();
            assert!((e - exact).abs() < 1e-12, "{k}: {e} vs {exact}");
        }
    }

    #[test]
    fn a_schedule_of_the_ideal_input_gives_the_structural_error() {
        // Fed exactly the linear input, the series error is the four-bar's own.
        let task = Task { d_m: 0.069, dphi_rad: 110f64.to_radians(), dpsi_rad: 50f64.to_radians() };
        let s = construct(&task, &Choice { a_m: 0.045, phi1_rad: 1.2, t_m: 0.02 }).unwrap();
        let sch = Schedule::from_fn(|f| Some((f * task.dphi_rad, f * task.dpsi_rad)), &[400]).unwrap();
        let mut own = 0.0_f64;
        s.for_each_sampled_error(400, |e| own = own.max(e.abs())).unwrap();
        assert!((sch.worst_error(&s, 400).unwrap() - own).abs() < 1e-12);
    }

    /// The outcome of scoring every candidate whole (the final choice before it learnt
    /// to stop the walks of candidates past its bar), its alternatives cut at
    /// [`ALTERNATIVES_WITHIN`].
    fn finish_scoring_all(
        search: &Search,
        candidates: &[&Choice],
    ) -> Option<(Synthesised, f64, bool, Vec<f64>)> {
        let n = search.settings.final_samples;
        let mut scored: Vec<(bool, f64, f64, Synthesised)> = candidates
            .iter()
            .filter_map(|ch| {
                let s = construct(search.task, ch)?;
                let feasible =
                    violation(&s, search.limits) == Some(0.0) && (search.extra)(&s, f64::INFINITY) == 0.0;
                let (err, _) = structural_error(&s, n)?;
                let rank = match search.schedule {
                    Some(sch) => sch.worst_error(&s, n)?,
                    None => err,
                };
                Some((feasible, rank, err, s))
            })
            .collect();
        scored.sort_by(|x, y| y.0.cmp(&x.0).then(x.1.total_cmp(&y.1)));
        let (feasible, rank, err, best) = scored.first().cloned()?;
        let mut alternatives: Vec<(f64, Synthesised)> = Vec::new();
        for (f, e, _, s) in scored.iter().skip(1) {
            let distinct = |o: &Synthesised| {
                (o.construction.a1 - s.construction.a1).norm() > 0.05 * search.task.d_m
                    || (o.construction.b1 - s.construction.b1).norm() > 0.05 * search.task.d_m
            };
            if *f && distinct(&best) && alternatives.iter().all(|(_, o)| distinct(o)) {
                alternatives.push((*e, *s));
            }
        }
        let (factor, plus) = ALTERNATIVES_WITHIN;
        let alts = alternatives.iter().map(|a| a.0).filter(|e| *e <= rank * factor + plus).collect();
        Some((best, err, feasible, alts))
    }

    #[test]
    fn a_polished_point_past_a_rule_is_drawn_back_to_the_rules() {
        // From grid cells that meet every rule (μ's bound and the link lengths, and an
        // extra check of a smooth clearance: the coupler at least 0.9 d), the polish of the
        // penalised cost can end a hair past one, where the penalty's weight is below the
        // constraint's price. Drawn back, the point meets every rule and lies on the way
        // from its start; the polish the search uses ends where the rules are met. The
        // cases drawn back are counted: 5 of 92 when measured; at least 3, or this would
        // hardly test anything.
        let tasks = three_tasks();
        let settings = SearchSettings::default();
        let (mut starts, mut drawn) = (0, 0);
        for task in &tasks {
            for mu_deg in [40.0, 45.0, 50.0] {
                let limits = Limits {
                    min_link_m: 9e-3,
                    max_link_m: 1.5 * task.d_m,
                    min_transmission_rad: f64::to_radians(mu_deg),
                };
                for extra_on in [false, true] {
                    let d = task.d_m;
                    let extra = move |s: &Synthesised, _stop: f64| {
                        if extra_on { (0.9 * d - s.fourbar.c_m).max(0.0) / d } else { 0.0 }
                    };
                    let search = Search::new(task, &limits, &settings, &extra, None).unwrap();
                    let mut cells: Vec<(f64, Choice)> = grid_choices(task, &limits, settings.grid)
                        .into_iter()
                        .filter(|ch| search.meets_every_rule(&coords(ch)))
                        .map(|ch| (search.cost(&ch, settings.coarse_samples, false, f64::INFINITY), ch))
                        .collect();
                    cells.sort_by(|x, y| x.0.total_cmp(&y.0));
                    for (_, ch) in cells.iter().take(12) {
                        starts += 1;
                        let x0 = coords(ch);
                        let (x, _, _) = search.polish_penalised(&x0);
                        if let Some(back) = search.drawn_back(&x0, &x) {
                            drawn += 1;
                            assert!(search.meets_every_rule(&back), "{back:?} from {x0:?}");
                            // On the line from the start to the polished point, short of it.
                            let f = (0..3)
                                .map(|i| (back[i] - x0[i]) / (x[i] - x0[i]))
                                .find(|f| f.is_finite())
                                .unwrap();
                            assert!((0.0..1.0).contains(&f), "{f}");
                            for i in 0..3 {
                                assert!(
                                    (x0[i] + f * (x[i] - x0[i]) - back[i]).abs()
                                        <= 1e-9 * x0[i].abs().max(1e-3)
                                );
                            }
                        }
                        let ((_, polished), _) = search.polish(ch);
                        assert!(search.meets_every_rule(&coords(&polished)), "{polished:?} from {ch:?}");
                    }
                }
            }
        }
        println!("{drawn} of {starts} polishes drawn back to the rules");
        assert!(drawn >= 3 && starts >= 80, "{drawn} of {starts}");
    }

    #[test]
    fn the_final_choice_is_the_one_of_scoring_every_candidate_whole() {
        // Candidates: the grid's cells and a whole search's optima (its best and its
        // alternatives: the knee's ratio of 1 has mirror-image optima of one error), the
        // optima first (a tight bar) and last (the bar of a poor cell); an extra check
        // that fails some; a schedule or none; limits that some or none meet.
        let tasks = three_tasks();
        let settings = SearchSettings { final_samples: 400, ..SearchSettings::default() };
        let (mut compared, mut with_alternatives, mut infeasible) = (0, 0, 0);
        for task in &tasks {
            let sch = Schedule::from_fn(
                |f| Some((f * task.dphi_rad, f * task.dpsi_rad + 0.01 * (3.0 * f).sin())),
                &[24, 96, 400],
            )
            .unwrap();
            for (mu_deg, max_link) in [(40.0, 1.5), (40.0, 3.0), (89.0, 1.5)] {
                let limits = Limits {
                    min_link_m: 9e-3,
                    max_link_m: max_link * task.d_m,
                    min_transmission_rad: f64::to_radians(mu_deg),
                };
                let cells = grid_choices(task, &limits, [4, 12, 8]);
                for (extra_on, schedule) in [(false, None), (true, None), (false, Some(&sch))] {
                    let extra = move |s: &Synthesised, _stop: f64| {
                        if extra_on && s.choice.t_m < 0.0 { 1.0 } else { 0.0 }
                    };
                    let searched: Vec<Choice> =
                        synthesise_seeded(task, &limits, &settings, &extra, &[], schedule)
                            .map(|o| {
                                std::iter::once(o.best.choice)
                                    .chain(o.alternatives.iter().map(|a| a.1.choice))
                                    .collect()
                            })
                            .unwrap_or_default();
                    let search = Search::new(task, &limits, &settings, &extra, schedule).unwrap();
                    for optima_first in [true, false] {
                        let mut candidates: Vec<&Choice> = cells.iter().collect();
                        if optima_first {
                            candidates.splice(0..0, searched.iter());
                        } else {
                            candidates.extend(searched.iter());
                        }
                        let want = finish_scoring_all(&search, &candidates);
                        let got = search.finish(&candidates, 0).map(|o| {
                            let alts = o.alternatives.iter().map(|a| a.0).collect();
                            (o.best, o.worst_error_rad, o.feasible, alts)
                        });
                        assert_eq!(got, want, "{task:?} μ {mu_deg} max_link {max_link}");
                        let w = want.unwrap();
                        with_alternatives += usize::from(!w.3.is_empty());
                        infeasible += usize::from(!w.2);
                        compared += 1;
                    }
                }
            }
        }
        assert_eq!(compared, 54);
        // Both kinds of case were met: alternatives to keep, and no feasible candidate.
        assert!(with_alternatives >= 4 && infeasible >= 4, "{with_alternatives} {infeasible}");
    }

    #[test]
    fn degenerate_choice_is_none() {
        // A zero-length input horn.
        let task = rook_knee();
        assert!(construct(&task, &Choice { a_m: 0.0, phi1_rad: 0.0, t_m: 0.0 }).is_none());
    }
}
