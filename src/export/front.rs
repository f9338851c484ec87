//! `front.csv` and `front.svg` of `synth front`: the trade-off between the worst joint
//! error and the take-off direction error ([`crate::objective::front`]).
//!
//! A point is on a front when it fails no check the `joints` leg passes and no other
//! such point dominates it: as good on both figures and better on one, by more than
//! [`TIE_DEG`].
//!
//! Entry points: [`csv()`], [`svg()`], [`on_fronts`].

use crate::objective::{Front, dominated};
use crate::palette::LIMIT;
use crate::plot::{Frame, PathText, line, r, text};
use svg::Document;
use svg::node::element::{Circle, Group, Path, Rectangle};

/// Figures closer than this tie, °.
pub const TIE_DEG: f64 = 1e-3;

/// Per point: (on the toe-flat front, on the simulated front).
pub fn on_fronts(front: &Front) -> Vec<(bool, bool)> {
    // Only points that fail no check the joints leg passes.
    let base: &[String] = front.points.first().map_or(&[], |p| &p.failed_checks);
    let eligible: Vec<usize> = (0..front.points.len())
        .filter(|&i| front.points[i].failed_checks.iter().all(|c| base.contains(c)))
        .collect();
    let mark = |all: Vec<(f64, f64)>| -> Vec<bool> {
        let pts: Vec<(f64, f64)> = eligible.iter().map(|&i| all[i]).collect();
        let mut on = vec![false; all.len()];
        for (k, &i) in eligible.iter().enumerate() {
            on[i] = pts[k].1.is_finite() && !dominated(&pts, k, TIE_DEG);
        }
        on
    };
    let (a, b) = (mark(front.toe_flat()), mark(front.simulated()));
    a.into_iter().zip(b).collect()
}

/// front.csv: one row per point.
pub fn csv(front: &Front) -> String {
    let mut s = String::from(
        "source,bound_deg,worst_joint_error_deg,knee_error_deg,ankle_error_deg,tmt_error_deg,cg_deviation_mm,\
         pitch_deviation_deg,toe_flat_speed_error_pct,toe_flat_direction_error_deg,simulated_speed_error_pct,\
         simulated_angle_error_deg,failed_checks,on_toe_flat_front,on_simulated_front\n",
    );
    let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:.6}"));
    for (p, (a, b)) in front.points.iter().zip(on_fronts(front)) {
        let f = &p.figures;
        let j = f.joints_rad.map(f64::to_degrees);
        s.push_str(&format!(
            "{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{},{},{},{},{},{},{}\n",
            p.source,
            p.bound_rad.to_degrees(),
            f.worst_joint_rad().to_degrees(),
            j[0],
            j[1],
            j[2],
            f.cg_deviation_m * 1e3,
            f.pitch_deviation_rad.to_degrees(),
            opt(f.toe_flat.map(|t| t.0)),
            opt(f.toe_flat.map(|t| t.1)),
            opt(f.simulated.map(|t| t.0)),
            opt(f.simulated.map(|t| t.1)),
            p.failed_checks.join("; "),
            a,
            b
        ));
    }
    s
}

/// A panel's title, its points (joint error, direction error) and which are on its front.
type PanelData<'a> = (&'a str, Vec<(f64, f64)>, Vec<bool>);

const MARK_COLORS: [(&str, &str); 4] =
    [("joints", "#1f77b4"), ("body", "#2ca02c"), ("takeoff", "#ff7f0e"), ("jump", "#9467bd")];

