//! The take-off simulation against its analytic limits (thesis eqs. A.2, 3.20, §5.3.2)
//! and its own physics (energy, the effect of a hold, the delay for a target angle).

use synth::design::Design;
use synth::jump::{
    DelaySolve, Ending, Model, Settings, Table, simulate, solve_delay, world_bars, world_point,
};
use synth::kinematics::Anchor;
use synth::parts::Parts;
use synth::pipeline::{Options, analyse};
use synth::takeoff::{G_MPS2, Kinematics, estimate};
use synth::templates::template;

fn design(name: &str, edit: &[(&str, &str)]) -> Design {
    let mut t = template(name).unwrap().to_string();
    for (a, b) in edit {
        assert!(t.contains(a), "{a}");
        t = t.replacen(a, b, 1);
    }
    Design::from_toml_str(&t, name).unwrap()
}

/// The rook (Table 5.3) with its toe shortened from 54 to 40 mm: with the leg's mass the
/// whole robot's crouch Cg (46.4 mm) is then ahead of the toe tip, so the crouch tips.
fn short_toe() -> Design {
    design("rook", &[("toe = 54", "toe = 40")])
}

#[test]
fn the_tilt_phase_is_the_inverted_pendulum_of_eq_a2() {
    // Held at the crouch, a leg whose Cg is ahead of its toe tip pivots about the tip as
    // one rigid body: ½(m l² + I_cg) θ̇² = m g l (sin θa − sin θb) (thesis eq. A.2), with a
    // point contact (radius 0) that does not slip.
    let d = short_toe();
    let an = analyse(&d, &Options::default()).unwrap();
    let table = Table::new(&d, Model::Linkage(&an.linkage), true).unwrap();
    let mut s = Settings::of(&d);
    s.delay_s = 0.15;
    s.contact_radius_m = 0.0;
    s.friction = 10.0;
    let j = simulate(&d, &table, &s).unwrap();
    // The rigid body's mass, Cg and inertia at the crouch, from the part model directly.
    let parts = Parts::for_linkage(&d, an.linkage.link_lengths());
    let w = an.linkage.pose_world(&an.linkage.solve(d.gear.crouch.hip_rad).unwrap());
    let m = parts.total_mass_kg();
    let cg = parts.total_com(&w);
    let i_cg: f64 = parts
        .parts
        .iter()
        .map(|p| {
            let pl = parts.place(p, &w);
            p.inertia_kgm2 + p.mass_kg * (pl.com - cg).norm_squared()
        })
        .sum();
    let arm = cg - nalgebra::Point2::new(d.segments.toe_m, 0.0);
    let (l, theta_a) = (arm.norm(), arm.y.atan2(arm.x));
    let mut checked = 0;
    for smp in j.samples.iter().filter(|x| x.t_s < 0.0 && x.tilt_rad < -0.01) {
        let theta_b = theta_a + smp.tilt_rad;
        let want = (2.0 * m * G_MPS2 * l * (theta_a.sin() - theta_b.sin()) / (m * l * l + i_cg)).sqrt();
        let got = -smp.omega_body_radps;
        assert!((got - want).abs() / want < 1e-4, "t {} s: {got} vs eq. A.2 {want}", smp.t_s);
        checked += 1;
    }
    assert!(checked > 20, "{checked} samples in the tilt");
}

#[test]
fn clamped_flat_the_massless_model_reaches_eq_3_20() {
    // With the toe clamped flat and only the body massive, the body's velocity at the
    // extended posture is the energy balance of eq. 3.20 (takeoff::estimate, massless).
    for name in ["rook", "rook-initial"] {
        let d = design(name, &[]);
        let est = estimate(&d, Kinematics::Gear, &Parts::for_gear(&d), false).unwrap();
        let table = Table::new(&d, Model::Gear, false).unwrap();
        let mut s = Settings::of(&d);
        s.clamp_toe = true;
        let j = simulate(&d, &table, &s).unwrap();
        let v = j.v_body_at_stop_mps.expect("reaches the stop");
        let rel = (v - est.v_minus_mps).norm() / est.speed_minus_mps;
        assert!(rel < 1e-4, "{name}: {v:?} vs eq. 3.20 {:?} ({rel:e})", est.v_minus_mps);
        // The leg's mass joins at the stop: V⁺ by eq. 3.8 and ω⁺ by eq. 3.9, as the
        // estimate (takeoff.rs, its own code) computes them at the extended posture.
        assert!(
            (j.speed_mps() - est.v_plus_mps).abs() / est.v_plus_mps < 1e-4,
            "{name}: V⁺ {}",
            j.speed_mps()
        );
        let dw = (j.omega_radps - est.omega_plus_radps).abs() / est.omega_plus_radps.abs();
        assert!(dw < 1e-4, "{name}: ω⁺ {} vs eq. 3.9 {}", j.omega_radps, est.omega_plus_radps);
    }
}

