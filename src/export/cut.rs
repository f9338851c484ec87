//! Cut-ready parts: one closed outer contour per part, its holes, its dimensions, and
//! the parts nested onto stock sheets. The DXF and the parts drawing are both made from
//! [`Fabrication`].
//!
//! - **A part** is one plate of the stack ([`crate::stack`]), named by its body and layer
//!   (`shin.L+2`): the parts of one rigid body cut in one layer, the segment bar
//!   included (the body bracket: the hip → Cg strut and the horns in its layer).
//! - **Outline.** The union of its arms' capsules (`link_width` wide about each
//!   pin-to-pin line), computed exactly with arcs by cavalier_contours, then offset
//!   outward by half the `kerf`: the very shapes the interference check and the collision
//!   model use. It is one closed polyline of lines and arcs (bulges).
//! - **Fixing holes.** The body bracket's mounting holes and the rivet of a toe cut in
//!   two plates ([`crate::stack::Fixing`]), the pins' diameter.
//! - **Holes.** Ø = pin_diameter + pin_fit − kerf (the cutter's beam takes half the kerf on
//!   each side), at the pin centres.
//! - **Dimensions.** Every hole-to-hole distance, the angle between two arms at every
//!   hole they share, the toe tip from the Tmt and the Cg from the hip.
//! - **Nesting.** Each part turned so that its bounding box is smallest, then its block
//!   (the part's box with its label block under it) packed by MaxRects onto as many
//!   sheets as needed, in three orders (tallest, widest, largest first; the plan with the
//!   fewest sheets wins). A part larger than the stock gets a sheet of its own, as large
//!   as it needs, and its drawing says so. [`SHEET_MARGIN_MM`] from the sheet's edges and
//!   [`FOOTER_MM`] for the title block at its foot, [`PART_GAP_MM`] between blocks. Hole names are placed next to their holes where they cross no
//!   outline and no other label.
//!
//! Entry point: [`fabrication`].

use crate::design::Design;
use crate::frames::{crouch_pose, frame};
use crate::kinematics::{Anchor, Rigid, WorldPose};
use crate::pipeline::Analysis;
use cavalier_contours::polyline::{BooleanOp, PlineSource, PlineSourceMut, Polyline};
use nalgebra::{Rotation2, Vector2};

/// Distance from the sheet's edges to any part or label, mm (at least the 5 mm most
/// printers cannot print into).
pub const SHEET_MARGIN_MM: f64 = 6.0;
/// The band along the sheet's bottom edge that holds its title block (the design, the
/// material, the verdict, the print note and a 100 mm check bar), mm: no part goes there.
pub const FOOTER_MM: f64 = 16.0;
/// Least distance between two parts' blocks, mm.
pub const PART_GAP_MM: f64 = 5.0;
/// Padding of a part's box over its 3° chords, mm (more than their sagitta for arcs of
/// radius up to 25 mm).
pub const BOX_PAD_MM: f64 = 0.02;
/// Height of engraved text, mm.
pub const TEXT_MM: f64 = 2.5;
/// Line pitch of a label block, mm.
pub const LINE_MM: f64 = 3.6;
/// Width of a character of engraved text, as a multiple of its height (a safe bound for
/// the sans-serif fonts that render the drawings).
pub const CHAR_W: f64 = 0.62;

/// A hole of a part.
#[derive(Debug, Clone, PartialEq)]
pub struct Hole {
    /// Its name (`knee`, `ankle A`, …).
    pub name: String,
    /// Centre in the part's frame, mm.
    pub centre_mm: Vector2<f64>,
    /// Diameter as cut (pin + fit − kerf), mm.
    pub diameter_mm: f64,
}

/// A dimension of a part.
#[derive(Debug, Clone, PartialEq)]
pub enum Dimension {
    /// Centre-to-centre between two holes, or a hole and a mark, mm.
    Distance {
        /// From.
        a: String,
        /// To.
        b: String,
        /// The distance, mm.
        mm: f64,
    },
    /// The angle between two arms at a hole, degrees.
    Angle {
        /// The hole the arms meet at.
        at: String,
        /// One arm's far end.
        a: String,
        /// The other's.
        b: String,
        /// The angle, degrees.
        deg: f64,
    },
}

impl Dimension {
    /// Its text in a label block.
    pub fn text(&self) -> String {
        match self {
            Dimension::Distance { a, b, mm } => format!("{a} to {b} {mm:.2}"),
            Dimension::Angle { at, a, b, deg } => format!("angle {a}, {at}, {b} {deg:.1}°"),
        }
    }
}

/// One part to cut, in its own frame (mm, y up).
#[derive(Debug, Clone)]
pub struct CutPart {
    /// Its name.
    pub name: String,
    /// The cut contour: closed, counter-clockwise, kerf applied.
    pub outline: Polyline<f64>,
    /// The contour as designed (no kerf).
    pub nominal: Polyline<f64>,
    /// Its holes.
    pub holes: Vec<Hole>,
    /// Points marked but not cut (`Cg`, `toe tip`).
    pub marks: Vec<(String, Vector2<f64>)>,
    /// The arms' pin-to-pin lines (for the drawing's centre lines).
    pub arms: Vec<(Vector2<f64>, Vector2<f64>)>,
    /// Every dimension.
    pub dims: Vec<Dimension>,
    /// Its name engraved inside its own contour (and, where its holes are not in one
    /// line, an orientation mark after it); `None` where no arm has room for it.
    pub engraving: Option<Engraving>,
}

