//! Interference of the leg's parts over the whole stroke, with parry2d (docs/synthesis.md#interference).
//!
//! Every part is a 2-D shape in its layer. Links are capsules of `link_width` between
//! their pin centres, and the body outline is a convex polygon (its ellipse or box).
//! The ground is the half-plane under the toe, z < −link_width/2 in the leg frame.
//!
//! | part | layer | rigid with |
//! |---|---|---|
//! | `toe`, `foot`, `shin`, `thigh`, `body` (hip→Cg strut and outline) | 0 | itself |
//! | `<fb>_in_horn`, `<fb>_out_horn`, `<fb>_coupler` | the four-bar's (knee +1, ankle −1, tmt +1) | input part, output part, itself |
//!
//! Rules:
//! - Two parts interfere when they share a layer and their signed distance is below
//!   `clearance`.
//! - Parts rigid with each other are one piece and are not checked.
//! - Parts joined by a pin are not checked either: a pin joint is a lap joint, so the two
//!   parts are stacked where they meet.
//! - Every part but the toe keeps `clearance` above the ground. The parts pinned to the
//!   toe at the Tmt (the foot, and the `tmt` output horn rigid with the toe) touch it
//!   there by construction, so they are exempt within one link width of that pin.
//!
//! **The whole stroke, not samples.** The check is conservative advancement on a fine
//! grid of hip angles. A coarse pass bounds how fast any vertex of each part can move
//! per radian of hip, V_i: a rigid part's point velocity is affine in the point, so its
//! largest speed is at a vertex of its convex outline. The bound is the largest chord
//! speed over 256 samples, times 1.25 for the curvature between them. The grid step h
//! makes the fastest pair move at most `tolerance` per step. Between two grid points a
//! pair's distance changes by at most (V_i + V_j)·h, so a pair at distance d can skip
//! ⌊(d − floor)/((V_i + V_j)·h)⌋ grid points without missing a value below `floor`.
//! `floor` is the pair's running minimum less `tolerance` (and less 2 % of it, for far
//! pairs). Each pair's minimum is then refined by golden-section search about its best
//! grid point. No contact shorter than the grid step can slip through. A pair that
//! comes closer than the clearance is walked one grid point at a time, which gives the
//! hip range of the contact.
//!
//! Entry points: [`Layout::new`], [`check_stroke`], [`plate_stack`] (the plate stack of a
//! leg and the whole-stroke check of it as built), [`SearchScene`] (the sampled check the
//! search uses).

use crate::design::{BodyShape, Design};
use crate::kinematics::LegLinkage;
use crate::kinematics::LegPose;
use crate::kinematics::{Anchor, FOURBARS, FourBarName, FourBarPins, Rigid};
use crate::parts::{Part, PartKind, Parts};
use crate::stack::Stack;
use nalgebra::Point2;
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query;
use parry2d_f64::shape::{Capsule, ConvexPolygon, HalfSpace};

/// Distance from point p to segment [a, b].
#[inline]
pub fn distance_point_segment(p: Vector, a: Vector, b: Vector) -> f64 {
    distance_point_segment_sq(p, a, b).sqrt()
}

/// The square of [`distance_point_segment`] (its root is that distance, to the bit).
#[inline]
fn distance_point_segment_sq(p: Vector, a: Vector, b: Vector) -> f64 {
    let ab = b - a;
    let len_sq = ab.length_squared();
    let t = if len_sq > 0.0 { ((p - a).dot(ab) / len_sq).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).length_squared()
}

/// Whether segments [a0, a1] and [b0, b1] cross or touch.
#[inline]
fn segments_meet(a0: Vector, a1: Vector, b0: Vector, b1: Vector) -> bool {
    let orient = |p: Vector, q: Vector, r: Vector| (q - p).perp_dot(r - p);
    let (d1, d2) = (orient(b0, b1, a0), orient(b0, b1, a1));
    let (d3, d4) = (orient(a0, a1, b0), orient(a0, a1, b1));
    ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
}

/// Distance between segments [a0, a1] and [b0, b1] in the plane: 0 where they cross,
/// else the least of the four point–segment distances (exact in 2-D).
#[inline]
pub fn distance_segment_segment(a0: Vector, a1: Vector, b0: Vector, b1: Vector) -> f64 {
    if segments_meet(a0, a1, b0, b1) {
        return 0.0;
    }
    // One root of the least square: the root is correctly rounded and so never falls as
    // its argument grows, and the root of the least is the least of the roots.
    distance_point_segment_sq(a0, b0, b1)
        .min(distance_point_segment_sq(a1, b0, b1))
        .min(distance_point_segment_sq(b0, a0, a1))
        .min(distance_point_segment_sq(b1, a0, a1))
        .sqrt()
}

/// Signed distance between two capsules of radii `r1`, `r2` (negative when they overlap),
/// in closed form: apart, the centre lines' distance less the radii; crossing, less the
/// radii and the centre lines' penetration depth (`distance_crossing`).
#[inline]
pub fn distance_capsule_capsule(c1: &Capsule, c2: &Capsule) -> f64 {
    distance_apart(c1, c2).unwrap_or_else(|| distance_crossing(c1, c2))
}

/// [`distance_capsule_capsule`] while the centre lines are apart; `None` where they meet
/// (then the capsules overlap: `distance_crossing`).
#[inline]
fn distance_apart(c1: &Capsule, c2: &Capsule) -> Option<f64> {
    let d = distance_segment_segment(c1.segment.a, c1.segment.b, c2.segment.a, c2.segment.b);
    (d > 0.0).then_some(d - c1.radius - c2.radius)
}

/// [`distance_capsule_capsule`] of two capsules whose centre lines meet: minus the radii
/// and the least translation that parts the centre lines. The segments' Minkowski
/// difference is a parallelogram with the origin inside (they meet), and that translation
/// is the origin's distance to its nearest edge: an edge of the parallelogram lies on the
/// line of one segment moved by an end of the other, so the distance is the least of the
/// four ends' distances to the other segment's line (0 along a segment of no length).
fn distance_crossing(c1: &Capsule, c2: &Capsule) -> f64 {
    let to_line = |p: Vector, a: Vector, b: Vector| {
        let ab = b - a;
        let len = ab.length();
        if len > 0.0 { (ab.perp_dot(p - a) / len).abs() } else { 0.0 }
    };
    let (a, b) = (&c1.segment, &c2.segment);
    let depth = to_line(b.a, a.a, a.b)
        .min(to_line(b.b, a.a, a.b))
        .min(to_line(a.a, b.a, b.b))
        .min(to_line(a.b, b.a, b.b));
    -(c1.radius + c2.radius + depth)
}

