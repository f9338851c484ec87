//! Interference over the whole stroke (docs/synthesis.md#interference), against hand constructions.

use nalgebra::Point2;
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query;
use parry2d_f64::shape::Capsule;
use proptest::prelude::*;
use synth::design::Design;
use synth::interference::{Layout, LegGeometry, check_stroke, distance_capsule_capsule, search_geometry};
use synth::kinematics::FourBarPins;
use synth::kinematics::{Directions, LegPose};
use synth::pipeline::{Options, analyse};
use synth::templates::template;

fn rook_with(extra: &str, replace: &[(&str, &str)]) -> Design {
    let mut t = template("rook").unwrap().to_string();
    for (a, b) in replace {
        assert!(t.contains(a), "{a}");
        t = t.replace(a, b);
    }
    t.push_str(extra);
    Design::from_toml_str(&t, "t.toml").unwrap()
}

/// The whole-stroke check with the leg on the gear line and the four-bars `made`; the
/// interference between two named parts, if any.
fn finding_on_gear_line(
    d: &Design,
    made: [Option<synth::synthesis::Synthesised>; 3],
    a: &str,
    b: &str,
) -> Option<synth::interference::Finding> {
    let layout = Layout::new(d, made.map(|m| m.is_some()));
    let chk = check_stroke(
        &layout,
        d.gear.crouch.hip_rad,
        d.gear.extended.hip_rad,
        &|h| search_geometry(d, &made, h),
        0.02e-3,
    );
    chk.interference.into_iter().find(|f| f.parts == [a.to_string(), b.to_string()])
}

#[test]
fn capsule_distance_is_analytic() {
    // Two parallel capsules of radius 3 mm, centre lines 20 mm apart: 14 mm.
    let a = Capsule::new(Vector::new(0.0, 0.0), Vector::new(0.05, 0.0), 0.003);
    let b = Capsule::new(Vector::new(0.01, 0.02), Vector::new(0.04, 0.02), 0.003);
    assert!((distance_capsule_capsule(&a, &b) * 1e3 - 14.0).abs() < 1e-9);
    // End to end along a line: 0.1 − 0.05 − 2·0.003 = 44 mm.
    let c = Capsule::new(Vector::new(0.1, 0.0), Vector::new(0.2, 0.0), 0.003);
    assert!((distance_capsule_capsule(&a, &c) * 1e3 - 44.0).abs() < 1e-9);
    // Corner to corner: √(30² + 40²) − 6 = 44 mm.
    let d = Capsule::new(Vector::new(0.08, 0.04), Vector::new(0.1, 0.06), 0.003);
    assert!((distance_capsule_capsule(&a, &d) * 1e3 - 44.0).abs() < 1e-9);
}

#[test]
fn crossing_capsules_are_apart_by_minus_the_radii_and_the_shorter_way_out() {
    // Two capsules of radius 3 mm crossing as a plus sign, arms 20 and 8 mm from the
    // crossing: the least translation that parts the centre lines moves the shorter arm
    // out past the other's line, 8 mm, so the signed distance is −(3 + 3 + 8) mm.
    let a = Capsule::new(Vector::new(-0.02, 0.0), Vector::new(0.02, 0.0), 0.003);
    let b = Capsule::new(Vector::new(0.0, -0.008), Vector::new(0.0, 0.008), 0.003);
    assert!((distance_capsule_capsule(&a, &b) * 1e3 + 14.0).abs() < 1e-12);
    // Crossed off-centre (a T whose stem pokes 2 mm through the bar): out by 2 mm.
    let c = Capsule::new(Vector::new(0.005, -0.002), Vector::new(0.005, 0.03), 0.003);
    assert!((distance_capsule_capsule(&a, &c) * 1e3 + 8.0).abs() < 1e-12);
    // Overlapping along one line: out by nothing, −6 mm.
    let d = Capsule::new(Vector::new(0.01, 0.0), Vector::new(0.05, 0.0), 0.003);
    assert!((distance_capsule_capsule(&a, &d) * 1e3 + 6.0).abs() < 1e-12);
}

