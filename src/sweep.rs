//! Parametric studies: `synth sweep DESIGN --vary KEY=FROM:TO:STEPS [--vary KEY2=…]`.
//!
//! Each grid point is the design with the dotted key(s) set, validated by the same
//! parser, then synthesised and verified in full (interference and take-off included)
//! exactly as a single run would do it; of the rest of a run's analysis, only the two
//! take-offs its row shows are made (the stroke path and the other three simulations
//! are not). A point that fails keeps its row with the reason;
//! one bad point never stops the sweep. Points run in parallel on all cores (rayon), and
//! the results are in grid order, so a parallel sweep writes the same bytes as a serial one.
//!
//! With warm starts ([`Execution::warm`]) the points then try their grid neighbours'
//! legs in rounds, and keep one that ranks better ([`crate::pipeline::LegRank`]).
//!
//! [`merge`] joins shards. The plan and its records are [`crate::study`]'s, the CSV and
//! the SVG [`crate::export::sweep`]'s (both re-exported here).
//!
//! Entry points: [`run`], [`merge`]; [`Vary::parse`], [`csv()`], [`svg()`].

pub use crate::export::sweep::{csv, csv_columns, svg};
pub use crate::study::*;

use crate::design::{Design, DesignError, Objective, is_numeric_key};
use crate::export::sweep::read_points;
use crate::pipeline::{Candidate, FreeSearches, LegRank, Options, search, search_from};
use crate::synthesis::Synthesised;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Sets a dotted key in a TOML table (creating tables on the way).
fn set_key(t: &mut toml::Table, key: &str, v: f64) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    let mut cur = t;
    for p in &parts[..parts.len() - 1] {
        let entry = cur.entry(p.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        cur = entry.as_table_mut().ok_or_else(|| format!("`{key}`: `{p}` is not a table"))?;
    }
    let last = parts[parts.len() - 1];
    if let Some(old) = cur.get(last)
        && !matches!(old, toml::Value::Float(_) | toml::Value::Integer(_))
    {
        return Err(format!("`{key}` is not a number in the design"));
    }
    cur.insert(last.to_string(), toml::Value::Float(v));
    Ok(())
}

/// The design text at a grid point.
pub fn design_text(base: &toml::Table, vary: &[Vary], values: &[f64]) -> Result<String, PointError> {
    let mut t = base.clone();
    for (v, x) in vary.iter().zip(values) {
        set_key(&mut t, &v.key, *x).map_err(PointError::Text)?;
    }
    toml::to_string(&t).map_err(|e| PointError::Text(e.to_string()))
}

/// A point's leg and its rank; for the warm starts also its design (`None` otherwise:
/// a sweep of many points need not hold every design).
#[derive(Debug)]
struct Held {
    design: Option<Design>,
    fourbars: [Synthesised; 3],
    rank: LegRank,
}

/// The point's design, parsed from its regenerated text.
fn point_design(base: &toml::Table, file: &str, vary: &[Vary], values: &[f64]) -> Result<Design, PointError> {
    let text = design_text(base, vary, values)?;
    // The point's text is regenerated, so its line numbers are not the file's: name the
    // key and the value instead.
    Design::from_toml_str(&text, file).map_err(|e| {
        let at: Vec<String> = vary
            .iter()
            .zip(values)
            .map(|(v, x)| format!("{} = {}", v.key, crate::design::short(*x)))
            .collect();
        PointError::Unusable { file: e.file, at: at.join(", "), key: e.key, message: e.message }
    })
}

/// A point alone: the leg and the figures a single run of its design gives.
fn evaluate(
    base: &toml::Table,
    file: &str,
    vary: &[Vary],
    values: &[f64],
    opts: &Options,
    memo: &FreeSearches,
) -> Result<(PointResult, Held), PointError> {
    let d = point_design(base, file, vary, values)?;
    let (leg, _) = search(&d, opts, Some(memo))?;
    Ok(summarise(d, &leg))
}

