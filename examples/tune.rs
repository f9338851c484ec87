use synth::design::Design;
use synth::pipeline::{Options, analyse};
fn main() {
    for name in ["rook", "rook-initial"] {
        let d = Design::from_toml_str(synth::templates::template(name).unwrap(), name).unwrap();
        for (n, margin) in [(48, 0.3e-3), (24, 0.3e-3), (16, 0.5e-3), (12, 0.5e-3)] {
            let o = Options {
                search_interference_samples: n,
                search_interference_margin_m: margin,
                ..Options::default()
            };
            let t = std::time::Instant::now();
            let an = analyse(&d, &o).unwrap();
            let e: Vec<String> = an
                .verification
                .joints
                .iter()
                .map(|j| format!("{:.3}", j.worst_error_rad.to_degrees()))
                .collect();
            println!(
                "{name} n={n} margin={margin}: {:.0} ms, errors {:?}, interference {}, passed {}",
                t.elapsed().as_secs_f64() * 1e3,
                e,
                an.interference.interference.len(),
                an.passed()
            );
        }
    }
}