/// A part's name engraved on it, in the part's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Engraving {
    /// The text (the part's name).
    pub text: String,
    /// The lower-left corner of the text, mm.
    pub at_mm: Vector2<f64>,
    /// The text's direction, rad from the part's x.
    pub angle_rad: f64,
    /// Its height, mm.
    pub height_mm: f64,
    /// An orientation mark after the name: a right triangle (its corners, mm), which
    /// reads the other way round on a part fitted mirrored. `None` for a part whose holes
    /// are in one line (it fits either way).
    pub mark: Option<[Vector2<f64>; 3]>,
}

/// The corners of a text's box (lower-left `at`, direction `u`), counter-clockwise.
fn text_corners(at: Vector2<f64>, u: Vector2<f64>, w: f64, h: f64) -> [Vector2<f64>; 4] {
    let n = Vector2::new(-u.y, u.x);
    [at, at + u * w, at + u * w + n * h, at + n * h]
}

/// Where a part's name goes: centred on its longest arm that has room for it, reading
/// left to right, inside the contour and clear of every hole by 0.5 mm; at most
/// [`TEXT_MM`] high and at least 1.5 mm.
fn engraving(
    name: &str,
    nominal: &Polyline<f64>,
    arms: &[(Vector2<f64>, Vector2<f64>)],
    holes: &[(String, Vector2<f64>)],
    hole_d: f64,
    link_width: f64,
) -> Option<Engraving> {
    let poly = polygon(nominal, 3f64.to_radians());
    let mut order: Vec<&(Vector2<f64>, Vector2<f64>)> = arms.iter().collect();
    order.sort_by(|a, b| (b.1 - b.0).norm().total_cmp(&(a.1 - a.0).norm()));
    let asymmetric = holes.len() >= 3 && {
        let (a, b) = (holes[0].1, holes[1].1);
        holes[2..].iter().any(|(_, c)| ((b - a).perp(&(c - a))).abs() > 1e-3 * (b - a).norm().max(1.0))
    };
    let clear = |pts: &[Vector2<f64>]| {
        pts.iter().all(|q| inside(&poly, *q))
            && holes.iter().all(|(_, c)| segment_box_distance(*c, pts) > hole_d / 2.0 + 0.5)
    };
    for (a, b) in order {
        let len = (b - a).norm();
        if len < 1e-9 {
            continue;
        }
        let mut u = (b - a) / len;
        if u.x < -1e-12 || (u.x.abs() <= 1e-12 && u.y < 0.0) {
            u = -u;
        }
        let n = Vector2::new(-u.y, u.x);
        let mid = (a + b) / 2.0;
        let mut h = TEXT_MM.min(0.6 * link_width);
        while h >= 1.5 - 1e-9 {
            let w = text_width(name, h);
            let mark_w = if asymmetric { h * 1.4 } else { 0.0 };
            let at = mid - u * ((w + mark_w) / 2.0) - n * (h / 2.0);
            let corners = text_corners(at, u, w + mark_w, h);
            if clear(&corners) {
                let mark = asymmetric.then(|| {
                    let o = at + u * (w + 0.4 * h);
                    [o, o + u * (h * 0.9), o + n * h]
                });
                return Some(Engraving {
                    text: name.to_string(),
                    at_mm: at,
                    angle_rad: u.y.atan2(u.x),
                    height_mm: h,
                    mark,
                });
            }
            h -= 0.25;
        }
    }
    None
}

