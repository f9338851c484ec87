//! A study's plan and its records: the varied keys ([`Vary`]), the points ([`Study`]:
//! a grid or a Latin hypercube), the slices ([`Shard`]) and the record a shard keeps of
//! what it is a slice of ([`ShardRecord`]), and a point's result ([`Point`]): the data
//! [`crate::sweep`] runs and [`crate::export::sweep`] writes and reads back.
//!
//! Entry points: [`Vary::parse`], [`Study::new`], [`Shard::parse`].

use crate::design::{DesignError, is_numeric_key, numeric_keys};
use crate::pipeline::{LegRank, PipelineError};

/// Why a sweep cannot run at all.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// A `--vary` argument that does not parse.
    #[error("--vary `{spec}`: {why}")]
    BadVary {
        /// The argument as given.
        spec: String,
        /// What is wrong with it.
        why: String,
    },
    /// A key the design schema has no number for.
    #[error("--vary names `{key}`, which is not a numeric key of design.toml (numeric keys: {})", numeric_keys().join(", "))]
    UnknownKey {
        /// The key.
        key: String,
    },
    /// The base design is unusable.
    #[error(transparent)]
    Design(#[from] DesignError),
    /// A `--shard` that does not parse.
    #[error("--shard `{0}`: expected K/N with 1 ≤ K ≤ N")]
    BadShard(String),
    /// A study that asks for both or neither of a grid and a sample.
    #[error("{0}")]
    BadStudy(String),
    /// Shards that do not make one sweep.
    #[error("sweep merge: {0}")]
    Merge(String),
    /// More points than a sweep may have.
    #[error(
        "the grid has {points} points; a sweep may have at most {MAX_POINTS} (split it with fewer STEPS)"
    )]
    TooMany {
        /// Points asked for (saturated).
        points: usize,
    },
}

/// Most points a sweep may have.
pub const MAX_POINTS: usize = 100_000;

/// Why one grid point has no result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PointError {
    /// The design at this point is unusable input.
    #[error("{file} (at {at}): {}{message}", key.as_ref().map_or(String::new(), |k| format!("key `{k}`: ")))]
    Unusable {
        /// The design file.
        file: String,
        /// The varied values, `key = value, …`.
        at: String,
        /// The key to blame.
        key: Option<String>,
        /// What is wrong.
        message: String,
    },
    /// No linkage could be made.
    #[error(transparent)]
    NoLinkage(#[from] PipelineError),
    /// The point's design text could not be built.
    #[error("cannot set the varied keys: {0}")]
    Text(String),
    /// A bug: the point panicked.
    #[error("internal error at this point (please report it)")]
    Internal,
    /// A reason read back from a shard's sweep.csv.
    #[error("{0}")]
    Recorded(String),
}

/// One varied key: `KEY=FROM:TO:STEPS`, STEPS values from FROM to TO inclusive.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// Dotted key of design.toml (`segments.foot`, `postures.crouch.tmt`).
    pub key: String,
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Number of values (≥ 1); 0 for a range that a sampled study draws from.
    pub steps: usize,
}

