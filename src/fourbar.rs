//! Planar four-bar position and velocity analysis in the four-bar's own frame.
//!
//! Frame: origin at the input pivot O_in, x toward the output pivot O_out = (d, 0),
//! angles CCW positive in the sagittal view. The input rocker (horn) of length `a`
//! at angle φ carries pin A = a·u(φ); the output rocker of length `b` at angle ψ
//! carries pin B = O_out + b·u(ψ); the coupler of length `c` joins A and B.
//!
//! Loop closure: a·u(φ) + c·u(θ_c) = d·u(0) + b·u(ψ).
//!
//! Given φ, the output is closed form: with v = A − O_out and r = |v|,
//! ψ = ∠v + σ·β, cos β = (b² + r² − c²)/(2 b r), where σ = ±1 is the assembly
//! branch ([`Branch`]). The transmission angle μ (between coupler and output
//! rocker) obeys cos μ = (b² + c² − r²)/(2 b c); it depends on φ only through r,
//! so its range over a stroke is exact ([`FourBar::transmission_range`]). The
//! linkage toggles (the branches meet) where μ reaches 0 or π.
//!
//! Velocity: dψ/dφ = a·sin(θ_c − φ) / (b·sin(θ_c − ψ)) ([`FourBar::ratio`]).
//!
//! Degenerate geometry (no assembly, zero lengths, toggle) is `None`, never a panic.

use nalgebra::{Point2, Vector2};
use serde::Serialize;
use std::f64::consts::PI;

/// Assembly branch: the sign σ in ψ = ∠(A − O_out) + σ·β.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Branch {
    /// σ = +1: B lies CCW of A as seen from O_out.
    Plus,
    /// σ = −1.
    Minus,
}

impl Branch {
    /// σ as a number.
    #[inline]
    pub fn sign(self) -> f64 {
        match self {
            Branch::Plus => 1.0,
            Branch::Minus => -1.0,
        }
    }
}

/// Grashof classification of a four-bar.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Grashof {
    /// Shortest link is the input rocker: it can turn fully.
    CrankRocker,
    /// Shortest link is the output rocker.
    RockerCrank,
    /// Shortest link is the ground: both rockers can turn fully.
    DoubleCrank,
    /// Grashof, shortest link is the coupler: both rockers rock.
    DoubleRocker,
    /// s + l = p + q: the links can line up (a change point).
    ChangePoint,
    /// Non-Grashof: no link turns fully.
    TripleRocker,
}

impl Grashof {
    /// The class as words for reports.
    pub fn label(self) -> &'static str {
        match self {
            Grashof::CrankRocker => "Grashof crank-rocker",
            Grashof::RockerCrank => "Grashof rocker-crank",
            Grashof::DoubleCrank => "Grashof double-crank",
            Grashof::DoubleRocker => "Grashof double-rocker",
            Grashof::ChangePoint => "change point",
            Grashof::TripleRocker => "non-Grashof triple-rocker",
        }
    }
}

/// Link lengths of a four-bar, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FourBar {
    /// Input rocker (horn at O_in), m.
    pub a_m: f64,
    /// Output rocker (horn at O_out), m.
    pub b_m: f64,
    /// Coupler, m.
    pub c_m: f64,
    /// Ground (O_in to O_out), m.
    pub d_m: f64,
}

/// One solved position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FourBarPose {
    /// Input angle φ, rad.
    pub phi_rad: f64,
    /// Output angle ψ, rad (continuous near the angle it was asked near).
    pub psi_rad: f64,
    /// Coupler angle θ_c, rad.
    pub coupler_rad: f64,
    /// Input pin A.
    pub a_pin: Point2<f64>,
    /// Output pin B.
    pub b_pin: Point2<f64>,
    /// Transmission angle μ ∈ [0, π], rad.
    pub mu_rad: f64,
}

/// A four-bar's pins at one input direction ([`FourBar::pins_at`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinsAt {
    /// Output angle ψ, rad, in (−π, π]: [`FourBar::output_angle`]'s to rounding, or
    /// another turn of it (compare with [`crate::numeric::wrap_pi`]).
    pub psi_rad: f64,
    /// Input pin A.
    pub a_pin: Point2<f64>,
    /// Output pin B.
    pub b_pin: Point2<f64>,
    /// The output rocker's direction (cos ψ, sin ψ), to rounding.
    pub rocker_dir: Vector2<f64>,
}