/// Default accuracy of the whole-stroke check: the most any pair's distance can change
/// between two grid points, m.
pub const DEFAULT_TOLERANCE_M: f64 = 0.02e-3;

/// The layer of the body outline unless the design puts it in another: beside the leg,
/// so that it meets only the ground (the leg hangs at the body's side).
pub const BODY_BESIDE_LEG: i64 = i64::MAX;

/// How a part's shape follows the leg.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Where {
    /// A link between two named points of the leg geometry.
    Link(Anchor, Anchor),
    /// The body outline about the Cg, along the hip→Cg line.
    BodyOutline,
}

/// One shape of the check, made from a [`Part`] (the body has two: its strut and its outline).
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// Its part's name in the report (`toe`, `knee_coupler`, …).
    pub name: String,
    /// Its layer.
    pub layer: i64,
    /// The rigid body it belongs to.
    rigid: Rigid,
    pins: Vec<Anchor>,
    /// Exempt from the ground within one link width of the Tmt pin.
    ground_exempt_at_tmt: bool,
    /// The toe: on the ground by definition.
    is_toe: bool,
    /// A spacer sleeve on a pin (`pins` holds the one pin).
    spacer: bool,
    place: Where,
}

impl Shape {
    /// The body's outline in a layer.
    fn outline(layer: i64) -> Shape {
        Shape {
            name: Rigid::Body.name(),
            layer,
            rigid: Rigid::Body,
            pins: vec![],
            ground_exempt_at_tmt: false,
            is_toe: false,
            spacer: false,
            place: Where::BodyOutline,
        }
    }

    /// A spacer sleeve on pin `x` in a layer: a disc of the link's width about the pin,
    /// carried by the first part on the pin (a disc about its pin is the same whichever
    /// of the bodies there turns it).
    fn spacer(parts: &Parts, x: Anchor, layer: i64) -> Shape {
        let first = parts.parts.iter().find(|p| p.pins.contains(&x));
        Shape {
            name: format!("spacer {}", x.hole_name().unwrap_or_default()),
            layer,
            rigid: first.map_or(Rigid::Body, |p| p.rigid),
            pins: vec![x],
            ground_exempt_at_tmt: x == Anchor::Tmt,
            is_toe: false,
            spacer: true,
            place: Where::Link(x, x),
        }
    }

    fn of(p: &Part) -> Shape {
        Shape {
            name: p.name.clone(),
            layer: p.layer,
            rigid: p.rigid,
            pins: p.pins.clone(),
            // Parts pinned to the toe at the Tmt touch the ground there by construction.
            ground_exempt_at_tmt: !p.is_toe_segment() && p.pins.contains(&Anchor::Tmt),
            is_toe: p.is_toe_segment(),
            spacer: false,
            place: Where::Link(p.a, p.b),
        }
    }
}

/// The leg's shapes and which pairs are checked.
#[derive(Debug, Clone)]
pub struct Layout {
    /// Every shape: the segments and the body's strut, the body's outline, then the
    /// four-bars' parts.
    pub parts: Vec<Shape>,
    /// Pairs (indices into `parts`) that share a layer and are neither rigid nor pinned.
    pub pairs: Vec<(usize, usize)>,
    /// Parts checked against the ground.
    pub grounded: Vec<usize>,
    radius_m: f64,
    clearance_m: f64,
    outline: Option<ConvexPolygon>,
    outline_vertices: Vec<Point2<f64>>,
    /// The outline's bounding circle about the Cg: its farthest vertex, m.
    outline_radius_m: f64,
}

/// The leg's geometry at one hip angle: joints, Cg, and the pins of the four-bars present.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegGeometry {
    /// Joints and Cg.
    pub leg: LegPose,
    /// Pins of the four-bars (those that exist), in series order.
    pub fourbars: [Option<FourBarPins>; 3],
    /// Heel length, m.
    pub heel_m: f64,
    /// The hip angle this geometry is at, rad.
    pub hip_rad: f64,
}

impl LegGeometry {
    fn point(&self, a: Anchor) -> Option<Point2<f64>> {
        a.at_partial(&self.leg, &self.fourbars, self.heel_m)
    }
}

/// Parts [`Layout::intrusion_walk`] places on the stack.
const ON_STACK: usize = 32;

/// A part placed at one hip angle.
#[derive(Debug, Clone, Copy)]
enum Placed {
    Capsule(Capsule),
    Outline(Pose),
}

impl Layout {
    /// The shapes of a design's parts, with the four-bars marked `present` (in the
    /// search, the four-bars not yet made are left out).
    pub fn new(design: &Design, present: [bool; 3]) -> Layout {
        let all = Parts::for_search(design, present);
        let fixed = all.parts.iter().filter(|p| matches!(p.kind, PartKind::Segment | PartKind::Body));
        let mut parts: Vec<Shape> = fixed.map(Shape::of).collect();
        parts.push(Shape::outline(design.body.layer.unwrap_or(BODY_BESIDE_LEG)));
        parts.extend(
            all.parts.iter().filter(|p| !matches!(p.kind, PartKind::Segment | PartKind::Body)).map(Shape::of),
        );
        let mut pairs = Vec::new();
        for i in 0..parts.len() {
            for j in i + 1..parts.len() {
                let (p, q) = (&parts[i], &parts[j]);
                let pinned = p.pins.iter().any(|x| q.pins.contains(x));
                if p.layer == q.layer && p.rigid != q.rigid && !pinned {
                    pairs.push((i, j));
                }
            }
        }
        let grounded = (0..parts.len()).filter(|&i| !parts[i].is_toe).collect();
        Layout::assemble(design, parts, pairs, grounded)
    }

    /// Every part of `parts` in one layer, shape `i` part `i`, every pair of parts of
    /// different bodies that no pin joins checked, the ground not: how close each pair
    /// would come were the two in one layer (what the plate stack is solved from,
    /// [`crate::stack::solve`]).
    ///
    /// After the parts come the spacers, one on each of [`crate::stack::pin_anchors`], in
    /// that order (`spacer <pin>`).
    pub fn every_pair(design: &Design, parts: &Parts) -> Layout {
        let mut shapes: Vec<Shape> = parts.parts.iter().map(|p| Shape { layer: 0, ..Shape::of(p) }).collect();
        shapes.extend(crate::stack::pin_anchors(parts).into_iter().map(|x| Shape::spacer(parts, x, 0)));
        let mut pairs = Vec::new();
        for i in 0..shapes.len() {
            for j in i + 1..shapes.len() {
                let (p, q) = (&shapes[i], &shapes[j]);
                if p.rigid != q.rigid && !p.pins.iter().any(|x| q.pins.contains(x)) {
                    pairs.push((i, j));
                }
            }
        }
        Layout::assemble(design, shapes, pairs, Vec::new())
    }

