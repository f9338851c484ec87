//! Benchmarks (`cargo bench`): four-bar position solves, one four-bar's full synthesis,
//! the whole-stroke interference check, `synth templates/rook.toml` end to end as a
//! process and a sweep (each at both efforts), the take-off simulation (one take-off; the hold for an
//! angle), the pins' loads over a take-off and a landing, and every output file of an
//! analysis made in memory.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use synth::design::Design;
use synth::fourbar::{Branch, FourBar};
use synth::kinematics::FourBarName;
use synth::pipeline::{Options, analyse};
use synth::synthesis::{Effort, SearchSettings, structural_error, synthesise};
use synth::verify::limits;

fn rook() -> Design {
    Design::from_toml_str(synth::templates::template("rook").unwrap(), "rook").unwrap()
}

fn position_solves(c: &mut Criterion) {
    // The rook tmt four-bar's links; φ over its stroke.
    let f = FourBar { a_m: 0.03298, b_m: 0.07326, c_m: 0.08885, d_m: 0.069 };
    let phis: Vec<f64> = (0..1000).map(|k| 0.97 + 1.92 * k as f64 / 1000.0).collect();
    let mut g = c.benchmark_group("fourbar");
    g.throughput(Throughput::Elements(phis.len() as u64));
    g.bench_function("output_angle x1000 (closed form, one branch)", |b| {
        b.iter(|| {
            let mut s = 0.0;
            for &p in &phis {
                s += f.output_angle(black_box(p), Branch::Plus).unwrap_or(0.0);
            }
            s
        })
    });
    g.finish();
}

fn one_fourbar(c: &mut Criterion) {
    let d = rook();
    let task = FourBarName::Tmt.task(&d.segments, &d.gear);
    let lim = limits(&d, FourBarName::Tmt.spec());
    c.bench_function("synthesis: rook tmt four-bar (search + whole-stroke error)", |b| {
        b.iter(|| {
            let o = synthesise(&task, &lim, &SearchSettings::default(), &|_, _| 0.0).unwrap();
            structural_error(&o.best, 4000)
        })
    });
}

fn interference_check(c: &mut Criterion) {
    let d = rook();
    let an = analyse(&d, &Options::default()).unwrap();
    let layout = synth::interference::Layout::new(&d, [true; 3]);
    c.bench_function("interference: rook whole stroke", |b| {
        b.iter(|| {
            synth::interference::check_stroke(
                &layout,
                d.gear.crouch.hip_rad,
                d.gear.extended.hip_rad,
                &|h| synth::interference::linkage_geometry(&an.linkage, h),
                synth::interference::DEFAULT_TOLERANCE_M,
            )
        })
    });
}

fn end_to_end(c: &mut Criterion) {
    let exe = env!("CARGO_BIN_EXE_synth");
    let dir = tempfile::tempdir().unwrap();
    let mut g = c.benchmark_group("process");
    g.sample_size(20);
    for (name, extra) in [
        ("synth templates/rook.toml (all outputs)", &[][..]),
        ("the same, --effort quick", &["--effort", "quick"]),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let s = std::process::Command::new(exe)
                    .args(["templates/rook.toml", "--quiet", "--out"])
                    .arg(dir.path())
                    .args(extra)
                    .status()
                    .unwrap();
                assert!(s.success());
            })
        });
    }
    g.finish();
}

fn sweep(c: &mut Criterion) {
    let text = synth::templates::template("rook").unwrap();
    let vary = [synth::sweep::Vary::parse("segments.foot=62:76:20").unwrap()];
    let study = synth::sweep::Study::new(&vary, None).unwrap();
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10);
    g.throughput(Throughput::Elements(20));
    for (name, effort) in
        [("rook, 20 points, all cores", Effort::Full), ("the same, --effort quick", Effort::Quick)]
    {
        let opts = Options::with_effort(effort);
        g.bench_function(name, |b| {
            b.iter(|| {
                synth::sweep::run(text, "rook.toml", &study, &opts, Default::default(), &|_, _| {}).unwrap().0
            })
        });
    }
    g.finish();
}

fn jump(c: &mut Criterion) {
    use synth::jump::{Model, Settings, Table, simulate, solve_delay};
    let d = rook();
    let an = analyse(&d, &Options::default()).unwrap();
    let mut g = c.benchmark_group("jump");
    g.bench_function("table: rook linkage, every part's mass", |b| {
        b.iter(|| Table::new(&d, Model::Linkage(&an.linkage), true).unwrap())
    });
    let table = Table::new(&d, Model::Linkage(&an.linkage), true).unwrap();
    g.bench_function("one take-off: rook linkage, every part's mass", |b| {
        b.iter(|| simulate(&d, &table, &Settings::of(&d)).unwrap())
    });
    // The rook with a 40 mm toe tips in its crouch: the hold for 45°.
    let text = synth::templates::template("rook").unwrap().replacen("toe = 54", "toe = 40", 1);
    let short = Design::from_toml_str(&text, "short").unwrap();
    let an = analyse(&short, &Options::default()).unwrap();
    let table = Table::new(&short, Model::Linkage(&an.linkage), true).unwrap();
    g.sample_size(20);
    g.bench_function("hold for 45°: short-toe rook linkage, every part's mass", |b| {
        b.iter(|| solve_delay(&short, &table, 45f64.to_radians()).unwrap())
    });
    g.finish();
}

fn loads(c: &mut Criterion) {
    // The pins' loads at every instant of the rook's massed take-off and landing (a
    // 24-unknown system an instant), as the analysis and each sweep point make them.
    let d = rook();
    let an = analyse(&d, &Options::default()).unwrap();
    let (jump, landing) = synth::pipeline::massed_runs(&d, &an.linkage);
    let (jump, landing) = (jump.unwrap(), landing.unwrap());
    let k = d.actuator.stop_stiffness_nm_per_rad;
    c.bench_function("loads: rook pins over the massed take-off and landing", |b| {
        b.iter(|| synth::loads::pin_loads(&d, &an.linkage, &jump.jump, Some(&landing), k).unwrap())
    });
}

fn files(c: &mut Criterion) {
    // Every output file of the rook's analysis, made and checked in memory (none
    // written): the fixed cost each run pays after its search and analysis.
    let an = analyse(&rook(), &Options::default()).unwrap();
    let mut g = c.benchmark_group("files");
    g.sample_size(30);
    g.bench_function("every output of the rook's analysis, made in memory", |b| {
        b.iter(|| black_box(synth::output_files(&an).unwrap()))
    });
    g.finish();
}

criterion_group!(
    benches,
    position_solves,
    one_fourbar,
    interference_check,
    end_to_end,
    sweep,
    jump,
    loads,
    files
);
criterion_main!(benches);
