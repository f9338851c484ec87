//! The robot descriptions' collision geometry (`[export] collisions`): plate depths, no
//! two plates of one layer meeting, the body beside the leg, the ground contacts, the modes.
//! Distances are re-derived here from the pieces and the linkage's pin positions with a
//! closed-form segment distance, not from the export's own arithmetic.

use nalgebra::{Point2, Vector2};
use synth::design::{Collisions, Design};
use synth::export::collision::{CollisionModel, Role, Solid, collision_model};
use synth::frames::{crouch_pose, frame};
use synth::interference::distance_segment_segment;
use synth::kinematics::{Anchor, Rigid};
use synth::pipeline::{Analysis, Options, analyse};
use synth::templates::template;

fn rook(extra: &str) -> Analysis {
    let t = format!("{}{extra}", template("rook").unwrap());
    let d = Design::from_toml_str(&t, "rook.toml").unwrap();
    analyse(&d, &Options::default()).unwrap()
}

fn model(an: &Analysis) -> CollisionModel {
    let crouch = crouch_pose(&an.linkage).unwrap();
    collision_model(&an.design, &an.takeoff.layout, &crouch)
}

fn v(p: Point2<f64>) -> parry2d_f64::math::Vector {
    parry2d_f64::math::Vector::new(p.x, p.y)
}

#[test]
fn pieces_lie_at_their_plates_depths_and_the_body_beside_the_leg() {
    let an = rook("");
    let m = model(&an);
    let fab = &an.design.fabrication;
    // Layer pitch: plate 3 mm + gap 0.5 mm (the defaults).
    assert!((fab.layer_y_m(1) - 3.5e-3).abs() < 1e-15 && (fab.layer_y_m(-1) + 3.5e-3).abs() < 1e-15);
    for plate in &an.stack.plates {
        for &k in &plate.members {
            let p = &an.takeoff.layout.parts[k];
            // A segment bar cut again in a further plate is its own part there,
            // `<bar>_<layer>` (`Stack::layered`).
            let stem = if p.layer == plate.layer {
                p.name.clone()
            } else {
                format!("{}_{}", p.name, synth::stack::layer_label(plate.layer))
            };
            // (The ground contacts, `toe_tip_contact` among them, lie on the mid-plane.)
            let own = |c: &&synth::export::collision::Piece| {
                c.role != Role::Ground
                    && (c.name == format!("{stem}_box") || c.name.starts_with(&format!("{stem}_end_")))
            };
            for piece in m.pieces.iter().filter(own) {
                if piece.name == "body_outline_box" {
                    continue;
                }
                assert_eq!(piece.y_m, fab.layer_y_m(plate.layer), "{}", piece.name);
            }
        }
    }
    // The body outline clears the most negative plate by the layer gap.
    let body = m.pieces.iter().find(|c| c.name == "body_outline_box").unwrap();
    let Solid::Box([_, depth, _]) = body.solid else { panic!() };
    assert_eq!(depth, an.design.body.height_m);
    let top = body.y_m + depth / 2.0;
    let lowest_plate = fab.layer_y_m(an.stack.range().0) - fab.thickness_m / 2.0;
    assert!((lowest_plate - top - fab.layer_gap_m).abs() < 1e-12, "{top} {lowest_plate}");
    // The body's hip → Cg strut is not a plate.
    assert!(!m.pieces.iter().any(|c| c.name.starts_with("body_box") || c.name.starts_with("body_end")));
    // The ground contacts: the heel and the toe tip, on the toe.
    let ground: Vec<_> = m.pieces.iter().filter(|c| c.role == Role::Ground).collect();
    assert_eq!(ground.len(), 2);
    assert!(ground.iter().all(|c| c.rigid == Rigid::Toe && c.y_m == 0.0));
}

/// A piece's centre line in its body's frame: a box's long axis, a cylinder's centre.
fn centre_line(c: &synth::export::collision::Piece) -> (Vector2<f64>, Vector2<f64>) {
    match c.solid {
        Solid::Box([len, _, _]) => {
            let u = Vector2::new(c.angle_rad.cos(), c.angle_rad.sin()) * (len / 2.0);
            (c.at_m - u, c.at_m + u)
        }
        Solid::Cylinder { .. } | Solid::Sphere { .. } => (c.at_m, c.at_m),
    }
}