    /// The plates of a solved stack, each named as its plate and made of its members'
    /// shapes, and the body's outline: every pair of plates of different bodies that
    /// share a layer is checked, pinned pairs included, and every plate but the toe's
    /// against the ground.
    pub fn of_stack(design: &Design, parts: &Parts, stack: &Stack) -> Layout {
        let mut shapes = Vec::new();
        for plate in &stack.plates {
            for &m in &plate.members {
                shapes.push(Shape {
                    name: plate.name.clone(),
                    layer: plate.layer,
                    ..Shape::of(&parts.parts[m])
                });
            }
        }
        for pin in &stack.pins {
            for &g in &pin.spacers {
                shapes.extend(pin.anchor.map(|x| Shape::spacer(parts, x, g)));
            }
        }
        shapes.push(Shape::outline(design.body.layer.unwrap_or(BODY_BESIDE_LEG)));
        let mut pairs = Vec::new();
        for i in 0..shapes.len() {
            for j in i + 1..shapes.len() {
                let (p, q) = (&shapes[i], &shapes[j]);
                let on_its_pin = |a: &Shape, b: &Shape| a.spacer && b.pins.contains(&a.pins[0]);
                if p.layer == q.layer && p.rigid != q.rigid && !on_its_pin(p, q) && !on_its_pin(q, p) {
                    pairs.push((i, j));
                }
            }
        }
        // A spacer or pin end at the Tmt stands where the toe lies on the ground by
        // construction: exempt, as the parts pinned there are within a link width of it.
        let at_tmt = |s: &Shape| s.spacer && s.pins.first() == Some(&Anchor::Tmt);
        let grounded = (0..shapes.len()).filter(|&i| !shapes[i].is_toe && !at_tmt(&shapes[i])).collect();
        Layout::assemble(design, shapes, pairs, grounded)
    }

    fn assemble(
        design: &Design,
        parts: Vec<Shape>,
        pairs: Vec<(usize, usize)>,
        grounded: Vec<usize>,
    ) -> Layout {
        // The body outline in its own frame: x along hip→Cg, centred on the Cg.
        let (hl, hh) = (design.body.length_m / 2.0, design.body.height_m / 2.0);
        let outline_vertices: Vec<Point2<f64>> = match design.body.shape {
            BodyShape::Box => {
                vec![Point2::new(-hl, -hh), Point2::new(hl, -hh), Point2::new(hl, hh), Point2::new(-hl, hh)]
            }
            BodyShape::Ellipse => (0..48)
                .map(|k| {
                    let t = std::f64::consts::TAU * k as f64 / 48.0;
                    Point2::new(hl * t.cos(), hh * t.sin())
                })
                .collect(),
        };
        // A degenerate outline (too thin to be convex in floating point) has no shape
        // and meets nothing.
        let outline = ConvexPolygon::from_convex_polyline(
            outline_vertices.iter().map(|p| Vector::new(p.x, p.y)).collect(),
        );
        let outline_radius_m = outline_vertices.iter().map(|v| v.coords.norm()).fold(0.0, f64::max);
        Layout {
            parts,
            pairs,
            grounded,
            radius_m: design.fabrication.link_width_m / 2.0,
            clearance_m: design.fabrication.clearance_m,
            outline,
            outline_vertices,
            outline_radius_m,
        }
    }