impl Vary {
    /// Parses `KEY=FROM:TO:STEPS`; the key must be one of [`numeric_keys`].
    pub fn parse(s: &str) -> Result<Vary, SweepError> {
        let bad = |why: String| SweepError::BadVary { spec: s.to_string(), why };
        let (key, range) = s.split_once('=').ok_or_else(|| bad("expected KEY=FROM:TO:STEPS".into()))?;
        let parts: Vec<&str> = range.split(':').collect();
        if !(parts.len() == 3 || parts.len() == 2) || key.trim().is_empty() {
            return Err(bad("expected KEY=FROM:TO:STEPS (or KEY=FROM:TO with --sample)".into()));
        }
        let key = key.trim();
        if !is_numeric_key(key) {
            return Err(SweepError::UnknownKey { key: key.to_string() });
        }
        let num = |x: &str, what: &str| {
            x.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(format!("{what} `{x}` is not a finite number")))
        };
        // No STEPS: a range for a sampled study (steps 0).
        let steps: usize = match parts.get(2) {
            None => 0,
            Some(st) => st
                .trim()
                .parse()
                .ok()
                .filter(|n| *n >= 1 && *n <= 100_000)
                .ok_or_else(|| bad(format!("STEPS `{st}` must be a whole number from 1 to 100000")))?,
        };
        Ok(Vary { key: key.to_string(), from: num(parts[0], "FROM")?, to: num(parts[1], "TO")?, steps })
    }

    /// The values.
    pub fn values(&self) -> Vec<f64> {
        if self.steps == 1 {
            return vec![self.from];
        }
        (0..self.steps)
            .map(|k| self.from + (self.to - self.from) * k as f64 / (self.steps - 1) as f64)
            .collect()
    }
}

/// What one grid point gave.
#[derive(Debug, Clone, PartialEq)]
pub struct PointResult {
    /// Worst error per joint (knee, ankle, tmt), degrees.
    pub worst_error_deg: [f64; 3],
    /// Least transmission angle per four-bar, degrees.
    pub mu_min_deg: [f64; 3],
    /// Interferences found.
    pub interference: usize,
    /// Take-off speed V⁺ (linkage, massless as in eq. 3.20), m/s.
    pub v_plus_mps: Option<f64>,
    /// Its direction from +x, degrees.
    pub angle_deg: Option<f64>,
    /// Simulated take-off (linkage, every part's mass): speed at lift-off, m/s.
    pub jump_v_mps: Option<f64>,
    /// Its angle from +x, degrees.
    pub jump_angle_deg: Option<f64>,
    /// The body's pitch rate at lift-off, rad/s.
    pub jump_omega_radps: Option<f64>,
    /// Simulated landing (`[landing]`): peak ground force between impacts, N.
    pub landing_peak_force_n: Option<f64>,
    /// Its deepest hip angle, degrees.
    pub landing_min_hip_deg: Option<f64>,
    /// Every check passed.
    pub passed: bool,
    /// The first failing check.
    pub reason: Option<String>,
}

/// One row.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// The varied values, in the order of the keys.
    pub values: Vec<f64>,
    /// The result, or why there is none (an unusable design at this point).
    pub result: Result<PointResult, PointError>,
    /// The rank of the point's leg (`None` when it has none, or for a row read back
    /// from a shard's sweep.csv).
    pub rank: Option<LegRank>,
}

/// How a study's points are chosen.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Plan {
    /// Every combination of the keys' values (one or two keys, each `FROM:TO:STEPS`).
    Grid,
    /// `n` points of a Latin hypercube over the keys' ranges (any number of keys, each
    /// `FROM:TO`), drawn from `seed`.
    Sample {
        /// Points.
        n: usize,
        /// Seed of the draw.
        seed: u64,
    },
}

/// A study: the keys and how its points are chosen.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Study {
    /// The varied keys.
    pub keys: Vec<VaryRecord>,
    /// Grid or sample.
    pub plan: Plan,
}

/// A [`Vary`] as the shard record holds it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VaryRecord {
    /// Dotted key.
    pub key: String,
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Values (0: a sampled range).
    pub steps: usize,
}

/// SplitMix64 (Steele, Lea and Flood, 2014): a small, well-mixed generator, so that a
/// seed gives the same sample on every machine and version.
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1), 53 bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in 0..n.
    pub fn below(&mut self, n: usize) -> usize {
        ((self.unit() * n as f64) as usize).min(n - 1)
    }
}

