use synth::synthesis::*;
fn main() {
    let cases = [
        ("rook knee", 53.0f64, 110.0f64, 110.0f64),
        ("rook tmt", 69.0, 110.0, 50.0),
        ("ri knee", 54.0, 43.75, 81.25),
        ("ri ankle", 102.0, 81.25, 125.0),
        ("ri tmt", 69.0, 125.0, 56.25),
    ];
    for ml in [1.5, 3.0] {
        for (n, d, dp, ds) in cases {
            let task = Task { d_m: d * 1e-3, dphi_rad: dp.to_radians(), dpsi_rad: ds.to_radians() };
            let lim = Limits {
                min_link_m: 9e-3,
                max_link_m: ml * d * 1e-3,
                min_transmission_rad: 40f64.to_radians(),
            };
            let t0 = std::time::Instant::now();
            let o = synthesise(&task, &lim, &SearchSettings::default(), &|_| 0.0).unwrap();
            println!(
                "{ml} {n}: {:.4} deg feasible {} evals {} {:?} {:.1}ms",
                o.worst_error_rad.to_degrees(),
                o.feasible,
                o.evaluations,
                o.best.fourbar,
                t0.elapsed().as_secs_f64() * 1e3
            );
        }
    }
}