/// A point's row and its leg: of the rest of the analysis, only the take-offs and the
/// landing the row shows and the strength check are made (the same figures and verdict
/// [`crate::pipeline::analyse`] gives).
fn summarise(design: Design, leg: &Candidate) -> (PointResult, Held) {
    let mut failures = leg.failures();
    let (lk, massed) = rayon::join(|| leg.takeoff_estimate(), || leg.massed());
    let crate::pipeline::MassedRuns { jump, landing, strength } = massed;
    // As a single run's verdict: a simulation that stopped part-way fails the point, and
    // so does a part below the safety factor.
    failures.extend(crate::pipeline::simulation_failure(&jump));
    if let Some(s) = &strength {
        failures.extend(s.failures(&design));
    }
    let jump = jump.ok().map(|r| r.jump).filter(|j| j.ending == crate::jump::Ending::LiftOff);
    let row = PointResult {
        worst_error_deg: leg.joint_errors_rad().map(f64::to_degrees),
        mu_min_deg: leg.mu_ranges_rad().map(|m| m.map_or(f64::NAN, |m| m.0.to_degrees())),
        interference: leg.interferences(),
        v_plus_mps: lk.as_ref().map(|t| t.v_plus_mps),
        angle_deg: lk.as_ref().map(|t| t.angle_deg),
        jump_v_mps: jump.as_ref().map(|j| j.speed_mps()),
        jump_angle_deg: jump.as_ref().map(|j| j.angle_deg()),
        jump_omega_radps: jump.as_ref().map(|j| j.omega_radps),
        landing_peak_force_n: landing.as_ref().ok().map(|l| l.peak_ground_force_n),
        landing_min_hip_deg: landing.as_ref().ok().map(|l| l.deepest_hip_rad.to_degrees()),
        passed: failures.is_empty(),
        reason: failures.first().map(ToString::to_string),
    };
    (row, Held { design: Some(design), fourbars: leg.fourbars(), rank: leg.rank })
}

/// The least improvement, rad, for which a point takes a leg polished from a
/// neighbour's: it stops legs creeping back and forth between neighbours by rounding.
/// (A neighbour's leg taken as it is needs only be better at all.)
const WARM_GAIN_RAD: f64 = 1e-6;

/// Whether two designs have the same mechanism problem: the same segments and gear
/// model, so that a leg of one is a leg of the other (the bounds, masses and the like
/// may differ).
fn same_problem(a: &Design, b: &Design) -> bool {
    a.segments == b.segments && a.gear == b.gear
}

/// The best of the legs point `here` can make from its neighbour `from`'s, if it beats
/// `best` (the point's leg so far): `from`'s leg as it is, when the two points pose the
/// same mechanism problem, and the leg searched locally from `from`'s four-bars, when
/// `from`'s leg ranks better at its point than `best` does here.
fn warm_candidate(here: &Held, from: &Held, best: LegRank, opts: &Options) -> Update {
    let (d, from_design) = (here.design.as_ref()?, from.design.as_ref()?);
    let mut found: Option<Candidate> = None;
    if same_problem(d, from_design) {
        let c = Candidate::of_linkage(d, opts, from.fourbars);
        if c.rank.better_than(&best, 0.0) {
            found = Some(c);
        }
    }
    // The local search costs a fraction of a whole one: made only from a neighbour
    // whose leg ranks better where it is than this point's leg does here.
    let bar = found.as_ref().map_or(best, |c| c.rank);
    if from.rank.better_than(&best, WARM_GAIN_RAD)
        && let Ok(c) = search_from(d, opts, &from.fourbars.map(|s| s.choice))
        && c.rank.better_than(&bar, WARM_GAIN_RAD)
    {
        found = Some(c);
    }
    found.map(|c| summarise(d.clone(), &c))
}

/// Neighbours of each grid point: the points one step away along each key.
fn grid_neighbours(steps: &[usize]) -> Vec<Vec<usize>> {
    let n: usize = steps.iter().product();
    (0..n)
        .map(|i| {
            let mut out = Vec::new();
            // Row-major, the last key fastest.
            let mut stride = 1;
            for &k in steps.iter().rev() {
                let c = (i / stride) % k;
                if c > 0 {
                    out.push(i - stride);
                }
                if c + 1 < k {
                    out.push(i + stride);
                }
                stride *= k;
            }
            out.sort_unstable();
            out
        })
        .collect()
}

