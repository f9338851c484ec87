//! `synth sweep`: each point is exactly a single run; parallel equals serial; failing
//! points keep their rows.

use assert_cmd::Command;
use std::path::Path;

const ROOK: &str = include_str!("../templates/rook.toml");

fn synth() -> Command {
    Command::cargo_bin("synth").unwrap()
}

fn read_csv(path: &Path) -> Vec<Vec<String>> {
    // Read with the csv crate, as a user's tools would; the header is row 0.
    let mut r = csv::ReaderBuilder::new().has_headers(false).from_path(path).unwrap();
    r.records().map(|rec| rec.unwrap().iter().map(str::to_string).collect()).collect()
}

#[test]
fn each_point_is_what_a_single_run_gives() {
    let dir = tempfile::tempdir().unwrap();
    let design = dir.path().join("rook.toml");
    std::fs::write(&design, ROOK).unwrap();
    let out = dir.path().join("sweep");
    synth()
        .arg("sweep")
        .arg(&design)
        .args(["--vary", "segments.foot=64:72:3", "--out"])
        .arg(&out)
        .assert()
        .success();
    let rows = read_csv(&out.join("sweep.csv"));
    assert_eq!(rows.len(), 4);
    for (row, foot) in rows[1..].iter().zip(["64", "68", "72"]) {
        assert_eq!(row[0], foot);
        // The same design, written by hand, run once.
        let single = dir.path().join(format!("foot{foot}.toml"));
        std::fs::write(&single, ROOK.replace("foot = 69", &format!("foot = {foot}"))).unwrap();
        let o = synth()
            .arg(&single)
            .arg("--json")
            .arg("--out")
            .arg(dir.path().join(format!("o{foot}")))
            .output()
            .unwrap();
        let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        for (i, j) in r["joints"].as_array().unwrap().iter().enumerate() {
            let csv: f64 = row[1 + i].parse().unwrap();
            assert_eq!(csv, j["worst_error_deg"].as_f64().unwrap(), "foot {foot} joint {i}");
        }
        for (i, f) in r["fourbars"].as_array().unwrap().iter().enumerate() {
            let csv: f64 = row[4 + i].parse().unwrap();
            assert_eq!(csv, f["mu_min_deg"].as_f64().unwrap(), "foot {foot} four-bar {i}");
        }
        assert_eq!(row[8].parse::<f64>().unwrap(), r["takeoff"]["linkage"]["v_plus_mps"].as_f64().unwrap());
        assert_eq!(row[10], r["jump"]["linkage_massed"]["v_mps"].as_f64().unwrap().to_string());
        // The landing's columns: the single run's report.json `landing`.
        assert_eq!(row[13], r["landing"]["peak_ground_force_n"].as_f64().unwrap().to_string());
        assert_eq!(row[14], r["landing"]["min_hip_deg"].as_f64().unwrap().to_string());
        assert_eq!(row[15], r["passed"].to_string());
    }
}

#[test]
fn parallel_and_serial_sweeps_write_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let args = [
        "sweep",
        "templates/rook.toml",
        "--vary",
        "postures.crouch.tmt=156:164:2",
        "--vary",
        "segments.toe=50:58:2",
    ];
    synth().args(args).arg("--out").arg(&a).assert().success();
    synth().args(args).args(["--jobs", "1", "--out"]).arg(&b).assert().success();
    let (ca, cb) = (std::fs::read(a.join("sweep.csv")).unwrap(), std::fs::read(b.join("sweep.csv")).unwrap());
    assert_eq!(read_csv(&a.join("sweep.csv")).len(), 5);
    assert!(ca == cb, "parallel and serial CSV differ");
    assert_eq!(std::fs::read(a.join("sweep.svg")).unwrap(), std::fs::read(b.join("sweep.svg")).unwrap());
}