/// front.svg: two panels, |toe-flat direction error| and |simulated angle error|
/// against the worst joint error; every point grey, the front joined in black, where
/// each objective lands marked and named, the joint bound dashed; `note`, when given, in
/// a line under the title (that a quick search found the legs, say).
pub fn svg(front: &Front, name: &str, max_error_deg: f64, note: Option<&str>) -> String {
    let (w, ph, top) = (170.0, 70.0, 16.0);
    let on = on_fronts(front);
    let xs: Vec<f64> = front.toe_flat().iter().map(|p| p.0).collect();
    let (mut x0, mut x1) =
        xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &x| (a.0.min(x), a.1.max(x)));
    x1 = x1.max(max_error_deg);
    if !(x1 > x0) {
        (x0, x1) = (x0 - 0.5, x0 + 0.5);
    }
    let pad = 0.05 * (x1 - x0);
    let (x0, x1) = (x0 - pad, x1 + pad);
    let panels: [PanelData; 2] = [
        ("|toe-flat take-off direction error| (°)", front.toe_flat(), on.iter().map(|o| o.0).collect()),
        (
            "|simulated take-off angle error| (°), every part's mass",
            front.simulated(),
            on.iter().map(|o| o.1).collect(),
        ),
    ];
    let mut doc = Document::new()
        .set("xmlns", "http://www.w3.org/2000/svg")
        .set("width", format!("{w}mm"))
        .set("height", format!("{}mm", top + 2.0 * (ph + 26.0) + 6.0))
        .set("viewBox", (0, 0, w, r(top + 2.0 * (ph + 26.0) + 6.0)))
        .add(Rectangle::new().set("width", "100%").set("height", "100%").set("fill", "#fff"))
        .add(text(
            6.0,
            8.0,
            4.0,
            format!("{name}: worst joint error against take-off direction error (the front joined)"),
        ));
    // A line under the title, for what the reader must know of how the legs were found.
    if let Some(note) = note {
        doc = doc.add(text(6.0, 13.0, 3.0, note));
    }
    let (left, right) = (24.0, w - 8.0);
    for (pi, (title, pts, front_on)) in panels.iter().enumerate() {
        let y0 = top + 6.0 + pi as f64 * (ph + 26.0);
        let y1 = y0 + ph;
        let ys: Vec<f64> = pts.iter().map(|p| p.1).filter(|v| v.is_finite()).collect();
        let hi = ys.iter().copied().fold(0.0_f64, f64::max).max(0.1) * 1.08;
        // The legend's band at the top of the frame, two columns: the data keep clear of it.
        let n_entries =
            3 + MARK_COLORS.iter().filter(|(src, _)| front.points.iter().any(|p| p.source == *src)).count();
        let legend_h = 2.0 + 4.2 * n_entries.div_ceil(2) as f64;
        let hi = hi / (1.0 - (legend_h + 2.0) / ph);
        // A little room under 0, so that points at 0 stand clear of the frame.
        let frame = Frame { px0: left, px1: right, y0, y1, x_range: (x0, x1), y_range: (-0.04 * hi, hi) };
        let (px, py) = (|x: f64| frame.px(x), |v: f64| frame.py(v));
        let g = Group::new().set("id", format!("front-panel-{pi}"));
        let mut g = frame.axes(g, title, "worst joint error against the gear model (°)");
        // The joint bound.
        g = g.add(
            line((px(max_error_deg), y0), (px(max_error_deg), y1), LIMIT, 0.35)
                .set("stroke-dasharray", "2 1")
                .set("class", "series")
                .set("data-key", "max_error"),
        );
        // Every point, coincident ones (within 0.4 mm on the page) drawn once with their
        // count, then the front joined in order of joint error.
        let mut seen: Vec<((f64, f64), usize)> = Vec::new();
        for p in pts.iter().filter(|p| p.1.is_finite()) {
            let q = (px(p.0), py(p.1));
            match seen.iter_mut().find(|(s, _)| (s.0 - q.0).hypot(s.1 - q.1) < 0.4) {
                Some((_, n)) => *n += 1,
                None => seen.push((q, 1)),
            }
        }
        let mut sg = Group::new().set("class", "series").set("data-key", "ε-sweep point");
        for (q, n) in &seen {
            sg = sg.add(Circle::new().set("cx", r(q.0)).set("cy", r(q.1)).set("r", 0.7).set("fill", "#999"));
            if *n > 1 {
                sg = sg.add(text(q.0 + 1.2, q.1 - 1.2, 2.2, format!("×{n}")).set("class", "count"));
            }
        }
        g = g.add(sg);
        let mut fr: Vec<(f64, f64)> =
            pts.iter().zip(front_on).filter(|(_, o)| **o).map(|(p, _)| *p).collect();
        fr.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut d = PathText::new();
        for (k, p) in fr.iter().enumerate() {
            let q = (r(px(p.0)), r(py(p.1)));
            d = if k == 0 { d.move_to(q) } else { d.line_to(q) };
        }
        let mut fg = Group::new().set("class", "series").set("data-key", "front");
        if !fr.is_empty() {
            fg = fg.add(
                Path::new().set("d", d).set("fill", "none").set("stroke", "#000").set("stroke-width", 0.4),
            );
        }
        for p in &fr {
            fg = fg.add(
                Circle::new().set("cx", r(px(p.0))).set("cy", r(py(p.1))).set("r", 0.9).set("fill", "#000"),
            );
        }
        g = g.add(fg);
        // Where each objective lands; objectives on one spot as concentric rings.
        let mut rings: Vec<(f64, f64)> = Vec::new();
        for (src, color) in MARK_COLORS {
            if let Some(i) = front.points.iter().position(|p| p.source == src)
                && pts[i].1.is_finite()
            {
                let q = (px(pts[i].0), py(pts[i].1));
                let k = rings.iter().filter(|s| (s.0 - q.0).hypot(s.1 - q.1) < 1.0).count();
                rings.push(q);
                g = g.add(
                    Circle::new()
                        .set("class", "series")
                        .set("data-key", format!("objective {src}"))
                        .set("cx", r(q.0))
                        .set("cy", r(q.1))
                        .set("r", r(1.4 + 0.7 * k as f64))
                        .set("fill", "none")
                        .set("stroke", color)
                        .set("stroke-width", 0.5),
                );
            }
        }
        // Legend inside the frame, top left (the front falls from there to the right).
        let mut entries: Vec<(String, Group)> = Vec::new();
        entries.push((
            "ε-sweep point (×N: N on one spot)".into(),
            Group::new().add(Circle::new().set("cx", 3.0).set("cy", 0).set("r", 0.7).set("fill", "#999")),
        ));
        entries.push((
            "front".into(),
            Group::new()
                .add(line((0.0, 0.0), (6.0, 0.0), "#000", 0.4))
                .add(Circle::new().set("cx", 3.0).set("cy", 0).set("r", 0.9).set("fill", "#000")),
        ));
        for (src, color) in MARK_COLORS {
            if front.points.iter().any(|p| p.source == src) {
                entries.push((
                    format!("objective {src}"),
                    Group::new().add(
                        Circle::new()
                            .set("cx", 3.0)
                            .set("cy", 0)
                            .set("r", 1.4)
                            .set("fill", "none")
                            .set("stroke", color)
                            .set("stroke-width", 0.5),
                    ),
                ));
            }
        }
        entries.push((
            "max_error".into(),
            Group::new().add(line((0.0, 0.0), (6.0, 0.0), LIMIT, 0.35).set("stroke-dasharray", "2 1")),
        ));
        let rows = entries.len().div_ceil(2);
        let col_chars = |c: usize| {
            entries.iter().skip(c * rows).take(rows).map(|e| e.0.chars().count()).max().unwrap_or(0) as f64
        };
        let col_w = 11.0 + 1.45 * col_chars(0);
        let (bw, bh) = (col_w + 11.0 + 1.45 * col_chars(1), legend_h);
        let (bx, by) = (right - bw - 1.5, y0 + 1.5);
        let mut lg = crate::plot::legend_box((bx, by, bw, bh));
        for (k, (name, sym)) in entries.into_iter().enumerate() {
            let (col, row) = (k / rows, k % rows);
            let bx = bx + col as f64 * col_w;
            let ly = by + 3.0 + 4.2 * row as f64;
            let key = name.split(" (").next().unwrap_or(&name).to_string();
            lg = lg.add(
                Group::new()
                    .set("class", "legend-entry")
                    .set("data-key", key)
                    .add(sym.set("transform", format!("translate({} {})", r(bx + 1.5), r(ly))))
                    .add(text(bx + 9.5, ly + 1.0, 2.5, name)),
            );
        }
        g = g.add(lg);
        doc = doc.add(g);
    }
    super::svg::finish(doc)
}
