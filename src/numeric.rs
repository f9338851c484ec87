//! Small numerical kernels shared by the modules.
//!
//! Entry points: [`golden_section_min`], [`nelder_mead`], [`wrap_pi`].

/// Minimises a unimodal function on [lo, hi] by golden-section search, for at most
/// `iterations` steps or until the bracket is narrower than `tolerance`. Returns the
/// best point seen and its value. Negate f to maximise.
pub fn golden_section_min(
    f: impl Fn(f64) -> f64,
    lo: f64,
    hi: f64,
    iterations: usize,
    tolerance: f64,
) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut lo, mut hi) = (lo, hi);
    let mut x1 = hi - g * (hi - lo);
    let mut x2 = lo + g * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..iterations {
        if f1 < f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = f(x2);
        }
        if (hi - lo).abs() < tolerance {
            break;
        }
    }
    if f1 < f2 { (x1, f1) } else { (x2, f2) }
}

/// Nelder–Mead minimisation in N dimensions from `x0` with initial simplex steps `step`,
/// for at most `max_evals` evaluations or until the simplex has shrunk (values within
/// 1e-13 and every vertex within 1e-9 steps of the best). Returns the best point, its
/// value and the evaluations spent. Standard coefficients: reflection 1, expansion 2,
/// contraction ½, shrink ½.
pub fn nelder_mead<const N: usize>(
    f: &mut dyn FnMut(&[f64; N]) -> f64,
    x0: [f64; N],
    step: [f64; N],
    max_evals: usize,
) -> ([f64; N], f64, usize) {
    nelder_mead_bounded(&mut |x: &[f64; N], _| f(x), x0, step, max_evals)
}

