//! Hostile inputs and faults, second round: each test is one finding of that campaign,
//! made from a shipped template here (the reproducers themselves live beside the
//! project), and states what synth must do instead.

mod common;

use common::run_in;

use std::path::{Path, PathBuf};

/// Runs `sh -c script` with synth as `$B`; (exit code, stdout + stderr).
fn sh(cwd: &Path, script: &str) -> (i32, String) {
    let o = std::process::Command::new("sh")
        .current_dir(cwd)
        .env("B", assert_cmd::cargo::cargo_bin("synth"))
        .args(["-c", script])
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr)),
    )
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Two quick shards of a 4-point foot study of `design`, in `dir`/s1 and `dir`/s2.
fn shards(dir: &Path, design: &Path) {
    for k in 1..=2 {
        let (code, _, err) = run_in(
            dir,
            &[
                "sweep",
                design.to_str().unwrap(),
                "--vary",
                "segments.foot=62:76:4",
                "--effort",
                "quick",
                "--shard",
                &format!("{k}/2"),
                "--out",
                &format!("s{k}"),
            ],
        );
        assert_eq!(code, 0, "{err}");
    }
}

fn merge(dir: &Path, out: &str) -> (i32, String) {
    let (code, _, err) = run_in(dir, &["sweep", "merge", "s1", "s2", "--out", out]);
    assert!(!err.contains("panicked"), "{err}");
    (code, err)
}

#[test]
fn merge_checks_a_shard_record_as_strictly_as_a_design() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let design = write(d, "rook.toml", &common::text("rook", &[]));
    shards(d, &design);
    let rec = d.join("s1/sweep_shard.json");
    let good = std::fs::read_to_string(&rec).unwrap();
    // Findings 1 and 2: an edited slice, and a study claiming 1e11 points (which once
    // allocated its points before it was checked: run here in 1 GB of address space).
    let edits: [(&str, &str); 5] = [
        ("\"k\": 1", "\"k\": 0"),
        ("\"k\": 1", "\"k\": 3"),
        ("\"n\": 2", "\"n\": 0"),
        ("\"plan\": \"grid\"", "\"plan\": {\"sample\": {\"n\": 100000000000, \"seed\": 1}}"),
        ("\"total\": 4", "\"total\": 100000000000"),
    ];
    for (from, to) in edits {
        std::fs::write(&rec, good.replacen(from, to, 1)).unwrap();
        let (code, out) = sh(d, "ulimit -v 1000000; $B sweep merge s1 s2 --out m");
        assert_eq!(code, 2, "{from} → {to}: {out}");
        assert!(out.contains("not a valid shard record") || out.contains("another study"), "{out}");
        assert!(!d.join("m").exists(), "{from} → {to}: merge wrote");
    }
    // Finding 3: the design's name names the output folder, so it is checked as a name.
    for bad in ["../../../escaped", "/tmp/escaped", ""] {
        std::fs::write(&rec, good.replacen("\"design\": \"rook\"", &format!("\"design\": {bad:?}"), 1))
            .unwrap();
        let (code, _, err) = run_in(d, &["sweep", "merge", "s1", "s2"]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(err.contains("cannot name an output folder"), "{err}");
    }
    assert!(!d.join("out").exists() && !Path::new("/tmp/escaped").exists());
    std::fs::write(&rec, &good).unwrap();
    assert_eq!(merge(d, "m").0, 0);
}

#[test]
fn shards_of_two_designs_of_one_name_do_not_merge() {
    // Finding 4: the rook and a rook with a shorter shin, both named "rook".
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let a = write(d, "a.toml", &common::text("rook", &[]));
    let b = write(d, "b.toml", &common::text("rook", &[("shin = 102", "shin = 80")]));
    shards(d, &a);
    std::fs::rename(d.join("s2"), d.join("keep")).unwrap();
    shards(d, &b);
    std::fs::remove_dir_all(d.join("s2")).unwrap();
    std::fs::rename(d.join("keep"), d.join("s2")).unwrap();
    // s1 is b's first shard now, s2 a's second.
    let (code, err) = merge(d, "m");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("another design"), "{err}");
}

