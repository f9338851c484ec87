//! The pins' loads and the strength check (src/loads.rs, src/strength.rs, docs/loads.md).
//!
//! Newton–Euler per rigid body is held to an independent construction: the jump's own
//! Lagrangian model (the whole leg's inertia as splines of the hip angle, its contact
//! forces from the mode's multipliers) and, at rest, the principle of virtual work on the
//! whole robot's centre of mass. The strength formulas are held to hand calculations.

use synth::design::Design;
use synth::loads::{Kinematics, PINS};
use synth::parts::Parts;
use synth::pipeline::{Analysis, Options, analyse};
use synth::strength::{bearing_n, bending_tip_force_n, euler_buckling_n, net_tension_n, pin_shear_n};
use synth::takeoff::G_MPS2;
use synth::templates::template;

/// The rook's design.toml with lines added to `[fabrication]` (a `material` there replaces
/// the template's).
fn rook_text(extra_fabrication: &str) -> String {
    let t: String = template("rook")
        .unwrap()
        .lines()
        .filter(|l| !(extra_fabrication.contains("material =") && l.starts_with("material =")))
        .map(|l| format!("{l}\n"))
        .collect();
    t.replace("[fabrication]\n", &format!("[fabrication]\n{extra_fabrication}\n"))
}

fn rook(extra_fabrication: &str) -> Analysis {
    analyse(&Design::from_toml_str(&rook_text(extra_fabrication), "rook.toml").unwrap(), &Options::default())
        .unwrap()
}

#[test]
fn the_ground_force_and_the_hip_torque_are_the_simulations() {
    // Along the whole take-off, the ground's force on the toe that Newton–Euler needs for
    // the simulated motion is the simulation's own contact force (the multipliers of its
    // Lagrangian model), and the hip torque is the spring's: −k (θ − θ_ext).
    let an = rook("");
    let run = an.jump.linkage_massed.as_ref().unwrap();
    let loads = an.loads.as_ref().unwrap();
    let weight_n = run.jump.samples[0].forces.tip_n + run.jump.samples[0].forces.heel_n;
    let k = an.design.actuator.spring_nm_per_rad.unwrap();
    let he = an.design.gear.extended.hip_rad;
    let mut checked = 0;
    for (s, (_, w)) in run.jump.samples.iter().zip(&loads.takeoff) {
        let w = w.as_ref().expect("no dead point on the rook's stroke");
        let f = s.forces;
        assert!((w.ground_n.x - (f.heel_t + f.tip_t)).abs() < 1e-3 * weight_n, "{} {:?} {:?}", s.t_s, w, f);
        assert!((w.ground_n.y - (f.heel_n + f.tip_n)).abs() < 1e-3 * weight_n, "{} {:?} {:?}", s.t_s, w, f);
        let spring = -k * (s.q[0] - he);
        assert!((w.hip_nm - spring).abs() < 1e-3 * spring.abs().max(0.1), "{} {} {spring}", s.t_s, w.hip_nm);
        checked += 1;
    }
    assert!(checked > 100, "{checked}");
}

#[test]
fn at_rest_the_crouch_hold_is_virtual_work_on_the_centre_of_mass() {
    // Held at rest in the crouch, the ground carries the whole weight and the hip holds
    // Q = m g dz_G/dθ (virtual work of gravity on the whole robot's centre of mass, with
    // the toe flat), found here by central differences of the parts' centre of mass.
    let an = rook("");
    let loads = an.loads.as_ref().unwrap();
    let parts = Parts::for_linkage(&an.design, an.linkage.link_lengths());
    let m = parts.total_mass_kg();
    let hc = an.design.gear.crouch.hip_rad;
    let h = 1e-5;
    let z = |th: f64| {
        let w = an.linkage.pose_world(&an.linkage.solve(th).unwrap());
        parts.total_com(&w).y
    };
    let q_gravity = -m * G_MPS2 * (z(hc + h) - z(hc - h)) / (2.0 * h);
    let w = &loads.crouch_hold;
    assert!((w.ground_n.y - m * G_MPS2).abs() < 1e-9 * m * G_MPS2, "{:?}", w);
    assert!(w.ground_n.x.abs() < 1e-9, "{:?}", w);
    assert!((w.hip_nm + q_gravity).abs() < 1e-6, "{} {q_gravity}", w.hip_nm);
    // The body (with the knee's input horn fixed to it) is held up only at the hip and at
    // the knee's A pin: their vertical forces on it sum to its weight.
    let body = parts.of(synth::kinematics::Rigid::Body).map(|p| p.mass_kg).sum::<f64>() * G_MPS2;
    let up = w.pins[0].y + w.pins[4].y;
    assert!((up - body).abs() < 1e-9 * body, "{up} {body}");
}

