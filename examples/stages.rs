//! Where the time of one run goes: `cargo run --release --example stages [DESIGN.toml] [RUNS]`
//! prints the median wall time of each stage of the job over RUNS runs (default 9): the
//! synthesis, each check of the leg, the take-off simulations and each output file.
//! The stages are timed one after another here; `synth` runs the checks and the files
//! side by side.

use std::time::{Duration, Instant};
use synth::design::Design;
use synth::export::{cut, dxf, mjcf, step, stl, svg, urdf, view};
use synth::interference::Layout;
use synth::pipeline::{Options, analyse, jump_analysis, stroke_path, takeoff_analysis};

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or_else(|| "templates/rook.toml".into());
    let runs: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(9);
    let text = std::fs::read_to_string(&path).expect("the design file");
    let d = Design::from_toml_str(&text, &path).expect("a usable design");
    let opts = Options::default();
    let mut table: Vec<(&str, Vec<Duration>)> = Vec::new();
    let mut time = |name: &'static str, f: &mut dyn FnMut()| {
        let t = Instant::now();
        f();
        let e = t.elapsed();
        match table.iter_mut().find(|(n, _)| *n == name) {
            Some((_, v)) => v.push(e),
            None => table.push((name, vec![e])),
        }
    };
    for _ in 0..runs {
        let mut an = None;
        time("analyse (synthesis and every check)", &mut || an = Some(analyse(&d, &opts).unwrap()));
        let an = an.unwrap();
        let l = &an.linkage;
        time("  verification", &mut || drop(synth::verify::verify(&d, l, opts.samples)));
        time("  plate stack and its whole-stroke interference", &mut || {
            let parts = synth::parts::Parts::for_linkage(&d, l.link_lengths());
            drop(synth::pipeline::plate_stack(&d, l, &parts, opts.interference_tolerance_m));
        });
        time("  take-off estimates", &mut || drop(takeoff_analysis(&d, l)));
        time("  stroke path", &mut || {
            drop(stroke_path(&d, l, &an.takeoff.layout, &Layout::of_stack(&d, &an.takeoff.layout, &an.stack)))
        });
        time("  take-off simulations (4)", &mut || drop(jump_analysis(&d, l)));
        let mut c = None;
        time("fabrication layout", &mut || c = Some(cut::fabrication(&an).unwrap()));
        let c = c.unwrap();
        time("  <name>.urdf (with its self-check)", &mut || {
            drop(urdf::mechanism_urdf(&d, l, &an.takeoff.layout))
        });
        time("  <name>.xml", &mut || {
            drop(mjcf::mjcf(
                &d,
                l,
                &an.takeoff.layout,
                an.takeoff.spring_nm_per_rad,
                an.jump.hold_s(&d),
                None,
            ))
        });
        time("  view.html", &mut || drop(view::view_html(&an)));
        time("  error.svg", &mut || drop(svg::error_plot(&an)));
        time("  jump.svg", &mut || drop(synth::export::chrono::jump(&an)));
        time("  assembly.svg", &mut || drop(svg::assembly(&an)));
        time("  landing.svg", &mut || drop(synth::export::chrono::landing(&an)));
        time("  construction.svg", &mut || drop(svg::construction(&an)));
        time("  stack.svg", &mut || drop(synth::export::stack::stack_svg(&an)));
        time("  parts sheets (dxf)", &mut || drop(dxf::sheets_dxf(&c)));
        time("  parts sheets (svg)", &mut || {
            for k in 0..c.sheets.len() {
                drop(svg::sheet(&c, k));
            }
        });
        time("  each part's dxf", &mut || {
            for i in 0..c.parts.len() {
                drop(dxf::part_dxf(&c, i));
            }
        });
        time("  <name>_<posture>.step (one posture)", &mut || {
            let st = l.solve(d.gear.crouch.hip_rad).unwrap();
            drop(step::assembly_step(&an, &c.parts, &l.pose_world(&st), "crouch"))
        });
        time("  part_*.stl", &mut || {
            let f = &d.fabrication;
            for p in &c.parts {
                drop(stl::plate_stl(p, f.thickness_m * 1e3, (f.pin_diameter_m + f.pin_fit_m) * 1e3));
            }
        });
        time("  report (json and markdown)", &mut || {
            let r = synth::report::Report::new(&an);
            drop((r.to_json(), r.to_markdown()))
        });
        time("  every export (side by side)", &mut || drop(synth::export::files(&an)));
        time("  the report (made)", &mut || drop(synth::report::Report::new(&an)));
        time("every output file (side by side)", &mut || drop(synth::output_files(&an).unwrap()));
    }
    println!("{path}: median of {runs} runs");
    for (name, mut v) in table {
        v.sort();
        println!("{:42} {:9.2} ms", name, v[v.len() / 2].as_secs_f64() * 1e3);
    }
}
