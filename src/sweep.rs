//! Parametric studies: `synth sweep DESIGN --vary KEY=FROM:TO:STEPS [--vary KEY2=…]`.
//!
//! Each grid point is the design with the dotted key(s) set, validated by the same
//! parser, then synthesised and verified in full (interference and take-off included)
//! exactly as a single run would do it. A point that fails keeps its row with the reason;
//! one bad point never stops the sweep. Points run in parallel on all cores (rayon), and
//! the results are in grid order, so a parallel sweep writes the same bytes as a serial one.
//!
//! Entry points: [`Vary::parse`], [`run`], [`csv`], [`svg()`].

use crate::design::{Design, DesignError};
use crate::leg::Joint;
use crate::pipeline::{Options, analyse};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::sync::atomic::{AtomicUsize, Ordering};

/// One varied key: `KEY=FROM:TO:STEPS`, STEPS values from FROM to TO inclusive.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// Dotted key of design.toml (`segments.foot`, `postures.crouch.tmt`).
    pub key: String,
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Number of values (≥ 1).
    pub steps: usize,
}

impl Vary {
    /// Parses `KEY=FROM:TO:STEPS`.
    pub fn parse(s: &str) -> Result<Vary, String> {
        let (key, range) =
            s.split_once('=').ok_or_else(|| format!("--vary `{s}`: expected KEY=FROM:TO:STEPS"))?;
        let parts: Vec<&str> = range.split(':').collect();
        if parts.len() != 3 || key.trim().is_empty() {
            return Err(format!("--vary `{s}`: expected KEY=FROM:TO:STEPS"));
        }
        let num = |x: &str, what: &str| {
            x.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("--vary `{s}`: {what} `{x}` is not a finite number"))
        };
        let steps: usize =
            parts[2].trim().parse().ok().filter(|n| *n >= 1 && *n <= 100_000).ok_or_else(|| {
                format!("--vary `{s}`: STEPS `{}` must be a whole number from 1 to 100000", parts[2])
            })?;
        Ok(Vary {
            key: key.trim().to_string(),
            from: num(parts[0], "FROM")?,
            to: num(parts[1], "TO")?,
            steps,
        })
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
    pub result: Result<PointResult, String>,
}

/// The design text at a grid point.
pub fn design_text(base: &toml::Table, vary: &[Vary], values: &[f64]) -> Result<String, String> {
    let mut t = base.clone();
    for (v, x) in vary.iter().zip(values) {
        set_key(&mut t, &v.key, *x)?;
    }
    toml::to_string(&t).map_err(|e| e.to_string())
}

fn evaluate(
    base: &toml::Table,
    file: &str,
    vary: &[Vary],
    values: &[f64],
    opts: &Options,
) -> Result<PointResult, String> {
    let text = design_text(base, vary, values)?;
    // The point's text is regenerated, so its line numbers are not the file's: name the
    // key and the value instead.
    let d = Design::from_toml_str(&text, file).map_err(|e| {
        let at: Vec<String> = vary.iter().zip(values).map(|(v, x)| format!("{} = {x}", v.key)).collect();
        match &e.key {
            Some(k) => format!("{} (at {}): key `{k}`: {}", e.file, at.join(", "), e.message),
            None => format!("{} (at {}): {}", e.file, at.join(", "), e.message),
        }
    })?;
    let an = analyse(&d, opts).map_err(|e| e.to_string())?;
    let v = &an.verification;
    let failures = an.failures();
    let lk = an.takeoff.linkage.as_ref();
    Ok(PointResult {
        worst_error_deg: [0, 1, 2].map(|i| v.joints[i].worst_error_rad.to_degrees()),
        mu_min_deg: [0, 1, 2].map(|i| v.fourbars[i].mu_range_rad.map_or(f64::NAN, |m| m.0.to_degrees())),
        interference: an.interference.interference.len(),
        v_plus_mps: lk.map(|t| t.v_plus_mps),
        angle_deg: lk.map(|t| t.angle_deg),
        passed: failures.is_empty(),
        reason: failures.into_iter().next(),
    })
}