/// The least distance from a point to a convex quadrilateral's edges, or 0 inside it.
fn segment_box_distance(c: Vector2<f64>, quad: &[Vector2<f64>]) -> f64 {
    if inside(quad, c) {
        return 0.0;
    }
    (0..quad.len())
        .map(|i| {
            let (a, b) = (quad[i], quad[(i + 1) % quad.len()]);
            let t = ((c - a).dot(&(b - a)) / (b - a).norm_squared()).clamp(0.0, 1.0);
            (a + (b - a) * t - c).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

/// A part placed on a sheet: sheet point = R(angle) · part point + offset.
#[derive(Debug, Clone, PartialEq)]
pub struct Placed {
    /// Index into [`Fabrication::parts`].
    pub part: usize,
    /// Its turn, rad.
    pub angle_rad: f64,
    /// Its offset, mm.
    pub offset_mm: Vector2<f64>,
    /// Its outline's box on the sheet: (x, y, w, h), mm, y up from the sheet's corner.
    pub outline_box: (f64, f64, f64, f64),
    /// Its label block's box.
    pub block_box: (f64, f64, f64, f64),
}

/// A line of engraved text on a sheet.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// The text.
    pub text: String,
    /// Its lower-left corner on the sheet, mm (y up).
    pub at_mm: Vector2<f64>,
    /// Its height, mm.
    pub height_mm: f64,
}

impl Label {
    /// Its box (x, y, w, h), mm: the text's advance at [`CHAR_W`] and its height.
    pub fn bbox(&self) -> (f64, f64, f64, f64) {
        (self.at_mm.x, self.at_mm.y, text_width(&self.text, self.height_mm), self.height_mm)
    }
}

/// One stock sheet with its parts and labels.
#[derive(Debug, Clone)]
pub struct SheetLayout {
    /// Its size, mm: the stock's, or larger for a part that does not fit the stock.
    pub size_mm: (f64, f64),
    /// The part that needs this larger sheet, when that is why it is larger.
    pub oversize: Option<String>,
    /// The parts on it.
    pub placed: Vec<Placed>,
    /// Its engraved text.
    pub labels: Vec<Label>,
}

/// The parts, nested.
#[derive(Debug, Clone)]
pub struct Fabrication {
    /// Every part.
    pub parts: Vec<CutPart>,
    /// The sheets, in order.
    pub sheets: Vec<SheetLayout>,
    /// The sheet size, mm.
    pub sheet_mm: (f64, f64),
    /// The sheet's name (`A4`, …).
    pub sheet_name: String,
    /// The title block every sheet carries, one line each: the design and its material,
    /// and the verdict (`FAILS: …` for a design that breaks a check).
    pub title: Vec<String>,
}

/// The verdict line every drawing of a design carries: `FAILS: <checks>` for a design
/// that breaks a check, `None` for one that passes.
pub fn fails_line(an: &Analysis) -> Option<String> {
    let f = an.failures();
    (!f.is_empty()).then(|| {
        let mut checks: Vec<String> = Vec::new();
        for c in f.iter().map(|x| x.check()) {
            if !checks.contains(&c) {
                checks.push(c);
            }
        }
        format!("FAILS: {} (see report.md); do not build it as it is", checks.join(", "))
    })
}

/// Why the parts cannot be laid out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CutError {
    /// The linkage does not assemble at the crouch.
    #[error("the linkage does not assemble at the crouch")]
    NotAssembled,
    /// The outline could not be made one closed contour.
    #[error("part {0}: its arms do not make one closed outline")]
    Outline(String),
}

/// The width of a line of text, mm.
pub fn text_width(text: &str, height_mm: f64) -> f64 {
    text.chars().count() as f64 * CHAR_W * height_mm
}

fn capsule(a: Vector2<f64>, b: Vector2<f64>, r: f64) -> Polyline<f64> {
    let mut p = Polyline::new_closed();
    let d = b - a;
    if d.norm() < 1e-9 {
        p.add(a.x - r, a.y, 1.0);
        p.add(a.x + r, a.y, 1.0);
        return p;
    }
    let n = Vector2::new(-d.y, d.x) * (r / d.norm());
    // Counter-clockwise: the right side a → b, round b, the left side back, round a.
    p.add(a.x - n.x, a.y - n.y, 0.0);
    p.add(b.x - n.x, b.y - n.y, 1.0);
    p.add(b.x + n.x, b.y + n.y, 0.0);
    p.add(a.x + n.x, a.y + n.y, 1.0);
    p
}

/// The one closed outer contour of a union of arms' capsules, offset outward by `grow`.
fn outline_of(arms: &[(Vector2<f64>, Vector2<f64>)], r: f64, grow: f64) -> Option<Polyline<f64>> {
    // Merge each arm's capsule into the pieces it meets (arms come in any order; the
    // last ones may join pieces that were apart).
    let mut pieces: Vec<Polyline<f64>> = Vec::new();
    for (k, (a, b)) in arms.iter().enumerate() {
        // Arms that share a hole share its end circle: exactly coincident arcs are the
        // boolean's degenerate case, so each arm's radius differs from the next by 1 nm.
        let mut c = capsule(*a, *b, r * (1.0 - 1e-7 * k as f64));
        let mut rest = Vec::new();
        for q in pieces {
            let res = q.boolean(&c, BooleanOp::Or);
            if res.pos_plines.len() == 1 {
                c = res.pos_plines.into_iter().next()?.pline;
            } else {
                rest.push(q);
            }
        }
        rest.push(c);
        pieces = rest;
    }
    let [one] = pieces.as_slice() else { return None };
    let mut p = one.clone();
    if grow > 0.0 {
        let out = p.parallel_offset(-grow);
        let [o] = out.as_slice() else { return None };
        p = o.clone();
    }
    if p.area() < 0.0 {
        p.invert_direction_mut();
    }
    Some(p)
}

/// The arc from `a` to `b` of a polyline vertex with `bulge` (≠ 0): its centre, radius
/// and signed sweep (counter-clockwise positive), from bulge = tan(sweep / 4).
pub fn bulge_arc(a: Vector2<f64>, b: Vector2<f64>, bulge: f64) -> (Vector2<f64>, f64, f64) {
    let sweep = 4.0 * bulge.atan();
    let chord = b - a;
    let half = chord.norm() / 2.0;
    let radius = half / (sweep / 2.0).sin().abs();
    let perp = Vector2::new(-chord.y, chord.x) / chord.norm();
    let h = (radius * radius - half * half).max(0.0).sqrt();
    // The centre lies left of a → b for a CCW sweep under π, right beyond π.
    let sign = if (sweep > 0.0) == (sweep.abs() < std::f64::consts::PI) { 1.0 } else { -1.0 };
    ((a + b) / 2.0 + perp * (h * sign), radius, sweep)
}

/// Points along a closed polyline, arcs split into chords of at most `step_rad`.
pub fn polygon(p: &Polyline<f64>, step_rad: f64) -> Vec<Vector2<f64>> {
    let n = p.vertex_count();
    let mut out = Vec::new();
    for i in 0..n {
        let v = p.at(i);
        let w = p.at((i + 1) % n);
        let (a, b) = (Vector2::new(v.x, v.y), Vector2::new(w.x, w.y));
        out.push(a);
        if v.bulge.abs() > 1e-12 {
            let (c, radius, sweep) = bulge_arc(a, b, v.bulge);
            let a0 = (a.y - c.y).atan2(a.x - c.x);
            let k = ((sweep.abs() / step_rad).ceil() as usize).max(1);
            for j in 1..k {
                let t = a0 + sweep * j as f64 / k as f64;
                out.push(c + Vector2::new(t.cos(), t.sin()) * radius);
            }
        }
    }
    out
}

fn rotated(p: &Polyline<f64>, rot: &Rotation2<f64>, off: Vector2<f64>) -> Polyline<f64> {
    let mut q = Polyline::new_closed();
    for v in p.iter_vertexes() {
        let w = rot * Vector2::new(v.x, v.y) + off;
        q.add(w.x, w.y, v.bulge);
    }
    q
}

fn bounds(points: &[Vector2<f64>]) -> (Vector2<f64>, Vector2<f64>) {
    let mut lo = Vector2::new(f64::INFINITY, f64::INFINITY);
    let mut hi = -lo;
    for p in points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    (lo, hi)
}

/// Arms (pin-to-pin lines), holes and marks of a part, mm.
type Arms = Vec<(Vector2<f64>, Vector2<f64>)>;
/// Named points of a part, mm.
type Named = Vec<(String, Vector2<f64>)>;

/// Each plate's arms, holes and marks at the crouch, in its body's frame (mm).
fn rigid_geometry(an: &Analysis, w: &WorldPose) -> Vec<(String, Arms, Named, Named)> {
    let layout = &an.takeoff.layout;
    let mut out = Vec::new();
    for plate in &an.stack.plates {
        let fr = frame(plate.rigid, w);
        let at = |a: Anchor| fr.local(a.at(w, layout.heel_m)) * 1e3;
        let (mut arms, mut holes, mut marks): (Arms, Named, Named) = (vec![], vec![], vec![]);
        let mut hole = |name: String, pt: Vector2<f64>| {
            if !holes.iter().any(|(n, _)| *n == name) {
                holes.push((name, pt));
            }
        };
        for p in plate.members.iter().map(|&m| &layout.parts[m]) {
            let (a, b) = (at(p.a), at(p.b));
            arms.push((a, b));
            if p.is_body() {
                // The bracket's strut: hip to the Cg mark along the body line.
                marks.push(("Cg".to_string(), b));
            }
            for (anc, pt) in [(p.a, a), (p.b, b)] {
                if let Some(h) = anc.hole_name() {
                    hole(h, pt);
                }
            }
            for anc in &p.pins {
                if let Some(h) = anc.hole_name() {
                    hole(h, at(*anc));
                }
            }
        }
        for f in &plate.fixings {
            let (a, b) = (at(f.from), at(f.to));
            hole(f.name.clone(), a + (b - a) * f.at);
        }
        if plate.rigid == Rigid::Toe {
            marks.push(("toe tip".to_string(), at(Anchor::ToeTip)));
        }
        out.push((plate.name.clone(), arms, holes, marks));
    }
    out
}

/// The angle at `at` between the directions to `a` and `b`, degrees.
fn angle_deg(at: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    (a - at).angle(&(b - at)).to_degrees()
}

fn dimensions(
    arms: &[(Vector2<f64>, Vector2<f64>)],
    holes: &[(String, Vector2<f64>)],
    marks: &[(String, Vector2<f64>)],
) -> Vec<Dimension> {
    let mut dims = Vec::new();
    // A fixing hole lies on its body's bar: it is dimensioned from the bar's pin (the
    // part's first hole) alone.
    let fixing = |n: &str| n.contains(" fix");
    for (i, (na, a)) in holes.iter().enumerate() {
        for (nb, b) in &holes[i + 1..] {
            if (fixing(na) || fixing(nb)) && i != 0 {
                continue;
            }
            dims.push(Dimension::Distance { a: na.clone(), b: nb.clone(), mm: (b - a).norm() });
        }
    }
    // Each mark from the holes on its arm (the toe tip from the Tmt, the Cg from the hip).
    for (nm, m) in marks {
        for (a, b) in arms {
            let (d, end) = (b - a, if (b - m).norm() < 1e-6 { *b } else { *a });
            if (end - m).norm() > 1e-6 {
                continue;
            }
            for (nh, h) in holes {
                let t = (h - a).dot(&d) / d.norm_squared().max(1e-18);
                if ((a + d * t) - h).norm() < 1e-6 && (-1e-9..=1.0 + 1e-9).contains(&t) {
                    dims.push(Dimension::Distance { a: nh.clone(), b: nm.clone(), mm: (m - h).norm() });
                }
            }
        }
    }
    // Angles between arms at a hole they share: the far ends of each arm through it.
    let named = |p: Vector2<f64>| {
        holes.iter().chain(marks).find(|(_, q)| (q - p).norm() < 1e-6).map(|(n, _)| n.clone())
    };
    for (nh, h) in holes {
        let mut ends: Vec<(String, Vector2<f64>)> = Vec::new();
        for (a, b) in arms {
            for (here, there) in [(a, b), (b, a)] {
                if (here - h).norm() < 1e-6
                    && let Some(n) = named(*there)
                    && !ends.iter().any(|(m, _)| *m == n)
                {
                    ends.push((n, *there));
                }
            }
            // An arm that passes through the hole (the toe, heel to tip, through the Tmt).
            let d = b - a;
            let t = (h - a).dot(&d) / d.norm_squared().max(1e-18);
            if t > 1e-6 && t < 1.0 - 1e-6 && ((a + d * t) - h).norm() < 1e-6 {
                for there in [a, b] {
                    if let Some(n) = named(*there).or(Some("heel".to_string()))
                        && !ends.iter().any(|(m, _)| *m == n)
                    {
                        ends.push((n, *there));
                    }
                }
            }
        }
        for i in 0..ends.len() {
            for j in i + 1..ends.len() {
                let deg = angle_deg(*h, ends[i].1, ends[j].1);
                if deg > 0.05 && deg < 179.95 {
                    dims.push(Dimension::Angle {
                        at: nh.clone(),
                        a: ends[i].0.clone(),
                        b: ends[j].0.clone(),
                        deg,
                    });
                }
            }
        }
    }
    dims
}

/// The label block of a part: its lines, wrapped to `width_mm`.
fn block_lines(p: &CutPart, design: &Design, width_mm: f64) -> Vec<String> {
    let fab = &design.fabrication;
    let mut lines = vec![format!("{}: qty 1, {:.1} mm {}", p.name, fab.thickness_m * 1e3, fab.material.name)];
    if let Some(h) = p.holes.first() {
        lines.push(format!(
            "{} holes Ø{:.2} (pin {:.2} + fit {:.2} less kerf {:.2})",
            p.holes.len(),
            h.diameter_mm,
            fab.pin_diameter_m * 1e3,
            fab.pin_fit_m * 1e3,
            fab.kerf_m * 1e3
        ));
    }
    let mut line = String::new();
    for d in &p.dims {
        let t = d.text();
        let next = if line.is_empty() { t.clone() } else { format!("{line}; {t}") };
        if !line.is_empty() && text_width(&next, TEXT_MM) > width_mm {
            lines.push(std::mem::take(&mut line));
            line = t;
        } else {
            line = next;
        }
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// A box (x, y, w, h), mm.
pub type Box2 = (f64, f64, f64, f64);

/// The box grown by `d` on every side.
pub fn grow(b: Box2, d: f64) -> Box2 {
    (b.0 - d, b.1 - d, b.2 + 2.0 * d, b.3 + 2.0 * d)
}

/// Whether box `b` lies inside `frame`.
pub fn box_inside(b: Box2, frame: Box2) -> bool {
    b.0 >= frame.0 && b.1 >= frame.1 && b.0 + b.2 <= frame.0 + frame.2 && b.1 + b.3 <= frame.1 + frame.3
}

/// The first place for a `w` × `h` label beside the point `at` that `clear` accepts: 16
/// directions, the first straight above (`y_up`: y grows upward on this page), at each
/// of `radii` in turn; the box stands off by its half width sideways and its half height
/// up or down, so that it sits beside the point, not on it.
pub fn place_near(
    at: Vector2<f64>,
    w: f64,
    h: f64,
    radii: &[f64],
    y_up: bool,
    clear: impl Fn(Box2) -> bool,
) -> Option<Box2> {
    let up = if y_up { 1.0 } else { -1.0 };
    for r in radii {
        for k in 0..16 {
            let t = std::f64::consts::FRAC_PI_2 + std::f64::consts::TAU * k as f64 / 16.0;
            let (cx, cy) =
                (at.x + t.cos() * (r + w / 2.0 * t.cos().abs()), at.y + up * t.sin() * (r + h / 2.0));
            let b = (cx - w / 2.0, cy - h / 2.0, w, h);
            if clear(b) {
                return Some(b);
            }
        }
    }
    None
}

/// Whether two boxes (x, y, w, h) overlap.
pub fn boxes_overlap(a: (f64, f64, f64, f64), b: (f64, f64, f64, f64)) -> bool {
    a.0 < b.0 + b.2 && b.0 < a.0 + a.2 && a.1 < b.1 + b.3 && b.1 < a.1 + a.3
}

/// Whether segment p–q meets the box (x, y, w, h).
pub fn segment_meets_box(p: Vector2<f64>, q: Vector2<f64>, b: (f64, f64, f64, f64)) -> bool {
    // Liang–Barsky clipping.
    let d = q - p;
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (den, num) in [(-d.x, p.x - b.0), (d.x, b.0 + b.2 - p.x), (-d.y, p.y - b.1), (d.y, b.1 + b.3 - p.y)] {
        if den.abs() < 1e-15 {
            if num < 0.0 {
                return false;
            }
        } else {
            let t = num / den;
            if den < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

fn inside(poly: &[Vector2<f64>], p: Vector2<f64>) -> bool {
    let mut c = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
            c = !c;
        }
    }
    c
}

/// Whether a box touches a closed polygon (its boundary or its inside).
pub fn box_meets_polygon(poly: &[Vector2<f64>], b: (f64, f64, f64, f64)) -> bool {
    let n = poly.len();
    (0..n).any(|i| segment_meets_box(poly[i], poly[(i + 1) % n], b))
        || inside(poly, Vector2::new(b.0 + b.2 / 2.0, b.1 + b.3 / 2.0))
}

/// The parts of an analysis, cut-ready and nested on the design's sheets.
pub fn fabrication(an: &Analysis) -> Result<Fabrication, CutError> {
    let d = &an.design;
    let fab = &d.fabrication;
    let w = crouch_pose(&an.linkage).ok_or(CutError::NotAssembled)?;
    let lw = fab.link_width_m * 1e3;
    let kerf = fab.kerf_m * 1e3;
    let hole = (fab.pin_diameter_m + fab.pin_fit_m - fab.kerf_m) * 1e3;
    let mut parts = Vec::new();
    for (name, arms, holes, marks) in rigid_geometry(an, &w) {
        let nominal = outline_of(&arms, lw / 2.0, 0.0).ok_or_else(|| CutError::Outline(name.clone()))?;
        let outline = if kerf > 0.0 {
            outline_of(&arms, lw / 2.0, kerf / 2.0).ok_or_else(|| CutError::Outline(name.clone()))?
        } else {
            nominal.clone()
        };
        let dims = dimensions(&arms, &holes, &marks);
        let engraved = engraving(&name, &nominal, &arms, &holes, hole, lw);
        parts.push(CutPart {
            engraving: engraved,
            name,
            outline,
            nominal,
            holes: holes
                .into_iter()
                .map(|(name, c)| Hole { name, centre_mm: c, diameter_mm: hole })
                .collect(),
            marks,
            arms,
            dims,
        });
    }
    let (sw, sh) = (fab.sheet.width_m * 1e3, fab.sheet.height_m * 1e3);
    let usable = sw - 2.0 * SHEET_MARGIN_MM;
    // Each part turned to its smallest box among its arms' directions (and square to them).
    struct Block {
        part: usize,
        angle: f64,
        lo: Vector2<f64>,
        size: Vector2<f64>,
        lines: Vec<String>,
        block: Vector2<f64>,
    }
    let mut blocks = Vec::new();
    for (i, p) in parts.iter().enumerate() {
        let pts = polygon(&p.outline, 3f64.to_radians());
        let mut best: Option<(f64, f64, Vector2<f64>, Vector2<f64>)> = None;
        let mut cands = vec![0.0];
        for (a, b) in &p.arms {
            let t = (b.y - a.y).atan2(b.x - a.x);
            cands.extend([-t, -t + std::f64::consts::FRAC_PI_2]);
        }
        for ang in cands {
            let rot = Rotation2::new(ang);
            let (lo, hi) = bounds(&pts.iter().map(|q| rot * q).collect::<Vec<_>>());
            // The chords lie inside their arcs: pad by more than their sagitta.
            let (lo, hi) = (lo - Vector2::repeat(BOX_PAD_MM), hi + Vector2::repeat(BOX_PAD_MM));
            let area = (hi.x - lo.x + 0.0) * (hi.y - lo.y);
            // Wide rather than tall: shelves pack better.
            let (size, ok) = (hi - lo, hi.x - lo.x >= hi.y - lo.y - 1e-9);
            if ok && best.as_ref().is_none_or(|b| area < b.0 - 1e-9) {
                best = Some((area, ang, lo, size));
            }
        }
        let (_, angle, lo, size) = best.unwrap_or((0.0, 0.0, Vector2::zeros(), Vector2::zeros()));
        // The dimension lines wrap at the part's own width (at least 60 mm), so a label
        // block is no wider than its part where it can be.
        let width = size.x.max(60.0).min(usable);
        let lines = block_lines(p, d, width);
        let text_w = lines.iter().map(|l| text_width(l, TEXT_MM)).fold(0.0, f64::max);
        let block = Vector2::new(size.x.max(text_w), size.y + 2.0 + LINE_MM * lines.len() as f64);
        blocks.push(Block { part: i, angle, lo, size, lines, block });
    }
    // Shelves, first fit by decreasing height: a block goes into the first row (on any
    // sheet) with room left in it and the height for it, else a new row under the last
    // one, else a new sheet. Rows run from the sheet's top down (y up).
    let mut sheets: Vec<SheetLayout> = Vec::new();
    // Puts a block with its outline's top-left corner at (x, top), its label lines under it.
    let place = |sheet: &mut SheetLayout, b: &Block, x: f64, top: f64| {
        let mut y = top - b.size.y - 2.0;
        for line in &b.lines {
            let h = TEXT_MM;
            y -= LINE_MM;
            sheet.labels.push(Label {
                text: line.clone(),
                at_mm: Vector2::new(x, y + (LINE_MM - h) / 2.0),
                height_mm: h,
            });
        }
        sheet.placed.push(Placed {
            part: b.part,
            angle_rad: b.angle,
            offset_mm: Vector2::new(x - b.lo.x, top - b.size.y - b.lo.y),
            outline_box: (x, top - b.size.y, b.size.x, b.size.y),
            block_box: (x, top - b.block.y, b.block.x, b.block.y),
        });
    };
    // The blocks packed in a few orders (tallest, widest, largest first); the plan with
    // the fewest sheets wins, then the one whose last sheet is emptiest.
    let sizes: Vec<(f64, f64)> = blocks.iter().map(|b| (b.block.x, b.block.y)).collect();
    let mut best: Option<(Vec<Spot>, usize, f64)> = None;
    type Key = fn(&(f64, f64)) -> f64;
    let orders: [Key; 3] = [|s| s.1, |s| s.0, |s| s.0 * s.1];
    for key in orders {
        let mut order: Vec<usize> = (0..blocks.len()).collect();
        order.sort_by(|&a, &b| {
            key(&sizes[b]).total_cmp(&key(&sizes[a])).then(blocks[a].part.cmp(&blocks[b].part))
        });
        let plan = pack(&sizes, &order, (sw, sh));
        let stock = plan.iter().filter_map(|s| match s {
            Spot::Stock { sheet, .. } => Some(*sheet),
            Spot::Own => None,
        });
        let n = stock.clone().max().map_or(0, |k| k + 1);
        let last_low = plan
            .iter()
            .zip(&sizes)
            .filter_map(|(s, size)| match s {
                Spot::Stock { sheet, top, .. } if *sheet + 1 == n => Some(top - size.1),
                _ => None,
            })
            .fold(f64::INFINITY, f64::min);
        if best.as_ref().is_none_or(|b| n < b.1 || (n == b.1 && last_low > b.2 + 1e-9)) {
            best = Some((plan, n, last_low));
        }
    }
    let (plan, n_stock, _) = best.unwrap_or_default();
    let mut stock_index: Vec<Option<usize>> = vec![None; n_stock];
    // Sheets in the order the plan fills them, each oversize part's after the stock it follows.
    let mut by_block: Vec<(usize, &Spot)> = plan.iter().enumerate().collect();
    by_block.sort_by_key(|(i, s)| match s {
        Spot::Stock { sheet, .. } => (*sheet, 0, *i),
        Spot::Own => (usize::MAX, 1, *i),
    });
    for (i, spot) in by_block {
        let b = &blocks[i];
        match *spot {
            Spot::Own => {
                let size = (
                    (b.block.x + 2.0 * SHEET_MARGIN_MM).ceil().max(sw),
                    (b.block.y + SHEET_MARGIN_MM + FOOTER_MM).ceil().max(sh),
                );
                let mut sheet = SheetLayout {
                    size_mm: size,
                    oversize: Some(parts[b.part].name.clone()),
                    placed: vec![],
                    labels: vec![],
                };
                place(&mut sheet, b, SHEET_MARGIN_MM, size.1 - SHEET_MARGIN_MM);
                sheets.push(sheet);
            }
            Spot::Stock { sheet, x, top } => {
                let k = *stock_index[sheet].get_or_insert_with(|| {
                    sheets.push(SheetLayout {
                        size_mm: (sw, sh),
                        oversize: None,
                        placed: vec![],
                        labels: vec![],
                    });
                    sheets.len() - 1
                });
                place(&mut sheets[k], b, x, top);
            }
        }
    }
    // Hole names beside their holes, clear of every outline and label.
    for sheet in &mut sheets {
        let (sw, sh) = sheet.size_mm;
        let outlines: Vec<Vec<Vector2<f64>>> = sheet
            .placed
            .iter()
            .map(|pl| {
                let rot = Rotation2::new(pl.angle_rad);
                polygon(&rotated(&parts[pl.part].outline, &rot, pl.offset_mm), 3f64.to_radians())
            })
            .collect();
        for pl in sheet.placed.clone() {
            let rot = Rotation2::new(pl.angle_rad);
            let p = &parts[pl.part];
            // A mark on a hole (the toe tip where the toe's fixing is) is named by the hole's
            // label already.
            let on_hole = |m: &Vector2<f64>| p.holes.iter().any(|h| (h.centre_mm - m).norm() < 1e-6);
            let marks = p.marks.iter().filter(|(_, m)| !on_hole(m)).cloned();
            let named = p.holes.iter().map(|h| (h.name.clone(), h.centre_mm)).chain(marks);
            for (name, c) in named {
                let c = rot * c + pl.offset_mm;
                let h = TEXT_MM;
                let tw = text_width(&name, h);
                // Within half the gap of its own part, so that it reads as that part's.
                // Nearer its own part than any other (the gap between parts is PART_GAP_MM).
                let own = grow(pl.outline_box, PART_GAP_MM * 0.65);
                let sheet_box = (
                    SHEET_MARGIN_MM / 2.0,
                    FOOTER_MM,
                    sw - SHEET_MARGIN_MM,
                    sh - FOOTER_MM - SHEET_MARGIN_MM / 2.0,
                );
                let radii = [lw * 0.5 + 0.4, lw * 0.5 + 2.0, lw + 3.0, lw + 7.0, lw + 13.0];
                let labels = &sheet.labels;
                let fits = |b: Box2, own: Box2| {
                    let g = grow(b, 0.3);
                    box_inside(b, sheet_box)
                        && box_inside(b, own)
                        && !outlines.iter().any(|o| box_meets_polygon(o, g))
                        && !labels.iter().any(|l| boxes_overlap(l.bbox(), g))
                };
                // A small part (a segment bar cut again in a further layer, say) may have
                // no room for a name within its own margin: then within the whole gap.
                let wide = grow(pl.outline_box, PART_GAP_MM * 0.95);
                let far =
                    [lw * 0.5 + 0.4, lw * 0.5 + 2.0, lw + 3.0, lw + 7.0, lw + 13.0, lw + 21.0, lw + 30.0];
                let placed = place_near(c, tw, h, &radii, true, |b| fits(b, own))
                    .or_else(|| place_near(c, tw, h, &far, true, |b| fits(b, wide)))
                    .map(|b| Label { text: name.clone(), at_mm: Vector2::new(b.0, b.1), height_mm: h });
                if let Some(l) = placed {
                    sheet.labels.push(l);
                }
            }
        }
    }
    let hole_d = (fab.pin_diameter_m + fab.pin_fit_m - fab.kerf_m) * 1e3;
    let mut title = vec![format!(
        "{}: {} parts, {:.1} mm {} ({:.0} kg/m³), holes Ø{:.2} for Ø{:.2} pins",
        d.name,
        parts.len(),
        fab.thickness_m * 1e3,
        fab.material.name,
        fab.density_kg_m3,
        hole_d,
        fab.pin_diameter_m * 1e3
    )];
    title.push(fails_line(an).unwrap_or_else(|| "passes every check of synth (report.md)".into()));
    Ok(Fabrication { parts, sheets, sheet_mm: (sw, sh), sheet_name: fab.sheet.name.clone(), title })
}

/// Where a block goes: a stock sheet, at its outline's top-left corner (x, top), or a
/// sheet of its own (a part larger than the stock).
#[derive(Debug, Clone, Copy)]
enum Spot {
    Stock { sheet: usize, x: f64, top: f64 },
    Own,
}

/// Packs blocks of the given sizes (w, h), mm, in the given order onto stock sheets of
/// `sheet` size (MaxRects: the first sheet with room, at the highest, then leftmost, free
/// corner a block fits; the rectangle it takes, with the gap to its right and below, is
/// cut out of every free one). Returns each block's spot, by block.
fn pack(sizes: &[(f64, f64)], order: &[usize], sheet: (f64, f64)) -> Vec<Spot> {
    let (sw, sh) = sheet;
    let area = (SHEET_MARGIN_MM, FOOTER_MM, sw - 2.0 * SHEET_MARGIN_MM, sh - SHEET_MARGIN_MM - FOOTER_MM);
    let mut free: Vec<Vec<Box2>> = Vec::new();
    let mut spots = vec![Spot::Own; sizes.len()];
    for &i in order {
        let (bw, bh) = sizes[i];
        if bw > area.2 + 1e-9 || bh > area.3 + 1e-9 {
            continue;
        }
        let spot = |rects: &[Box2]| -> Option<(f64, f64)> {
            rects
                .iter()
                .filter(|r| r.2 + 1e-9 >= bw && r.3 + 1e-9 >= bh)
                .map(|r| (r.0, r.1 + r.3))
                .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.total_cmp(&a.0)))
        };
        let found = free.iter().enumerate().find_map(|(k, rects)| spot(rects).map(|p| (k, p)));
        let (k, (x, top)) = match found {
            Some(f) => f,
            None => {
                free.push(vec![area]);
                (free.len() - 1, (area.0, area.1 + area.3))
            }
        };
        free[k] = cut_out(&free[k], (x, top - bh - PART_GAP_MM, bw + PART_GAP_MM, bh + PART_GAP_MM));
        spots[i] = Spot::Stock { sheet: k, x, top };
    }
    spots
}

/// MaxRects: the free rectangles left when `used` is taken out of each of `free` (each
/// one it meets split into the up to four maximal rectangles beside it), with the ones
/// inside another dropped.
fn cut_out(free: &[Box2], used: Box2) -> Vec<Box2> {
    let mut out: Vec<Box2> = Vec::new();
    for &f in free {
        let meets =
            used.0 < f.0 + f.2 && used.0 + used.2 > f.0 && used.1 < f.1 + f.3 && used.1 + used.3 > f.1;
        if !meets {
            out.push(f);
            continue;
        }
        let pieces = [
            (f.0, f.1, used.0 - f.0, f.3),
            (used.0 + used.2, f.1, f.0 + f.2 - (used.0 + used.2), f.3),
            (f.0, f.1, f.2, used.1 - f.1),
            (f.0, used.1 + used.3, f.2, f.1 + f.3 - (used.1 + used.3)),
        ];
        out.extend(pieces.into_iter().filter(|p| p.2 > 1e-6 && p.3 > 1e-6));
    }
    let keep: Vec<bool> = (0..out.len())
        .map(|i| {
            !(0..out.len())
                .any(|j| j != i && box_inside(out[i], out[j]) && (!box_inside(out[j], out[i]) || j < i))
        })
        .collect();
    out.into_iter().zip(keep).filter_map(|(b, k)| k.then_some(b)).collect()
}

/// A part's outline on its sheet.
pub fn placed_outline(f: &Fabrication, pl: &Placed) -> Polyline<f64> {
    rotated(&f.parts[pl.part].outline, &Rotation2::new(pl.angle_rad), pl.offset_mm)
}

/// The share of sheet `k`'s area its parts take (their contours less their holes).
pub fn stock_use(f: &Fabrication, k: usize) -> f64 {
    let sheet = &f.sheets[k];
    let area: f64 = sheet
        .placed
        .iter()
        .map(|pl| {
            let p = &f.parts[pl.part];
            let poly = polygon(&p.outline, 1f64.to_radians());
            let shoelace: f64 = (0..poly.len())
                .map(|i| {
                    let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
                    a.x * b.y - b.x * a.y
                })
                .sum::<f64>()
                / 2.0;
            let holes: f64 =
                p.holes.iter().map(|h| std::f64::consts::PI * h.diameter_mm * h.diameter_mm / 4.0).sum();
            shoelace.abs() - holes
        })
        .sum();
    area / (sheet.size_mm.0 * sheet.size_mm.1)
}

/// A part's engraved name on its sheet: the lower-left corner and the direction of its
/// text, turned end for end where the nesting would make it read right to left.
pub fn engraving_on_sheet(e: &Engraving, pl: &Placed) -> (Vector2<f64>, f64) {
    let angle = crate::numeric::wrap_pi(e.angle_rad + pl.angle_rad);
    let at = placed_point(pl, e.at_mm);
    if angle.cos() >= -1e-9 {
        return (at, angle);
    }
    let u = Vector2::new(angle.cos(), angle.sin());
    let n = Vector2::new(-u.y, u.x);
    let w = text_width(&e.text, e.height_mm);
    (at + u * w + n * e.height_mm, crate::numeric::wrap_pi(angle + std::f64::consts::PI))
}

/// A point of a part on its sheet.
pub fn placed_point(pl: &Placed, p: Vector2<f64>) -> Vector2<f64> {
    Rotation2::new(pl.angle_rad) * p + pl.offset_mm
}
