//! The drawings, in millimetres at 1:1 (SPEC §8), made with the svg crate.
//!
//! - [`assembly`]: crouch, stand and extended overlaid, ground line, Cg marks, the
//!   contact span, a scale bar and a title block.
//! - [`parts`]: every part laid out without overlap: outlines, hole centres and
//!   diameters, centre-to-centre dimensions, names and quantities. Each part is a
//!   `<g class="part" id="part-NAME">` carrying `data-bbox` (x y w h, mm); each hole is
//!   a `<circle class="hole">`.
//! - [`construction`]: the two-position construction of each four-bar in its frame.
//! - [`error_plot`]: each joint's error against hip angle with the bound, and each
//!   four-bar's transmission angle on a second panel.
//!
//! Nothing in a drawing depends on the date or the machine, so two runs give the same bytes.

use crate::frames::{crouch_pose, frame};
use crate::leg::Joint;
use crate::pipeline::Analysis;
use crate::topology::{CHAIN, FOURBARS, Rigid, WorldPose};
use nalgebra::{Point2, Vector2};
use svg::Document;
use svg::node::element::path::Data;
use svg::node::element::{Circle, Group, Line, Path, Rectangle};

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

fn document(w_mm: f64, h_mm: f64) -> Document {
    Document::new()
        .set("width", format!("{}mm", f(w_mm)))
        .set("height", format!("{}mm", f(h_mm)))
        .set("viewBox", (0, 0, f(w_mm), f(h_mm)))
        .add(Rectangle::new().set("width", "100%").set("height", "100%").set("fill", "white"))
}

fn finish(doc: Document) -> String {
    let mut s = doc.to_string();
    s.push('\n');
    s
}

/// Maps the leg frame (m, z up) to the sheet (mm, y down).
#[derive(Clone, Copy)]
struct Sheet {
    x0_mm: f64,
    z_top_mm: f64,
    margin_mm: f64,
}

impl Sheet {
    fn p(&self, p: Point2<f64>) -> (f64, f64) {
        (p.x * 1e3 - self.x0_mm + self.margin_mm, self.z_top_mm - p.y * 1e3 + self.margin_mm)
    }
}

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