/// What the pins at one input are made of: v = A − O_out, cos β, the pins and the
/// output rocker's direction.
#[derive(Debug, Clone, Copy)]
struct Placement {
    v: Vector2<f64>,
    cos_beta: f64,
    a_pin: Point2<f64>,
    b_pin: Point2<f64>,
    dir: Vector2<f64>,
}

impl Placement {
    /// ψ = atan2(v) + σ·acos(cos β), as [`FourBar::output_angle`] makes it.
    #[inline]
    fn psi_rad(&self, branch: Branch) -> f64 {
        self.v.y.atan2(self.v.x) + branch.sign() * self.cos_beta.acos()
    }
}

impl FourBar {
    /// Whether every length is positive and finite.
    pub fn is_valid(&self) -> bool {
        [self.a_m, self.b_m, self.c_m, self.d_m].iter().all(|x| x.is_finite() && *x > 0.0)
    }

    /// Output pivot O_out = (d, 0).
    pub fn o_out(&self) -> Point2<f64> {
        Point2::new(self.d_m, 0.0)
    }

    /// Distance² from A to O_out at input angle φ.
    #[inline]
    fn r_sq(&self, phi_rad: f64) -> f64 {
        self.a_m * self.a_m + self.d_m * self.d_m - 2.0 * self.a_m * self.d_m * phi_rad.cos()
    }

    /// cos μ for a given r².
    #[inline]
    fn cos_mu(&self, r_sq: f64) -> f64 {
        (self.b_m * self.b_m + self.c_m * self.c_m - r_sq) / (2.0 * self.b_m * self.c_m)
    }

    /// Output angle ψ at input φ on a branch, or `None` where the linkage does not assemble.
    /// The result lies in (−π, π] + 2πk: compare angles with [`crate::numeric::wrap_pi`].
    #[inline]
    pub fn output_angle(&self, phi_rad: f64, branch: Branch) -> Option<f64> {
        let (s, c) = phi_rad.sin_cos();
        let (vx, vy, _, cos_beta) = self.output_triangle(c, s)?;
        Some(vy.atan2(vx) + branch.sign() * cos_beta.acos())
    }

    /// The triangle A, O_out, B at input direction (cos φ, sin φ): v = A − O_out, its
    /// length r and cos β, β the angle at O_out from v to the output rocker; `None` where
    /// it does not close (the linkage does not assemble).
    #[inline]
    fn output_triangle(&self, c: f64, s: f64) -> Option<(f64, f64, f64, f64)> {
        let vx = self.a_m * c - self.d_m;
        let vy = self.a_m * s;
        let r_sq = vx * vx + vy * vy;
        let r = r_sq.sqrt();
        if !(r > 0.0) {
            return None;
        }
        let cos_beta = (self.b_m * self.b_m + r_sq - self.c_m * self.c_m) / (2.0 * self.b_m * r);
        if !(cos_beta.abs() <= 1.0) {
            return None;
        }
        Some((vx, vy, r, cos_beta))
    }

    /// The full position at input φ on a branch.
    pub fn solve(&self, phi_rad: f64, branch: Branch) -> Option<FourBarPose> {
        let (psi, a_pin, b_pin) = self.pins(phi_rad, branch)?;
        self.pose_of_pins(phi_rad, psi, a_pin, b_pin)
    }

    /// The position of [`FourBar::solve`] from what [`FourBar::pins`] gives at `phi_rad`
    /// (ψ as given: the solved one or another turn of it).
    pub fn pose_of_pins(
        &self,
        phi_rad: f64,
        psi_rad: f64,
        a_pin: Point2<f64>,
        b_pin: Point2<f64>,
    ) -> Option<FourBarPose> {
        let cv = b_pin - a_pin;
        let mu = self.transmission_angle(phi_rad)?;
        Some(FourBarPose { phi_rad, psi_rad, coupler_rad: cv.y.atan2(cv.x), a_pin, b_pin, mu_rad: mu })
    }

