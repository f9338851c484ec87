//! Link frames of the robot descriptions (docs/outputs.md), composite masses, and the points
//! the exporters place in those frames.
//!
//! Every frame turns about the lateral axis y only, so a frame is its origin and the
//! CCW angle of its x axis in the sagittal view; its z is x turned +90°. A point
//! (u, v) in the frame is written `u 0 v`.
//!
//! | link | origin | x along |
//! |---|---|---|
//! | `body` | hip | hip → Cg |
//! | `thigh` | hip | hip → knee |
//! | `shin` | knee | knee → ankle |
//! | `foot` | ankle | ankle → Tmt |
//! | `toe` | Tmt | forward along the ground |
//! | `<fb>_coupler` | input horn pin A | A → B |

use crate::kinematics::LegLinkage;
use crate::kinematics::{FOURBARS, FourBarName, Rigid, WorldPose};
use crate::parts::Parts;
use nalgebra::{Point2, Vector2};
use std::f64::consts::PI;

/// A frame in the leg frame: origin and x angle (CCW).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame2 {
    /// Origin, m.
    pub origin: Point2<f64>,
    /// Angle of x, rad.
    pub angle_rad: f64,
}

impl Frame2 {
    /// A leg-frame point in this frame, (u, v).
    pub fn local(&self, p: Point2<f64>) -> Vector2<f64> {
        let d = p - self.origin;
        let (s, c) = self.angle_rad.sin_cos();
        Vector2::new(c * d.x + s * d.y, -s * d.x + c * d.y)
    }

    /// A point of this frame in the leg frame.
    pub fn world(&self, u: Vector2<f64>) -> Point2<f64> {
        let (s, c) = self.angle_rad.sin_cos();
        self.origin + Vector2::new(c * u.x - s * u.y, s * u.x + c * u.y)
    }
}

/// The frame of a rigid body at a pose.
pub fn frame(r: Rigid, w: &WorldPose) -> Frame2 {
    let l = &w.leg;
    match r {
        Rigid::Body => Frame2 { origin: l.hip, angle_rad: l.dir.body_rad },
        Rigid::Thigh => Frame2 { origin: l.hip, angle_rad: l.dir.thigh_rad + PI },
        Rigid::Shin => Frame2 { origin: l.knee, angle_rad: l.dir.shin_rad + PI },
        Rigid::Foot => Frame2 { origin: l.ankle, angle_rad: l.dir.foot_rad + PI },
        Rigid::Toe => Frame2 { origin: l.tmt, angle_rad: 0.0 },
        Rigid::Coupler(f) => {
            let p = &w.pins[f.index()];
            let d = p.b - p.a;
            Frame2 { origin: p.a, angle_rad: d.y.atan2(d.x) }
        }
    }
}

/// The rigid body a four-bar's input horn is fixed to.
pub fn input_rigid(f: FourBarName) -> Rigid {
    f.spec().input_body
}

/// The rigid body a four-bar's output horn is fixed to.
pub fn output_rigid(f: FourBarName) -> Rigid {
    f.spec().output_body
}

/// The coupler joint's position: the coupler's angle relative to its input segment.
/// In (−π, π]; along the stroke, continue from the crouch value.
pub fn coupler_angle(f: FourBarName, w: &WorldPose) -> f64 {
    crate::numeric::wrap_pi(frame(Rigid::Coupler(f), w).angle_rad - frame(input_rigid(f), w).angle_rad)
}

/// Mass, centre of mass (u, v) and the 3-D inertia tensor about it in a link frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkInertia {
    /// kg.
    pub mass_kg: f64,
    /// Centre of mass in the link frame (u, v), m.
    pub com: Vector2<f64>,
    /// ixx, iyy, izz, ixz (ixy = iyz = 0), kg·m².
    pub ixx: f64,
    #[allow(missing_docs)]
    pub iyy: f64,
    #[allow(missing_docs)]
    pub izz: f64,
    #[allow(missing_docs)]
    pub ixz: f64,
}

/// Mass of the frame-only links (as exporters do), kg.
pub const FRAME_MASS_KG: f64 = 1e-9;
/// Their inertia, kg·m².
pub const FRAME_INERTIA_KGM2: f64 = 1e-12;

