//! `<name>.urdf` (the mechanism, loops cut at the output pins), `<name>_gear.urdf`
//! (the ideal gear model with mimic joints) and `<name>_loops.json` (docs/outputs.md).
//!
//! What urdf-rs can hold (links, joints, inertials, geometry, mimic) is built with
//! urdf-rs. The extension blocks are written around its output: the MuJoCo compiler
//! block, Drake's ball constraints and the SDFormat loop joints. Before anything is
//! returned, the text is read back with urdf-rs and checked: one parent per link, a
//! single root, mimic targets that exist and form no cycle, positive masses and valid
//! inertias, and, by forward kinematics of the parsed file, a loop-closure residual
//! below 1 µm at crouch, stand and extended.
//!
//! Entry points: [`mechanism_urdf`], [`gear_urdf`], [`loops_json`].

use super::ExportError;
use super::collision::{self, CollisionModel, Solid, collision_model};
use crate::design::Design;
use crate::frames::{
    FRAME_INERTIA_KGM2, FRAME_MASS_KG, Frame2, LinkInertia, coupler_angle, crouch_pose, frame, input_rigid,
    link_inertia, output_rigid,
};
use crate::kinematics::Joint;
use crate::kinematics::LegLinkage;
use crate::kinematics::{CHAIN, CHAIN_JOINT_AXIS_Y, CHAIN_JOINTS, FOURBARS, Rigid, WorldPose};
use crate::parts::Parts;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2, Vector3};
use std::collections::{BTreeMap, HashMap};
use std::f64::consts::PI;
use urdf_rs as u;

/// Largest loop-closure residual a written file may have, m.
pub const MAX_LOOP_RESIDUAL_M: f64 = 1e-6;

fn v3(x: f64, y: f64, z: f64) -> u::Vec3 {
    u::Vec3([x, y, z])
}

fn inertial(li: &LinkInertia) -> u::Inertial {
    u::Inertial {
        origin: u::Pose { xyz: v3(li.com.x, 0.0, li.com.y), rpy: v3(0.0, 0.0, 0.0) },
        mass: u::Mass { value: li.mass_kg },
        inertia: u::Inertia { ixx: li.ixx, ixy: 0.0, ixz: li.ixz, iyy: li.iyy, iyz: 0.0, izz: li.izz },
    }
}

fn frame_link(name: &str) -> u::Link {
    u::Link {
        name: name.into(),
        inertial: u::Inertial {
            origin: u::Pose::default(),
            mass: u::Mass { value: FRAME_MASS_KG },
            inertia: u::Inertia {
                ixx: FRAME_INERTIA_KGM2,
                ixy: 0.0,
                ixz: 0.0,
                iyy: FRAME_INERTIA_KGM2,
                iyz: 0.0,
                izz: FRAME_INERTIA_KGM2,
            },
        },
        visual: vec![],
        collision: vec![],
    }
}

fn pose_3d(uv: Vector2<f64>, y_m: f64, pitch_ccw_rad: f64) -> u::Pose {
    u::Pose { xyz: v3(uv.x, y_m, uv.y), rpy: v3(0.0, -pitch_ccw_rad, 0.0) }
}