/// A leg whose body translates straight up without turning: foot and thigh parallel, the
/// shin as long as both (ratios knee 2, ankle 2, tmt 1 make δ_foot = δ_thigh = π − δ_shin
/// and δ_body constant), so the Cg stays at x = hip_cg·cos δ_body = 73.9 mm. With only the
/// body massive, the ground's force passes through the Cg and is vertical: the centre of
/// pressure stays at 73.9 mm, inside a contact span from −50 mm (heel) to 150 mm (toe).
const LIFT: &str = r#"
name = "lift"
[segments]
toe = 150
heel = 50
foot = 60
shin = 110
thigh = 50
hip_cg = 75
[postures]
crouch   = { hip = 150, knee = 140, ankle = 140, tmt = 160 }
extended = { hip = 100, knee = 40,  ankle = 40,  tmt = 110 }
[mass]
body = 500
leg = 50
body_inertia = 0.001125
[actuator]
spring = 2.2
"#;

#[test]
fn a_contact_span_that_holds_the_centre_of_pressure_takes_off_stably() {
    // Heel and toe leave together (dynamically stable, thesis §5.1.3) and the direction
    // is the toe-flat estimate's (thesis §5.3.2 found the same in both).
    let d = Design::from_toml_str(LIFT, "lift.toml").unwrap();
    let est = estimate(&d, Kinematics::Gear, &Parts::for_gear(&d), false).unwrap();
    let table = Table::new(&d, Model::Gear, false).unwrap();
    let j = simulate(&d, &table, &Settings::of(&d)).unwrap();
    assert_eq!(j.ending, Ending::LiftOff);
    assert!(j.dynamically_stable, "{:?}", j.contacts);
    // The centre of pressure stays where the Cg is while both points carry load.
    for s in j.samples.iter().filter(|s| s.forces.heel_n > 1e-3 && s.forces.tip_n > 1e-3) {
        let cop = (s.forces.heel_n * -d.segments.heel_m + s.forces.tip_n * d.segments.toe_m)
            / (s.forces.heel_n + s.forces.tip_n);
        assert!((cop - 0.075 * 10f64.to_radians().cos()).abs() < 1e-6, "{cop}");
    }
    assert!((j.angle_deg() - est.angle_deg).abs() < 0.5, "{} vs {}", j.angle_deg(), est.angle_deg);
    assert!((j.speed_mps() - est.v_plus_mps).abs() / est.v_plus_mps < 1e-3);
}

#[test]
fn energy_is_conserved_while_nothing_slips_or_hits() {
    // Workless constraints (flat and clamped; pivoting on the sticking toe tip) and no
    // impact: kinetic + gravity + spring energy stays put, to 1e-6 of the spring energy.
    let d = design("rook", &[]);
    let an = analyse(&d, &Options::default()).unwrap();
    let spring_j = 0.5 * 2.2 * (d.gear.crouch.hip_rad - d.gear.extended.hip_rad).powi(2);
    for (massed, clamp) in [(true, true), (true, false), (false, true)] {
        let table = Table::new(&d, Model::Linkage(&an.linkage), massed).unwrap();
        let mut s = Settings::of(&d);
        s.clamp_toe = clamp;
        let j = simulate(&d, &table, &s).unwrap();
        // Up to the first change of contact mode after the start (a slip or the stop).
        let end = j.contacts.get(1).map_or(f64::INFINITY, |c| c.1);
        let end = j.phases.iter().find(|p| p.0 != "extension").map_or(end, |p| p.1.min(end));
        let e: Vec<f64> =
            j.samples.iter().filter(|x| x.t_s < end - 1e-9).map(|x| x.kinetic_j + x.potential_j).collect();
        assert!(e.len() > 100, "{}", e.len());
        let drift = e.iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max);
        assert!(drift < 1e-6 * spring_j, "massed {massed} clamp {clamp}: drift {drift:e} J of {spring_j} J");
    }
}

