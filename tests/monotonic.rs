//! With `[linkage] paired = true` (the default), a looser bound does not give the rook a worse leg,
//! in a single run: with interference on, the worst joint error along `max_link` 1.2 / 1.5 / 1.8 / 2.4 / 3
//! (μ ≥ 45°) and along `min_transmission` 50 / 45 / 40 / 35 / 30 (`max_link` 1.5) never
//! rises, and the whole-stroke interference findings never grow. The figures before the
//! leg was made from the four-bars' candidate sets (docs/synthesis.md): 4.255 / 6.747 /
//! 5.599 / 4.182 / 3.339° and 10.174 / 6.747 / 3.406 / 1.085 / 0.963°.
//!
//! This is measured, not guaranteed (the candidate sets are local optima): on four
//! designs generated from the rook (segment lengths within ±12 %, a fixed seed) the same
//! grids are printed, and no step of their 32 may give a worse leg either (none has since
//! the transmission rung of docs/synthesis.md; 1 did before it, gen-2's μ 35 → 30, 0.779
//! → 0.858°; each four-bar's own leg, `paired = false`, gives 6 of these 32 worse, by 0.009
//! to 2.49°, and none of the rook's 8). On no design may a looser bound give a leg with a
//! joint past `max_error` that the tighter bound's leg keeps within it: a check the
//! designer saw pass must not fail when the bound is eased (one of these steps once went
//! from 3.376° to 9.906° against the 4° bound; the rung of docs/synthesis.md mends it).

mod common;

use common::Rng;
use synth::design::Design;
use synth::pipeline::{Options, analyse};

const ROOK: &str = include_str!("../templates/rook.toml");

/// The rook with its segments scaled, at a bound, its leg made paired.
fn variant(scales: &[(&str, f64)], max_link: f64, min_transmission: f64) -> String {
    let keys = [("max_link", max_link.to_string()), ("min_transmission", min_transmission.to_string())];
    let text = common::variant(ROOK, scales, &keys);
    assert!(text.contains("\n[linkage]\n"));
    text.replacen("\n[linkage]\n", "\n[linkage]\npaired = true\n", 1)
}

/// (interference findings, worst joint error °) of a design, and how many of its joints
/// are past `max_error`.
fn figure(text: &str) -> ((usize, f64), usize) {
    let d = Design::from_toml_str(text, "d.toml").unwrap();
    let an = analyse(&d, &Options::default()).unwrap();
    let worst = an.verification.joints.iter().map(|j| j.worst_error_rad).fold(0.0, f64::max);
    let over = an.verification.joints.iter().filter(|j| j.worst_error_rad > d.linkage.max_error_rad).count();
    ((an.interference.interference.len(), worst.to_degrees()), over)
}

#[test]
fn a_looser_bound_never_gives_a_worse_leg() {
    let mut designs: Vec<(String, Vec<(&str, f64)>)> = vec![("rook".into(), vec![])];
    let mut rng = Rng(20261217);
    for k in 0..4 {
        let scales = ["toe", "foot", "shin", "thigh"].iter().map(|&s| (s, rng.range(0.88, 1.12))).collect();
        designs.push((format!("gen-{k}"), scales));
    }
    let (mut worse, mut generated_worse, mut failing) = (Vec::new(), Vec::new(), Vec::new());
    for (name, scales) in &designs {
        let grids: [(&str, Vec<(f64, f64)>); 2] = [
            ("max_link", [1.2, 1.5, 1.8, 2.4, 3.0].map(|m| (m, 45.0)).to_vec()),
            ("min_transmission", [50.0, 45.0, 40.0, 35.0, 30.0].map(|t| (1.5, t)).to_vec()),
        ];
        for (key, grid) in grids {
            let (figs, over): (Vec<(usize, f64)>, Vec<usize>) =
                grid.iter().map(|&(m, t)| figure(&variant(scales, m, t))).unzip();
            println!("{name} along {key}: {figs:?}, joints past max_error {over:?}");
            for (i, w) in over.windows(2).enumerate() {
                if w[1] > w[0] {
                    failing.push(format!(
                        "{name}: {key} {:?} → {:?}: {} → {} joints",
                        grid[i],
                        grid[i + 1],
                        w[0],
                        w[1]
                    ));
                }
            }
            for (i, w) in figs.windows(2).enumerate() {
                let (tight, loose) = (w[0], w[1]);
                if loose.0 > tight.0 || (loose.0 == tight.0 && loose.1 > tight.1 + 1e-9) {
                    let step =
                        format!("{name}: {key} {:?} → {:?}: {tight:?} → {loose:?}", grid[i], grid[i + 1]);
                    if name == "rook" { worse.push(step) } else { generated_worse.push(step) }
                }
            }
        }
    }
    println!("generated designs, steps worse:\n{}", generated_worse.join("\n"));
    assert!(worse.is_empty(), "a looser bound gave the rook a worse leg:\n{}", worse.join("\n"));
    assert!(failing.is_empty(), "a looser bound gave more joints past max_error:\n{}", failing.join("\n"));
    // No step of the generated designs' grids gives a worse leg either (1 did before the
    // transmission rung, 5 before a failing leg and a leg whose errors add tried the
    // rungs, and 6 when this test was first written with a bound on them).
    assert!(
        generated_worse.is_empty(),
        "a looser bound gave a generated design a worse leg:\n{}",
        generated_worse.join("\n")
    );
}

#[test]
fn below_the_parallelograms_bound_the_rook_reaches_its_tmt_four_bars_own_optimum() {
    // At μ ≥ 35° and 30° the rook's knee and ankle (ratio 1, 110° strokes) are exact as
    // parallelograms, so the tmt joint sees the ideal input and no leg can be better than
    // the tmt four-bar searched alone with nothing in its way (its own task and limits,
    // no interference: an independent search of the library's). The leg made from the
    // tmt's end (docs/synthesis.md) reaches it, clean over the whole stroke and with
    // every part strong enough (before: 0.891° and 0.857°).
    for mu in [35.0, 30.0] {
        let text = variant(&[], 1.5, mu);
        let d = Design::from_toml_str(&text, "d.toml").unwrap();
        let an = analyse(&d, &Options::default()).unwrap();
        let tmt = &d.fourbars[2];
        let alone = synth::synthesis::synthesise(
            &tmt.task,
            &tmt.limits,
            &synth::synthesis::SearchSettings::default(),
            &|_, _| 0.0,
        )
        .unwrap();
        let worst = an.verification.joints.iter().map(|j| j.worst_error_rad).fold(0.0, f64::max);
        println!(
            "μ {mu}: leg {:.4}°, the tmt alone {:.4}°",
            worst.to_degrees(),
            alone.worst_error_rad.to_degrees()
        );
        assert!(an.passed(), "μ {mu}: {:?}", an.failures());
        assert!(
            (worst - alone.worst_error_rad).abs().to_degrees() < 1e-3,
            "μ {mu}: the leg's worst joint {:.4}° against the tmt alone {:.4}°",
            worst.to_degrees(),
            alone.worst_error_rad.to_degrees()
        );
    }
}
