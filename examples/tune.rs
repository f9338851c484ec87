use synth::synthesis::*;
fn main() {
    let cases = [
        ("rook knee", 53.0f64, 110.0f64, 110.0f64, 1.71, 0.85),
        ("rook tmt", 69.0, 110.0, 50.0, 0.80, 0.069),
        ("ri knee", 54.0, 43.75, 81.25, 0.65, 0.036),
        ("ri ankle", 102.0, 81.25, 125.0, 5.62, 0.274),
        ("ri tmt", 69.0, 125.0, 56.25, 1.20, 0.124),
    ];
    let configs = [
        SearchSettings::default(),
        SearchSettings {
            grid: [6, 18, 12],
            starts: 8,
            coarse_evals: 400,
            polished: 2,
            ..SearchSettings::default()
        },
        SearchSettings {
            grid: [6, 18, 12],
            starts: 10,
            coarse_evals: 400,
            polished: 3,
            ..SearchSettings::default()
        },
        SearchSettings {
            grid: [5, 16, 10],
            starts: 8,
            coarse_evals: 300,
            polished: 2,
            ..SearchSettings::default()
        },
        SearchSettings {
            grid: [6, 18, 12],
            starts: 8,
            coarse_evals: 400,
            polished: 2,
            fine_samples: 64,
            ..SearchSettings::default()
        },
    ];
    for (ci, cfg) in configs.iter().enumerate() {
        let t0 = std::time::Instant::now();
        let mut ok = 0;
        let mut worst_ratio: f64 = 0.0;
        for ml in [1.5, 3.0] {
            for (_n, d, dp, ds, r15, r3) in cases {
                let task = Task { d_m: d * 1e-3, dphi_rad: dp.to_radians(), dpsi_rad: ds.to_radians() };
                let lim = Limits {
                    min_link_m: 9e-3,
                    max_link_m: ml * d * 1e-3,
                    min_transmission_rad: 40f64.to_radians(),
                };
                let o = synthesise(&task, &lim, cfg, &|_| 0.0).unwrap();
                let (e, _) = structural_error(&o.best, 4000).unwrap();
                let r = if ml == 1.5 { r15 } else { r3 };
                if e.to_degrees() <= r && o.feasible {
                    ok += 1
                }
                worst_ratio = worst_ratio.max(e.to_degrees() / r);
            }
        }
        println!(
            "config {ci}: {ok}/10 meet reference, worst ratio {worst_ratio:.4}, {:.1} ms per four-bar",
            t0.elapsed().as_secs_f64() * 1e3 / 10.0
        );
    }
}