/// Runs the sweep. `jobs`: threads (`None`: all cores). `progress` is called with the
/// number of points done, from a worker thread.
pub fn run(
    design_text: &str,
    file: &str,
    vary: &[Vary],
    opts: &Options,
    jobs: Option<usize>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<Point>, DesignError> {
    // The base design must be usable, and every key must name a number it can hold.
    Design::from_toml_str(design_text, file)?;
    let base: toml::Table = toml::from_str(design_text).map_err(|e| DesignError {
        file: file.into(),
        line: None,
        column: None,
        key: None,
        message: e.to_string(),
    })?;
    for v in vary {
        let bad = |message: String| DesignError {
            file: file.into(),
            line: None,
            column: None,
            key: Some(v.key.clone()),
            message,
        };
        let text = self::design_text(&base, std::slice::from_ref(v), &[v.from]).map_err(bad)?;
        if let Err(e) = Design::from_toml_str(&text, file)
            && e.message.contains("unknown field")
        {
            return Err(bad(format!("--vary names a key design.toml does not have: {}", e.message)));
        }
    }
    let axes: Vec<Vec<f64>> = vary.iter().map(Vary::values).collect();
    let mut grid: Vec<Vec<f64>> = vec![vec![]];
    for axis in &axes {
        grid =
            grid.into_iter().flat_map(|g| axis.iter().map(move |x| [g.clone(), vec![*x]].concat())).collect();
    }
    let done = AtomicUsize::new(0);
    let total = grid.len();
    let work = |values: &Vec<f64>| {
        // A panic in one point must not stop the sweep: keep it as that row's reason.
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            evaluate(&base, file, vary, values, opts)
        }))
        .unwrap_or_else(|_| Err("internal error at this point (please report it)".into()));
        progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
        Point { values: values.clone(), result: r }
    };
    let points = match jobs {
        Some(1) => grid.iter().map(work).collect(),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map(|pool| pool.install(|| grid.par_iter().map(work).collect()))
            .unwrap_or_else(|_| grid.iter().map(work).collect()),
        None => grid.par_iter().map(work).collect(),
    };
    Ok(points)
}

fn num(x: f64) -> String {
    if x.is_finite() { format!("{x}") } else { String::new() }
}

/// sweep.csv: one row per point, numbers at full precision.
pub fn csv(vary: &[Vary], points: &[Point]) -> String {
    let mut o = String::new();
    for v in vary {
        let _ = write!(o, "{},", v.key);
    }
    for j in Joint::DRIVEN {
        let _ = write!(o, "{}_worst_error_deg,", j.name());
    }
    o.push_str("knee_mu_min_deg,ankle_mu_min_deg,tmt_mu_min_deg,interferences,v_plus_mps,takeoff_angle_deg,passed,reason\n");
    for p in points {
        for x in &p.values {
            let _ = write!(o, "{},", num(*x));
        }
        match &p.result {
            Ok(r) => {
                for x in r.worst_error_deg.iter().chain(&r.mu_min_deg) {
                    let _ = write!(o, "{},", num(*x));
                }
                let _ = writeln!(
                    o,
                    "{},{},{},{},\"{}\"",
                    r.interference,
                    r.v_plus_mps.map_or(String::new(), num),
                    r.angle_deg.map_or(String::new(), num),
                    r.passed,
                    r.reason.clone().unwrap_or_default().replace('"', "'")
                );
            }
            Err(e) => {
                let _ = writeln!(o, ",,,,,,,,,false,\"{}\"", e.replace('"', "'").replace('\n', " "));
            }
        }
    }
    o
}

/// A text label on a plot, mm.
fn label(x: f64, y: f64, size: f64, txt: String) -> svg::node::element::Text {
    svg::node::element::Text::new(txt)
        .set("x", x)
        .set("y", y)
        .set("font-size", size)
        .set("font-family", "DejaVu Sans, Arial, sans-serif")
}

/// One panel of the one-key plot: named series against the key, and a bound line.
struct LinePanel {
    title: String,
    series: Vec<(String, Vec<f64>)>,
    bound: Option<(f64, String)>,
}