    /// The output angle ψ and the pins A and B of [`FourBar::solve`], the same bits,
    /// without the coupler angle and μ; `None` where `solve` is `None`.
    ///
    /// ψ is [`FourBar::output_angle`]'s, to the bit. B is placed without the sine and
    /// cosine of ψ: the output rocker's direction is that of v = A − O_out turned by σβ,
    /// v̂·cos β + σ·v̂⊥·sin β (the same direction, to rounding).
    #[inline]
    pub fn pins(&self, phi_rad: f64, branch: Branch) -> Option<(f64, Point2<f64>, Point2<f64>)> {
        let p = self.placed(phi_rad, branch)?;
        Some((p.psi_rad(branch), p.a_pin, p.b_pin))
    }

    /// The pins A and B of [`FourBar::pins`], the same bits, without ψ (an atan2 and an
    /// acos): for a check that only places the parts.
    #[inline]
    pub fn pin_points(&self, phi_rad: f64, branch: Branch) -> Option<(Point2<f64>, Point2<f64>)> {
        self.placed(phi_rad, branch).map(|p| (p.a_pin, p.b_pin))
    }

    /// [`FourBar::pins`] at the input direction (cos φ, sin φ) rather than the angle:
    /// ψ, A, B and the output rocker's direction (cos ψ, sin ψ, to rounding). For a solve
    /// that turns directions rather than taking the sine and cosine of each angle. ψ is
    /// the angle of that direction (one atan2, where `pins` takes an atan2 and an acos):
    /// the same angle to rounding, or another turn of it.
    #[inline]
    pub fn pins_at(&self, (cos_phi, sin_phi): (f64, f64), branch: Branch) -> Option<PinsAt> {
        let p = self.placed_at(cos_phi, sin_phi, branch)?;
        Some(PinsAt { psi_rad: p.dir.y.atan2(p.dir.x), a_pin: p.a_pin, b_pin: p.b_pin, rocker_dir: p.dir })
    }

    /// [`FourBar::placed_at`] at the angle, as output_angle takes its sine and cosine.
    #[inline]
    fn placed(&self, phi_rad: f64, branch: Branch) -> Option<Placement> {
        let (s, c) = phi_rad.sin_cos();
        self.placed_at(c, s, branch)
    }

    /// What [`FourBar::pins`] is made of, at (cos φ, sin φ); `None` where `solve` is
    /// `None`.
    #[inline]
    fn placed_at(&self, c: f64, s: f64, branch: Branch) -> Option<Placement> {
        if !self.is_valid() {
            return None;
        }
        // As output_angle, to the bit.
        let (vx, vy, r, cos_beta) = self.output_triangle(c, s)?;
        // Where μ does not exist, solve has no pose (r² as `r_sq` makes it).
        let r_sq_mu = self.a_m * self.a_m + self.d_m * self.d_m - 2.0 * self.a_m * self.d_m * c;
        if !(self.cos_mu(r_sq_mu).abs() <= 1.0) {
            return None;
        }
        let sin_beta = branch.sign() * (1.0 - cos_beta * cos_beta).sqrt();
        let (ux, uy) = (vx / r, vy / r);
        let dir = Vector2::new(ux * cos_beta - uy * sin_beta, uy * cos_beta + ux * sin_beta);
        let a_pin = Point2::new(self.a_m * c, self.a_m * s);
        Some(Placement {
            v: Vector2::new(vx, vy),
            cos_beta,
            a_pin,
            b_pin: self.o_out() + self.b_m * dir,
            dir,
        })
    }

    /// Transmission angle μ ∈ [0, π] at input φ, or `None` where it does not assemble.
    pub fn transmission_angle(&self, phi_rad: f64) -> Option<f64> {
        let cm = self.cos_mu(self.r_sq(phi_rad));
        (cm.abs() <= 1.0).then(|| cm.acos())
    }

    /// The exact range (μ_min, μ_max) of the transmission angle as φ runs from `phi_from`
    /// to `phi_to` (either order), or `None` if the linkage fails to assemble anywhere in it.
    ///
    /// r² = a² + d² − 2ad·cos φ is extreme only at the ends and where φ ≡ 0 or π, so
    /// those are the only candidates.
    pub fn transmission_range(&self, phi_from: f64, phi_to: f64) -> Option<(f64, f64)> {
        let (lo, hi) = if phi_from <= phi_to { (phi_from, phi_to) } else { (phi_to, phi_from) };
        let mut r_min = self.r_sq(lo).min(self.r_sq(hi));
        let mut r_max = self.r_sq(lo).max(self.r_sq(hi));
        // Multiples of π inside (lo, hi).
        let k0 = (lo / PI).floor() as i64 + 1;
        let k1 = (hi / PI).ceil() as i64 - 1;
        for k in k0..=k1.min(k0 + 4) {
            let r = self.r_sq(k as f64 * PI);
            r_min = r_min.min(r);
            r_max = r_max.max(r);
        }
        // μ grows with r.
        let cmin = self.cos_mu(r_min);
        let cmax = self.cos_mu(r_max);
        if cmin.abs() > 1.0 || cmax.abs() > 1.0 {
            return None;
        }
        Some((cmin.acos(), cmax.acos()))
    }