    /// Index of a part by name and shape (the body has two shapes; this finds the first).
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.parts.iter().position(|p| p.name == name)
    }

    fn place(&self, g: &LegGeometry) -> Option<Vec<Placed>> {
        // Pushed into a vector of the final size: collecting into `Option<Vec>` cannot
        // know it and grows the vector as it goes.
        let mut placed = Vec::with_capacity(self.parts.len());
        for p in &self.parts {
            placed.push(self.place_part(p, g)?);
        }
        Some(placed)
    }

    /// One part placed at a geometry.
    #[inline]
    fn place_part(&self, p: &Shape, g: &LegGeometry) -> Option<Placed> {
        Some(match p.place {
            Where::Link(a, b) => {
                let (a, b) = (g.point(a)?, g.point(b)?);
                Placed::Capsule(Capsule::new(Vector::new(a.x, a.y), Vector::new(b.x, b.y), self.radius_m))
            }
            Where::BodyOutline => {
                Placed::Outline(Pose::new(Vector::new(g.leg.cg.x, g.leg.cg.y), g.leg.dir.body_rad))
            }
        })
    }

    fn vertices(&self, placed: &Placed, out: &mut Vec<Point2<f64>>) {
        match placed {
            Placed::Capsule(c) => {
                out.push(Point2::new(c.segment.a.x, c.segment.a.y));
                out.push(Point2::new(c.segment.b.x, c.segment.b.y));
            }
            Placed::Outline(pose) => {
                for v in &self.outline_vertices {
                    let w = *pose * Vector::new(v.x, v.y);
                    out.push(Point2::new(w.x, w.y));
                }
            }
        }
    }

    /// The closest checked pair (the ground included) at one geometry: the two names and
    /// their signed distance, m; `None` where the parts cannot be placed.
    pub fn closest(&self, g: &LegGeometry) -> Option<([String; 2], f64)> {
        let placed = self.place(g)?;
        // (part, the other part or None for the ground, distance); names only for the winner.
        let mut best: Option<(usize, Option<usize>, f64)> = None;
        let mut consider = |i: usize, j: Option<usize>, d: f64| {
            if best.is_none_or(|b| d < b.2) {
                best = Some((i, j, d));
            }
        };
        for &(i, j) in &self.pairs {
            consider(i, Some(j), self.distance(&placed[i], &placed[j]));
        }
        for &i in &self.grounded {
            consider(i, None, self.ground_distance(&self.parts[i], &placed[i]));
        }
        best.map(|(i, j, d)| {
            let other = j.map_or_else(|| "ground".to_string(), |j| self.parts[j].name.clone());
            ([self.parts[i].name.clone(), other], d)
        })
    }

    /// How far the checked pairs (the ground included) intrude into the clearance plus
    /// `margin_m` at one geometry, summed, m; `None` where the parts cannot be placed.
    /// The penalty of the leg-level search ([`crate::objective`]).
    pub fn intrusion(&self, g: &LegGeometry, margin_m: f64) -> Option<f64> {
        self.intrusion_beyond(g, margin_m, &[])
    }

    /// [`Layout::intrusion`] beyond what `allowed` lets each pair intrude (in the order of
    /// [`Layout::intrusion_parts`]; a pair past its end is allowed nothing): the sum of
    /// max(0, intrusion − allowed), m. A leg-level search lets a candidate keep what its
    /// start intrudes pair by pair, so that less of one pair's cannot buy a new contact.
    pub fn intrusion_beyond(&self, g: &LegGeometry, margin_m: f64, allowed: &[f64]) -> Option<f64> {
        let mut total = 0.0;
        self.intrusion_walk(g, margin_m, |p, d| {
            total += (d - allowed.get(p).copied().unwrap_or(0.0)).max(0.0)
        })?;
        Some(total)
    }

    /// [`Layout::intrusion`] pair by pair, into `out`: the checked pairs, then the parts
    /// checked against the ground.
    pub fn intrusion_parts(&self, g: &LegGeometry, margin_m: f64, out: &mut Vec<f64>) -> Option<()> {
        out.clear();
        out.resize(self.pairs.len() + self.grounded.len(), 0.0);
        self.intrusion_walk(g, margin_m, |p, d| out[p] = d)
    }

    /// Each pair's intrusion at one geometry, `each(pair index, intrusion ≥ 0)`, for the
    /// pairs that can intrude (the others intrude 0).
    fn intrusion_walk(&self, g: &LegGeometry, margin_m: f64, mut each: impl FnMut(usize, f64)) -> Option<()> {
        // Each part placed, with its bounding circle, on the stack (a leg has fewer parts
        // than the buffer holds; a layout with more takes the heap).
        let unplaced = (Placed::Outline(Pose::IDENTITY), (Vector::ZERO, 0.0));
        let mut on_stack = [unplaced; ON_STACK];
        let mut on_heap = Vec::new();
        let n = self.parts.len();
        let placed: &mut [(Placed, (Vector, f64))] = if n <= ON_STACK {
            &mut on_stack[..n]
        } else {
            on_heap.resize(n, unplaced);
            &mut on_heap
        };
        for (p, slot) in self.parts.iter().zip(placed.iter_mut()) {
            let part = self.place_part(p, g)?;
            *slot = (part, self.circle(&part));
        }
        let c = self.clearance_m + margin_m;
        for (p, &(i, j)) in self.pairs.iter().enumerate() {
            // Two parts whose bounding circles are further apart than c (by far more than
            // any rounding) add exactly nothing: not measured.
            let ((pa, (ma, ra)), (pb, (mb, rb))) = (&placed[i], &placed[j]);
            let reach = ra + rb + c + 1e-12;
            if (*ma - *mb).length_squared() > reach * reach {
                continue;
            }
            // Likewise two capsules whose centre lines' boxes lie further apart than c and
            // their radii along x or z: the lines are at least that far apart.
            if let (Placed::Capsule(x), Placed::Capsule(y)) = (pa, pb)
                && boxes_apart(x, y, x.radius + y.radius + c + 1e-12)
            {
                continue;
            }
            each(p, (c - self.distance(pa, pb)).max(0.0));
        }
        let n = self.pairs.len();
        for (q, &i) in self.grounded.iter().enumerate() {
            // Likewise a part whose bounding circle is higher above the ground line than c.
            let (part, (m, r)) = &placed[i];
            if m.y - r + self.radius_m > c + 1e-12 {
                continue;
            }
            each(n + q, (c - self.ground_distance(&self.parts[i], part)).max(0.0));
        }
        Some(())
    }

    /// A placed part's bounding circle (centre, radius): a capsule's
    /// ([`bounding_circle`]), or the outline's about the Cg.
    fn circle(&self, placed: &Placed) -> (Vector, f64) {
        match placed {
            Placed::Capsule(x) => bounding_circle(x),
            Placed::Outline(pose) => (*pose * Vector::ZERO, self.outline_radius_m),
        }
    }

    /// Signed distance between two placed parts, m (negative when they overlap).
    fn distance(&self, a: &Placed, b: &Placed) -> f64 {
        let id = Pose::IDENTITY;
        if let (Placed::Capsule(x), Placed::Capsule(y)) = (a, b) {
            return distance_capsule_capsule(x, y);
        }
        let Some(outline) = &self.outline else { return f64::INFINITY };
        let r = match (a, b) {
            (Placed::Capsule(x), Placed::Outline(p)) => query::contact(&id, x, p, outline, 1e3),
            (Placed::Outline(p), Placed::Capsule(y)) => query::contact(p, outline, &id, y, 1e3),
            (Placed::Outline(p), Placed::Outline(q)) => query::contact(p, outline, q, outline, 1e3),
            (Placed::Capsule(_), Placed::Capsule(_)) => return f64::INFINITY,
        };
        r.ok().flatten().map_or(f64::INFINITY, |c| c.dist)
    }

    /// Signed height of a placed part above the ground line z = −link_width/2, m.
    fn ground_distance(&self, part: &Shape, placed: &Placed) -> f64 {
        let ground = HalfSpace::new(Vector::new(0.0, 1.0));
        let gpose = Pose::translation(0.0, -self.radius_m);
        let trimmed;
        let shape = match placed {
            Placed::Capsule(c) if part.ground_exempt_at_tmt => {
                // Leave out the part within one link width of the Tmt pin (the origin).
                let (a, b) = (c.segment.a, c.segment.b);
                let (near, far) = if a.length() <= b.length() { (a, b) } else { (b, a) };
                let len = (far - near).length();
                let w = 2.0 * self.radius_m;
                if len <= w {
                    return f64::INFINITY;
                }
                let start = near + (far - near) * (w / len);
                trimmed = Placed::Capsule(Capsule::new(start, far, self.radius_m));
                &trimmed
            }
            other => other,
        };
        match shape {
            // The ground line is z = −w/2: a capsule's lowest point is min z − r.
            Placed::Capsule(c) => c.segment.a.y.min(c.segment.b.y) - c.radius + self.radius_m,
            Placed::Outline(p) => match &self.outline {
                Some(outline) => query::contact(&gpose, &ground, p, outline, 1e3)
                    .ok()
                    .flatten()
                    .map_or(f64::INFINITY, |c| c.dist),
                None => f64::INFINITY,
            },
        }
    }
}

/// One interference: two parts closer than the clearance over a range of hip angles.
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    /// The two parts (`ground` for the ground).
    pub parts: [String; 2],
    /// Hip angle where it starts, rad (in stroke order from the crouch).
    pub hip_from_rad: f64,
    /// Where it ends, rad.
    pub hip_to_rad: f64,
    /// Worst intrusion into the clearance, clearance − signed distance, m.
    pub depth_m: f64,
}

/// The least distance of a checked pair over the stroke.
#[derive(Debug, Clone, PartialEq)]
pub struct Clearance {
    /// The two parts.
    pub parts: [String; 2],
    /// Least signed distance, m.
    pub min_m: f64,
    /// Hip angle where it occurs, rad.
    pub at_hip_rad: f64,
}

