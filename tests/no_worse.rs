//! The search must stay no worse than the search it replaced, against the figures
//! recorded in `tests/data/search_baseline.csv`:
//!
//! - the reference table of docs/synthesis.md (each four-bar alone, `interference =
//!   false`, max_link 1.5 and 3): every four-bar's worst structural error, figure by figure;
//! - both templates: every joint's worst error, figure by figure (to 0.001°), and no
//!   more interference findings;
//! - 24 designs generated from them with a fixed seed (segment lengths within ±12 %,
//!   max_link 1.5 to 3, the interference steering on), in aggregate: no design with more
//!   interference findings, the worst joint errors summed no larger, and the median
//!   change of a design's worst joint error at most 0.
//!
//! The legs' four-bars' own errors are recorded and printed, not judged: the leg is made
//! from the four-bars' candidate sets for its joints' errors, and an ankle or tmt
//! four-bar whose own error cancels the error of the four-bars before it is the better
//! four-bar for the leg (docs/synthesis.md).
//!
//! The baseline was recorded by the search as it stood before the leg was made from the
//! candidate sets (commit 18607fc), with `SYNTH_RECORD_BASELINE=1 cargo test --release
//! --test no_worse -- --ignored record_baseline`.

mod common;

use synth::design::Design;
use synth::pipeline::{Options, analyse};
use synth::synthesis::{Effort, Limits, Task, structural_error, synthesise};

const ROOK: &str = include_str!("../templates/rook.toml");
const ROOK_INITIAL: &str = include_str!("../templates/rook-initial.toml");
const BASELINE: &str = include_str!("data/search_baseline.csv");

/// docs/synthesis.md's reference tasks: (name, d mm, Δφ°, Δψ°).
const REFERENCE: &[(&str, f64, f64, f64)] = &[
    ("rook knee", 53.0, 110.0, 110.0),
    ("rook ankle", 102.0, -110.0, -110.0),
    ("rook tmt", 69.0, 110.0, 50.0),
    ("rook-initial knee", 54.0, 43.75, 81.25),
    ("rook-initial ankle", 102.0, -81.25, -125.0),
    ("rook-initial tmt", 69.0, 125.0, 56.25),
];

use common::Rng;

/// The designs of the baseline: both templates and 24 generated from them.
fn designs() -> Vec<(String, String)> {
    let mut out =
        vec![("rook".to_string(), ROOK.to_string()), ("rook-initial".to_string(), ROOK_INITIAL.to_string())];
    let mut rng = Rng(20261215);
    for k in 0..24 {
        let base = if k % 2 == 0 { ROOK } else { ROOK_INITIAL };
        let scales: Vec<(&str, f64)> =
            ["toe", "foot", "shin", "thigh"].iter().map(|&s| (s, 0.88 + 0.24 * rng.unit())).collect();
        let max_link = [1.5, 2.0, 2.5, 3.0][(rng.unit() * 4.0) as usize % 4];
        out.push((
            format!("gen-{k:02}"),
            common::variant(base, &scales, &[("max_link", max_link.to_string())]),
        ));
    }
    out
}

/// Every figure of the baseline, searched at `effort`: (key, worst error in degrees).
fn measure(effort: Effort) -> Vec<(String, f64)> {
    measure_with(effort, false)
}

