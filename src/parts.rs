//! The one part model: every physical part of the leg (segments, the body, the horns
//! and couplers of the four-bars) as one [`Part`] with its name, kind, rigid body, the
//! two anchors of its bar, the pins it carries, its layer, its mass and its inertia.
//! The interference shapes, the mass layout, the robot descriptions' links and the
//! drawings are all made from [`Parts`].
//!
//! Mass layout:
//! - Each horn and coupler is a plate of `thickness` × `link_width` × its pin-to-pin
//!   length at `density`. Together they may take at most half the leg mass (scaled down
//!   to that if they would weigh more).
//! - The segments (toe, foot, shin, thigh) share the rest of `mass.leg` by length,
//!   unless `[mass.parts]` gives a segment's mass.
//! - The body is the point of `mass.body` at the Cg with `body_inertia`; its bar (the
//!   hip → Cg strut) carries no mass of its own.
//!
//! A bar of mass m and length L has its centre of mass at its midpoint and the inertia
//! m(L² + w²)/12 about it (a w-wide plate, w = link_width), about the pitch axis.
//!
//! Entry points: [`Parts::for_linkage`], [`Parts::for_gear`], [`Parts::for_search`],
//! [`Parts::place`].

use crate::design::Design;
use crate::kinematics::{Anchor, FOURBARS, FourBarName, Rigid, SEGMENTS, WorldPose};
use nalgebra::{Point2, Vector2};

/// What a part is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PartKind {
    /// A leg segment (toe, foot, shin, thigh).
    Segment,
    /// The body: its hip → Cg strut, its mass at the Cg, its outline.
    Body,
    /// A four-bar's input horn.
    InHorn(FourBarName),
    /// A four-bar's coupler.
    Coupler(FourBarName),
    /// A four-bar's output horn.
    OutHorn(FourBarName),
}

/// One physical part.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// Its name (`shin`, `knee_out_horn`, …, `body`).
    pub name: String,
    /// What it is.
    pub kind: PartKind,
    /// The rigid body it belongs to.
    pub rigid: Rigid,
    /// One end of its bar.
    pub a: Anchor,
    /// The other end.
    pub b: Anchor,
    /// Where pins join it to other parts.
    pub pins: Vec<Anchor>,
    /// Its layer: in the search's interference check, the design's (0 for the segments,
    /// each four-bar's `layer` for its parts); in a leg's analysis, its plate's
    /// ([`crate::stack::Stack::layered`]).
    pub layer: i64,
    /// Mass, kg (0 where the layout does not size it).
    pub mass_kg: f64,
    /// Inertia about its own centre of mass (pitch axis), kg·m².
    pub inertia_kgm2: f64,
}

impl Part {
    /// Whether this is the body (its mass sits at the Cg, not at its bar's midpoint).
    pub fn is_body(&self) -> bool {
        self.kind == PartKind::Body
    }

    /// Whether it is the toe segment (on the ground by definition).
    pub fn is_toe_segment(&self) -> bool {
        self.kind == PartKind::Segment && self.rigid == Rigid::Toe
    }

    /// The stretch of its bar (ends `a`, `b` at a pose) that may meet the ground, for a
    /// part that is not the body: `None` for the parts rigid with the toe (they lie on
    /// the ground by definition) and for a bar no longer than `link_width_m` pinned at
    /// the Tmt. A part pinned to the toe at the Tmt touches the ground there by
    /// construction, so, as in the interference check, it is exempt within one link
    /// width of that pin: its stretch starts one link width from it. The collision
    /// model of the robot descriptions and the jump's part–ground event both use it.
    pub fn ground_stretch(
        &self,
        a: Point2<f64>,
        b: Point2<f64>,
        link_width_m: f64,
    ) -> Option<(Point2<f64>, Point2<f64>)> {
        if self.rigid == Rigid::Toe {
            return None;
        }
        if !self.pins.contains(&Anchor::Tmt) {
            return Some((a, b));
        }
        let (tmt_end, other) = if self.a == Anchor::Tmt { (a, b) } else { (b, a) };
        let d = other - tmt_end;
        if d.norm() <= link_width_m {
            return None;
        }
        let moved = tmt_end + d * (link_width_m / d.norm());
        Some(if self.a == Anchor::Tmt { (moved, other) } else { (other, moved) })
    }
}

/// Where a part is at a pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PartPlace {
    /// Centre of mass in the leg frame.
    pub com: Point2<f64>,
    /// Direction of the bar (the body: of the hip → Cg line), rad.
    pub angle_rad: f64,
}

/// Every part of a leg.
#[derive(Debug, Clone, PartialEq)]
pub struct Parts {
    /// The four-bars' parts first (input horn, coupler, output horn of each, in series
    /// order), then the segments from the toe up, the body last.
    pub parts: Vec<Part>,
    /// Heel length, m (to place the toe bar).
    pub heel_m: f64,
}

impl Parts {
    /// The parts of the synthesised leg, the four-bars' links sized from their lengths
    /// ([a, b, c] of each four-bar).
    pub fn for_linkage(design: &Design, link_lengths_m: [[f64; 3]; 3]) -> Parts {
        Parts::build(design, [true; 3], Some(link_lengths_m))
    }

    /// The gear model's parts: the segments and the body, the whole leg mass on the segments.
    pub fn for_gear(design: &Design) -> Parts {
        Parts::build(design, [false; 3], None)
    }

    /// The parts the synthesis search checks: the four-bars marked `present`, unsized.
    pub fn for_search(design: &Design, present: [bool; 3]) -> Parts {
        Parts::build(design, present, None)
    }