/// The outcome of a whole-stroke check.
#[derive(Debug, Clone, PartialEq)]
pub struct StrokeCheck {
    /// Every interference.
    pub interference: Vec<Finding>,
    /// The least distance of every checked pair (ground included).
    pub clearances: Vec<Clearance>,
    /// Grid step, rad of hip.
    pub step_rad: f64,
    /// Grid points where the leg was placed.
    pub placements: usize,
    /// Hip angles where the linkage did not assemble (not checked there).
    pub unassembled: usize,
}

/// One entry per pair of part names (the body is a strut and an outline), keeping the least.
fn merge_clearances(all: Vec<Clearance>) -> Vec<Clearance> {
    let mut out: Vec<Clearance> = Vec::new();
    for c in all {
        match out.iter_mut().find(|o| o.parts == c.parts) {
            Some(o) if c.min_m < o.min_m => *o = c,
            Some(_) => {}
            None => out.push(c),
        }
    }
    out
}

/// Findings of the same pair of part names with overlapping hip ranges become one.
fn merge_findings(all: Vec<Finding>) -> Vec<Finding> {
    let mut out: Vec<Finding> = Vec::new();
    for f in all {
        let (lo, hi) = (f.hip_from_rad.min(f.hip_to_rad), f.hip_from_rad.max(f.hip_to_rad));
        let same = out.iter_mut().find(|o| {
            let (olo, ohi) = (o.hip_from_rad.min(o.hip_to_rad), o.hip_from_rad.max(o.hip_to_rad));
            o.parts == f.parts && lo <= ohi && olo <= hi
        });
        match same {
            Some(o) => {
                let down = o.hip_to_rad < o.hip_from_rad;
                let (nlo, nhi) =
                    (lo.min(o.hip_from_rad.min(o.hip_to_rad)), hi.max(o.hip_from_rad.max(o.hip_to_rad)));
                (o.hip_from_rad, o.hip_to_rad) = if down { (nhi, nlo) } else { (nlo, nhi) };
                o.depth_m = o.depth_m.max(f.depth_m);
            }
            None => out.push(f),
        }
    }
    out
}

/// The leg geometry of a synthesised leg at a hip angle.
pub fn linkage_geometry(leg: &LegLinkage, hip_rad: f64) -> Option<LegGeometry> {
    Some(geometry_of_state(leg, &leg.solve_pins(hip_rad)?, hip_rad))
}

/// [`linkage_geometry`] of a state the leg is already solved in at `hip_rad`.
pub fn geometry_of_state(leg: &LegLinkage, st: &crate::kinematics::LinkagePins, hip_rad: f64) -> LegGeometry {
    geometry_of_pose(leg, crate::kinematics::pose(&leg.segments, &st.posture), st, hip_rad)
}

/// [`geometry_of_state`] with the leg's pose at the state already made
/// ([`crate::kinematics::pose`] of its posture): the same bits.
pub fn geometry_of_pose(
    leg: &LegLinkage,
    pose: crate::kinematics::LegPose,
    st: &crate::kinematics::LinkagePins,
    hip_rad: f64,
) -> LegGeometry {
    let w = leg.pose_of_leg(pose, st);
    LegGeometry { leg: w.leg, fourbars: w.pins.map(Some), heel_m: leg.segments.heel_m, hip_rad }
}

/// One checked pair: a part index, or the ground.
#[derive(Debug, Clone, Copy)]
enum Other {
    Part(usize),
    Ground,
}

/// Checks every pair over the hip range [hip_from, hip_to] with the given accuracy.
pub fn check_stroke(
    layout: &Layout,
    hip_from_rad: f64,
    hip_to_rad: f64,
    geometry: &dyn Fn(f64) -> Option<LegGeometry>,
    tolerance_m: f64,
) -> StrokeCheck {
    walk_stroke(layout, hip_from_rad, hip_to_rad, geometry, tolerance_m, None)
}

/// Which pairs come within `within_m` somewhere over the hip range: [`check_stroke`]
/// with each pair's walk ended where its distance first falls below `within_m`.
///
/// Each pair walks the grid on its own history, so a pair walks as in [`check_stroke`]
/// until it falls below `within_m`. A clearance below `within_m` is then only some
/// distance the pair reaches (the walk looks no further), and no interference is
/// recorded (`within_m` is at least the layout's clearance). A pair whose least distance
/// on the grid stays above `within_m` by the grid's accuracy (the tolerance and 2 %, the
/// floor its walk keeps) is left at that distance, not refined between grid points; the
/// others are refined as [`check_stroke`] refines them. So `min_m < within_m` is decided
/// as [`check_stroke`] decides it. This is what the plate stack asks of the parts as if
/// in one layer, where a pair that overlaps would otherwise be followed in small steps
/// through the overlap, and every pair refined.
pub fn pairs_within(
    layout: &Layout,
    hip_from_rad: f64,
    hip_to_rad: f64,
    geometry: &dyn Fn(f64) -> Option<LegGeometry>,
    within_m: f64,
    tolerance_m: f64,
) -> StrokeCheck {
    walk_stroke(layout, hip_from_rad, hip_to_rad, geometry, tolerance_m, Some(within_m))
}