/// The kernel against parry2d: its contact query on the capsules (GJK, to about 1e-9 m at
/// these sizes where they are apart; EPA where they overlap, to about 1e-7 m), and, where
/// the centre lines are apart, its closed-form distance of the two segments less the
/// radii, to rounding.
fn agrees_with_parry(a: &Capsule, b: &Capsule) -> Result<(), String> {
    let id = Pose::IDENTITY;
    let kernel = distance_capsule_capsule(a, b);
    let parry = query::contact(&id, a, &id, b, 1.0).unwrap().unwrap().dist;
    let within = if parry < 0.0 { 1e-6 } else { 1e-8 };
    if (kernel - parry).abs() >= within {
        return Err(format!("{kernel} against parry's contact {parry}"));
    }
    let lines = query::distance(&id, &a.segment, &id, &b.segment).unwrap().distance;
    // (Lines that cross or touch are 0 apart, to rounding: those are parry's contact's.)
    if lines > 1e-9 && (kernel - (lines - a.radius - b.radius)).abs() > 1e-12 {
        return Err(format!("{kernel} against parry's segment distance {lines} less the radii"));
    }
    Ok(())
}

proptest! {
    /// The closed-form kernel and parry2d agree ([`agrees_with_parry`]).
    #[test]
    fn kernel_agrees_with_parry(p in prop::array::uniform8(-0.1f64..0.1), r in 0.001f64..0.01) {
        let a = Capsule::new(Vector::new(p[0], p[1]), Vector::new(p[2], p[3]), r);
        let b = Capsule::new(Vector::new(p[4], p[5]), Vector::new(p[6], p[7]), r);
        prop_assert!(agrees_with_parry(&a, &b).is_ok(), "{:?}", agrees_with_parry(&a, &b));
    }
}

#[test]
fn overlapping_capsules_whose_lines_are_apart_are_apart_by_the_lines_less_the_radii() {
    // A case the property test once drew, where parry's contact query (EPA, the capsules
    // overlapping) is 1.2e-7 m off: -0.0098196369 m. Its centre lines do not cross; their
    // distance, in rational arithmetic over the inputs' exact binary values (the Minkowski
    // difference of the two segments is a parallelogram, the origin outside it, and the
    // distance is the origin's to its nearest edge), is 0.003647531504793599 m, so the
    // signed distance is that less 2 r: -0.009819756024004687 m.
    let p = [
        0.09786700102610656,
        0.07529420504364367,
        0.08839478275387981,
        0.013134900417344969,
        -0.044375094382756025,
        0.08621882715480421,
        0.08620482938777389,
        0.010217951612044605,
    ];
    let r = 0.006733643764399143;
    let a = Capsule::new(Vector::new(p[0], p[1]), Vector::new(p[2], p[3]), r);
    let b = Capsule::new(Vector::new(p[4], p[5]), Vector::new(p[6], p[7]), r);
    assert!((distance_capsule_capsule(&a, &b) + 0.009819756024004687).abs() < 1e-15);
    agrees_with_parry(&a, &b).unwrap();
}

#[test]
fn foot_dipping_to_the_ground_is_caught_where_it_starts() {
    // Crouch Tmt 178°: the foot lies nearly flat behind the Tmt joint. Beyond the one
    // link width (6 mm) exempt at the pin, its lowest point is 6·sin δ_foot above the
    // Tmt axis, so it is within the 1 mm clearance while sin θ_tmt < 1/6, i.e. for
    // θ_tmt > 180° − asin(1/6) = 170.406°. On the gear line θ_tmt = 178 + R(h − 164),
    // R = (110 − 178)/(54 − 164).
    let d = rook_with("", &[("tmt = 160", "tmt = 178")]);
    let f = finding_on_gear_line(&d, [None; 3], "foot", "ground").expect("foot × ground");
    let theta_end = 180.0 - (1.0f64 / 6.0).asin().to_degrees();
    let r = (110.0 - 178.0) / (54.0 - 164.0);
    let hip_end = 164.0 + (theta_end - 178.0) / r;
    assert!((f.hip_from_rad.to_degrees() - 164.0).abs() < 1e-9);
    assert!((f.hip_to_rad.to_degrees() - hip_end).abs() < 0.5, "{} vs {hip_end}", f.hip_to_rad.to_degrees());
    // Depth at the crouch: clearance − 6·sin 178° mm.
    assert!((f.depth_m * 1e3 - (1.0 - 6.0 * 178f64.to_radians().sin())).abs() < 1e-6);
}

