//! The synthesis against outside references: docs/synthesis.md's table of search figures, an
//! independent Newton solution of the loop, the parallelogram, and Chebyshev's
//! equioscillation at the search's optima.

use nalgebra::{Matrix2, Vector2};
use synth::fourbar::FourBar;
use synth::numeric::wrap_pi;
use synth::synthesis::{Limits, SearchSettings, Synthesised, Task, construct, structural_error, synthesise};

fn task(d_mm: f64, dphi_deg: f64, dpsi_deg: f64) -> Task {
    Task { d_m: d_mm * 1e-3, dphi_rad: dphi_deg.to_radians(), dpsi_rad: dpsi_deg.to_radians() }
}

fn limits(d_mm: f64, max_link: f64) -> Limits {
    // Default fabrication: pin 3 mm → links ≥ 9 mm; μ ≥ 40°.
    Limits { min_link_m: 9e-3, max_link_m: max_link * d_mm * 1e-3, min_transmission_rad: 40f64.to_radians() }
}

/// docs/synthesis.md: reference worst errors (deg) for max_link 1.5 and 3, μ ≥ 40°, found by an
/// independent multi-start local search and measured over 4001 samples. The signs of
/// the strokes follow docs/conventions.md (knee, tmt CCW; ankle CW).
const REFERENCE: &[(&str, f64, f64, f64, f64, f64)] = &[
    ("rook knee", 53.0, 110.0, 110.0, 1.71, 0.85),
    ("rook ankle", 102.0, -110.0, -110.0, 1.71, 0.85),
    ("rook tmt", 69.0, 110.0, 50.0, 0.80, 0.069),
    ("rook-initial knee", 54.0, 43.75, 81.25, 0.65, 0.036),
    ("rook-initial ankle", 102.0, -81.25, -125.0, 5.62, 0.274),
    ("rook-initial tmt", 69.0, 125.0, 56.25, 1.20, 0.124),
];

/// Chebyshev's equioscillation: at a minimax optimum the error's largest local extrema
/// are all at the worst error, alternating in sign, and with the limits that bind they
/// are at least as many as the three free choices (n + 1 = 4 for a generic optimum; a
/// limit that binds takes an extremum's place). The search's polish must reach that on
/// every reference four-bar: each local extremum above half the worst is within 0.25 % of
/// it, consecutive ones change sign, and extrema plus binding limits are at least 3.
#[test]
fn the_search_equioscillates_on_the_reference_four_bars() {
    for &(name, d, dphi, dpsi, _, _) in REFERENCE {
        for ml in [1.5, 3.0] {
            let lim = limits(d, ml);
            let o = synthesise(&task(d, dphi, dpsi), &lim, &SearchSettings::default(), &|_, _| 0.0).unwrap();
            let s = o.best;
            let n = 4000;
            let e: Vec<f64> = (0..=n).map(|k| s.error(s.phi_at(k as f64 / n as f64)).unwrap()).collect();
            let worst = e.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let extrema: Vec<f64> = (1..n)
                .filter(|&k| {
                    e[k].abs() >= e[k - 1].abs() && e[k].abs() >= e[k + 1].abs() && e[k].abs() > 0.5 * worst
                })
                .map(|k| e[k])
                .collect();
            for v in &extrema {
                assert!(v.abs() >= worst * (1.0 - 2.5e-3), "{name} @{ml}: an extremum {v} against {worst}");
            }
            for w in extrema.windows(2) {
                assert!(w[0] * w[1] < 0.0, "{name} @{ml}: {extrema:?} do not alternate");
            }
            let (mu_min, mu_max) = s.transmission_range().unwrap();
            let m = lim.min_transmission_rad;
            let f = &s.fourbar;
            let at_max =
                [f.a_m, f.b_m, f.c_m].iter().filter(|&&x| x >= lim.max_link_m * (1.0 - 1e-6)).count();
            let binding = ((mu_min - m).abs() < 1e-6) as usize
                + ((mu_max - (std::f64::consts::PI - m)).abs() < 1e-6) as usize
                + at_max;
            assert!(
                extrema.len() + binding >= 3,
                "{name} @{ml}: {} extrema, {binding} limits",
                extrema.len()
            );
        }
    }
}

#[test]
fn search_meets_the_reference_figures() {
    for &(name, d, dphi, dpsi, ref15, ref3) in REFERENCE {
        for (ml, reference) in [(1.5, ref15), (3.0, ref3)] {
            let o = synthesise(&task(d, dphi, dpsi), &limits(d, ml), &SearchSettings::default(), &|_, _| 0.0)
                .unwrap();
            assert!(o.feasible, "{name} max_link {ml}");
            // Measure as the reference did: 4001 samples.
            let (e, _) = structural_error(&o.best, 4000).unwrap();
            let e = e.to_degrees();
            assert!(e <= reference, "{name} max_link {ml}: {e:.5}° > reference {reference}°");
            let s = &o.best;
            let (lo, hi) = s.transmission_range().unwrap();
            assert!(lo >= 40f64.to_radians() - 1e-9 && hi <= 140f64.to_radians() + 1e-9);
            for x in [s.fourbar.a_m, s.fourbar.b_m, s.fourbar.c_m] {
                assert!(x >= 9e-3 * (1.0 - 1e-9) && x <= ml * d * 1e-3 * (1.0 + 1e-9));
            }
        }
    }
}

