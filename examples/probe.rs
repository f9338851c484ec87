use std::time::Instant;
use synth::design::Design;
use synth::linkage::FourBarName;
use synth::pipeline::{Options, analyse, limits};
use synth::synthesis::synthesise;
fn main() {
    let d = Design::from_toml_str(synth::templates::template("rook").unwrap(), "rook").unwrap();
    let o = Options::default();
    for fb in FourBarName::ALL {
        let t = Instant::now();
        let r = synthesise(&fb.task(&d.segments, &d.gear), &limits(&d, fb), &o.search, &|_| 0.0).unwrap();
        println!(
            "{} unconstrained: {:.1} ms, {} evals, err {:.4}",
            fb.name(),
            t.elapsed().as_secs_f64() * 1e3,
            r.evaluations,
            r.worst_error_rad.to_degrees()
        );
    }
    let t = Instant::now();
    let an = analyse(&d, &o).unwrap();
    println!(
        "analyse: {:.1} ms (placements {})",
        t.elapsed().as_secs_f64() * 1e3,
        an.interference.placements
    );
    let t = Instant::now();
    let _ = synth::pipeline::takeoff_analysis(&d, &an.linkage);
    println!("takeoff: {:.2} ms", t.elapsed().as_secs_f64() * 1e3);
    let t = Instant::now();
    let _ = synth::verify::verify(&d, &an.linkage, 2000);
    println!("verify: {:.2} ms", t.elapsed().as_secs_f64() * 1e3);
    let t = Instant::now();
    let lay = synth::interference::Layout::new(&d, [true; 3]);
    let _ = synth::interference::check_stroke(
        &lay,
        d.gear.crouch.hip_rad,
        d.gear.extended.hip_rad,
        &|h| synth::interference::linkage_geometry(&an.linkage, h),
        0.02e-3,
    );
    println!("interference check: {:.2} ms", t.elapsed().as_secs_f64() * 1e3);
    let t = Instant::now();
    let rep = synth::report::Report::new(&an);
    let f = synth::export::files(&an, &rep).unwrap();
    println!("report+exports: {:.2} ms ({} files)", t.elapsed().as_secs_f64() * 1e3, f.len());
}
