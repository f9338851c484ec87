//! The one plotting engine of the drawings: stacked panels of line series against a
//! common x, each panel with its own y axis, ticks, grid, bound lines, a legend and
//! optional marks. Used by `error.svg`, `sweep.svg` and `jump.svg`.
//!
//! Layout rules: the legend sits to the right of its panel, one entry per row, and the
//! bound's label is a legend entry of its own below the series (never drawn over them);
//! tick labels sit outside the frame. Sizes are millimetres.
//!
//! Entry points: [`Panel`], [`panels`], [`text`].

use svg::node::element::path::Data;
use svg::node::element::{Circle, Group, Line, Path, Rectangle, Text};

const FONT: &str = "DejaVu Sans, Arial, sans-serif";

/// The series colours, in order.
pub const COLORS: [&str; 4] = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd"];

/// Rounds a coordinate for the file (0.1 µm is below anything that matters).
pub fn r(x: f64) -> f64 {
    let v = (x * 1e4).round() / 1e4;
    if v == 0.0 { 0.0 } else { v }
}

/// A text label, mm.
pub fn text(x: f64, y: f64, size: f64, s: impl Into<String>) -> Text {
    Text::new(s.into()).set("x", r(x)).set("y", r(y)).set("font-size", size).set("font-family", FONT)
}

/// A line segment, mm.
pub fn line(a: (f64, f64), b: (f64, f64), color: &str, width: f64) -> Line {
    Line::new()
        .set("x1", r(a.0))
        .set("y1", r(a.1))
        .set("x2", r(b.0))
        .set("y2", r(b.1))
        .set("stroke", color)
        .set("stroke-width", width)
}

/// One panel.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Title above the frame.
    pub title: String,
    /// Named series, one value per x (NaN: a gap).
    pub series: Vec<(String, Vec<f64>)>,
    /// Horizontal bound lines and the label of their legend entry.
    pub bounds: Option<(Vec<f64>, String)>,
    /// Fixed y range; `None`: from the data (and the bounds).
    pub y_range: Option<(f64, f64)>,
    /// x positions to mark with a red dot on the axis (e.g. failing points).
    pub marks: Vec<f64>,
}

/// Tick values for a range: steps of 1, 2 or 5 × 10ⁿ, about `n` of them.
pub fn ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if !(hi > lo) || !lo.is_finite() || !hi.is_finite() {
        return vec![lo];
    }
    let raw = (hi - lo) / n.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * mag).find(|s| *s >= raw).unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last.min(first + 50)).map(|k| k as f64 * step).collect()
}

/// A tick's label, with as many decimals as its step needs.
fn label(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 { 0 } else { (-step.log10().floor()) as usize };
    format!("{v:.decimals$}")
}

/// A framed plot area: x from `px0` to `px1` and y from `y0` (top) to `y1` (bottom), mm,
/// showing `x_range` × `y_range`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Left edge, mm.
    pub px0: f64,
    /// Right edge, mm.
    pub px1: f64,
    /// Top edge, mm.
    pub y0: f64,
    /// Bottom edge, mm.
    pub y1: f64,
    /// The x values at the left and right edges.
    pub x_range: (f64, f64),
    /// The y values at the bottom and top edges.
    pub y_range: (f64, f64),
}

impl Frame {
    /// The drawing x of a value.
    pub fn px(&self, x: f64) -> f64 {
        let (a, b) = self.x_range;
        self.px0 + (x - a) / (b - a) * (self.px1 - self.px0)
    }

    /// The drawing y of a value.
    pub fn py(&self, v: f64) -> f64 {
        let (lo, hi) = self.y_range;
        self.y1 - (v - lo) / (hi - lo) * (self.y1 - self.y0)
    }

    /// Adds to `g` the frame, the title above it, round y ticks with grid lines and
    /// labels, round x ticks with labels, and the x label under them.
    pub fn axes(&self, mut g: Group, title: &str, x_label: &str) -> Group {
        let (px0, px1, y0, y1) = (self.px0, self.px1, self.y0, self.y1);
        g = g.add(
            Rectangle::new()
                .set("x", r(px0))
                .set("y", r(y0))
                .set("width", r(px1 - px0))
                .set("height", r(y1 - y0))
                .set("fill", "none")
                .set("stroke", "#000")
                .set("stroke-width", 0.3),
        );
        g = g.add(text(px0, y0 - 3.0, 3.2, title));
        let yt = ticks(self.y_range.0, self.y_range.1, 5);
        let ystep = if yt.len() > 1 { yt[1] - yt[0] } else { 1.0 };
        for v in &yt {
            let y = self.py(*v);
            let s = label(*v, ystep);
            g = g
                .add(line((px0 - 1.2, y), (px0, y), "#000", 0.2))
                .add(line((px0, y), (px1, y), "#e4e4e4", 0.15))
                .add(text(px0 - 2.0 - 1.45 * s.chars().count() as f64, y + 0.9, 2.4, s));
        }
        let xt = ticks(self.x_range.0, self.x_range.1, 6);
        let xstep = if xt.len() > 1 { xt[1] - xt[0] } else { 1.0 };
        for v in &xt {
            let x = self.px(*v);
            let s = label(*v, xstep);
            g = g.add(line((x, y1), (x, y1 + 1.2), "#000", 0.2)).add(text(
                x - 0.7 * s.chars().count() as f64,
                y1 + 4.5,
                2.4,
                s,
            ));
        }
        g.add(text((px0 + px1) / 2.0 - 0.75 * x_label.chars().count() as f64, y1 + 9.0, 2.7, x_label))
    }
}

