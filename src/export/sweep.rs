//! sweep.csv and sweep.svg: a study's points written, and sweep.csv read back for
//! `synth sweep merge`.
//!
//! Entry points: [`csv()`], [`svg()`], [`csv_columns`].

use crate::kinematics::Joint;
use crate::study::{Plan, Point, PointError, PointResult, Study, Vary};

/// Reads a shard's sweep.csv back into its points: every figure finite or empty, every
/// verdict `true` or `false`.
pub fn read_points(text: &str, n_keys: usize) -> Result<Vec<Point>, String> {
    let mut r = ::csv::Reader::from_reader(text.as_bytes());
    let mut out = Vec::new();
    for row in r.records() {
        let row = row.map_err(|e| e.to_string())?;
        if row.len() != n_keys + csv_columns().len() {
            return Err(format!("a row has {} columns, not {}", row.len(), n_keys + csv_columns().len()));
        }
        // An empty field is a figure that was not computed; any other must be finite.
        let f = |i: usize| -> Result<f64, String> {
            let t = &row[i];
            if t.is_empty() {
                return Ok(f64::NAN);
            }
            t.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("`{t}` in column {} is not a finite number", i + 1))
        };
        let opt = |i: usize| -> Result<Option<f64>, String> { Ok(Some(f(i)?).filter(|x| !x.is_nan())) };
        let values = (0..n_keys).map(f).collect::<Result<Vec<_>, _>>()?;
        if values.iter().any(|v| v.is_nan()) {
            return Err("a row has no value for a varied key".into());
        }
        let c = n_keys;
        // Every column but the verdict's two holds a number.
        let figures = csv_columns().len() - 2;
        let numbers_empty = (c..c + figures).all(|i| row[i].is_empty());
        let reason = row[c + figures + 1].to_string();
        let result = if numbers_empty {
            Err(PointError::Recorded(reason))
        } else {
            Ok(PointResult {
                worst_error_deg: [f(c)?, f(c + 1)?, f(c + 2)?],
                mu_min_deg: [f(c + 3)?, f(c + 4)?, f(c + 5)?],
                interference: row[c + 6].parse().map_err(|_| format!("`{}` is not a count", &row[c + 6]))?,
                v_plus_mps: opt(c + 7)?,
                angle_deg: opt(c + 8)?,
                jump_v_mps: opt(c + 9)?,
                jump_angle_deg: opt(c + 10)?,
                jump_omega_radps: opt(c + 11)?,
                landing_peak_force_n: opt(c + 12)?,
                landing_min_hip_deg: opt(c + 13)?,
                passed: match &row[c + 14] {
                    "true" => true,
                    "false" => false,
                    t => return Err(format!("`{t}` in column {} is not true or false", c + 15)),
                },
                reason: Some(reason).filter(|r| !r.is_empty()),
            })
        };
        out.push(Point { values, result, rank: None });
    }
    Ok(out)
}

fn num(x: f64) -> String {
    if x.is_finite() { format!("{x}") } else { String::new() }
}

/// The columns of sweep.csv after the varied keys: each joint's worst error and each
/// four-bar's least μ (made from the leg's tables), then the leg's figures and verdict.
pub fn csv_columns() -> &'static [&'static str] {
    static COLUMNS: std::sync::OnceLock<Vec<&'static str>> = std::sync::OnceLock::new();
    COLUMNS.get_or_init(|| {
        let leak = |s: String| -> &'static str { Box::leak(s.into_boxed_str()) };
        let mut c: Vec<&'static str> =
            Joint::DRIVEN.iter().map(|j| leak(format!("{}_worst_error_deg", j.name()))).collect();
        c.extend(crate::kinematics::FOURBARS.iter().map(|f| leak(format!("{}_mu_min_deg", f.label))));
        c.extend([
            "interferences",
            "v_plus_mps",
            "takeoff_angle_deg",
            "jump_v_mps",
            "jump_angle_deg",
            "jump_omega_radps",
            "landing_peak_force_n",
            "landing_min_hip_deg",
            "passed",
            "reason",
        ]);
        c
    })
}