/// What the warm starts did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct WarmSummary {
    /// Rounds run (in each, every point tries the legs its neighbours took in the last).
    pub rounds: usize,
    /// Points whose leg came from a neighbour's.
    pub improved: usize,
    /// Whether the rounds ended because no point changed (not at the cap).
    pub settled: bool,
}

/// A point's row and leg, when it takes a new one.
type Update = Option<(PointResult, Held)>;

/// Runs a closure over the listed points (in parallel or not), in their order.
type MapPoints<'a> = dyn Fn(&(dyn Fn(usize) -> Update + Sync), &[usize]) -> Vec<Update> + 'a;

/// The warm rounds over the grid (see [`Execution::warm`]), in place. `map` runs a
/// closure over the points that may change, in parallel or not.
fn warm_rounds(
    results: &mut [Result<(PointResult, Held), PointError>],
    neighbours: &[Vec<usize>],
    opts: &Options,
    map: &MapPoints,
) -> WarmSummary {
    let n = results.len();
    let cap = n.max(1);
    let mut changed = vec![true; n];
    let mut took = vec![false; n];
    let mut summary = WarmSummary::default();
    while summary.rounds < cap {
        let todo: Vec<usize> = (0..n).filter(|&i| neighbours[i].iter().any(|&j| changed[j])).collect();
        if todo.is_empty() {
            summary.settled = true;
            break;
        }
        summary.rounds += 1;
        let view: &[Result<(PointResult, Held), PointError>] = results;
        let try_point = |i: usize| {
            let here = &view[i].as_ref().ok()?.1;
            let mut best: Update = None;
            for &j in neighbours[i].iter().filter(|&&j| changed[j]) {
                let Ok((_, from)) = &view[j] else { continue };
                let bar = best.as_ref().map_or(here.rank, |b| b.1.rank);
                if let Some(c) = warm_candidate(here, from, bar, opts) {
                    best = Some(c);
                }
            }
            best
        };
        let updates = map(&try_point, &todo);
        changed = vec![false; n];
        for (i, u) in todo.into_iter().zip(updates) {
            if let Some(u) = u {
                results[i] = Ok(u);
                changed[i] = true;
                took[i] = true;
            }
        }
    }
    summary.settled |= !changed.iter().any(|&c| c);
    summary.improved = took.iter().filter(|&&t| t).count();
    summary
}

/// How a study runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Execution {
    /// Only this slice of the study (`None`: all of it).
    pub shard: Option<Shard>,
    /// Threads (`None`: all cores; 1 runs serially).
    pub jobs: Option<usize>,
    /// Warm starts: after every point has run alone, each point tries its grid
    /// neighbours' legs, in rounds, and takes one that ranks better ([`LegRank`]): the
    /// neighbour's leg as it is, when the two points differ only in keys that leave the
    /// mechanism problem unchanged (bounds, masses, …), and the leg searched locally from
    /// the neighbour's four-bars when the neighbour's leg ranks better at its own point
    /// than this point's leg does here. A round's legs are what the last round left, so the
    /// result does not depend on the threads. A point is never worse than alone; along a
    /// key that only loosens the bounds, the leg is never worse than the tighter
    /// neighbour's. Grids only, whole (no shard), and `objective = "joints"` only.
    pub warm: bool,
}

