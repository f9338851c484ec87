//! Property tests of the parser and the geometry.

use proptest::prelude::*;
use synth::design::Design;
use synth::fourbar::{Branch, FourBar};
use synth::kinematics::Joint;
use synth::numeric::wrap_pi;
use synth::pipeline::{Options, analyse};
use synth::synthesis::SearchSettings;

const ROOK: &str = include_str!("../templates/rook.toml");

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Any text: a design or an error, never a panic.
    #[test]
    fn parser_never_panics_on_text(s in "\\PC{0,400}") {
        let _ = Design::from_toml_str(&s, "fuzz.toml");
    }

    /// The template with one number replaced by anything numeric-looking.
    #[test]
    fn parser_never_panics_on_mutated_numbers(idx in 0usize..40, v in prop_oneof![
        Just("nan".to_string()), Just("-inf".to_string()), Just("0".to_string()), Just("-0.0".to_string()),
        Just("1e308".to_string()), Just("\"x\"".to_string()), Just("[1, 2]".to_string()), Just("{}".to_string()),
        any::<f64>().prop_map(|x| format!("{x:?}")), any::<i64>().prop_map(|x| x.to_string()),
    ]) {
        let re: Vec<(usize, usize)> = number_spans(ROOK);
        let (a, b) = re[idx % re.len()];
        let text = format!("{}{}{}", &ROOK[..a], v, &ROOK[b..]);
        match Design::from_toml_str(&text, "m.toml") {
            Ok(d) => prop_assert!(d.segments.toe_m > 0.0),
            Err(e) => prop_assert!(e.to_string().starts_with("m.toml")),
        }
    }

    /// Closed-form positions close the loop and the velocity ratio matches a finite difference.
    #[test]
    fn fourbar_closes_and_ratio_matches(a in 0.01f64..0.2, b in 0.01f64..0.2, c in 0.01f64..0.2,
                                        d in 0.02f64..0.2, phi in -3.1f64..3.1, plus in any::<bool>()) {
        let f = FourBar { a_m: a, b_m: b, c_m: c, d_m: d };
        let br = if plus { Branch::Plus } else { Branch::Minus };
        if let Some(p) = f.solve(phi, br) {
            prop_assert!(((p.b_pin - p.a_pin).norm() - c).abs() < 1e-12);
            prop_assert!(((p.b_pin - f.o_out()).norm() - b).abs() < 1e-12);
            let mu = p.mu_rad;
            // Far from a toggle, the analytic ratio is the derivative of the position.
            if mu > 0.2 && mu < std::f64::consts::PI - 0.2 {
                let h = 1e-7;
                if let (Some(p1), Some(p0)) = (f.output_angle(phi + h, br), f.output_angle(phi - h, br)) {
                    let fd = wrap_pi(p1 - p0) / (2.0 * h);
                    let r = f.ratio_at(&p).unwrap();
                    prop_assert!((fd - r).abs() < 1e-5 * (1.0 + r.abs()), "{fd} vs {r}");
                }
            }
        }
    }
}

fn number_spans(t: &str) -> Vec<(usize, usize)> {
    let b = t.as_bytes();
    let mut v = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'#' {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i].is_ascii_digit() && i > 0 && (b[i - 1] == b' ' || b[i - 1] == b'=') {
            let s = i;
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                i += 1;
            }
            v.push((s, i));
        } else {
            i += 1;
        }
    }
    v
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Every synthesised four-bar of a random valid design is exact at the crouch and
    /// extended postures on the branch it is tracked on.
    #[test]
    fn leg_is_exact_at_crouch_and_extended(
        foot in 50.0f64..90.0, shin in 80.0f64..120.0, thigh in 40.0f64..70.0,
        hip_c in 150.0f64..170.0, hip_stroke in 40.0f64..110.0,
        rk in 0.5f64..2.0, ra in 0.5f64..2.0, rt in 0.3f64..1.5,
    ) {
        let text = format!(
            "name = \"p\"\n[segments]\ntoe = 54\nfoot = {foot}\nshin = {shin}\nthigh = {thigh}\nhip_cg = 75\n\
             [postures]\ncrouch = {{ hip = {hip_c}, knee = 150, ankle = 140, tmt = 160 }}\n\
             [gear]\nratios = {{ knee = {rk}, ankle = {ra}, tmt = {rt} }}\nhip_extended = {}\n\
             [mass]\nbody = 500\nleg = 50\nbody_inertia = 0.001125\n[linkage]\nmax_link = 3\ninterference = false\n",
            hip_c - hip_stroke
        );
        let d = Design::from_toml_str(&text, "p.toml").unwrap();
        let opts = Options {
            search: SearchSettings { grid: [4, 12, 8], starts: 3, ..SearchSettings::default() },
            samples: 200,
            ..Options::default()
        };
        let an = analyse(&d, &opts).unwrap();
        prop_assume!(an.linkage.fourbars.iter().all(|s| !s.branch_defect));
        for target in [d.gear.crouch, d.gear.extended] {
            let st = an.linkage.solve(target.hip_rad);
            prop_assume!(st.is_some());
            let st = st.unwrap();
            for j in Joint::DRIVEN {
                prop_assert!((st.posture.get(j) - target.get(j)).abs() <= 1e-9, "{j:?}: {} vs {}", st.posture.get(j), target.get(j));
            }
        }
    }
}

/// A leg's rank from small integers, so that ties are common.
fn rank_of((i, v, e): (usize, u8, u8)) -> synth::pipeline::LegRank {
    synth::pipeline::LegRank {
        interferences: i,
        limit_violation: f64::from(v) * 0.25,
        worst_joint_error_rad: f64::from(e) * 1e-3,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// The order the warm sweeps' guarantees rest on is a strict order: never better than
    /// itself, never both ways, and transitive (so a leg carried through rounds only
    /// gets better).
    #[test]
    fn leg_ranks_are_a_strict_order(
        a in (0usize..3, 0u8..3, 0u8..4),
        b in (0usize..3, 0u8..3, 0u8..4),
        c in (0usize..3, 0u8..3, 0u8..4),
    ) {
        let (a, b, c) = (rank_of(a), rank_of(b), rank_of(c));
        prop_assert!(!a.better_than(&a, 0.0));
        prop_assert!(!(a.better_than(&b, 0.0) && b.better_than(&a, 0.0)));
        if a.better_than(&b, 0.0) && b.better_than(&c, 0.0) {
            prop_assert!(a.better_than(&c, 0.0));
        }
        // With a required gain, better only where better at all.
        if a.better_than(&b, 1e-3) {
            prop_assert!(a.better_than(&b, 0.0));
        }
    }
}