/// The one-key plot: stacked panels with their own axes, five ticks and a legend.
fn line_panels(vary: &Vary, xs: &[f64], panels: &[LinePanel], failing: &[bool]) -> svg::Document {
    use svg::node::element::path::Data;
    use svg::node::element::{Circle, Line, Path, Rectangle};
    let t = label;
    let (w, m, ph) = (230.0, 18.0, 55.0);
    let h = panels.len() as f64 * (ph + m) + m + 12.0;
    let mut doc = svg::Document::new()
        .set("width", format!("{w}mm"))
        .set("height", format!("{h}mm"))
        .set("viewBox", (0, 0, w, h))
        .add(Rectangle::new().set("width", "100%").set("height", "100%").set("fill", "white"));
    let colors = ["#1f77b4", "#ff7f0e", "#2ca02c"];
    let (x0v, x1v) = (vary.from.min(vary.to), vary.from.max(vary.to));
    let x1v = if x1v > x0v { x1v } else { x0v + 1.0 };
    for (pi, panel) in panels.iter().enumerate() {
        let top = m + pi as f64 * (ph + m);
        let (px0, px1, py0, py1) = (m + 8.0, w - 48.0, top, top + ph);
        let finite: Vec<f64> =
            panel.series.iter().flat_map(|(_, v)| v.iter().cloned()).filter(|x| x.is_finite()).collect();
        let (mut lo, mut hi) =
            finite.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &x| (a.0.min(x), a.1.max(x)));
        if let Some((b, _)) = &panel.bound {
            (lo, hi) = (lo.min(0.0), hi.max(*b));
        }
        if !lo.is_finite() {
            (lo, hi) = (0.0, 1.0);
        }
        // At least a span of 1 % of the value (and 0.1): flat lines stay flat.
        let min_span = (0.01 * lo.abs().max(hi.abs())).max(0.1);
        if hi - lo < min_span {
            let c = 0.5 * (hi + lo);
            (lo, hi) = (c - min_span / 2.0, c + min_span / 2.0);
        }
        let px = |x: f64| px0 + (x - x0v) / (x1v - x0v) * (px1 - px0);
        let py = |v: f64| py1 - (v - lo) / (hi - lo) * (py1 - py0);
        doc = doc
            .add(
                Rectangle::new()
                    .set("x", px0)
                    .set("y", py0)
                    .set("width", px1 - px0)
                    .set("height", ph)
                    .set("fill", "none")
                    .set("stroke", "#000")
                    .set("stroke-width", 0.3),
            )
            .add(t(px0, py0 - 3.0, 3.2, panel.title.clone()))
            .add(t((px0 + px1) / 2.0 - 12.0, py1 + 9.0, 2.8, vary.key.clone()));
        for k in 0..=4 {
            let v = lo + (hi - lo) * k as f64 / 4.0;
            let x = x0v + (x1v - x0v) * k as f64 / 4.0;
            doc = doc
                .add(
                    Line::new()
                        .set("x1", px0)
                        .set("x2", px1)
                        .set("y1", py(v))
                        .set("y2", py(v))
                        .set("stroke", "#eee")
                        .set("stroke-width", 0.15),
                )
                .add(t(
                    px0 - 1.5 - 2.0 * format!("{v:.3}").len() as f64 * 0.6,
                    py(v) + 0.9,
                    2.3,
                    format!("{v:.3}"),
                ))
                .add(t(px(x) - 3.0, py1 + 4.5, 2.3, format!("{}", (x * 1e4).round() / 1e4)));
        }
        if let Some((b, name)) = &panel.bound {
            doc = doc
                .add(
                    Line::new()
                        .set("x1", px0)
                        .set("x2", px1)
                        .set("y1", py(*b))
                        .set("y2", py(*b))
                        .set("stroke", "#c00")
                        .set("stroke-width", 0.3)
                        .set("stroke-dasharray", "2 1"),
                )
                .add(t(px1 + 3.0, py(*b) + 1.0, 2.4, name.clone()).set("fill", "#c00"));
        }
        for (si, (name, vals)) in panel.series.iter().enumerate() {
            let mut data = Data::new();
            let mut started = false;
            for (x, v) in xs.iter().zip(vals) {
                if v.is_finite() {
                    let pt = (px(*x), py(*v));
                    data = if started { data.line_to(pt) } else { data.move_to(pt) };
                    started = true;
                }
            }
            if started {
                doc = doc.add(
                    Path::new()
                        .set("d", data)
                        .set("fill", "none")
                        .set("stroke", colors[si % 3])
                        .set("stroke-width", 0.5),
                );
            }
            let ly = py0 + 4.0 + 4.5 * si as f64;
            doc = doc
                .add(
                    Line::new()
                        .set("x1", px1 + 3.0)
                        .set("x2", px1 + 9.0)
                        .set("y1", ly)
                        .set("y2", ly)
                        .set("stroke", colors[si % 3])
                        .set("stroke-width", 0.8),
                )
                .add(t(px1 + 10.5, ly + 1.0, 2.5, name.clone()));
        }
        for (x, f) in xs.iter().zip(failing) {
            if *f {
                doc = doc.add(
                    Circle::new().set("cx", px(*x)).set("cy", py1 - 1.5).set("r", 0.8).set("fill", "#c00"),
                );
            }
        }
    }
    doc.add(t(
        m,
        h - 5.0,
        2.6,
        "red dots on an axis: points that fail a check (the reason is in sweep.csv)".into(),
    ))
}

