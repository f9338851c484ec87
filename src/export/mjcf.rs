//! `<name>.xml`: an MJCF model of the mechanism with the loops really closed (SPEC §8).
//!
//! - The bodies are defined in the crouch, a closed pose, and every hinge's `ref` is its
//!   crouch angle, so joint positions equal θ.
//! - One `<connect>` per four-bar closes the loop at the output pin (solref 0.0004 1,
//!   with a 50 µs step; SPEC §8 measured this keeping the spring's energy within 1.5 %).
//! - The hip spring is the hip joint's stiffness, at rest at the extended hip angle.
//!   Joint ranges stop the stroke.
//! - The body carries a free joint. The toe stands on a ground plane with contact spheres
//!   at the toe tip and the heel (the Tmt joint when there is no heel), their bottoms
//!   on the toe's underside.
//! - Visual boxes are the parts of the interference check; they do not collide.
//!
//! Entry point: [`mjcf`].

use super::ExportError;
use super::frames::{Frame2, crouch_pose, frame, input_rigid, link_inertia, output_rigid};
use crate::design::Design;
use crate::leg::Joint;
use crate::linkage::{FourBarName, LegLinkage, WorldPose};
use crate::mass::{MassLayout, Rigid};

/// Solver reference of the loop closures (time constant, damping ratio).
pub const CONNECT_SOLREF: &str = "0.0004 1";
/// Simulation step, s.
pub const TIMESTEP_S: f64 = 5e-5;

fn g(x: f64) -> String {
    // Shortest text that reads back to the same f64.
    let s = format!("{x:?}");
    if s == "-0.0" { "0".into() } else { s }
}

/// Quaternion (w x y z) of a CCW turn by `a` in the sagittal view (about −y).
fn quat(a: f64) -> String {
    format!("{} 0 {} 0", g((a / 2.0).cos()), g(-(a / 2.0).sin()))
}

struct Writer<'a> {
    out: String,
    design: &'a Design,
    layout: &'a MassLayout,
    w: &'a WorldPose,
    depth: usize,
}

impl Writer<'_> {
    fn line(&mut self, s: &str) {
        for _ in 0..self.depth {
            self.out.push_str("  ");
        }
        self.out.push_str(s);
        self.out.push('\n');
    }

    /// Inertial and visual geoms of a rigid body, in its frame.
    fn contents(&mut self, r: Rigid) -> Result<(), ExportError> {
        let fab = &self.design.fabrication;
        let li = link_inertia(
            self.layout,
            r,
            self.w,
            fab.link_width_m,
            fab.thickness_m,
            self.design.body.height_m,
        );
        if !li.is_valid() {
            return Err(ExportError::Invalid(format!("body {}: invalid inertia", r.name())));
        }
        self.line(&format!(
            "<inertial pos=\"{} 0 {}\" mass=\"{}\" fullinertia=\"{} {} {} 0 {} 0\"/>",
            g(li.com.x),
            g(li.com.y),
            g(li.mass_kg),
            g(li.ixx),
            g(li.iyy),
            g(li.izz),
            g(li.ixz)
        ));
        let f = frame(r, self.w);
        let parts: Vec<_> = self.layout.parts.iter().filter(|p| p.rigid == r).cloned().collect();
        for p in parts {
            if p.name == "body" {
                let c = f.local(self.w.leg.cg);
                let (hl, hh) = (self.design.body.length_m / 2.0, self.design.body.height_m / 2.0);
                let kind = match self.design.body.shape {
                    crate::design::BodyShape::Ellipse => "ellipsoid",
                    crate::design::BodyShape::Box => "box",
                };
                self.line(&format!(
                    "<geom name=\"body_outline\" type=\"{kind}\" size=\"{} {} {}\" pos=\"{} 0 {}\" class=\"visual\"/>",
                    g(hl),
                    g(hh),
                    g(hh),
                    g(c.x),
                    g(c.y)
                ));
                continue;
            }
            let (a, b) =
                (f.local(p.a.at(self.w, self.layout.heel_m)), f.local(p.b.at(self.w, self.layout.heel_m)));
            let d = b - a;
            let m = (a + b) * 0.5;
            self.line(&format!(
                "<geom name=\"{}\" type=\"box\" size=\"{} {} {}\" pos=\"{} 0 {}\" quat=\"{}\" class=\"visual\"/>",
                p.name,
                g(d.norm() / 2.0 + fab.link_width_m / 2.0),
                g(fab.thickness_m / 2.0),
                g(fab.link_width_m / 2.0),
                g(m.x),
                g(m.y),
                quat(d.y.atan2(d.x))
            ));
        }
        Ok(())
    }

    fn open_body(&mut self, name: &str, parent: Frame2, child: Frame2) {
        let p = parent.local(child.origin);
        self.line(&format!(
            "<body name=\"{name}\" pos=\"{} 0 {}\" quat=\"{}\">",
            g(p.x),
            g(p.y),
            quat(child.angle_rad - parent.angle_rad)
        ));
        self.depth += 1;
    }

    fn close(&mut self) {
        self.depth -= 1;
        self.line("</body>");
    }

    fn couplers_of(&mut self, r: Rigid) -> Result<(), ExportError> {
        for f in FourBarName::ALL.into_iter().filter(|f| input_rigid(*f) == r) {
            let name = format!("{}_coupler", f.name());
            let pf = frame(r, self.w);
            let cf = frame(Rigid::Coupler(f), self.w);
            self.open_body(&name, pf, cf);
            // Hinge about −y (CCW), position = coupler angle relative to its input segment.
            let q = super::urdf::coupler_angle(f, self.w);
            self.line(&format!(
                "<joint name=\"{name}_joint\" type=\"hinge\" axis=\"0 -1 0\" ref=\"{}\"/>",
                g(q)
            ));
            self.contents(Rigid::Coupler(f))?;
            self.close();
        }
        Ok(())
    }
}

