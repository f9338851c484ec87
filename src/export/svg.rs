//! The drawings, in millimetres (docs/outputs.md), made with the svg crate: the cut sheets
//! and the construction at 1:1, the assembly at 1:1 or smaller to fit A2.
//!
//! - [`assembly`]: crouch, stand and extended overlaid, ground line, Cg marks, the
//!   contact span, a scale bar and a title block.
//! - [`sheet`]: `parts.svg`, `parts_2.svg`, …, the stock sheets at 1:1, every part
//!   laid out without overlap: outlines, hole centres and diameters, centre-to-centre
//!   dimensions, names and quantities. Each part is a `<g class="part" id="part-NAME">`
//!   carrying `data-bbox` (x y w h, mm); each hole is a `<circle class="hole">`.
//! - [`construction`]: the two-position construction of each four-bar in its frame.
//! - [`error_plot`]: each joint's error against hip angle with the bound, and each
//!   four-bar's transmission angle on a second panel.
//!
//! Nothing in a drawing depends on the date or the machine, so two runs give the same bytes.

use crate::kinematics::Joint;
use crate::kinematics::{FOURBARS, WorldPose};
use crate::pipeline::Analysis;
use nalgebra::{Point2, Vector2};
use svg::Document;
use svg::node::element::path::Data;
use svg::node::element::{Circle, Group, Line, Path, Rectangle};

use super::cut::{
    Box2, FOOTER_MM, Fabrication, SHEET_MARGIN_MM, TEXT_MM, box_inside, boxes_overlap, bulge_arc, grow,
    place_near, placed_outline, placed_point, segment_meets_box, text_width,
};
/// Rounds a number for the file (0.001 mm is far below any tolerance that matters).
// The coordinate rounding and the text of the plots (one place for both).
use crate::plot::{r as f, text};

fn line(a: (f64, f64), b: (f64, f64), color: &str, width: f64) -> Line {
    Line::new()
        .set("x1", f(a.0))
        .set("y1", f(a.1))
        .set("x2", f(b.0))
        .set("y2", f(b.1))
        .set("stroke", color)
        .set("stroke-width", width)
        .set("stroke-linecap", "round")
}

fn circle(c: (f64, f64), r: f64, stroke: &str, fill: &str, width: f64) -> Circle {
    Circle::new()
        .set("cx", f(c.0))
        .set("cy", f(c.1))
        .set("r", f(r))
        .set("stroke", stroke)
        .set("fill", fill)
        .set("stroke-width", width)
}

/// The colours of the cut sheets, the DXF's: CUT red, ENGRAVE blue; what is neither
/// (centre lines, hole crosses, labels) grey, so no cutter takes it for a cut.
pub const CUT_COLOUR: &str = crate::palette::CUT;
/// ENGRAVE's colour.
pub const ENGRAVE_COLOUR: &str = crate::palette::ENGRAVE;
/// Centre lines and construction marks on a cut sheet.
pub const NOTE_COLOUR: &str = "#999999";
/// Labels on a cut sheet.
pub const LABEL_COLOUR: &str = "#444444";
/// The one colour for "fails" on every drawing (never the cut colour).
pub const FAILS_COLOUR: &str = crate::palette::FAILS;

pub(crate) fn document(w_mm: f64, h_mm: f64) -> Document {
    Document::new()
        .set("width", format!("{}mm", f(w_mm)))
        .set("height", format!("{}mm", f(h_mm)))
        .set("viewBox", (0, 0, f(w_mm), f(h_mm)))
        .add(Rectangle::new().set("width", "100%").set("height", "100%").set("fill", "white"))
}

/// A drawing of a design that fails a check, flagged: the page grows by a band at its
/// foot that says `FAILS: …` in [`FAILS_COLOUR`] (the drawings this module makes).
pub fn flag_fails(svg_text: String, fails: Option<&str>) -> String {
    let Some(line) = fails else { return svg_text };
    let attr = |name: &str| -> Option<f64> {
        let head = &svg_text[..svg_text.find('>')?];
        head.split(&format!(" {name}=\"")).nth(1)?.split(['"', 'm']).next()?.parse().ok()
    };
    let (Some(w), Some(h)) = (attr("width"), attr("height")) else { return svg_text };
    let band = 9.0;
    let h2 = h + band;
    let head_end = svg_text.find('>').unwrap_or(0);
    let head = svg_text[..head_end]
        .replacen(&format!("height=\"{}mm\"", f(h)), &format!("height=\"{}mm\"", f(h2)), 1)
        .replacen(
            &format!("viewBox=\"0 0 {} {}\"", f(w), f(h)),
            &format!("viewBox=\"0 0 {} {}\"", f(w), f(h2)),
            1,
        );
    let size = 3.5_f64.min(w / (0.62 * line.chars().count() as f64 + 4.0));
    let note = text(4.0, h + band / 2.0 + size * 0.35, size, line)
        .set("class", "fails")
        .set("fill", FAILS_COLOUR)
        .to_string();
    let bg = format!("<rect fill=\"white\" height=\"{}\" width=\"{}\" y=\"{}\"/>", f(band), f(w), f(h));
    let body = &svg_text[head_end..];
    let close = body.rfind("</svg>").unwrap_or(body.len());
    format!("{head}{}{bg}\n{note}\n{}", &body[..close], &body[close..])
}

/// A drawing's text and a line end.
pub(crate) fn finish(doc: Document) -> String {
    let mut s = document_text(&doc);
    s.push('\n');
    s
}

/// A document's text: the `svg` crate's own (`doc.to_string()`), written into one buffer
/// without a formatter and five Strings an attribute (its escaping's replaces). Each
/// element as the crate writes it: its attributes by name, escaped (&, <, >, " and ');
/// then its children,
/// each on a line of its own unless it is bare text in an element that is not bareable;
/// text, comments and the like by their own `Display`.
pub(crate) fn document_text(doc: &Document) -> String {
    let mut out = String::with_capacity(1 << 16);
    write_node(&mut out, doc);
    out
}