/// [`check_stroke`], with each pair's walk ended below `stop_below_m` when given
/// ([`pairs_within`]).
fn walk_stroke(
    layout: &Layout,
    hip_from_rad: f64,
    hip_to_rad: f64,
    geometry: &dyn Fn(f64) -> Option<LegGeometry>,
    tolerance_m: f64,
    stop_below_m: Option<f64>,
) -> StrokeCheck {
    let span = hip_to_rad - hip_from_rad;
    let nparts = layout.parts.len();
    // Coarse pass: speed bound of every part per radian of hip.
    const COARSE: usize = 256;
    let mut speed = vec![0.0_f64; nparts];
    let mut prev: Option<Vec<Vec<Point2<f64>>>> = None;
    let mut buf = Vec::new();
    for k in 0..=COARSE {
        let h = hip_from_rad + span * k as f64 / COARSE as f64;
        let Some(placed) = geometry(h).and_then(|g| layout.place(&g)) else {
            prev = None;
            continue;
        };
        let verts: Vec<Vec<Point2<f64>>> = placed
            .iter()
            .map(|p| {
                buf.clear();
                layout.vertices(p, &mut buf);
                buf.clone()
            })
            .collect();
        if let Some(pv) = &prev {
            let dh = (span / COARSE as f64).abs();
            for i in 0..nparts {
                for (a, b) in pv[i].iter().zip(&verts[i]) {
                    speed[i] = speed[i].max((b - a).norm() / dh);
                }
            }
        }
        prev = Some(verts);
    }
    for s in &mut speed {
        *s = *s * 1.25 + 1e-9;
    }

    let mut checks: Vec<(Other, usize)> = layout.pairs.iter().map(|&(i, j)| (Other::Part(j), i)).collect();
    checks.extend(layout.grounded.iter().map(|&i| (Other::Ground, i)));
    let rel = |o: &Other, i: usize| speed[i] + if let Other::Part(j) = o { speed[*j] } else { 0.0 };
    let v_max = checks.iter().map(|(o, i)| rel(o, *i)).fold(1e-9, f64::max);
    let n = ((v_max * span.abs() / tolerance_m).ceil() as usize).clamp(COARSE, 2_000_000);
    let h = span / n as f64;

    let dist = |o: &Other, i: usize, placed: &[Placed]| match o {
        Other::Part(j) => layout.distance(&placed[i], &placed[*j]),
        Other::Ground => layout.ground_distance(&layout.parts[i], &placed[i]),
    };
    let name = |o: &Other| match o {
        Other::Part(j) => layout.parts[*j].name.clone(),
        Other::Ground => "ground".to_string(),
    };

    let c = layout.clearance_m;
    let mut interference = Vec::new();
    let mut clearances = Vec::new();
    // One walk along the grid for every pair at once: each pair steps from grid point to
    // grid point by what its distance and speed bound allow, and the leg is placed once
    // at each grid point some pair lands on, then dropped. (Each pair visits the grid
    // points it would visit alone, so the result is that of checking the pairs one by
    // one; the memory is that of one placement, whatever the step count.)
    struct Walk {
        next: usize,
        best: (f64, usize),
        open: Option<(usize, usize, f64)>, // (from, to, worst depth)
        found: Vec<(usize, usize, f64)>,
        stopped: bool,
    }
    let mut walks: Vec<Walk> = checks
        .iter()
        .map(|_| Walk { next: 0, best: (f64::INFINITY, 0), open: None, found: Vec::new(), stopped: false })
        .collect();
    let mut placements = 0usize;
    let mut unassembled = 0usize;
    while let Some(k) = walks.iter().map(|w| w.next).min().filter(|k| *k <= n) {
        placements += 1;
        let placed = geometry(hip_from_rad + h * k as f64).and_then(|g| layout.place(&g));
        for ((o, i), w) in checks.iter().zip(walks.iter_mut()).filter(|(_, w)| w.next == k) {
            let Some(placed) = &placed else {
                w.next = k + 1;
                continue;
            };
            let d = dist(o, *i, placed);
            if d < w.best.0 {
                w.best = (d, k);
            }
            if stop_below_m.is_some_and(|t| d < t) {
                // Decided: the pair comes within the bound (its walk ends here).
                w.next = usize::MAX;
                w.stopped = true;
                continue;
            }
            if d < c {
                let (from, depth) = match w.open {
                    Some((f, _, wd)) => (f, wd.max(c - d)),
                    None => (k, c - d),
                };
                w.open = Some((from, k, depth));
                // Inside an interference the pair stays inside for as many steps as its
                // distance needs to climb back to the clearance; the depth between two
                // grid points is within max(tolerance, 2 % of the depth) of theirs.
                let step = rel(o, *i) * h.abs();
                let inside = ((c - d) / step).floor();
                let depth_ok = (2.0 * tolerance_m.max(0.02 * depth) / step).floor();
                let skip = inside.min(depth_ok);
                // The last grid point is visited, so an interference that lasts to the
                // end of the stroke is found to end there.
                w.next = if k == n {
                    n + 1
                } else {
                    (k + if skip >= 1.0 { skip.min(n as f64) as usize } else { 1 }).min(n)
                };
                continue;
            }
            if let Some(found) = w.open.take() {
                w.found.push(found);
            }
            let floor = (w.best.0 - tolerance_m - 0.02 * w.best.0.abs()).min(c);
            let skip = ((d - floor) / (rel(o, *i) * h.abs())).floor();
            w.next = k + if skip >= 1.0 { skip.min(n as f64) as usize } else { 1 };
        }
        if placed.is_none() {
            unassembled += 1;
        }
    }
    for ((o, i), w) in checks.iter().zip(&mut walks) {
        w.found.extend(w.open.take());
        interference.extend(w.found.iter().map(|&(f, t, wd)| (*o, *i, f, t, wd)));
        let best = w.best;
        // Refine the least distance between the grid points about the best.
        let mut best_d = best.0;
        let mut best_h = hip_from_rad + h * best.1 as f64;
        // With a bound to decide (pairs_within), a pair that stayed above it with room
        // for the grid's accuracy (the floor its walk kept) is decided as it stands.
        let decided =
            w.stopped || stop_below_m.is_some_and(|t| best_d - tolerance_m - 0.02 * best_d.abs() >= t);
        if best_d.is_finite() && !decided {
            let f = |x: f64| {
                geometry(x).and_then(|g| layout.place(&g)).map_or(f64::INFINITY, |p| dist(o, *i, &p))
            };
            let (lo, hi) = (
                hip_from_rad + h * (best.1.saturating_sub(1)) as f64,
                hip_from_rad + h * (best.1 + 1).min(n) as f64,
            );
            let (x, fx) = crate::numeric::golden_section_min(f, lo, hi, 40, 0.0);
            if fx < best_d {
                best_d = fx;
                best_h = x;
            }
        }
        clearances.push(Clearance {
            parts: [layout.parts[*i].name.clone(), name(o)],
            min_m: best_d,
            at_hip_rad: best_h,
        });
    }
    let interference = interference
        .into_iter()
        .map(|(o, i, f, t, w)| Finding {
            parts: [layout.parts[i].name.clone(), name(&o)],
            hip_from_rad: hip_from_rad + h * f as f64,
            hip_to_rad: hip_from_rad + h * t as f64,
            depth_m: w,
        })
        .collect();
    StrokeCheck {
        interference: merge_findings(interference),
        clearances: merge_clearances(clearances),
        step_rad: h.abs(),
        placements,
        unassembled,
    }
}

/// Hip intervals of the searches' sampled interference check (the four-bar search's and
/// the leg-level search's).
pub const SEARCH_SAMPLES: usize = 24;

/// Extra clearance the searches' sampled check keeps, m, so that it errs on the safe side
/// of the whole-stroke check.
pub const SEARCH_MARGIN_M: f64 = 0.3e-3;