/// [`nelder_mead`] for an objective that is dear to finish: `f(x, above)` may stop early
/// and return any value ≥ `above` once it knows the true value is ≥ `above` (a lower
/// bound that already reaches it), and must return the true value otherwise.
///
/// Each evaluation is asked with the least value that could change the simplex: a
/// reflection against the worst vertex, an expansion against its reflection, a
/// contraction against the lesser of the two; the first simplex and a shrink ask for
/// the true value (`above` = ∞). A value at or above its `above` takes the same branch
/// as the true value and is never stored, so the run is the same, point for point, as
/// [`nelder_mead`] on the true objective.
pub fn nelder_mead_bounded<const N: usize>(
    f: &mut dyn FnMut(&[f64; N], f64) -> f64,
    x0: [f64; N],
    step: [f64; N],
    max_evals: usize,
) -> ([f64; N], f64, usize) {
    let mut pts: Vec<([f64; N], f64)> = Vec::with_capacity(N + 1);
    let mut evals = 0;
    let mut eval = |x: &[f64; N], above: f64, evals: &mut usize| {
        *evals += 1;
        f(x, above)
    };
    const EXACT: f64 = f64::INFINITY;
    pts.push((x0, eval(&x0, EXACT, &mut evals)));
    for i in 0..N {
        let mut x = x0;
        x[i] += step[i];
        let v = eval(&x, EXACT, &mut evals);
        pts.push((x, v));
    }
    let lerp = |a: &[f64; N], b: &[f64; N], t: f64| -> [f64; N] {
        std::array::from_fn(|i| a[i] + t * (b[i] - a[i]))
    };
    while evals < max_evals {
        pts.sort_by(|a, b| a.1.total_cmp(&b.1));
        let spread = (pts[N].1 - pts[0].1).abs();
        let size: f64 =
            (0..N).map(|i| (pts[N].0[i] - pts[0].0[i]).abs() / step[i].abs().max(1e-300)).fold(0.0, f64::max);
        if spread < 1e-13 && size < 1e-9 {
            break;
        }
        let mut c = [0.0; N];
        for p in &pts[..N] {
            for (ci, xi) in c.iter_mut().zip(p.0) {
                *ci += xi / N as f64;
            }
        }
        let worst = pts[N];
        let xr = lerp(&c, &worst.0, -1.0);
        // At or above the worst vertex, a reflection only sends the run to the inside
        // contraction, which compares against the worst vertex alone.
        let fr = eval(&xr, worst.1, &mut evals);
        if fr < pts[0].1 {
            let xe = lerp(&c, &worst.0, -2.0);
            let fe = eval(&xe, fr, &mut evals);
            pts[N] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < pts[N - 1].1 {
            pts[N] = (xr, fr);
        } else {
            let bar = worst.1.min(fr);
            let (xc, fc) = if fr < worst.1 {
                let x = lerp(&c, &worst.0, -0.5);
                (x, eval(&x, bar, &mut evals))
            } else {
                let x = lerp(&c, &worst.0, 0.5);
                (x, eval(&x, bar, &mut evals))
            };
            if fc < bar {
                pts[N] = (xc, fc);
            } else {
                let best = pts[0].0;
                for p in pts.iter_mut().skip(1) {
                    p.0 = lerp(&best, &p.0, 0.5);
                    p.1 = eval(&p.0, EXACT, &mut evals);
                }
            }
        }
    }
    pts.sort_by(|a, b| a.1.total_cmp(&b.1));
    (pts[0].0, pts[0].1, evals)
}

/// Wraps an angle into (−π, π].
#[inline]
pub fn wrap_pi(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let mut x = a % t;
    if x > std::f64::consts::PI {
        x -= t;
    } else if x <= -std::f64::consts::PI {
        x += t;
    }
    x
}

#[cfg(test)]
mod tests {
    #[test]
    fn wrap() {
        assert!((wrap_pi(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_pi(-0.5) + 0.5).abs() < 1e-15);
    }

    use super::*;

    #[test]
    fn nelder_mead_finds_the_rosenbrock_minimum() {
        // Rosenbrock's valley: minimum 0 at (1, 1), from the classic start (−1.2, 1).
        let mut f = |x: &[f64; 2]| (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2);
        let (x, fx, evals) = nelder_mead(&mut f, [-1.2, 1.0], [0.1, 0.1], 5000);
        assert!((x[0] - 1.0).abs() < 1e-5 && (x[1] - 1.0).abs() < 1e-5, "{x:?}");
        assert!(fx < 1e-10 && evals < 5000, "{fx} {evals}");
    }

    #[test]
    fn nelder_mead_finds_a_quadratic_minimum_in_three_dimensions() {
        // A positive-definite quadratic with its minimum 2.5 at (0.3, −1.2, 4).
        let mut f = |x: &[f64; 3]| {
            let d = [x[0] - 0.3, x[1] + 1.2, x[2] - 4.0];
            2.0 * d[0] * d[0] + d[1] * d[1] + 0.5 * d[2] * d[2] + 0.3 * d[0] * d[1] + 2.5
        };
        let (x, fx, _) = nelder_mead(&mut f, [0.0; 3], [1.0; 3], 4000);
        for (xi, want) in x.iter().zip([0.3, -1.2, 4.0]) {
            assert!((xi - want).abs() < 1e-5, "{x:?}");
        }
        assert!((fx - 2.5).abs() < 1e-10);
    }

    #[test]
    fn nelder_mead_respects_the_evaluation_budget() {
        let mut n = 0;
        let mut f = |x: &[f64; 3]| {
            n += 1;
            x.iter().map(|v| v * v).sum::<f64>()
        };
        let (_, _, evals) = nelder_mead(&mut f, [5.0; 3], [1.0; 3], 40);
        assert!(evals <= 40 + 3, "{evals}");
    }

    #[test]
    fn finds_the_minimum_of_a_parabola() {
        let (x, fx) = golden_section_min(|x| (x - 0.3).powi(2) + 1.0, 0.0, 1.0, 100, 1e-12);
        assert!((x - 0.3).abs() < 1e-6 && (fx - 1.0).abs() < 1e-12);
    }
}