/// Box visuals of a link's parts at their layers' depths, and its collision geometry
/// ([`collision::collision_model`]).
fn geometry(
    layout: &Parts,
    r: Rigid,
    w: &WorldPose,
    design: &Design,
    collisions: &CollisionModel,
) -> (Vec<u::Visual>, Vec<u::Collision>) {
    let f = frame(r, w);
    let fab = &design.fabrication;
    let mut vis = Vec::new();
    for p in layout.of(r) {
        let (origin, size) = if p.is_body() {
            let c = f.local(w.leg.cg);
            let (y, depth) = collision::body_outline_y(design, layout);
            (
                pose_3d(c, y, w.leg.dir.body_rad - f.angle_rad),
                v3(design.body.length_m, depth, design.body.height_m),
            )
        } else {
            let (a, b) = (f.local(p.a.at(w, layout.heel_m)), f.local(p.b.at(w, layout.heel_m)));
            let d = b - a;
            (
                pose_3d((a + b) * 0.5, fab.layer_y_m(p.layer), d.y.atan2(d.x)),
                v3(d.norm() + fab.link_width_m, fab.thickness_m, fab.link_width_m),
            )
        };
        vis.push(u::Visual {
            name: Some(p.name.clone()),
            origin,
            geometry: u::Geometry::Box { size },
            material: None,
        });
    }
    let col = collisions
        .pieces
        .iter()
        .filter(|c| c.rigid == r)
        .map(|c| {
            let (origin, geometry) = match c.solid {
                Solid::Box([x, y, z]) => {
                    (pose_3d(c.at_m, c.y_m, c.angle_rad), u::Geometry::Box { size: v3(x, y, z) })
                }
                // A URDF cylinder's axis is its z: turned a quarter about x onto y.
                Solid::Cylinder { radius_m, length_m } => (
                    u::Pose { xyz: v3(c.at_m.x, c.y_m, c.at_m.y), rpy: v3(PI / 2.0, 0.0, 0.0) },
                    u::Geometry::Cylinder { radius: radius_m, length: length_m },
                ),
                Solid::Sphere { radius_m } => (
                    u::Pose { xyz: v3(c.at_m.x, c.y_m, c.at_m.y), rpy: v3(0.0, 0.0, 0.0) },
                    u::Geometry::Sphere { radius: radius_m },
                ),
            };
            u::Collision { name: Some(c.name.clone()), origin, geometry }
        })
        .collect();
    (vis, col)
}

/// Drake's collision filter groups, one per pair of rigid bodies joined by a pin.
fn drake_filters(collisions: &CollisionModel) -> String {
    let mut out = String::new();
    for (a, b) in &collisions.pinned {
        let (a, b) = (a.name(), b.name());
        out.push_str(&format!(
            "  <drake:collision_filter_group name=\"pin_{a}_{b}\">\n    <drake:member link=\"{a}\"/>\n    <drake:member link=\"{b}\"/>\n    <drake:ignored_collision_filter_group name=\"pin_{a}_{b}\"/>\n  </drake:collision_filter_group>\n"
        ));
    }
    out
}

/// Gazebo's model block: self-collision on when the parts carry collision geometry (the
/// pins are all joints in SDFormat: the chain, the couplers' and the loops').
fn gazebo_block(collisions: &CollisionModel) -> String {
    if collisions.pinned.is_empty() {
        return String::new();
    }
    "  <gazebo>\n    <self_collide>true</self_collide>\n  </gazebo>\n".into()
}

/// The MuJoCo block: compiler settings. (MuJoCo's URDF importer reads no `<contact>`
/// from it; the collision geometry needs no filter there, see [`collision`].)
const MUJOCO_BLOCK: &str =
    "  <mujoco>\n    <compiler discardvisual=\"false\" fusestatic=\"false\"/>\n  </mujoco>\n";

fn limit(lo: f64, hi: f64) -> u::JointLimit {
    u::JointLimit {
        lower: lo.min(hi),
        upper: lo.max(hi),
        effort: 10.0,
        velocity: 100.0,
        ..Default::default()
    }
}

/// The serial chain shared by both descriptions: body → thigh → shin → foot → toe.
fn chain_joints(design: &Design) -> Vec<u::Joint> {
    let s = &design.segments;
    let (c, e) = (&design.gear.crouch, &design.gear.extended);
    let j = |parent: Rigid, child: Rigid, flip: bool, axis_y: f64, jt: Joint| u::Joint {
        name: jt.name().into(),
        joint_type: u::JointType::Revolute,
        // The joint sits at the far end of the parent segment (the hip at the body's origin).
        origin: u::Pose {
            xyz: v3(if parent == Rigid::Body { 0.0 } else { parent.length_m(s) }, 0.0, 0.0),
            rpy: v3(0.0, if flip { PI } else { 0.0 }, 0.0),
        },
        parent: u::LinkName { link: parent.name() },
        child: u::LinkName { link: child.name() },
        axis: u::Axis { xyz: v3(0.0, axis_y, 0.0) },
        limit: limit(e.get(jt), c.get(jt)),
        calibration: None,
        dynamics: None,
        mimic: None,
        safety_controller: None,
    };
    // Each child frame's x points along its segment away from its joint: the frames
    // that turn to do so (thigh and toe) are flipped, and each axis is ±y so that the
    // position is θ of docs/conventions.md.
    let flipped = [true, false, false, true];
    (0..4).map(|i| j(CHAIN[i], CHAIN[i + 1], flipped[i], CHAIN_JOINT_AXIS_Y[i], CHAIN_JOINTS[i])).collect()
}

