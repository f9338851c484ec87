//! The robot descriptions' collision geometry (`[export] collisions`), made from the
//! parts of the interference check so that parts that never meet there never meet in a
//! simulator either.
//!
//! - **Depth.** Every part is in its plate of the stack ([`crate::stack`],
//!   [`crate::stack::Stack::layered`]), `thickness` thick, centred at
//!   y = layer × (thickness + layer_gap) ([`crate::design::Fabrication::layer_y_m`]).
//!   Two neighbouring layers are `layer_gap` apart, so parts in different layers never
//!   touch, and no two plates pinned together share a layer.
//! - **Outline.** A link's planar outline is the capsule of the interference check
//!   (`link_width` wide about its pin-to-pin line), extruded: a box between the pins and
//!   a cylinder (axis y) at each pin. Two parts in one layer are as far apart as the
//!   check measured.
//! - **The body.** Its outline (a box of its length and height) sits beside the leg, past
//!   the last layer on the −y side, where it meets only the ground, unless `[body] layer`
//!   puts it in a layer (then it is a plate of that layer). Its hip → Cg strut is a line
//!   inside the body, not a plate: it has no collision of its own.
//! - **Pins.** Plates pinned together are in neighbouring layers, so no pair needs a
//!   filter. Every pair of rigid bodies joined by a pin is still listed in
//!   [`CollisionModel::pinned`] for the filters of the formats that have them (Drake's
//!   collision filter groups, MJCF `<exclude>`, PyBullet's `setCollisionFilterPair` from
//!   the loop sidecar), as a designer would filter a real pin joint.
//! - **Ground.** The heel and the toe tip carry the ground contacts: spheres of the link
//!   width at the toe's two ends, their bottoms on the toe's underside, as the MJCF's and
//!   synth's own contact circles (a cylinder would touch the ground along a line, and
//!   roll on a different radius when the toe tilts across). Parts
//!   pinned to the toe at the Tmt (the foot) touch the ground there by construction; as
//!   in the interference check they are exempt within one link width of the pin, so
//!   their collision outline starts one link width from it.
//!
//! Modes: `layers` (all of the above), `ground-only` (the two ground contacts), `none`.
//!
//! Entry point: [`collision_model`].

use crate::design::{Collisions, Design};
use crate::frames::frame;
use crate::kinematics::{Anchor, Rigid, WorldPose};
use crate::parts::{Part, Parts};
use nalgebra::{Point2, Vector2};

/// A solid of the collision geometry, in its piece's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Solid {
    /// A box: along the piece's x, across the plane (y), and its height (z), m.
    Box([f64; 3]),
    /// A cylinder with its axis across the plane (y).
    Cylinder {
        /// Radius, m.
        radius_m: f64,
        /// Length along y, m.
        length_m: f64,
    },
    /// A sphere (the ground contacts, as the MJCF's).
    Sphere {
        /// Radius, m.
        radius_m: f64,
    },
}

/// What a piece is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The heel or toe-tip ground contact.
    Ground,
    /// A part's outline (self-collision, and the ground if it ever gets there).
    Part,
    /// An outline of a part rigid with the toe: it lies on the ground plane by
    /// definition, so formats that can (MJCF) keep it off the floor.
    ToePart,
}

/// One solid of one rigid body's collision geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    /// Unique name (`shin_box`, `heel_contact`, …).
    pub name: String,
    /// The rigid body it belongs to.
    pub rigid: Rigid,
    /// Its centre in the rigid body's frame: sagittal (x, z), m.
    pub at_m: Vector2<f64>,
    /// Its lateral position, m.
    pub y_m: f64,
    /// Its turn in the sagittal view (CCW), rad.
    pub angle_rad: f64,
    /// Its shape.
    pub solid: Solid,
    /// What it is for.
    pub role: Role,
}

/// The collision geometry of a robot description.
#[derive(Debug, Clone, PartialEq)]
pub struct CollisionModel {
    /// Every piece.
    pub pieces: Vec<Piece>,
    /// Pairs of rigid bodies joined by a pin (each once), to be filtered.
    pub pinned: Vec<(Rigid, Rigid)>,
}

/// The lateral centre of the body outline beside the leg, m: past the leg's last plate
/// on the −y side by one layer gap.
fn beside_leg_y_m(design: &Design, layout: &Parts) -> f64 {
    let fab = &design.fabrication;
    let lowest = layout.parts.iter().map(|p| fab.layer_y_m(p.layer)).fold(0.0, f64::min);
    lowest - fab.thickness_m / 2.0 - fab.layer_gap_m - design.body.height_m / 2.0
}