/// [`measure`], the designs' legs made from the four-bars' candidate sets when `paired`.
fn measure_with(effort: Effort, paired: bool) -> Vec<(String, f64)> {
    let mut rows = Vec::new();
    for &(name, d, dphi, dpsi) in REFERENCE {
        for ml in [1.5, 3.0] {
            let task = Task { d_m: d * 1e-3, dphi_rad: dphi.to_radians(), dpsi_rad: dpsi.to_radians() };
            let lim = Limits {
                min_link_m: 9e-3,
                max_link_m: ml * d * 1e-3,
                min_transmission_rad: 40f64.to_radians(),
            };
            let o = synthesise(&task, &lim, &effort.settings(), &|_, _| 0.0).unwrap();
            let (e, _) = structural_error(&o.best, 4000).unwrap();
            rows.push((format!("{name} @{ml}"), e.to_degrees()));
        }
    }
    for (name, text) in designs() {
        let text =
            if paired { text.replacen("\n[linkage]\n", "\n[linkage]\npaired = true\n", 1) } else { text };
        assert!(!paired || text.contains("paired = true"), "{name}");
        let d = Design::from_toml_str(&text, &name).unwrap();
        let an = analyse(&d, &Options::with_effort(effort)).unwrap();
        for (o, fb) in an.outcomes.iter().zip(["knee", "ankle", "tmt"]) {
            rows.push((format!("{name} {fb} four-bar"), o.worst_error_rad.to_degrees()));
        }
        for j in &an.verification.joints {
            rows.push((format!("{name} {} joint", j.joint.name()), j.worst_error_rad.to_degrees()));
        }
        let bad = an.interference.interference.len();
        rows.push((format!("{name} interference findings"), bad as f64));
    }
    rows
}

