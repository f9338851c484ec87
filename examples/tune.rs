use synth::design::Design;
use synth::pipeline::{Options, analyse};
use synth::synthesis::SearchSettings;
fn main() {
    let base = SearchSettings::default();
    for name in ["rook", "rook-initial"] {
        let d = Design::from_toml_str(synth::templates::template(name).unwrap(), name).unwrap();
        for (label, search) in [("default", base)] {
            let o = Options { search, ..Options::default() };
            let mut best = f64::INFINITY;
            let mut out = None;
            for _ in 0..3 {
                let t = std::time::Instant::now();
                let an = analyse(&d, &o).unwrap();
                best = best.min(t.elapsed().as_secs_f64() * 1e3);
                out = Some(an);
            }
            let an = out.unwrap();
            let e: Vec<String> =
                an.outcomes.iter().map(|x| format!("{:.3}", x.worst_error_rad.to_degrees())).collect();
            println!("{name} {label}: {best:.0} ms, four-bar errors {e:?}, passed {}", an.passed());
        }
    }
}
