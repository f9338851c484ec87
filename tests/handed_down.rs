//! Computed once, handed down: every output says what the one analysis says.
//!
//! Each test here failed before the value it checks was resolved in one place.

mod common;

use synth::pipeline::{Options, analyse};

/// The stiffness the MJCF gives its hip joint, N·m/rad.
fn mjcf_hip_stiffness(xml: &str) -> f64 {
    let hip = xml.lines().find(|l| l.contains("<joint name=\"hip\"")).expect("a hip joint");
    hip.split("stiffness=\"").nth(1).and_then(|s| s.split('"').next()).expect("a stiffness").parse().unwrap()
}

#[test]
fn a_spring_sized_for_a_target_speed_is_the_one_every_output_uses() {
    // The rook with its spring replaced by a target take-off speed: the spring is sized
    // once (the gear model's massless estimate, thesis eq. 3.20 inverted), and the
    // simulation, the MJCF and the report all use that one.
    let d = common::design("rook", &[("spring = 2.2", "target_takeoff_speed = 1.5")]);
    assert!(d.actuator.spring_nm_per_rad.is_none());
    let an = analyse(&d, &Options::default()).unwrap();
    let k = an.takeoff.spring_nm_per_rad.expect("a spring is sized");
    // The gear model's estimate sizes its own spring for the target (takeoff::estimate,
    // apart from the design's validation): the same bits, and with it V⁺ = 1.5 m/s.
    let gear = an.takeoff.gear.as_ref().unwrap();
    assert!((gear.v_plus_mps - 1.5).abs() < 1e-9, "{}", gear.v_plus_mps);
    assert_eq!(gear.spring_nm_per_rad, k);
    let files = synth::output_files(&an).unwrap();
    let xml = files.iter().find(|f| f.name == "rook.xml").unwrap();
    let stiffness = mjcf_hip_stiffness(std::str::from_utf8(&xml.bytes).unwrap());
    assert_eq!(stiffness, k, "the MJCF's hip spring is not the simulated one");
    // A design that gives its spring: that spring, unchanged.
    let rook = common::design("rook", &[]);
    assert_eq!(rook.hip_spring_nm_per_rad, Some(2.2));
}

#[test]
fn a_jump_that_cannot_be_simulated_says_why() {
    // No spring and no target speed: nothing drives the hip, so no take-off can be
    // simulated; the report says so for each of the four runs, with the reason.
    let d = common::design("rook", &[("spring = 2.2", "")]);
    let an = analyse(&d, &Options::default()).unwrap();
    for (name, run) in an.jump.named() {
        assert_eq!(run.as_ref().err(), Some(&synth::jump::JumpError::NoSpring), "{name}");
    }
    let files = synth::output_files(&an).unwrap();
    let text =
        |n: &str| String::from_utf8(files.iter().find(|f| f.name == n).unwrap().bytes.clone()).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text("report.json")).unwrap();
    let missing = json["jump"]["not_simulated"].as_array().expect("jump.not_simulated");
    assert_eq!(missing.len(), 4);
    for m in missing {
        assert!(m["reason"].as_str().unwrap().contains("no spring"), "{m}");
    }
    assert!(text("report.md").contains("No simulation: no spring"));
    assert!(text("jump.svg").contains("no simulated take-off: no spring"));
}

#[test]
fn a_design_that_jumps_has_no_missing_runs() {
    let an = analyse(&common::design("rook", &[]), &Options::default()).unwrap();
    let files = synth::output_files(&an).unwrap();
    let json: serde_json::Value = serde_json::from_slice(&files[0].bytes).unwrap();
    assert!(json["jump"].get("not_simulated").is_none(), "{}", json["jump"]);
}

#[test]
fn the_exporters_read_the_stroke_the_analysis_sampled() {
    // One sampled stroke: the poses, the closest pairs and the μ of the path are those
    // of solving the linkage at the path's hip angles (an independent solve here).
    let an = analyse(&common::design("rook", &[]), &Options::default()).unwrap();
    let p = &an.path;
    assert_eq!(p.hip_rad.len(), synth::pipeline::PATH_INTERVALS + 1);
    assert_eq!(p.poses.len(), p.hip_rad.len());
    assert_eq!(p.closest.len(), p.hip_rad.len());
    for (k, &h) in p.hip_rad.iter().enumerate().step_by(25) {
        let st = an.linkage.solve(h).unwrap();
        assert_eq!(p.poses[k], an.linkage.pose_world(&st));
        for i in 0..3 {
            assert_eq!(p.mu_rad[i][k], st.fourbars[i].mu_rad);
        }
        assert!(p.closest[k].is_some());
    }
    // The least of the closest pairs over the path is no nearer than the whole-stroke
    // check's least clearance (the check looks between the samples too).
    let least = p.closest.iter().flatten().map(|(_, d)| *d).fold(f64::INFINITY, f64::min);
    let checked = an.interference.clearances.iter().map(|c| c.min_m).fold(f64::INFINITY, f64::min);
    assert!(least >= checked - 1e-9, "{least} < {checked}");
}

#[test]
fn the_default_layers_are_the_topology_s() {
    // A design without `layer` keys gets the documented layers (docs/conventions.md:
    // the knee and tmt four-bars on one side, +1, the ankle's on the other, −1), and they
    // are the four-bar table's.
    let d = common::design("rook", &[]);
    assert_eq!(d.linkage.layers, [1, -1, 1]);
    assert_eq!(d.linkage.layers, synth::kinematics::FOURBARS.map(|f| f.default_layer));
    let t = common::text("rook", &[("[fabrication]", "[linkage.ankle]\nlayer = -2\n\n[fabrication]")]);
    let d = synth::design::Design::from_toml_str(&t, "x").unwrap();
    assert_eq!(d.linkage.layers, [1, -2, 1]);
}

#[test]
fn tests_write_only_into_cargo_s_scratch_folder() {
    // A test that keeps a file for a person writes it under CARGO_TARGET_TMPDIR, which
    // follows CARGO_TARGET_DIR; the source tree's target/ may not be the target folder.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    for e in std::fs::read_dir(&dir).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|x| x == "rs") {
            let text = std::fs::read_to_string(&path).unwrap();
            let needle = ["join(\"", "target/"].concat();
            assert!(!text.contains(&needle), "{} writes into the source tree's target/", path.display());
        }
    }
}
