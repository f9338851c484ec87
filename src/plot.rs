//! The one plotting engine of the drawings: stacked panels of line series against a
//! common x, each panel with its own y axis, ticks, grid, bound lines, a legend and
//! optional marks. Used by `error.svg`, `sweep.svg` and `jump.svg`.
//!
//! Layout rules: the legend sits inside its frame, one entry per row, in the corner that
//! covers the fewest data points, and the bound's label is a legend entry of its own
//! below the series; tick labels sit outside the frame; every series has a colour, a
//! dash and (when sparse) a marker of its own; the colours are [`crate::palette`]'s.
//! Sizes are millimetres.
//!
//! Entry points: [`Panel`], [`panels`], [`marker`], [`legend_box`], [`text`], [`arrow`],
//! [`PathText`] (a path's data as the svg crate writes it, made without its commands).

use svg::node::element::{Circle, Group, Line, Path, Rectangle, Text};

const FONT: &str = "DejaVu Sans, Arial, sans-serif";

/// A path's data ("M x,y L x,y …"), written as it is made: the text the svg crate's
/// `Data` gives for the same moves and lines (each number as the f32 `Data` keeps,
/// written by [`crate::export::decimal::push_shortest_f32`]), without a command, a
/// vector and Strings for every point.
#[derive(Debug, Clone, Default)]
pub struct PathText(String);

impl PathText {
    /// No commands yet.
    pub fn new() -> PathText {
        PathText(String::new())
    }

    /// An absolute move to `p`.
    pub fn move_to(mut self, p: (f64, f64)) -> PathText {
        self.command('M', p);
        self
    }

    /// An absolute line to `p`.
    pub fn line_to(mut self, p: (f64, f64)) -> PathText {
        self.command('L', p);
        self
    }

    fn command(&mut self, letter: char, (x, y): (f64, f64)) {
        use crate::export::decimal::push_shortest_f32;
        if !self.0.is_empty() {
            self.0.push(' ');
        }
        self.0.push(letter);
        push_shortest_f32(&mut self.0, x as f32);
        self.0.push(',');
        push_shortest_f32(&mut self.0, y as f32);
    }
}

impl From<PathText> for svg::node::Value {
    fn from(p: PathText) -> svg::node::Value {
        p.0.into()
    }
}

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

/// An arrow from `a` to `b` (mm on the page) with a filled head `head` mm long.
pub fn arrow(a: (f64, f64), b: (f64, f64), colour: &str, width: f64, head: f64) -> Group {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len = dx.hypot(dy);
    let g = Group::new().set("class", "arrow");
    if !(len > 1e-9) {
        return g;
    }
    let (ux, uy) = (dx / len, dy / len);
    let h = head.min(0.6 * len);
    let base = (b.0 - ux * h, b.1 - uy * h);
    let (nx, ny) = (-uy * h * 0.4, ux * h * 0.4);
    g.add(line(a, base, colour, width)).add(
        Path::new()
            .set(
                "d",
                format!(
                    "M{} {}L{} {}L{} {}Z",
                    r(b.0),
                    r(b.1),
                    r(base.0 + nx),
                    r(base.1 + ny),
                    r(base.0 - nx),
                    r(base.1 - ny)
                ),
            )
            .set("fill", colour),
    )
}

/// A legend's group: its white, grey-edged box (x, y, width, height, mm) inside a frame,
/// over the data it keeps clear of; entries are added to it.
pub fn legend_box(b: (f64, f64, f64, f64)) -> Group {
    Group::new().set("class", "legend").add(
        Rectangle::new()
            .set("x", r(b.0))
            .set("y", r(b.1))
            .set("width", r(b.2))
            .set("height", r(b.3))
            .set("fill", "white")
            .set("fill-opacity", 0.9)
            .set("stroke", "#999")
            .set("stroke-width", 0.2),
    )
}

/// One panel.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Title above the frame: the y quantity and its unit, `name (unit)`.
    pub title: String,
    /// Named series, one value per x (NaN: a gap).
    pub series: Vec<(String, Vec<f64>)>,
    /// Horizontal bound lines and the label of their legend entry.
    pub bounds: Option<(Vec<f64>, String)>,
    /// Fixed y range; `None`: from the data (and the bounds).
    pub y_range: Option<(f64, f64)>,
    /// x positions to mark in the fails colour on the axis (failing points).
    pub marks: Vec<f64>,
    /// Shaded x intervals with their labels (the jump's phases).
    pub bands: Vec<(f64, f64, String)>,
    /// Labelled vertical lines (the postures on the hip axis).
    pub vlines: Vec<(f64, String)>,
    /// A colour of its own for series `i` (the gear model's grey), by index; `None` or
    /// absent: the series colour of its place.
    pub colours: Vec<Option<&'static str>>,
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
        g = g.add(text(px0, y0 - 3.0, 3.2, title).set("class", "axis-title"));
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
        g.add(
            text((px0 + px1) / 2.0 - 0.75 * x_label.chars().count() as f64, y1 + 9.0, 2.7, x_label)
                .set("class", "axis-title"),
        )
    }
}