/// Runs the study (or one shard of it). `progress` is called with the number of points
/// done, from a worker thread (the warm rounds do not report).
pub fn run(
    design_text: &str,
    file: &str,
    study: &Study,
    opts: &Options,
    how: Execution,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(Vec<Point>, Option<WarmSummary>), SweepError> {
    // The base design must be usable, and every key must name a number it can hold.
    let base_design = Design::from_toml_str(design_text, file)?;
    let base: toml::Table = toml::from_str(design_text).map_err(|e| DesignError {
        file: file.into(),
        line: None,
        column: None,
        key: None,
        message: e.to_string(),
    })?;
    let vary = study.vary();
    for v in &vary {
        if !is_numeric_key(&v.key) {
            return Err(SweepError::UnknownKey { key: v.key.clone() });
        }
    }
    if how.warm {
        let why = if how.shard.is_some() {
            Some("--warm needs the whole study: a point's neighbours may be in other shards")
        } else if study.plan != Plan::Grid {
            Some("--warm needs a grid: its neighbours are the points one step away along a key")
        } else if base_design.linkage.objective != Objective::Joints {
            Some("--warm ranks legs by their worst joint error: it needs objective = \"joints\"")
        } else {
            None
        };
        if let Some(why) = why {
            return Err(SweepError::BadStudy(why.into()));
        }
    }
    let all = study.points();
    let grid: Vec<Vec<f64>> = all
        .into_iter()
        .enumerate()
        .filter(|(i, _)| how.shard.is_none_or(|s| s.holds(*i)))
        .map(|(_, p)| p)
        .collect();
    let done = AtomicUsize::new(0);
    let total = grid.len();
    let memo = FreeSearches::default();
    let work = |values: &Vec<f64>| {
        // A panic in one point must not stop the sweep: keep it as that row's reason.
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            evaluate(&base, file, &vary, values, opts, &memo)
        }))
        .unwrap_or(Err(PointError::Internal))
        .map(|(row, mut held)| {
            if !how.warm {
                held.design = None;
            }
            (row, held)
        });
        progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
        r
    };
    let pool = match how.jobs {
        Some(n) if n > 1 => rayon::ThreadPoolBuilder::new().num_threads(n).build().ok(),
        _ => None,
    };
    let serial = how.jobs == Some(1) || (how.jobs.is_some() && pool.is_none());
    let mut results: Vec<Result<(PointResult, Held), PointError>> = if serial {
        grid.iter().map(work).collect()
    } else {
        on(pool.as_ref(), || grid.par_iter().map(work).collect())
    };
    let summary = how.warm.then(|| {
        let neighbours = grid_neighbours(&vary.iter().map(|v| v.steps).collect::<Vec<_>>());
        let map = |f: &(dyn Fn(usize) -> Update + Sync), todo: &[usize]| {
            // A panic here only loses the warm start: the point keeps its leg.
            let guard =
                |i: usize| std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(i))).unwrap_or(None);
            if serial {
                todo.iter().map(|&i| guard(i)).collect()
            } else {
                on(pool.as_ref(), || todo.par_iter().map(|&i| guard(i)).collect())
            }
        };
        warm_rounds(&mut results, &neighbours, opts, &map)
    });
    let points = grid
        .into_iter()
        .zip(results)
        .map(|(values, r)| {
            let rank = r.as_ref().ok().map(|(_, held)| held.rank);
            Point { values, result: r.map(|(row, _)| row), rank }
        })
        .collect();
    Ok((points, summary))
}

/// Runs `f` in `pool`, or in rayon's global pool when there is none.
fn on<T: Send>(pool: Option<&rayon::ThreadPool>, f: impl FnOnce() -> T + Send) -> T {
    match pool {
        Some(p) => p.install(f),
        None => f(),
    }
}

/// Largest shard file `merge` reads: a 100,000-point sweep.csv is about 30 MB.
pub const MAX_SHARD_FILE_BYTES: u64 = 256 << 20;

/// A file's text, refused past [`MAX_SHARD_FILE_BYTES`] before it is read.
fn read_small(path: &std::path::Path) -> Result<String, String> {
    use std::io::Read as _;
    let f = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let mut text = String::new();
    f.take(MAX_SHARD_FILE_BYTES + 1).read_to_string(&mut text).map_err(|e| e.to_string())?;
    if text.len() as u64 > MAX_SHARD_FILE_BYTES {
        return Err(format!("larger than {} MB: not a shard's file", MAX_SHARD_FILE_BYTES >> 20));
    }
    Ok(text)
}