fn write_node(out: &mut String, node: &dyn svg::Node) {
    use std::fmt::Write as _;
    let (Some(attributes), Some(children)) = (node.get_attributes(), node.get_children()) else {
        let _ = write!(out, "{node}");
        return;
    };
    // A bareable element (text, say) is written in the formatter's alternate form, in
    // which no child counts as bare.
    let alternate = node.is_bareable();
    let name = node.get_name();
    out.push('<');
    out.push_str(name);
    let mut sorted: Vec<_> = attributes.iter().collect();
    sorted.sort_by_key(|pair| pair.0.as_str());
    for (key, value) in sorted {
        out.push(' ');
        out.push_str(key);
        out.push_str("=\"");
        for c in value.chars() {
            match c {
                '&' => out.push_str("&amp;"),
                '<' => out.push_str("&lt;"),
                '>' => out.push_str("&gt;"),
                '"' => out.push_str("&quot;"),

                '\'' => out.push_str("&apos;"),
                c => out.push(c),
            }
        }
        out.push('"');
    }
    if children.is_empty() {
        out.push_str("/>");
        return;
    }
    out.push('>');
    let mut bare = false;
    for child in children {
        bare = child.is_bare() && !alternate;
        if !bare {
            out.push('\n');
        }
        write_node(out, child.as_ref());
    }
    if !bare {
        out.push('\n');
    }
    out.push_str("</");
    out.push_str(name);
    out.push('>');
}

/// Maps the leg frame (m, z up) to the sheet (mm, y down).
#[derive(Clone, Copy)]
struct Sheet {
    x0_mm: f64,
    z_top_mm: f64,
    margin_mm: f64,
    /// Page mm per mm of the leg (1 at 1:1, 0.5 at 1:2).
    scale: f64,
}

impl Sheet {
    fn p(&self, p: Point2<f64>) -> (f64, f64) {
        let k = 1e3 * self.scale;
        (p.x * k - self.x0_mm + self.margin_mm, self.z_top_mm - p.y * k + self.margin_mm)
    }
}

/// The largest sheet a drawing at 1:1 may take before it is drawn at a smaller scale:
/// A2 landscape, mm (ISO 216).
pub const A2_MM: (f64, f64) = (594.0, 420.0);

/// Every point worth framing in a pose.
fn pose_points(w: &WorldPose) -> Vec<Point2<f64>> {
    let l = &w.leg;
    let mut v = vec![l.toe_tip, l.tmt, l.ankle, l.knee, l.hip, l.cg];
    for p in &w.pins {
        v.push(p.a);
        v.push(p.b);
    }
    v
}

/// A line on the page that labels keep clear of: its ends and its half-width, mm.
type Obstacle = ((f64, f64), (f64, f64), f64);

/// Places a label of `size` near `at` (page mm) where its box crosses no obstacle line
/// (each with its half-width), no placed label and stays in `frame`; records its box.
fn place_label(
    at: (f64, f64),
    label: &str,
    size: f64,
    obstacles: &[Obstacle],
    placed: &mut Vec<Box2>,
    frame: Box2,
) -> Option<(f64, f64)> {
    let (tw, th) = (text_width(label, size), size);
    let b = place_near(Vector2::new(at.0, at.1), tw, th, &[2.5, 4.0, 6.0, 9.0, 13.0, 18.0], false, |b| {
        box_inside(b, frame)
            && obstacles.iter().all(|(p, q, hw)| {
                !segment_meets_box(Vector2::new(p.0, p.1), Vector2::new(q.0, q.1), grow(b, hw + 0.3))
            })
            && placed.iter().all(|q| !boxes_overlap(*q, grow(b, 0.4)))
    })?;
    placed.push(b);
    Some((b.0, b.1 + 0.78 * th))
}