/// sweep.csv: one row per point, numbers at full precision (they read back to the same
/// bits), written with the csv crate (RFC 4180 quoting).
pub fn csv(vary: &[Vary], points: &[Point]) -> Result<String, ::csv::Error> {
    let mut w = ::csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = vary.iter().map(|v| v.key.clone()).collect();
    header.extend(csv_columns().iter().map(|c| c.to_string()));
    w.write_record(&header)?;
    for p in points {
        let mut row: Vec<String> = p.values.iter().map(|x| num(*x)).collect();
        match &p.result {
            Ok(r) => {
                row.extend(r.worst_error_deg.iter().chain(&r.mu_min_deg).map(|x| num(*x)));
                row.push(r.interference.to_string());
                row.push(r.v_plus_mps.map_or(String::new(), num));
                row.push(r.angle_deg.map_or(String::new(), num));
                for x in [
                    r.jump_v_mps,
                    r.jump_angle_deg,
                    r.jump_omega_radps,
                    r.landing_peak_force_n,
                    r.landing_min_hip_deg,
                ] {
                    row.push(x.map_or(String::new(), num));
                }
                row.push(r.passed.to_string());
                row.push(r.reason.clone().unwrap_or_default());
            }
            Err(e) => {
                row.extend((0..csv_columns().len() - 2).map(|_| String::new()));
                row.push("false".into());
                row.push(e.to_string().replace('\n', " "));
            }
        }
        w.write_record(&row)?;
    }
    crate::output::csv_text(w)
}

/// A text label on a plot, mm.
fn label(x: f64, y: f64, size: f64, txt: String) -> svg::node::element::Text {
    crate::plot::text(x, y, size, txt)
}

/// The bounds a sweep's plots draw: the base design's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// `[linkage] max_error`, degrees.
    pub max_error_deg: f64,
    /// `[linkage] min_transmission`, degrees (`None`: not known, as in an old shard record).
    pub min_transmission_deg: Option<f64>,
}

/// sweep.svg: for a grid, each output against the key (one key) or a heat map of the
/// worst joint error (two keys); for a sample, the worst joint error against each key.
/// Points that fail are marked in the fails colour (docs/outputs.md, "Colours").
pub fn svg(study: &Study, points: &[Point], bounds: Bounds) -> String {
    match study.plan {
        Plan::Grid => grid_svg(&study.vary(), points, bounds),
        Plan::Sample { .. } => sample_svg(&study.vary(), points, bounds.max_error_deg),
    }
}

fn document(w: f64, h: f64) -> svg::Document {
    use svg::node::element::Rectangle;
    svg::Document::new()
        .set("width", format!("{w}mm"))
        .set("height", format!("{h}mm"))
        .set("viewBox", (0, 0, w, h))
        .add(Rectangle::new().set("width", "100%").set("height", "100%").set("fill", "white"))
}

/// The worst of a point's joint errors, degrees.
fn worst(p: &Point) -> Option<f64> {
    p.result.as_ref().ok().map(|r| r.worst_error_deg.iter().cloned().fold(0.0, f64::max))
}