#[test]
fn merge_never_writes_into_a_shard() {
    // Finding 5.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let design = write(d, "rook.toml", &common::text("rook", &[]));
    shards(d, &design);
    let before = std::fs::read(d.join("s1/sweep.csv")).unwrap();
    let (code, err) = merge(d, "s1");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("is a shard folder"), "{err}");
    assert_eq!(std::fs::read(d.join("s1/sweep.csv")).unwrap(), before);
    assert_eq!(merge(d, "m").0, 0, "the shards still merge");
}

#[test]
fn merge_reads_only_finite_figures_and_booleans() {
    // Finding 6: NaN, inf and `maybe` edited into a shard's rows.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let design = write(d, "rook.toml", &common::text("rook", &[]));
    shards(d, &design);
    let csv = d.join("s1/sweep.csv");
    let good = std::fs::read_to_string(&csv).unwrap();
    let row = good.lines().nth(1).unwrap().to_string();
    let fields: Vec<&str> = row.split(',').collect();
    let passed = fields.len() - 2;
    for (col, bad) in [(1, "NaN"), (2, "inf"), (8, "-inf"), (passed, "maybe")] {
        let mut f = fields.clone();
        f[col] = bad;
        std::fs::write(&csv, good.replacen(&row, &f.join(","), 1)).unwrap();
        let (code, err) = merge(d, "m");
        assert_eq!(code, 2, "{bad} in column {col}: {err}");
        assert!(!d.join("m").exists());
    }
}

/// A template edited into one of the campaign's valid but extreme designs, with pins thin
/// enough (0.05 mm) that links of 3 pin diameters fit on a 0.01 mm segment.
fn extreme(edits: &[(&str, &str)]) -> String {
    common::text("rook-initial", edits) + "\n[fabrication]\npin_diameter = 0.05\n"
}

#[test]
fn extreme_designs_run_in_bounded_memory_and_work() {
    // Finding 7 (and 8): valid designs with segments from 0.01 to 10,000 mm once peaked
    // at 1.6 GB (one cached placement per step of a 2,000,000-step check) and took up
    // to 15 s (the first peaked at 1.58 GB and 6.9 s before, 13 MB and 1.1 s after). Now
    // the check keeps one placement, and steps through an interference by what its depth
    // allows: each run must finish in 1 GB of address space. (Since the plate stack, the
    // first also searches every layer count for a stack it does not have: 128 s with the
    // solver's vectors, 60 s on its bit masks, most of the rest parry's EPA.)
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let designs = [
        extreme(&[
            ("toe = 60", "toe = 0.01"),
            ("foot = 69", "foot = 100"),
            ("shin = 102", "shin = 10000"),
            ("thigh = 54", "thigh = 0.01"),
            ("hip_cg = 75", "hip_cg = 10000"),
            ("spring = 11.5", "spring = 1e-6"),
            ("max_link = 1.5", "max_link = 20"),
        ]),
        extreme(&[
            ("toe = 60", "toe = 1"),
            ("foot = 69", "foot = 10000"),
            ("shin = 102", "shin = 100"),
            ("thigh = 54", "thigh = 1"),
            ("hip_cg = 75", "hip_cg = 10000"),
            ("max_link = 1.5", "max_link = 20"),
        ]),
    ];
    for (i, t) in designs.iter().enumerate() {
        let p = write(d, &format!("x{i}.toml"), t);
        let (code, out) =
            sh(d, &format!("ulimit -v 1000000; $B {} --out o{i} --quiet --effort quick", p.display()));
        // A run, not a refusal: the design is valid and its checks are made.
        assert!(matches!(code, 0 | 1), "design {i}: exit {code}: {out}");
        assert!(!out.contains("memory allocation") && !out.contains("panicked"), "{out}");
    }
}