/// `assembly.svg`: one panel per posture (crouch, stand, extended) on one ground line, at
/// 1:1 or the first smaller scale that fits [`A2_MM`]; the joints and parts labelled, the
/// segments dimensioned, and each posture's Cg from the design (gear model) and from the
/// linkage.
pub fn assembly(an: &Analysis) -> String {
    let d = &an.design;
    let l = &an.linkage;
    let mut poses: Vec<(&str, &str, f64, crate::kinematics::Posture, WorldPose)> = Vec::new();
    let mut add = |name: &'static str, color: &'static str, hip: f64, frac: f64| {
        if let Some(st) = l.solve(hip) {
            poses.push((name, color, frac, st.posture, l.pose_world(&st)));
        }
    };
    add("crouch", crate::palette::posture("crouch"), d.gear.crouch.hip_rad, 0.0);
    if let Some(s) = d.stand {
        let frac = (s.hip_rad - d.gear.crouch.hip_rad) / (d.gear.extended.hip_rad - d.gear.crouch.hip_rad);
        add("stand", crate::palette::posture("stand"), s.hip_rad, frac);
    }
    add("extended", crate::palette::posture("extended"), d.gear.extended.hip_rad, 1.0);
    let (m, top, gap, cap_h, title_h) = (16.0, 14.0, 6.0, 22.0, 30.0);
    // The sheet at a scale of 1:n: its panels' extents, mm on the page.
    let layout = |k: f64| {
        let mm = 1e3 * k;
        let r = (d.body.length_m.max(d.body.height_m)) * mm / 2.0;
        // Vertical extent shared by the panels (one ground line); each panel's own width.
        let mut zs = vec![-10.0 * k];
        let mut xr = Vec::new();
        for (_, _, _, _, w) in &poses {
            let mut xs = vec![-d.segments.heel_m * mm, d.segments.toe_m * mm];
            for p in pose_points(w) {
                xs.push(p.x * mm);
                zs.push(p.y * mm);
            }
            xs.push(w.leg.cg.x * mm - r);
            xs.push(w.leg.cg.x * mm + r);
            zs.push(w.leg.cg.y * mm + r);
            zs.push(w.leg.cg.y * mm - r);
            let (lo, hi) =
                xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &x| (a.0.min(x), a.1.max(x)));
            xr.push((lo, hi));
        }
        let (zmin, zmax) =
            zs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &x| (a.0.min(x), a.1.max(x)));
        let panel_h = zmax - zmin + 2.0 * m;
        let widths: Vec<f64> = xr.iter().map(|(lo, hi)| hi - lo + 2.0 * m).collect();
        let w_mm = (widths.iter().sum::<f64>() + gap * (widths.len() + 1) as f64).max(200.0);
        let h_mm = top + panel_h + cap_h + title_h + 12.0;
        (xr, zmax, panel_h, widths, w_mm, h_mm)
    };
    // 1:1 when the sheet fits A2, else the first of 1:2, 1:4, 1:5, 1:10 that does.
    let denom = [1.0, 2.0, 4.0, 5.0, 10.0]
        .into_iter()
        .find(|n| {
            let (.., w, h) = layout(1.0 / n);
            w <= A2_MM.0 && h <= A2_MM.1
        })
        .unwrap_or(10.0);
    let k = 1.0 / denom;
    let (xr, zmax, panel_h, widths, w_mm, h_mm) = layout(k);
    let (bl, bh) = (d.body.length_m * 1e3 * k / 2.0, d.body.height_m * 1e3 * k / 2.0);
    let mut doc = document(w_mm, h_mm).add(text(
        gap,
        9.0,
        4.0,
        format!("{}: the linkage at the crouch, stand and extended postures", d.name),
    ));
    let w = d.fabrication.link_width_m * 1e3 * k;
    let s = &d.segments;
    let mut x_off = gap;
    for ((name, color, frac, posture, pw), ((xlo, _), wpanel)) in poses.iter().zip(xr.iter().zip(&widths)) {
        let sheet = Sheet { x0_mm: xlo - x_off, z_top_mm: zmax + top, margin_mm: m, scale: k };
        let frame = (x_off, top, *wpanel, panel_h);
        let mut grp = Group::new().set("id", format!("posture-{name}"));
        grp = grp.add(
            Rectangle::new()
                .set("x", f(frame.0))
                .set("y", f(frame.1))
                .set("width", f(frame.2))
                .set("height", f(frame.3))
                .set("fill", "none")
                .set("stroke", "#000")
                .set("stroke-width", 0.3),
        );
        let lp = &pw.leg;
        let gy = sheet.p(Point2::new(0.0, -d.fabrication.link_width_m / 2.0)).1;
        grp = grp.add(line((frame.0, gy), (frame.0 + frame.2, gy), "#555", 0.5));
        let c = sheet.p(lp.cg);
        grp = grp.add(
            svg::node::element::Ellipse::new()
                .set("cx", f(c.0))
                .set("cy", f(c.1))
                .set("rx", f(bl))
                .set("ry", f(bh))
                .set(
                    "transform",
                    format!("rotate({} {} {})", f(-lp.dir.body_rad.to_degrees()), f(c.0), f(c.1)),
                )
                .set("fill", "none")
                .set("stroke", *color)
                .set("stroke-width", 0.3)
                .set("stroke-dasharray", "1.5 1"),
        );
        let toe_back = Point2::new(-s.heel_m, 0.0);
        let segs = [
            ("toe", toe_back, lp.toe_tip, s.toe_m + s.heel_m),
            ("foot", lp.tmt, lp.ankle, s.foot_m),
            ("shin", lp.ankle, lp.knee, s.shin_m),
            ("thigh", lp.knee, lp.hip, s.thigh_m),
            ("hip–Cg strut", lp.hip, lp.cg, s.hip_cg_m),
        ];
        // The ground line and the Cg's cross are obstacles too.
        let mut obstacles = vec![
            ((frame.0, gy), (frame.0 + frame.2, gy), 0.25),
            ((c.0 - 2.5, c.1), (c.0 + 2.5, c.1), 0.15),
            ((c.0, c.1 - 2.5), (c.0, c.1 + 2.5), 0.15),
        ];
        // The body's outline, as a polygon of obstacles.
        {
            let rot = nalgebra::Rotation2::new(lp.dir.body_rad);
            let n = 48;
            let pt = |k: usize| {
                let t = std::f64::consts::TAU * k as f64 / n as f64;
                let v = rot * Vector2::new(d.body.length_m / 2.0 * t.cos(), d.body.height_m / 2.0 * t.sin());
                sheet.p(lp.cg + v)
            };
            for k in 0..n {
                obstacles.push((pt(k), pt(k + 1), 0.15));
            }
        }
        for (_, a, b, _) in &segs {
            let (pa, pb) = (sheet.p(*a), sheet.p(*b));
            grp = grp.add(line(pa, pb, color, w).set("stroke-opacity", 0.35));
            obstacles.push((pa, pb, w / 2.0));
        }
        for p in &pw.pins {
            for (u, v) in [(p.o_in, p.a), (p.a, p.b), (p.o_out, p.b)] {
                grp = grp.add(line(sheet.p(u), sheet.p(v), color, 0.8));
                obstacles.push((sheet.p(u), sheet.p(v), 0.6));
            }
            grp = grp.add(circle(sheet.p(p.a), 0.8, color, "white", 0.3)).add(circle(
                sheet.p(p.b),
                0.8,
                color,
                "white",
                0.3,
            ));
        }
        for j in [lp.tmt, lp.ankle, lp.knee, lp.hip] {
            grp = grp.add(circle(sheet.p(j), 1.2, "#000", "white", 0.3));
        }
        grp = grp
            .add(circle(c, 2.0, "#000", "none", 0.3))
            .add(line((c.0 - 2.5, c.1), (c.0 + 2.5, c.1), "#000", 0.25))
            .add(line((c.0, c.1 - 2.5), (c.0, c.1 + 2.5), "#000", 0.25));
        // Labels: joints, then parts with their lengths, then the couplers.
        let mut placed = Vec::new();
        let mut labels: Vec<(String, (f64, f64), f64, &str)> = vec![
            ("Tmt".into(), sheet.p(lp.tmt), 2.8, "#000"),
            ("ankle".into(), sheet.p(lp.ankle), 2.8, "#000"),
            ("knee".into(), sheet.p(lp.knee), 2.8, "#000"),
            ("hip".into(), sheet.p(lp.hip), 2.8, "#000"),
            ("Cg".into(), c, 2.8, "#000"),
            ("toe tip".into(), sheet.p(lp.toe_tip), 2.4, "#000"),
        ];
        if s.heel_m > 0.0 {
            labels.push(("heel".into(), sheet.p(toe_back), 2.4, "#000"));
        }
        for (part, a, b, len) in &segs {
            let mid = sheet.p(Point2::from((a.coords + b.coords) / 2.0));
            labels.push((format!("{part} {:.1}", len * 1e3), mid, 2.4, "#444"));
        }
        for (spec, p) in FOURBARS.iter().zip(&pw.pins) {
            let mid = sheet.p(Point2::from((p.a.coords + p.b.coords) / 2.0));
            labels.push((format!("{} coupler", spec.label), mid, 2.2, *color));
            // The four-bars' pins, named as on the parts sheet and in bom.csv.
            labels.push((format!("{} A", spec.label), sheet.p(p.a), 2.2, *color));
            labels.push((format!("{} B", spec.label), sheet.p(p.b), 2.2, *color));
        }
        for (txt, at, size, col) in labels {
            if let Some((x, y)) = place_label(at, &txt, size, &obstacles, &mut placed, frame) {
                let b = placed.last().copied().unwrap_or_default();
                // A label pushed away from what it names gets a leader to it.
                let (cx, cy) =
                    ((b.0 + b.2 / 2.0).clamp(b.0, b.0 + b.2), (b.1 + b.3 / 2.0).clamp(b.1, b.1 + b.3));
                if (cx - at.0).hypot(cy - at.1) > 7.0 {
                    let near = (at.0.clamp(b.0, b.0 + b.2), at.1.clamp(b.1, b.1 + b.3));
                    grp = grp.add(line(near, at, "#999", 0.15).set("class", "leader"));
                }
                grp = grp.add(
                    text(x, y, size, txt)
                        .set("fill", col)
                        .set("class", "label")
                        .set("data-box", format!("{} {} {} {}", f(b.0), f(b.1), f(b.2), f(b.3))),
                );
            }
        }
        // The caption: the posture, its joint angles, and both Cg figures.
        let gear_cg = crate::takeoff::gear_pose(d, posture.hip_rad).leg.cg;
        let y0 = top + panel_h + 5.0;
        let deg = |j: Joint| posture.get(j).to_degrees();
        grp = grp
            .add(
                text(x_off + 1.0, y0, 3.6, format!("{name} ({:.0} % of the stroke)", frac * 100.0))
                    .set("fill", *color),
            )
            .add(text(
                x_off + 1.0,
                y0 + 5.0,
                2.6,
                format!(
                    "linkage: hip {:.1}°, knee {:.1}°, ankle {:.1}°, Tmt {:.1}°",
                    deg(Joint::Hip),
                    deg(Joint::Knee),
                    deg(Joint::Ankle),
                    deg(Joint::Tmt)
                ),
            ))
            .add(text(
                x_off + 1.0,
                y0 + 9.5,
                2.6,
                format!(
                    "Cg x from the Tmt: {:.1} mm design (gear model), {:.1} mm linkage",
                    gear_cg.x * 1e3,
                    lp.cg.x * 1e3
                ),
            ));
        doc = doc.add(grp);
        x_off += wpanel + gap;
    }
    // Scale bar: 50 mm.
    let sy = h_mm - title_h - 4.0;
    doc = doc
        .add(line((gap, sy), (gap + 50.0 * k, sy), "#000", 0.6).set("stroke-linecap", "butt"))
        .add(line((gap, sy - 1.5), (gap, sy + 1.5), "#000", 0.4))
        .add(line((gap + 50.0 * k, sy - 1.5), (gap + 50.0 * k, sy + 1.5), "#000", 0.4))
        .add(text(gap + 50.0 * k + 3.0, sy + 1.0, 3.0, format!("50 mm at 1:{denom:.0}")));
    // The parts list: the plates by layer, and where the rest is.
    let (lo, hi) = an.stack.range();
    let mut list: Vec<String> = (lo..=hi)
        .map(|l| {
            let names: Vec<&str> =
                an.stack.plates.iter().filter(|p| p.layer == l).map(|p| p.name.as_str()).collect();
            format!("{}: {}", crate::stack::layer_label(l), names.join(", "))
        })
        .collect();
    let pins = an.stack.pins.iter().filter(|p| p.turning).count();
    list.push(format!("{pins} pins with washers and e-clips: bom.csv; each pin in section: stack.svg"));
    let room = (w_mm - 160.0 - gap).max(40.0);
    let mut lines = vec!["Parts by layer:".to_string()];
    for item in list {
        match lines.last_mut() {
            Some(last) if text_width(&format!("{last}; {item}"), 2.5) <= room => {
                let sep = if last.ends_with(':') { " " } else { "; " };
                *last = format!("{last}{sep}{item}");
            }
            _ => lines.push(item),
        }
    }
    for (k, l) in lines.iter().enumerate() {
        doc = doc.add(text(gap, sy + 7.0 + 3.6 * k as f64, 2.5, l.clone()).set("class", "parts-list"));
    }
    doc = title_block(
        doc,
        w_mm,
        h_mm,
        &format!("{}: assembly, crouch / stand / extended", d.name),
        &format!("scale 1:{denom:.0}, mm; x forward, z up, origin at the Tmt joint; segment lengths in mm"),
    );
    finish(doc)
}