#[test]
fn an_impossible_region_keeps_its_rows_and_fails_only_when_asked() {
    // A thigh of 0 mm is unusable (a row with the reason, no figures); 4.5 mm cannot
    // carry links of at least 3 × pin = 9 mm within max_link × d = 6.75 mm. At 9 mm the
    // knee's search within max_link × d = 13.5 mm finds no four-bar that meets every
    // limit, and the leg's rung at 0.9 of max_link finds one (12.15 mm horns, μ
    // 40–140°): the row passes (it failed 13 checks before the rung). The sweep goes on
    // through all of them and exits 0 unless --fail-on-any.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let args = ["sweep", "templates/rook.toml", "--vary", "segments.thigh=0:9:3"];
    synth().args(args).arg("--out").arg(&out).assert().success();
    let rows = read_csv(&out.join("sweep.csv"));
    assert_eq!(rows.len(), 4);
    assert_eq!(rows[1][15], "false");
    assert!(rows[1].last().unwrap().contains("segments.thigh = 0"), "{:?}", rows[1]);
    assert_eq!(rows[2][15], "false");
    assert!(!rows[2].last().unwrap().is_empty());
    assert_eq!(rows[3][15], "true", "{:?}", rows[3]);
    // And by its own figures, against the template's bounds (max_error 4°,
    // min_transmission 40°): every joint within 4°, every four-bar's μ at 40° or more, no
    // interference.
    let fig = |name: &str| {
        let i = rows[0].iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
        rows[3][i].parse::<f64>().unwrap()
    };
    for fb in ["knee", "ankle", "tmt"] {
        assert!(fig(&format!("{fb}_worst_error_deg")) <= 4.0, "{fb}: {:?}", rows[3]);
        assert!(fig(&format!("{fb}_mu_min_deg")) >= 40.0 - 1e-6, "{fb}: {:?}", rows[3]);
    }
    assert_eq!(fig("interferences"), 0.0);
    // 53 mm, the design itself, passes.
    let ok = dir.path().join("ok");
    synth()
        .args(["sweep", "templates/rook.toml", "--vary", "segments.thigh=53:53:1", "--out"])
        .arg(&ok)
        .assert()
        .success();
    assert_eq!(read_csv(&ok.join("sweep.csv"))[1][15], "true");
    synth().args(args).arg("--out").arg(&out).arg("--fail-on-any").assert().code(1);
}

#[test]
fn bad_vary_is_a_usage_error() {
    synth().args(["sweep", "templates/rook.toml", "--vary", "segments.fot=1:2:3"]).assert().code(2);
    synth().args(["sweep", "templates/rook.toml", "--vary", "segments.foot=1:2"]).assert().code(2);
    synth().args(["sweep", "templates/rook.toml", "--vary", "segments.foot=1:2:0"]).assert().code(2);
}

#[test]
fn a_sweep_over_the_hold_draws_figure_5_21() {
    // The rook with a 40 mm toe tips in its crouch: the longer the hold, the lower the
    // simulated take-off (thesis Fig. 5.21). jump.delay_s is a sweep key.
    let dir = tempfile::tempdir().unwrap();
    let design = dir.path().join("short.toml");
    std::fs::write(&design, ROOK.replacen("toe = 54", "toe = 40", 1)).unwrap();
    let out = dir.path().join("s");
    synth()
        .arg("sweep")
        .arg(&design)
        .args(["--vary", "jump.delay_s=0:0.25:4", "--out"])
        .arg(&out)
        .assert()
        .success();
    let rows = read_csv(&out.join("sweep.csv"));
    let col = rows[0].iter().position(|c| c == "jump_angle_deg").unwrap();
    let angles: Vec<f64> = rows[1..].iter().map(|r| r[col].parse().unwrap()).collect();
    assert_eq!(angles.len(), 4);
    assert!(angles.windows(2).all(|w| w[1] < w[0]), "{angles:?}");
}

/// Runs `synth sweep` with `args` on the rook, into `out`.
fn sweep_into(dir: &Path, out: &Path, args: &[&str]) {
    sweep_text_into(dir, out, ROOK, args);
}

/// Runs `synth sweep` with `args` on a design's text (written as `dir/rook.toml`), into `out`.
fn sweep_text_into(dir: &Path, out: &Path, text: &str, args: &[&str]) {
    let design = dir.join("rook.toml");
    std::fs::write(&design, text).unwrap();
    synth().arg("sweep").arg(&design).args(args).arg("--out").arg(out).assert().success();
}