#[test]
fn no_two_plates_in_one_layer_meet_over_the_stroke_pinned_pairs_included() {
    // The collision pieces re-derived: every box is link_width high about its centre line
    // and every end cylinder link_width across, so two pieces of one depth are as far
    // apart as their centre lines less a link width. Over the 201 poses of the stroke
    // path, no two pieces of different bodies at one depth come closer than the
    // clearance, pinned pairs included: no client needs a filter.
    for design in ["rook", "rook-initial"] {
        let d = Design::from_toml_str(template(design).unwrap(), "design.toml").unwrap();
        let an = analyse(&d, &Options::default()).unwrap();
        let m = model(&an);
        let fab = &an.design.fabrication;
        assert_eq!(an.path.poses.len(), 201);
        let pieces: Vec<_> =
            m.pieces.iter().filter(|c| c.role != Role::Ground && c.name != "body_outline_box").collect();
        let mut pairs = 0;
        let mut least = f64::INFINITY;
        for (i, p) in pieces.iter().enumerate() {
            for q in &pieces[i + 1..] {
                if p.rigid == q.rigid || p.y_m != q.y_m {
                    continue;
                }
                pairs += 1;
                let (pa, pb) = centre_line(p);
                let (qa, qb) = centre_line(q);
                for w in &an.path.poses {
                    let (f, g) = (frame(p.rigid, w), frame(q.rigid, w));
                    let d = distance_segment_segment(
                        v(f.world(pa)),
                        v(f.world(pb)),
                        v(g.world(qa)),
                        v(g.world(qb)),
                    ) - fab.link_width_m;
                    least = least.min(d);
                }
            }
        }
        assert!(pairs > 0);
        assert!(least >= fab.clearance_m - 1e-9, "{design}: {least}");
        // Two parts that share a pin are in different layers (and so in neighbouring ones:
        // a pin passes through its own plates only).
        let parts = &an.takeoff.layout.parts;
        for (i, p) in parts.iter().enumerate() {
            for q in &parts[i + 1..] {
                if p.rigid != q.rigid && p.pins.iter().any(|x| q.pins.contains(x)) {
                    assert_ne!(p.layer, q.layer, "{} {}", p.name, q.name);
                }
            }
        }
    }
}

#[test]
fn the_foot_starts_one_link_width_from_the_tmt() {
    let an = rook("");
    let m = model(&an);
    let crouch = crouch_pose(&an.linkage).unwrap();
    let w = an.design.fabrication.link_width_m;
    let f = frame(Rigid::Foot, &crouch);
    let tmt = f.local(Anchor::Tmt.at(&crouch, 0.0));
    let ends: Vec<_> = m.pieces.iter().filter(|c| c.name.starts_with("foot_end")).collect();
    let nearest = ends.iter().map(|c| (c.at_m - tmt).norm()).fold(f64::INFINITY, f64::min);
    assert!((nearest - w).abs() < 1e-12, "{nearest}");
}

#[test]
fn the_modes_keep_what_they_say() {
    for (mode, text, pieces) in [
        (Collisions::GroundOnly, "\n[export]\ncollisions = \"ground-only\"\n", 2),
        (Collisions::None, "\n[export]\ncollisions = \"none\"\n", 0),
    ] {
        let an = rook(text);
        assert_eq!(an.design.export.collisions, mode);
        let m = model(&an);
        assert_eq!(m.pieces.len(), pieces);
        assert!(m.pinned.is_empty());
    }
    let bad = format!("{}\n[export]\ncollisions = \"some\"\n", template("rook").unwrap());
    let e = Design::from_toml_str(&bad, "rook.toml").unwrap_err();
    assert_eq!(e.key.as_deref(), Some("export.collisions"));
    assert!(e.line.is_some() && e.message.contains("ground-only"), "{e:?}");
    let gap = template("rook").unwrap().replace("density = 1600", "density = 1600\nlayer_gap = -1");
    let e = Design::from_toml_str(&gap, "rook.toml").unwrap_err();
    assert_eq!(e.key.as_deref(), Some("fabrication.layer_gap"));
}
