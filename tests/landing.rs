//! The landing (src/jump/landing.rs, docs/landing.md): its energy bookkeeping, its loads
//! against its own contact forces, and the outputs that carry it. MuJoCo runs it from
//! the MJCF's keyframe in tests/clients/test_landing.py.

use synth::design::Design;
use synth::pipeline::{Analysis, Options, analyse};
use synth::takeoff::G_MPS2;
use synth::templates::template;

fn rook_landing(drop_m: f64) -> Analysis {
    rook_with(&format!("\n[landing]\ndrop_height_m = {drop_m}\n"))
}

fn rook_with(extra: &str) -> Analysis {
    let t = format!("{}{extra}", template("rook").unwrap());
    analyse(&Design::from_toml_str(&t, "rook.toml").unwrap(), &Options::default()).unwrap()
}

#[test]
fn energy_is_kept_between_impacts_and_the_impacts_take_the_rest() {
    // Between impacts the model conserves energy (to the integrator's tolerance) except
    // where a contact slips: sample to sample within one contact mode that does not slip,
    // the kinetic and potential energy (the jump's own, from its mass matrix) keep their
    // sum; the landing's losses are at least what its impacts take.
    for drop_m in [0.1, 0.3, 1.0] {
        let an = rook_landing(drop_m);
        let l = an.jump.landing.as_ref().unwrap();
        let mode_at = |t: f64| l.run.contacts.iter().rposition(|c| c.1 <= t);
        let mut pairs = 0;
        for w in l.run.samples.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            let (ma, mb) = (mode_at(a.t_s), mode_at(b.t_s));
            let impact_between = l.run.phases.iter().any(|p| p.1 > a.t_s && p.1 <= b.t_s);
            if ma != mb || impact_between || ma.is_none_or(|m| l.run.contacts[m].0.contains("slipping")) {
                continue;
            }
            let drift = (b.kinetic_j + b.potential_j) - (a.kinetic_j + a.potential_j);
            assert!(drift.abs() < 1e-6, "{drop_m} m at {} s: {drift} J", a.t_s);
            pairs += 1;
        }
        assert!(pairs > 100, "{drop_m} m: {pairs}");
        assert!(l.energy_lost_j >= l.energy_impacts_j - 1e-6, "{drop_m} m");
        assert!(l.energy_impacts_j > 0.0 && l.energy_spring_j > 0.0, "{drop_m}");
        // The fall: the robot meets the ground at √(2 g h).
        let v = -(2.0 * G_MPS2 * drop_m).sqrt();
        assert!((l.start_qd[2] - v).abs() < 1e-12 && l.start_qd[0] == 0.0);
    }
}

#[test]
fn the_landings_loads_carry_its_own_ground_force() {
    // Newton–Euler along the landing needs the ground force the simulation's contact
    // multipliers give, sample by sample.
    let an = rook_landing(0.3);
    let l = an.jump.landing.as_ref().unwrap();
    let loads = an.loads.as_ref().unwrap();
    assert_eq!(loads.landing.len(), l.run.samples.len());
    let mut n = 0;
    for (s, (_, w)) in l.run.samples.iter().zip(&loads.landing) {
        let Some(w) = w else { continue };
        let f = s.forces;
        assert!((w.ground_n.y - (f.heel_n + f.tip_n)).abs() < 1e-3 * l.weight_n, "{} {w:?} {f:?}", s.t_s);
        assert!((w.ground_n.x - (f.heel_t + f.tip_t)).abs() < 1e-3 * l.weight_n, "{} {w:?} {f:?}", s.t_s);
        n += 1;
    }
    assert!(n > 100, "{n}");
}

#[test]
fn a_drop_that_reaches_the_crouch_stop_is_a_load_case() {
    // From 5 m the rook's hip reaches its crouch stop: the impact there is a load case of
    // the strength check, and the robot tips forward. (From 1 m its hip turns to 155°,
    // 9° short of the stop; from 2 m it reaches the stop and rebounds without tipping.)
    let an = rook_landing(5.0);
    let l = an.jump.landing.as_ref().unwrap();
    assert!(l.crouch_impact.is_some());
    assert_eq!(l.tips, synth::jump::landing::Tips::Forward);
    let loads = an.loads.as_ref().unwrap();
    let crouch = loads.crouch_stop.as_ref().expect("the crouch stop's loads");
    assert!(crouch.impulse_nms.abs() > 0.0 && !crouch.in_flight);
    let s = an.strength.as_ref().unwrap();
    assert!(s.parts.iter().any(|p| p.case == synth::loads::LoadCase::CrouchStop), "{:?}", s.weakest());
}