/// The sample's plot: one panel per key, the worst joint error of each point against it.
fn sample_svg(vary: &[Vary], points: &[Point], max_error_deg: f64) -> String {
    use crate::palette::{FAILS, LIMIT, LINKAGE};
    use svg::node::element::{Circle, Line, Rectangle};
    let r = crate::plot::r;
    let (pw, ph, m, gap) = (80.0, 55.0, 18.0, 14.0);
    let cols = vary.len().min(3);
    let rows = vary.len().div_ceil(3);
    let (w, h) = (m + cols as f64 * (pw + gap) + 10.0, 22.0 + rows as f64 * (ph + gap + 8.0) + 12.0);
    let worst: Vec<Option<f64>> = points.iter().map(worst).collect();
    let ymax = worst.iter().flatten().cloned().fold(max_error_deg, f64::max) * 1.1;
    let yt = crate::plot::ticks(0.0, ymax, 5);
    let mut doc = document(w, h).add(label(
        m,
        10.0,
        3.5,
        format!("worst joint error (°) of {} sampled designs (Latin hypercube)", points.len()),
    ));
    for (k, v) in vary.iter().enumerate() {
        let (x0, y0) = (m + (k % 3) as f64 * (pw + gap), 20.0 + (k / 3) as f64 * (ph + gap + 8.0));
        let (lo, hi) = (v.from.min(v.to), v.from.max(v.to));
        let sx = |x: f64| r(x0 + (x - lo) / (hi - lo).max(1e-300) * pw);
        let sy = |y: f64| r(y0 + ph - y / ymax * ph);
        doc = doc.add(
            Rectangle::new()
                .set("x", x0)
                .set("y", y0)
                .set("width", pw)
                .set("height", ph)
                .set("fill", "none")
                .set("stroke", "#000")
                .set("stroke-width", 0.3),
        );
        for t in &yt {
            doc = doc.add(label(x0 - 8.0, sy(*t) + 0.8, 2.2, format!("{t}")));
        }
        for t in crate::plot::ticks(lo, hi, 4) {
            doc = doc.add(label(sx(t) - 2.0, y0 + ph + 4.0, 2.2, format!("{t}")));
        }
        doc = doc
            .add(label(x0, y0 + ph + 8.5, 2.6, crate::design::key_label(&v.key)).set("class", "axis-title"))
            .add(
                Line::new()
                    .set("x1", x0)
                    .set("y1", sy(max_error_deg))
                    .set("x2", x0 + pw)
                    .set("y2", sy(max_error_deg))
                    .set("stroke", LIMIT)
                    .set("stroke-width", 0.3)
                    .set("stroke-dasharray", "1.5 1"),
            );
        for (p, e) in points.iter().zip(&worst) {
            let (fill, y) = match (e, &p.result) {
                (Some(e), Ok(res)) => (if res.passed { LINKAGE } else { FAILS }, *e),
                _ => ("#888", 0.0),
            };
            doc = doc.add(
                Circle::new().set("cx", sx(p.values[k])).set("cy", sy(y)).set("r", 0.7).set("fill", fill),
            );
        }
    }
    doc = doc.add(label(
        m,
        h - 5.0,
        2.6,
        format!(
            "dark blue: passes; magenta: fails a check; grey (on the axis): unusable; dashed: max_error {max_error_deg:.2}°"
        ),
    ));
    super::svg::finish(doc)
}

fn grid_svg(vary: &[Vary], points: &[Point], bounds: Bounds) -> String {
    if vary.len() == 1 { line_svg(&vary[0], points, bounds) } else { heat_svg(vary, points, bounds) }
}

