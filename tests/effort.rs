//! `--effort quick`: the shorter search for exploring. It must cost less than 3/5 of the
//! full search's objective evaluations and stay close to the full search's legs on the
//! shipped templates: the same interference findings, and no joint more than 0.05°
//! worse (docs/studies.md gives what it measures). On a leg-level objective, its leg-level
//! search must cost at most a third of the full one's evaluations, for a figure within
//! 1 % of the full search's.

use synth::design::{Design, Objective};
use synth::objective::RefineSettings;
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
fn quick_costs_less_than_three_fifths_and_stays_close_on_the_templates() {
    for name in ["rook", "rook-initial"] {
        let (full, quick) = (run(name, Effort::Full), run(name, Effort::Quick));
        let (ef, eq) = (evaluations(&full), evaluations(&quick));
        println!("{name}: {eq} evaluations quick, {ef} full ({:.3})", eq as f64 / ef as f64);
        assert!(5 * eq < 3 * ef, "{name}: quick spent {eq} evaluations, full {ef}");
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

#[test]
fn quick_searches_a_leg_level_objective_at_a_third_of_the_evaluations() {
    // The rook with `objective = "body"` (its Cg path and body pitch): the same
    // design through both efforts.
    let mut d = Design::from_toml_str(synth::templates::template("rook").unwrap(), "rook").unwrap();
    d.linkage.objective = Objective::Body;
    let (full, quick) = (
        analyse(&d, &Options::with_effort(Effort::Full)).unwrap(),
        analyse(&d, &Options::with_effort(Effort::Quick)).unwrap(),
    );
    assert_eq!(Options::with_effort(Effort::Quick).refine, RefineSettings::quick());
    assert_eq!(Options::with_effort(Effort::Full).refine, RefineSettings::default());
    let (rf, rq) = (full.refined.as_ref().unwrap(), quick.refined.as_ref().unwrap());
    println!("body: {} evaluations quick, {} full", rq.evaluations, rf.evaluations);
    assert!(3 * rq.evaluations <= rf.evaluations, "quick {} against full {}", rq.evaluations, rf.evaluations);
    assert!(rf.adopted && rq.adopted, "full {:?}, quick {:?}", rf.rejected, rq.rejected);
    let (ff, fq) = (rf.figure_after.unwrap(), rq.figure_after.unwrap());
    println!("body figure: quick {fq:.4}, full {ff:.4}, joints leg {:?}", rq.figure_before);
    assert!(fq <= ff * 1.01, "quick's figure {fq} against full's {ff}");
    assert!(fq < rq.figure_before.unwrap(), "quick's leg is no better than its joints leg");
    assert_eq!(quick.passed(), full.passed());
}