    /// Instantaneous ratio dψ/dφ from the velocity equations, or `None` at a toggle.
    pub fn ratio(&self, phi_rad: f64, branch: Branch) -> Option<f64> {
        let p = self.solve(phi_rad, branch)?;
        self.ratio_at(&p)
    }

    /// dψ/dφ at a solved position: a·sin(θ_c − φ) / (b·sin(θ_c − ψ)).
    pub fn ratio_at(&self, p: &FourBarPose) -> Option<f64> {
        let den = self.ratio_denominator(p.coupler_rad, p.psi_rad)?;
        Some(self.a_m * (p.coupler_rad - p.phi_rad).sin() / den)
    }

    /// b·sin(θ_c − ψ), the ratio's denominator, where it is past 10⁻¹² of b; `None` at a
    /// toggle.
    #[inline]
    fn ratio_denominator(&self, coupler_rad: f64, psi_rad: f64) -> Option<f64> {
        let den = self.b_m * (coupler_rad - psi_rad).sin();
        (den.abs() > 1e-12 * self.b_m).then_some(den)
    }

    /// Whether [`FourBar::ratio_at`] exists at the pose with pins `a_pin`, `b_pin` and
    /// output angle `psi_rad` (of [`FourBar::pins`], or another turn of it, as `ratio_at`
    /// is given it): the same answer, without the coupler's atan2 and the sine where the
    /// coupler is far from the rocker's line. There the cross product of the coupler and
    /// the rocker, |coupler|·b·sin(θ_c − ψ), is past 10⁻⁶ of |coupler|·b, where
    /// `ratio_at`'s sine, which differs from it by rounding (about 10⁻¹⁵), is past its
    /// bound of 10⁻¹²; nearer the line it takes `ratio_at`'s own test.
    #[inline]
    pub fn ratio_exists(&self, psi_rad: f64, a_pin: Point2<f64>, b_pin: Point2<f64>) -> bool {
        let cv = b_pin - a_pin;
        let rv = b_pin - self.o_out();
        let cross = cv.y * rv.x - cv.x * rv.y;
        if cross.abs() > 1e-6 * cv.norm() * self.b_m {
            return true;
        }
        self.ratio_denominator(cv.y.atan2(cv.x), psi_rad).is_some()
    }

    /// The branch on which pin B sits, given A and B (σ = sign of (A − O_out) × (B − O_out)).
    pub fn branch_of(o_out: Point2<f64>, a_pin: Point2<f64>, b_pin: Point2<f64>) -> Option<Branch> {
        let u = a_pin - o_out;
        let v = b_pin - o_out;
        let cross = u.x * v.y - u.y * v.x;
        if cross > 0.0 {
            Some(Branch::Plus)
        } else if cross < 0.0 {
            Some(Branch::Minus)
        } else {
            None
        }
    }

