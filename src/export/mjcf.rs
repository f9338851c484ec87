//! `<name>.xml`: an MJCF model of the mechanism with the loops really closed (docs/outputs.md,
//! §10), written with quick-xml and read back and checked before it is handed out.
//!
//! - The bodies are defined in the crouch, a closed pose, and every hinge's `ref` is its
//!   crouch angle, so joint positions equal θ.
//! - One `<connect>` per four-bar closes the loop at the output pin.
//! - The hip spring is the hip joint's stiffness, at rest at the extended hip angle.
//!   Joint ranges stop the stroke.
//! - The body carries a free joint. The toe stands on a ground plane with contact spheres
//!   at the toe tip and the heel (the Tmt joint when there is no heel), their bottoms on
//!   the toe's underside, with the design's friction.
//! - Stiff enough to be the rigid model of the take-off simulation: [`SOLREF`] and
//!   [`SOLIMP`] on the floor, the contact spheres, the loops, the hold and the joint
//!   limits (MuJoCo mixes a contact's solref and solimp from both geoms, so the floor is
//!   stiffened too), with a [`TIMESTEP_S`] step.
//! - `hip_hold`, a joint equality on the hip with polycoef 0 (MuJoCo's joint equality is
//!   relative to qpos0, the crouch), holds the hip for the hold of synth's take-off
//!   (`[jump] delay_s`, or the one solved for `target_angle_deg`), written as the custom
//!   numeric `hip_hold_s`: it is active when that hold is positive; switch it off with
//!   `data.eq_active[i] = 0` at `hip_hold_s`.
//! - The keyframe `landing` is the state of synth's landing at first contact
//!   (docs/landing.md): run it with `mj_resetDataKeyframe` and `hip_hold` off.
//! - Visual boxes are the parts of the interference check at their layers' depths; they
//!   do not collide. The collision geometry is [`super::collision`]'s (classes `part` and
//!   `toe_part`, MuJoCo group 3), the pin-joined pairs excluded: the parts meet each
//!   other and the floor, the parts rigid with the toe and the contact spheres do not
//!   meet the parts, so the floor carries the leg on the two spheres alone.
//!
//! The text is read back before it is returned ([`check`]): the bodies and joints the
//! leg needs, three connects between existing bodies, finite positive masses and
//! inertias, and every number finite.
//!
//! Entry point: [`mjcf`].

use super::ExportError;
use super::collision::{CollisionModel, Role, Solid, body_outline_y, collision_model};
use crate::design::Collisions;
use crate::design::Design;
use crate::frames::{Frame2, coupler_angle, crouch_pose, frame, input_rigid, link_inertia, output_rigid};
use crate::kinematics::Joint;
use crate::kinematics::LegLinkage;
use crate::kinematics::{CHAIN, CHAIN_JOINTS, FOURBARS, Rigid, WorldPose};
use crate::parts::Parts;
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};

/// Solver reference (time constant, damping ratio) of the contacts, loops and joint
/// limits: near MuJoCo's rigid limit.
pub const SOLREF: &str = "0.0001 1";
/// Solver impedance (d0, d_width, width) of the same constraints: MuJoCo's stiffest,
/// where its default 0.9 lets a tenth of a constraint's unconstrained acceleration
/// through. At 0.9 the loops and the toe's contact yield for a moment when they are
/// loaded at release, and that kick grows as the leg tips through a long hold: the
/// rook with a 40 mm toe and a 0.3 s hold left MuJoCo 4 % slow and 0.9 deg low (0.2 %
/// and 0.3 deg at this impedance; tests/clients/test_jump.py).
pub const SOLIMP: &str = "0.9999 0.9999 0.001";
/// Simulation step, s (a tenth of the solref time constant).
pub const TIMESTEP_S: f64 = 1e-5;

fn g(x: f64) -> String {
    // Shortest text that reads back to the same f64.
    let s = format!("{x:?}");
    if s == "-0.0" { "0".into() } else { s }
}

/// The state a landing starts from, in the jump's coordinates q = (θ_hip, x, z, β) and
/// their rates ([`crate::jump::landing::Landing::start_q`]).
pub type LandingStart = ([f64; 4], [f64; 4]);