/// The MJCF text.
pub fn mjcf(design: &Design, l: &LegLinkage, layout: &MassLayout) -> Result<String, ExportError> {
    let w = crouch_pose(l)
        .ok_or_else(|| ExportError::Invalid("the linkage does not assemble at the crouch".into()))?;
    let (c, e) = (&design.gear.crouch, &design.gear.extended);
    let r = design.fabrication.link_width_m / 2.0;
    let spring = design.actuator.spring_nm_per_rad.unwrap_or(0.0);
    let mut wr = Writer { out: String::new(), design, layout, w: &w, depth: 0 };
    wr.line(&format!("<mujoco model=\"{}\">", design.name));
    wr.depth += 1;
    wr.line("<!-- Written by synth. Joint positions equal the design's joint angles (rad); the bodies are defined in the crouch. -->");
    wr.line("<compiler angle=\"radian\" autolimits=\"true\"/>");
    wr.line(&format!(
        "<option timestep=\"{}\" integrator=\"implicitfast\" gravity=\"0 0 -9.81\"/>",
        g(TIMESTEP_S)
    ));
    wr.line("<default>");
    wr.line("  <default class=\"visual\">");
    wr.line("    <geom contype=\"0\" conaffinity=\"0\" group=\"1\" density=\"0\" rgba=\"0.6 0.6 0.7 1\"/>");
    wr.line("  </default>");
    wr.line("  <default class=\"contact\">");
    wr.line("    <geom contype=\"1\" conaffinity=\"1\" density=\"0\" friction=\"1 0.005 0.0001\" rgba=\"0.8 0.2 0.2 1\"/>");
    wr.line("  </default>");
    wr.line("</default>");
    wr.line("<worldbody>");
    wr.depth += 1;
    wr.line("<geom name=\"floor\" type=\"plane\" size=\"1 1 0.05\" contype=\"1\" conaffinity=\"1\" rgba=\"0.9 0.9 0.9 1\"/>");
    // The leg frame sits with the toe's underside on the floor.
    let world = Frame2 { origin: nalgebra::Point2::new(0.0, -r), angle_rad: 0.0 };
    let bodyf = frame(Rigid::Body, &w);
    wr.open_body("body", world, bodyf);
    wr.line("<freejoint name=\"root\"/>");
    wr.contents(Rigid::Body)?;
    wr.couplers_of(Rigid::Body)?;
    let chain = [
        ("thigh", Rigid::Thigh, Joint::Hip, "0 -1 0"),
        ("shin", Rigid::Shin, Joint::Knee, "0 1 0"),
        ("foot", Rigid::Foot, Joint::Ankle, "0 -1 0"),
        ("toe", Rigid::Toe, Joint::Tmt, "0 1 0"),
    ];
    let mut parent = bodyf;
    for (name, rig, j, axis) in chain {
        let f = frame(rig, &w);
        wr.open_body(name, parent, f);
        let (lo, hi) = (e.get(j).min(c.get(j)), e.get(j).max(c.get(j)));
        let extra = if j == Joint::Hip {
            format!(" stiffness=\"{}\" springref=\"{}\"", g(spring), g(e.hip_rad))
        } else {
            String::new()
        };
        wr.line(&format!(
            "<joint name=\"{}\" type=\"hinge\" axis=\"{axis}\" ref=\"{}\" range=\"{} {}\"{extra}/>",
            j.name(),
            g(c.get(j)),
            g(lo),
            g(hi)
        ));
        wr.contents(rig)?;
        wr.couplers_of(rig)?;
        if rig == Rigid::Toe {
            let heel = -design.segments.heel_m;
            wr.line(&format!(
                "<geom name=\"toe_tip\" type=\"sphere\" size=\"{}\" pos=\"{} 0 0\" class=\"contact\"/>",
                g(r),
                g(design.segments.toe_m)
            ));
            wr.line(&format!(
                "<geom name=\"heel\" type=\"sphere\" size=\"{}\" pos=\"{} 0 0\" class=\"contact\"/>",
                g(r),
                g(heel)
            ));
        }
        parent = f;
    }
    for _ in 0..4 {
        wr.close();
    }
    wr.close();
    wr.depth -= 1;
    wr.line("</worldbody>");
    wr.line("<equality>");
    for f in FourBarName::ALL {
        let cl = l.fourbars[f.index()].fourbar.c_m;
        wr.line(&format!(
            "  <connect name=\"{n}_loop\" body1=\"{n}_coupler\" body2=\"{}\" anchor=\"{} 0 0\" solref=\"{CONNECT_SOLREF}\"/>",
            output_rigid(f).name(),
            g(cl),
            n = f.name()
        ));
    }
    wr.line("</equality>");
    wr.depth -= 1;
    wr.line("</mujoco>");
    Ok(wr.out)
}