#[test]
fn jobs_past_the_points_and_cores_are_clamped() {
    // Finding 9: 18446744073709551615 threads hung; now it is clamped, with a warning.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let p = write(d, "rook.toml", &common::text("rook", &[]));
    let (code, _, err) = run_in(
        d,
        &[
            "sweep",
            p.to_str().unwrap(),
            "--vary",
            "segments.foot=62:76:2",
            "--effort",
            "quick",
            "--jobs",
            "18446744073709551615",
            "--out",
            "o",
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("warning: --jobs 18446744073709551615 is more than"), "{err}");
}

#[test]
fn a_design_file_has_a_size_limit() {
    // Finding 10: `synth /dev/zero` read until memory ran out.
    let dir = tempfile::tempdir().unwrap();
    let (code, _, err) = run_in(dir.path(), &["/dev/zero", "--out", "o"]);
    assert_eq!(code, 2);
    assert!(err.contains("larger than 1024 KB"), "{err}");
    assert!(!dir.path().join("o").exists());
}

#[test]
fn a_design_no_four_bar_can_be_built_for_is_found_by_check_with_its_key() {
    // Finding 11: the thigh at 0.01 mm is in range, but no link can be both 3 pin
    // diameters long and at most max_link × the thigh: `check` says so, with the line.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let t = common::text("rook", &[("thigh = 53", "thigh = 0.01")]);
    let line = t.lines().position(|l| l.starts_with("thigh = 0.01")).unwrap() + 1;
    let p = write(d, "bad.toml", &t);
    for args in [vec!["check", "bad.toml"], vec!["bad.toml", "--out", "o"]] {
        let (code, _, err) = run_in(d, &args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(&format!("bad.toml:{line}:")) && err.contains("key `segments.thigh`"), "{err}");
        assert!(err.contains("contradict"), "{err}");
    }
    assert!(!d.join("o").exists(), "an empty output folder was made");
    let _ = p;
}

#[test]
fn a_stand_outside_the_stroke_warns_and_the_run_writes_its_files() {
    // Finding 11 (31): the stand only warns in `check`, and the run builds its files
    // without it.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let t = common::text(
        "rook-initial",
        &[(
            "stand    = { hip = 130,    knee = 95,    ankle = 50,  tmt = 115 }",
            "stand = { hip = -360, knee = 0, ankle = 0, tmt = 0 }",
        )],
    );
    write(d, "s.toml", &t);
    let (code, out, err) = run_in(d, &["check", "s.toml"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("outside the stroke"), "{out}");
    let (code, _, err) = run_in(d, &["s.toml", "--out", "o", "--quiet"]);
    assert!(code == 0 || code == 1, "{err}");
    assert!(d.join("o/rook-initial.urdf").exists());
}

#[test]
fn unusable_input_changes_nothing_in_the_folder() {
    // Finding 12: an exit 2 once deleted the earlier run's report.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "rook.toml", &common::text("rook", &[]));
    write(d, "bad.toml", &common::text("rook", &[("thigh = 53", "thigh = 0.01")]));
    assert_eq!(run_in(d, &["rook.toml", "--out", "o", "--quiet"]).0, 0);
    let before = names(&d.join("o"));
    let report = std::fs::read(d.join("o/report.json")).unwrap();
    assert_eq!(run_in(d, &["bad.toml", "--out", "o"]).0, 2);
    assert_eq!(names(&d.join("o")), before);
    assert_eq!(std::fs::read(d.join("o/report.json")).unwrap(), report);
}

#[test]
fn a_sweep_of_unusable_points_writes_nothing() {
    // Finding 13.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "rook.toml", &common::text("rook", &[]));
    let (code, _, err) = run_in(d, &["sweep", "rook.toml", "--vary", "segments.foot=-5:-1:3", "--out", "o"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("every point of the sweep is unusable"), "{err}");
    assert!(!d.join("o").exists());
}

#[test]
fn messages_name_the_key_that_is_wrong() {
    // Finding 14 (07, 24, 08).
    type Case<'a> = (&'a [(&'a str, &'a str)], &'a str, &'a str);
    let cases: [Case; 3] = [
        (&[("crouch   = { hip = 164, ", "crouch   = { ")], "postures.crouch.hip", "crouch   ="),
        (&[("[mass]", "[[mass]]")], "key `mass`", "[[mass]]"),
        (&[("link_width = 6", "link_width = 0.1")], "fabrication.link_width", "link_width = 0.1"),
    ];
    for (edits, key, at) in cases {
        let dir = tempfile::tempdir().unwrap();
        let t = common::text("rook", edits);
        let line = t.lines().position(|l| l.starts_with(at)).unwrap() + 1;
        write(dir.path(), "bad.toml", &t);
        let (code, _, err) = run_in(dir.path(), &["check", "bad.toml"]);
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains(key) && err.contains(&format!("bad.toml:{line}:")),
            "{key} at line {line}: {err}"
        );
        assert!(!err.contains('\n') || err.trim_end().lines().count() == 1, "{err}");
    }
}

