use synth::design::Design;
use synth::jump::{Model, Settings, Table, simulate};
use synth::pipeline::{Options, analyse};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let d = Design::load(std::path::Path::new(&args[1])).unwrap();
    let delay: f64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(0.0);
    let an = match analyse(&d, &Options::default()) {
        Ok(a) => a,
        Err(e) => {
            let t = Table::new(&d, Model::Gear, false).unwrap();
            let j = simulate(&d, &t, &Settings::of(&d)).unwrap();
            println!(
                "gear only: {:?} {:.4} {:.3} stable {} {:?}",
                j.ending,
                j.speed_mps(),
                j.angle_deg(),
                j.dynamically_stable,
                j.contacts
            );
            let _ = e;
            return;
        }
    };
    for (name, model, massed) in [
        ("gear", Model::Gear, false),
        ("gear_massed", Model::Gear, true),
        ("linkage", Model::Linkage(&an.linkage), false),
        ("linkage_massed", Model::Linkage(&an.linkage), true),
    ] {
        let t0 = std::time::Instant::now();
        let table = Table::new(&d, model, massed).unwrap();
        let t1 = std::time::Instant::now();
        let mut s = Settings::of(&d);
        s.delay_s = delay;
        let j = match simulate(&d, &table, &s) {
            Ok(j) => j,
            Err(e) => {
                println!("{name}: {e}");
                continue;
            }
        };
        let t2 = std::time::Instant::now();
        println!(
            "{name}: {:?} v {:.4} angle {:.2} hip {:.2} t {:.4} tilt {:.3} stable {} fr {:.3} slips {} omega {:.3}  table {:.2}ms sim {:.2}ms samples {}",
            j.ending,
            j.speed_mps(),
            j.angle_deg(),
            j.hip_at_liftoff_rad.to_degrees(),
            j.liftoff_s,
            j.tilt_at_release_rad.to_degrees(),
            j.dynamically_stable,
            j.max_friction_ratio,
            j.slips,
            j.omega_radps,
            (t1 - t0).as_secs_f64() * 1e3,
            (t2 - t1).as_secs_f64() * 1e3,
            j.samples.len()
        );
        println!("   contacts {:?}", j.contacts);
        println!("   phases {:?}", j.phases);
        if std::env::var("COP").is_ok() && name == "gear" {
            cop(&d, &j);
        }
        if let Ok(f) = std::env::var("FORCES") {
            if name == "gear" {
                forces(&j, f.parse().unwrap());
            }
        }
    }
    println!(
        "toe-flat: gear {:?} linkage {:?}",
        an.takeoff.gear.map(|t| (t.v_plus_mps, t.angle_deg)),
        an.takeoff.linkage_massed.map(|t| (t.v_plus_mps, t.angle_deg))
    );
}
#[allow(dead_code)]
pub fn cop(d: &Design, j: &synth::jump::Jump) {
    for s in j.samples.iter().step_by(10) {
        let n = s.forces.heel_n + s.forces.tip_n;
        let x = (s.forces.heel_n * -d.segments.heel_m + s.forces.tip_n * d.segments.toe_m) / n;
        println!(
            "t {:.4} hip {:.1} n {:.2} t {:.2} cop {:.1}mm cg ({:.1},{:.1}) v ({:.3},{:.3}) tilt {:.3}",
            s.t_s,
            s.hip_rad.to_degrees(),
            n,
            s.forces.heel_t + s.forces.tip_t,
            x * 1e3,
            s.cg_m.x * 1e3,
            s.cg_m.y * 1e3,
            s.cg_v_mps.x,
            s.cg_v_mps.y,
            s.tilt_rad.to_degrees()
        );
    }
}
#[allow(dead_code)]
pub fn forces(j: &synth::jump::Jump, from: f64) {
    for s in j.samples.iter().filter(|s| s.t_s >= from) {
        println!(
            "t {:.4} hip {:.2} heel n {:.3} t {:.3} tip n {:.3} t {:.3} tilt {:.4}",
            s.t_s,
            s.hip_rad.to_degrees(),
            s.forces.heel_n,
            s.forces.heel_t,
            s.forces.tip_n,
            s.forces.tip_t,
            s.tilt_rad.to_degrees()
        );
    }
}