/// One key: each output against it, one panel (one y unit) each.
fn line_svg(v: &Vary, points: &[Point], bounds: Bounds) -> String {
    let xs: Vec<f64> = points.iter().map(|p| p.values[0]).collect();
    let get = |f: &dyn Fn(&PointResult) -> f64| -> Vec<f64> {
        points.iter().map(|p| p.result.as_ref().map_or(f64::NAN, f)).collect()
    };
    let marks: Vec<f64> =
        points.iter().filter(|p| !matches!(&p.result, Ok(r) if r.passed)).map(|p| p.values[0]).collect();
    let panel = |title: &str, series: Vec<(String, Vec<f64>)>, bounds| crate::plot::Panel {
        title: title.into(),
        series,
        bounds,
        marks: marks.clone(),
        ..Default::default()
    };
    // A bound the sweep varies is no fixed line.
    let error_bound = (v.key != "linkage.max_error")
        .then(|| (vec![bounds.max_error_deg], format!("max_error {:.1}°", bounds.max_error_deg)));
    let mu_bound = bounds
        .min_transmission_deg
        .filter(|_| v.key != "linkage.min_transmission")
        .map(|mu| (vec![mu], format!("min_transmission {mu:.0}°")));
    let mut panels = vec![
        panel(
            "worst joint error against the gear model (°)",
            Joint::DRIVEN
                .iter()
                .enumerate()
                .map(|(i, j)| (j.name().to_string(), get(&|r| r.worst_error_deg[i])))
                .collect(),
            error_bound,
        ),
        panel(
            "least transmission angle μ (°)",
            crate::kinematics::FOURBARS
                .iter()
                .enumerate()
                .map(|(i, s)| (format!("{} four-bar", s.label), get(&|r| r.mu_min_deg[i])))
                .collect(),
            mu_bound,
        ),
        panel(
            "take-off direction from +x, linkage (°)",
            vec![
                ("toe-flat estimate".into(), get(&|r| r.angle_deg.unwrap_or(f64::NAN))),
                ("simulated".into(), get(&|r| r.jump_angle_deg.unwrap_or(f64::NAN))),
            ],
            None,
        ),
        panel(
            "take-off speed (m/s)",
            vec![
                ("toe-flat estimate V⁺".into(), get(&|r| r.v_plus_mps.unwrap_or(f64::NAN))),
                ("simulated".into(), get(&|r| r.jump_v_mps.unwrap_or(f64::NAN))),
            ],
            None,
        ),
        panel(
            "simulated body pitch rate ω at lift-off (rad/s)",
            vec![("ω".into(), get(&|r| r.jump_omega_radps.unwrap_or(f64::NAN)))],
            None,
        ),
    ];
    // A landing key: the landing's figures too.
    if v.key.starts_with("landing.") {
        panels.push(panel(
            "simulated landing: peak ground force (N)",
            vec![("peak between impacts".into(), get(&|r| r.landing_peak_force_n.unwrap_or(f64::NAN)))],
            None,
        ));
        panels.push(panel(
            "simulated landing: deepest hip angle (°)",
            vec![("hip".into(), get(&|r| r.landing_min_hip_deg.unwrap_or(f64::NAN)))],
            None,
        ));
    }
    let w = 190.0;
    let (lo, hi) = (v.from.min(v.to), v.from.max(v.to));
    let pad = 0.02 * (hi - lo).max(1e-9);
    let x_label = crate::design::key_label(&v.key);
    let top = 26.0;
    let (g, h) = crate::plot::panels(&xs, (lo - pad, hi + pad), &x_label, &panels, w, top, 50.0);
    let h = top + h + 8.0;
    let doc = document(w, h)
        .add(label(10.0, 10.0, 3.4, format!("sweep of {x_label}: {} points", points.len())))
        .add(g)
        .add(label(
            22.0,
            h - 6.0,
            2.6,
            "magenta dots on an axis: points that fail a check (the reason is in sweep.csv)".into(),
        ));
    super::svg::finish(doc)
}

