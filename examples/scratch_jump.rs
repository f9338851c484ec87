use synth::design::Design;
use synth::jump::{Model, Settings, Table, simulate};
use synth::pipeline::{Options, analyse};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let d = Design::load(std::path::Path::new(&args[1])).unwrap();
    let delay: f64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(0.0);
    let an = analyse(&d, &Options::default()).unwrap();
    for (name, model, massed) in [("gear", Model::Gear, false), ("gear_massed", Model::Gear, true), ("linkage", Model::Linkage(&an.linkage), false), ("linkage_massed", Model::Linkage(&an.linkage), true)] {
        let t0 = std::time::Instant::now();
        let table = Table::new(&d, model, massed).unwrap();
        let t1 = std::time::Instant::now();
        let mut s = Settings::of(&d);
        s.delay_s = delay;
        let j = simulate(&d, &table, &s).unwrap();
        let t2 = std::time::Instant::now();
        println!("{name}: {:?} v {:.4} angle {:.2} hip {:.2} t {:.4} tilt {:.3} stable {} fr {:.3} slips {} omega {:.3}  table {:.2}ms sim {:.2}ms samples {}",
            j.ending, j.speed_mps(), j.angle_deg(), j.hip_at_liftoff_rad.to_degrees(), j.liftoff_s, j.tilt_at_release_rad.to_degrees(), j.dynamically_stable, j.max_friction_ratio, j.slips, j.omega_radps,
            (t1-t0).as_secs_f64()*1e3, (t2-t1).as_secs_f64()*1e3, j.samples.len());
        println!("   contacts {:?}", j.contacts);
        println!("   phases {:?}", j.phases);
    }
    println!("toe-flat: gear {:?} linkage {:?}", an.takeoff.gear.map(|t| (t.v_plus_mps, t.angle_deg)), an.takeoff.linkage_massed.map(|t| (t.v_plus_mps, t.angle_deg)));
}