    /// Grashof class, with a relative tolerance for the change point.
    pub fn grashof(&self, rel_tol: f64) -> Grashof {
        let mut l = [self.a_m, self.b_m, self.c_m, self.d_m];
        l.sort_by(f64::total_cmp);
        let lhs = l[0] + l[3];
        let rhs = l[1] + l[2];
        if (lhs - rhs).abs() <= rel_tol * rhs {
            return Grashof::ChangePoint;
        }
        if lhs > rhs {
            return Grashof::TripleRocker;
        }
        let s = l[0];
        if s == self.d_m {
            Grashof::DoubleCrank
        } else if s == self.a_m {
            Grashof::CrankRocker
        } else if s == self.b_m {
            Grashof::RockerCrank
        } else {
            Grashof::DoubleRocker
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four-bars of Grashof's classes, which place the assembly limits differently: a
    /// change point, a crank-rocker, two triple rockers.
    const GRASHOF_BARS: [FourBar; 4] = [
        FourBar { a_m: 0.03, b_m: 0.04, c_m: 0.06, d_m: 0.05 },
        FourBar { a_m: 0.02, b_m: 0.045, c_m: 0.05, d_m: 0.055 },
        FourBar { a_m: 0.05, b_m: 0.03, c_m: 0.04, d_m: 0.045 },
        FourBar { a_m: 0.04, b_m: 0.05, c_m: 0.02, d_m: 0.035 },
    ];

    #[test]
    fn closes_the_loop() {
        let f = FourBar { a_m: 0.03, b_m: 0.04, c_m: 0.06, d_m: 0.05 };
        for k in 0..50 {
            let phi = -1.0 + 0.04 * k as f64;
            for br in [Branch::Plus, Branch::Minus] {
                if let Some(p) = f.solve(phi, br) {
                    assert!(((p.b_pin - p.a_pin).norm() - f.c_m).abs() < 1e-12);
                    assert!(((p.b_pin - f.o_out()).norm() - f.b_m).abs() < 1e-12);
                    assert_eq!(FourBar::branch_of(f.o_out(), p.a_pin, p.b_pin), Some(br));
                }
            }
        }
    }

    #[test]
    fn the_pins_by_rotation_are_the_pins_at_the_output_angle() {
        // B placed by turning v = A − O_out by σβ (pins) against B at the output angle,
        // O_out + b·(cos ψ, sin ψ) (the independent construction), and pins_at from
        // (cos φ, sin φ) against pins from φ: ψ the same angle (pins_at's may be another
        // turn of it), the pins within 1e-15 m, the rocker's direction a unit vector along
        // B − O_out; pin_points pins' own bits; all `None` alike. GRASHOF_BARS, a scan of
        // φ over the whole turn on both branches.
        let (mut placed, mut none) = (0, 0);
        for f in GRASHOF_BARS {
            for br in [Branch::Plus, Branch::Minus] {
                for k in 0..720 {
                    let phi = -PI + 2.0 * PI * k as f64 / 720.0;
                    let (s, c) = phi.sin_cos();
                    let (pins, at, points) = (f.pins(phi, br), f.pins_at((c, s), br), f.pin_points(phi, br));
                    let (Some((psi, a, b)), Some(at)) = (pins, at) else {
                        assert!(pins.is_none() && at.is_none() && points.is_none(), "{f:?}, φ {phi}");
                        none += 1;
                        continue;
                    };
                    assert_eq!(points, Some((a, b)));
                    assert_eq!(f.output_angle(phi, br), Some(psi));
                    let at_psi = f.o_out() + f.b_m * Vector2::new(psi.cos(), psi.sin());
                    assert!((b - at_psi).norm() < 1e-15, "{f:?}, φ {phi}: {b:?} against {at_psi:?}");
                    assert!(crate::numeric::wrap_pi(at.psi_rad - psi).abs() < 1e-12, "{f:?}, φ {phi}");
                    assert!((at.a_pin - a).norm() < 1e-15 && (at.b_pin - b).norm() < 1e-15);
                    assert!((at.rocker_dir.norm() - 1.0).abs() < 1e-15);
                    assert!((f.o_out() + f.b_m * at.rocker_dir - b).norm() < 1e-15);
                    placed += 1;
                }
            }
        }
        assert!(placed > 0 && none > 0, "{placed} placed, {none} not");
    }

    #[test]
    fn ratio_exists_where_ratio_at_is_some() {
        // FourBar::ratio_exists against FourBar::ratio_at on the pose solve gives, at every
        // point of a scan of φ and at points bisected to 10⁻¹⁵ rad of the assembly limits
        // (where the coupler lies along the rocker and ratio_at's own test is taken), with
        // ψ as solved and a turn on. Four-bars: GRASHOF_BARS.
        let (mut near, mut points) = (0, 0);
        for f in GRASHOF_BARS {
            for br in [Branch::Plus, Branch::Minus] {
                let n = 2000;
                let phi_at = |k: usize| -std::f64::consts::PI + std::f64::consts::TAU * k as f64 / n as f64;
                let mut phis = Vec::new();
                for k in 0..n {
                    let (p0, p1) = (phi_at(k), phi_at(k + 1));
                    phis.push(p0);
                    let (s0, s1) = (f.pins(p0, br).is_some(), f.pins(p1, br).is_some());
                    if s0 != s1 {
                        // Bisect to the limit and keep the assembling side's last points.
                        let (mut inside, mut outside) = if s0 { (p0, p1) } else { (p1, p0) };
                        for _ in 0..80 {
                            let mid = 0.5 * (inside + outside);
                            if f.pins(mid, br).is_some() {
                                inside = mid
                            } else {
                                outside = mid
                            }
                            phis.push(inside);
                        }
                    }
                }
                for phi in phis {
                    let Some((psi, a, b)) = f.pins(phi, br) else { continue };
                    let pose = f.solve(phi, br).expect("solve assembles where pins does");
                    for turn in [0.0, std::f64::consts::TAU] {
                        let at = FourBarPose { psi_rad: psi + turn, ..pose };
                        assert_eq!(
                            f.ratio_exists(psi + turn, a, b),
                            f.ratio_at(&at).is_some(),
                            "{f:?} {phi}"
                        );
                    }
                    let (cv, rv) = (b - a, b - f.o_out());
                    if (cv.y * rv.x - cv.x * rv.y).abs() <= 1e-6 * cv.norm() * f.b_m {
                        near += 1;
                    }
                    points += 1;
                }
            }
        }
        assert!(near > 0, "no point takes ratio_at's own test: {points} points");
    }

    #[test]
    fn ratio_matches_finite_difference() {
        let f = FourBar { a_m: 0.03, b_m: 0.04, c_m: 0.06, d_m: 0.05 };
        let h = 1e-6;
        for br in [Branch::Plus, Branch::Minus] {
            let phi = 1.2;
            let fd = crate::numeric::wrap_pi(
                f.output_angle(phi + h, br).unwrap() - f.output_angle(phi - h, br).unwrap(),
            ) / (2.0 * h);
            assert!((fd - f.ratio(phi, br).unwrap()).abs() < 1e-7);
        }
    }

    #[test]
    fn parallelogram_has_ratio_one() {
        // A parallelogram (a = b, c = d) on the open branch turns its output with its input.
        let f = FourBar { a_m: 0.02, b_m: 0.02, c_m: 0.05, d_m: 0.05 };
        // The parallelogram's pin B = A + (d, 0) fixes its branch (the other is the
        // anti-parallelogram).
        let a = Point2::new(f.a_m * 1.0f64.cos(), f.a_m * 1.0f64.sin());
        let br = FourBar::branch_of(f.o_out(), a, a + Vector2::new(f.d_m, 0.0)).unwrap();
        for k in 0..20 {
            let phi = 0.3 + 0.1 * k as f64;
            let psi = f.output_angle(phi, br).unwrap();
            let d = crate::numeric::wrap_pi(psi - phi);
            assert!(d.abs() < 1e-9 || (d.abs() - PI).abs() < 1e-9);
        }
    }

    #[test]
    fn degenerate_is_none() {
        let f = FourBar { a_m: 0.01, b_m: 0.01, c_m: 0.01, d_m: 0.5 };
        assert!(f.solve(0.0, Branch::Plus).is_none());
        assert!(f.transmission_range(0.0, 1.0).is_none());
        let z = FourBar { a_m: 0.0, b_m: 0.01, c_m: 0.01, d_m: 0.5 };
        assert!(z.solve(0.0, Branch::Plus).is_none());
    }

    #[test]
    fn grashof_classes() {
        // Norton, Design of Machinery, §2.12: s + l vs p + q.
        assert_eq!(FourBar { a_m: 1.0, b_m: 3.0, c_m: 3.5, d_m: 4.0 }.grashof(1e-9), Grashof::CrankRocker);
        assert_eq!(FourBar { a_m: 3.0, b_m: 3.5, c_m: 4.0, d_m: 1.0 }.grashof(1e-9), Grashof::DoubleCrank);
        assert_eq!(FourBar { a_m: 3.0, b_m: 3.5, c_m: 1.0, d_m: 4.0 }.grashof(1e-9), Grashof::DoubleRocker);
        assert_eq!(FourBar { a_m: 2.0, b_m: 2.0, c_m: 3.0, d_m: 3.0 }.grashof(1e-9), Grashof::ChangePoint);
        assert_eq!(FourBar { a_m: 3.0, b_m: 3.0, c_m: 3.0, d_m: 8.0 }.grashof(1e-9), Grashof::TripleRocker);
    }
}
