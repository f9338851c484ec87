//! `[linkage] objective` and `synth front`, end to end through the binary.
//!
//! Every objective must be no worse on its own figure than `joints` on both templates
//! and on two designs generated from the rook (the same segment changes as the client
//! tests' gen-a and gen-b). The figures are re-derived here from what synth exports:
//! the Cg path and the body pitch from report.json's joint path (201 hip samples) through
//! the leg's forward kinematics, the toe-flat take-off direction from the same path's
//! last three samples (the direction the Cg moves in at the extended posture, which is
//! V⁻'s for a leg flat on its toe, thesis eq. 3.22). The front must be non-dominated.

use assert_cmd::Command;
use serde_json::Value;
use synth::design::Design;
use synth::kinematics::{Posture, pose};

const ROOK: &str = include_str!("../templates/rook.toml");
const ROOK_INITIAL: &str = include_str!("../templates/rook-initial.toml");

/// The rook with some segment lengths changed (mm), as the client tests generate them.
fn generated(changes: &[(&str, u32)]) -> String {
    let mut section = String::new();
    let mut changed = 0;
    let text = ROOK
        .lines()
        .map(|l| {
            if l.starts_with('[') {
                // A header may carry a comment: `[segments]          # mm`.
                section = l.split_whitespace().next().unwrap_or("").to_string();
            }
            let key = l.split('=').next().unwrap_or("").trim();
            match changes.iter().find(|(k, _)| section == "[segments]" && *k == key) {
                Some((k, v)) => {
                    changed += 1;
                    format!("{k} = {v}")
                }
                None => l.to_string(),
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert_eq!(changed, changes.len(), "not every segment change applied: {changes:?}");
    text
}

fn with_objective(text: &str, objective: &str) -> String {
    text.replace("[linkage]\n", &format!("[linkage]\nobjective = \"{objective}\"\n"))
}

/// Runs synth on a design text: (report.json, the design as loaded).
fn run(text: &str) -> (Value, Design) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("design.toml");
    std::fs::write(&path, text).unwrap();
    let out = dir.path().join("out");
    let o =
        Command::cargo_bin("synth").unwrap().arg(&path).arg("--out").arg(&out).arg("-q").output().unwrap();
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", String::from_utf8_lossy(&o.stderr));
    let r = serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    (r, Design::load(&path).unwrap())
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The figures re-derived from the exported joint path.
struct Derived {
    cg_mm: f64,
    pitch_deg: f64,
    toe_flat_direction_deg: f64,
}

fn derive(r: &Value, d: &Design) -> Derived {
    let p = &r["path"];
    let col = |k: &str| -> Vec<f64> { p[k].as_array().unwrap().iter().map(|v| f(v).to_radians()).collect() };
    let (hip, knee, ankle, tmt) = (col("hip_deg"), col("knee_deg"), col("ankle_deg"), col("tmt_deg"));
    let (mut cg, mut pitch) = (0.0_f64, 0.0_f64);
    let mut cgs = Vec::new();
    for k in 0..hip.len() {
        let lk = pose(
            &d.segments,
            &Posture { hip_rad: hip[k], knee_rad: knee[k], ankle_rad: ankle[k], tmt_rad: tmt[k] },
        );
        let g = pose(&d.segments, &d.gear.posture_at(hip[k]));
        cg = cg.max((lk.cg - g.cg).norm());
        pitch = pitch.max((lk.dir.body_rad - g.dir.body_rad).abs());
        cgs.push(lk.cg);
    }
    // Second-order one-sided difference at the extended end, along the motion.
    let n = cgs.len() - 1;
    let v = 3.0 * cgs[n].coords - 4.0 * cgs[n - 1].coords + cgs[n - 2].coords;
    Derived {
        cg_mm: cg * 1e3,
        pitch_deg: pitch.to_degrees(),
        toe_flat_direction_deg: v.y.atan2(v.x).to_degrees(),
    }
}

fn wrap_deg(x: f64) -> f64 {
    (x + 180.0).rem_euclid(360.0) - 180.0
}

/// The objective's figure, from the report's figures (see the module doc of synth::objective).
fn figure(r: &Value, objective: &str) -> f64 {
    let t = &r["takeoff"];
    let j = &r["jump"];
    match objective {
        "body" => f(&r["cg_deviation_mm"]) + f(&r["pitch_deviation_deg"]),
        "takeoff" => {
            let (l, g) = (&t["linkage"], &t["gear"]);
            wrap_deg(f(&l["angle_deg"]) - f(&g["angle_deg"])).abs()
                + 2.0 * (f(&l["v_minus_mps"]) / f(&g["v_minus_mps"]) - 1.0).abs() * 100.0
        }
        "jump" => {
            let (l, g) = (&j["linkage_massed"], &j["gear_massed"]);
            wrap_deg(f(&l["angle_deg"]) - f(&g["angle_deg"])).abs() / 2.0
                + (f(&l["v_mps"]) / f(&g["v_mps"]) - 1.0).abs() * 100.0
        }
        _ => unreachable!(),
    }
}

fn check_design(name: &str, text: &str) {
    let (joints, d) = run(text);
    assert_eq!(joints["objective"]["name"], "joints");
    let max_error = d.linkage.max_error_rad.to_degrees() + 1e-9;
    for objective in ["body", "takeoff", "jump"] {
        let (r, _) = run(&with_objective(text, objective));
        let ob = &r["objective"];
        assert_eq!(ob["name"], objective);
        let (before, after) = (figure(&joints, objective), figure(&r, objective));
        eprintln!("{name} {objective}: {before:.4} → {after:.4}, adopted {}", ob["adopted"]);
        // No worse on its own figure than the joints leg (a hair for the report's rounding-free JSON).
        assert!(after <= before + 1e-9, "{name} {objective}: {after} > joints' {before}");
        // Adopted means strictly better, and the report's own figures agree.
        if ob["adopted"] == true {
            assert!(after < before, "{name} {objective}");
            assert!(
                (f(&ob["figure_searched_leg"]) - after).abs() < 1e-6 * after.max(1.0),
                "{name} {objective}"
            );
        } else {
            assert_eq!(r["fourbars"], joints["fourbars"], "{name} {objective}: not adopted, yet another leg");
        }
        assert!((f(&ob["figure_joints_leg"]) - before).abs() < 1e-6 * before.max(1.0), "{name} {objective}");
        // The joint bound holds where the joints leg meets it, and a leg that passed
        // still passes.
        for (jt, j0) in r["joints"].as_array().unwrap().iter().zip(joints["joints"].as_array().unwrap()) {
            assert!(
                f(&jt["worst_error_deg"]) <= max_error.max(f(&j0["worst_error_deg"]) + 1e-5),
                "{name} {objective}: {jt}"
            );
        }
        if joints["passed"] == true {
            assert_eq!(r["passed"], true, "{name} {objective}: {}", r["failures"]);
        }
        // The report's figures re-derived from the exported path: the Cg and pitch
        // maxima over 201 samples are at most the verification's over 2000, and close
        // to them; the toe-flat direction is the path's.
        let x = derive(&r, &d);
        let (cg, pitch) = (f(&r["cg_deviation_mm"]), f(&r["pitch_deviation_deg"]));
        assert!(x.cg_mm <= cg + 1e-9 && x.cg_mm > cg - 0.05, "{name} {objective}: Cg {} vs {cg}", x.cg_mm);
        assert!(x.pitch_deg <= pitch + 1e-9 && x.pitch_deg > pitch - 0.02, "{name} {objective}");
        let a = f(&r["takeoff"]["linkage"]["angle_deg"]);
        assert!(
            wrap_deg(x.toe_flat_direction_deg - a).abs() < 0.05,
            "{name} {objective}: direction {} vs {a}",
            x.toe_flat_direction_deg
        );
    }
}

#[test]
fn objectives_are_no_worse_on_the_rook() {
    check_design("rook", ROOK);
}

#[test]
fn objectives_are_no_worse_on_the_rook_initial() {
    check_design("rook-initial", ROOK_INITIAL);
}

#[test]
fn objectives_are_no_worse_on_generated_designs() {
    check_design("gen-a", &generated(&[("foot", 62), ("shin", 96)]));
    check_design("gen-b", &generated(&[("toe", 48), ("foot", 72), ("shin", 98)]));
}

#[test]
fn rook_objectives_meet_what_the_bounds_allow() {
    // rook, max_link 1.5, μ ≥ 40°, interference on. Targets that hold under these bounds
    // (the others are bound by them; see the README): the takeoff objective puts the
    // toe-flat direction within 1° of the gear model's, the jump objective the simulated
    // angle within 2° and the speed within 1 %.
    let (t, _) = run(&with_objective(ROOK, "takeoff"));
    let dir = wrap_deg(f(&t["takeoff"]["linkage"]["angle_deg"]) - f(&t["takeoff"]["gear"]["angle_deg"]));
    assert!(dir.abs() < 1.0, "toe-flat direction error {dir}");
    let (j, _) = run(&with_objective(ROOK, "jump"));
    let (l, g) = (&j["jump"]["linkage_massed"], &j["jump"]["gear_massed"]);
    let angle = wrap_deg(f(&l["angle_deg"]) - f(&g["angle_deg"]));
    let speed = (f(&l["v_mps"]) / f(&g["v_mps"]) - 1.0) * 100.0;
    assert!(angle.abs() < 2.0 && speed.abs() < 1.0, "simulated {angle}°, {speed} %");
}

#[test]
fn front_is_non_dominated_and_marks_every_objective() {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::cargo_bin("synth")
        .unwrap()
        .args(["front", "templates/rook.toml", "--steps", "3", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.path().join("front.csv")).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let rows: Vec<Vec<String>> = lines.map(|l| l.split(',').map(str::to_string).collect()).collect();
    let num = |r: &Vec<String>, n: &str| r[col(n)].parse::<f64>().unwrap_or(f64::INFINITY);
    for src in ["joints", "body", "takeoff", "jump"] {
        assert_eq!(rows.iter().filter(|r| r[col("source")] == src).count(), 1, "{src}");
    }
    assert_eq!(rows.iter().filter(|r| r[col("source")] == "front-toe-flat").count(), 3);
    assert_eq!(rows.iter().filter(|r| r[col("source")] == "front-simulated").count(), 3);
    let checks = |r: &Vec<String>| -> Vec<String> {
        r[col("failed_checks")].split("; ").filter(|c| !c.is_empty()).map(str::to_string).collect()
    };
    let base = checks(&rows[0]);
    for (y, flag) in [
        ("toe_flat_direction_error_deg", "on_toe_flat_front"),
        ("simulated_angle_error_deg", "on_simulated_front"),
    ] {
        let pts: Vec<(f64, f64, bool)> = rows
            .iter()
            .filter(|r| checks(r).iter().all(|c| base.contains(c)))
            .map(|r| (num(r, "worst_joint_error_deg"), num(r, y).abs(), r[col(flag)] == "true"))
            .collect();
        // Non-dominated (to the 0.001° the front ties at), and every point left off is dominated.
        let dominated = |i: usize| {
            let (x, v, _) = pts[i];
            pts.iter().enumerate().any(|(j, &(u, w, _))| {
                j != i && u <= x + 1e-3 && w <= v + 1e-3 && (u < x - 1e-3 || w < v - 1e-3)
            })
        };
        assert!(pts.iter().any(|p| p.2), "{y}: empty front");
        for (i, p) in pts.iter().enumerate() {
            if p.2 {
                assert!(!dominated(i), "{y}: {p:?} is on the front but dominated");
            } else if p.1.is_finite() {
                assert!(dominated(i), "{y}: {p:?} is left off the front but nothing dominates it");
            }
        }
    }
    // The ε sweep never gets worse as the bound loosens (each step starts from the last).
    let sim: Vec<f64> = rows
        .iter()
        .filter(|r| r[col("source")] == "front-simulated")
        .map(|r| num(r, "simulated_angle_error_deg").abs())
        .collect();
    assert!(sim.windows(2).all(|w| w[1] <= w[0] + 1e-9), "{sim:?}");
    let svg = std::fs::read_to_string(dir.path().join("front.svg")).unwrap();
    // Each panel's legend names every objective and the bound once, and each is drawn there.
    for label in ["objective joints", "objective body", "objective takeoff", "objective jump", "max_error"] {
        assert_eq!(
            svg.matches(&format!("class=\"legend-entry\" data-key=\"{label}\"")).count(),
            2,
            "{label}"
        );
        assert!(svg.matches(&format!("data-key=\"{label}\"")).count() >= 4, "{label} is not drawn");
    }
}

#[test]
fn an_unknown_objective_names_line_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    let text = with_objective(ROOK, "fastest");
    std::fs::write(&path, &text).unwrap();
    let out = dir.path().join("out");
    let o = Command::cargo_bin("synth").unwrap().arg(&path).arg("--out").arg(&out).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    let line = text.lines().position(|l| l.starts_with("objective")).unwrap() + 1;
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(&format!("bad.toml:{line}:")) && err.contains("linkage.objective"), "{err}");
    assert!(err.contains("\"takeoff\"") && !out.exists(), "{err}");
}