impl Study {
    /// A study from the parsed `--vary` keys: a grid (one or two keys with STEPS) or,
    /// with `sample`, a Latin hypercube (ranges without STEPS).
    pub fn new(vary: &[Vary], sample: Option<(usize, u64)>) -> Result<Study, SweepError> {
        let keys: Vec<VaryRecord> = vary
            .iter()
            .map(|v| VaryRecord { key: v.key.clone(), from: v.from, to: v.to, steps: v.steps })
            .collect();
        for (i, k) in keys.iter().enumerate() {
            if keys[..i].iter().any(|o| o.key == k.key) {
                return Err(SweepError::BadStudy(format!(
                    "--vary {}: the key is given twice; vary each key once",
                    k.key
                )));
            }
        }
        let plan = match sample {
            None => {
                if vary.is_empty() || vary.len() > 2 {
                    return Err(SweepError::BadStudy(format!(
                        "--vary: give one or two keys, not {}",
                        vary.len()
                    )));
                }
                if let Some(v) = vary.iter().find(|v| v.steps == 0) {
                    return Err(SweepError::BadStudy(format!(
                        "--vary {}: a grid needs KEY=FROM:TO:STEPS (a range without STEPS is for --sample)",
                        v.key
                    )));
                }
                Plan::Grid
            }
            Some((n, seed)) => {
                if vary.is_empty() || vary.len() > 16 {
                    return Err(SweepError::BadStudy(format!(
                        "--sample: give from 1 to 16 keys as KEY=FROM:TO, not {}",
                        vary.len()
                    )));
                }
                if let Some(v) = vary.iter().find(|v| v.steps != 0) {
                    return Err(SweepError::BadStudy(format!(
                        "--vary {}: with --sample give the range alone, KEY=FROM:TO",
                        v.key
                    )));
                }
                if n == 0 || n > MAX_POINTS {
                    return Err(SweepError::BadStudy(format!(
                        "--sample: from 1 to {MAX_POINTS} points, not {n}"
                    )));
                }
                Plan::Sample { n, seed }
            }
        };
        let study = Study { keys, plan };
        if study.len() > MAX_POINTS {
            return Err(SweepError::TooMany { points: study.len() });
        }
        Ok(study)
    }

    /// How many points the study has.
    pub fn len(&self) -> usize {
        match self.plan {
            Plan::Grid => self.keys.iter().fold(1usize, |n, k| n.saturating_mul(k.steps)),
            Plan::Sample { n, .. } => n,
        }
    }

    /// Whether it has no point (never, for a study [`Study::new`] made).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The keys as [`Vary`].
    pub fn vary(&self) -> Vec<Vary> {
        self.keys
            .iter()
            .map(|k| Vary { key: k.key.clone(), from: k.from, to: k.to, steps: k.steps })
            .collect()
    }

    /// Every point of the study, in order: the grid with the last key fastest, or the
    /// sample in the order drawn. Each sampled key's range is cut into n equal strata,
    /// and each stratum holds exactly one point, at a uniform place within it.
    pub fn points(&self) -> Vec<Vec<f64>> {
        match &self.plan {
            Plan::Grid => {
                let mut grid: Vec<Vec<f64>> = vec![vec![]];
                for axis in self.vary().iter().map(Vary::values) {
                    grid = grid
                        .into_iter()
                        .flat_map(|g| axis.iter().map(move |x| [g.clone(), vec![*x]].concat()))
                        .collect();
                }
                grid
            }
            Plan::Sample { n, seed } => {
                let mut rng = SplitMix64(*seed);
                let mut cols = Vec::new();
                for k in &self.keys {
                    // Fisher–Yates shuffle of the strata.
                    let mut strata: Vec<usize> = (0..*n).collect();
                    for i in (1..*n).rev() {
                        let j = rng.below(i + 1);
                        strata.swap(i, j);
                    }
                    let col: Vec<f64> = strata
                        .iter()
                        .map(|&st| k.from + (k.to - k.from) * (st as f64 + rng.unit()) / *n as f64)
                        .collect();
                    cols.push(col);
                }
                (0..*n).map(|i| cols.iter().map(|c| c[i]).collect()).collect()
            }
        }
    }
}