#[test]
#[ignore = "writes the baseline; run only on the search the baseline is to record"]
fn record_baseline() {
    // Never by accident (`cargo test -- --ignored` runs every ignored test).
    assert!(
        std::env::var_os("SYNTH_RECORD_BASELINE").is_some(),
        "set SYNTH_RECORD_BASELINE=1 to rewrite tests/data/search_baseline.csv"
    );
    let mut s = String::from("key,worst_deg\n");
    for (k, v) in measure(Effort::Full) {
        s.push_str(&format!("{k},{v:.9}\n"));
    }
    std::fs::write(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/search_baseline.csv"), s).unwrap();
}

fn baseline() -> Vec<(String, f64)> {
    BASELINE
        .lines()
        .skip(1)
        .map(|l| {
            let (k, v) = l.rsplit_once(',').unwrap();
            (k.to_string(), v.parse().unwrap())
        })
        .collect()
}

/// The figures of the rows of the generated designs: per design, (worst joint error
/// now, in the baseline), and the designs with more interference findings.
fn generated(now: &[(String, f64)], base: &[(String, f64)]) -> (Vec<(f64, f64)>, Vec<String>) {
    let mut worst: Vec<(String, f64, f64)> = Vec::new();
    let mut more = Vec::new();
    for ((k, v), (_, bv)) in now.iter().zip(base).filter(|(r, _)| r.0.starts_with("gen-")) {
        let name = k.split_whitespace().next().unwrap_or("").to_string();
        if k.ends_with("interference findings") && v > bv {
            more.push(format!("{k}: {v} against {bv}"));
        }
        if k.ends_with(" joint") {
            match worst.iter_mut().find(|w| w.0 == name) {
                Some(w) => (w.1, w.2) = (w.1.max(*v), w.2.max(*bv)),
                None => worst.push((name, *v, *bv)),
            }
        }
    }
    (worst.into_iter().map(|w| (w.1, w.2)).collect(), more)
}

fn is_template(k: &str) -> bool {
    k.starts_with("rook ") || k.starts_with("rook-initial ")
}

#[test]
fn the_search_is_no_worse_than_the_baseline() {
    judge(&measure(Effort::Full));
}

/// The legs made from the four-bars' candidate sets (`[linkage] paired = true`) are
/// judged as the default search is (their own four-bars' errors are printed, not judged).
#[test]
fn the_paired_search_is_no_worse_than_the_baseline() {
    judge(&measure_with(Effort::Full, true));
}

fn judge(now: &[(String, f64)]) {
    let base = baseline();
    assert_eq!(now.len(), base.len(), "the baseline's rows");
    let mut worse = Vec::new();
    let mut table = String::new();
    for ((k, v), (bk, bv)) in now.iter().zip(&base) {
        assert_eq!(k, bk);
        table.push_str(&format!("{k:40} {bv:10.6} {v:10.6}\n"));
        // The reference table to rounding only (the baseline is written to 1e-9°); the
        // templates' joints to 0.001°, their findings none more.
        let bar = if k.contains(" @") {
            bv + 1e-6
        } else if is_template(k) && (k.ends_with(" joint") || k.ends_with(" findings")) {
            bv + 1e-3
        } else {
            continue;
        };
        if *v > bar {
            worse.push(format!("{k}: {v:.6} > {bv:.6}"));
        }
    }
    println!("{table}");
    let (designs, more) = generated(now, &base);
    worse.extend(more);
    assert_eq!(designs.len(), 24, "the generated designs");
    let (sum_now, sum_base) = designs.iter().fold((0.0, 0.0), |s, d| (s.0 + d.0, s.1 + d.1));
    let mut changes: Vec<f64> = designs.iter().map(|d| d.0 - d.1).collect();
    changes.sort_by(f64::total_cmp);
    let median = 0.5 * (changes[11] + changes[12]);
    println!(
        "generated: worst joint errors summed {sum_now:.3}° against {sum_base:.3}°, median change {median:.4}°"
    );
    if sum_now > sum_base + 1e-6 {
        worse.push(format!("generated designs' worst joint errors summed: {sum_now:.6} > {sum_base:.6}"));
    }
    if median > 1e-9 {
        worse.push(format!("generated designs' median change of the worst joint error: {median:.6}° > 0"));
    }
    assert!(worse.is_empty(), "worse than the baseline:\n{}", worse.join("\n"));
}

/// The quick search (`--effort quick`) on the same designs is judged in aggregate, as
/// docs/studies.md reports it: no design with more interference findings; the median figure
/// no more than 0.001° above the baseline's; the joints' worst errors, summed over the
/// 26 designs, within 1 % of the baseline's sum.
#[test]
fn the_quick_search_stays_close_on_the_baseline_designs() {
    let base = baseline();
    let now = measure(Effort::Quick);
    assert_eq!(now.len(), base.len(), "the baseline's rows");
    let (mut rises, mut sum_base, mut sum_now) = (Vec::new(), 0.0, 0.0);
    for ((k, v), (bk, bv)) in now.iter().zip(&base) {
        assert_eq!(k, bk);
        if k.ends_with("interference findings") {
            assert!(v <= bv, "{k}: {v} quick against {bv}");
            continue;
        }
        rises.push(v - bv);
        if k.ends_with(" joint") {
            sum_base += bv;
            sum_now += v;
        }
    }
    rises.sort_by(f64::total_cmp);
    let median = rises[rises.len() / 2];
    let worse = rises.iter().filter(|r| **r > 1e-6).count();
    println!(
        "quick: {worse} of {} figures worse, median rise {median:.5}°, largest {:.3}°; joints summed {sum_now:.3}° against {sum_base:.3}°",
        rises.len(),
        rises[rises.len() - 1]
    );
    assert!(median <= 1e-3, "median rise {median}°");
    assert!(sum_now <= 1.01 * sum_base, "joints summed {sum_now}° against {sum_base}°");
}

/// Writes every design's four-bars to the bit (for comparing two builds of the search:
/// `SYNTH_FINGERPRINT=FILE cargo test --release --test no_worse -- --ignored fingerprint`).
#[test]
#[ignore = "a tool for comparing builds, not a check"]
fn fingerprint() {
    let path =
        std::env::var("SYNTH_FINGERPRINT").expect("SYNTH_FINGERPRINT=FILE: where to write the four-bars");
    let mut s = String::new();
    for (name, text) in designs() {
        let d = Design::from_toml_str(&text, &name).unwrap();
        let an = analyse(&d, &Options::default()).unwrap();
        for f in &an.linkage.fourbars {
            s.push_str(&format!("{name} {:?} {:?} {:?}\n", f.fourbar, f.phi1_rad, f.psi1_rad));
        }
    }
    std::fs::write(path, s).unwrap();
}