#[test]
fn the_outputs_carry_the_landing() {
    let an = rook_landing(0.1);
    let files = synth::output_files(&an).unwrap();
    let text = |name: &str| {
        let f = files.iter().find(|f| f.name == name).unwrap_or_else(|| panic!("{name}"));
        String::from_utf8(f.bytes.clone()).unwrap()
    };
    // The MJCF's keyframe: 7 free-joint numbers and the 7 hinges; 6 + 7 rates.
    let xml = text("rook.xml");
    let key = xml.lines().find(|l| l.contains("<key name=\"landing\"")).expect("keyframe");
    let attr = |a: &str| key.split(&format!("{a}=\"")).nth(1).unwrap().split('"').next().unwrap().to_string();
    assert_eq!(attr("qpos").split(' ').count(), 14);
    assert_eq!(attr("qvel").split(' ').count(), 13);
    let csv = text("landing.csv");
    assert!(csv.lines().count() > 100 && csv.starts_with("t_s,phase,hip_deg"));
    let report: serde_json::Value = serde_json::from_str(&text("report.json")).unwrap();
    let l = &report["landing"];
    for k in [
        "drop_height_m",
        "peak_ground_force_n",
        "peak_ground_force_weights",
        "min_hip_deg",
        "hits_crouch_stop",
        "tips",
        "rebound_mps",
        "energy_spring_j",
        "energy_lost_j",
    ] {
        assert!(!l[k].is_null(), "{k}");
    }
    assert_eq!(l["tips"], "no");
    assert!(text("landing.svg").contains("simulated landing from 0.10 m"));
}

#[test]
fn bad_landing_keys_name_their_key() {
    for (extra, key) in [
        ("drop_height_m = -1", "landing.drop_height_m"),
        ("pitch_deg = 90", "landing.pitch_deg"),
        ("forward_speed_mps = \"fast\"", "landing.forward_speed_mps"),
        ("height = 1", "height"),
    ] {
        let t = format!("{}\n[landing]\n{extra}\n", template("rook").unwrap());
        let e = Design::from_toml_str(&t, "rook.toml").unwrap_err().to_string();
        assert!(e.contains(key) && e.contains("rook.toml:"), "{e}");
    }
}

#[test]
fn a_landing_that_folds_onto_a_link_ends_there_without_tipping() {
    // Dropped 1 m with the toe pitched 5° up, the rook folds until a link (not the body)
    // meets the ground, its pitch within the tipping limit: the landing `falls` there,
    // does not tip, and the report names the part. Pitched 15° down it comes down onto
    // its body, pitched past the limit: a fall forward. (Where a part meets the ground is
    // the take-off's event, checked against MuJoCo in tests/clients/test_jump.py.)
    let report_of = |pitch_deg: f64| {
        let an = rook_with(&format!("\n[landing]\ndrop_height_m = 1.0\npitch_deg = {pitch_deg}\n"));
        let files = synth::output_files(&an).unwrap();
        let text = |name: &str| {
            let f = files.iter().find(|f| f.name == name).unwrap_or_else(|| panic!("{name}"));
            String::from_utf8(f.bytes.clone()).unwrap()
        };
        let json: serde_json::Value = serde_json::from_str(&text("report.json")).unwrap();
        (json["landing"].clone(), text("report.md"))
    };
    let (l, md) = report_of(5.0);
    let part = l["grounded"].as_str().expect("a part comes down");
    assert_ne!(part, "body");
    assert_eq!((l["ending"].as_str(), l["tips"].as_str()), (Some("falls"), Some("no")), "{l}");
    assert!(md.contains(&format!("It comes down onto {part}, where the simulation ends")), "{md}");
    let (l, md) = report_of(-15.0);
    assert_eq!(l["grounded"], "body", "{l}");
    assert_eq!((l["ending"].as_str(), l["tips"].as_str()), (Some("falls"), Some("forward")), "{l}");
    assert!(md.contains("It falls forward."), "{md}");
}