/// sweep.svg: each output against the key (one key), or a heat map of the worst joint
/// error over the grid (two keys). Points that fail are marked.
pub fn svg(vary: &[Vary], points: &[Point], max_error_deg: f64) -> String {
    use svg::Document;
    use svg::node::element::{Line, Rectangle};
    let t = label;
    let worst =
        |p: &Point| p.result.as_ref().ok().map(|r| r.worst_error_deg.iter().cloned().fold(0.0, f64::max));
    let mut doc;
    if vary.len() == 1 {
        let xs: Vec<f64> = points.iter().map(|p| p.values[0]).collect();
        let get = |f: &dyn Fn(&PointResult) -> f64| -> Vec<f64> {
            points.iter().map(|p| p.result.as_ref().map_or(f64::NAN, f)).collect()
        };
        let panels: Vec<LinePanel> = vec![
            LinePanel {
                title: "worst joint error vs gear model (°)".into(),
                series: Joint::DRIVEN
                    .iter()
                    .enumerate()
                    .map(|(i, j)| (j.name().to_string(), get(&|r| r.worst_error_deg[i])))
                    .collect(),
                bound: Some((max_error_deg, "max_error".into())),
            },
            LinePanel {
                title: "least transmission angle μ (°)".into(),
                series: ["knee four-bar", "ankle four-bar", "tmt four-bar"]
                    .iter()
                    .enumerate()
                    .map(|(i, n)| (n.to_string(), get(&|r| r.mu_min_deg[i])))
                    .collect(),
                bound: None,
            },
            LinePanel {
                title: "take-off speed V⁺, linkage (m/s)".into(),
                series: vec![("V⁺".into(), get(&|r| r.v_plus_mps.unwrap_or(f64::NAN)))],
                bound: None,
            },
            LinePanel {
                title: "take-off direction from +x, linkage (°)".into(),
                series: vec![("angle".into(), get(&|r| r.angle_deg.unwrap_or(f64::NAN)))],
                bound: None,
            },
        ];
        let failing: Vec<bool> = points.iter().map(|p| !matches!(&p.result, Ok(r) if r.passed)).collect();
        doc = line_panels(&vary[0], &xs, &panels, &failing);
    } else {
        let (nx, ny) = (vary[0].steps, vary[1].steps);
        let cell = (160.0 / nx.max(ny) as f64).clamp(1.0, 12.0);
        let (m, w, h) = (25.0, (25.0 + nx as f64 * cell + 50.0).max(190.0), 25.0 + ny as f64 * cell + 30.0);
        doc = Document::new()
            .set("width", format!("{w}mm"))
            .set("height", format!("{h}mm"))
            .set("viewBox", (0, 0, w, h))
            .add(Rectangle::new().set("width", "100%").set("height", "100%").set("fill", "white"))
            .add(t(m, 10.0, 3.5, format!("worst joint error (°) over {} × {}", vary[0].key, vary[1].key)));
        // Colour from the least to the largest worst error in the grid.
        let hi = points.iter().filter_map(worst).fold(f64::NEG_INFINITY, f64::max);
        let lo = points.iter().filter_map(worst).fold(f64::INFINITY, f64::min);
        let (lo, hi) = if hi > lo { (lo, hi) } else { (lo - 0.5, lo + 0.5) };
        for (k, p) in points.iter().enumerate() {
            let (ix, iy) = (k / ny, k % ny);
            let (x, y) = (m + ix as f64 * cell, m + (ny - 1 - iy) as f64 * cell);
            let fill = match worst(p) {
                Some(e) => {
                    let f = ((e - lo) / (hi - lo)).clamp(0.0, 1.0);
                    format!(
                        "rgb({},{},{})",
                        (255.0 * f) as u8,
                        (200.0 * (1.0 - f)) as u8,
                        (255.0 * (1.0 - f)) as u8
                    )
                }
                None => "#888".to_string(),
            };
            doc = doc.add(
                Rectangle::new()
                    .set("x", x)
                    .set("y", y)
                    .set("width", cell)
                    .set("height", cell)
                    .set("fill", fill),
            );
            if !matches!(&p.result, Ok(r) if r.passed) {
                doc = doc.add(
                    Line::new()
                        .set("x1", x)
                        .set("y1", y)
                        .set("x2", x + cell)
                        .set("y2", y + cell)
                        .set("stroke", "#000")
                        .set("stroke-width", 0.2),
                );
            }
            if cell >= 8.0
                && let Some(e) = worst(p)
            {
                doc = doc.add(t(x + 0.8, y + cell / 2.0 + 0.8, (cell / 5.0).min(2.4), format!("{e:.2}")));
            }
        }
        let gx = m + nx as f64 * cell;
        doc = doc
            .add(t(
                m,
                m + ny as f64 * cell + 6.0,
                2.6,
                format!("{}: {} → {}", vary[0].key, vary[0].from, vary[0].to),
            ))
            .add(t(
                m,
                m + ny as f64 * cell + 11.0,
                2.6,
                format!("{} (up): {} → {}", vary[1].key, vary[1].from, vary[1].to),
            ))
            .add(t(gx + 4.0, m + 4.0, 2.6, format!("blue {lo:.3}° … red {hi:.3}°")))
            .add(t(gx + 4.0, m + 19.0, 2.6, format!("bound: {max_error_deg:.2}°")))
            .add(t(gx + 4.0, m + 9.0, 2.6, "crossed: fails a check".into()))
            .add(t(gx + 4.0, m + 14.0, 2.6, "grey: unusable design".into()));
    }
    let mut s = doc.to_string();
    s.push('\n');
    s
}