/// Joins shard folders (each with sweep.csv and sweep_shard.json) into the whole study's
/// points, in order: the same points the study gives when run at once.
pub fn merge(dirs: &[std::path::PathBuf]) -> Result<(ShardRecord, Vec<Point>), SweepError> {
    let bad = |m: String| SweepError::Merge(m);
    let mut shards = Vec::new();
    for d in dirs {
        let rec_path = d.join("sweep_shard.json");
        let rec: ShardRecord =
            read_small(&rec_path).map_err(|e| bad(format!("{}: {e}", rec_path.display()))).and_then(|t| {
                serde_json::from_str(&t).map_err(|e| bad(format!("{}: {e}", rec_path.display())))
            })?;
        rec.check().map_err(|e| bad(format!("{}: not a valid shard record: {e}", rec_path.display())))?;
        let csv_path = d.join("sweep.csv");
        let text = read_small(&csv_path).map_err(|e| bad(format!("{}: {e}", csv_path.display())))?;
        let points = read_points(&text, rec.study.keys.len())
            .map_err(|e| bad(format!("{}: {e}", csv_path.display())))?;
        shards.push((d.clone(), rec, points));
    }
    let Some((_, first, _)) = shards.first() else {
        return Err(bad("give the shard folders to join".into()));
    };
    let first = first.clone();
    let n = first.shard.n;
    let mut seen = vec![None; n];
    for (d, rec, _) in &shards {
        if rec.design_fingerprint != first.design_fingerprint {
            return Err(bad(format!(
                "{} is a shard of another design than {} (the design files differ, though both are named `{}`)",
                d.display(),
                dirs[0].display(),
                rec.design
            )));
        }
        let same = rec.design == first.design
            && rec.study == first.study
            && rec.shard.n == n
            && rec.total == first.total
            && rec.max_error_deg.to_bits() == first.max_error_deg.to_bits();
        if same && rec.effort != first.effort {
            return Err(bad(format!(
                "{} was searched at effort {}, {} at effort {}: a study joins shards of one effort",
                d.display(),
                rec.effort,
                dirs[0].display(),
                first.effort
            )));
        }
        if !same {
            return Err(bad(format!(
                "{} is a shard of another study than {}",
                d.display(),
                dirs[0].display()
            )));
        }
        if let Some(other) = seen[rec.shard.k - 1].replace(d.clone()) {
            return Err(bad(format!(
                "shard {}/{n} is given twice ({} and {})",
                rec.shard.k,
                other.display(),
                d.display()
            )));
        }
    }
    if let Some(k) = seen.iter().position(Option::is_none) {
        return Err(bad(format!("shard {}/{n} is missing", k + 1)));
    }
    // Every record was checked: the study has at most MAX_POINTS points.
    let expect = first.study.points();
    let mut out: Vec<Option<Point>> = vec![None; first.total];
    for (d, rec, points) in shards {
        let idx: Vec<usize> = (0..first.total).filter(|i| rec.shard.holds(*i)).collect();
        if idx.len() != points.len() {
            return Err(bad(format!(
                "{}: {} rows, not the shard's {}",
                d.display(),
                points.len(),
                idx.len()
            )));
        }
        for (i, p) in idx.into_iter().zip(points) {
            if p.values.iter().zip(&expect[i]).any(|(a, b)| a.to_bits() != b.to_bits()) {
                return Err(bad(format!("{}: a row's values are not the study's point {i}", d.display())));
            }
            out[i] = Some(p);
        }
    }
    Ok((first, out.into_iter().flatten().collect()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_neighbours_are_one_step_along_each_key() {
        // A 3 × 2 grid, the last key fastest: point 3 is (1, 1).
        let n = grid_neighbours(&[3, 2]);
        assert_eq!(n[0], vec![1, 2]);
        assert_eq!(n[3], vec![1, 2, 5]);
        assert_eq!(n[5], vec![3, 4]);
        assert_eq!(grid_neighbours(&[4])[1], vec![0, 2]);
        assert!(grid_neighbours(&[1])[0].is_empty());
    }
}