/// Draws `panels` stacked, each `panel_h` high, against `xs` over `x_range`, in a
/// `width` × returned-height area starting at `top`. Returns the group and its height.
pub fn panels(
    xs: &[f64],
    x_range: (f64, f64),
    x_label: &str,
    panels: &[Panel],
    width: f64,
    top: f64,
    panel_h: f64,
) -> (Group, f64) {
    let (gap, left, legend_w) = (20.0, 22.0, 44.0);
    let (x0v, mut x1v) = x_range;
    if !(x1v > x0v) {
        x1v = x0v + 1.0;
    }
    let mut g = Group::new();
    for (pi, panel) in panels.iter().enumerate() {
        let y0 = top + pi as f64 * (panel_h + gap);
        let y1 = y0 + panel_h;
        let (px0, px1) = (left, width - legend_w);
        let (lo, hi) = panel.y_range.unwrap_or_else(|| {
            let mut vals: Vec<f64> =
                panel.series.iter().flat_map(|(_, v)| v.iter().copied()).filter(|x| x.is_finite()).collect();
            if let Some((b, _)) = &panel.bounds {
                vals.extend(b.iter().copied());
            }
            let (mut lo, mut hi) =
                vals.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &x| (a.0.min(x), a.1.max(x)));
            if !lo.is_finite() {
                (lo, hi) = (0.0, 1.0);
            }
            // At least a span of 1 % of the value (and 0.1): flat lines stay flat.
            let min_span = (0.01 * lo.abs().max(hi.abs())).max(0.1);
            if hi - lo < min_span {
                let c = 0.5 * (hi + lo);
                (lo, hi) = (c - min_span / 2.0, c + min_span / 2.0);
            }
            let pad = 0.05 * (hi - lo);
            (lo - pad, hi + pad)
        });
        let frame = Frame { px0, px1, y0, y1, x_range: (x0v, x1v), y_range: (lo, hi) };
        let (px, py) = (|x: f64| frame.px(x), |v: f64| frame.py(v));
        let pg = Group::new().set("id", format!("panel-{pi}"));
        let mut pg = frame.axes(pg, &panel.title, x_label);
        let clip = format!("clip-panel-{pi}");
        pg = pg.add(
            svg::node::element::ClipPath::new().set("id", clip.clone()).add(
                Rectangle::new()
                    .set("x", r(px0))
                    .set("y", r(y0))
                    .set("width", r(px1 - px0))
                    .set("height", r(panel_h)),
            ),
        );
        let mut inner = Group::new().set("clip-path", format!("url(#{clip})"));
        if let Some((bs, _)) = &panel.bounds {
            for b in bs {
                inner =
                    inner.add(line((px0, py(*b)), (px1, py(*b)), "#c00", 0.3).set("stroke-dasharray", "2 1"));
            }
        }
        for (si, (_, vals)) in panel.series.iter().enumerate() {
            let mut data = Data::new();
            let mut started = false;
            for (x, v) in xs.iter().zip(vals) {
                if v.is_finite() {
                    let pt = (r(px(*x)), r(py(*v)));
                    data = if started { data.line_to(pt) } else { data.move_to(pt) };
                    started = true;
                } else {
                    started = false;
                }
            }
            if started || !vals.is_empty() {
                inner = inner.add(
                    Path::new()
                        .set("d", data)
                        .set("fill", "none")
                        .set("stroke", COLORS[si % COLORS.len()])
                        .set("stroke-width", 0.5),
                );
            }
        }
        pg = pg.add(inner);
        // Legend: one row per series, then the bound.
        let lx = px1 + 3.0;
        let mut row = 0.0;
        for (si, (name, _)) in panel.series.iter().enumerate() {
            let ly = y0 + 3.0 + 4.2 * row;
            pg = pg.add(line((lx, ly), (lx + 6.0, ly), COLORS[si % COLORS.len()], 0.8)).add(text(
                lx + 7.5,
                ly + 1.0,
                2.5,
                name.clone(),
            ));
            row += 1.0;
        }
        if let Some((_, name)) = &panel.bounds {
            let ly = y0 + 3.0 + 4.2 * row;
            pg = pg
                .add(line((lx, ly), (lx + 6.0, ly), "#c00", 0.3).set("stroke-dasharray", "2 1"))
                .add(text(lx + 7.5, ly + 1.0, 2.5, name.clone()).set("fill", "#c00"));
        }
        for x in &panel.marks {
            pg = pg.add(
                Circle::new().set("cx", r(px(*x))).set("cy", r(y1 - 1.5)).set("r", 0.8).set("fill", "#c00"),
            );
        }
        g = g.add(pg);
    }
    let h = panels.len() as f64 * (panel_h + gap);
    (g, h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_inside() {
        assert_eq!(ticks(0.0, 10.0, 5), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        let t = ticks(54.0, 164.0, 6);
        assert_eq!(t, vec![60.0, 80.0, 100.0, 120.0, 140.0, 160.0]);
        let t = ticks(-1.87, 1.87, 4);
        assert!(t.iter().all(|v| (-1.87..=1.87).contains(v)) && t.len() >= 3, "{t:?}");
    }
}
