//! `synth sweep --warm`: a point is never worse than the same design run alone, the
//! result does not depend on the threads, and along the bounds the leg never gets
//! worse as they loosen.

use synth::pipeline::{LegRank, Options};
use synth::sweep::{Execution, Point, Study, Vary, run};

const ROOK: &str = include_str!("../templates/rook.toml");
const ROOK_INITIAL: &str = include_str!("../templates/rook-initial.toml");

fn sweep(text: &str, vary: &[&str], how: Execution) -> Vec<Point> {
    let vary: Vec<Vary> = vary.iter().map(|v| Vary::parse(v).unwrap()).collect();
    let study = Study::new(&vary, None).unwrap();
    run(text, "design.toml", &study, &Options::default(), how, &|_, _| {}).unwrap().0
}

fn rank(p: &Point) -> LegRank {
    p.rank.unwrap_or_else(|| panic!("point {:?} has no leg: {:?}", p.values, p.result))
}

fn worst_deg(p: &Point) -> f64 {
    rank(p).worst_joint_error_rad.to_degrees()
}

/// Every warm point's leg ranks at least as well as the same point's leg alone.
fn assert_never_worse(name: &str, alone: &[Point], warm: &[Point]) {
    for (a, w) in alone.iter().zip(warm) {
        assert_eq!(a.values, w.values);
        let (ra, rw) = (rank(a), rank(w));
        assert!(!ra.better_than(&rw, 0.0), "{name} {:?}: alone {ra:?}, warm {rw:?}", a.values);
    }
}

const WARM: Execution = Execution { shard: None, jobs: None, warm: true };

/// The bounds grid: max_link 1.2, 1.8, 2.4, 3 (looser along the key) × min_transmission
/// 35, 40, 45, 50° (tighter along it).
const BOUNDS: [&str; 2] = ["linkage.max_link=1.2:3:4", "linkage.min_transmission=35:50:4"];

#[test]
fn warm_sweeps_of_the_bounds_are_monotonic_and_never_worse_than_alone() {
    for (name, text) in [("rook", ROOK), ("rook-initial", ROOK_INITIAL)] {
        let alone = sweep(text, &BOUNDS, Execution::default());
        let warm = sweep(text, &BOUNDS, WARM);
        assert_eq!(alone.len(), 16);
        assert_never_worse(name, &alone, &warm);
        // Row-major, min_transmission fastest: (i, j) is point 4 i + j.
        let at = |i: usize, j: usize| &warm[4 * i + j];
        for i in 0..4 {
            for j in 0..4 {
                // A larger max_link, or a smaller min_transmission, is the looser problem.
                let mut looser = vec![];
                if i + 1 < 4 {
                    looser.push(at(i + 1, j));
                }
                if j > 0 {
                    looser.push(at(i, j - 1));
                }
                for l in looser {
                    let (t, lr) = (rank(at(i, j)), rank(l));
                    assert!(
                        !t.better_than(&lr, 0.0),
                        "{name}: {:?} {t:?} beats the looser {:?} {lr:?}",
                        at(i, j).values,
                        l.values
                    );
                    // Where both legs are sound, the monotony is the joint error's itself.
                    if t.interferences == 0
                        && t.within_limits()
                        && lr.interferences == 0
                        && lr.within_limits()
                    {
                        assert!(lr.worst_joint_error_rad <= t.worst_joint_error_rad);
                    }
                }
            }
        }
    }
}