#[test]
fn on_an_unstable_crouch_the_angle_falls_with_the_hold() {
    // Thesis §5.3.5, Fig. 5.21: the longer the tilt, the lower the take-off angle. (Held
    // 0.3 s, the thigh's horn comes down onto the ground first: the test below.)
    let d = short_toe();
    let an = analyse(&d, &Options::default()).unwrap();
    let table = Table::new(&d, Model::Linkage(&an.linkage), true).unwrap();
    let mut prev = f64::INFINITY;
    for k in 0..=5 {
        let mut s = Settings::of(&d);
        s.delay_s = 0.05 * k as f64;
        let j = simulate(&d, &table, &s).unwrap();
        assert_eq!(j.ending, Ending::LiftOff, "hold {}", s.delay_s);
        assert!(j.angle_deg() < prev, "hold {}: {} after {prev}", s.delay_s, j.angle_deg());
        prev = j.angle_deg();
    }
}

#[test]
fn on_the_templates_a_hold_changes_nothing() {
    // Both templates have stable crouches once the leg's mass is counted: they stand
    // through the hold and jump the same after it.
    for name in ["rook", "rook-initial"] {
        let d = design(name, &[]);
        let an = analyse(&d, &Options::default()).unwrap();
        let table = Table::new(&d, Model::Linkage(&an.linkage), true).unwrap();
        let mut s = Settings::of(&d);
        let a = simulate(&d, &table, &s).unwrap();
        s.delay_s = 0.2;
        let b = simulate(&d, &table, &s).unwrap();
        assert_eq!(b.tilt_at_release_rad, 0.0, "{name}");
        // The same jump, to the integrator's tolerance (its steps fall elsewhere after a hold).
        assert!(
            (a.speed_mps() - b.speed_mps()).abs() < 1e-6 * a.speed_mps(),
            "{} {}",
            a.speed_mps(),
            b.speed_mps()
        );
        assert!((a.angle_deg() - b.angle_deg()).abs() < 1e-5, "{} {}", a.angle_deg(), b.angle_deg());
        assert!((a.liftoff_s - b.liftoff_s).abs() < 1e-7);
    }
}

#[test]
fn the_hold_for_45_degrees() {
    // Solved on the unstable crouch, the hold's simulated take-off is within 0.5° of 45°;
    // on a stable crouch no hold reaches it, and the answer says why.
    let d = short_toe();
    let an = analyse(&d, &Options::default()).unwrap();
    let table = Table::new(&d, Model::Linkage(&an.linkage), true).unwrap();
    match solve_delay(&d, &table, 45f64.to_radians()).unwrap() {
        DelaySolve::Found(delay, j) => {
            assert!((j.angle_deg() - 45.0).abs() < 0.5, "{}", j.angle_deg());
            assert!(delay > 0.1 && delay < 0.5, "{delay}");
            let mut s = Settings::of(&d);
            s.delay_s = delay;
            let again = simulate(&d, &table, &s).unwrap();
            assert!((again.angle_deg() - 45.0).abs() < 0.5);
        }
        DelaySolve::Unreachable(why) => panic!("{why}"),
    }
    let rook = design("rook", &[]);
    let an = analyse(&rook, &Options::default()).unwrap();
    let table = Table::new(&rook, Model::Linkage(&an.linkage), true).unwrap();
    match solve_delay(&rook, &table, 45f64.to_radians()).unwrap() {
        DelaySolve::Unreachable(why) => assert!(why.contains("stable"), "{why}"),
        DelaySolve::Found(d, j) => panic!("found {d} s, {}°", j.angle_deg()),
    }
}