/// The largest number of sampled points that get a marker each: up to it, every
/// sampled point is seen as a point; beyond it the series is a dense curve.
pub const MARKERS_UP_TO: usize = 60;

/// A legend entry's row height and the legend's padding, mm.
const ROW_MM: f64 = 4.2;

/// Draws `panels` stacked, each `panel_h` high, against `xs` over `x_range`, in a
/// `width` × returned-height area starting at `top`. Returns the group and its height.
///
/// Every series has its own colour and dash ([`crate::palette::SERIES`],
/// [`crate::palette::DASHES`]) and, with at most [`MARKERS_UP_TO`] points, a marker on
/// each. The legend sits inside the frame, in the corner that covers the fewest data
/// points. Text carries classes the drawing tests read: `axis-title` (with its unit),
/// `legend-entry` with `data-key`, matched by the drawn `series` of the same key.
pub fn panels(
    xs: &[f64],
    x_range: (f64, f64),
    x_label: &str,
    panels: &[Panel],
    width: f64,
    top: f64,
    panel_h: f64,
) -> (Group, f64) {
    use crate::palette::{DASHES, FAILS, LIMIT, SERIES};
    let (gap, left, right) = (20.0, 22.0, 6.0);
    let (x0v, mut x1v) = x_range;
    if !(x1v > x0v) {
        x1v = x0v + 1.0;
    }
    let mut g = Group::new();
    for (pi, panel) in panels.iter().enumerate() {
        let y0 = top + pi as f64 * (panel_h + gap);
        let y1 = y0 + panel_h;
        let (px0, px1) = (left, width - right);
        let auto = panel.y_range.is_none();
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
        let colour_of =
            |si: usize| panel.colours.get(si).copied().flatten().unwrap_or(SERIES[si % SERIES.len()]);
        // The legend's box, and the corner it takes: one with no data point under it;
        // when every corner covers data and the range is the data's, the range grows at
        // the top until the legend sits above the data.
        let mut entries: Vec<(String, &str, &str, usize)> = panel
            .series
            .iter()
            .enumerate()
            .map(|(si, (n, _))| (n.clone(), colour_of(si), DASHES[si % DASHES.len()], si))
            .collect();
        if let Some((_, name)) = &panel.bounds {
            entries.push((name.clone(), LIMIT, "2 1", usize::MAX));
        }
        let chars = entries.iter().map(|e| e.0.chars().count()).max().unwrap_or(0) as f64;
        let (bw, bh) = (12.0 + 1.45 * chars, 2.0 + ROW_MM * entries.len() as f64);
        // The corners (for a range of its own, grown at the top until one is free); then,
        // when none is, along the top and the bottom edges and at mid-height by the
        // sides, the place with the fewest points under it.
        let (top, bottom) = (y0 + 1.5, y1 - bh - 1.5);
        let (left, right) = (px0 + 1.5, px1 - bw - 1.5);
        let mut corners = vec![(right, top), (left, top), (right, bottom), (left, bottom)];
        for f in [0.5, 0.25, 0.75] {
            corners.push((left + f * (right - left), top));
            corners.push((left + f * (right - left), bottom));
        }
        corners.push((right, 0.5 * (top + bottom)));
        corners.push((left, 0.5 * (top + bottom)));
        let page_points = |y_range: (f64, f64)| -> Vec<(f64, f64)> {
            let f = Frame { px0, px1, y0, y1, x_range: (x0v, x1v), y_range };
            let mut pts = Vec::new();
            for (_, vals) in &panel.series {
                let mut last: Option<(f64, f64)> = None;
                for (x, v) in xs.iter().zip(vals) {
                    if v.is_finite() {
                        let q = (f.px(*x), f.py(*v));
                        // The line between samples too, every 1 mm.
                        if let Some(a) = last {
                            let n = ((q.0 - a.0).hypot(q.1 - a.1)).ceil().max(1.0) as usize;
                            pts.extend((1..n).map(|k| {
                                let t = k as f64 / n as f64;
                                (a.0 + t * (q.0 - a.0), a.1 + t * (q.1 - a.1))
                            }));
                        }
                        pts.push(q);
                        last = Some(q);
                    } else {
                        last = None;
                    }
                }
            }
            if let Some((bs, _)) = &panel.bounds {
                for b in bs {
                    let y = f.py(*b);
                    pts.extend((0..=((px1 - px0) as usize)).map(|k| (px0 + k as f64, y)));
                }
            }
            // The posture lines' labels at the frame's foot (as drawn below), every 1 mm.
            for (x, name) in &panel.vlines {
                let xv = f.px(*x);
                let w = 0.6 * 2.2 * name.chars().count() as f64;
                let (a, b) =
                    if xv > 0.5 * (px0 + px1) { (xv - 0.8 - w, xv - 0.8) } else { (xv + 0.8, xv + 0.8 + w) };
                let n = (b - a).ceil().max(1.0) as usize;
                for k in 0..=n {
                    let xk = a + (b - a) * k as f64 / n as f64;
                    pts.extend([(xk, y1 - 1.5), (xk, y1 - 3.7)]);
                }
            }
            pts
        };
        let under = |pts: &[(f64, f64)], c: &(f64, f64)| {
            pts.iter()
                .filter(|p| {
                    p.0 >= c.0 - 1.0 && p.0 <= c.0 + bw + 1.0 && p.1 >= c.1 - 1.0 && p.1 <= c.1 + bh + 1.0
                })
                .count()
        };
        let mut hi = hi;
        let mut corner = None;
        for grow in 0..8 {
            let pts = page_points((lo, hi));
            if let Some(c) = corners[..4].iter().find(|c| under(&pts, c) == 0) {
                corner = Some(*c);
                break;
            }
            if !auto || entries.is_empty() || grow == 7 {
                corner = corners.iter().copied().min_by_key(|c| under(&pts, c));
                break;
            }
            // Room for the legend's height above the data.
            let share = ((bh + 3.0) / panel_h).min(0.6);
            hi = lo + (hi - lo) / (1.0 - share);
        }
        let (bx, by) = corner.unwrap_or(corners[0]);
        let frame = Frame { px0, px1, y0, y1, x_range: (x0v, x1v), y_range: (lo, hi) };
        let (px, py) = (|x: f64| frame.px(x), |v: f64| frame.py(v));
        let mut pg = Group::new().set("id", format!("panel-{pi}"));
        // Bands under everything.
        for (k, (a, b, name)) in panel.bands.iter().enumerate() {
            let (xa, xb) = (px(a.max(x0v)), px(b.min(x1v)));
            if xb <= xa {
                continue;
            }
            let shade = ["#f2f2f2", "#e3e3e3"][k % 2];
            pg = pg.add(
                Rectangle::new()
                    .set("x", r(xa))
                    .set("y", r(y0))
                    .set("width", r(xb - xa))
                    .set("height", r(panel_h))
                    .set("fill", shade),
            );
            // Its label above the frame, where it fits its band and clears the title.
            let half_w = 0.5 * 0.6 * 2.0 * name.chars().count() as f64;
            let mid = 0.5 * (xa + xb);
            let title_end = px0 + 0.6 * 3.2 * panel.title.chars().count() as f64;
            if 2.0 * half_w <= xb - xa + 1.0 && mid - half_w > title_end {
                pg = pg.add(
                    text(mid, y0 - 0.7, 2.0, name.clone())
                        .set("text-anchor", "middle")
                        .set("class", "band-label")
                        .set("fill", "#555"),
                );
            }
        }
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
        if let Some((bs, name)) = &panel.bounds {
            for b in bs {
                inner = inner.add(
                    line((px0, py(*b)), (px1, py(*b)), LIMIT, 0.35)
                        .set("stroke-dasharray", "2 1")
                        .set("class", "series")
                        .set("data-key", name.clone()),
                );
            }
        }
        for (x, name) in &panel.vlines {
            let xv = px(*x);
            inner = inner.add(line((xv, y0), (xv, y1), "#777", 0.25).set("stroke-dasharray", "0.6 0.6"));
            // The label inside the frame, at its foot, on the side away from the edge.
            let t = if xv > 0.5 * (px0 + px1) {
                text(xv - 0.8, y1 - 1.5, 2.2, name.clone()).set("text-anchor", "end")
            } else {
                text(xv + 0.8, y1 - 1.5, 2.2, name.clone())
            };
            pg = pg.add(t.set("fill", "#555").set("class", "vline-label"));
        }
        let markers = xs.len() <= MARKERS_UP_TO;
        for (si, (name, vals)) in panel.series.iter().enumerate() {
            let colour = colour_of(si);
            let mut data = PathText::new();
            let mut started = false;
            let mut sg = Group::new().set("class", "series").set("data-key", name.clone());
            for (x, v) in xs.iter().zip(vals) {
                if v.is_finite() {
                    let pt = (r(px(*x)), r(py(*v)));
                    data = if started { data.line_to(pt) } else { data.move_to(pt) };
                    started = true;
                    if markers {
                        sg = sg.add(marker(pt, si, colour));
                    }
                } else {
                    started = false;
                }
            }
            if started || !vals.is_empty() {
                sg = sg.add(
                    Path::new()
                        .set("d", data)
                        .set("fill", "none")
                        .set("stroke", colour)
                        .set("stroke-width", 0.5)
                        .set("stroke-dasharray", DASHES[si % DASHES.len()]),
                );
            }
            inner = inner.add(sg);
        }
        pg = pg.add(inner);
        // Legend: inside the frame, in the corner chosen above.
        if !entries.is_empty() {
            let mut lg = legend_box((bx, by, bw, bh));
            for (row, (name, colour, dash, si)) in entries.iter().enumerate() {
                let ly = by + 3.0 + ROW_MM * row as f64;
                let mut e = Group::new()
                    .set("class", "legend-entry")
                    .set("data-key", name.clone())
                    .add(line((bx + 1.5, ly), (bx + 8.5, ly), colour, 0.6).set("stroke-dasharray", *dash));
                if markers && *si != usize::MAX {
                    e = e.add(marker((bx + 5.0, ly), *si, colour));
                }
                let t = text(bx + 10.0, ly + 0.9, 2.5, name.clone());
                lg = lg.add(e.add(if *si == usize::MAX { t.set("fill", LIMIT) } else { t }));
            }
            pg = pg.add(lg);
        }
        for x in &panel.marks {
            pg = pg.add(
                Circle::new()
                    .set("class", "fails")
                    .set("cx", r(px(*x)))
                    .set("cy", r(y1 - 1.5))
                    .set("r", 0.9)
                    .set("fill", FAILS),
            );
        }
        g = g.add(pg);
    }
    let h = panels.len() as f64 * (panel_h + gap);
    (g, h)
}