#[test]
fn the_rook_at_45_degrees_no_longer_gets_worse_with_more_room() {
    // The rook at min_transmission 45° alone, each four-bar's own best (`paired =
    // false`): 4.2551° at max_link 1.2, 6.747° at 1.5, 5.599° at 1.8, measured. The knee's
    // and the ankle's four-bars each have mirror optima of one error (4.2551208° at 1.2),
    // and which of them ranks first is luck: their errors cancel in the ankle joint (at
    // 1.2 now, the knee's optimum with φ₁ = −156.8°: the ankle joint 0.356°) or add (at 1.5
    // and 1.8; at 1.2 too before the polish kept to the rules from a start that meets
    // them, when the knee's other optimum, φ₁ = 46.8°, ranked first and the ankle joint
    // took 8.501°). The sweep alone: 4.255, 6.747, 5.599, 4.787, 4.182, 3.713, 3.339°,
    // which the warm rounds must repair.
    let text = ROOK.replace("min_transmission = 40", "min_transmission = 45").replacen(
        "[linkage]",
        "[linkage]\npaired = false",
        1,
    );
    let vary = ["linkage.max_link=1.2:3:7"];
    let alone = sweep(&text, &vary, Execution::default());
    let a: Vec<f64> = alone.iter().map(worst_deg).collect();
    assert!(
        (a[0] - 4.2551).abs() < 5e-4 && (a[1] - 6.747).abs() < 5e-4 && (a[2] - 5.599).abs() < 5e-4,
        "{a:?}"
    );
    let warm = sweep(&text, &vary, WARM);
    assert_never_worse("rook μ 45", &alone, &warm);
    let w: Vec<f64> = warm.iter().map(worst_deg).collect();
    for k in 1..w.len() {
        assert!(w[k] <= w[k - 1], "{w:?}");
    }
    assert!(w[2] <= a[0], "{w:?}");
    // Serial and parallel rounds give the same sweep, to the bit.
    let serial = sweep(&text, &vary, Execution { jobs: Some(1), ..WARM });
    assert_eq!(serial, warm);
}

#[test]
fn warm_starts_along_a_posture_search_from_the_neighbours_and_are_never_worse() {
    // A key that changes the mechanism problem (the gear model): a neighbour's leg is
    // only a start for a local search here. The rook's extended knee at 30°, 35°, 40°:
    // searched from their neighbours' legs they must not get worse, and at least one
    // must get better (the local search did its work: measured, 40° from 3.41° alone to
    // 1.70° warm). (Alone, 30° and 35° met in the search's layers; the plate stack now
    // builds them clear, in layers of their own.)
    // Each four-bar's own best (`paired = false`): the candidate sets' leg alone is
    // already the one the warm start finds here.
    let vary = ["postures.extended.knee=30:40:3"];
    let own = ROOK.replacen("[linkage]", "[linkage]\npaired = false", 1);
    let alone = sweep(&own, &vary, Execution::default());
    let warm = sweep(&own, &vary, WARM);
    assert_never_worse("rook", &alone, &warm);
    assert!(alone.iter().zip(&warm).any(|(a, w)| rank(w).better_than(&rank(a), 0.0)));
}

#[test]
fn warm_refuses_what_it_cannot_do() {
    let shard = Execution { shard: Some(synth::sweep::Shard { k: 1, n: 2 }), ..WARM };
    let vary: Vec<Vary> = vec![Vary::parse("segments.foot=64:72:3").unwrap()];
    let grid = Study::new(&vary, None).unwrap();
    let e = run(ROOK, "rook.toml", &grid, &Options::default(), shard, &|_, _| {}).unwrap_err();
    assert!(e.to_string().contains("--warm needs the whole study"), "{e}");
    let sample = Study::new(&[Vary::parse("segments.foot=64:72").unwrap()], Some((4, 1))).unwrap();
    let e = run(ROOK, "rook.toml", &sample, &Options::default(), WARM, &|_, _| {}).unwrap_err();
    assert!(e.to_string().contains("--warm needs a grid"), "{e}");
    let takeoff = ROOK.replacen("[linkage]", "[linkage]\nobjective = \"takeoff\"", 1);
    let e = run(&takeoff, "rook.toml", &grid, &Options::default(), WARM, &|_, _| {}).unwrap_err();
    assert!(e.to_string().contains("objective = \"joints\""), "{e}");
}
