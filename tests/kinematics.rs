//! Gear model and leg kinematics against the thesis (Tables 5.2, 5.3; docs/conventions.md).

use synth::design::Design;
use synth::kinematics::{Joint, pose};
use synth::templates::template;

fn load(name: &str) -> Design {
    Design::from_toml_str(template(name).unwrap(), name).unwrap()
}

#[test]
fn table_5_3_ratios() {
    // Table 5.3: Δθ = 110, 110, 110, 50 → ratios 1, 1, 50/110.
    let r = load("rook").gear.ratios();
    assert!((r[0] - 1.0).abs() < 1e-12);
    assert!((r[1] - 1.0).abs() < 1e-12);
    assert!((r[2] - 0.454_545_454_545).abs() < 1e-9);
}

#[test]
fn table_5_2_ratios() {
    // Table 5.2: Δθ crouch→stand = 35, 65, 100, 45 → 65/35, 100/35, 45/35.
    let r = load("rook-initial").gear.ratios();
    assert!((r[0] - 65.0 / 35.0).abs() < 1e-12);
    assert!((r[1] - 100.0 / 35.0).abs() < 1e-12);
    assert!((r[2] - 45.0 / 35.0).abs() < 1e-12);
}

#[test]
fn stand_postures_lie_on_the_gear_line_at_80_percent() {
    for name in ["rook", "rook-initial"] {
        let d = load(name);
        let st = d.stand.unwrap();
        let on = d.gear.posture_at(d.gear.hip_at_fraction(0.8));
        for j in [Joint::Hip, Joint::Knee, Joint::Ankle, Joint::Tmt] {
            assert!((st.get(j) - on.get(j)).abs() < 1e-9, "{name} {j:?}");
        }
        assert!(d.warnings.is_empty());
    }
}

#[test]
fn table_5_3_cg_positions() {
    // docs/conventions.md for Table 5.3: crouch (53.4, 75.5), stand (13.7, 255.6), extended (−1.9, 279.7) mm.
    let d = load("rook");
    let cases =
        [(d.gear.crouch, 53.4, 75.5), (d.stand.unwrap(), 13.7, 255.6), (d.gear.extended, -1.9, 279.7)];
    for (p, x, z) in cases {
        let cg = pose(&d.segments, &p).cg * 1e3;
        assert!((cg.x - x).abs() < 0.1 && (cg.y - z).abs() < 0.1, "{cg:?} vs ({x}, {z})");
    }
}

#[test]
fn gear_form_gives_the_same_design() {
    // docs/design-toml.md: ratios + hip_extended must give what the extended posture gives.
    let text = template("rook")
        .unwrap()
        .replace("extended = { hip = 54,  knee = 40,  ankle = 30,  tmt = 110 }   # 100 %", "")
        + "\n[gear]\nratios = { knee = 1, ankle = 1, tmt = 0.45454545454545453 }\nhip_extended = 54\n";
    let a = Design::from_toml_str(&text, "g.toml").unwrap();
    let b = load("rook");
    for j in [Joint::Hip, Joint::Knee, Joint::Ankle, Joint::Tmt] {
        assert!((a.gear.extended.get(j) - b.gear.extended.get(j)).abs() < 1e-12);
    }
}

#[test]
fn off_gear_stand_is_a_warning() {
    let text = template("rook").unwrap().replace("knee = 62,", "knee = 63,");
    let d = Design::from_toml_str(&text, "w.toml").unwrap();
    assert_eq!(d.warnings.len(), 1, "{:?}", d.warnings);
    assert!(d.warnings[0].contains("knee"));
}

/// The body's pitch against the gear model is e_tmt − e_ankle + e_knee of the joint
/// errors (docs/conventions.md: the body's direction is θ_tmt − θ_ankle + θ_knee − θ_hip), here summed
/// from the joints at 4001 hip angles, against the verification's figure.
#[test]
fn the_body_pitch_deviation_is_the_signed_sum_of_the_joint_errors() {
    use synth::pipeline::{Options, analyse};
    for name in ["rook", "rook-initial"] {
        let d = load(name);
        let an = analyse(&d, &Options::default()).unwrap();
        let g = &d.gear;
        let mut worst = 0.0_f64;
        for k in 0..=4000 {
            let h = g.hip_at_fraction(k as f64 / 4000.0);
            let Some(st) = an.linkage.solve(h) else { continue };
            let ideal = g.posture_at(h);
            let e = |j: Joint| st.posture.get(j) - ideal.get(j);
            worst = worst.max((e(Joint::Tmt) - e(Joint::Ankle) + e(Joint::Knee)).abs());
        }
        let v = an.verification.pitch_deviation_rad;
        assert!(v <= worst + 1e-12 && worst - v < 1e-5, "{name}: {v} vs {worst}");
        // And it is not the body's Cg: the two are different figures.
        assert!(v > 0.0 && an.verification.cg_deviation_m > 0.0);
    }
}
