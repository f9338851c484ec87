//! `--effort quick`: the shorter search for exploring. It must cost less than half the
//! full search's objective evaluations and stay close to the full search's legs on the
//! shipped templates: the same interference findings, and no joint more than 0.05°
//! worse (the promise the README makes of it).

use synth::design::Design;
use synth::pipeline::{Analysis, Options, analyse};
use synth::synthesis::{Effort, SearchSettings};

fn run(name: &str, effort: Effort) -> Analysis {
    let d = Design::from_toml_str(synth::templates::template(name).unwrap(), name).unwrap();
    analyse(&d, &Options::with_effort(effort)).unwrap()
}

fn evaluations(an: &Analysis) -> usize {
    an.outcomes.iter().map(|o| o.evaluations).sum()
}

#[test]
fn the_efforts_name_their_settings() {
    assert_eq!(Effort::of(&SearchSettings::default()), Some(Effort::Full));
    assert_eq!(Effort::of(&SearchSettings::quick()), Some(Effort::Quick));
    let own = SearchSettings { starts: 3, ..SearchSettings::default() };
    assert_eq!(Effort::of(&own), None);
}

#[test]
fn quick_costs_less_than_half_and_stays_close_on_the_templates() {
    for name in ["rook", "rook-initial"] {
        let (full, quick) = (run(name, Effort::Full), run(name, Effort::Quick));
        let (ef, eq) = (evaluations(&full), evaluations(&quick));
        println!("{name}: {eq} evaluations quick, {ef} full ({:.3})", eq as f64 / ef as f64);
        assert!(2 * eq < ef, "{name}: quick spent {eq} evaluations, full {ef}");
        assert_eq!(quick.search, SearchSettings::quick());
        assert_eq!(
            quick.interference.interference.len(),
            full.interference.interference.len(),
            "{name}: interference findings"
        );
        for (q, f) in quick.verification.joints.iter().zip(&full.verification.joints) {
            let joint = f.joint.name();
            let (q, f) = (q.worst_error_rad.to_degrees(), f.worst_error_rad.to_degrees());
            println!("  {joint}: quick {q:.4}°, full {f:.4}°");
            assert!(q <= f + 0.05, "{name}: a joint at {q:.4}° quick against {f:.4}° full");
        }
    }
}
