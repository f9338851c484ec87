//! The leg's mass layout: every part as a uniform bar between two points of the leg,
//! grouped into the rigid bodies of the mechanism.
//!
//! - Each horn and coupler is a plate of `thickness` × `link_width` × its pin-to-pin
//!   length at `density`. Together they may take at most half the leg mass (scaled down
//!   to that if they would weigh more).
//! - The segments (toe, foot, shin, thigh) share the rest of `mass.leg` by length,
//!   unless `[mass.parts]` gives a segment's mass.
//! - The body is the point of `mass.body` at the Cg with `body_inertia`.
//!
//! A bar of mass m and length L has its centre of mass at its midpoint and the inertia
//! m(L² + w²)/12 about it (a w-wide plate, w = link_width), about the pitch axis.
//!
//! Entry points: [`MassLayout::for_linkage`], [`MassLayout::for_gear`], [`MassLayout::parts`].

use crate::design::Design;
use crate::leg::LegPose;
use crate::linkage::{FourBarName, FourBarPins, WorldPose};
use nalgebra::{Point2, Vector2};

/// A point of the leg a part is drawn between (shared by the mass layout, the
/// interference check and the exporters).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// Heel contact (x = −heel).
    Heel,
    /// Toe tip.
    ToeTip,
    /// Tmt joint.
    Tmt,
    /// Ankle.
    Ankle,
    /// Knee.
    Knee,
    /// Hip.
    Hip,
    /// Body Cg.
    Cg,
    /// Input horn pin of a four-bar.
    PinA(FourBarName),
    /// Output horn pin of a four-bar.
    PinB(FourBarName),
}

impl Anchor {
    /// The point in the leg frame at a pose.
    pub fn at(self, w: &WorldPose, heel_m: f64) -> Point2<f64> {
        self.at_partial(&w.leg, &w.pins.map(Some), heel_m).expect("every pin is given")
    }

    /// The point where only some four-bars exist yet (`None`: that four-bar's pin).
    pub fn at_partial(
        self,
        l: &LegPose,
        pins: &[Option<FourBarPins>; 3],
        heel_m: f64,
    ) -> Option<Point2<f64>> {
        Some(match self {
            Anchor::Heel => Point2::new(-heel_m, 0.0),
            Anchor::ToeTip => l.toe_tip,
            Anchor::Tmt => l.tmt,
            Anchor::Ankle => l.ankle,
            Anchor::Knee => l.knee,
            Anchor::Hip => l.hip,
            Anchor::Cg => l.cg,
            Anchor::PinA(f) => pins[f.index()]?.a,
            Anchor::PinB(f) => pins[f.index()]?.b,
        })
    }
}

/// The rigid bodies of the mechanism.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Rigid {
    /// The body (root).
    Body,
    /// Thigh.
    Thigh,
    /// Shin.
    Shin,
    /// Foot.
    Foot,
    /// Toe (on the ground).
    Toe,
    /// A four-bar's coupler.
    Coupler(FourBarName),
}

impl Rigid {
    /// The link name in the robot descriptions.
    pub fn name(self) -> String {
        match self {
            Rigid::Body => "body".into(),
            Rigid::Thigh => "thigh".into(),
            Rigid::Shin => "shin".into(),
            Rigid::Foot => "foot".into(),
            Rigid::Toe => "toe".into(),
            Rigid::Coupler(f) => format!("{}_coupler", f.name()),
        }
    }
}

/// One massive part: a bar between two anchors (or the body's point mass).
#[derive(Debug, Clone, PartialEq)]
pub struct PartMass {
    /// Its name (`shin`, `knee_out_horn`, …, `body`).
    pub name: String,
    /// The rigid body it belongs to.
    pub rigid: Rigid,
    /// From.
    pub a: Anchor,
    /// To (the same as `a` for the body's point mass).
    pub b: Anchor,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Inertia about its own centre of mass (pitch axis), kg·m².
    pub inertia_kgm2: f64,
}

/// Where a part is at a pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PartPlace {
    /// Centre of mass in the leg frame.
    pub com: Point2<f64>,
    /// Direction of the bar, rad.
    pub angle_rad: f64,
}

/// The mass layout of a leg.
#[derive(Debug, Clone, PartialEq)]
pub struct MassLayout {
    /// Every part, the body last.
    pub parts: Vec<PartMass>,
    /// Heel length, m (to place the toe bar).
    pub heel_m: f64,
}

impl MassLayout {
    /// The layout with the four-bars' links, their lengths from the synthesised leg.
    pub fn for_linkage(design: &Design, link_lengths_m: [[f64; 3]; 3]) -> MassLayout {
        MassLayout::build(design, Some(link_lengths_m))
    }

    /// The gear model's layout: the whole leg mass on the segments.
    pub fn for_gear(design: &Design) -> MassLayout {
        MassLayout::build(design, None)
    }

