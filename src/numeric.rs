//! Small numerical kernels shared by the modules.
//!
//! Entry points: [`golden_section_min`], [`nelder_mead`], [`lu_solve`], [`simplex_max`], [`wrap_pi`].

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
    let mut run = NelderMead::new(f, x0, step);
    run.run(f, max_evals);
    let (x, v) = run.best();
    (x, v, run.evaluations())
}

/// A [`nelder_mead_bounded`] run that can stop and go on: [`NelderMead::run`] to a
/// budget, then to a larger one, walks the same points as one run to the larger budget
/// (the state between is the simplex and the count, nothing else).
#[derive(Debug, Clone)]
pub struct NelderMead<const N: usize> {
    pts: Vec<([f64; N], f64)>,
    step: [f64; N],
    evals: usize,
    done: bool,
}

impl<const N: usize> NelderMead<N> {
    /// The first simplex about `x0` (N + 1 evaluations of the true value).
    pub fn new(f: &mut dyn FnMut(&[f64; N], f64) -> f64, x0: [f64; N], step: [f64; N]) -> NelderMead<N> {
        let mut pts: Vec<([f64; N], f64)> = Vec::with_capacity(N + 1);
        pts.push((x0, f(&x0, f64::INFINITY)));
        for i in 0..N {
            let mut x = x0;
            x[i] += step[i];
            let v = f(&x, f64::INFINITY);
            pts.push((x, v));
        }
        NelderMead { pts, step, evals: N + 1, done: false }
    }

    /// Evaluations spent so far.
    pub fn evaluations(&self) -> usize {
        self.evals
    }

    /// The best vertex and its value.
    pub fn best(&self) -> ([f64; N], f64) {
        self.pts.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap_or(([0.0; N], f64::INFINITY))
    }