/// A hand-made scene: the leg's joints far apart, the `knee` coupler a 1 mm link that
/// sweeps along x at 10 m per radian of hip, the `tmt` coupler an upright link at x = 50 mm.
fn fast_scene(h: f64, h0: f64) -> LegGeometry {
    let p = |x: f64, y: f64| Point2::new(x, y);
    let leg = LegPose {
        dir: Directions { foot_rad: 1.5, shin_rad: 1.5, thigh_rad: 1.5, body_rad: 1.5 },
        toe_tip: p(0.054, 0.0),
        tmt: p(0.0, 0.0),
        ankle: p(0.0, 0.5),
        knee: p(0.0, 1.0),
        hip: p(0.0, 1.5),
        cg: p(0.0, 2.0),
    };
    let x = 10.0 * (h - h0);
    let knee = FourBarPins { o_in: p(-1.0, 1.5), o_out: p(-1.0, 1.0), a: p(x, 0.3), b: p(x + 0.001, 0.3) };
    let tmt = FourBarPins { o_in: p(1.0, 0.5), o_out: p(1.0, 0.0), a: p(0.05, 0.25), b: p(0.05, 0.35) };
    // Horns far away: the in/out horns run from the far pivots to the pins; keep them
    // clear of each other by the geometry above (they are checked too).
    LegGeometry { leg, fourbars: [Some(knee), None, Some(tmt)], heel_m: 0.0, hip_rad: h }
}

#[test]
fn a_thin_fast_part_between_samples_is_caught() {
    let d = rook_with("", &[]);
    let layout = Layout::new(&d, [true, false, true]);
    let (from, to) = (d.gear.crouch.hip_rad, d.gear.extended.hip_rad);
    // Put the crossing halfway between two of 200 even samples.
    let dh = (to - from) / 200.0;
    let h0 = from + 100.5 * dh - 0.05 / 10.0;
    let geom = |h: f64| Some(fast_scene(h, h0));
    // A 200-sample check sees nothing: the coupler jumps 96 mm between samples.
    let i = layout.index_of("knee_coupler").unwrap();
    let j = layout.index_of("tmt_coupler").unwrap();
    assert!(layout.pairs.contains(&(i, j)));
    let naive_min = (0..=200)
        .map(|k| {
            let g = fast_scene(from + dh * k as f64, h0);
            let (a, b) = (g.fourbars[0].unwrap(), g.fourbars[2].unwrap());
            let ca = Capsule::new(Vector::new(a.a.x, a.a.y), Vector::new(a.b.x, a.b.y), 0.003);
            let cb = Capsule::new(Vector::new(b.a.x, b.a.y), Vector::new(b.b.x, b.b.y), 0.003);
            distance_capsule_capsule(&ca, &cb)
        })
        .fold(f64::INFINITY, f64::min);
    assert!(naive_min > 0.04, "the scene must fool a sampled check: {naive_min}");
    let chk = check_stroke(&layout, from, to, &geom, 0.02e-3);
    let f = chk
        .interference
        .iter()
        .find(|f| f.parts == ["knee_coupler".to_string(), "tmt_coupler".to_string()])
        .expect("caught");
    // Overlap while |x − 50 mm| < 0.5 + 7 mm of coupler half-length and widths: around h0 + 5 mm / (10 m/rad).
    let centre = h0 + 0.05 / 10.0;
    assert!((0.5 * (f.hip_from_rad + f.hip_to_rad) - centre).abs() < 0.5f64.to_radians());
    assert!(f.depth_m > 0.005);

    // Moving the tmt four-bar to a layer of its own removes the collision.
    let d2 = rook_with("\n[linkage.tmt]\nlayer = 2\n", &[]);
    let layout2 = Layout::new(&d2, [true, false, true]);
    let chk2 = check_stroke(&layout2, from, to, &geom, 0.02e-3);
    assert!(!chk2.interference.iter().any(|f| f.parts[0] == "knee_coupler" && f.parts[1] == "tmt_coupler"));
}