/// Newton's method on the loop closure a·u(φ) + c·u(θc) − d·u(0) − b·u(ψ) = 0 for
/// (ψ, θc), started from the ideal output: an independent solution of the position.
fn newton_psi(f: &FourBar, phi: f64, psi0: f64, theta0: f64) -> Option<f64> {
    let (mut psi, mut th) = (psi0, theta0);
    for _ in 0..100 {
        let r = Vector2::new(
            f.a_m * phi.cos() + f.c_m * th.cos() - f.d_m - f.b_m * psi.cos(),
            f.a_m * phi.sin() + f.c_m * th.sin() - f.b_m * psi.sin(),
        );
        if r.norm() < 1e-15 {
            return Some(psi);
        }
        let j = Matrix2::new(f.b_m * psi.sin(), -f.c_m * th.sin(), -f.b_m * psi.cos(), f.c_m * th.cos());
        let step = j.try_inverse()? * r;
        psi -= step[0];
        th -= step[1];
    }
    Some(psi)
}

#[test]
fn structural_error_agrees_with_newton() {
    for &(name, d, dphi, dpsi, _, _) in REFERENCE {
        let o = synthesise(&task(d, dphi, dpsi), &limits(d, 1.5), &SearchSettings::default(), &|_, _| 0.0)
            .unwrap();
        let s: &Synthesised = &o.best;
        let c = &s.construction;
        let mut th = (c.b1 - c.a1).y.atan2((c.b1 - c.a1).x);
        let mut psi = s.psi1_rad;
        for k in 0..=100 {
            let phi = s.phi_at(k as f64 / 100.0);
            // Continuation: start each solve from the last one.
            let p = newton_psi(&s.fourbar, phi, psi, th).unwrap();
            let a = nalgebra::Point2::new(s.fourbar.a_m * phi.cos(), s.fourbar.a_m * phi.sin());
            let b = nalgebra::Point2::new(s.fourbar.d_m + s.fourbar.b_m * p.cos(), s.fourbar.b_m * p.sin());
            th = (b - a).y.atan2((b - a).x);
            psi = p;
            let e_newton = wrap_pi(p - s.ideal_psi(phi));
            let e = s.error(phi).unwrap();
            assert!((e - e_newton).abs() < 1e-6, "{name} at {k}: {e} vs {e_newton}");
        }
    }
}

#[test]
fn parallelogram_has_zero_error() {
    // Ratio 1 with the transmission limit relaxed: a parallelogram (a = b, c = d) is exact
    // everywhere. Built by the construction with B₁ = A₁ + (d, 0).
    let t = task(53.0, 110.0, 110.0);
    let (a, phi1) = (0.02, 0.5_f64);
    // B₁ = A₁ + (d, 0) lies on the bisector of A₁A₂′; find t from the construction.
    let probe = construct(&t, &synth::synthesis::Choice { a_m: a, phi1_rad: phi1, t_m: 0.0 }).unwrap();
    let target = probe.construction.a1 + Vector2::new(t.d_m, 0.0);
    let tt = (target - probe.construction.mid).dot(&probe.construction.bisector);
    let s = construct(&t, &synth::synthesis::Choice { a_m: a, phi1_rad: phi1, t_m: tt }).unwrap();
    assert!((s.fourbar.b_m - a).abs() < 1e-12 && (s.fourbar.c_m - t.d_m).abs() < 1e-12);
    let (e, _) = structural_error(&s, 1000).unwrap();
    assert!(e < 1e-12, "{e}");
    // And its μ spans the stroke: 110° of stroke cannot keep μ in [40°, 140°].
    let (lo, hi) = s.transmission_range().unwrap();
    assert!(hi - lo > 100f64.to_radians());
}

#[test]
fn searching_in_series_makes_the_joints_better_than_four_bars_alone() {
    // `[linkage] in_series = true`: the ankle and tmt four-bars are made against the real
    // output of the four-bars before them, instead of each alone against its ideal input.
    // The downstream joints' worst errors must come out no worse than alone, to the
    // 0.001° the search's quality marks allow (tests/no_worse.rs): made alone, the tmt's
    // search in series still runs where the tmt made alone finds no room, and the two
    // legs' tmt joints then differ by 0.0002° (0.8204° in series, 0.8202° alone, on
    // ankles 0.001° apart).
    use synth::pipeline::{Options, analyse};
    let text = synth::templates::template("rook").unwrap();
    let alone = synth::design::Design::from_toml_str(text, "rook").unwrap();
    let series = synth::design::Design::from_toml_str(
        &text.replace("max_error = 4.0", "max_error = 4.0\nin_series = true"),
        "rook",
    )
    .unwrap();
    assert!(series.linkage.in_series && !alone.linkage.in_series);
    let (s, a) =
        (analyse(&series, &Options::default()).unwrap(), analyse(&alone, &Options::default()).unwrap());
    assert!(s.passed() && a.passed());
    for i in 1..3 {
        let (x, y) = (s.verification.joints[i].worst_error_rad, a.verification.joints[i].worst_error_rad);
        let tol = 0.001f64.to_radians();
        assert!(x <= y + tol, "joint {i}: in series {:.4}° vs alone {:.4}°", x.to_degrees(), y.to_degrees());
    }
    // The knee, which nothing feeds, is the same either way.
    assert_eq!(s.verification.joints[0].worst_error_rad, a.verification.joints[0].worst_error_rad);
}