/// `assembly.svg`.
pub fn assembly(an: &Analysis) -> String {
    let d = &an.design;
    let l = &an.linkage;
    let mut poses: Vec<(&str, &str, WorldPose)> = Vec::new();
    let mut add = |name: &'static str, color: &'static str, hip: f64| {
        if let Some(st) = l.solve(hip) {
            poses.push((name, color, l.pose_world(&st)));
        }
    };
    add("crouch", "#1f77b4", d.gear.crouch.hip_rad);
    if let Some(s) = d.stand {
        add("stand", "#2ca02c", s.hip_rad);
    }
    add("extended", "#d62728", d.gear.extended.hip_rad);
    let (bl, bh) = (d.body.length_m * 1e3 / 2.0, d.body.height_m * 1e3 / 2.0);
    let mut xs = vec![-d.segments.heel_m * 1e3, d.segments.toe_m * 1e3];
    let mut zs = vec![0.0];
    for (_, _, w) in &poses {
        for p in pose_points(w) {
            xs.push(p.x * 1e3);
            zs.push(p.y * 1e3);
        }
        // The outline turns with the body: frame it by its larger semi-axis every way.
        let r = bl.max(bh);
        xs.push(w.leg.cg.x * 1e3 - r);
        xs.push(w.leg.cg.x * 1e3 + r);
        zs.push(w.leg.cg.y * 1e3 + r);
        zs.push(w.leg.cg.y * 1e3 - r);
    }
    let (xmin, xmax) = xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &x| (a.0.min(x), a.1.max(x)));
    let (zmin, zmax) = zs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &x| (a.0.min(x), a.1.max(x)));
    let m = 15.0;
    let title_h = 28.0;
    let sheet = Sheet { x0_mm: xmin, z_top_mm: zmax, margin_mm: m };
    let (w_mm, h_mm) = (xmax - xmin + 2.0 * m + 60.0, zmax - zmin + 2.0 * m + title_h + 10.0);
    let mut doc = document(w_mm, h_mm);
    // Ground and contact span.
    let g0 = sheet.p(Point2::new(xmin * 1e-3 - 0.01, -d.fabrication.link_width_m / 2.0));
    let g1 = sheet.p(Point2::new(xmax * 1e-3 + 0.01, -d.fabrication.link_width_m / 2.0));
    doc = doc.add(line(g0, g1, "#555", 0.5));
    let (h0, t0) =
        (sheet.p(Point2::new(-d.segments.heel_m, -0.006)), sheet.p(Point2::new(d.segments.toe_m, -0.006)));
    doc = doc.add(line(h0, t0, "#000", 0.4).set("stroke-dasharray", "2 1")).add(text(
        h0.0,
        h0.1 + 4.5,
        3.0,
        format!("contact span {:.1} mm", (d.segments.toe_m + d.segments.heel_m) * 1e3),
    ));
    let w = d.fabrication.link_width_m * 1e3;
    for (name, color, pw) in &poses {
        let mut grp = Group::new().set("id", format!("posture-{name}")).set("opacity", 0.8);
        let lp = &pw.leg;
        // Body outline about the Cg.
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
        let toe_back = Point2::new(-d.segments.heel_m, 0.0);
        for (a, b) in [
            (toe_back, lp.toe_tip),
            (lp.tmt, lp.ankle),
            (lp.ankle, lp.knee),
            (lp.knee, lp.hip),
            (lp.hip, lp.cg),
        ] {
            grp = grp.add(line(sheet.p(a), sheet.p(b), color, w).set("stroke-opacity", 0.35));
        }
        for p in &pw.pins {
            for (a, b) in [(p.o_in, p.a), (p.a, p.b), (p.o_out, p.b)] {
                grp = grp.add(line(sheet.p(a), sheet.p(b), color, 0.8));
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
        // Cg mark: a circle with a cross.
        grp = grp
            .add(circle(c, 2.0, "#000", "none", 0.3))
            .add(line((c.0 - 2.5, c.1), (c.0 + 2.5, c.1), "#000", 0.25))
            .add(line((c.0, c.1 - 2.5), (c.0, c.1 + 2.5), "#000", 0.25));
        doc = doc.add(grp);
    }
    // Legend.
    let lx = w_mm - 55.0;
    for (i, (name, color, pw)) in poses.iter().enumerate() {
        let y = m + 6.0 * i as f64;
        doc = doc.add(line((lx, y), (lx + 8.0, y), color, 1.5)).add(text(
            lx + 10.0,
            y + 1.2,
            3.0,
            format!("{name}: Cg x {:.1} mm", pw.leg.cg.x * 1e3),
        ));
    }
    // Scale bar: 50 mm.
    let sy = h_mm - title_h - 4.0;
    doc = doc
        .add(line((m, sy), (m + 50.0, sy), "#000", 0.6).set("stroke-linecap", "butt"))
        .add(line((m, sy - 1.5), (m, sy + 1.5), "#000", 0.4))
        .add(line((m + 50.0, sy - 1.5), (m + 50.0, sy + 1.5), "#000", 0.4))
        .add(text(m + 18.0, sy - 2.0, 3.0, "50 mm"));
    doc = title_block(
        doc,
        w_mm,
        h_mm,
        &format!("{}: assembly, crouch / stand / extended", d.name),
        "scale 1:1, mm; x forward, z up, origin at the Tmt joint",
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

/// A part to cut: bars between holes, in its own frame (mm).
struct PartDraw {
    name: String,
    bars: Vec<(Vector2<f64>, Vector2<f64>)>,
    holes: Vec<(String, Vector2<f64>)>,
    marks: Vec<(String, Vector2<f64>)>,
}

fn rigid_parts(an: &Analysis, w: &WorldPose) -> Vec<PartDraw> {
    let layout = &an.takeoff.layout;
    let mut out = Vec::new();
    // Every rigid body but the body itself is cut as its own part; the body's is the bracket.
    let groups: Vec<(Rigid, String)> = CHAIN
        .iter()
        .map(|r| (*r, if *r == Rigid::Body { "body_bracket".to_string() } else { r.name() }))
        .chain(FOURBARS.iter().map(|s| (Rigid::Coupler(s.name), Rigid::Coupler(s.name).name())))
        .collect();
    for (r, name) in groups {
        let fr = frame(r, w);
        let mut pd = PartDraw { name, bars: vec![], holes: vec![], marks: vec![] };
        for p in layout.of(r).filter(|p| !p.is_body()) {
            let (a, b) = (fr.local(p.a.at(w, layout.heel_m)) * 1e3, fr.local(p.b.at(w, layout.heel_m)) * 1e3);
            pd.bars.push((a, b));
            for (anc, pt) in [(p.a, a), (p.b, b)] {
                if let Some(h) = anc.hole_name()
                    && !pd.holes.iter().any(|(n, _)| *n == h)
                {
                    pd.holes.push((h, pt));
                }
            }
        }
        if r == Rigid::Body {
            // The bracket: hip to the Cg mark along the body line, and the knee horn.
            let cg = fr.local(w.leg.cg) * 1e3;
            pd.bars.push((Vector2::zeros(), cg));
            pd.marks.push(("Cg".into(), cg));
            if !pd.holes.iter().any(|(n, _)| n == "hip") {
                pd.holes.insert(0, ("hip".into(), Vector2::zeros()));
            }
        }
        if r == Rigid::Toe {
            pd.marks.push(("toe tip".into(), Vector2::new(an.design.segments.toe_m * 1e3, 0.0)));
        }
        out.push(pd);
    }
    out
}

/// `parts.svg`.
pub fn parts(an: &Analysis) -> String {
    let d = &an.design;
    let Some(w) = crouch_pose(&an.linkage) else { return finish(document(10.0, 10.0)) };
    let lw = d.fabrication.link_width_m * 1e3;
    let hole_d = d.fabrication.pin_diameter_m * 1e3;
    let parts = rigid_parts(an, &w);
    // Shelf packing in rows of at most 420 mm, 12 mm apart, each part with room for its labels.
    let (sheet_w, gap, label_h) = (420.0, 12.0, 14.0);
    let (mut x, mut y, mut row_h) = (gap, gap + 12.0, 0.0_f64);
    let mut placed = Vec::new();
    for p in &parts {
        let (mut lo, mut hi) =
            (Vector2::new(f64::INFINITY, f64::INFINITY), Vector2::new(f64::NEG_INFINITY, f64::NEG_INFINITY));
        for (a, b) in &p.bars {
            for q in [a, b] {
                lo = lo.inf(q);
                hi = hi.sup(q);
            }
        }
        let r = lw / 2.0;
        let (bw, bh) = (hi.x - lo.x + 2.0 * r, hi.y - lo.y + 2.0 * r + label_h);
        if x + bw > sheet_w && x > gap {
            x = gap;
            y += row_h + gap;
            row_h = 0.0;
        }
        // Part frame (u, v up) → sheet: u − lo.x + r + x, (hi.y + r − v) + y.
        placed.push((x - lo.x + r, y + hi.y + r, (x, y, bw, bh)));
        x += bw + gap;
        row_h = row_h.max(bh);
    }
    let h_total = y + row_h + gap + 30.0;
    let mut doc = document(sheet_w + gap, h_total).add(text(
        gap,
        gap,
        5.0,
        format!(
            "{}: parts at 1:1 (print at 100 %) - plate {:.1} mm, links {:.1} mm wide, holes Ø{:.2} mm",
            d.name,
            d.fabrication.thickness_m * 1e3,
            lw,
            hole_d
        ),
    ));
    for (p, (ox, oy, bbox)) in parts.iter().zip(&placed) {
        let to = |v: &Vector2<f64>| (ox + v.x, oy - v.y);
        let mut g = Group::new()
            .set("class", "part")
            .set("id", format!("part-{}", p.name))
            .set("data-bbox", format!("{} {} {} {}", f(bbox.0), f(bbox.1), f(bbox.2), f(bbox.3)));
        // Outline: the union of the bars' capsules, drawn as filled round-capped strokes
        // under a thin cut line.
        for (a, b) in &p.bars {
            g = g.add(line(to(a), to(b), "#dde6f0", lw));
        }
        for (a, b) in &p.bars {
            g = g.add(capsule_outline(to(a), to(b), lw / 2.0));
        }
        for (name, h) in &p.holes {
            let c = to(h);
            g = g
                .add(
                    circle(c, hole_d / 2.0, "#000", "white", 0.2)
                        .set("class", "hole")
                        .set("data-name", name.clone()),
                )
                .add(line((c.0 - 1.2, c.1), (c.0 + 1.2, c.1), "#000", 0.1))
                .add(line((c.0, c.1 - 1.2), (c.0, c.1 + 1.2), "#000", 0.1));
        }
        for (name, mk) in &p.marks {
            let c = to(mk);
            g = g.add(text(c.0 + 1.0, c.1 - 1.0, 2.2, format!("+ {name}")));
        }
        // Centre-to-centre dimensions of each bar between two holes, below the part.
        let mut dims = Vec::new();
        for (a, b) in &p.bars {
            let ha = p.holes.iter().find(|(_, h)| (h - a).norm() < 1e-9);
            let hb = p.holes.iter().find(|(_, h)| (h - b).norm() < 1e-9);
            if let (Some((na, _)), Some((nb, _))) = (ha, hb) {
                dims.push(format!("{na}-{nb} {:.2}", (b - a).norm()));
                let (pa, pb) = (to(a), to(b));
                let mid = ((pa.0 + pb.0) / 2.0, (pa.1 + pb.1) / 2.0);
                g = g.add(line(pa, pb, "#c33", 0.15).set("stroke-dasharray", "1 0.6")).add(
                    text(mid.0 + 1.0, mid.1 - 1.0, 2.2, format!("{:.2}", (b - a).norm())).set("fill", "#c33"),
                );
            }
        }
        let ty = bbox.1 + bbox.3 - 9.0;
        g = g.add(text(bbox.0, ty, 3.2, format!("{} - qty 1", p.name))).add(text(
            bbox.0,
            ty + 4.0,
            2.4,
            format!("holes Ø{hole_d:.2}: {}", dims.join(", ")),
        ));
        doc = doc.add(g);
    }
    doc = title_block(
        doc,
        sheet_w + gap,
        h_total,
        &format!("{}: parts", d.name),
        "scale 1:1, mm; centre-to-centre dimensions in red",
    );
    finish(doc)
}

/// The outline of a capsule of radius r about segment a–b on the sheet.
fn capsule_outline(a: (f64, f64), b: (f64, f64), r: f64) -> Path {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len = (dx * dx + dy * dy).sqrt().max(1e-9);
    let (nx, ny) = (-dy / len * r, dx / len * r);
    let data = Data::new()
        .move_to((f(a.0 + nx), f(a.1 + ny)))
        .line_to((f(b.0 + nx), f(b.1 + ny)))
        .elliptical_arc_to((f(r), f(r), 0, 0, 0, f(b.0 - nx), f(b.1 - ny)))
        .line_to((f(a.0 - nx), f(a.1 - ny)))
        .elliptical_arc_to((f(r), f(r), 0, 0, 0, f(a.0 + nx), f(a.1 + ny)))
        .close();
    Path::new().set("d", data).set("fill", "none").set("stroke", "#000").set("stroke-width", 0.2)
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
    let m = 18.0;
    let widths: Vec<f64> = panels.iter().map(|(_, _, lo, hi)| (hi.x - lo.x) * 1e3 + 2.0 * m).collect();
    let height = panels.iter().map(|(_, _, lo, hi)| (hi.y - lo.y) * 1e3).fold(0.0, f64::max) + 2.0 * m + 50.0;
    let total_w: f64 = widths.iter().sum::<f64>().max(160.0);
    let mut doc = document(total_w, height);
    let mut x_off = 0.0;
    for ((fb, s, lo, hi), wpanel) in panels.iter().zip(&widths) {
        let sheet = Sheet { x0_mm: lo.x * 1e3 - x_off, z_top_mm: hi.y * 1e3, margin_mm: m };
        let c = &s.construction;
        let p = |q: Point2<f64>| sheet.p(q);
        let (o_in, o_out) = (Point2::origin(), Point2::new(s.fourbar.d_m, 0.0));
        let clip_id = format!("clip-{}", fb.name());
        doc = doc.add(
            svg::node::element::ClipPath::new().set("id", clip_id.clone()).add(
                Rectangle::new()
                    .set("x", f(x_off))
                    .set("y", 0)
                    .set("width", f(*wpanel))
                    .set("height", f(height - 45.0)),
            ),
        );
        let mut g = Group::new().set("clip-path", format!("url(#{clip_id})"));
        // Perpendicular bisector of A₁A₂′, long enough to cross the panel.
        let span = ((hi - lo).norm() + 0.02) * 1.0;
        let (e0, e1) = (c.mid - span * c.bisector, c.mid + span * c.bisector);
        g = g
            .add(line(p(e0), p(e1), "#999", 0.3).set("stroke-dasharray", "2 1").set("class", "bisector"))
            .add(line(p(c.a1), p(c.a2_inv), "#999", 0.25).set("stroke-dasharray", "0.6 0.6"));
        // Ground link.
        g = g.add(line(p(o_in), p(o_out), "#000", 1.2));
        // The links at the crouch (solid) and extended (dashed).
        for (a, b, dash, col) in [(c.a1, c.b1, "none", "#1f77b4"), (c.a2, c.b2, "2 1", "#d62728")] {
            for (u, v) in [(o_in, a), (a, b), (o_out, b)] {
                g = g.add(line(p(u), p(v), col, 0.7).set("stroke-dasharray", dash));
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
        for (name, q) in labelled {
            let (x, y) = p(q);
            g = g.add(circle((x, y), 1.0, "#000", "white", 0.3)).add(text(x + 1.6, y - 1.6, 3.0, name));
        }
        let x0 = x_off + 4.0;
        let y0 = height - 40.0;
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
            ))
            .add(text(
                x0,
                y0 + 13.0,
                2.6,
                "blue: crouch; red dashed: extended; grey dashed: bisector of A₁A₂′",
            ));
        doc = doc.add(Group::new().set("id", format!("construction-{}", fb.name())).add(g).add(labels));
        x_off += wpanel;
    }
    finish(doc)
}

/// `error.svg`.
pub fn error_plot(an: &Analysis) -> String {
    let d = &an.design;
    let l = &an.linkage;
    let n = 400;
    let mut hips = Vec::new();
    let mut errs: [Vec<f64>; 3] = [vec![], vec![], vec![]];
    let mut mus: [Vec<f64>; 3] = [vec![], vec![], vec![]];
    for k in 0..=n {
        let h = d.gear.hip_at_fraction(k as f64 / n as f64);
        let Some(st) = l.solve(h) else { continue };
        let ideal = d.gear.posture_at(h);
        hips.push(h.to_degrees());
        for (i, j) in Joint::DRIVEN.into_iter().enumerate() {
            errs[i].push((st.posture.get(j) - ideal.get(j)).to_degrees());
            mus[i].push(st.fourbars[i].mu_rad.to_degrees());
        }
    }
    let bound = d.linkage.max_error_rad.to_degrees();
    let mu_lo = d.linkage.min_transmission_rad.to_degrees();
    let emax = errs.iter().flatten().fold(bound, |a, x| a.max(x.abs())) * 1.1;
    let named = |v: &[Vec<f64>; 3], suffix: &str| -> Vec<(String, Vec<f64>)> {
        crate::topology::FOURBARS
            .iter()
            .zip(v)
            .map(|(s, v)| (format!("{}{suffix}", s.label), v.clone()))
            .collect()
    };
    let panels = [
        crate::plot::Panel {
            title: "joint error vs gear model (°)".into(),
            series: named(&errs, ""),
            bounds: Some((vec![-bound, bound], format!("±max_error {bound:.1}°"))),
            y_range: Some((-emax, emax)),
            marks: vec![],
        },
        crate::plot::Panel {
            title: "transmission angle μ (°)".into(),
            series: named(&mus, " four-bar"),
            bounds: Some((vec![mu_lo, 180.0 - mu_lo], format!("{mu_lo:.0}°…{:.0}°", 180.0 - mu_lo))),
            y_range: Some((0.0, 180.0)),
            marks: vec![],
        },
    ];
    let (hmin, hmax) = (
        d.gear.crouch.hip_rad.to_degrees().min(d.gear.extended.hip_rad.to_degrees()),
        d.gear.crouch.hip_rad.to_degrees().max(d.gear.extended.hip_rad.to_degrees()),
    );
    let w_mm = 215.0;
    let (g, h) = crate::plot::panels(&hips, (hmin, hmax), "hip angle (°)", &panels, w_mm, 22.0, 80.0);
    let doc = document(w_mm, h + 32.0).add(g).add(text(
        22.0,
        h + 26.0,
        2.6,
        format!("{}: the linkage against its gear model over the stroke", d.name),
    ));
    finish(doc)
}

/// `jump.svg`: the simulated take-off of the linkage with every part's mass (thesis Figs.
/// 5.22, 5.27): snapshots of the leg from the release to lift-off with the system Cg's
/// path, the contact points and the lift-off velocity, then the Cg speed and the contact
/// forces against time.
pub fn jump(an: &Analysis) -> String {
    use crate::jump::{Model, Sample, world_bars};
    let d = &an.design;
    let Some(run) = &an.jump.linkage_massed else {
        return finish(document(120.0, 20.0).add(text(5.0, 12.0, 4.0, "no simulated take-off: no spring")));
    };
    let j = &run.jump;
    let parts = crate::parts::Parts::for_linkage(d, an.linkage.link_lengths());
    let model = Model::Linkage(&an.linkage);
    let samples = &j.samples;
    if samples.is_empty() {
        return finish(document(120.0, 20.0).add(text(5.0, 12.0, 4.0, "no samples")));
    }
    // Snapshot times: the start of the hold, the release, the extension in quarters, lift-off.
    let t_end = samples.last().map_or(0.0, |s| s.t_s);
    let mut times = vec![samples[0].t_s];
    if j.delay_s > 0.0 {
        times.push(0.0);
    }
    for f in [0.25, 0.5, 0.75, 1.0] {
        times.push(f * t_end.max(0.0));
    }
    times.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let at = |t: f64| -> &Sample {
        samples.iter().min_by(|a, b| (a.t_s - t).abs().total_cmp(&(b.t_s - t).abs())).unwrap_or(&samples[0])
    };
    // The frame every cell shares: everything any snapshot reaches, at 1:2.
    let scale = 0.5;
    let (mut lo, mut hi) =
        (Vector2::new(f64::INFINITY, 0.0), Vector2::new(f64::NEG_INFINITY, f64::NEG_INFINITY));
    for t in &times {
        if let Some(bars) = world_bars(d, model, &parts, at(*t)) {
            for (_, a, b) in bars {
                lo = lo.inf(&a).inf(&b);
                hi = hi.sup(&a).sup(&b);
            }
        }
    }
    let pad = 0.01;
    let (lo, hi) = (lo - Vector2::new(pad, 0.0), hi + Vector2::new(pad, pad));
    // One frame, the snapshots overlaid from the first (faint) to lift-off (bold), as in
    // thesis Fig. 5.22; the legend gives each one's time and phase.
    let m = 12.0;
    let legend_w = 62.0;
    let frame_w = (hi.x - lo.x) * 1e3 * scale;
    let frame_h = (hi.y - lo.y.min(0.0)) * 1e3 * scale;
    let w_mm = (m * 2.0 + frame_w + legend_w).max(240.0);
    let colors = ["#9ecae1", "#6baed6", "#4292c6", "#2171b5", "#08519c", "#08306b"];
    let top = 22.0;
    let to = |p: Vector2<f64>| {
        (m + (p.x - lo.x) * 1e3 * scale, top + frame_h - (p.y - lo.y.min(0.0)) * 1e3 * scale)
    };
    let mut doc_parts = Group::new().set("id", "snapshots");
    doc_parts = doc_parts.add(line(to(Vector2::new(lo.x, 0.0)), to(Vector2::new(hi.x, 0.0)), "#555", 0.5));
    let mut path = Data::new();
    for (k, p) in samples.iter().enumerate() {
        let q = to(p.cg_m);
        path = if k == 0 { path.move_to((f(q.0), f(q.1))) } else { path.line_to((f(q.0), f(q.1))) };
    }
    doc_parts = doc_parts.add(
        Path::new()
            .set("d", path)
            .set("fill", "none")
            .set("stroke", "#c00")
            .set("stroke-width", 0.35)
            .set("stroke-dasharray", "1 0.6"),
    );
    let n = times.len();
    for (ci, t) in times.iter().enumerate() {
        let s = at(*t);
        let col = colors[(ci * (colors.len() - 1)) / (n - 1).max(1)];
        let mut g = Group::new().set("id", format!("snapshot-{ci}"));
        if let Some(bars) = world_bars(d, model, &parts, s) {
            for (rigid, a, b) in bars {
                let width = if matches!(rigid, Rigid::Coupler(_)) { 0.4 } else { 0.9 };
                g = g.add(line(to(a), to(b), col, width));
            }
        }
        for (x, load) in [(-d.segments.heel_m, s.forces.heel_n), (d.segments.toe_m, s.forces.tip_n)] {
            let p = s.toe_xz_m + nalgebra::Rotation2::new(s.tilt_rad) * Vector2::new(x, 0.0);
            let fill = if load > 1e-6 { "#000" } else { "white" };
            g = g.add(circle(to(p), 0.9, "#000", fill, 0.25));
        }
        g = g.add(circle(to(s.cg_m), 1.2, col, "white", 0.4));
        if ci + 1 == n && j.ending == crate::jump::Ending::LiftOff {
            // The lift-off velocity, 10 mm per m/s on the sheet.
            let c = to(s.cg_m);
            let v = j.v_mps;
            let tip = (c.0 + v.x * 10.0, c.1 - v.y * 10.0);
            g = g.add(line(c, tip, "#c00", 0.6));
        }
        let phase = j.phases.get(s.phase).map_or("", |p| p.0.as_str());
        let ly = top + 4.0 + 5.0 * ci as f64;
        let lx = m + frame_w + 6.0;
        g = g.add(line((lx, ly), (lx + 6.0, ly), col, 1.2)).add(text(
            lx + 8.0,
            ly + 1.0,
            2.6,
            format!("{:+.1} ms, {phase}", s.t_s * 1e3),
        ));
        doc_parts = doc_parts.add(g);
    }
    let lx = m + frame_w + 6.0;
    if j.ending == crate::jump::Ending::LiftOff {
        doc_parts = doc_parts.add(
            text(
                lx,
                top + 14.0 + 5.0 * n as f64,
                2.6,
                format!(
                    "lift-off: V {:.2} m/s at {:.1}°, ω {:.1} rad/s (red arrow)",
                    j.speed_mps(),
                    j.angle_deg(),
                    j.omega_radps
                ),
            )
            .set("fill", "#c00"),
        );
    }
    doc_parts = doc_parts
        .add(text(lx, top + 6.0 + 5.0 * n as f64, 2.4, "dashed red: system Cg path"))
        .add(text(lx, top + 10.0 + 5.0 * n as f64, 2.4, "dots: heel, toe tip (filled: on the ground)"));
    let cell_h = frame_h;
    // Speed and forces against time.
    let ts: Vec<f64> = samples.iter().map(|s| s.t_s * 1e3).collect();
    let speed: Vec<f64> = samples.iter().map(|s| s.cg_v_mps.norm()).collect();
    let series = |f: fn(&Sample) -> f64| samples.iter().map(f).collect::<Vec<f64>>();
    let panels = [
        crate::plot::Panel {
            title: "system Cg speed (m/s)".into(),
            series: vec![("speed".into(), speed)],
            ..Default::default()
        },
        crate::plot::Panel {
            title: "contact forces (N)".into(),
            series: vec![
                ("heel normal".into(), series(|s| s.forces.heel_n)),
                ("heel tangential".into(), series(|s| s.forces.heel_t)),
                ("toe tip normal".into(), series(|s| s.forces.tip_n)),
                ("toe tip tangential".into(), series(|s| s.forces.tip_t)),
            ],
            ..Default::default()
        },
    ];
    let t_lo = ts.first().copied().unwrap_or(0.0);
    let t_hi = ts.last().copied().unwrap_or(1.0);
    let plot_top = top + cell_h + 18.0;
    let (pg, ph) = crate::plot::panels(
        &ts,
        (t_lo, t_hi),
        "time from the release of the hip (ms)",
        &panels,
        w_mm.clamp(200.0, 240.0),
        plot_top,
        45.0,
    );
    let h_mm = plot_top + ph + 14.0;
    let title = format!(
        "{}: simulated take-off, linkage with every part's mass (hold {:.3} s, friction {:.2}), scale 1:2",
        d.name,
        run.solved_delay_s.unwrap_or(j.delay_s),
        d.jump.friction
    );
    finish(document(w_mm.max(240.0), h_mm).add(text(m, 10.0, 3.2, title)).add(doc_parts).add(pg))
}