fn rigid_link(
    layout: &Parts,
    r: Rigid,
    w: &WorldPose,
    design: &Design,
    collisions: &CollisionModel,
) -> Result<u::Link, ExportError> {
    let fab = &design.fabrication;
    let li = link_inertia(layout, r, w, fab.link_width_m, fab.thickness_m, design.body.height_m);
    if !li.is_valid() {
        return Err(ExportError::Inertia { link: r.name(), mass_kg: li.mass_kg, iyy: li.iyy });
    }
    let (visual, collision) = geometry(layout, r, w, design, collisions);
    Ok(u::Link { name: r.name(), inertial: inertial(&li), visual, collision })
}

/// Joint positions of the mechanism at a pose, by joint name.
fn mechanism_positions(
    l: &LegLinkage,
    hip_rad: f64,
    crouch: &WorldPose,
) -> Option<(HashMap<String, f64>, WorldPose)> {
    let st = l.solve(hip_rad)?;
    let w = l.pose_world(&st);
    let mut q = HashMap::new();
    for j in CHAIN_JOINTS {
        q.insert(j.name().to_string(), st.posture.get(j));
    }
    for spec in &FOURBARS {
        let f = spec.name;
        let base = coupler_angle(f, crouch);
        q.insert(
            format!("{}_coupler_joint", f.name()),
            base + crate::numeric::wrap_pi(coupler_angle(f, &w) - base),
        );
    }
    Some((q, w))
}

/// The URDF text: urdf-rs's, with the extension blocks `head` and `tail`, and Drake's
/// friction (the design's `[jump] friction`) in every collision element.
fn robot_text(robot: &u::Robot, head: &str, tail: &str, friction: f64) -> Result<String, ExportError> {
    let body = u::write_to_string(robot).map_err(|e| ExportError::Writer(e.to_string()))?;
    let body = body.replace(
        "    </collision>",
        &format!(
            "      <drake:proximity_properties>\n        <drake:mu_dynamic value=\"{friction}\"/>\n        <drake:mu_static value=\"{friction}\"/>\n      </drake:proximity_properties>\n    </collision>"
        ),
    );
    let open = format!("<robot name=\"{}\">", robot.name);
    let Some(rest) = body.strip_prefix(&open) else {
        return Err(ExportError::Writer("unexpected urdf-rs output".into()));
    };
    let rest = rest
        .trim_end()
        .strip_suffix("</robot>")
        .ok_or_else(|| ExportError::Writer("unexpected urdf-rs output".into()))?;
    Ok(format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"{}\" xmlns:drake=\"http://drake.mit.edu\">\n{head}{}\n{tail}</robot>\n",
        robot.name,
        rest.trim_matches('\n')
    ))
}