#[test]
fn the_report_carries_the_four_simulations() {
    let d = design("rook", &[]);
    let an = analyse(&d, &Options::default()).unwrap();
    let r: serde_json::Value = serde_json::from_str(&synth::report::Report::new(&an).to_json()).unwrap();
    for k in ["gear", "gear_massed", "linkage", "linkage_massed"] {
        let j = &r["jump"][k];
        assert_eq!(j["ending"], "lift-off", "{k}");
        for f in ["delay_s", "liftoff_s", "v_mps", "angle_deg", "omega_radps", "hip_at_liftoff_deg"] {
            assert!(j[f].as_f64().is_some_and(f64::is_finite), "{k}.{f}");
        }
        assert!(
            j["phases"]
                .as_array()
                .unwrap()
                .iter()
                .any(|p| p["name"] == "lift-off" || p["name"] == "take-off transition")
        );
    }
}

#[test]
fn a_slip_from_the_release_on_is_reported() {
    // The rook with a 44 mm toe, its leg made paired (`[linkage] paired`), held 0.34 s:
    // tipped 42° at the release, its toe tip slides from the release to lift-off
    // (measured). The mode taken at the release once skipped the slip's bookkeeping, so
    // the report said it did not slip and needed μ = 1.0 while sticking.
    let d = design("rook", &[("toe = 54", "toe = 44"), ("\n[linkage]\n", "\n[linkage]\npaired = true\n")]);
    let an = analyse(&d, &Options::default()).unwrap();
    let table = Table::new(&d, Model::Linkage(&an.linkage), true).unwrap();
    let mut s = Settings::of(&d);
    s.delay_s = 0.34;
    let j = simulate(&d, &table, &s).unwrap();
    let slid = j.contacts.iter().any(|(name, _)| name.contains("slipping"));
    assert!(slid, "{:?}", j.contacts);
    assert!(j.slips, "{:?}", j.contacts);
}

#[test]
fn a_part_that_comes_down_onto_the_ground_ends_the_run_there() {
    // The rook with a 36 mm toe held 0.3 s tips until its body comes down onto the
    // ground, 10.7 ms before the release, in MuJoCo on synth's own MJCF too
    // (tests/clients/test_jump.py). The run ends there, naming the part; an independent
    // construction (the linkage solved at the last sample, the body's box placed in the
    // world about its Cg along the hip-Cg line) puts the box's lowest corner on the
    // ground, and every link above it.
    let d = design("rook", &[("toe = 54", "toe = 36")]);
    let an = analyse(&d, &Options::default()).unwrap();
    let model = Model::Linkage(&an.linkage);
    let table = Table::new(&d, model, true).unwrap();
    let mut s = Settings::of(&d);
    s.delay_s = 0.3;
    let j = simulate(&d, &table, &s).unwrap();
    assert_eq!(j.ending, Ending::Fell);
    let g = j.grounded.clone().unwrap();
    assert_eq!(g.part, "body");
    assert!((g.t_s - -0.0107).abs() < 5e-4, "{}", g.t_s);
    let last = j.samples.last().unwrap();
    assert_eq!(last.t_s, g.t_s);
    let at = |a| world_point(&d, model, last, a).unwrap();
    let (hip, cg) = (at(Anchor::Hip), at(Anchor::Cg));
    let along = (cg - hip).y.atan2((cg - hip).x);
    let (sn, cs) = along.sin_cos();
    let low_m = cg.y - (d.body.length_m / 2.0 * sn.abs() + d.body.height_m / 2.0 * cs.abs());
    assert!(low_m.abs() < 1e-6, "{low_m}");
    // Every link is above the ground there.
    let parts = Parts::for_linkage(&d, an.linkage.link_lengths());
    let bars = world_bars(&d, model, &parts, last).unwrap();
    for (i, (_, a, b)) in bars.iter().enumerate() {
        let p = &parts.parts[i];
        if !p.is_body() && p.rigid != synth::kinematics::Rigid::Toe && !p.pins.contains(&Anchor::Tmt) {
            assert!(a.y.min(b.y) - d.fabrication.link_width_m / 2.0 > 0.0, "{}", p.name);
        }
    }
}