/// The keyframe `landing`: (qpos, qvel) of the MJCF at a landing's start. Joints come in
/// the order the model writes them: the body's free joint, then down the chain each
/// joint followed by the couplers whose input segment it carries. `None` where the
/// linkage does not assemble there. A landing starts with the leg at rest on its stop
/// (θ̇ = 0): the hinges' rates are nil, and the body moves as the toe frame does.
fn landing_key(l: &LegLinkage, crouch: &WorldPose, start: &LandingStart) -> Option<(String, String)> {
    let (q, qd) = start;
    let st = l.solve(q[0])?;
    let w = l.pose_world(&st);
    let to_world = |p: nalgebra::Point2<f64>| {
        let (s, c) = q[3].sin_cos();
        nalgebra::Vector2::new(q[1] + c * p.x - s * p.y, q[2] + s * p.x + c * p.y)
    };
    let fb = frame(Rigid::Body, &w);
    let o = to_world(fb.origin);
    let mut qpos = vec![g(o.x), "0".into(), g(o.y), quat(q[3] + fb.angle_rad)];
    // Rigid motion only: the body's velocity is the toe frame's, turning at β̇.
    let r = fb.origin.coords;
    let (s, c) = q[3].sin_cos();
    let rw = nalgebra::Vector2::new(c * r.x - s * r.y, s * r.x + c * r.y);
    let v = nalgebra::Vector2::new(qd[1] - qd[3] * rw.y, qd[2] + qd[3] * rw.x);
    let mut qvel = vec![g(v.x), "0".into(), g(v.y), "0".into(), g(-qd[3]), "0".into()];
    for (i, rig) in CHAIN.into_iter().enumerate() {
        if i > 0 {
            qpos.push(g(st.posture.get(CHAIN_JOINTS[i - 1])));
            qvel.push("0".into());
        }
        for f in FOURBARS.iter().map(|s| s.name).filter(|f| input_rigid(*f) == rig) {
            let c0 = coupler_angle(f, crouch);
            qpos.push(g(c0 + crate::numeric::wrap_pi(coupler_angle(f, &w) - c0)));
            qvel.push("0".into());
        }
    }
    Some((qpos.join(" "), qvel.join(" ")))
}

/// Quaternion (w x y z) of a CCW turn by `a` in the sagittal view (about −y).
fn quat(a: f64) -> String {
    format!("{} 0 {} 0", g((a / 2.0).cos()), g(-(a / 2.0).sin()))
}

struct Xml<'a> {
    w: Writer<Vec<u8>>,
    open: Vec<String>,
    design: &'a Design,
    layout: &'a Parts,
    pose: &'a WorldPose,
    collisions: &'a CollisionModel,
}

fn io(e: std::io::Error) -> ExportError {
    ExportError::Writer(e.to_string())
}