/// `<name>.urdf`: the mechanism with its four-bars, the loops cut at the output pins.
pub fn mechanism_urdf(design: &Design, l: &LegLinkage, layout: &Parts) -> Result<String, ExportError> {
    let crouch = crouch_pose(l).ok_or(ExportError::NotAssembled)?;
    let collisions = collision_model(design, layout, &crouch);
    let mut links = Vec::new();
    for r in CHAIN {
        links.push(rigid_link(layout, r, &crouch, design, &collisions)?);
    }
    let mut joints = chain_joints(design);
    // Coupler joint ranges over the stroke (with a margin).
    let mut ranges = [(f64::INFINITY, f64::NEG_INFINITY); 3];
    for k in 0..=200 {
        let h = l.gear.hip_at_fraction(k as f64 / 200.0);
        if let Some((q, _)) = mechanism_positions(l, h, &crouch) {
            for spec in &FOURBARS {
                let x = q[&format!("{}_coupler_joint", spec.label)];
                let r = &mut ranges[spec.name.index()];
                *r = (r.0.min(x), r.1.max(x));
            }
        }
    }
    let mut tail = drake_filters(&collisions) + &gazebo_block(&collisions);
    for spec in &FOURBARS {
        let f = spec.name;
        let n = spec.label;
        let coupler = Rigid::Coupler(f);
        links.push(rigid_link(layout, coupler, &crouch, design, &collisions)?);
        links.push(frame_link(&format!("{n}_coupler_end")));
        links.push(frame_link(&format!("{n}_pin")));
        let pins = &crouch.pins[f.index()];
        let a_local = frame(input_rigid(f), &crouch).local(pins.a);
        let b_local = frame(output_rigid(f), &crouch).local(pins.b);
        let c = l.fourbars[f.index()].fourbar.c_m;
        let (lo, hi) = ranges[f.index()];
        joints.push(u::Joint {
            name: format!("{n}_coupler_joint"),
            joint_type: u::JointType::Revolute,
            origin: u::Pose { xyz: v3(a_local.x, 0.0, a_local.y), rpy: v3(0.0, 0.0, 0.0) },
            parent: u::LinkName { link: input_rigid(f).name() },
            child: u::LinkName { link: coupler.name() },
            axis: u::Axis { xyz: v3(0.0, -1.0, 0.0) },
            limit: limit(lo - 0.35, hi + 0.35),
            calibration: None,
            dynamics: None,
            mimic: None,
            safety_controller: None,
        });
        let fixed = |name: String, parent: String, child: String, uv: Vector2<f64>| u::Joint {
            name,
            joint_type: u::JointType::Fixed,
            origin: u::Pose { xyz: v3(uv.x, 0.0, uv.y), rpy: v3(0.0, 0.0, 0.0) },
            parent: u::LinkName { link: parent },
            child: u::LinkName { link: child },
            axis: u::Axis { xyz: v3(0.0, 1.0, 0.0) },
            limit: u::JointLimit::default(),
            calibration: None,
            dynamics: None,
            mimic: None,
            safety_controller: None,
        };
        joints.push(fixed(
            format!("{n}_coupler_end_joint"),
            coupler.name(),
            format!("{n}_coupler_end"),
            Vector2::new(c, 0.0),
        ));
        joints.push(fixed(format!("{n}_pin_joint"), output_rigid(f).name(), format!("{n}_pin"), b_local));
        tail.push_str(&format!(
            "  <drake:ball_constraint>\n    <drake:ball_constraint_body_A name=\"{n}_coupler_end\"/>\n    <drake:ball_constraint_body_B name=\"{n}_pin\"/>\n    <drake:ball_constraint_p_AP value=\"0 0 0\"/>\n    <drake:ball_constraint_p_BQ value=\"0 0 0\"/>\n  </drake:ball_constraint>\n"
        ));
        // SDFormat lumps the fixed frame links into their parents, so the loop joint
        // names the coupler and the output body, its pose the pin in the child's frame.
        tail.push_str(&format!(
            "  <gazebo>\n    <joint name=\"{n}_loop\" type=\"revolute\">\n      <pose>{} 0 {} 0 0 0</pose>\n      <parent>{}</parent>\n      <child>{}</child>\n      <axis>\n        <xyz>0 1 0</xyz>\n      </axis>\n    </joint>\n  </gazebo>\n",
            b_local.x,
            b_local.y,
            coupler.name(),
            output_rigid(f).name(),
        ));
    }
    let robot = u::Robot { name: design.name.clone(), version: None, links, joints, materials: vec![] };
    let text = robot_text(&robot, MUJOCO_BLOCK, &tail, design.jump.friction)?;
    self_check(&text, design, Some(l), &crouch)?;
    Ok(text)
}

/// `<name>_gear.urdf`: the ideal gear model, knee, ankle and tmt mimicking the hip.
pub fn gear_urdf(design: &Design, layout: &Parts) -> Result<String, ExportError> {
    let w = crate::takeoff::gear_pose(design, design.gear.crouch.hip_rad);
    let collisions = collision_model(design, layout, &w);
    let mut links = Vec::new();
    for r in CHAIN {
        links.push(rigid_link(layout, r, &w, design, &collisions)?);
    }
    let mut joints = chain_joints(design);
    let c = &design.gear.crouch;
    for (j, jt) in joints.iter_mut().zip(CHAIN_JOINTS).skip(1) {
        let r = design.gear.ratio(jt);
        j.mimic = Some(u::Mimic {
            joint: "hip".into(),
            multiplier: Some(r),
            offset: Some(c.get(jt) - r * c.hip_rad),
        });
    }
    let robot =
        u::Robot { name: format!("{}_gear", design.name), version: None, links, joints, materials: vec![] };
    let text = robot_text(
        &robot,
        MUJOCO_BLOCK,
        &(drake_filters(&collisions) + &gazebo_block(&collisions)),
        design.jump.friction,
    )?;
    self_check(&text, design, None, &w)?;
    Ok(text)
}