    fn build(design: &Design, links: Option<[[f64; 3]; 3]>) -> MassLayout {
        let f = &design.fabrication;
        let w = f.link_width_m;
        let bar = |m: f64, l: f64| m * (l * l + w * w) / 12.0;
        let mut parts = Vec::new();
        let mut link_mass = 0.0;
        if let Some(links) = links {
            let plate = |l: f64| f.thickness_m * w * l * f.density_kg_m3;
            let total: f64 = links.iter().flatten().map(|&l| plate(l)).sum();
            let scale =
                if total > 0.5 * design.masses.leg_kg { 0.5 * design.masses.leg_kg / total } else { 1.0 };
            for fb in FourBarName::ALL {
                let [a, b, c] = links[fb.index()];
                let (o_in, o_out) = match fb {
                    FourBarName::Knee => (Anchor::Hip, Anchor::Knee),
                    FourBarName::Ankle => (Anchor::Knee, Anchor::Ankle),
                    FourBarName::Tmt => (Anchor::Ankle, Anchor::Tmt),
                };
                let rigid_in = match fb {
                    FourBarName::Knee => Rigid::Body,
                    FourBarName::Ankle => Rigid::Thigh,
                    FourBarName::Tmt => Rigid::Shin,
                };
                let rigid_out = match fb {
                    FourBarName::Knee => Rigid::Shin,
                    FourBarName::Ankle => Rigid::Foot,
                    FourBarName::Tmt => Rigid::Toe,
                };
                for (name, rigid, pa, pb, l) in [
                    ("in_horn", rigid_in, o_in, Anchor::PinA(fb), a),
                    ("coupler", Rigid::Coupler(fb), Anchor::PinA(fb), Anchor::PinB(fb), c),
                    ("out_horn", rigid_out, o_out, Anchor::PinB(fb), b),
                ] {
                    let m = plate(l) * scale;
                    link_mass += m;
                    parts.push(PartMass {
                        name: format!("{}_{name}", fb.name()),
                        rigid,
                        a: pa,
                        b: pb,
                        mass_kg: m,
                        inertia_kgm2: bar(m, l),
                    });
                }
            }
        }
        let s = &design.segments;
        let segs = [
            ("toe", Rigid::Toe, Anchor::Heel, Anchor::ToeTip, s.toe_m + s.heel_m),
            ("foot", Rigid::Foot, Anchor::Tmt, Anchor::Ankle, s.foot_m),
            ("shin", Rigid::Shin, Anchor::Ankle, Anchor::Knee, s.shin_m),
            ("thigh", Rigid::Thigh, Anchor::Knee, Anchor::Hip, s.thigh_m),
        ];
        let given: f64 = design.masses.parts_kg.iter().flatten().sum();
        let free_len: f64 =
            segs.iter().zip(design.masses.parts_kg).filter(|(_, g)| g.is_none()).map(|(x, _)| x.4).sum();
        let rest = (design.masses.leg_kg - link_mass - given).max(0.0);
        for ((name, rigid, a, b, l), g) in segs.into_iter().zip(design.masses.parts_kg) {
            let m = g.unwrap_or(if free_len > 0.0 { rest * l / free_len } else { 0.0 });
            parts.push(PartMass { name: name.into(), rigid, a, b, mass_kg: m, inertia_kgm2: bar(m, l) });
        }
        parts.push(PartMass {
            name: "body".into(),
            rigid: Rigid::Body,
            a: Anchor::Cg,
            b: Anchor::Cg,
            mass_kg: design.masses.body_kg,
            inertia_kgm2: design.masses.body_inertia_kgm2,
        });
        MassLayout { parts, heel_m: s.heel_m }
    }

    /// Where a part is at a pose.
    pub fn place(&self, p: &PartMass, w: &WorldPose) -> PartPlace {
        if p.a == p.b {
            return PartPlace { com: p.a.at(w, self.heel_m), angle_rad: w.leg.dir.body_rad };
        }
        let (a, b) = (p.a.at(w, self.heel_m), p.b.at(w, self.heel_m));
        let d: Vector2<f64> = b - a;
        PartPlace { com: Point2::from((a.coords + b.coords) * 0.5), angle_rad: d.y.atan2(d.x) }
    }

    /// Total leg mass in the layout (every part but the body), kg.
    pub fn leg_mass_kg(&self) -> f64 {
        self.parts.iter().filter(|p| p.name != "body").map(|p| p.mass_kg).sum()
    }

    /// The whole robot's centre of mass at a pose.
    pub fn total_com(&self, w: &WorldPose) -> Point2<f64> {
        let (mut m, mut s) = (0.0, Vector2::zeros());
        for p in &self.parts {
            m += p.mass_kg;
            s += p.mass_kg * self.place(p, w).com.coords;
        }
        Point2::from(s / m)
    }
}