/// What the synthesis search checks a candidate four-bar against: the leg and the
/// four-bars already made, placed once at a few hip angles.
#[derive(Debug, Clone)]
pub struct SearchScene {
    layout: Layout,
    /// The hip samples, each placed once.
    samples: Vec<SceneSample>,
    /// (candidate part: 0 in horn, 1 coupler, 2 out horn; what it meets).
    checks: Vec<(usize, SceneOther)>,
    /// Whether any check is against a fixed part.
    any_fixed: bool,
    margin_m: f64,
    first: usize,
}

/// One hip sample of a [`SearchScene`]: what is the same for every candidate.
#[derive(Debug, Clone)]
struct SceneSample {
    /// The input's turn from the crouch, σ(θ_in − θ_in,crouch), rad.
    dphi_rad: f64,
    /// The four-bar frame in the leg (origin O_in, x toward O_out).
    iso: nalgebra::Isometry2<f64>,
    /// The fixed parts, placed (the candidate's own are placeholders).
    placed: Vec<Placed>,
    /// The bounding circle of each placed part that is a capsule (centre, radius).
    circles: Vec<Option<(Vector, f64)>>,
}

/// Whether the boxes about two capsules' centre lines lie more than `gap` apart along x
/// or along z (then so do the lines).
#[inline]
fn boxes_apart(x: &Capsule, y: &Capsule, gap: f64) -> bool {
    let (p, q) = (&x.segment, &y.segment);
    p.a.x.min(p.b.x) - q.a.x.max(q.b.x) > gap
        || q.a.x.min(q.b.x) - p.a.x.max(p.b.x) > gap
        || p.a.y.min(p.b.y) - q.a.y.max(q.b.y) > gap
        || q.a.y.min(q.b.y) - p.a.y.max(p.b.y) > gap
}

/// A capsule's bounding circle: its segment's midpoint, half its length plus its radius.
#[inline]
fn bounding_circle(x: &Capsule) -> (Vector, f64) {
    ((x.segment.a + x.segment.b) * 0.5, (x.segment.b - x.segment.a).length() * 0.5 + x.radius)
}

#[derive(Debug, Clone, Copy)]
enum SceneOther {
    Fixed(usize),
    Candidate(usize),
    Ground,
}

impl SearchScene {
    /// A scene for four-bar `fb` over the given geometries (its own pins are ignored).
    /// `margin_m` is extra clearance, so that the sampled check errs on the safe side.
    pub fn new(
        design: &Design,
        layout: Layout,
        fb: FourBarName,
        geometries: Vec<LegGeometry>,
        margin_m: f64,
    ) -> SearchScene {
        // The candidate's three parts: its input horn, coupler and output horn, in a row.
        let first = layout.parts.iter().position(|p| p.name == format!("{}_in_horn", fb.name())).unwrap_or(0);
        let mine = [first, first + 1, first + 2];
        let mut checks = Vec::new();
        for &(i, j) in &layout.pairs {
            match (mine.iter().position(|&m| m == i), mine.iter().position(|&m| m == j)) {
                (Some(a), Some(b)) => checks.push((a, SceneOther::Candidate(b))),
                (Some(a), None) => checks.push((a, SceneOther::Fixed(j))),
                (None, Some(b)) => checks.push((b, SceneOther::Fixed(i))),
                (None, None) => {}
            }
        }
        for &i in &layout.grounded {
            if let Some(a) = mine.iter().position(|&m| m == i) {
                checks.push((a, SceneOther::Ground));
            }
        }
        let spec = fb.spec();
        let samples = geometries
            .into_iter()
            .filter_map(|mut g| {
                // Place the fixed parts; the candidate's own are placed per candidate.
                let d = g.leg.tmt;
                g.fourbars[fb.index()] = Some(FourBarPins { o_in: d, o_out: d, a: d, b: d });
                let placed = layout.place(&g)?;
                let posture = design.gear.posture_at(g.hip_rad);
                let circles = placed
                    .iter()
                    .map(|p| match p {
                        Placed::Capsule(c) => Some(bounding_circle(c)),
                        Placed::Outline(_) => None,
                    })
                    .collect();
                Some(SceneSample {
                    dphi_rad: spec.sign * (posture.get(spec.input) - design.gear.crouch.get(spec.input)),
                    iso: spec.frame(&g.leg),
                    placed,
                    circles,
                })
            })
            .collect();
        let any_fixed = checks.iter().any(|(_, o)| matches!(o, SceneOther::Fixed(_)));
        SearchScene { layout, samples, checks, any_fixed, margin_m, first }
    }

    /// How far a candidate intrudes into the clearance (plus margin), summed over the
    /// samples and pairs, m; a sample where it does not assemble counts one link width.
    ///
    /// The sum may stop once it exceeds `stop_m` and return what it has (a search that
    /// only needs to know it is past a bar), or a lower bound of the whole sum that is past
    /// it; `f64::INFINITY` asks for the whole sum.
    pub fn violation(&self, s: &crate::synthesis::Synthesised, stop_m: f64) -> f64 {
        let r = self.layout.radius_m;
        let c = self.layout.clearance_m + self.margin_m;
        let mut total = 0.0;
        for fr in &self.samples {
            // The candidate's input at this sample: φ₁ plus the input's turn from the crouch.
            let Some((pa, pb)) = s.fourbar.pin_points(s.phi1_rad + fr.dphi_rad, s.branch) else {
                total += 2.0 * r;
                if total > stop_m {
                    break;
                }
                continue;
            };
            let iso = &fr.iso;
            let v = |q: Point2<f64>| Vector::new(q.x, q.y);
            let (o_in, o_out) = (v(iso * Point2::origin()), v(iso * Point2::new(s.fourbar.d_m, 0.0)));
            let (a, b) = (v(iso * pa), v(iso * pb));
            let mine = [Capsule::new(o_in, a, r), Capsule::new(a, b, r), Capsule::new(o_out, b, r)];
            // (Only scenes with fixed capsules compare bounding circles.)
            let mine_circles =
                if self.any_fixed { mine.map(|x| bounding_circle(&x)) } else { [(Vector::ZERO, 0.0); 3] };
            for (k, other) in &self.checks {
                // Bounding circles first: most pairs are far apart.
                if let SceneOther::Fixed(j) = other
                    && let Some((mb, rb)) = fr.circles[*j]
                {
                    let (ma, ra) = mine_circles[*k];
                    if (ma - mb).length() - ra - rb >= c {
                        continue;
                    }
                }
                // A crossing pair adds at least c (its distance is at most 0): `None` when
                // the sum is past the bar with that alone, so it is past it whole.
                let capsules = |x: &Capsule, y: &Capsule| match distance_apart(x, y) {
                    Some(d) => Some(d),
                    None if total + c > stop_m => None,
                    None => Some(distance_crossing(x, y)),
                };
                let d = match other {
                    SceneOther::Candidate(j) => capsules(&mine[*k], &mine[*j]),
                    SceneOther::Fixed(j) => match &fr.placed[*j] {
                        Placed::Capsule(y) => capsules(&mine[*k], y),
                        p => Some(self.layout.distance(&Placed::Capsule(mine[*k]), p)),
                    },
                    SceneOther::Ground => Some(
                        self.layout
                            .ground_distance(&self.layout.parts[self.first + k], &Placed::Capsule(mine[*k])),
                    ),
                };
                let Some(d) = d else { return total + c };
                total += (c - d).max(0.0);
                if total > stop_m {
                    return total;
                }
            }
        }
        total
    }
}