fn title_block(doc: Document, w_mm: f64, h_mm: f64, title: &str, sub: &str) -> Document {
    let (bw, bh) = (w_mm.clamp(60.0, 150.0) - 10.0, 20.0);
    let (x, y) = (w_mm - bw - 5.0, h_mm - bh - 5.0);
    doc.add(
        Rectangle::new()
            .set("x", f(x))
            .set("y", f(y))
            .set("width", f(bw))
            .set("height", bh)
            .set("fill", "none")
            .set("stroke", "#000")
            .set("stroke-width", 0.4),
    )
    .add(text(x + 3.0, y + 7.0, 4.0, title))
    .add(text(x + 3.0, y + 13.0, 2.8, sub))
    .add(text(x + 3.0, y + 18.0, 2.5, format!("synth {}", env!("CARGO_PKG_VERSION"))))
}

/// SVG path data of a closed polyline on a sheet (y up, height `sh`): lines and arcs.
fn pline_path(p: &cavalier_contours::polyline::Polyline<f64>, sh: f64) -> Data {
    use cavalier_contours::polyline::PlineSource;
    let n = p.vertex_count();
    let mut data = Data::new();
    for i in 0..n {
        let v = p.at(i);
        if i == 0 {
            data = data.move_to((f(v.x), f(sh - v.y)));
        }
        let w = p.at((i + 1) % n);
        if v.bulge.abs() < 1e-12 {
            data = data.line_to((f(w.x), f(sh - w.y)));
        } else {
            let (_, r, sweep) = bulge_arc(Vector2::new(v.x, v.y), Vector2::new(w.x, w.y), v.bulge);
            // y flips on the page: a counter-clockwise arc is drawn with sweep-flag 0.
            let large = u8::from(sweep.abs() > std::f64::consts::PI);
            let flag = u8::from(sweep < 0.0);
            data = data.elliptical_arc_to((f(r), f(r), 0, large, flag, f(w.x), f(sh - w.y)));
        }
    }
    data.close()
}