impl Xml<'_> {
    fn start(&mut self, name: &str, attrs: &[(&str, String)]) -> Result<(), ExportError> {
        let mut e = BytesStart::new(name);
        for (k, v) in attrs {
            e.push_attribute((*k, v.as_str()));
        }
        self.w.write_event(Event::Start(e)).map_err(io)?;
        self.open.push(name.to_string());
        Ok(())
    }

    fn empty(&mut self, name: &str, attrs: &[(&str, String)]) -> Result<(), ExportError> {
        let mut e = BytesStart::new(name);
        for (k, v) in attrs {
            e.push_attribute((*k, v.as_str()));
        }
        self.w.write_event(Event::Empty(e)).map_err(io)
    }

    fn end(&mut self) -> Result<(), ExportError> {
        let name = self.open.pop().ok_or_else(|| ExportError::Writer("unbalanced element".into()))?;
        self.w.write_event(Event::End(BytesEnd::new(name))).map_err(io)
    }

    fn comment(&mut self, text: &str) -> Result<(), ExportError> {
        self.w.write_event(Event::Comment(BytesText::from_escaped(text))).map_err(io)
    }

    /// Inertial and visual geoms of a rigid body, in its frame.
    fn contents(&mut self, r: Rigid) -> Result<(), ExportError> {
        let fab = &self.design.fabrication;
        let li = link_inertia(
            self.layout,
            r,
            self.pose,
            fab.link_width_m,
            fab.thickness_m,
            self.design.body.height_m,
        );
        if !li.is_valid() {
            return Err(ExportError::Inertia { link: r.name(), mass_kg: li.mass_kg, iyy: li.iyy });
        }
        self.empty(
            "inertial",
            &[
                ("pos", format!("{} 0 {}", g(li.com.x), g(li.com.y))),
                ("mass", g(li.mass_kg)),
                ("fullinertia", format!("{} {} {} 0 {} 0", g(li.ixx), g(li.iyy), g(li.izz), g(li.ixz))),
            ],
        )?;
        let f = frame(r, self.pose);
        let parts: Vec<_> = self.layout.of(r).cloned().collect();
        for p in parts {
            if p.is_body() {
                let c = f.local(self.pose.leg.cg);
                let (y, depth) = body_outline_y(self.design, self.layout);
                let (hl, hh) = (self.design.body.length_m / 2.0, self.design.body.height_m / 2.0);
                let kind = match self.design.body.shape {
                    crate::design::BodyShape::Ellipse => "ellipsoid",
                    crate::design::BodyShape::Box => "box",
                };
                self.empty(
                    "geom",
                    &[
                        ("name", "body_outline".into()),
                        ("type", kind.into()),
                        ("size", format!("{} {} {}", g(hl), g(depth / 2.0), g(hh))),
                        ("pos", format!("{} {} {}", g(c.x), g(y), g(c.y))),
                        ("quat", quat(self.pose.leg.dir.body_rad - f.angle_rad)),
                        ("class", "visual".into()),
                    ],
                )?;
                continue;
            }
            let heel = self.layout.heel_m;
            let (a, b) = (f.local(p.a.at(self.pose, heel)), f.local(p.b.at(self.pose, heel)));
            let d = b - a;
            let m = (a + b) * 0.5;
            self.empty(
                "geom",
                &[
                    ("name", p.name.clone()),
                    ("type", "box".into()),
                    (
                        "size",
                        format!(
                            "{} {} {}",
                            g(d.norm() / 2.0 + fab.link_width_m / 2.0),
                            g(fab.thickness_m / 2.0),
                            g(fab.link_width_m / 2.0)
                        ),
                    ),
                    ("pos", format!("{} {} {}", g(m.x), g(fab.layer_y_m(p.layer)), g(m.y))),
                    ("quat", quat(d.y.atan2(d.x))),
                    ("class", "visual".into()),
                ],
            )?;
        }
        // Collision geometry; the heel and toe-tip contacts are the spheres of the toe.
        let pieces: Vec<_> = self
            .collisions
            .pieces
            .iter()
            .filter(|c| c.rigid == r && c.role != Role::Ground)
            .cloned()
            .collect();
        for c in pieces {
            let class = if c.role == Role::ToePart { "toe_part" } else { "part" };
            let pos = format!("{} {} {}", g(c.at_m.x), g(c.y_m), g(c.at_m.y));
            let attrs = match c.solid {
                Solid::Box([x, y, z]) => [
                    ("type", "box".to_string()),
                    ("size", format!("{} {} {}", g(x / 2.0), g(y / 2.0), g(z / 2.0))),
                    ("quat", quat(c.angle_rad)),
                ],
                // A cylinder's axis is its z: a quarter turn about x puts it on y.
                Solid::Cylinder { radius_m, length_m } => [
                    ("type", "cylinder".to_string()),
                    ("size", format!("{} {}", g(radius_m), g(length_m / 2.0))),
                    (
                        "quat",
                        format!(
                            "{} {} 0 0",
                            g(std::f64::consts::FRAC_1_SQRT_2),
                            g(std::f64::consts::FRAC_1_SQRT_2)
                        ),
                    ),
                ],
                Solid::Sphere { radius_m } => {
                    [("type", "sphere".to_string()), ("size", g(radius_m)), ("quat", "1 0 0 0".to_string())]
                }
            };
            let mut all = vec![("name", c.name.clone()), ("pos", pos), ("class", class.to_string())];
            all.extend(attrs);
            self.empty("geom", &all)?;
        }
        Ok(())
    }

    fn open_body(&mut self, name: &str, parent: Frame2, child: Frame2) -> Result<(), ExportError> {
        let p = parent.local(child.origin);
        self.start(
            "body",
            &[
                ("name", name.into()),
                ("pos", format!("{} 0 {}", g(p.x), g(p.y))),
                ("quat", quat(child.angle_rad - parent.angle_rad)),
            ],
        )
    }

    fn couplers_of(&mut self, r: Rigid) -> Result<(), ExportError> {
        for f in FOURBARS.iter().map(|s| s.name).filter(|f| input_rigid(*f) == r) {
            let coupler = Rigid::Coupler(f);
            let name = coupler.name();
            let (pf, cf) = (frame(r, self.pose), frame(coupler, self.pose));
            self.open_body(&name, pf, cf)?;
            // Hinge about −y (CCW), position = coupler angle relative to its input segment.
            self.empty(
                "joint",
                &[
                    ("name", format!("{name}_joint")),
                    ("type", "hinge".into()),
                    ("axis", "0 -1 0".into()),
                    ("ref", g(coupler_angle(f, self.pose))),
                ],
            )?;
            self.contents(coupler)?;
            self.end()?;
        }
        Ok(())
    }
}