#[test]
fn the_unconstrained_search_is_built_clear_by_the_plate_stack() {
    // With interference left out of the search (docs/synthesis.md#interference), the
    // rook's best four-bars may run into each other in the search's layers (knee and tmt
    // share +1); the plate stack then builds them clear of each other in more layers.
    // Whatever the stack cannot part stays a finding, and it can only be against the
    // ground (the search that left out interference once gave an ankle four-bar that
    // dipped 74 mm below it; its search now finds the mirror optimum, above the ground,
    // and that leg passes). Measured: this leg took 5 layers until the search's
    // coarse runs merged in their basins; its tmt four-bar is now the other optimum of the
    // same error (0.796068°), whose coupler clears the knee's, in 3 layers as the
    // constrained leg does. Both are the four-bars' own legs (`paired = false`): the
    // candidate sets check their legs whole and keep the clean one, interference in the
    // search or not.
    let own = ("max_error = 4.0", "max_error = 4.0\npaired = false");
    let d = rook_with("", &[("max_error = 4.0", "max_error = 4.0\ninterference = false\npaired = false")]);
    let free = analyse(&d, &Options::default()).unwrap();
    let constrained = analyse(&rook_with("", &[own]), &Options::default()).unwrap();
    assert!(free.stack.solved && constrained.stack.solved);
    let f = &free.interference.interference;
    assert!(f.iter().all(|f| f.parts[1] == "ground"), "{f:?}");
    assert!(constrained.interference.interference.is_empty() && constrained.passed());
    assert_eq!((free.stack.layer_count(), constrained.stack.layer_count()), (3, 3));
}

#[test]
fn a_toe_horn_hanging_below_the_ground_is_caught() {
    // A tmt four-bar built by hand with its output horn (rigid with the toe) pointing
    // straight down at the crouch: in the four-bar frame (x from ankle toward Tmt, at
    // δ_foot + 180° = 340° in the leg frame) that is ψ₁ = −90° − 340° ≡ −70°.
    use synth::kinematics::FourBarName;
    use synth::synthesis::{Choice, construct};
    let d = rook_with("", &[]);
    let task = FourBarName::Tmt.task(&d.segments, &d.gear);
    let s = (0..36 * 400)
        .filter_map(|k| {
            let phi1_rad = (k / 400) as f64 * 10f64.to_radians();
            construct(&task, &Choice { a_m: 0.03, phi1_rad, t_m: -0.2 + 1e-3 * (k % 400) as f64 })
        })
        .filter(|s| s.fourbar.b_m > 0.02 && !s.branch_defect)
        .min_by(|x, y| {
            let e = |s: &synth::synthesis::Synthesised| (s.psi1_rad.to_degrees() + 70.0).abs();
            e(x).total_cmp(&e(y))
        })
        .unwrap();
    assert!((s.psi1_rad.to_degrees() + 70.0).abs() < 2.0, "{}", s.psi1_rad.to_degrees());
    let f = finding_on_gear_line(&d, [None, None, Some(s)], "tmt_out_horn", "ground")
        .expect("the hanging horn is caught");
    // The horn is rigid with the toe: it hangs the whole stroke, b − 6 mm deep at least.
    assert!(
        (f.hip_from_rad - d.gear.crouch.hip_rad).abs() < 1e-9
            && (f.hip_to_rad - d.gear.extended.hip_rad).abs() < 1e-9
    );
    assert!(
        f.depth_m > s.fourbar.b_m * 0.9 - 0.006,
        "{} b {} psi1 {}",
        f.depth_m,
        s.fourbar.b_m,
        s.psi1_rad.to_degrees()
    );
}

#[test]
fn rook_template_passes_interference() {
    let d = rook_with("", &[]);
    let an = analyse(&d, &Options::default()).unwrap();
    assert!(an.interference.interference.is_empty(), "{:?}", an.interference.interference);
    assert!(an.passed(), "{:?}", an.failures());
    // Every checked pair keeps the clearance.
    for c in &an.interference.clearances {
        assert!(c.min_m >= d.fabrication.clearance_m, "{c:?}");
    }
}

