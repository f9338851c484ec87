//! How far the default search's leg is from a search of the nine choices together:
//! `cargo run --release --example leg_polish DESIGN.toml [START.toml …]` synthesises the
//! design's `joints` leg, then polishes it with the leg-level search ([`refine`], the
//! worst joint error as its figure, every bound exact), and also polishes the legs the
//! START designs give (the same design at other bounds, say) when they keep the
//! design's bounds. It prints each leg's worst joint error, before and after.

use synth::design::{Design, Objective};
use synth::objective::refine;
use synth::pipeline::{Options, analyse};

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or_else(|| "templates/rook.toml".into());
    let load = |p: &str| {
        Design::from_toml_str(&std::fs::read_to_string(p).expect("a design file"), p)
            .expect("a usable design")
    };
    let d = load(&path);
    let opts = Options::default();
    let own = analyse(&d, &opts).expect("a leg").linkage.fourbars;
    let mut starts = vec![(path.clone(), own)];
    for p in args {
        let s = load(&p);
        starts.push((p.clone(), analyse(&s, &opts).expect("a leg").linkage.fourbars));
    }
    for (name, start) in starts {
        let t = std::time::Instant::now();
        let r = refine(
            &d,
            &start,
            &start,
            Objective::Joints,
            &opts.refine,
            opts.samples,
            opts.interference_tolerance_m,
        );
        println!(
            "{name}: worst joint error {:?} -> {:?} deg (adopted {}, {} evaluations, {:.2} s; binding {:?})",
            r.figure_before,
            r.figure_after,
            r.adopted,
            r.evaluations,
            t.elapsed().as_secs_f64(),
            r.binding
        );
    }
}