/// The MJCF text.
/// `spring_nm_per_rad`: the resolved hip spring (`TakeoffAnalysis::spring_nm_per_rad`);
/// `None` writes a hip without stiffness. `hold_s`: the hold at the crouch synth's
/// simulation used, s (`[jump] delay_s`, or the one solved for `target_angle_deg`): it
/// sets `hip_hold` active when positive and is written as the custom numeric
/// `hip_hold_s`, so that the file carries the hold that gives synth's take-off.
pub fn mjcf(
    design: &Design,
    l: &LegLinkage,
    layout: &Parts,
    spring_nm_per_rad: Option<f64>,
    hold_s: f64,
    landing: Option<&LandingStart>,
) -> Result<String, ExportError> {
    let w = crouch_pose(l).ok_or(ExportError::NotAssembled)?;
    let (c, e) = (&design.gear.crouch, &design.gear.extended);
    let r = design.fabrication.link_width_m / 2.0;
    let spring = spring_nm_per_rad.unwrap_or(0.0);
    let mu = design.jump.friction;
    let collisions = collision_model(design, layout, &w);
    let mut x = Xml {
        w: Writer::new_with_indent(Vec::new(), b' ', 2),
        open: vec![],
        design,
        layout,
        pose: &w,
        collisions: &collisions,
    };
    x.w.write_event(Event::Decl(BytesDecl::new("1.0", None, None))).map_err(io)?;
    x.start("mujoco", &[("model", design.name.clone())])?;
    x.comment(
        " Written by synth. Joint positions equal the design's joint angles (rad); the bodies are defined in the crouch. \
         Contacts, loops and joint limits are stiff (solref 1e-4 s, solimp 0.9999) with a 1e-5 s step: released from the crouch, \
         it jumps as synth's take-off simulation says. hip_hold holds the hip at the crouch for the hold in the \
         custom numeric hip_hold_s ([jump] delay_s, or the hold solved for target_angle_deg): \
         set data.eq_active of hip_hold to 0 at that time. ",
    )?;
    x.start("custom", &[])?;
    x.empty("numeric", &[("name", "hip_hold_s".into()), ("data", g(hold_s.max(0.0)))])?;
    x.end()?;
    x.empty("compiler", &[("angle", "radian".into()), ("autolimits", "true".into())])?;
    x.empty(
        "option",
        &[
            ("timestep", g(TIMESTEP_S)),
            ("integrator", "implicitfast".into()),
            ("gravity", "0 0 -9.81".into()),
        ],
    )?;
    x.start("default", &[])?;
    x.start("default", &[("class", "visual".into())])?;
    x.empty(
        "geom",
        &[
            ("contype", "0".into()),
            ("conaffinity", "0".into()),
            ("group", "1".into()),
            ("density", "0".into()),
            ("rgba", "0.6 0.6 0.7 1".into()),
        ],
    )?;
    x.end()?;
    // Contact bits: the floor (1/1) meets the heel and toe-tip spheres (4/1) and the
    // parts (2/3); the parts meet each other; the parts rigid with the toe (2/2) lie on
    // the floor's plane by definition and do not meet it; the spheres meet only the floor.
    for (class, conaffinity) in [("part", "3"), ("toe_part", "2")] {
        x.start("default", &[("class", class.into())])?;
        x.empty(
            "geom",
            &[
                ("contype", "2".into()),
                ("conaffinity", conaffinity.into()),
                ("group", "3".into()),
                ("density", "0".into()),
                ("friction", format!("{} 0.005 0.0001", g(mu))),
                ("rgba", "0.3 0.5 0.8 0.4".into()),
            ],
        )?;
        x.end()?;
    }
    x.start("default", &[("class", "contact".into())])?;
    x.empty(
        "geom",
        &[
            ("contype", "4".into()),
            ("conaffinity", "1".into()),
            ("density", "0".into()),
            ("friction", format!("{} 0.005 0.0001", g(mu))),
            ("solref", SOLREF.into()),
            ("solimp", SOLIMP.into()),
            ("rgba", "0.8 0.2 0.2 1".into()),
        ],
    )?;
    x.end()?;
    x.empty("joint", &[("solreflimit", SOLREF.into()), ("solimplimit", SOLIMP.into())])?;
    x.end()?;
    x.start("worldbody", &[])?;
    x.empty(
        "geom",
        &[
            ("name", "floor".into()),
            ("type", "plane".into()),
            ("size", "1 1 0.05".into()),
            ("contype", "1".into()),
            ("conaffinity", "1".into()),
            ("friction", format!("{} 0.005 0.0001", g(mu))),
            ("solref", SOLREF.into()),
            ("solimp", SOLIMP.into()),
            ("rgba", "0.9 0.9 0.9 1".into()),
        ],
    )?;
    // The leg frame sits with the toe's underside on the floor.
    let world = Frame2 { origin: nalgebra::Point2::new(0.0, -r), angle_rad: 0.0 };
    let mut parent = world;
    for (i, rig) in CHAIN.into_iter().enumerate() {
        let f = frame(rig, &w);
        x.open_body(&rig.name(), parent, f)?;
        if i == 0 {
            x.empty("freejoint", &[("name", "root".into())])?;
        } else {
            let j = CHAIN_JOINTS[i - 1];
            let (lo, hi) = (e.get(j).min(c.get(j)), e.get(j).max(c.get(j)));
            let mut attrs = vec![
                ("name", j.name().to_string()),
                ("type", "hinge".into()),
                // The hinge axis, so that the position is θ (docs/conventions.md).
                ("axis", format!("0 {} 0", crate::kinematics::CHAIN_JOINT_AXIS_Y[i - 1])),
                ("ref", g(c.get(j))),
                ("range", format!("{} {}", g(lo), g(hi))),
            ];
            if j == Joint::Hip {
                attrs.push(("stiffness", g(spring)));
                attrs.push(("springref", g(e.hip_rad)));
            }
            x.empty("joint", &attrs)?;
        }
        x.contents(rig)?;
        x.couplers_of(rig)?;
        if rig == Rigid::Toe && design.export.collisions != Collisions::None {
            for (name, at) in [("toe_tip", design.segments.toe_m), ("heel", -design.segments.heel_m)] {
                x.empty(
                    "geom",
                    &[
                        ("name", name.into()),
                        ("type", "sphere".into()),
                        ("size", g(r)),
                        ("pos", format!("{} 0 0", g(at))),
                        ("class", "contact".into()),
                    ],
                )?;
            }
        }
        parent = f;
    }
    // Close the chain's bodies (toe up to body), then the world.
    for _ in CHAIN {
        x.end()?;
    }
    x.end()?;
    if !collisions.pinned.is_empty() {
        x.start("contact", &[])?;
        for (a, b) in &collisions.pinned {
            x.empty("exclude", &[("body1", a.name()), ("body2", b.name())])?;
        }
        x.end()?;
    }
    x.start("equality", &[])?;
    for spec in &FOURBARS {
        let cl = l.fourbars[spec.name.index()].fourbar.c_m;
        x.empty(
            "connect",
            &[
                ("name", format!("{}_B", spec.label)),
                ("body1", Rigid::Coupler(spec.name).name()),
                ("body2", output_rigid(spec.name).name()),
                ("anchor", format!("{} 0 0", g(cl))),
                ("solref", SOLREF.into()),
                ("solimp", SOLIMP.into()),
            ],
        )?;
    }
    x.empty(
        "joint",
        &[
            ("name", "hip_hold".into()),
            ("joint1", Joint::Hip.name().into()),
            ("polycoef", "0 0 0 0 0".into()),
            ("solref", SOLREF.into()),
            ("solimp", SOLIMP.into()),
            ("active", (hold_s > 0.0).to_string()),
        ],
    )?;
    x.end()?;
    if let Some(start) = landing
        && let Some((qpos, qvel)) = landing_key(l, &w, start)
    {
        x.start("keyframe", &[])?;
        x.empty("key", &[("name", "landing".into()), ("qpos", qpos), ("qvel", qvel)])?;
        x.end()?;
    }
    x.end()?;
    if !x.open.is_empty() {
        return Err(ExportError::Writer("unbalanced elements".into()));
    }
    let mut text = String::from_utf8(x.w.into_inner()).map_err(|e| ExportError::Writer(e.to_string()))?;
    text.push('\n');
    check(&text)?;
    Ok(text)
}

