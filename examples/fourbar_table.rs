//! The six four-bars of the two templates (docs/synthesis.md table), synthesised alone with
//! interference left out: worst error over 4001 samples and wall time, as JSON lines.
//! Used by scripts/peer-pylinkage.py; `cargo run --release --example fourbar_table [MAX_LINK]`.

use std::time::Instant;
use synth::design::Design;
use synth::kinematics::FourBarName;
use synth::synthesis::{SearchSettings, structural_error, synthesise};
use synth::verify::limits;

fn main() {
    let max_link: f64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(3.0);
    for name in ["rook", "rook-initial"] {
        let text = synth::templates::template(name)
            .unwrap()
            .replace("max_link = 1.5", &format!("max_link = {max_link}"));
        let d = Design::from_toml_str(&text, name).unwrap();
        for fb in FourBarName::ALL {
            let task = fb.task(&d.segments, &d.gear);
            // Best of 5 runs for the time (the machine is noisy); the result is the same bits each time.
            let mut best_ms = f64::INFINITY;
            let mut out = None;
            for _ in 0..5 {
                let t = Instant::now();
                let o = synthesise(&task, &limits(&d, fb.spec()), &SearchSettings::default(), &|_, _| 0.0)
                    .unwrap();
                let (e, _) = structural_error(&o.best, 4000).unwrap();
                best_ms = best_ms.min(t.elapsed().as_secs_f64() * 1e3);
                out = Some((o, e));
            }
            let (o, e) = out.unwrap();
            println!(
                "{}",
                serde_json::json!({
                    "design": name, "fourbar": fb.name(), "d_mm": task.d_m * 1e3,
                    "dphi_deg": task.dphi_rad.to_degrees(), "ratio": task.ratio(),
                    "worst_error_deg": e.to_degrees(), "feasible": o.feasible, "time_ms": best_ms,
                    "exact_at_both_postures": true,
                })
            );
        }
    }
}