/// One slice of a study: the K-th of N interleaved slices (points K−1, K−1+N, …).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// Which, 1-based.
    pub k: usize,
    /// Of how many.
    pub n: usize,
}

impl Shard {
    /// Parses `K/N`.
    pub fn parse(s: &str) -> Result<Shard, SweepError> {
        let bad = || SweepError::BadShard(s.to_string());
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) =
            (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if k == 0 || n == 0 || k > n || n > MAX_POINTS {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }

    /// Whether point `i` is in this slice.
    pub fn holds(&self, i: usize) -> bool {
        i % self.n == self.k - 1
    }
}

/// `sweep_shard.json`: what a shard's sweep.csv is a slice of, for [`crate::sweep::merge`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShardRecord {
    /// The design's name.
    pub design: String,
    /// The study.
    pub study: Study,
    /// This slice.
    pub shard: Shard,
    /// Points in the whole study.
    pub total: usize,
    /// The design's `max_error`, degrees (the plots' bound).
    pub max_error_deg: f64,
    /// The design's `min_transmission`, degrees (the plots' μ bound; absent in an older record).
    #[serde(default)]
    pub min_transmission_deg: Option<f64>,
    /// The search's effort, `--effort` ("full" in a record without it).
    #[serde(default = "full_effort")]
    pub effort: String,
    /// The design file's text, fingerprinted ([`design_fingerprint`]): shards of two
    /// designs that share a name do not merge.
    #[serde(default)]
    pub design_fingerprint: String,
}

/// A fingerprint of a design file's text: 64-bit FNV-1a, in hex. It tells two designs
/// apart (any edit changes it); it is not a defence against a forged record.
pub fn design_fingerprint(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
}

impl ShardRecord {
    /// Checks a record read from a file as strictly as a design: the study is one
    /// [`Study::new`] would make, the slice is one of it, and the names can name files.
    pub fn check(&self) -> Result<(), String> {
        if !crate::design::is_file_name(&self.design) {
            return Err(format!("`design` = {:?} cannot name an output folder", self.design));
        }
        if self.design_fingerprint.is_empty() {
            return Err("the record does not identify its design (no `design_fingerprint`): run the shard again with this synth".into());
        }
        let vary: Vec<Vary> = self
            .study
            .keys
            .iter()
            .map(|k| {
                let spec = if k.steps == 0 {
                    format!("{}={}:{}", k.key, k.from, k.to)
                } else {
                    format!("{}={}:{}:{}", k.key, k.from, k.to, k.steps)
                };
                let v = Vary::parse(&spec).map_err(|e| e.to_string())?;
                // The record's numbers as given, not as printed and read back.
                Ok(Vary { from: k.from, to: k.to, ..v })
            })
            .collect::<Result<_, String>>()?;
        let sample = match self.study.plan {
            Plan::Grid => None,
            Plan::Sample { n, seed } => Some((n, seed)),
        };
        let study = Study::new(&vary, sample).map_err(|e| e.to_string())?;
        if study != self.study {
            return Err("the study is not one synth makes".into());
        }
        if self.total != study.len() {
            return Err(format!("`total` is {}, but the study has {} points", self.total, study.len()));
        }
        let Shard { k, n } = self.shard;
        if n == 0 || k == 0 || k > n || n > MAX_POINTS {
            return Err(format!("`shard` {k}/{n} is not a slice: give 1 ≤ k ≤ n ≤ {MAX_POINTS}"));
        }
        if !(self.max_error_deg.is_finite() && self.max_error_deg > 0.0 && self.max_error_deg <= 90.0) {
            return Err(format!("`max_error_deg` {} is not a bound from 0 to 90°", self.max_error_deg));
        }
        if crate::synthesis::Effort::from_name(&self.effort).is_none() {
            return Err(format!("`effort` {:?} is not an effort", self.effort));
        }
        Ok(())
    }
}

fn full_effort() -> String {
    crate::synthesis::Effort::Full.name().to_string()
}