/// Two keys: the worst joint error as a heat map with its colour bar; failing cells
/// hatched in the fails colour, their numbers kept readable on a white ground.
fn heat_svg(vary: &[Vary], points: &[Point], bounds: Bounds) -> String {
    use crate::palette::{FAILS, LIMIT, time_ramp};
    use svg::node::element::{Line, Pattern, Rectangle};
    let t = label;
    let r = crate::plot::r;
    let (nx, ny) = (vary[0].steps, vary[1].steps);
    let cell = (120.0 / nx.max(ny) as f64).clamp(1.0, 14.0);
    let (gx0, gy0) = (32.0, 24.0);
    let (gw, gh) = (nx as f64 * cell, ny as f64 * cell);
    let (xl, yl) = (crate::design::key_label(&vary[0].key), crate::design::key_label(&vary[1].key));
    let w = (gx0 + gw + 70.0).max(150.0).max(gx0 + 2.0 * xl.chars().count() as f64);
    let h = gy0 + gh + 32.0 + 8.0;
    let hatch = Pattern::new()
        .set("id", "fails-hatch")
        .set("patternUnits", "userSpaceOnUse")
        .set("width", 1.6)
        .set("height", 1.6)
        .set("patternTransform", "rotate(45)")
        .add(
            Line::new()
                .set("x1", 0)
                .set("y1", 0)
                .set("x2", 0)
                .set("y2", 1.6)
                .set("stroke", FAILS)
                .set("stroke-width", 0.45),
        );
    let mut doc = document(w, h).add(svg::node::element::Definitions::new().add(hatch)).add(t(
        10.0,
        10.0,
        3.4,
        format!("worst joint error (°) over {} × {} designs", nx, ny),
    ));
    // Colour from the least to the largest worst error in the grid; a flat grid gets a
    // span of ±0.05° so its colour bar has readable ticks.
    let hi = points.iter().filter_map(worst).fold(f64::NEG_INFINITY, f64::max);
    let lo = points.iter().filter_map(worst).fold(f64::INFINITY, f64::min);
    let (lo, hi) = if !lo.is_finite() {
        (0.0, 1.0)
    } else if hi - lo < 0.01 {
        let c = 0.5 * (hi + lo);
        (c - 0.05, c + 0.05)
    } else {
        (lo, hi)
    };
    let colour = |e: f64| time_ramp((e - lo) / (hi - lo));
    let mut cells = svg::node::element::Group::new().set("id", "cells");
    let mut numbers = svg::node::element::Group::new().set("id", "numbers");
    for (k, p) in points.iter().enumerate() {
        let (ix, iy) = (k / ny, k % ny);
        let (x, y) = (gx0 + ix as f64 * cell, gy0 + (ny - 1 - iy) as f64 * cell);
        let fill = worst(p).map_or("#888".to_string(), colour);
        cells = cells.add(
            Rectangle::new()
                .set("x", r(x))
                .set("y", r(y))
                .set("width", r(cell))
                .set("height", r(cell))
                .set("fill", fill),
        );
        if !matches!(&p.result, Ok(r) if r.passed) {
            cells = cells.add(
                Rectangle::new()
                    .set("class", "fails")
                    .set("x", r(x))
                    .set("y", r(y))
                    .set("width", r(cell))
                    .set("height", r(cell))
                    .set("fill", "url(#fails-hatch)")
                    .set("stroke", FAILS)
                    .set("stroke-width", 0.4),
            );
        }
        if cell >= 8.0
            && let Some(e) = worst(p)
        {
            let size = (cell / 5.0).min(2.4);
            let s = format!("{e:.2}");
            let tw = 0.6 * size * s.chars().count() as f64;
            let (tx, ty) = (x + cell / 2.0 - tw / 2.0, y + cell / 2.0 + 0.35 * size);
            numbers = numbers
                .add(
                    Rectangle::new()
                        .set("x", r(tx - 0.4))
                        .set("y", r(ty - 0.85 * size))
                        .set("width", r(tw + 0.8))
                        .set("height", r(1.15 * size))
                        .set("fill", "white")
                        .set("fill-opacity", 0.85),
                )
                .add(t(tx, ty, size, s));
        }
    }
    doc = doc.add(cells).add(numbers).add(
        Rectangle::new()
            .set("x", gx0)
            .set("y", gy0)
            .set("width", r(gw))
            .set("height", r(gh))
            .set("fill", "none")
            .set("stroke", "#000")
            .set("stroke-width", 0.3),
    );
    // Tick labels: every column's and row's value when there is room, else about five.
    let values = |v: &Vary| -> Vec<f64> {
        (0..v.steps)
            .map(|i| {
                if v.steps > 1 { v.from + (v.to - v.from) * i as f64 / (v.steps - 1) as f64 } else { v.from }
            })
            .collect()
    };
    let every = |n: usize| if cell >= 6.0 { 1 } else { n.div_ceil(5).max(1) };
    let fmt = |x: f64| {
        let s = format!("{x:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    for (i, x) in values(&vary[0]).into_iter().enumerate().step_by(every(nx)) {
        let cx = gx0 + (i as f64 + 0.5) * cell;
        let s = fmt(x);
        doc = doc
            .add(
                Line::new()
                    .set("x1", r(cx))
                    .set("y1", r(gy0 + gh))
                    .set("x2", r(cx))
                    .set("y2", r(gy0 + gh + 1.2))
                    .set("stroke", "#000")
                    .set("stroke-width", 0.2),
            )
            .add(t(cx - 0.7 * s.chars().count() as f64, gy0 + gh + 4.5, 2.4, s));
    }
    for (i, y) in values(&vary[1]).into_iter().enumerate().step_by(every(ny)) {
        let cy = gy0 + gh - (i as f64 + 0.5) * cell;
        let s = fmt(y);
        doc = doc
            .add(
                Line::new()
                    .set("x1", gx0 - 1.2)
                    .set("y1", r(cy))
                    .set("x2", gx0)
                    .set("y2", r(cy))
                    .set("stroke", "#000")
                    .set("stroke-width", 0.2),
            )
            .add(t(gx0 - 2.0 - 1.45 * s.chars().count() as f64, cy + 0.9, 2.4, s));
    }
    doc = doc
        .add(
            t(gx0 + gw / 2.0 - 0.75 * xl.chars().count() as f64, gy0 + gh + 10.0, 2.7, xl)
                .set("class", "axis-title"),
        )
        .add(t(gx0 - 22.0, gy0 - 4.0, 2.7, format!("↑ {yl}")).set("class", "axis-title"));
    // The colour bar: lo at the bottom, hi at the top, with round ticks.
    let (bx, by, bw, bh) = (gx0 + gw + 8.0, gy0 + 4.0, 5.0, gh.max(40.0) - 4.0);
    doc = doc.add(t(bx, gy0, 2.6, "worst joint error (°)".into()).set("class", "axis-title"));
    let n = 40;
    for i in 0..n {
        let e = lo + (hi - lo) * (i as f64 + 0.5) / n as f64;
        doc = doc.add(
            Rectangle::new()
                .set("x", bx)
                .set("y", r(by + bh * (1.0 - (i + 1) as f64 / n as f64)))
                .set("width", bw)
                .set("height", r(bh / n as f64 + 0.05))
                .set("fill", colour(e)),
        );
    }
    doc = doc.add(
        Rectangle::new()
            .set("x", bx)
            .set("y", by)
            .set("width", bw)
            .set("height", r(bh))
            .set("fill", "none")
            .set("stroke", "#000")
            .set("stroke-width", 0.2),
    );
    let ticks = crate::plot::ticks(lo, hi, 5);
    let step = if ticks.len() > 1 { ticks[1] - ticks[0] } else { (hi - lo).max(1e-9) };
    let digits = (-step.log10().floor()).max(0.0) as usize;
    for v in ticks {
        let y = r(by + bh * (1.0 - (v - lo) / (hi - lo)));
        doc = doc
            .add(
                Line::new()
                    .set("x1", bx + bw)
                    .set("y1", y)
                    .set("x2", bx + bw + 1.2)
                    .set("y2", y)
                    .set("stroke", "#000")
                    .set("stroke-width", 0.2),
            )
            .add(t(bx + bw + 2.0, y + 0.9, 2.4, format!("{v:.digits$}")));
    }
    let max_error_deg = bounds.max_error_deg;
    if (lo..=hi).contains(&max_error_deg) {
        let y = r(by + bh * (1.0 - (max_error_deg - lo) / (hi - lo)));
        doc = doc.add(
            Line::new()
                .set("x1", bx - 1.0)
                .set("y1", y)
                .set("x2", bx + bw + 1.0)
                .set("y2", y)
                .set("stroke", LIMIT)
                .set("stroke-width", 0.5)
                .set("stroke-dasharray", "1 0.5"),
        );
    }
    let ky = gy0 + gh + 17.0;
    doc = doc
        .add(t(gx0, ky, 2.5, format!("max_error {max_error_deg:.2}° (dashed on the bar when in range)")))
        .add(
            Rectangle::new()
                .set("x", gx0)
                .set("y", ky + 2.0)
                .set("width", 4.0)
                .set("height", 3.0)
                .set("fill", "url(#fails-hatch)")
                .set("stroke", FAILS)
                .set("stroke-width", 0.4),
        )
        .add(t(gx0 + 5.5, ky + 4.6, 2.5, "hatched: fails a check (the reason is in sweep.csv)".into()))
        .add(
            Rectangle::new()
                .set("x", gx0)
                .set("y", ky + 7.0)
                .set("width", 4.0)
                .set("height", 3.0)
                .set("fill", "#888"),
        )
        .add(t(gx0 + 5.5, ky + 9.6, 2.5, "grey: unusable design".into()));
    super::svg::finish(doc)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_columns_made_from_the_tables_are_today_s() {
        // sweep.csv's header as it was written out by hand.
        let today = [
            "knee_worst_error_deg",
            "ankle_worst_error_deg",
            "tmt_worst_error_deg",
            "knee_mu_min_deg",
            "ankle_mu_min_deg",
            "tmt_mu_min_deg",
            "interferences",
            "v_plus_mps",
            "takeoff_angle_deg",
            "jump_v_mps",
            "jump_angle_deg",
            "jump_omega_radps",
            "landing_peak_force_n",
            "landing_min_hip_deg",
            "passed",
            "reason",
        ];
        assert_eq!(csv_columns(), today);
    }
}