/// The marker of series `si` at `at`: a filled circle, an open square, a triangle, a
/// diamond (each series its own shape, as its own dash).
pub fn marker(at: (f64, f64), si: usize, colour: &str) -> svg::node::element::Element {
    let (x, y) = at;
    let s = 0.9;
    let shape: svg::node::element::Element = match si % 4 {
        0 => Circle::new().set("cx", r(x)).set("cy", r(y)).set("r", 0.75).set("fill", colour).into(),
        1 => Rectangle::new()
            .set("x", r(x - s * 0.8))
            .set("y", r(y - s * 0.8))
            .set("width", r(1.6 * s))
            .set("height", r(1.6 * s))
            .set("fill", "white")
            .set("stroke", colour)
            .set("stroke-width", 0.3)
            .into(),
        2 => Path::new()
            .set(
                "d",
                format!(
                    "M{} {}L{} {}L{} {}Z",
                    r(x),
                    r(y - s),
                    r(x + s),
                    r(y + 0.7 * s),
                    r(x - s),
                    r(y + 0.7 * s)
                ),
            )
            .set("fill", colour)
            .into(),
        _ => Path::new()
            .set(
                "d",
                format!(
                    "M{} {}L{} {}L{} {}L{} {}Z",
                    r(x),
                    r(y - s),
                    r(x + s),
                    r(y),
                    r(x),
                    r(y + s),
                    r(x - s),
                    r(y)
                ),
            )
            .set("fill", "white")
            .set("stroke", colour)
            .set("stroke-width", 0.3)
            .into(),
    };
    shape
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`PathText`] is the svg crate's own `Data` text for the same moves and lines: an
    /// empty path, and paths of random points (mm on a page, both signs, some rounded as
    /// the drawings round them, some not) with breaks where a new move starts.
    #[test]
    fn a_paths_text_is_the_svg_crates() {
        use svg::node::Value;
        use svg::node::element::path::Data;
        assert_eq!(Value::from(PathText::new()).to_string(), Value::from(Data::new()).to_string());
        let mut rng = crate::study::SplitMix64(0x1234_5678_9abc_def0);
        let mut unit = || rng.unit();
        for _ in 0..200 {
            let (mut ours, mut theirs) = (PathText::new(), Data::new());
            for k in 0..60 {
                let p = (600.0 * unit() - 100.0, 400.0 * unit() - 50.0);
                let p = if k % 3 == 0 { (r(p.0), r(p.1)) } else { p };
                if k == 0 || unit() < 0.1 {
                    (ours, theirs) = (ours.move_to(p), theirs.move_to(p));
                } else {
                    (ours, theirs) = (ours.line_to(p), theirs.line_to(p));
                }
            }
            assert_eq!(Value::from(ours).to_string(), Value::from(theirs).to_string());
        }
    }

    #[test]
    fn ticks_are_round_and_inside() {
        assert_eq!(ticks(0.0, 10.0, 5), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        let t = ticks(54.0, 164.0, 6);
        assert_eq!(t, vec![60.0, 80.0, 100.0, 120.0, 140.0, 160.0]);
        let t = ticks(-1.87, 1.87, 4);
        assert!(t.iter().all(|v| (-1.87..=1.87).contains(v)) && t.len() >= 3, "{t:?}");
    }
}