/// `parts.svg` (sheet 1), `parts_2.svg`, …: one stock sheet at 1:1, every part one closed
/// cut contour with its holes, its centre lines, its hole names and its label block
/// (see [`super::cut`]).
pub fn sheet(cut: &Fabrication, k: usize) -> String {
    let sheet = &cut.sheets[k];
    let (sw, sh) = sheet.size_mm;
    let mut doc = document(sw, sh).add(
        Rectangle::new()
            .set("x", 0)
            .set("y", 0)
            .set("width", f(sw))
            .set("height", f(sh))
            .set("fill", "none")
            .set("stroke", "#999")
            .set("stroke-width", 0.2),
    );
    for pl in &sheet.placed {
        let p = &cut.parts[pl.part];
        let (x, y, w, h) = pl.outline_box;
        let mut g = Group::new()
            .set("class", "part")
            .set("id", format!("part-{}", p.name))
            .set("data-bbox", format!("{} {} {} {}", f(x), f(sh - y - h), f(w), f(h)));
        // The DXF's colours: CUT red, ENGRAVE blue, NOTES grey; nothing filled.
        g = g.add(
            Path::new()
                .set("class", "cut")
                .set("d", pline_path(&placed_outline(cut, pl), sh))
                .set("fill", "none")
                .set("stroke", CUT_COLOUR)
                .set("stroke-width", 0.2),
        );
        for (a, b) in &p.arms {
            let (a, b) = (placed_point(pl, *a), placed_point(pl, *b));
            g = g.add(
                line((a.x, sh - a.y), (b.x, sh - b.y), NOTE_COLOUR, 0.12).set("stroke-dasharray", "1 0.6"),
            );
        }
        for hole in &p.holes {
            let c = placed_point(pl, hole.centre_mm);
            let c = (c.x, sh - c.y);
            g = g
                .add(
                    circle(c, hole.diameter_mm / 2.0, CUT_COLOUR, "none", 0.2)
                        .set("class", "hole")
                        .set("data-name", hole.name.clone()),
                )
                .add(line((c.0 - 1.2, c.1), (c.0 + 1.2, c.1), NOTE_COLOUR, 0.1))
                .add(line((c.0, c.1 - 1.2), (c.0, c.1 + 1.2), NOTE_COLOUR, 0.1));
        }
        for (_, m) in &p.marks {
            let c = placed_point(pl, *m);
            let c = (c.x, sh - c.y);
            g = g.add(line((c.0 - 1.5, c.1), (c.0 + 1.5, c.1), ENGRAVE_COLOUR, 0.2)).add(line(
                (c.0, c.1 - 1.5),
                (c.0, c.1 + 1.5),
                ENGRAVE_COLOUR,
                0.2,
            ));
        }
        if let Some(e) = &p.engraving {
            let (at, angle) = super::cut::engraving_on_sheet(e, pl);
            let deg = -angle.to_degrees();
            // The text's baseline sits 0.22 of its height above its box's bottom.
            g = g.add(
                text(at.x, sh - at.y, e.height_mm, e.text.clone())
                    .set("class", "engraving")
                    .set("fill", ENGRAVE_COLOUR)
                    .set("transform", format!("rotate({} {} {})", f(deg), f(at.x), f(sh - at.y))),
            );
            if let Some(m) = e.mark {
                let pts: Vec<String> = m
                    .iter()
                    .map(|q| {
                        let q = placed_point(pl, *q);
                        format!("{},{}", f(q.x), f(sh - q.y))
                    })
                    .collect();
                g = g.add(
                    svg::node::element::Polygon::new()
                        .set("class", "orientation")
                        .set("points", pts.join(" "))
                        .set("fill", "none")
                        .set("stroke", ENGRAVE_COLOUR)
                        .set("stroke-width", 0.2),
                );
            }
        }
        doc = doc.add(g);
    }
    for l in &sheet.labels {
        doc = doc.add(
            text(l.at_mm.x, sh - l.at_mm.y - 0.22 * l.height_mm, l.height_mm, l.text.clone())
                .set("class", "label")
                .set("fill", LABEL_COLOUR)
                .set(
                    "data-box",
                    format!(
                        "{} {} {} {}",
                        f(l.at_mm.x),
                        f(sh - l.at_mm.y - l.height_mm),
                        f(text_width(&l.text, l.height_mm)),
                        f(l.height_mm)
                    ),
                ),
        );
    }
    // The title block in the bottom band: the design, its material and the sheet; the
    // verdict; the print note, with a 100 mm check bar at the right.
    let sheet_line = format!(
        "; sheet {} of {}, {} {} × {} mm, {:.0} % of it cut into parts{}",
        k + 1,
        cut.sheets.len(),
        cut.sheet_name,
        f(sw),
        f(sh),
        100.0 * super::cut::stock_use(cut, k),
        match &sheet.oversize {
            Some(part) =>
                format!(" ({part} does not fit the {} stock: this sheet is larger)", cut.sheet_name),
            None => String::new(),
        }
    );
    let rows =
        [sh - FOOTER_MM + 2.0 + TEXT_MM, sh - FOOTER_MM + 5.4 + TEXT_MM, sh - FOOTER_MM + 8.8 + TEXT_MM];
    let mut lines: Vec<String> = cut.title.clone();
    if let Some(first) = lines.first_mut() {
        first.push_str(&sheet_line);
    }
    lines.push(format!(
        "Cut from parts_{}.dxf (CUT red, ENGRAVE blue). Check the print at 100 %: the bar is 100 mm.",
        cut.sheet_name.to_lowercase()
    ));
    for (line, y) in lines.iter().zip(rows) {
        let fails = line.starts_with("FAILS");
        doc = doc.add(
            text(SHEET_MARGIN_MM, y, TEXT_MM, line.clone())
                .set("class", if fails { "fails" } else { "title" })
                .set("fill", if fails { FAILS_COLOUR } else { "#000" }),
        );
    }
    let (bx, by) = (sw - SHEET_MARGIN_MM - 100.0, rows[2] + 1.2);
    let mut bar = Group::new().set("class", "check-bar").set("data-length-mm", 100);
    bar = bar.add(line((bx, by), (bx + 100.0, by), "#000", 0.3));
    for t in 0..=10 {
        let x = bx + 10.0 * t as f64;
        bar = bar.add(line((x, by - if t % 5 == 0 { 1.6 } else { 0.9 }), (x, by), "#000", 0.2));
    }
    doc = doc.add(bar);
    finish(doc)
}

