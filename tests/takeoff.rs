//! Take-off estimates against the thesis (§5.4.2, Fig. 5.26; eqs. 3.8, 3.20).

use synth::design::Design;
use synth::kinematics::pose;
use synth::parts::Parts;
use synth::pipeline::{Options, analyse};
use synth::takeoff::{G_MPS2, Kinematics, estimate};
use synth::templates::template;

fn load(name: &str, edit: &[(&str, &str)]) -> Design {
    let mut t = template(name).unwrap().to_string();
    for (a, b) in edit {
        assert!(t.contains(a));
        t = t.replace(a, b);
    }
    Design::from_toml_str(&t, name).unwrap()
}

#[test]
fn table_5_2_gear_extended_speed() {
    // §5.4.2: k = 11.5 N·m/rad gives V⁻ = 3.33 m/s for Table 5.2 (3.3 within 2 %).
    let d = load("rook-initial", &[]);
    let t = estimate(&d, Kinematics::Gear, &Parts::for_gear(&d), false).unwrap();
    assert!((t.speed_minus_mps - 3.3).abs() / 3.3 < 0.02, "{}", t.speed_minus_mps);
}

#[test]
fn table_5_2_spring_for_target() {
    // §5.4.2: V⁺ = 3 m/s needs V⁻ = 3.33 m/s (eq. 3.8, 450 g body, 50 g leg) and k = 11.5.
    let d = load("rook-initial", &[("spring = 11.5", "target_takeoff_speed = 3.0")]);
    let t = estimate(&d, Kinematics::Gear, &Parts::for_gear(&d), false).unwrap();
    let k = t.spring_for_target_nm_per_rad.unwrap();
    assert!((k - 11.5).abs() / 11.5 < 0.03, "{k}");
    assert!((t.v_plus_mps - 3.0).abs() < 1e-9);
    assert!((t.speed_minus_mps - 3.0 * 500.0 / 450.0).abs() < 1e-9, "{}", t.speed_minus_mps);
}

#[test]
fn table_5_3_gear_speeds() {
    // Fig. 5.26: extended 3.3 m/s, take-off 3.0 m/s (each within 3 %).
    let d = load("rook", &[]);
    let t = estimate(&d, Kinematics::Gear, &Parts::for_gear(&d), false).unwrap();
    assert!((t.speed_minus_mps - 3.3).abs() / 3.3 < 0.03, "{}", t.speed_minus_mps);
    assert!((t.v_plus_mps - 3.0).abs() / 3.0 < 0.03, "{}", t.v_plus_mps);
}

#[test]
fn momentum_transfer_is_eq_3_8() {
    for name in ["rook", "rook-initial"] {
        let d = load(name, &[]);
        let t = estimate(&d, Kinematics::Gear, &Parts::for_gear(&d), false).unwrap();
        let ratio = d.masses.body_kg / (d.masses.body_kg + d.masses.leg_kg);
        assert!((t.v_plus_mps / t.speed_minus_mps - ratio).abs() < 1e-12);
    }
}

#[test]
fn table_5_3_stability() {
    // docs/conventions.md / §9: stand Cg x ≈ 13.7 mm inside [0, 54]; crouch at the toe tip (53.4 of
    // 54 mm); extended just behind the Tmt joint (−1.9 mm), unstable.
    let d = load("rook", &[]);
    let an = analyse(&d, &Options::default()).unwrap();
    let s: std::collections::HashMap<_, _> = an.takeoff.stability.iter().cloned().collect();
    assert!((s["stand"].cg_x_m * 1e3 - 13.7).abs() < 0.1 && s["stand"].stable);
    assert!((s["crouch"].cg_x_m * 1e3 - 53.4).abs() < 0.1 && s["crouch"].margin_m < 1e-3);
    assert!((s["extended"].cg_x_m * 1e3 + 1.9).abs() < 0.1 && !s["extended"].stable);
}

#[test]
fn jacobian_speed_matches_a_finite_difference_energy_check() {
    // Along the synthesised linkage's own path: V⁻ from the Jacobians (instantaneous
    // ratios) against the energy balance with dCg/dθ and dδ_body/dθ from central
    // differences of the solved positions.
    let d = load("rook", &[]);
    let an = analyse(&d, &Options::default()).unwrap();
    let l = &an.linkage;
    let t = estimate(&d, Kinematics::Linkage(l), &Parts::for_linkage(&d, l.link_lengths()), false).unwrap();
    let (hc, he) = (d.gear.crouch.hip_rad, d.gear.extended.hip_rad);
    let h = 1e-6;
    let at = |x: f64| l.solve(x).unwrap().posture;
    let cg = |x: f64| pose(&d.segments, &at(x)).cg;
    let body = |x: f64| pose(&d.segments, &at(x)).dir.body_rad;
    let jp = (cg(he + h) - cg(he - h)) / (2.0 * h);
    let jw = (body(he + h) - body(he - h)) / (2.0 * h);
    let (mb, ib, k) = (d.masses.body_kg, d.masses.body_inertia_kgm2, d.actuator.spring_nm_per_rad.unwrap());
    let pe = mb * G_MPS2 * (cg(he).y - cg(hc).y);
    let rate = ((k * (hc - he).powi(2) - 2.0 * pe) / (mb * jp.norm_squared() + ib * jw * jw)).sqrt();
    let v = jp.norm() * rate;
    assert!((v - t.speed_minus_mps).abs() / v < 1e-6, "{v} vs {}", t.speed_minus_mps);
}

#[test]
fn massed_estimate_costs_a_few_percent() {
    // Thesis §5.3.2: the massless segments cost the estimate about 5 %; with the mass
    // in the balance, V⁻ is lower, by at most that order.
    let d = load("rook", &[]);
    let gl = Parts::for_gear(&d);
    let a = estimate(&d, Kinematics::Gear, &gl, false).unwrap();
    let b = estimate(&d, Kinematics::Gear, &gl, true).unwrap();
    let drop = 1.0 - b.speed_minus_mps / a.speed_minus_mps;
    assert!(drop > 0.0 && drop < 0.06, "{drop}");
    // The layout carries exactly the leg mass.
    assert!((gl.leg_mass_kg() - d.masses.leg_kg).abs() < 1e-12);
    let an = analyse(&d, &Options::default()).unwrap();
    assert!((an.takeoff.layout.leg_mass_kg() - d.masses.leg_kg).abs() < 1e-12);
}