/// Pairs of different rigid bodies whose parts share a pin, in part order.
pub fn pinned_pairs(layout: &Parts) -> Vec<(Rigid, Rigid)> {
    let mut out: Vec<(Rigid, Rigid)> = Vec::new();
    for (i, p) in layout.parts.iter().enumerate() {
        for q in &layout.parts[i + 1..] {
            if p.rigid != q.rigid && p.pins.iter().any(|x| q.pins.contains(x)) {
                let pair = (p.rigid, q.rigid);
                if !out.contains(&pair) && !out.contains(&(pair.1, pair.0)) {
                    out.push(pair);
                }
            }
        }
    }
    out
}

/// A part's outline between two points of its rigid body's frame: a box and two
/// cylinders (the toe's end cylinders are the ground contacts).
fn capsule(p: &Part, a: Vector2<f64>, b: Vector2<f64>, design: &Design, out: &mut Vec<Piece>) {
    let fab = &design.fabrication;
    let (w, t) = (fab.link_width_m, fab.thickness_m);
    let y = fab.layer_y_m(p.layer);
    let d = b - a;
    let role = if p.rigid == Rigid::Toe { Role::ToePart } else { Role::Part };
    if d.norm() > 0.0 {
        out.push(Piece {
            name: format!("{}_box", p.name),
            rigid: p.rigid,
            at_m: (a + b) * 0.5,
            y_m: y,
            angle_rad: d.y.atan2(d.x),
            solid: Solid::Box([d.norm(), t, w]),
            role,
        });
    }
    if p.is_toe_segment() {
        return;
    }
    for (end, c) in [("a", a), ("b", b)] {
        out.push(Piece {
            name: format!("{}_end_{end}", p.name),
            rigid: p.rigid,
            at_m: c,
            y_m: y,
            angle_rad: 0.0,
            solid: Solid::Cylinder { radius_m: w / 2.0, length_m: t },
            role,
        });
    }
}

/// The collision geometry of the parts `layout` at the pose `w` (the pose the robot
/// description's frames are defined in), by the design's `[export] collisions`.
pub fn collision_model(design: &Design, layout: &Parts, w: &WorldPose) -> CollisionModel {
    let mode = design.export.collisions;
    let fab = &design.fabrication;
    let lw = fab.link_width_m;
    let mut pieces = Vec::new();
    if mode == Collisions::None {
        return CollisionModel { pieces, pinned: vec![] };
    }
    // The ground contacts, in the toe's frame (the leg frame).
    let toe = frame(Rigid::Toe, w);
    let s = &design.segments;
    for (name, x) in [("heel_contact", -s.heel_m), ("toe_tip_contact", s.toe_m)] {
        pieces.push(Piece {
            name: name.into(),
            rigid: Rigid::Toe,
            at_m: toe.local(Point2::new(x, 0.0)),
            y_m: 0.0,
            angle_rad: 0.0,
            solid: Solid::Sphere { radius_m: lw / 2.0 },
            role: Role::Ground,
        });
    }
    if mode == Collisions::GroundOnly {
        return CollisionModel { pieces, pinned: vec![] };
    }
    for p in &layout.parts {
        let f = frame(p.rigid, w);
        let (a, b) = (p.a.at(w, layout.heel_m), p.b.at(w, layout.heel_m));
        // Pinned to the toe at the Tmt: exempt from the ground within one link width.
        let (pa, pb) = match p.ground_stretch(a, b, lw) {
            Some(s) => s,
            None if p.rigid == Rigid::Toe => (a, b),
            None => continue,
        };
        if !p.is_body() {
            capsule(p, f.local(pa), f.local(pb), design, &mut pieces);
        }
        if p.is_body() {
            let (y, depth) = body_outline_y(design, layout);
            let c = f.local(Anchor::Cg.at(w, layout.heel_m));
            pieces.push(Piece {
                name: "body_outline_box".into(),
                rigid: Rigid::Body,
                at_m: c,
                y_m: y,
                angle_rad: w.leg.dir.body_rad - f.angle_rad,
                solid: Solid::Box([design.body.length_m, depth, design.body.height_m]),
                role: Role::Part,
            });
        }
    }
    CollisionModel { pieces, pinned: pinned_pairs(layout) }
}

/// Where the body's outline is drawn and collides: (lateral centre, lateral depth), m.
pub fn body_outline_y(design: &Design, layout: &Parts) -> (f64, f64) {
    match design.body.layer {
        Some(layer) => (design.fabrication.layer_y_m(layer), design.fabrication.thickness_m),
        None => (beside_leg_y_m(design, layout), design.body.height_m),
    }
}