/// Forward kinematics of a parsed URDF: every link's pose for joint positions.
fn forward(
    robot: &u::Robot,
    q: &HashMap<String, f64>,
) -> Result<BTreeMap<String, Isometry3<f64>>, ExportError> {
    let mut out = BTreeMap::new();
    let children: HashMap<&str, Vec<&u::Joint>> = robot.joints.iter().fold(HashMap::new(), |mut m, j| {
        m.entry(j.parent.link.as_str()).or_default().push(j);
        m
    });
    let mut stack = vec![(CHAIN[0].name(), Isometry3::identity())];
    while let Some((name, t)) = stack.pop() {
        if let Some(js) = children.get(name.as_str()) {
            for j in js {
                let o = &j.origin;
                let base = Isometry3::from_parts(
                    Translation3::new(o.xyz[0], o.xyz[1], o.xyz[2]),
                    UnitQuaternion::from_euler_angles(o.rpy[0], o.rpy[1], o.rpy[2]),
                );
                let angle = match j.joint_type {
                    u::JointType::Fixed => 0.0,
                    _ => match (&j.mimic, q.get(&j.name)) {
                        (_, Some(x)) => *x,
                        (Some(m), None) => {
                            q.get(&m.joint).copied().unwrap_or(0.0) * m.multiplier.unwrap_or(1.0)
                                + m.offset.unwrap_or(0.0)
                        }
                        (None, None) => return Err(ExportError::NoPosition(j.name.clone())),
                    },
                };
                let axis = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
                let rot = UnitQuaternion::from_scaled_axis(axis.normalize() * angle);
                stack.push((
                    j.child.link.clone(),
                    t * base * Isometry3::from_parts(Translation3::identity(), rot),
                ));
            }
        }
        out.insert(name, t);
    }
    Ok(out)
}