#[test]
fn shards_merged_give_the_same_bytes_as_the_study_run_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (label, study) in [
        ("grid", vec!["--vary", "segments.foot=64:72:3", "--vary", "segments.shin=98:104:2"]),
        (
            "sample",
            vec![
                "--sample",
                "5",
                "--seed",
                "11",
                "--vary",
                "segments.foot=62:76",
                "--vary",
                "segments.shin=96:108",
            ],
        ),
    ] {
        let all = d.join(format!("{label}-all"));
        sweep_into(d, &all, &study);
        // Four shards of six (or five) points: one shard has a single point.
        let mut dirs = Vec::new();
        for k in [3, 1, 4, 2] {
            let s = d.join(format!("{label}-s{k}"));
            let mut args = study.clone();
            let shard = format!("{k}/4");
            args.extend(["--shard", shard.as_str()]);
            sweep_into(d, &s, &args);
            assert!(s.join("sweep_shard.json").exists() && !s.join("sweep.svg").exists());
            dirs.push(s);
        }
        let merged = d.join(format!("{label}-merged"));
        synth().args(["sweep", "merge"]).args(&dirs).arg("--out").arg(&merged).assert().success();
        for f in ["sweep.csv", "sweep.svg"] {
            let (a, b) = (std::fs::read(all.join(f)).unwrap(), std::fs::read(merged.join(f)).unwrap());
            assert!(a == b, "{label}: merged {f} differs from the single run");
        }
        // A missing shard is named; a shard of another study is refused.
        let o =
            synth().args(["sweep", "merge"]).args(&dirs[..3]).arg("--out").arg(d.join("x")).output().unwrap();
        assert_eq!(o.status.code(), Some(2));
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("shard 2/4 is missing"),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let o = synth()
        .args(["sweep", "merge"])
        .arg(d.join("grid-s1"))
        .arg(d.join("sample-s2"))
        .arg("--out")
        .arg(d.join("y"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("another study"));
}

#[test]
fn a_latin_hypercube_puts_one_point_in_every_stratum_of_every_key() {
    let dir = tempfile::tempdir().unwrap();
    let n = 7;
    let out = dir.path().join("lhs");
    let args = [
        "--sample",
        "7",
        "--seed",
        "3",
        "--vary",
        "segments.foot=62:76",
        "--vary",
        "postures.crouch.tmt=150:165",
    ];
    sweep_into(dir.path(), &out, &args);
    let rows = read_csv(&out.join("sweep.csv"));
    assert_eq!(rows.len(), n + 1);
    for (col, (lo, hi)) in [(0, (62.0, 76.0)), (1, (150.0, 165.0))] {
        let mut strata: Vec<usize> = rows[1..]
            .iter()
            .map(|r| {
                let x: f64 = r[col].parse().unwrap();
                assert!((lo..hi).contains(&x));
                ((x - lo) / (hi - lo) * n as f64) as usize
            })
            .collect();
        strata.sort();
        assert_eq!(strata, (0..n).collect::<Vec<_>>(), "column {col}");
    }
    // The same seed, the same designs; another seed, others.
    let again = dir.path().join("again");
    sweep_into(dir.path(), &again, &args);
    assert_eq!(
        std::fs::read(out.join("sweep.csv")).unwrap(),
        std::fs::read(again.join("sweep.csv")).unwrap()
    );
    let other = dir.path().join("other");
    let mut args2 = args;
    args2[3] = "4";
    sweep_into(dir.path(), &other, &args2);
    assert_ne!(read_csv(&out.join("sweep.csv"))[1][0], read_csv(&other.join("sweep.csv"))[1][0]);
    // A grid key with --sample, and a range without STEPS in a grid, are refused.
    for bad in [
        vec!["--sample", "4", "--vary", "segments.foot=62:76:3"],
        vec!["--vary", "segments.foot=62:76"],
        vec!["--vary", "segments.foot=62:76:3", "--shard", "5/4"],
    ] {
        let design = dir.path().join("rook.toml");
        let o = synth()
            .arg("sweep")
            .arg(&design)
            .args(&bad)
            .arg("--out")
            .arg(dir.path().join("z"))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
    }
}

#[test]
fn warm_sweeps_it_cannot_run_are_usage_errors_that_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    for (args, says) in [
        (vec!["--vary", "segments.foot=62:76:4", "--shard", "1/2"], "--warm needs the whole study"),
        (vec!["--vary", "segments.foot=62:76", "--sample", "3"], "--warm needs a grid"),
    ] {
        let out = dir.path().join("out");
        let o = synth()
            .args(["sweep", "templates/rook.toml", "--warm"])
            .args(&args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(says), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(!out.join("sweep.csv").exists());
    }
}

#[test]
fn a_warm_sweep_prints_what_its_neighbours_gave() {
    // The rook at min_transmission 45° over max_link 1.2 to 3 (7 points): warm, the worst
    // joint error never rises (tests/warm.rs). Measured: 2 of the 7 points take a
    // neighbour's leg (the candidate sets' leg alone is already the best at the others;
    // with `paired = false`, 6 of 7).
    let dir = tempfile::tempdir().unwrap();
    let design = dir.path().join("rook45.toml");
    std::fs::write(&design, ROOK.replace("min_transmission = 40", "min_transmission = 45")).unwrap();
    let out = dir.path().join("warm");
    let o = synth()
        .arg("sweep")
        .arg(&design)
        .args(["--vary", "linkage.max_link=1.2:3:7", "--warm", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("warm starts: 2 of 7 points took a leg from a neighbour's"), "{stdout}");
    let rows = read_csv(&out.join("sweep.csv"));
    let worst: Vec<f64> = rows[1..]
        .iter()
        .map(|r| r[1..4].iter().map(|x| x.parse::<f64>().unwrap()).fold(0.0, f64::max))
        .collect();
    assert!(worst.windows(2).all(|w| w[1] <= w[0]), "{worst:?}");
}

#[test]
fn shards_of_two_efforts_do_not_merge() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (a, b) = (d.join("s1"), d.join("s2"));
    sweep_into(d, &a, &["--vary", "segments.foot=64:72:2", "--shard", "1/2", "--effort", "quick"]);
    sweep_into(d, &b, &["--vary", "segments.foot=64:72:2", "--shard", "2/2"]);
    let rec: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("sweep_shard.json")).unwrap()).unwrap();
    assert_eq!(rec["effort"], "quick");
    let o = synth().args(["sweep", "merge"]).arg(&a).arg(&b).arg("--out").arg(d.join("m")).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("effort quick") && err.contains("effort full"), "{err}");
    assert!(!d.join("m").join("sweep.csv").exists());
}