#[test]
fn the_stop_impulse_in_flight_leaves_momentum_alone() {
    // In flight the stop is internal: the ground's impulse Newton–Euler needs for the
    // momentum change is nil, and the stop's impulse on θ takes up the hip's rate against
    // a positive inertia.
    let an = rook("");
    let s = an.loads.as_ref().unwrap().stop.as_ref().expect("the rook's hip reaches its stop");
    assert!(s.in_flight);
    let imp = an.jump.linkage_massed.as_ref().unwrap().jump.stop_impact.unwrap();
    let parts = Parts::for_linkage(&an.design, an.linkage.link_lengths());
    let kin = Kinematics::at(&an.linkage, &parts, imp.q[0]).unwrap();
    let w = kin.solve_impulse(&imp.q, &imp.qd_before, &imp.qd_after).unwrap();
    // (Impulses here are of order 0.05 N·s; the ground's is rounding.)
    assert!(w.ground_n.norm() < 1e-7 && w.ground_moment_nm.abs() < 1e-7, "{w:?}");
    assert!(s.inertia_kgm2 > 0.0 && imp.qd_after[0].abs() < 1e-9, "{s:?}");
    // The half-sine peak of a stop of stiffness k: Δθ̇ √(k I).
    let peak = s.hip_rate_radps.abs() * (s.stiffness_nm_per_rad * s.inertia_kgm2).sqrt();
    assert!((s.peak_torque_nm - peak).abs() < 1e-12);
}

#[test]
fn the_strength_formulas_are_the_hand_calculations() {
    // The ankle coupler of the rook, 109 mm, 3 × 6 mm PMMA (E 3.3 GPa): I = 6 × 3³ / 12 =
    // 13.5 mm⁴, P = π² × 3300 × 13.5 / 109² = 439 690.9 / 11 881 = 37.008 N (Euler,
    // pinned–pinned).
    let p = euler_buckling_n(3.3e9, 6e-3, 3e-3, 0.109);
    assert!((p - 37.0079).abs() < 1e-3, "{p}");
    // A 20 mm cantilever of 3 × 6 mm at 600 MPa: F = σ t w² / (6 L) = 600 × 3 × 36 / 120 = 540 N.
    assert!((bending_tip_force_n(600e6, 6e-3, 3e-3, 0.020) - 540.0).abs() < 1e-9);
    // A Ø3 pin at 420 MPa in single shear: 420 × π × 9 / 4 = 2968.81 N.
    assert!((pin_shear_n(420e6, 3e-3) - 2968.805).abs() < 1e-2);
    // Bearing: 400 MPa × 3 mm × 3 mm = 3600 N; net section: 600 MPa × (6 − 3.1) mm × 3 mm = 5220 N.
    assert!((bearing_n(400e6, 3e-3, 3e-3) - 3600.0).abs() < 1e-9);
    assert!((net_tension_n(600e6, 6e-3, 3.1e-3, 3e-3) - 5220.0).abs() < 1e-6);
}

#[test]
fn the_rooks_verdict_is_stated_and_pmma_fails_with_a_fix() {
    let an = rook("");
    let s = an.strength.as_ref().expect("the rook names its material");
    assert_eq!(s.material, "carbon-fibre plate");
    assert!(s.failing().next().is_none() && an.passed());
    let w = s.weakest().unwrap();
    assert!(w.factor >= s.safety_factor, "{w:?}");
    // Every part and every pin has a row.
    assert_eq!(s.parts.len(), parts_and_pins(&an));
    // In PMMA the horns bend: the check fails, names the part, the mode and a fix.
    let pmma = rook("material = \"PMMA\"");
    assert!(!pmma.passed());
    let text: Vec<String> = pmma.failures().iter().map(ToString::to_string).collect();
    let horn =
        text.iter().find(|t| t.starts_with("knee_in_horn (PMMA) yields in bending")).expect("knee horn");
    assert!(horn.contains("carbon-fibre plate holds it") && horn.contains("mm plate"), "{horn}");
}

fn parts_and_pins(an: &Analysis) -> usize {
    let parts = Parts::for_linkage(&an.design, an.linkage.link_lengths());
    parts.parts.iter().filter(|p| !p.is_body()).count() + PINS.len()
}

#[test]
fn bad_strength_keys_name_their_key() {
    for (extra, key) in [
        ("pin_material = \"wood\"", "fabrication.pin_material"),
        ("safety_factor = -1", "fabrication.safety_factor"),
        ("modulus_gpa = 0", "fabrication.modulus_gpa"),
    ] {
        let e = Design::from_toml_str(&rook_text(extra), "rook.toml").unwrap_err().to_string();
        assert!(e.contains(key) && e.contains("rook.toml"), "{e}");
    }
    // A material outside the table with its own values is checked with them.
    let an = rook("material = \"G10\"\nmodulus_gpa = 18\nstrength_mpa = 260\nbearing_mpa = 300");
    assert_eq!(an.strength.as_ref().unwrap().material, "G10");
}