/// `construction.svg`.
pub fn construction(an: &Analysis) -> String {
    let mut panels = Vec::new();
    for (o, fb) in an.outcomes.iter().zip(FOURBARS.iter().map(|s| s.name)) {
        let s = &o.best;
        let c = &s.construction;
        let d = s.fourbar.d_m;
        let mut pts = vec![Point2::origin(), Point2::new(d, 0.0), c.a1, c.a2, c.a2_inv, c.b1, c.b2];
        // The inversion arc from A₂ to A₂′ about O_out.
        let o_out = Point2::new(d, 0.0);
        for k in 0..=32 {
            let t = -s.task.dpsi_rad * k as f64 / 32.0;
            pts.push(o_out + nalgebra::Rotation2::new(t) * (c.a2 - o_out));
        }
        let (lo, hi) = pts.iter().fold(
            (Point2::new(f64::INFINITY, f64::INFINITY), Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY)),
            |(lo, hi), p| {
                (Point2::new(lo.x.min(p.x), lo.y.min(p.y)), Point2::new(hi.x.max(p.x), hi.y.max(p.y)))
            },
        );
        panels.push((fb, s, lo, hi));
    }
    // Each panel as large as its own content, framed; the lines clipped to the frame.
    let (m, top, gap, cap_h) = (12.0, 14.0, 6.0, 20.0);
    let widths: Vec<f64> =
        panels.iter().map(|(_, _, lo, hi)| ((hi.x - lo.x) * 1e3 + 2.0 * m).max(95.0)).collect();
    let heights: Vec<f64> = panels.iter().map(|(_, _, lo, hi)| (hi.y - lo.y) * 1e3 + 2.0 * m).collect();
    let total_w: f64 = (widths.iter().sum::<f64>() + gap * (widths.len() + 1) as f64).max(200.0);
    let height = top + heights.iter().fold(0.0, |a: f64, b| a.max(*b)) + cap_h + 52.0;
    let mut doc = document(total_w, height).add(text(
        gap,
        9.0,
        4.0,
        format!(
            "{}: two-position synthesis of the three four-bars by inversion (thesis section 3.2.3)",
            an.design.name
        ),
    ));
    let mut x_off = gap;
    for (((fb, s, lo, hi), wpanel), hpanel) in panels.iter().zip(&widths).zip(&heights) {
        let content_w = (hi.x - lo.x) * 1e3 + 2.0 * m;
        let sheet = Sheet {
            x0_mm: lo.x * 1e3 - x_off - (wpanel - content_w) / 2.0,
            z_top_mm: hi.y * 1e3 + top,
            margin_mm: m,
            scale: 1.0,
        };
        let c = &s.construction;
        let p = |q: Point2<f64>| sheet.p(q);
        let (o_in, o_out) = (Point2::origin(), Point2::new(s.fourbar.d_m, 0.0));
        let clip_id = format!("clip-{}", fb.name());
        doc = doc
            .add(
                svg::node::element::ClipPath::new().set("id", clip_id.clone()).add(
                    Rectangle::new()
                        .set("x", f(x_off))
                        .set("y", f(top))
                        .set("width", f(*wpanel))
                        .set("height", f(*hpanel)),
                ),
            )
            .add(
                Rectangle::new()
                    .set("x", f(x_off))
                    .set("y", f(top))
                    .set("width", f(*wpanel))
                    .set("height", f(*hpanel))
                    .set("fill", "none")
                    .set("stroke", "#000")
                    .set("stroke-width", 0.3)
                    .set("class", "panel"),
            );
        let mut g = Group::new().set("clip-path", format!("url(#{clip_id})"));
        // Perpendicular bisector of A₁A₂′, long enough to cross the panel.
        let span = ((hi - lo).norm() + 0.02) * 1.0;
        let (e0, e1) = (c.mid - span * c.bisector, c.mid + span * c.bisector);
        // Every line drawn is an obstacle the labels keep clear of.
        let mut obstacles: Vec<Obstacle> =
            vec![(p(e0), p(e1), 0.15), (p(c.a1), p(c.a2_inv), 0.15), (p(o_in), p(o_out), 0.6)];
        g = g
            .add(line(p(e0), p(e1), "#999", 0.3).set("stroke-dasharray", "2 1").set("class", "bisector"))
            .add(line(p(c.a1), p(c.a2_inv), "#999", 0.25).set("stroke-dasharray", "0.6 0.6"));
        // Ground link.
        g = g.add(line(p(o_in), p(o_out), "#000", 1.2));
        // The links at the crouch (solid) and extended (dashed), in the postures' colours.
        let (crouch_c, extended_c) = (crate::palette::posture("crouch"), crate::palette::posture("extended"));
        for (a, b, dash, col) in [(c.a1, c.b1, "none", crouch_c), (c.a2, c.b2, "2 1", extended_c)] {
            for (u, v) in [(o_in, a), (a, b), (o_out, b)] {
                g = g.add(line(p(u), p(v), col, 0.7).set("stroke-dasharray", dash));
                obstacles.push((p(u), p(v), 0.35));
            }
        }
        // The inversion's arc, as a polyline of obstacles.
        {
            let r_a2 = c.a2 - o_out;
            let n = 48;
            let mut prev = p(c.a2);
            for k in 1..=n {
                let t = -s.task.dpsi_rad * k as f64 / n as f64;
                let q = o_out + nalgebra::Rotation2::new(t) * r_a2;
                let pq = p(q);
                obstacles.push((prev, pq, 0.15));
                prev = pq;
            }
        }
        // A₂ turned back by −Δψ about O_out to A₂′: the arc of the inversion.
        let r_a2 = (c.a2 - o_out).norm();
        let (pa2, pa2i) = (p(c.a2), p(c.a2_inv));
        let sweep = if s.task.dpsi_rad > 0.0 { 1 } else { 0 };
        let large = if s.task.dpsi_rad.abs() > std::f64::consts::PI { 1 } else { 0 };
        g = g.add(
            Path::new()
                .set(
                    "d",
                    Data::new().move_to((f(pa2.0), f(pa2.1))).elliptical_arc_to((
                        f(r_a2 * 1e3),
                        f(r_a2 * 1e3),
                        0,
                        large,
                        sweep,
                        f(pa2i.0),
                        f(pa2i.1),
                    )),
                )
                .set("fill", "none")
                .set("stroke", "#aaa")
                .set("stroke-width", 0.25)
                .set("stroke-dasharray", "1 1"),
        );
        let labelled = [
            ("O_in", o_in),
            ("O_out", o_out),
            ("A₁", c.a1),
            ("A₂", c.a2),
            ("A₂′", c.a2_inv),
            ("B₁", c.b1),
            ("B₂", c.b2),
        ];
        let mut placed: Vec<Box2> = labelled
            .iter()
            .map(|(_, q)| {
                let (x, y) = p(*q);
                (x - 1.2, y - 1.2, 2.4, 2.4)
            })
            .collect();
        let frame = (x_off, top, *wpanel, *hpanel);
        let mut names = Group::new();
        for (name, q) in labelled {
            let (x, y) = p(q);
            g = g.add(circle((x, y), 1.0, "#000", "white", 0.3));
            if let Some((lx, ly)) = place_label((x, y), name, 3.0, &obstacles, &mut placed, frame) {
                let b = placed.last().copied().unwrap_or_default();
                names = names.add(
                    text(lx, ly, 3.0, name)
                        .set("class", "label")
                        .set("data-box", format!("{} {} {} {}", f(b.0), f(b.1), f(b.2), f(b.3))),
                );
            }
        }
        g = g.add(names);
        let x0 = x_off + 1.0;
        let y0 = top + hpanel + 6.0;
        let labels = Group::new()
            .add(text(x0, y0, 4.0, format!("{} four-bar (ground: {})", fb.name(), fb.ground())))
            .add(text(
                x0,
                y0 + 5.0,
                2.6,
                format!(
                    "a {:.2}  b {:.2}  c {:.2}  d {:.2} mm",
                    s.fourbar.a_m * 1e3,
                    s.fourbar.b_m * 1e3,
                    s.fourbar.c_m * 1e3,
                    s.fourbar.d_m * 1e3
                ),
            ))
            .add(text(
                x0,
                y0 + 9.0,
                2.6,
                format!(
                    "φ₁ {:.2}°  ψ₁ {:.2}°  Δφ {:.2}°  Δψ {:.2}°",
                    s.phi1_rad.to_degrees(),
                    s.psi1_rad.to_degrees(),
                    s.task.dphi_rad.to_degrees(),
                    s.task.dpsi_rad.to_degrees()
                ),
            ));
        doc = doc.add(Group::new().set("id", format!("construction-{}", fb.name())).add(g).add(labels));
        x_off += wpanel + gap;
    }
    // The construction, step by step, and the scale.
    let steps = [
        "Each panel in its four-bar's frame: origin at the input pivot O_in, x toward the output pivot O_out (the ground link, black).",
        "1. A₁ and A₂: the input horn's pin at the crouch and at the extended posture, on the circle of radius a about O_in (φ₁ and φ₁ + Δφ).",
        "2. A₂′: A₂ turned about O_out by −Δψ (the grey dotted arc): the extended pin seen from the output horn, as if the output stood still.",
        "3. The perpendicular bisector of A₁A₂′ (grey dashed): every point on it is as far from A₁ as from A₂′, so a coupler from A₁ reaches it in both.",
        "4. B₁: the output horn's pin at the crouch, on the bisector at the output angle ψ₁; B₂ is B₁ turned by Δψ about O_out. Blue: crouch; orange dashed: extended.",
    ];
    let y = top + heights.iter().fold(0.0, |a: f64, b| a.max(*b)) + cap_h;
    for (k, line) in steps.iter().enumerate() {
        doc = doc.add(text(gap, y + 5.0 * k as f64, 2.8, *line));
    }
    let sy = y + 5.0 * steps.len() as f64 + 3.0;
    doc = doc
        .add(line((gap, sy), (gap + 20.0, sy), "#000", 0.6))
        .add(line((gap, sy - 1.2), (gap, sy + 1.2), "#000", 0.3))
        .add(line((gap + 20.0, sy - 1.2), (gap + 20.0, sy + 1.2), "#000", 0.3))
        .add(text(
            gap + 23.0,
            sy + 1.0,
            2.8,
            "20 mm; every panel at 1:1 (print at 100 %), lengths in mm, angles in degrees",
        ));
    finish(doc)
}