    fn build(design: &Design, present: [bool; 3], links: Option<[[f64; 3]; 3]>) -> Parts {
        let f = &design.fabrication;
        let w = f.link_width_m;
        let bar = |m: f64, l: f64| m * (l * l + w * w) / 12.0;
        let plate = |l: f64| f.thickness_m * w * l * f.density_kg_m3;
        let mut parts = Vec::new();
        let mut link_mass = 0.0;
        let scale = match links {
            Some(links) => {
                let total: f64 = links.iter().flatten().map(|&l| plate(l)).sum();
                if total > 0.5 * design.masses.leg_kg { 0.5 * design.masses.leg_kg / total } else { 1.0 }
            }
            None => 0.0,
        };
        for spec in FOURBARS.iter().filter(|s| present[s.name.index()]) {
            let fb = spec.name;
            let i = fb.index();
            let (o_in, o_out) = (Anchor::joint(spec.input), Anchor::joint(spec.output));
            let lengths = links.map(|l| l[i]);
            let [a, b, c] = lengths.unwrap_or([0.0; 3]);
            let layer = design.linkage.layers[i];
            for (suffix, kind, rigid, pa, pb, l) in [
                ("in_horn", PartKind::InHorn(fb), spec.input_body, o_in, Anchor::PinA(fb), a),
                ("coupler", PartKind::Coupler(fb), Rigid::Coupler(fb), Anchor::PinA(fb), Anchor::PinB(fb), c),
                ("out_horn", PartKind::OutHorn(fb), spec.output_body, o_out, Anchor::PinB(fb), b),
            ] {
                let m = plate(l) * scale;
                link_mass += m;
                parts.push(Part {
                    name: format!("{}_{suffix}", spec.label),
                    kind,
                    rigid,
                    a: pa,
                    b: pb,
                    pins: vec![pa, pb],
                    layer,
                    mass_kg: m,
                    inertia_kgm2: bar(m, l),
                });
            }
        }
        let s = &design.segments;
        let legs = &SEGMENTS[..4];
        let given: f64 = design.masses.parts_kg.iter().flatten().sum();
        let free_len: f64 = legs
            .iter()
            .zip(design.masses.parts_kg)
            .filter(|(_, g)| g.is_none())
            .map(|(x, _)| x.rigid.length_m(s))
            .sum();
        let rest = (design.masses.leg_kg - link_mass - given).max(0.0);
        for (seg, g) in legs.iter().zip(design.masses.parts_kg) {
            let l = seg.rigid.length_m(s);
            let m = g.unwrap_or(if free_len > 0.0 { rest * l / free_len } else { 0.0 });
            // The toe reaches back to the heel only when there is one.
            let from = if seg.from == Anchor::Heel && s.heel_m <= 0.0 { Anchor::Tmt } else { seg.from };
            parts.push(Part {
                name: seg.name.into(),
                kind: PartKind::Segment,
                rigid: seg.rigid,
                a: from,
                b: seg.to,
                pins: seg.pins.to_vec(),
                layer: 0,
                mass_kg: m,
                inertia_kgm2: bar(m, l),
            });
        }
        let body = &SEGMENTS[4];
        parts.push(Part {
            name: body.name.into(),
            kind: PartKind::Body,
            rigid: body.rigid,
            a: body.from,
            b: body.to,
            pins: body.pins.to_vec(),
            layer: 0,
            mass_kg: design.masses.body_kg,
            inertia_kgm2: design.masses.body_inertia_kgm2,
        });
        Parts { parts, heel_m: s.heel_m }
    }

    /// Where a part is at a pose.
    pub fn place(&self, p: &Part, w: &WorldPose) -> PartPlace {
        if p.is_body() {
            return PartPlace { com: Anchor::Cg.at(w, self.heel_m), angle_rad: w.leg.dir.body_rad };
        }
        let (a, b) = (p.a.at(w, self.heel_m), p.b.at(w, self.heel_m));
        let d: Vector2<f64> = b - a;
        PartPlace { com: Point2::from((a.coords + b.coords) * 0.5), angle_rad: d.y.atan2(d.x) }
    }

    /// A part's centre of mass at a pose: [`Parts::place`]'s, without its angle.
    pub fn com_of(&self, p: &Part, w: &WorldPose) -> Point2<f64> {
        if p.is_body() {
            return Anchor::Cg.at(w, self.heel_m);
        }
        let (a, b) = (p.a.at(w, self.heel_m), p.b.at(w, self.heel_m));
        Point2::from((a.coords + b.coords) * 0.5)
    }

    /// The parts of one rigid body.
    pub fn of(&self, r: Rigid) -> impl Iterator<Item = &Part> {
        self.parts.iter().filter(move |p| p.rigid == r)
    }

    /// The parts with mass that move with the leg (every part but the body and the parts
    /// rigid with the toe).
    pub fn moving_leg_parts(&self) -> impl Iterator<Item = &Part> {
        self.parts.iter().filter(|p| !p.is_body() && p.rigid != Rigid::Toe)
    }

    /// Total leg mass (every part but the body), kg.
    pub fn leg_mass_kg(&self) -> f64 {
        self.parts.iter().filter(|p| !p.is_body()).map(|p| p.mass_kg).sum()
    }

    /// Total mass, kg.
    pub fn total_mass_kg(&self) -> f64 {
        self.parts.iter().map(|p| p.mass_kg).sum()
    }

    /// The whole robot's centre of mass at a pose.
    pub fn total_com(&self, w: &WorldPose) -> Point2<f64> {
        let (mut m, mut s) = (0.0, Vector2::zeros());
        for p in &self.parts {
            m += p.mass_kg;
            s += p.mass_kg * self.com_of(p, w).coords;
        }
        Point2::from(s / m)
    }
}