#[test]
fn a_study_reuses_its_unconstrained_searches_to_the_bit() {
    // A foot sweep leaves the knee and ankle tasks as they were: their unconstrained
    // searches come from the memo at the second point, and the leg is the one made
    // without it.
    use synth::design::Design;
    use synth::pipeline::{FreeSearches, Options, search};
    let memo = FreeSearches::default();
    let opts = Options::default();
    for foot in ["69", "66"] {
        let d = Design::from_toml_str(&ROOK.replace("foot = 69", &format!("foot = {foot}")), "rook.toml")
            .unwrap();
        let (with, _) = search(&d, &opts, Some(&memo)).unwrap();
        let (without, _) = search(&d, &opts, None).unwrap();
        assert_eq!(with.fourbars(), without.fourbars(), "foot {foot}");
        assert_eq!(with.rank, without.rank, "foot {foot}");
    }
    // The knee's and the ankle's once, the tmt's for each foot.
    assert_eq!(memo.len(), 4);
}

#[test]
fn a_point_below_the_safety_factor_fails_as_a_single_run_does() {
    // In PMMA the rook's horns bend (docs/loads.md): a single run fails the strength
    // check, and so does every point of a sweep of it, with the same reason.
    let dir = tempfile::tempdir().unwrap();
    let text = ROOK.replace("material = \"carbon-fibre plate\"", "material = \"PMMA\"");
    assert!(text.contains("\"PMMA\""));
    let out = dir.path().join("s");
    sweep_text_into(dir.path(), &out, &text, &["--vary", "segments.foot=69:69:1"]);
    let rows = read_csv(&out.join("sweep.csv"));
    let column =
        |name: &str| rows[0].iter().position(|h| h == name).unwrap_or_else(|| panic!("no {name} column"));
    let (passed, reason) = (&rows[1][column("passed")], &rows[1][column("reason")]);
    let design = dir.path().join("rook.toml");
    let o = synth().arg(&design).arg("--json").arg("--out").arg(dir.path().join("one")).output().unwrap();
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["passed"], false);
    assert_eq!(passed, "false");
    assert_eq!(reason, r["failures"][0].as_str().unwrap());
    assert!(reason.starts_with("knee_in_horn (PMMA) yields in bending"), "{reason}");
}