/// `error.svg`.
pub fn error_plot(an: &Analysis) -> String {
    let d = &an.design;
    let c = &an.error_curves;
    let hips: Vec<f64> = c.hip_rad.iter().map(|h| h.to_degrees()).collect();
    let errs = c.error_rad.clone().map(|v| v.into_iter().map(f64::to_degrees).collect::<Vec<_>>());
    let mus = c.mu_rad.clone().map(|v| v.into_iter().map(f64::to_degrees).collect::<Vec<_>>());
    let bound = d.linkage.max_error_rad.to_degrees();
    let mu_lo = d.linkage.min_transmission_rad.to_degrees();
    let emax = errs.iter().flatten().fold(bound, |a, x| a.max(x.abs())) * 1.1;
    let named = |v: &[Vec<f64>; 3], suffix: &str| -> Vec<(String, Vec<f64>)> {
        crate::kinematics::FOURBARS
            .iter()
            .zip(v)
            .map(|(s, v)| (format!("{}{suffix}", s.label), v.clone()))
            .collect()
    };
    // The postures on the hip axis: where the gear model is met exactly.
    let mut vlines = vec![(d.gear.crouch.hip_rad.to_degrees(), "crouch".to_string())];
    if let Some(st) = d.stand {
        vlines.push((st.hip_rad.to_degrees(), "stand".to_string()));
    }
    vlines.push((d.gear.extended.hip_rad.to_degrees(), "extended".to_string()));
    let panels = [
        crate::plot::Panel {
            title: "joint error against the gear model (°)".into(),
            series: named(&errs, ""),
            bounds: Some((vec![-bound, bound], format!("±max_error {bound:.1}°"))),
            y_range: Some((-emax, emax)),
            vlines: vlines.clone(),
            ..Default::default()
        },
        crate::plot::Panel {
            title: "transmission angle μ (°)".into(),
            series: named(&mus, " four-bar"),
            bounds: Some((vec![mu_lo, 180.0 - mu_lo], format!("{mu_lo:.0}°…{:.0}°", 180.0 - mu_lo))),
            y_range: Some((0.0, 180.0)),
            vlines,
            ..Default::default()
        },
    ];
    let (hmin, hmax) = (
        d.gear.crouch.hip_rad.to_degrees().min(d.gear.extended.hip_rad.to_degrees()),
        d.gear.crouch.hip_rad.to_degrees().max(d.gear.extended.hip_rad.to_degrees()),
    );
    // A little room either side so the crouch and extended lines are seen.
    let pad = 0.02 * (hmax - hmin).max(1.0);
    let w_mm = 190.0;
    let (g, h) =
        crate::plot::panels(&hips, (hmin - pad, hmax + pad), "hip angle (°)", &panels, w_mm, 26.0, 80.0);
    let doc = document(w_mm, h + 26.0).add(g).add(text(
        10.0,
        9.0,
        3.2,
        format!("{}: the linkage against its gear model over the stroke", d.name),
    ));
    finish(doc)
}

#[cfg(test)]
mod document_tests {
    use svg::Document;
    use svg::node::element::{Circle, Group, Line, Text, Title};
    use svg::node::{Comment, Text as TextNode};

    /// The `svg` crate's own text of a document (its `Display`) is what
    /// [`super::document_text`] must write: every escape of an attribute, bare text in
    /// a text element and beside elements, comments, empty and nested elements.
    #[test]
    fn a_documents_text_is_the_svg_crates() {
        let doc = Document::new()
            .set("viewBox", (0, 0, 10.5, 20))
            .set("data-key", "the robot's \"weight\" & <mass>")
            .add(Comment::new("a comment"))
            .add(Title::new("a title & <more>"))
            .add(
                Group::new()
                    .set("class", "series")
                    .add(Line::new().set("x1", 0.25).set("y1", -1e-7).set("x2", 3).set("y2", 4))
                    .add(Circle::new())
                    .add(TextNode::new("bare text & <b>"))
                    .add(Group::new().add(Group::new())),
            )
            .add(Text::new("text in a bareable element").set("x", 1).add(TextNode::new(" and more")))
            .add(TextNode::new("last"));
        assert_eq!(super::document_text(&doc), doc.to_string());
    }
}