/// `pairs_within` is the plate stack's question of `check_stroke`, asked cheaply: which
/// pairs of parts, all in one layer, come within a bound. Held to `check_stroke` itself
/// (the reference: every pair walked to the end and refined) on both templates' legs, at
/// the stack's bound and at bounds that cut through the pairs' clearances, and shown to
/// place the leg fewer times where parts overlap.
#[test]
fn pairs_within_decides_every_pair_as_the_whole_stroke_check() {
    for name in ["rook", "rook-initial"] {
        let d = Design::from_toml_str(template(name).unwrap(), "t.toml").unwrap();
        let an = analyse(&d, &Options::default()).unwrap();
        let l = &an.linkage;
        let parts = synth::parts::Parts::for_linkage(&d, l.link_lengths());
        let layout = Layout::every_pair(&d, &parts);
        let (from, to) = (d.gear.crouch.hip_rad, d.gear.extended.hip_rad);
        let g = |h| synth::interference::linkage_geometry(l, h);
        let tol = Options::default().interference_tolerance_m;
        let whole = check_stroke(&layout, from, to, &g, tol);
        let mut mins: Vec<f64> = whole.clearances.iter().map(|c| c.min_m).collect();
        mins.sort_by(f64::total_cmp);
        // The stack's bound, and bounds between the pairs' clearances (midway between
        // neighbours, so that no pair sits within the grid's accuracy of the bound).
        let mut bounds = vec![d.fabrication.clearance_m + tol];
        for w in mins.windows(2).filter(|w| w[1] - w[0] > 0.2e-3 && w[0] > d.fabrication.clearance_m) {
            bounds.push(0.5 * (w[0] + w[1]));
        }
        assert!(bounds.len() > 5, "{name}: {} bounds", bounds.len());
        for &within in &bounds {
            let fast = synth::interference::pairs_within(&layout, from, to, &g, within, tol);
            assert!(fast.interference.is_empty());
            assert_eq!(fast.clearances.len(), whole.clearances.len());
            for (a, b) in fast.clearances.iter().zip(&whole.clearances) {
                assert_eq!(a.parts, b.parts);
                assert_eq!(a.min_m < within, b.min_m < within, "{name} {:?} at {within}", a.parts);
            }
            assert!(fast.placements < whole.placements, "{} vs {}", fast.placements, whole.placements);
        }
        // The parts in one layer overlap (horns over their bars): most of the walk's
        // placements were spent following the overlaps.
        let at_stack = synth::interference::pairs_within(&layout, from, to, &g, bounds[0], tol);
        assert!(
            at_stack.placements * 4 < whole.placements,
            "{} vs {}",
            at_stack.placements,
            whole.placements
        );
    }
}

/// The leg-level search's penalty skips the pairs (and the parts over the ground) whose
/// bounding circles are further apart than the clearance. Held to the same penalty with
/// a margin of a metre, where no pair is skipped (every part of the leg is within a
/// metre of every other and of the ground): a pair's intrusion at a margin m is its
/// intrusion at 1 m less (1 m − m), or nothing. On both templates' legs over the stroke,
/// with the body's outline (a box and an ellipse) in the four-bars' layer, at margins up
/// to 20 mm, so that the outline's pairs and the ground's rows intrude at some hips.
#[test]
fn the_penalty_skips_only_pairs_that_cannot_intrude() {
    for name in ["rook", "rook-initial"] {
        let base = Design::from_toml_str(template(name).unwrap(), "t.toml").unwrap();
        let l = analyse(&base, &Options::default()).unwrap().linkage;
        for shape in ["box", "ellipse"] {
            let text = format!(
                "{}\n[body]\nshape = \"{shape}\"\nlength = 100\nheight = 50\nlayer = 1\n",
                template(name).unwrap()
            );
            let d = Design::from_toml_str(&text, "t.toml").unwrap();
            let layout = Layout::new(&d, [true; 3]);
            let (from, to) = (d.gear.crouch.hip_rad, d.gear.extended.hip_rad);
            let (mut far, mut near) = (Vec::new(), Vec::new());
            let (mut intruding, mut skipped) = (0, 0);
            for k in 0..=40 {
                let g =
                    synth::interference::linkage_geometry(&l, from + (to - from) * k as f64 / 40.0).unwrap();
                layout.intrusion_parts(&g, 1.0, &mut far).unwrap();
                for margin_m in [0.0, 0.3e-3, 2e-3, 20e-3] {
                    layout.intrusion_parts(&g, margin_m, &mut near).unwrap();
                    assert_eq!(near.len(), far.len());
                    for (p, (n, f)) in near.iter().zip(&far).enumerate() {
                        assert!(*f > 0.0, "{name}: pair {p} further than a metre");
                        let expected = (f - (1.0 - margin_m)).max(0.0);
                        assert!(
                            (n - expected).abs() < 1e-12,
                            "{name} {shape} pair {p} at {margin_m}: {n} vs {expected}"
                        );
                        if expected > 0.0 {
                            intruding += 1;
                        } else {
                            skipped += 1;
                        }
                    }
                }
            }
            assert!(intruding > 100 && skipped > 100, "{name} {shape}: {intruding} intruding, {skipped} not");
        }
    }
}