/// Reads the text back and checks it (see the module doc).
fn self_check(
    text: &str,
    design: &Design,
    l: Option<&LegLinkage>,
    crouch: &WorldPose,
) -> Result<(), ExportError> {
    let robot = u::read_from_string(text).map_err(|e| ExportError::ReadBack(e.to_string()))?;
    let names: Vec<&str> = robot.links.iter().map(|k| k.name.as_str()).collect();
    let mut parents: HashMap<&str, &str> = HashMap::new();
    for j in &robot.joints {
        for end in [&j.parent.link, &j.child.link] {
            if !names.contains(&end.as_str()) {
                return Err(ExportError::MissingLink { joint: j.name.clone(), link: end.clone() });
            }
        }
        if parents.insert(j.child.link.as_str(), j.parent.link.as_str()).is_some() {
            return Err(ExportError::TwoParents(j.child.link.clone()));
        }
        if let Some(m) = &j.mimic {
            let Some(target) = robot.joints.iter().find(|k| k.name == m.joint) else {
                return Err(ExportError::MimicMissing { joint: j.name.clone(), target: m.joint.clone() });
            };
            if target.mimic.is_some() {
                return Err(ExportError::MimicChain(j.name.clone()));
            }
        }
    }
    let roots: Vec<_> = names.iter().filter(|n| !parents.contains_key(*n)).collect();
    if roots.len() != 1 || *roots[0] != CHAIN[0].name() {
        return Err(ExportError::Roots(roots.iter().map(|r| r.to_string()).collect()));
    }
    for k in &robot.links {
        let i = &k.inertial;
        let li = LinkInertia {
            mass_kg: i.mass.value,
            com: Vector2::zeros(),
            ixx: i.inertia.ixx,
            iyy: i.inertia.iyy,
            izz: i.inertia.izz,
            ixz: i.inertia.ixz,
        };
        if !li.is_valid() {
            return Err(ExportError::Inertia { link: k.name.clone(), mass_kg: li.mass_kg, iyy: li.iyy });
        }
    }
    // Forward kinematics of the file at crouch, stand and extended: the joints must
    // land where the kinematics says, and the loops must close.
    let mut hips = vec![design.gear.crouch.hip_rad, design.gear.extended.hip_rad];
    // A stand outside the stroke is not a posture of the linkage (check warns of it).
    let (c, e) = (design.gear.crouch.hip_rad, design.gear.extended.hip_rad);
    if let Some(s) = design.stand
        && (c.min(e)..=c.max(e)).contains(&s.hip_rad)
    {
        hips.push(s.hip_rad);
    }
    for h in hips {
        let (q, w) = match l {
            Some(l) => mechanism_positions(l, h, crouch).ok_or(ExportError::NotAssembled)?,
            None => {
                let mut q = HashMap::new();
                q.insert("hip".to_string(), h);
                (q, crate::takeoff::gear_pose(design, h))
            }
        };
        let fk = forward(&robot, &q)?;
        // Leg frame = toe frame; every joint origin in it.
        let toe_inv = fk["toe"].inverse();
        let at = |link: &str| {
            let p = toe_inv * fk[link] * nalgebra::Point3::origin();
            Vector2::new(p.x, p.z)
        };
        let expect = [("thigh", w.leg.hip), ("shin", w.leg.knee), ("foot", w.leg.ankle), ("toe", w.leg.tmt)];
        for (link, p) in expect {
            if !((at(link) - p.coords).norm() <= 1e-9) {
                return Err(ExportError::Kinematics {
                    link: link.into(),
                    off_m: (at(link) - p.coords).norm(),
                });
            }
        }
        if l.is_some() {
            for spec in &FOURBARS {
                let n = spec.label;
                let r = (at(&format!("{n}_coupler_end")) - at(&format!("{n}_pin"))).norm();
                if !(r < MAX_LOOP_RESIDUAL_M) {
                    return Err(ExportError::LoopOpen { fourbar: spec.name, residual_m: r, hip_rad: h });
                }
            }
        }
    }
    Ok(())
}

/// `<name>_loops.json`: each closure's two links and anchors in their frames.
pub fn loops_json(design: &Design, l: &LegLinkage, layout: &Parts) -> Result<String, ExportError> {
    let crouch = crouch_pose(l).ok_or(ExportError::NotAssembled)?;
    let loops: Vec<_> = FOURBARS
        .iter()
        .map(|spec| {
            let f = spec.name;
            let n = spec.label;
            let c = l.fourbars[f.index()].fourbar.c_m;
            let b: Frame2 = frame(output_rigid(f), &crouch);
            let bl = b.local(crouch.pins[f.index()].b);
            serde_json::json!({
                "name": n,
                "link_a": format!("{n}_coupler"),
                "anchor_a_m": [c, 0.0, 0.0],
                "link_b": output_rigid(f).name(),
                "anchor_b_m": [bl.x, 0.0, bl.y],
                "frame_links": [format!("{n}_coupler_end"), format!("{n}_pin")],
                "axis": [0.0, 1.0, 0.0],
                "type": "revolute about y (a point-on-point closure in the sagittal plane)",
            })
        })
        .collect();
    let pinned: Vec<[String; 2]> =
        collision::pinned_pairs(layout).iter().map(|(a, b)| [a.name(), b.name()]).collect();
    let v = serde_json::json!({
        "robot": design.name,
        "urdf": format!("{}.urdf", design.name),
        "collision_filter_pairs": pinned,
        "collision_filter_note": "pairs of links joined by a pin. The segments' outlines overlap at their joints, each a parent and its child (left unchecked by MuJoCo, PyBullet, Drake and Gazebo by default); the couplers' outlines stop short of their pins. To filter them all in PyBullet: setCollisionFilterPair(robot, robot, linkA, linkB, enableCollision=0) for each pair",
        "note": "anchors are in the named link frames of the URDF, metres; PyBullet's createConstraint takes them relative to each link's centre of mass",
        "loops": loops,
    });
    serde_json::to_string_pretty(&v).map(|t| t + "\n").map_err(|e| ExportError::Writer(e.to_string()))
}
