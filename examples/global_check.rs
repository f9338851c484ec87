//! The default search's leg against an independent global method with a large budget:
//! `cargo run --release --example global_check [GENERATIONS] [DESIGN.toml …]`.
//!
//! For each design (by default the rook template over the `max_link` and
//! `min_transmission` grid the search is held monotonic on, with interference on), it
//! synthesises the `joints` leg (each four-bar's own, and paired) and runs differential evolution (DE/rand/1/bin, F = 0.6,
//! CR = 0.9, 90 members, a fixed seed) over the nine choices together, on the leg-level
//! problem ([`LegProblem`]: the worst joint error with every bound an exact penalty),
//! started from random points in the search box and not from the tool's leg. Both legs
//! are measured on the verification's dense samples. It prints each pair and how often
//! the paired leg is within 1 % of the global method's (or better).

use rayon::prelude::*;
use synth::design::{Design, Objective};
use synth::objective::{LegProblem, RefineSettings};
use synth::pipeline::{Options, analyse};
use synth::study::SplitMix64 as Rng;

/// Differential evolution over the box; (best point, its cost).
fn evolve(p: &LegProblem, generations: usize, seed: u64) -> ([f64; 9], f64) {
    const MEMBERS: usize = 90;
    let b = p.bounds();
    let mut rng = Rng(seed);
    let mut pop: Vec<[f64; 9]> = (0..MEMBERS)
        .map(|_| {
            let mut x = [0.0; 9];
            for (k, xk) in x.iter_mut().enumerate() {
                *xk = b[k].0 + rng.unit() * (b[k].1 - b[k].0);
            }
            x
        })
        .collect();
    let mut cost: Vec<f64> = pop.par_iter().map(|x| p.cost(x)).collect();
    for _ in 0..generations {
        let trials: Vec<[f64; 9]> = (0..MEMBERS)
            .map(|i| {
                let pick = |rng: &mut Rng| rng.below(MEMBERS);
                let (mut r1, mut r2, mut r3) = (pick(&mut rng), pick(&mut rng), pick(&mut rng));
                while r1 == i {
                    r1 = pick(&mut rng);
                }
                while r2 == i || r2 == r1 {
                    r2 = pick(&mut rng);
                }
                while r3 == i || r3 == r1 || r3 == r2 {
                    r3 = pick(&mut rng);
                }
                let forced = rng.below(9);
                let mut y = pop[i];
                for k in 0..9 {
                    if k == forced || rng.unit() < 0.9 {
                        let v = pop[r1][k] + 0.6 * (pop[r2][k] - pop[r3][k]);
                        y[k] = v.clamp(b[k].0, b[k].1);
                    }
                }
                y
            })
            .collect();
        let tc: Vec<f64> = trials.par_iter().map(|x| p.cost(x)).collect();
        for i in 0..MEMBERS {
            if tc[i] <= cost[i] {
                pop[i] = trials[i];
                cost[i] = tc[i];
            }
        }
    }
    let i = (0..MEMBERS).min_by(|&x, &y| cost[x].total_cmp(&cost[y])).unwrap_or(0);
    (pop[i], cost[i])
}

fn main() {
    let mut args = std::env::args().skip(1);
    let generations: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(300);
    let files: Vec<String> = args.collect();
    let text = |p: &str| std::fs::read_to_string(p).expect("a design file");
    let mut designs: Vec<(String, String)> = Vec::new();
    if files.is_empty() {
        let rook = text("templates/rook.toml");
        let with = |ml: f64, mt: f64| {
            rook.lines()
                .map(|l| {
                    if l.starts_with("max_link =") {
                        format!("max_link = {ml}")
                    } else if l.starts_with("min_transmission =") {
                        format!("min_transmission = {mt}")
                    } else {
                        l.to_string()
                    }
                })
                .collect::<Vec<_>>()
                .join("\n")
        };
        for ml in [1.2, 1.5, 1.8, 2.4, 3.0] {
            designs.push((format!("rook max_link {ml} μ 45"), with(ml, 45.0)));
        }
        for mt in [50.0, 40.0, 35.0, 30.0] {
            designs.push((format!("rook max_link 1.5 μ {mt}"), with(1.5, mt)));
        }
    } else {
        designs = files.iter().map(|f| (f.clone(), text(f))).collect();
    }
    let opts = Options::default();
    let settings = RefineSettings { samples: 96, ..RefineSettings::default() };
    let (mut agree, mut total) = (0, 0);
    println!("design | own leg, worst joint ° | paired leg, ° | global method's, ° | paired within 1 %");
    for (name, toml) in designs {
        let d = Design::from_toml_str(&toml, &name).expect("a usable design");
        let worst = |d: &Design| {
            let an = analyse(d, &opts).expect("a leg");
            an.verification.joints.iter().map(|j| j.worst_error_rad).fold(0.0, f64::max).to_degrees()
        };
        // The default leg is the paired one; the four-bars' own leg is `paired = false`.
        let tool = worst(&d);
        let own_toml = toml.replacen("\n[linkage]\n", "\n[linkage]\npaired = false\n", 1);
        assert_ne!(own_toml, toml, "{name}: no [linkage] table to set paired in");
        let own = worst(&Design::from_toml_str(&own_toml, &name).expect("a usable design"));
        let p = LegProblem::new(&d, Objective::Joints, &settings);
        let (x, _) = evolve(&p, generations, 0x5EED);
        let dense = synth::objective::LegProblem::new(
            &d,
            Objective::Joints,
            &RefineSettings { samples: opts.samples, ..settings },
        );
        let global = dense.figure(&x).filter(|f| f.1).map(|f| f.0);
        // Only where the global method found a leg within every bound.
        let ok = global.is_none_or(|g| tool <= g * 1.01);
        total += global.is_some() as usize;
        agree += (global.is_some() && ok) as usize;
        println!(
            "{name} | {own:.3} | {tool:.3} | {} | {}",
            global.map_or("no leg within every bound".to_string(), |g| format!("{g:.3}")),
            if ok { "yes" } else { "no" }
        );
    }
    println!(
        "the paired leg within 1 % of the global method's, or better: {agree} of the {total} designs it found a leg for"
    );
}