/// The composite inertia of a rigid body's parts in its frame at a pose. Bars are plates
/// w wide and t thick in the sagittal plane; the body is its point mass with I_B.
pub fn link_inertia(
    layout: &Parts,
    r: Rigid,
    w: &WorldPose,
    width_m: f64,
    thickness_m: f64,
    body_depth_m: f64,
) -> LinkInertia {
    let f = frame(r, w);
    let parts: Vec<_> = layout.of(r).filter(|p| p.mass_kg > 0.0).collect();
    let m: f64 = parts.iter().map(|p| p.mass_kg).sum();
    if m <= 0.0 {
        return LinkInertia {
            mass_kg: FRAME_MASS_KG,
            com: Vector2::zeros(),
            ixx: FRAME_INERTIA_KGM2,
            iyy: FRAME_INERTIA_KGM2,
            izz: FRAME_INERTIA_KGM2,
            ixz: 0.0,
        };
    }
    let mut com = Vector2::zeros();
    for p in &parts {
        com += p.mass_kg * f.local(layout.com_of(p, w));
    }
    com /= m;
    // Second moments in the plane (u, v) about the com, and the out-of-plane term.
    let (mut suu, mut svv, mut suv, mut out) = (0.0, 0.0, 0.0, 0.0);
    for p in &parts {
        let pl = layout.place(p, w);
        let c = f.local(pl.com) - com;
        let (ou, ov, ouv) = if p.is_body() {
            // The body: I_B about the pitch axis, split evenly over the plane.
            out += p.mass_kg * body_depth_m * body_depth_m / 12.0;
            (p.inertia_kgm2 / 2.0, p.inertia_kgm2 / 2.0, 0.0)
        } else {
            let (a, b) = (f.local(p.a.at(w, layout.heel_m)), f.local(p.b.at(w, layout.heel_m)));
            let d = b - a;
            let len = d.norm();
            let dir = if len > 0.0 { d / len } else { Vector2::new(1.0, 0.0) };
            let n = Vector2::new(-dir.y, dir.x);
            let (l2, w2) = (len * len / 12.0, width_m * width_m / 12.0);
            out += p.mass_kg * thickness_m * thickness_m / 12.0;
            (
                p.mass_kg * (l2 * dir.x * dir.x + w2 * n.x * n.x),
                p.mass_kg * (l2 * dir.y * dir.y + w2 * n.y * n.y),
                p.mass_kg * (l2 * dir.x * dir.y + w2 * n.x * n.y),
            )
        };
        suu += p.mass_kg * c.x * c.x + ou;
        svv += p.mass_kg * c.y * c.y + ov;
        suv += p.mass_kg * c.x * c.y + ouv;
    }
    LinkInertia { mass_kg: m, com, ixx: svv + out, iyy: suu + svv, izz: suu + out, ixz: -suv }
}

impl LinkInertia {
    /// Whether the tensor is positive definite and meets the triangle inequality.
    pub fn is_valid(&self) -> bool {
        let (a, b, c, x) = (self.ixx, self.iyy, self.izz, self.ixz);
        self.mass_kg > 0.0
            && self.mass_kg.is_finite()
            && a > 0.0
            && b > 0.0
            && c > 0.0
            && a * c - x * x > 0.0
            && a + b >= c * (1.0 - 1e-12)
            && b + c >= a * (1.0 - 1e-12)
            && a + c >= b * (1.0 - 1e-12)
    }
}

/// The crouch pose of a synthesised leg (the pose the descriptions are built in).
pub fn crouch_pose(l: &LegLinkage) -> Option<WorldPose> {
    let st = l.solve(l.gear.crouch.hip_rad)?;
    Some(l.pose_world(&st))
}

/// Loop-closure residual at a pose: the distance between the coupler's end (A + c along
/// the coupler) and the output horn's pin, for each four-bar, m.
pub fn loop_residuals(l: &LegLinkage, w: &WorldPose, crouch: &WorldPose) -> [f64; 3] {
    FOURBARS.map(|spec| {
        let f = spec.name;
        // Output pin fixed in the output segment, read off the crouch and carried to the pose.
        let out_c = frame(output_rigid(f), crouch);
        let b_local = out_c.local(crouch.pins[f.index()].b);
        let b = frame(output_rigid(f), w).world(b_local);
        // Coupler end: A (fixed in the input segment) plus c along the coupler.
        let in_c = frame(input_rigid(f), crouch);
        let a_local = in_c.local(crouch.pins[f.index()].a);
        let a = frame(input_rigid(f), w).world(a_local);
        let c = l.fourbars[f.index()].fourbar.c_m;
        let dir = w.pins[f.index()].b - w.pins[f.index()].a;
        let end = a + c * dir.normalize();
        (end - b).norm()
    })
}