/// The geometry the search sees for four-bar `fb` at a hip angle: the leg on the gear
/// line, the four-bars already made solved from their gear-model inputs, and the
/// candidate solved likewise.
pub fn search_geometry(
    design: &Design,
    made: &[Option<crate::synthesis::Synthesised>; 3],
    hip_rad: f64,
) -> Option<LegGeometry> {
    let posture = design.gear.posture_at(hip_rad);
    let leg = crate::kinematics::pose(&design.segments, &posture);
    let c = &design.gear.crouch;
    let mut pins = [None; 3];
    for spec in &FOURBARS {
        let i = spec.name.index();
        let Some(s) = &made[i] else { continue };
        let phi = spec.input_angle(s.phi1_rad, &posture, c);
        let p = s.fourbar.solve(phi, s.branch)?;
        let iso = spec.frame(&leg);
        pins[i] = Some(FourBarPins {
            o_in: iso * Point2::origin(),
            o_out: iso * Point2::new(s.fourbar.d_m, 0.0),
            a: iso * p.a_pin,
            b: iso * p.b_pin,
        });
    }
    Some(LegGeometry { leg, fourbars: pins, heel_m: design.segments.heel_m, hip_rad })
}

/// The plate stack of a synthesised leg ([`crate::stack`]) and the whole-stroke
/// interference check of its plates.
///
/// Every pair of parts is first checked as if in one layer ([`Layout::every_pair`]): a
/// pair that comes within the clearance (plus the check's tolerance, so that the second
/// check cannot find it at fault by rounding) must not share a layer. The stack solved
/// from that is then checked as built ([`Layout::of_stack`]).
pub fn plate_stack(
    design: &Design,
    linkage: &LegLinkage,
    parts: &Parts,
    tolerance_m: f64,
) -> (Stack, StrokeCheck) {
    let g = &design.gear;
    let geometry = |h| linkage_geometry(linkage, h);
    let (from, to) = (g.crouch.hip_rad, g.extended.hip_rad);
    let within_m = design.fabrication.clearance_m + tolerance_m;
    let near = pairs_within(&Layout::every_pair(design, parts), from, to, &geometry, within_m, tolerance_m);
    let pins = crate::stack::pin_anchors(parts);
    let n = parts.parts.len() + pins.len();
    let index = |name: &str| {
        parts.parts.iter().position(|p| p.name == name).or_else(|| {
            let k =
                pins.iter().position(|x| format!("spacer {}", x.hole_name().unwrap_or_default()) == name)?;
            Some(parts.parts.len() + k)
        })
    };
    let mut close = vec![vec![false; n]; n];
    for c in near.clearances.iter().filter(|c| c.min_m < within_m) {
        if let (Some(i), Some(j)) = (index(&c.parts[0]), index(&c.parts[1])) {
            close[i][j] = true;
            close[j][i] = true;
        }
    }
    let stack = crate::stack::solve(design, parts, &|i, j| close[i][j]);
    let check = check_stroke(&Layout::of_stack(design, parts, &stack), from, to, &geometry, tolerance_m);
    (stack, check)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The boxes' cull only passes over pairs the distance puts further apart: for
    /// capsules scattered over a 0.1 m square (lengths to 0.1 m, radii to 5 mm), wherever
    /// [`boxes_apart`] says their centre lines' boxes lie more than `gap` apart, the
    /// capsules' distance (parry's contact query, the independent construction) exceeds
    /// `gap` less the radii; and the cull does pass over some.
    #[test]
    fn capsules_whose_boxes_lie_apart_are_that_far_apart() {
        let mut seed = 11u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut apart, mut near) = (0, 0);
        for _ in 0..20_000 {
            let mut capsule = || {
                let a = Vector::new(0.1 * next(), 0.1 * next());
                let (len, angle) = (0.1 * next(), std::f64::consts::TAU * next());
                Capsule::new(a, a + len * Vector::new(angle.cos(), angle.sin()), 0.005 * next())
            };
            let (x, y) = (capsule(), capsule());
            let gap = x.radius + y.radius + 0.002 * next();
            if boxes_apart(&x, &y, gap) {
                let id = Pose::IDENTITY;
                let d = query::distance(&id, &x, &id, &y).expect("capsules").distance;
                assert!(d > gap - x.radius - y.radius, "{x:?}, {y:?}: {d} against {gap}");
                apart += 1;
            } else {
                near += 1;
            }
        }
        assert!(apart > 0 && near > 0, "{apart} apart, {near} near");
    }

    /// A layout with more parts than [`Layout::intrusion_walk`] places on the stack
    /// takes the heap, with the same figures: the rook's layout with its parts repeated
    /// past the buffer (the pairs and the grounded parts those of the first copy),
    /// against the layout itself, to the bit, at 25 hips with a margin wide enough that
    /// pairs intrude.
    #[test]
    fn a_layout_past_the_stack_buffer_measures_the_same() {
        let text = crate::templates::template("rook").expect("the rook template");
        let design = Design::from_toml_str(text, "rook.toml").expect("the rook");
        let an = crate::pipeline::analyse(&design, &crate::pipeline::Options::default()).expect("its leg");
        let layout = Layout::new(&design, [true; 3]);
        assert!(layout.parts.len() <= ON_STACK, "the rook's parts fit the buffer");
        let mut big = layout.clone();
        while big.parts.len() <= ON_STACK {
            big.parts.extend(layout.parts.iter().cloned());
        }
        let mut intruding = 0;
        for k in 0..=24 {
            let hip = design.gear.hip_at_fraction(k as f64 / 24.0);
            let g = linkage_geometry(&an.linkage, hip).expect("the rook's leg assembles");
            let (a, b) = (layout.intrusion_beyond(&g, 5e-3, &[]), big.intrusion_beyond(&g, 5e-3, &[]));
            assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "at hip {k} of 24");
            intruding += usize::from(a.is_some_and(|d| d > 0.0));
        }
        assert!(intruding > 0, "the margin makes pairs intrude");
    }
}
