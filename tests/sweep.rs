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
        assert_eq!(row[13], r["passed"].to_string());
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
    // carry links of at least 3 × pin = 9 mm within max_link × d = 6.75 mm; 9 mm leaves
    // no knee four-bar that keeps μ ≥ 40°. The sweep goes on through all of them and
    // exits 0 unless --fail-on-any.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let args = ["sweep", "templates/rook.toml", "--vary", "segments.thigh=0:9:3"];
    synth().args(args).arg("--out").arg(&out).assert().success();
    let rows = read_csv(&out.join("sweep.csv"));
    assert_eq!(rows.len(), 4);
    assert_eq!(rows[1][13], "false");
    assert!(rows[1].last().unwrap().contains("segments.thigh = 0"), "{:?}", rows[1]);
    assert_eq!(rows[2][13], "false");
    assert!(!rows[2].last().unwrap().is_empty());
    assert_eq!(rows[3][13], "false");
    // 53 mm, the design itself, passes.
    let ok = dir.path().join("ok");
    synth()
        .args(["sweep", "templates/rook.toml", "--vary", "segments.thigh=53:53:1", "--out"])
        .arg(&ok)
        .assert()
        .success();
    assert_eq!(read_csv(&ok.join("sweep.csv"))[1][13], "true");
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
        .args(["--vary", "jump.delay_s=0:0.3:4", "--out"])
        .arg(&out)
        .assert()
        .success();
    let rows = read_csv(&out.join("sweep.csv"));
    let col = rows[0].iter().position(|c| c == "jump_angle_deg").unwrap();
    let angles: Vec<f64> = rows[1..].iter().map(|r| r[col].parse().unwrap()).collect();
    assert_eq!(angles.len(), 4);
    assert!(angles.windows(2).all(|w| w[1] < w[0]), "{angles:?}");
}