#[test]
fn the_folder_is_one_run_and_synth_removes_only_its_own_files() {
    // Finding 15: parts_a3.dxf stayed beside parts_a4.dxf, and <old name>.urdf after a
    // rename. A file synth did not write is never touched.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "a3.toml", &common::text("rook", &[("[fabrication]", "[fabrication]\nsheet = \"A3\"")]));
    write(d, "other.toml", &common::text("rook", &[("name = \"rook\"", "name = \"other\"")]));
    assert_eq!(run_in(d, &["a3.toml", "--out", "o", "-q"]).0, 0);
    assert!(d.join("o/parts_a3.dxf").exists());
    std::fs::write(d.join("o/notes.txt"), "mine").unwrap();
    assert_eq!(run_in(d, &["other.toml", "--out", "o", "-q"]).0, 0);
    let n = names(&d.join("o"));
    assert!(!n.contains(&"parts_a3.dxf".to_string()) && n.contains(&"parts_a4.dxf".to_string()), "{n:?}");
    assert!(!n.contains(&"rook.urdf".to_string()) && n.contains(&"other.urdf".to_string()), "{n:?}");
    assert_eq!(std::fs::read_to_string(d.join("o/notes.txt")).unwrap(), "mine");
    // A sweep into the same folder keeps the run's files, and the run keeps the sweep's.
    let (code, _, err) = run_in(
        d,
        &["sweep", "other.toml", "--vary", "segments.foot=62:76:2", "--effort", "quick", "--out", "o"],
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(run_in(d, &["other.toml", "--out", "o", "-q"]).0, 0);
    let n = names(&d.join("o"));
    assert!(n.contains(&"sweep.csv".to_string()) && n.contains(&"other.urdf".to_string()), "{n:?}");
}

#[test]
fn the_next_run_removes_what_a_killed_run_left() {
    // Finding 16: temporaries of a killed write (made here as a kill leaves them).
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "rook.toml", &common::text("rook", &[]));
    std::fs::create_dir(d.join("o")).unwrap();
    for t in [
        ".report.json.Ab12Cd.synth-partial",
        ".synth-old-Xy34Zw",
        ".synth-probe-Qq11Rr",
        ".mine.synth-partial.txt",
    ] {
        std::fs::write(d.join("o").join(t), "left").unwrap();
    }
    assert_eq!(run_in(d, &["rook.toml", "--out", "o", "-q"]).0, 0);
    let left: Vec<String> = names(&d.join("o")).into_iter().filter(|n| n.contains("synth-")).collect();
    assert_eq!(left, [".mine.synth-partial.txt", ".synth-manifest-run"], "{left:?}");
}

#[cfg(unix)]
#[test]
fn a_planted_lock_link_is_never_followed() {
    // Finding 17.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "rook.toml", &common::text("rook", &[]));
    std::fs::create_dir(d.join("o")).unwrap();
    std::os::unix::fs::symlink(d.join("through-link"), d.join("o/.synth.lock")).unwrap();
    let (code, _, err) = run_in(d, &["rook.toml", "--out", "o", "-q"]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains(".synth.lock") && err.contains("not a plain file"), "{err}");
    assert!(!d.join("through-link").exists());
}

#[cfg(unix)]
#[test]
fn outputs_respect_the_umask_and_init_leaves_no_lock() {
    // Findings 18 and 19.
    use std::os::unix::fs::PermissionsExt as _;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (code, out) = sh(d, "umask 022; $B init mine.toml && $B mine.toml --out o -q");
    assert_eq!(code, 0, "{out}");
    for f in ["mine.toml", "o/report.json", "o/parts.svg"] {
        let mode = std::fs::metadata(d.join(f)).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o644, "{f}: {mode:o}");
    }
    assert!(!d.join(".synth.lock").exists(), "init left its lock");
    assert!(!names(d).iter().any(|n| n.starts_with(".synth")), "{:?}", names(d));
}