    /// Goes on until `max_evals` evaluations in all, or until the simplex has shrunk.
    pub fn run(&mut self, f: &mut dyn FnMut(&[f64; N], f64) -> f64, max_evals: usize) {
        const EXACT: f64 = f64::INFINITY;
        let step = self.step;
        let pts = &mut self.pts;
        let mut evals = self.evals;
        let mut eval = |x: &[f64; N], above: f64, evals: &mut usize| {
            *evals += 1;
            f(x, above)
        };
        let lerp = |a: &[f64; N], b: &[f64; N], t: f64| -> [f64; N] {
            std::array::from_fn(|i| a[i] + t * (b[i] - a[i]))
        };
        while !self.done && evals < max_evals {
            pts.sort_by(|a, b| a.1.total_cmp(&b.1));
            let spread = (pts[N].1 - pts[0].1).abs();
            let size: f64 = (0..N)
                .map(|i| (pts[N].0[i] - pts[0].0[i]).abs() / step[i].abs().max(1e-300))
                .fold(0.0, f64::max);
            if spread < 1e-13 && size < 1e-9 {
                self.done = true;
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
        self.evals = evals;
        pts.sort_by(|a, b| a.1.total_cmp(&b.1));
    }
}

/// Solves `a x = b` for a small square system by LU with partial (row) pivoting, on the
/// stack; `None` where a pivot is zero. The operations are nalgebra's `LU` and its
/// `solve`, in the same order (the first largest |entry| of a column as its pivot, the
/// multipliers by the pivot's reciprocal, unit-lower then upper substitution), so the
/// answer is theirs to the bit; without the generic views' work, which for the systems of
/// a contact solve (4 to 8 square) costs more than the arithmetic. Where every entry of
/// `a` is finite, a row whose multiplier is an exact zero is not eliminated: it would only
/// add signed zeros (the systems of the pins' loads are mostly zeros, each pin meeting
/// two of the eight bodies).
pub fn lu_solve<const N: usize>(mut a: [[f64; N]; N], mut b: [f64; N]) -> Option<[f64; N]> {
    // With an infinity in `a`, 0 · ∞ is NaN: every row is then eliminated.
    let sparse = a.iter().all(|row| row.iter().all(|v| v.is_finite()));
    for i in 0..N {
        let mut piv = i;
        let mut largest = a[i][i].abs();
        for (r, row) in a.iter().enumerate().skip(i + 1) {
            if row[i].abs() > largest {
                largest = row[i].abs();
                piv = r;
            }
        }
        let diag = a[piv][i];
        if diag == 0.0 {
            // A zero column below the diagonal: left as it is (the solve then fails).
            continue;
        }
        if piv != i {
            // b takes the same swaps in the same order (nalgebra's permutation of it
            // after the factorisation).
            a.swap(i, piv);
            b.swap(i, piv);
        }
        let inv_diag = 1.0 / diag;
        for row in a.iter_mut().skip(i + 1) {
            row[i] *= inv_diag;
        }
        let pivot_row = a[i];
        for row in a.iter_mut().skip(i + 1) {
            let coeff = row[i];
            // A zero multiplier adds a signed zero to each entry (`a` finite): left out.
            if sparse && coeff == 0.0 {
                continue;
            }
            for k in i + 1..N {
                row[k] += -pivot_row[k] * coeff;
            }
        }
    }
    for i in 0..N.saturating_sub(1) {
        let coeff = b[i];
        for j in i + 1..N {
            b[j] += -coeff * a[j][i];
        }
    }
    for i in (0..N).rev() {
        let diag = a[i][i];
        if diag == 0.0 {
            return None;
        }
        let coeff = b[i] / diag;
        b[i] = coeff;
        for j in 0..i {
            b[j] += -coeff * a[j][i];
        }
    }
    Some(b)
}

/// Maximises c·y subject to A·y ≤ b and y ≥ 0, where every b ≥ 0 (so y = 0 is feasible):
/// the simplex method on a condensed dense tableau, with Bland's rule (so it cannot
/// cycle on a degenerate vertex). `a` holds the m = b.len() rows of n = c.len()
/// coefficients one after another. Returns the optimal y, or `None` when the problem is
/// unbounded, a number is not finite, or it takes more than `max_pivots` pivots. Meant for
/// the small problems of a linearised step (a handful of variables, tens of rows).
pub fn simplex_max(c: &[f64], a: &[f64], b: &[f64], max_pivots: usize) -> Option<Vec<f64>> {
    let (n, m) = (c.len(), b.len());
    if a.len() != n * m || b.iter().any(|&v| !(v >= 0.0)) || c.iter().chain(a).any(|v| !v.is_finite()) {
        return None;
    }
    // Row i (i < m): x_B[i] = T[i][n] − Σ_j T[i][j]·x_N[j]; row m: the objective
    // z = T[m][n] − Σ_j T[m][j]·x_N[j]. Labels: 0 … n−1 the variables, n … n+m−1 the slacks.
    let w = n + 1;
    let mut t = vec![0.0; (m + 1) * w];
    for i in 0..m {
        t[i * w..i * w + n].copy_from_slice(&a[i * n..(i + 1) * n]);
        t[i * w + n] = b[i];
    }
    for j in 0..n {
        t[m * w + j] = -c[j];
    }
    let mut nonbasic: Vec<usize> = (0..n).collect();
    let mut basic: Vec<usize> = (n..n + m).collect();
    const EPS: f64 = 1e-12;
    let scale = c.iter().chain(a).fold(0.0_f64, |s, v| s.max(v.abs())).max(f64::MIN_POSITIVE);
    for _ in 0..max_pivots {
        // Bland: the entering variable of least label among those that raise z.
        let Some(s) = (0..n).filter(|&j| t[m * w + j] < -EPS * scale).min_by_key(|&j| nonbasic[j]) else {
            let mut y = vec![0.0; n];
            for (i, &l) in basic.iter().enumerate() {
                if l < n {
                    y[l] = t[i * w + n];
                }
            }
            return Some(y);
        };
        // The ratio test; ties to the least label.
        let mut r: Option<(usize, f64)> = None;
        for i in 0..m {
            let p = t[i * w + s];
            if p > EPS * scale {
                let ratio = t[i * w + n] / p;
                r = match r {
                    Some((k, q)) if q < ratio || (q == ratio && basic[k] < basic[i]) => Some((k, q)),
                    _ => Some((i, ratio)),
                };
            }
        }
        let (r, _) = r?;
        let p = t[r * w + s];
        for i in 0..=m {
            if i == r {
                continue;
            }
            let f = t[i * w + s] / p;
            if f != 0.0 {
                for j in 0..w {
                    if j != s {
                        t[i * w + j] -= f * t[r * w + j];
                    }
                }
            }
            t[i * w + s] = -f;
        }
        for j in 0..w {
            if j != s {
                t[r * w + j] /= p;
            }
        }
        t[r * w + s] = 1.0 / p;
        std::mem::swap(&mut nonbasic[s], &mut basic[r]);
    }
    None
}

/// Wraps an angle into (−π, π].
#[inline]
pub fn wrap_pi(a: f64) -> f64 {
    // Already in range (most calls: a difference of two near angles): the remainder below
    // would give `a` itself, without the remainder's cost.
    if a > -std::f64::consts::PI && a <= std::f64::consts::PI {
        return a;
    }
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

    #[test]
    fn lu_solve_is_nalgebras_lu_to_the_bit() {
        // The independent construction: nalgebra's own LU and solve on a heap matrix, over
        // 450 systems of 1 to 8 and of 24 unknowns (a contact solve takes 4 to 8, the pins'
        // loads of an instant 24: `loads`), with entries of
        // mixed scale, a zero block on the diagonal (a constraint system's, which needs
        // pivoting), ties of magnitude, mostly zeros, and a repeated row: `None` in both where the
        // elimination leaves an exact zero pivot, the same answer where rounding leaves a
        // tiny one. Returns how many systems were `None`.
        fn check<const N: usize>(seed: &mut u64) -> usize {
            let mut singular = 0;
            let mut next = || {
                *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
            };
            for case in 0..50 {
                let mut a = [[0.0; N]; N];
                for (r, row) in a.iter_mut().enumerate() {
                    for (c, v) in row.iter_mut().enumerate() {
                        *v = match case % 5 {
                            // The lower-right block zero, as a constraint system's.
                            0 if r >= N / 2 && c >= N / 2 => 0.0,
                            // Entries of one magnitude and two signs: ties for the pivot.
                            1 => next().signum(),
                            // Two thirds zeros, as the pins' loads' systems: the rows
                            // whose multiplier is zero, left out.
                            3 if r != c && (r + 2 * c + case) % 3 != 0 => 0.0,
                            _ => next() * 10f64.powi((r as i32 - c as i32) * 2),
                        };
                    }
                }
                if case == 7 {
                    // A repeated row: singular.
                    a[N - 1] = a[0];
                }
                let b: [f64; N] = std::array::from_fn(|_| next());
                let m = nalgebra::DMatrix::<f64>::from_fn(N, N, |r, c| a[r][c]);
                let theirs = m.lu().solve(&nalgebra::DVector::<f64>::from_column_slice(&b));
                let ours = lu_solve(a, b);
                match (ours, theirs) {
                    (Some(x), Some(y)) => {
                        // The bits, but for the sign of an exact zero (a row left out for
                        // its zero multiplier would only have added zeros).
                        let bits = |v: &[f64]| {
                            v.iter().map(|x| if *x == 0.0 { 0 } else { x.to_bits() }).collect::<Vec<_>>()
                        };
                        assert_eq!(bits(&x), bits(y.as_slice()), "{N}: case {case}");
                    }
                    (None, None) => singular += 1,
                    (x, y) => panic!("{N}: case {case}: {x:?} against {y:?}"),
                }
            }
            singular
        }
        let mut seed = 7;
        let singular = check::<1>(&mut seed)
            + check::<2>(&mut seed)
            + check::<3>(&mut seed)
            + check::<4>(&mut seed)
            + check::<5>(&mut seed)
            + check::<6>(&mut seed)
            + check::<7>(&mut seed)
            + check::<8>(&mut seed)
            + check::<24>(&mut seed);
        // The repeated row leaves an exact zero pivot at 2, 3, 4, 5 and 8 unknowns.
        assert!(singular >= 5, "{singular} singular systems: the `None` answer is not tested");
    }

    #[test]
    fn wrap_gives_the_remainders_figures_to_the_bit() {
        // The remainder form with no shortcut for an angle already in range: the in-range
        // return must give its figure, at the ends of the range and a hair either side too.
        let by_remainder = |a: f64| {
            let (pi, tau) = (std::f64::consts::PI, std::f64::consts::TAU);
            let x = a % tau;
            if x > pi {
                x - tau
            } else if x <= -pi {
                x + tau
            } else {
                x
            }
        };
        let pi = std::f64::consts::PI;
        let mut angles: Vec<f64> = (-4000..=4000).map(|k| k as f64 * 4.0 * pi / 4000.0 + 1e-3).collect();
        for end in [-pi, pi] {
            angles.extend([end, end.next_up(), end.next_down(), -0.0, 0.0]);
        }
        for a in angles {
            assert_eq!(wrap_pi(a).to_bits(), by_remainder(a).to_bits(), "{a}");
        }
        assert!(wrap_pi(f64::NAN).is_nan());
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
    fn a_run_that_stops_and_goes_on_walks_the_points_of_one_run() {
        // Rosenbrock's valley from the classic start, stopped at 37, 100 and 150
        // evaluations and gone on to 400 (or its convergence), against one run to 400: the same points
        // asked, in the same order, and the same answer to the bit. The bounded form
        // too: asked with a bar, the valley answers the bar plus one when it is past it.
        let rosenbrock = |x: &[f64; 2]| (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2);
        let mut one: Vec<[f64; 2]> = Vec::new();
        let mut f = |x: &[f64; 2], above: f64| {
            one.push(*x);
            let v = rosenbrock(x);
            if v >= above { above + 1.0 } else { v }
        };
        let whole = nelder_mead_bounded(&mut f, [-1.2, 1.0], [0.1, 0.1], 400);
        let mut split: Vec<[f64; 2]> = Vec::new();
        let mut g = |x: &[f64; 2], above: f64| {
            split.push(*x);
            let v = rosenbrock(x);
            if v >= above { above + 1.0 } else { v }
        };
        let mut run = NelderMead::new(&mut g, [-1.2, 1.0], [0.1, 0.1]);
        for budget in [37, 100, 150] {
            run.run(&mut g, budget);
            // An iteration takes at most N + 2 evaluations (a reflection, a contraction, a shrink).
            assert!(run.evaluations() >= budget && run.evaluations() <= budget + 3, "{budget}");
        }
        run.run(&mut g, 400);
        let (x, v) = run.best();
        assert_eq!((x, v, run.evaluations()), whole);
        assert_eq!(split, one);
        // A run that has converged stays where it is.
        let mut q = |x: &[f64; 1], _: f64| (x[0] - 2.0).powi(2);
        let mut small = NelderMead::new(&mut q, [0.0], [1.0]);
        small.run(&mut q, 10_000);
        let n = small.evaluations();
        assert!(n < 10_000 && (small.best().0[0] - 2.0).abs() < 1e-8, "{n}");
        small.run(&mut q, 20_000);
        assert_eq!(small.evaluations(), n);
    }

    #[test]
    fn simplex_solves_a_textbook_problem() {
        // Chvátal, Linear Programming (1983), §2: maximise 5x₁ + 4x₂ + 3x₃ subject to
        // 2x₁ + 3x₂ + x₃ ≤ 5, 4x₁ + x₂ + 2x₃ ≤ 11, 3x₁ + 4x₂ + 2x₃ ≤ 8: the optimum is
        // (2, 0, 1), z = 13.
        let a = [2.0, 3.0, 1.0, 4.0, 1.0, 2.0, 3.0, 4.0, 2.0];
        let y = simplex_max(&[5.0, 4.0, 3.0], &a, &[5.0, 11.0, 8.0], 100).unwrap();
        for (yi, want) in y.iter().zip([2.0, 0.0, 1.0]) {
            assert!((yi - want).abs() < 1e-12, "{y:?}");
        }
    }

    #[test]
    fn simplex_agrees_with_every_vertex_of_small_problems() {
        // An independent construction: the optimum of a bounded LP in two variables is at a
        // vertex, the meeting of two of its lines (the axes among them); try them all.
        let mut seed = 0x2545_F491_4F6C_DD1Du64;
        let mut unit = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..200 {
            let m = 2 + (unit() * 6.0) as usize;
            let c = [unit() * 2.0 - 0.5, unit() * 2.0 - 0.5];
            let mut a: Vec<f64> = (0..2 * m).map(|_| unit() * 2.0 - 0.6).collect();
            // Two rows that bound the box, so the problem is bounded.
            a.extend([1.0, 0.0, 0.0, 1.0]);
            let mut b: Vec<f64> = (0..m).map(|_| unit() * 3.0).collect();
            b.extend([4.0, 4.0]);
            let y = simplex_max(&c, &a, &b, 1000).unwrap();
            let rows = b.len();
            let feasible = |p: [f64; 2]| {
                p[0] >= -1e-9
                    && p[1] >= -1e-9
                    && (0..rows).all(|i| a[2 * i] * p[0] + a[2 * i + 1] * p[1] <= b[i] + 1e-9)
            };
            assert!(feasible([y[0], y[1]]), "{y:?}");
            let mut lines: Vec<([f64; 2], f64)> =
                (0..rows).map(|i| ([a[2 * i], a[2 * i + 1]], b[i])).collect();
            lines.extend([([1.0, 0.0], 0.0), ([0.0, 1.0], 0.0)]);
            let mut best = f64::NEG_INFINITY;
            for i in 0..lines.len() {
                for j in i + 1..lines.len() {
                    let ([p, q], e) = lines[i];
                    let ([r, s], f) = lines[j];
                    let det = p * s - q * r;
                    if det.abs() < 1e-12 {
                        continue;
                    }
                    let v = [(e * s - q * f) / det, (p * f - e * r) / det];
                    if feasible(v) {
                        best = best.max(c[0] * v[0] + c[1] * v[1]);
                    }
                }
            }
            let got = c[0] * y[0] + c[1] * y[1];
            assert!((got - best).abs() < 1e-9, "{got} against {best}");
        }
    }

    #[test]
    fn simplex_reports_an_unbounded_problem() {
        // x₁ − x₂ ≤ 1 leaves x₁ = x₂ → ∞ open.
        assert!(simplex_max(&[1.0, 1.0], &[1.0, -1.0], &[1.0], 100).is_none());
    }

    #[test]
    fn finds_the_minimum_of_a_parabola() {
        let (x, fx) = golden_section_min(|x| (x - 0.3).powi(2) + 1.0, 0.0, 1.0, 100, 1e-12);
        assert!((x - 0.3).abs() < 1e-6 && (fx - 1.0).abs() < 1e-12);
    }
}