/// Reads an MJCF text back and checks what the leg's model must have: the bodies of
/// the chain and the couplers, the leg's hinges, three connects between bodies that
/// exist, inertials with finite positive mass and inertia, and no non-finite number in
/// any attribute.
pub fn check(text: &str) -> Result<(), ExportError> {
    use quick_xml::Reader;
    let bad = |m: String| Err(ExportError::Mjcf(m));
    let mut reader = Reader::from_str(text);
    let (mut bodies, mut joints, mut connects) = (Vec::new(), Vec::new(), Vec::new());
    let mut depth = 0i64;
    loop {
        let ev = match reader.read_event() {
            Ok(ev) => ev,
            Err(e) => return bad(format!("does not read back: {e}")),
        };
        let (el, is_start) = match &ev {
            Event::Start(e) => (e.clone(), true),
            Event::Empty(e) => (e.clone(), false),
            Event::End(_) => {
                depth -= 1;
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        if is_start {
            depth += 1;
        }
        let name = String::from_utf8_lossy(el.name().as_ref()).into_owned();
        let mut attrs = std::collections::HashMap::new();
        for a in el.attributes() {
            let a = match a {
                Ok(a) => a,
                Err(e) => return bad(format!("<{name}>: {e}")),
            };
            let k = String::from_utf8_lossy(a.key.as_ref()).into_owned();
            let v = String::from_utf8_lossy(&a.value).into_owned();
            for tok in v.split_whitespace() {
                if let Ok(x) = tok.parse::<f64>()
                    && !x.is_finite()
                {
                    return bad(format!("<{name} {k}=\"{v}\">: a number that is not finite"));
                }
            }
            attrs.insert(k, v);
        }
        match name.as_str() {
            "body" => bodies.push(attrs.get("name").cloned().unwrap_or_default()),
            "joint" if attrs.contains_key("type") => {
                joints.push(attrs.get("name").cloned().unwrap_or_default())
            }
            "connect" => connects.push((
                attrs.get("body1").cloned().unwrap_or_default(),
                attrs.get("body2").cloned().unwrap_or_default(),
            )),
            "inertial" => {
                let mass: f64 = attrs.get("mass").and_then(|m| m.parse().ok()).unwrap_or(f64::NAN);
                let inertia: Vec<f64> = attrs
                    .get("fullinertia")
                    .map(|s| s.split_whitespace().filter_map(|t| t.parse().ok()).collect())
                    .unwrap_or_default();
                if !(mass > 0.0) || inertia.len() != 6 || !inertia[..3].iter().all(|i| *i > 0.0) {
                    return bad(format!("an inertial of mass {mass} and inertia {inertia:?} is not valid"));
                }
            }
            _ => {}
        }
    }
    if depth != 0 {
        return bad("elements do not balance".into());
    }
    for r in CHAIN.iter().copied().chain(FOURBARS.iter().map(|s| Rigid::Coupler(s.name))) {
        if !bodies.contains(&r.name()) {
            return bad(format!("body {} is missing", r.name()));
        }
    }
    for j in CHAIN_JOINTS {
        if !joints.iter().any(|n| n == j.name()) {
            return bad(format!("joint {} is missing", j.name()));
        }
    }
    if connects.len() != FOURBARS.len() {
        return bad(format!("{} connect equalities, not {}", connects.len(), FOURBARS.len()));
    }
    for (a, b) in &connects {
        if !bodies.contains(a) || !bodies.contains(b) {
            return bad(format!("a connect between {a} and {b} names a missing body"));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_check_catches_what_it_must() {
        let ok = "<mujoco><worldbody><body name=\"body\"><inertial mass=\"1\" fullinertia=\"1 1 1 0 0 0\"/></body></worldbody></mujoco>";
        // A leg-less model fails for the missing bodies, not for its numbers.
        assert!(matches!(check(ok), Err(ExportError::Mjcf(m)) if m.contains("missing")));
        let nan = ok.replace("mass=\"1\"", "mass=\"NaN\"");
        assert!(matches!(check(&nan), Err(ExportError::Mjcf(m)) if m.contains("not finite")));
        let zero = ok.replace("mass=\"1\"", "mass=\"0\"");
        assert!(matches!(check(&zero), Err(ExportError::Mjcf(m)) if m.contains("not valid")));
        assert!(check("<mujoco><worldbody>").is_err());
    }
}