#[test]
fn a_standard_error_that_cannot_be_written_is_not_a_panic() {
    // Finding 20.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "bad.toml", &common::text("rook", &[("toe = 54", "toe = -1")]));
    let (code, out) = sh(d, "$B bad.toml --out o 2>/dev/full");
    assert_eq!(code, 2, "{out}");
}

#[test]
fn figures_that_cannot_be_computed_are_warnings_not_nulls() {
    // Finding 21: link_width 1000 mm exempts the foot along its whole length (an `inf`
    // clearance once), and a spring of 1e-9 N·m/rad lifts nothing (null speeds once, and
    // a jump "lifting off" straight down with no word).
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let wide = common::text("rook", &[("link_width = 6", "link_width = 1000")]);
    write(d, "wide.toml", &wide);
    let weak = common::text("rook", &[("spring = 2.2", "spring = 1e-9")]);
    write(d, "weak.toml", &weak);
    for (f, expect) in [("wide.toml", "no distance was measured"), ("weak.toml", "cannot drive the leg")] {
        let o = format!("{f}.out");
        let (code, _, err) = run_in(d, &[f, "--out", &o, "-q", "--effort", "quick"]);
        assert!(code == 0 || code == 1, "{f}: {err}");
        let md = std::fs::read_to_string(d.join(&o).join("report.md")).unwrap();
        assert!(!md.contains("| inf") && !md.contains("NaN"), "{f}");
        let json: serde_json::Value =
            serde_json::from_slice(&std::fs::read(d.join(&o).join("report.json")).unwrap()).unwrap();
        let warnings = json["warnings"].as_array().unwrap();
        assert!(warnings.iter().any(|w| w.as_str().unwrap().contains(expect)), "{f}: {warnings:?}");
        for c in json["clearances"].as_array().unwrap() {
            assert!(c["min_mm"].is_f64(), "{f}: {c}");
        }
    }
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("weak.toml.out/report.json")).unwrap()).unwrap();
    let w = json["warnings"].to_string();
    assert!(w.contains("leaves the ground moving down"), "{w}");
}

#[test]
fn a_stock_sheet_smaller_than_a_part_is_a_warning() {
    // Finding 22.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "s.toml", &common::text("rook", &[("[fabrication]", "[fabrication]\nsheet = [20, 20]")]));
    assert_eq!(run_in(d, &["s.toml", "--out", "o", "-q"]).0, 0);
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("o/report.json")).unwrap()).unwrap();
    assert!(
        json["warnings"].to_string().contains("does not fit the stock sheet 20x20"),
        "{}",
        json["warnings"]
    );
}

#[test]
fn values_and_messages_stay_in_range() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Finding 23: a layer has a range.
    write(
        d,
        "l.toml",
        &common::text(
            "rook",
            &[("[fabrication]", "[linkage.knee]\nlayer = 9223372036854775807\n\n[fabrication]")],
        ),
    );
    let (code, _, err) = run_in(d, &["check", "l.toml"]);
    assert_eq!(code, 2);
    assert!(err.contains("linkage.knee.layer") && err.contains("from -16 to 16"), "{err}");
    // Finding 24: a key varied twice.
    write(d, "rook.toml", &common::text("rook", &[]));
    let v = [
        "sweep",
        "rook.toml",
        "--vary",
        "segments.foot=62:76:2",
        "--vary",
        "segments.foot=62:76:2",
        "--out",
        "o",
    ];
    let (code, _, err) = run_in(d, &v);
    assert_eq!(code, 2);
    assert!(err.contains("given twice"), "{err}");
    // Finding 25: no 301-digit number.
    let (code, _, err) =
        run_in(d, &["sweep", "rook.toml", "--vary", "segments.foot=1e-300:1e300:3", "--out", "o"]);
    assert_eq!(code, 2);
    assert!(!err.contains("000000000000"), "{err}");
    // Finding 26: masses told apart.
    write(
        d,
        "m.toml",
        &common::text(
            "rook",
            &[("body_inertia = 0.001125", "body_inertia = 0.001125\nparts = { toe = 25, foot = 25.04 }")],
        ),
    );
    let (code, _, err) = run_in(d, &["check", "m.toml"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("50.04 g, more than mass.leg = 50.0 g")
            || err.contains("50.04 g, more than mass.leg = 50 g"),
        "{err}"
    );
}
