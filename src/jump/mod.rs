//! The jump, simulated (docs/jump.md; thesis §3.2.4, §3.3.3.4, §5.1.3, §5.3.5, Appendix A).
//!
//! **Model.** Planar rigid bodies: every part of the [`Parts`] layout with its mass and
//! inertia. The mechanism has one degree of freedom (the gear model: joints in ratio; the
//! linkage: its four-bars solved in series), so the configuration is
//! q = (θ_hip, x, z, β): the hip angle and the toe's planar pose (origin at the Tmt
//! joint, β its pitch, CCW +). A part's centre of mass is p_i = X + R(β) r_i(θ) and its
//! angle β + α_i(θ), with r_i, α_i from the leg's kinematics in the toe frame. The kinetic
//! energy is then
//!
//! T = ½ m |Ẋ|² + Ẋ·R(β)(β̇ J S + θ̇ P) + ½ (A β̇² + 2 B β̇ θ̇ + C θ̇²),
//!
//! with S = Σ m_i r_i, P = Σ m_i r_i′, A = Σ (m_i |r_i|² + I_i), B = Σ (m_i r_i × r_i′ + I_i α_i′),
//! C = Σ (m_i |r_i′|² + I_i α_i′²) (J: a quarter turn). These five functions of θ are
//! tabulated once per leg ([`Table`]) and interpolated by natural cubic splines, whose
//! derivatives give the Coriolis terms of Lagrange's equations exactly: the model
//! conserves energy to the integrator's tolerance.
//!
//! **Forces.** Gravity; the hip spring τ = −k(θ − θ_ext); ground contacts at the heel and
//! the toe tip, the two rounded ends of the toe (circles of `contact_radius_m`, by
//! default link_width/2, as the MJCF's contact spheres): unilateral, no penetration,
//! Coulomb friction, plastic touch-down. The extended posture is a hard stop at the hip:
//! a plastic impact there is the take-off transition (thesis eqs. 3.8, 3.9). Every other
//! part's outline (a link's capsule, the body's box: the robot descriptions' collision
//! geometry) is watched: one that comes down onto the ground ends the run
//! ([`Ending::Fell`], [`Jump::grounded`]), since it carries no contact here.
//!
//! **Contact modes.** In each mode the active constraints (hip held, each contact
//! sticking or sliding) are solved with the equations of motion as one linear system
//! (Lagrange multipliers = the contact forces). The mode changes where a normal force
//! reaches zero, a sticking contact reaches the friction cone, a sliding one stops, a
//! lifted point touches down, or the hip reaches its stop; each such event is located on
//! the integrator's dense output, and the new mode is the one whose forces and
//! accelerations are consistent (every combination is tried: a linear complementarity
//! problem solved by enumeration). Impacts are solved the same way at the velocity level.
//!
//! **Integration.** Dormand–Prince 5(4) with error control (`ode_solvers`), relative
//! tolerance [`RTOL`], absolute [`ATOL`], steps of at most [`MAX_STEP_S`]; events are
//! located by bisection on the dense output to [`EVENT_TIME_S`], 1e-12 s.
//!
//! **Phases** (thesis Fig. 5.27): at rest in the crouch → tilt (hip held for `delay_s`) →
//! extension (hip released) → take-off transition (the stop) → lift-off (no contact
//! carries load). Times are from the release of the hip.
//!
//! The massless variant (only the body has mass; the leg's m_L joins it at the
//! transition, by momentum) reproduces the thesis's analytic model.
//!
//! The landing runs on the same model: [`landing`].
//!
//! Entry points: [`Table::new`] (and [`Table::with_nodes`], coarser for a search),
//! [`simulate`], [`solve_delay`], [`landing::land`].

use crate::design::Design;
use crate::kinematics::LegLinkage;
use crate::kinematics::{Anchor, Rigid, WorldPose};
use crate::parts::{Part, PartKind, Parts};
use crate::takeoff::{G_MPS2, gear_pose};
use nalgebra::{Point2, Vector2};
use ode_solvers::continuous_output_model::ContinuousOutputModel;
use ode_solvers::{Dopri5, OutputType, System};
use std::cell::{Cell, RefCell};

pub mod landing;

/// Relative tolerance of the integrator.
pub const RTOL: f64 = 1e-9;
/// Absolute tolerance of the integrator.
pub const ATOL: f64 = 1e-11;
/// Longest step, s (events cannot hide between two steps of this length).
pub const MAX_STEP_S: f64 = 2e-3;
/// Longest simulated time after the release, s.
pub const MAX_TIME_S: f64 = 2.0;
/// Heel and toe tip leave "together" (a dynamically stable take-off) when they leave
/// the ground within this time of each other, s.
pub const TOGETHER_S: f64 = 1e-4;
/// Time to which an event is located, s.
pub const EVENT_TIME_S: f64 = 1e-12;
/// Nodes of the kinematic table over the stroke.
pub const TABLE_NODES: usize = 401;

type State = ode_solvers::SVector<f64, 8>;

// ---------------------------------------------------------------------------------------
// Splines.
// ---------------------------------------------------------------------------------------

/// A natural cubic spline on a uniform grid.
#[derive(Debug, Clone, PartialEq, Default)]
struct Spline {
    x0: f64,
    h: f64,
    y: Vec<f64>,
    m: Vec<f64>,
}

/// The forward sweep's coefficients of a natural spline's tridiagonal system (Thomas
/// algorithm), which depend on the node count alone: made once for a table's columns.
struct Sweep {
    /// The sweep's super-diagonal coefficients.
    c: Vec<f64>,
    /// Its pivots.
    den: Vec<f64>,
}

impl Sweep {
    fn new(n: usize) -> Sweep {
        let k = n.saturating_sub(2);
        let (mut c, mut den) = (vec![0.0; k], vec![0.0; k]);
        for i in 0..k {
            let (a, b, cc) = (if i == 0 { 0.0 } else { 1.0 }, 4.0, if i + 1 == k { 0.0 } else { 1.0 });
            den[i] = b - a * if i == 0 { 0.0 } else { c[i - 1] };
            c[i] = cc / den[i];
        }
        Sweep { c, den }
    }
}

impl Spline {
    #[cfg(test)]
    fn new(x0: f64, h: f64, y: Vec<f64>) -> Spline {
        let n = y.len();
        Spline::fit_all(&Sweep::new(n), x0, h, vec![y]).remove(0)
    }

    /// The splines through each of `columns` (each of the sweep's node count) at nodes
    /// `x0 + k h`. The columns are solved side by side, node by node: each column's
    /// figures are its own, and the sweep's divisions of one column wait on none of
    /// another's.
    fn fit_all(sweep: &Sweep, x0: f64, h: f64, columns: Vec<Vec<f64>>) -> Vec<Spline> {
        let mut ms: Vec<Vec<f64>> = columns.iter().map(|y| vec![0.0; y.len()]).collect();
        let n = sweep.c.len() + 2;
        debug_assert!(columns.iter().all(|y| y.len() == n), "a column is not of the sweep's {n} nodes");
        if n > 2 && columns.iter().all(|y| y.len() == n) {
            // Tridiagonal system for the second derivatives (Thomas algorithm).
            let k = n - 2;
            let (c, den) = (&sweep.c, &sweep.den);
            // The forward sweep's d[i] is held in m[i + 1] until the back substitution.
            for i in 0..k {
                for (y, m) in columns.iter().zip(ms.iter_mut()) {
                    let rhs = 6.0 * (y[i + 2] - 2.0 * y[i + 1] + y[i]) / (h * h);
                    let a = if i == 0 { 0.0 } else { 1.0 };
                    m[i + 1] = (rhs - a * if i == 0 { 0.0 } else { m[i] }) / den[i];
                }
            }
            for i in (0..k).rev() {
                for m in ms.iter_mut() {
                    m[i + 1] -= if i + 1 < k { c[i] * m[i + 2] } else { 0.0 };
                }
            }
        }
        columns.into_iter().zip(ms).map(|(y, m)| Spline { x0, h, y, m }).collect()
    }

    /// Value and first derivative at x (linear extrapolation of the end cubic beyond).
    #[inline]
    fn eval(&self, x: f64) -> (f64, f64) {
        self.eval_at(self.knot(x))
    }

    /// Where x falls among the nodes: the same for every spline on the same nodes, so a
    /// table finds it once for all its columns.
    #[inline]
    fn knot(&self, x: f64) -> Knot {
        let n = self.y.len();
        let u = (x - self.x0) / self.h;
        let i = (u.floor().max(0.0) as usize).min(n - 2);
        Knot { i, t: u - i as f64 }
    }

    /// Value and first derivative at a knot of its own nodes.
    #[inline]
    fn eval_at(&self, k: Knot) -> (f64, f64) {
        let (i, t) = (k.i, k.t);
        let (y0, y1, m0, m1, h) = (self.y[i], self.y[i + 1], self.m[i], self.m[i + 1], self.h);
        let a = 1.0 - t;
        let d = (y1 - y0) / h + h / 6.0 * (-(3.0 * a * a - 1.0) * m0 + (3.0 * t * t - 1.0) * m1);
        (self.value_at(k), d)
    }

    /// The value alone at a knot.
    #[inline]
    fn value_at(&self, k: Knot) -> f64 {
        let (i, t) = (k.i, k.t);
        let (y0, y1, m0, m1, h) = (self.y[i], self.y[i + 1], self.m[i], self.m[i + 1], self.h);
        let a = 1.0 - t;
        a * y0 + t * y1 + h * h / 6.0 * ((a * a * a - a) * m0 + (t * t * t - t) * m1)
    }
}

/// A place among a spline's nodes: the interval's index and the fraction across it.
#[derive(Debug, Clone, Copy)]
struct Knot {
    i: usize,
    t: f64,
}

// ---------------------------------------------------------------------------------------
// The kinematic table.
// ---------------------------------------------------------------------------------------

/// Which kinematics a simulation follows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Model<'a> {
    /// The ideal gear model.
    Gear,
    /// The synthesised linkage.
    Linkage(&'a LegLinkage),
}

/// The leg's inertia as functions of the hip angle, in the toe frame (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Total mass, kg.
    pub mass_kg: f64,
    /// Whether the leg's parts carry mass (false: only the body, the massless variant).
    pub massed: bool,
    s: [Spline; 2],
    p: [Spline; 2],
    a: Spline,
    b: Spline,
    c: Spline,
    cg: [Spline; 2],
    body_angle: Spline,
    /// Σ m r and Σ (m|r|² + I) of the whole layout, every part massive whatever `massed`
    /// says: the robot the massless variant's leg mass joins at the transition.
    full_s: [Spline; 2],
    full_a: Spline,
    /// Hip angle range covered, rad (lo, hi).
    pub hip_range_rad: (f64, f64),
    /// Body mass, kg.
    body_kg: f64,
    /// Body inertia about its Cg, kg·m².
    body_inertia_kgm2: f64,
    /// Mass of the whole layout, kg.
    full_mass_kg: f64,
    /// The hip spring, N·m/rad ([`crate::design::Design::hip_spring_nm_per_rad`], resolved
    /// once with the table, for every simulation run on it); `None`: the design has none.
    pub spring_nm_per_rad: Option<f64>,
    /// The outlines that may meet the ground: every part's but those rigid with the toe.
    outlines: Vec<Outline>,
}

/// A part's outline that may meet the ground, as the collision model of the robot
/// descriptions has it ([`crate::export::collision`]): a link's capsule (`link_width`
/// wide about its bar, [`Part::ground_stretch`] of it), the body's box (its length and
/// height, turned with the body).
#[derive(Debug, Clone, PartialEq)]
struct Outline {
    /// The part's name.
    name: String,
    shape: OutlineShape,
}

#[derive(Debug, Clone, PartialEq)]
enum OutlineShape {
    /// The ends of the capsule's line in the leg frame over the hip angle, and its radius, m.
    Capsule { ends: Box<[[Spline; 2]; 2]>, radius_m: f64 },
    /// The body's box about its Cg (the table's `cg` and `body_angle`): half its length
    /// and height, m.
    Body { half_length_m: f64, half_height_m: f64 },
}

/// How a table takes the parts' rates over the hip angle (dr/dθ of each centre of mass
/// and of each part's angle).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rates {
    /// Central differences, 1e-5 rad to either side of every node: two poses a node
    /// besides its own ([`Table::new`]).
    Central,
    /// The five-point stencil over the nodes themselves (an error of order h⁴ in the
    /// node spacing h) where the four nodes about one assemble, central differences
    /// elsewhere: one pose a node.
    Stencil,
}

/// A part's centre of mass and angle at a pose.
type Placed = (Point2<f64>, f64);
/// A part's centre of mass and the rates of it and of its angle over the hip angle.
type Rated = (Point2<f64>, Vector2<f64>, f64);

/// The pose of a model at a hip angle.
fn world_at(design: &Design, model: Model, hip_rad: f64) -> Option<WorldPose> {
    match model {
        Model::Gear => Some(gear_pose(design, hip_rad)),
        Model::Linkage(l) => l.pose_at(hip_rad),
    }
}

/// (centre of mass, angle) of a part at a pose.
fn place(parts: &Parts, p: &Part, w: &WorldPose) -> (Point2<f64>, f64) {
    let pl = parts.place(p, w);
    (pl.com, pl.angle_rad)
}

impl Table {
    /// The table of a model; `massed`: every part with its mass (else only the body).
    /// `None` where the model does not assemble at the crouch or the extended posture.
    pub fn new(design: &Design, model: Model, massed: bool) -> Option<Table> {
        Table::with_nodes(design, model, massed, TABLE_NODES, Rates::Central)
    }

    /// [`Table::new`] on `nodes` nodes (at least 3) rather than [`TABLE_NODES`], the
    /// parts' rates taken as `rates` says.
    pub fn with_nodes(
        design: &Design,
        model: Model,
        massed: bool,
        nodes: usize,
        rates: Rates,
    ) -> Option<Table> {
        let full = match model {
            Model::Gear => Parts::for_gear(design),
            Model::Linkage(l) => Parts::for_linkage(design, l.link_lengths()),
        };
        let parts: Vec<Part> = full
            .parts
            .iter()
            .filter(|p| (massed || p.kind == PartKind::Body) && p.mass_kg > 0.0)
            .cloned()
            .collect();
        let (hc, he) = (design.gear.crouch.hip_rad, design.gear.extended.hip_rad);
        let (lo, hi) = (hc.min(he), hc.max(he));
        let margin = 0.03 * (hi - lo);
        let (lo, hi) = (lo - margin, hi + margin);
        let n = nodes.max(3);
        let step = (hi - lo) / (n - 1) as f64;
        let fd = 1e-5;
        // The capsules that may meet the ground: their parts (the body's box needs no
        // columns of its own: it follows the Cg and the body angle).
        let lw = design.fabrication.link_width_m;
        let capsules: Vec<&Part> = {
            let w = world_at(design, model, hc)?;
            full.parts
                .iter()
                .filter(|p| !p.is_body())
                .filter(|p| p.ground_stretch(p.a.at(&w, full.heel_m), p.b.at(&w, full.heel_m), lw).is_some())
                .collect()
        };
        let mut cols: Vec<Vec<f64>> = (0..13 + 4 * capsules.len()).map(|_| Vec::with_capacity(n)).collect();
        // For the stencil: the pose at each node and every massed part's place there (node
        // k's places at `placed[k * np..(k + 1) * np]`).
        let np = parts.len();
        let (poses, placed): (Vec<Option<WorldPose>>, Vec<Placed>) = match rates {
            Rates::Central => (vec![], vec![]),
            Rates::Stencil => {
                let mut placed = Vec::with_capacity(n * np);
                let poses = (0..n)
                    .map(|k| {
                        let w = world_at(design, model, lo + step * k as f64);
                        match &w {
                            Some(w) => placed.extend(parts.iter().map(|p| place(&full, p, w))),
                            None => placed.extend(std::iter::repeat_n((Point2::origin(), 0.0), np)),
                        }
                        w
                    })
                    .collect();
                (poses, placed)
            }
        };
        let at_node = |k: usize| &placed[k * np..(k + 1) * np];
        let mut rated: Vec<Rated> = Vec::with_capacity(np);
        let mut vals: Vec<f64> = Vec::with_capacity(cols.len());
        let mut assembled = false;
        for k in 0..n {
            let th = lo + step * k as f64;
            // The stencil where the node and the two on each side of it assemble.
            let five = k.checked_sub(2).and_then(|first| poses.get(first..k + 3));
            // The pose, and each massed part's centre of mass, its rate and its angle's rate.
            rated.clear();
            let kinematics: Option<WorldPose> =
                if let Some([Some(_), Some(_), Some(w0), Some(_), Some(_)]) = five {
                    let (m2, m1, here, p1, p2) =
                        (at_node(k - 2), at_node(k - 1), at_node(k), at_node(k + 1), at_node(k + 2));
                    rated.extend(here.iter().enumerate().map(|(i, &(r0, a0))| {
                        let off = |placed: &[Placed]| {
                            let (r, a) = placed[i];
                            (r - r0, crate::numeric::wrap_pi(a - a0))
                        };
                        let ((r2, a2), (r1, a1)) = (off(p2), off(p1));
                        let ((q1, b1), (q2, b2)) = (off(m1), off(m2));
                        let dr = (8.0 * (r1 - q1) - (r2 - q2)) / (12.0 * step);
                        let da = (8.0 * (a1 - b1) - (a2 - b2)) / (12.0 * step);
                        (r0, dr, da)
                    }));
                    Some(*w0)
                } else {
                    let ws = (
                        world_at(design, model, th - fd),
                        world_at(design, model, th),
                        world_at(design, model, th + fd),
                    );
                    match ws {
                        (Some(wm), Some(w0), Some(wp)) => {
                            rated.extend(parts.iter().map(|part| {
                                let r0 = full.com_of(part, &w0);
                                let (rp, ap) = place(&full, part, &wp);
                                let (rm, am) = place(&full, part, &wm);
                                let dr = (rp - rm) / (2.0 * fd);
                                let da = crate::numeric::wrap_pi(ap - am) / (2.0 * fd);
                                (r0, dr, da)
                            }));
                            Some(w0)
                        }
                        _ => None,
                    }
                };
            let Some(w0) = kinematics else {
                // Outside where the linkage assembles (beyond the stroke): hold the last values.
                for c in cols.iter_mut() {
                    let v = c.last().copied();
                    c.push(v.unwrap_or(f64::NAN));
                }
                continue;
            };
            assembled = true;
            let (mut s, mut p) = (Vector2::zeros(), Vector2::zeros());
            let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
            for (part, &(r0, dr, da)) in parts.iter().zip(&rated) {
                let m = part.mass_kg;
                s += m * r0.coords;
                p += m * dr;
                a += m * r0.coords.norm_squared() + part.inertia_kgm2;
                b += m * (r0.x * dr.y - r0.y * dr.x) + part.inertia_kgm2 * da;
                c += m * dr.norm_squared() + part.inertia_kgm2 * da * da;
            }
            // Every part's: a massed table's own sums (the same parts in the same order).
            let (mut fs, mut fa) = (Vector2::zeros(), 0.0);
            if massed {
                (fs, fa) = (s, a);
            } else {
                for part in full.parts.iter().filter(|p| p.mass_kg > 0.0) {
                    let r0 = full.com_of(part, &w0);
                    fs += part.mass_kg * r0.coords;
                    fa += part.mass_kg * r0.coords.norm_squared() + part.inertia_kgm2;
                }
            }
            vals.clear();
            vals.extend([
                s.x,
                s.y,
                p.x,
                p.y,
                a,
                b,
                c,
                w0.leg.cg.x,
                w0.leg.cg.y,
                w0.leg.dir.body_rad,
                fs.x,
                fs.y,
                fa,
            ]);
            for part in &capsules {
                let (pa, pb) = (part.a.at(&w0, full.heel_m), part.b.at(&w0, full.heel_m));
                // A rigid part's bar keeps its length, so its stretch exists at every pose.
                let (ga, gb) = part.ground_stretch(pa, pb, lw).unwrap_or((pa, pb));
                vals.extend([ga.x, ga.y, gb.x, gb.y]);
            }
            for (col, &v) in cols.iter_mut().zip(&vals) {
                col.push(v);
            }
        }
        if !assembled {
            return None;
        }
        // Fill any leading gap (before the first assembled node) with the first good values.
        for col in cols.iter_mut() {
            let first = col.iter().copied().find(|v| v.is_finite())?;
            for v in col.iter_mut() {
                if !v.is_finite() {
                    *v = first;
                } else {
                    break;
                }
            }
        }
        // Body angle continuity.
        {
            let ba = &mut cols[9];
            for i in 1..ba.len() {
                ba[i] = ba[i - 1] + crate::numeric::wrap_pi(ba[i] - ba[i - 1]);
            }
        }
        // The crouch and the extended posture must both be inside the assembled range.
        world_at(design, model, hc)?;
        world_at(design, model, he)?;
        // Each column is one spline's: moved into it.
        let mut fitted = Spline::fit_all(&Sweep::new(n), lo, step, cols);
        let mut sp = |i: usize| std::mem::take(&mut fitted[i]);
        let mut outlines: Vec<Outline> = capsules
            .iter()
            .enumerate()
            .map(|(k, part)| {
                let c = 13 + 4 * k;
                Outline {
                    name: part.name.clone(),
                    shape: OutlineShape::Capsule {
                        ends: Box::new([[sp(c), sp(c + 1)], [sp(c + 2), sp(c + 3)]]),
                        radius_m: lw / 2.0,
                    },
                }
            })
            .collect();
        if let Some(body) = full.parts.iter().find(|p| p.is_body()) {
            outlines.push(Outline {
                name: body.name.clone(),
                shape: OutlineShape::Body {
                    half_length_m: design.body.length_m / 2.0,
                    half_height_m: design.body.height_m / 2.0,
                },
            });
        }
        Some(Table {
            outlines,
            spring_nm_per_rad: design.hip_spring_nm_per_rad,
            mass_kg: parts.iter().map(|p| p.mass_kg).sum(),
            massed,
            s: [sp(0), sp(1)],
            p: [sp(2), sp(3)],
            a: sp(4),
            b: sp(5),
            c: sp(6),
            cg: [sp(7), sp(8)],
            body_angle: sp(9),
            full_s: [sp(10), sp(11)],
            full_a: sp(12),
            hip_range_rad: (lo, hi),
            body_kg: design.masses.body_kg,
            body_inertia_kgm2: design.masses.body_inertia_kgm2,
            full_mass_kg: full.total_mass_kg(),
        })
    }

    fn at(&self, th: f64) -> Inertia {
        // Every column is on the same nodes.
        let k = self.a.knot(th);
        let (sx, sx_d) = self.s[0].eval_at(k);
        let (sy, sy_d) = self.s[1].eval_at(k);
        let (px, px_d) = self.p[0].eval_at(k);
        let (py, py_d) = self.p[1].eval_at(k);
        let (a, a_d) = self.a.eval_at(k);
        let (b, b_d) = self.b.eval_at(k);
        let (c, c_d) = self.c.eval_at(k);
        Inertia {
            s: Vector2::new(sx, sy),
            s_d: Vector2::new(sx_d, sy_d),
            p: Vector2::new(px, py),
            p_d: Vector2::new(px_d, py_d),
            a,
            a_d,
            b,
            b_d,
            c,
            c_d,
        }
    }

    /// The height above the ground of the lowest outline that may meet it, m, and its
    /// index in `outlines`, at q = (θ_hip, x, z, β): the ground is z = 0, where the
    /// contact circles' bottoms are.
    /// `turn` is the turn by q's β ([`Turn::of`]).
    fn lowest(&self, q: &[f64; 4], turn: &Turn) -> (f64, usize) {
        let origin = Vector2::new(q[1], q[2]);
        let z = |x: f64, y: f64| origin.y + turn.apply(Vector2::new(x, y)).y;
        // Every column is on the same nodes.
        let at = self.a.knot(q[0]);
        let mut low = (f64::INFINITY, usize::MAX);
        for (k, o) in self.outlines.iter().enumerate() {
            let h = match &o.shape {
                OutlineShape::Capsule { ends, radius_m } => {
                    let [a, b] = &**ends;
                    let za = z(a[0].value_at(at), a[1].value_at(at));
                    let zb = z(b[0].value_at(at), b[1].value_at(at));
                    za.min(zb) - radius_m
                }
                OutlineShape::Body { half_length_m, half_height_m } => {
                    let c = z(self.cg[0].value_at(at), self.cg[1].value_at(at));
                    let (sn, cs) = (q[3] + self.body_angle.value_at(at)).sin_cos();
                    c - (half_length_m * sn.abs() + half_height_m * cs.abs())
                }
            };
            if h < low.0 {
                low = (h, k);
            }
        }
        low
    }

    /// The lowest part at a state, reached at `t_s`.
    fn grounded(&self, y: &State, t_s: f64) -> Grounded {
        let (q, _) = split(y);
        let k = self.lowest(&q, &Turn::of(q[3])).1;
        Grounded { part: self.outlines.get(k).map_or_else(String::new, |o| o.name.clone()), t_s }
    }

    /// Body Cg (toe frame) and its rate per hip angle, and the body angle's rate.
    fn body(&self, th: f64) -> (Vector2<f64>, Vector2<f64>, f64) {
        let (x, dx) = self.cg[0].eval(th);
        let (z, dz) = self.cg[1].eval(th);
        let (_, da) = self.body_angle.eval(th);
        (Vector2::new(x, z), Vector2::new(dx, dz), da)
    }
}

#[derive(Debug, Clone, Copy)]
struct Inertia {
    s: Vector2<f64>,
    s_d: Vector2<f64>,
    p: Vector2<f64>,
    p_d: Vector2<f64>,
    a: f64,
    a_d: f64,
    b: f64,
    b_d: f64,
    c: f64,
    c_d: f64,
}

/// `v` turned by `beta` (CCW).
#[inline]
pub(crate) fn rot(beta: f64, v: Vector2<f64>) -> Vector2<f64> {
    Turn::of(beta).apply(v)
}

/// A turn by an angle, its sine and cosine taken once for the many vectors a state turns
/// (the same figures as [`rot`] of each).
#[derive(Debug, Clone, Copy)]
struct Turn {
    sin: f64,
    cos: f64,
}

impl Turn {
    #[inline]
    fn of(angle_rad: f64) -> Turn {
        let (sin, cos) = angle_rad.sin_cos();
        Turn { sin, cos }
    }

    /// `v` turned (CCW).
    #[inline]
    fn apply(&self, v: Vector2<f64>) -> Vector2<f64> {
        Vector2::new(self.cos * v.x - self.sin * v.y, self.sin * v.x + self.cos * v.y)
    }
}

/// `v` turned a quarter turn CCW (J v).
#[inline]
pub(crate) fn perp(v: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-v.y, v.x)
}

// ---------------------------------------------------------------------------------------
// Modes and dynamics.
// ---------------------------------------------------------------------------------------

/// What a contact point does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Contact {
    /// Off the ground (or leaving it).
    Off,
    /// On the ground, not slipping.
    Stick,
    /// On the ground, slipping; the sign of the slip velocity (+x forward).
    Slide(f64),
}

/// What the hip does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hip {
    /// Held at the crouch (the tilt phase).
    Held,
    /// Free: the spring drives it.
    Free,
    /// Against its stop at the extended posture (after the take-off transition).
    Stopped,
    /// Against its stop at the crouch (a landing that flexes the hip that far).
    Crouched,
}

/// A contact mode: the hip and the two contact points (heel, toe tip).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// The hip.
    pub hip: Hip,
    /// Heel, toe tip.
    pub contacts: [Contact; 2],
}

impl Mode {
    /// Words for the phase list.
    pub fn label(&self) -> &'static str {
        match self.contacts {
            [Contact::Off, Contact::Off] => "no contact",
            [Contact::Off, Contact::Stick] => "pivot on the toe tip",
            [Contact::Stick, Contact::Off] => "pivot on the heel",
            [Contact::Stick, Contact::Stick] => "flat",
            [Contact::Off, Contact::Slide(_)] => "toe tip slipping",
            [Contact::Slide(_), Contact::Off] => "heel slipping",
            _ => "flat, slipping",
        }
    }

    fn on_ground(&self) -> bool {
        self.contacts.iter().any(|c| *c != Contact::Off)
    }
}

/// Settings of a simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Hold at the crouch before release, s.
    pub delay_s: f64,
    /// Coulomb coefficient.
    pub friction: f64,
    /// Radius of the contact circles at the heel and toe tip, m.
    pub contact_radius_m: f64,
    /// Clamp the toe flat (contacts never release or slip): the toe-flat estimate's assumption.
    pub clamp_toe: bool,
    /// Spacing of the recorded samples, s.
    pub sample_dt_s: f64,
    /// Relative and absolute tolerance of the integrator ([`RTOL`], [`ATOL`]).
    pub tolerances: (f64, f64),
    /// Time to which an event is located, s ([`EVENT_TIME_S`]).
    pub event_time_s: f64,
    /// Whether a lift-off is followed through the flight to the hip's stop
    /// ([`Jump::stop_impact`]); the take-off's own figures do not depend on it.
    pub follow_to_stop: bool,
}

impl Settings {
    /// The design's settings.
    pub fn of(design: &Design) -> Settings {
        Settings {
            delay_s: design.jump.delay_s,
            friction: design.jump.friction,
            contact_radius_m: design.fabrication.link_width_m / 2.0,
            clamp_toe: false,
            sample_dt_s: 0.5e-3,
            tolerances: (RTOL, ATOL),
            event_time_s: EVENT_TIME_S,
            follow_to_stop: true,
        }
    }
}

struct Dynamics<'a> {
    table: &'a Table,
    spring: f64,
    hip_rest: f64,
    hip_stop: f64,
    /// +1 when the hip angle falls toward the stop (thesis designs).
    stop_sign: f64,
    points: [Vector2<f64>; 2],
    r: f64,
    /// How far the parts' outlines stand higher than the design's plates: the toe's
    /// underside is where the contact circles' bottoms are (as the MJCF's spheres), so
    /// with circles of the link width's radius, none; with a smaller radius (a point
    /// contact), the difference, m.
    outline_lift_m: f64,
    mu: f64,
    /// The integrator's relative and absolute tolerance.
    tolerances: (f64, f64),
    /// Time to which an event is located, s.
    event_time_s: f64,
    /// A landing's crouch stop, rad: the hip may reach it, and either stop lets go where
    /// its force would pull ([`landing`]). `None` in a take-off.
    crouch_stop: Option<f64>,
}

/// One constraint row: its Jacobian, the velocity-product term (ȧ·v), and the direction
/// its force acts in (the row itself, or with friction for a sliding contact).
#[derive(Clone, Copy)]
struct Row {
    a: [f64; 4],
    bias: f64,
    force: [f64; 4],
}

/// At most four constraint rows: the hip's stop and three of the contacts' (flat on both
/// points: two normal rows and one tangential, [`Dynamics::rows`]).
const MAX_ROWS: usize = 4;

/// A mode's constraint rows, held on the stack (the contact solve runs at every stage of
/// every step).
#[derive(Clone, Copy)]
struct Rows {
    rows: [Row; MAX_ROWS],
    len: usize,
}

impl Rows {
    const EMPTY: Row = Row { a: [0.0; 4], bias: 0.0, force: [0.0; 4] };

    fn new() -> Rows {
        Rows { rows: [Rows::EMPTY; MAX_ROWS], len: 0 }
    }

    fn push(&mut self, row: Row) {
        self.rows[self.len] = row;
        self.len += 1;
    }
}

impl std::ops::Deref for Rows {
    type Target = [Row];

    fn deref(&self) -> &[Row] {
        &self.rows[..self.len]
    }
}

/// Solves [M −Fᵀ; A 0][x; λ] = [b; c]: the equations of motion with the rows as
/// constraints (x the accelerations, λ the forces), or at the velocity level an impact
/// (b = M v⁻, c = 0: x the velocities after it, λ the impulses). `None` where singular.
/// The system is 4 to 8 square, solved on the stack by its size.
fn kkt(mm: &[[f64; 4]; 4], b: [f64; 4], rows: &[Row], c: &[f64]) -> Option<Solved> {
    match rows.len() {
        0 => kkt_sized::<4>(mm, b, rows, c),
        1 => kkt_sized::<5>(mm, b, rows, c),
        2 => kkt_sized::<6>(mm, b, rows, c),
        3 => kkt_sized::<7>(mm, b, rows, c),
        4 => kkt_sized::<8>(mm, b, rows, c),
        _ => None,
    }
}

/// [`kkt`] for `N` = 4 + the number of rows, by [`crate::numeric::lu_solve`] (nalgebra's
/// LU with partial pivoting, to the bit).
fn kkt_sized<const N: usize>(mm: &[[f64; 4]; 4], b: [f64; 4], rows: &[Row], c: &[f64]) -> Option<Solved> {
    let mut k = [[0.0; N]; N];
    let mut rhs = [0.0; N];
    for (k_row, m_row) in k.iter_mut().zip(mm) {
        k_row[..4].copy_from_slice(m_row);
    }
    rhs[..4].copy_from_slice(&b);
    for (r, row) in rows.iter().enumerate() {
        for (k_row, f) in k.iter_mut().zip(row.force) {
            k_row[4 + r] = -f;
        }
        k[4 + r][..4].copy_from_slice(&row.a);
        rhs[4 + r] = c[r];
    }
    let x = crate::numeric::lu_solve(k, rhs)?;
    if !x.iter().all(|v| v.is_finite()) {
        return None;
    }
    let mut lambda = [0.0; MAX_ROWS];
    lambda[..rows.len()].copy_from_slice(&x[4..]);
    Some(Solved { acc: [x[0], x[1], x[2], x[3]], lambda })
}

/// How far a sticking contact's force lies outside the friction cone, N (≤ 0 inside).
/// Flat on both points, the cone is the total's, counted once (at the toe tip, k = 1).
fn cone_excess(contacts: &[Contact; 2], f: &Forces, mu: f64, k: usize) -> Option<f64> {
    if contacts[k] != Contact::Stick {
        return None;
    }
    if contacts.iter().all(|c| *c == Contact::Stick) {
        return (k == 1).then(|| (f.heel_t + f.tip_t).abs() - mu * (f.heel_n + f.tip_n));
    }
    let (n, t) = if k == 0 { (f.heel_n, f.heel_t) } else { (f.tip_n, f.tip_t) };
    Some(t.abs() - mu * n)
}

/// A mode's solve at a state: its accelerations and multipliers with its rows, `None`
/// where singular ([`Dynamics::solve`]).
type ModeSolve = Option<(Solved, Rows)>;

/// The solved accelerations and the multipliers of a mode.
#[derive(Clone, Copy)]
struct Solved {
    acc: [f64; 4],
    /// Per row, in the order of [`Dynamics::rows`] (0 past the last).
    lambda: [f64; MAX_ROWS],
}

/// Heel and toe tip normal and tangential forces, N.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Forces {
    /// Heel normal force.
    pub heel_n: f64,
    /// Heel tangential force (+x).
    pub heel_t: f64,
    /// Toe tip normal force.
    pub tip_n: f64,
    /// Toe tip tangential force (+x).
    pub tip_t: f64,
}

impl Dynamics<'_> {
    /// The mass matrix with the toe turned by `turn` (of q's β).
    fn mass_matrix(&self, turn: &Turn, m: &Inertia) -> [[f64; 4]; 4] {
        let u = turn.apply(m.p);
        let w = perp(turn.apply(m.s));
        let mt = self.table.mass_kg;
        [[m.c, u.x, u.y, m.b], [u.x, mt, 0.0, w.x], [u.y, 0.0, mt, w.y], [m.b, w.x, w.y, m.a]]
    }

    /// Generalised forces less the velocity terms: Q − h.
    fn rhs(&self, q: &[f64; 4], v: &[f64; 4], turn: &Turn, m: &Inertia) -> [f64; 4] {
        let (th_d, xd, zd, bd) = (v[0], v[1], v[2], v[3]);
        let xdot = Vector2::new(xd, zd);
        let rjp_minus = perp(turn.apply(m.p - m.s_d));
        let h_th = 0.5 * m.c_d * th_d * th_d - 0.5 * m.a_d * bd * bd + xdot.dot(&rjp_minus) * bd;
        let hx = turn.apply(m.p_d) * th_d * th_d + perp(turn.apply(m.p + m.s_d)) * th_d * bd
            - turn.apply(m.s) * bd * bd;
        let h_b = m.b_d * th_d * th_d + m.a_d * th_d * bd - xdot.dot(&rjp_minus) * th_d;
        let g = G_MPS2;
        let q_th = -g * turn.apply(m.s_d).y - self.spring * (q[0] - self.hip_rest);
        let q_z = -self.table.mass_kg * g;
        let q_b = -g * turn.apply(m.s).x;
        [q_th - h_th, -hx.x, q_z - hx.y, q_b - h_b]
    }

    /// Contact point k's centre offset R(β)c_k.
    fn rc(&self, turn: &Turn, k: usize) -> Vector2<f64> {
        turn.apply(self.points[k])
    }

    fn gap(&self, q: &[f64; 4], turn: &Turn, k: usize) -> f64 {
        q[2] + self.rc(turn, k).y - self.r
    }

    fn normal_row(&self, turn: &Turn, v: &[f64; 4], k: usize) -> ([f64; 4], f64) {
        let rc = self.rc(turn, k);
        ([0.0, 0.0, 1.0, rc.x], -rc.y * v[3] * v[3])
    }

    fn tangent_row(&self, turn: &Turn, v: &[f64; 4], k: usize) -> ([f64; 4], f64) {
        let rc = self.rc(turn, k);
        ([0.0, 1.0, 0.0, self.r - rc.y], -rc.x * v[3] * v[3])
    }

    fn rows(&self, turn: &Turn, v: &[f64; 4], mode: &Mode) -> Rows {
        let mut rows = Rows::new();
        if mode.hip != Hip::Free {
            let e = [1.0, 0.0, 0.0, 0.0];
            rows.push(Row { a: e, bias: 0.0, force: e });
        }
        let both = mode.contacts.iter().all(|c| *c != Contact::Off);
        for k in 0..2 {
            match mode.contacts[k] {
                Contact::Off => {}
                Contact::Stick => {
                    let (n, nb) = self.normal_row(turn, v, k);
                    rows.push(Row { a: n, bias: nb, force: n });
                    // Flat on both points, one tangential row (the two are the same).
                    if !both || k == 1 {
                        let (t, tb) = self.tangent_row(turn, v, k);
                        rows.push(Row { a: t, bias: tb, force: t });
                    }
                }
                Contact::Slide(s) => {
                    let (n, nb) = self.normal_row(turn, v, k);
                    let (t, _) = self.tangent_row(turn, v, k);
                    let f = std::array::from_fn(|i| n[i] - self.mu * s * t[i]);
                    rows.push(Row { a: n, bias: nb, force: f });
                }
            }
        }
        rows
    }

    /// Accelerations and multipliers in a mode; `None` where the system is singular.
    fn solve(&self, q: &[f64; 4], v: &[f64; 4], mode: &Mode) -> ModeSolve {
        let m = self.table.at(q[0]);
        let turn = Turn::of(q[3]);
        let mm = self.mass_matrix(&turn, &m);
        let f = self.rhs(q, v, &turn, &m);
        let rows = self.rows(&turn, v, mode);
        let mut rhs = [0.0; MAX_ROWS];
        for (c, r) in rhs.iter_mut().zip(rows.iter()) {
            *c = -r.bias;
        }
        let s = kkt(&mm, f, &rows, &rhs[..rows.len()])?;
        Some((s, rows))
    }

    /// Contact forces of a solved mode.
    fn forces(&self, mode: &Mode, s: &Solved) -> Forces {
        let mut f = Forces::default();
        let mut i = usize::from(mode.hip != Hip::Free);
        let both = mode.contacts.iter().all(|c| *c != Contact::Off);
        for k in 0..2 {
            let (n, t) = match mode.contacts[k] {
                Contact::Off => (0.0, 0.0),
                Contact::Stick => {
                    let n = s.lambda[i];
                    i += 1;
                    if !both || k == 1 {
                        let t = s.lambda[i];
                        i += 1;
                        (n, t)
                    } else {
                        (n, 0.0)
                    }
                }
                Contact::Slide(sg) => {
                    let n = s.lambda[i];
                    i += 1;
                    (n, -self.mu * sg * n)
                }
            };
            if k == 0 {
                (f.heel_n, f.heel_t) = (n, t);
            } else {
                (f.tip_n, f.tip_t) = (n, t);
            }
        }
        f
    }

    fn slip_velocity(&self, turn: &Turn, v: &[f64; 4], k: usize) -> f64 {
        let (t, _) = self.tangent_row(turn, v, k);
        (0..4).map(|i| t[i] * v[i]).sum()
    }

    fn normal_velocity(&self, turn: &Turn, v: &[f64; 4], k: usize) -> f64 {
        let (n, _) = self.normal_row(turn, v, k);
        (0..4).map(|i| n[i] * v[i]).sum()
    }

    /// The event functions of a mode: each is positive while the mode holds and crosses
    /// zero where it ends. (value, what happens).
    fn events(&self, y: &State, mode: &Mode, clamp: bool) -> Vec<(f64, Event)> {
        let (q, v) = split(y);
        self.events_solved(y, mode, clamp, || self.solve(&q, &v, mode))
    }

    /// [`Dynamics::events`] with the mode's solve at `y` given as `solve`, called at most
    /// once (the integrator's last stage of a step is at the step's end, [`Segment`]).
    fn events_solved(
        &self,
        y: &State,
        mode: &Mode,
        clamp: bool,
        solve: impl FnOnce() -> ModeSolve,
    ) -> Vec<(f64, Event)> {
        let (q, v) = split(y);
        let unstop = self.crouch_stop.is_some() && matches!(mode.hip, Hip::Stopped | Hip::Crouched);
        let solved = if unstop || !clamp { solve() } else { None };
        let turn = Turn::of(q[3]);
        let mut ev = Vec::with_capacity(6);
        if mode.hip == Hip::Free {
            ev.push((self.stop_sign * (q[0] - self.hip_stop), Event::Stop));
            if let Some(hc) = self.crouch_stop {
                ev.push((self.stop_sign * (hc - q[0]), Event::CrouchStop));
            }
        }
        // A landing's stop lets go where its force would pull the hip onto it.
        if unstop && let Some((s, _)) = &solved {
            let push = if mode.hip == Hip::Stopped { self.stop_sign } else { -self.stop_sign };
            ev.push((push * s.lambda[0], Event::Unstop));
        }
        // A part other than the toe comes down onto the ground (the body's box, a link's
        // capsule): the model's contacts are the heel and the toe tip alone.
        ev.push((self.table.lowest(&q, &turn).0 + self.outline_lift_m, Event::Fell));
        if clamp {
            return ev;
        }
        let f = solved.as_ref().map(|(s, _)| self.forces(mode, s));
        for k in 0..2 {
            match mode.contacts[k] {
                Contact::Off => ev.push((self.gap(&q, &turn, k), Event::Touchdown(k))),
                Contact::Stick | Contact::Slide(_) => {
                    let Some(f) = f else { continue };
                    let n = if k == 0 { f.heel_n } else { f.tip_n };
                    ev.push((n, Event::Release(k)));
                    match mode.contacts[k] {
                        Contact::Stick => {
                            if let Some(e) = cone_excess(&mode.contacts, &f, self.mu, k) {
                                ev.push((-e, Event::Slip));
                            }
                        }
                        Contact::Slide(s) => {
                            ev.push((s * self.slip_velocity(&turn, &v, k), Event::StopSliding))
                        }
                        Contact::Off => {}
                    }
                }
            }
        }
        ev
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Event {
    Stop,
    CrouchStop,
    Unstop,
    Fell,
    Touchdown(usize),
    Release(usize),
    Slip,
    StopSliding,
}

impl Event {
    /// Events whose function only ever falls through zero once (the hip reaching its
    /// stop, the body reaching the ground) count even when they start at zero; the
    /// others must first move clear of it (a point just released starts at the ground).
    fn always_armed(self) -> bool {
        matches!(self, Event::Stop | Event::CrouchStop | Event::Fell)
    }
}

fn split(y: &State) -> ([f64; 4], [f64; 4]) {
    ([y[0], y[1], y[2], y[3]], [y[4], y[5], y[6], y[7]])
}

fn join(q: &[f64; 4], v: &[f64; 4]) -> State {
    State::from_column_slice(&[q[0], q[1], q[2], q[3], v[0], v[1], v[2], v[3]])
}

/// The ODE of one mode, with event detection after each accepted step.
struct Segment<'a, 'b> {
    dyn_: &'a Dynamics<'b>,
    mode: Mode,
    clamp: bool,
    log: &'a RefCell<EventLog>,
    /// The state of the last evaluation and the mode's solve there. The integrator's last
    /// stage of a step is at the step's end, where the events are then taken: they reuse it.
    last: Cell<Option<(State, ModeSolve)>>,
}

impl<'a, 'b> Segment<'a, 'b> {
    fn new(dyn_: &'a Dynamics<'b>, mode: Mode, clamp: bool, log: &'a RefCell<EventLog>) -> Self {
        Segment { dyn_, mode, clamp, log, last: Cell::new(None) }
    }
}

/// Whether two states are the same to the bit.
fn same_state(a: &State, b: &State) -> bool {
    a.iter().zip(b.iter()).all(|(x, y)| x.to_bits() == y.to_bits())
}

#[derive(Debug, Default)]
struct EventLog {
    /// Values at the last accepted step, and whether each is armed (has been clearly positive).
    last: Vec<(f64, bool)>,
    last_t: f64,
    /// The interval where an event function changed sign.
    hit: Option<(f64, f64)>,
}

const ARM: f64 = 1e-9;

impl System<f64, State> for Segment<'_, '_> {
    fn system(&self, _t: f64, y: &State, dy: &mut State) {
        let (q, v) = split(y);
        let solved = self.dyn_.solve(&q, &v, &self.mode);
        self.last.set(Some((*y, solved)));
        let acc = match solved {
            Some((s, _)) => s.acc,
            None => [f64::NAN; 4],
        };
        for i in 0..4 {
            dy[i] = v[i];
            dy[4 + i] = if acc[i].is_finite() { acc[i] } else { 0.0 };
        }
    }

    fn solout(&mut self, t: f64, y: &State, _dy: &State) -> bool {
        let mut log = self.log.borrow_mut();
        let (q, v) = split(y);
        let last = self.last.get().filter(|(at, _)| same_state(at, y));
        let now = self.dyn_.events_solved(y, &self.mode, self.clamp, || match last {
            Some((_, solved)) => solved,
            None => self.dyn_.solve(&q, &v, &self.mode),
        });
        let mut hit = false;
        if log.last.len() == now.len() {
            for (i, (v, _)) in now.iter().enumerate() {
                let (_, armed) = log.last[i];
                if armed && *v <= 0.0 {
                    hit = true;
                }
            }
        }
        let prev_t = log.last_t;
        let next: Vec<(f64, bool)> = now
            .iter()
            .enumerate()
            .map(|(i, (v, e))| (*v, log.last.get(i).is_some_and(|x| x.1) || *v > ARM || e.always_armed()))
            .collect();
        log.last = next;
        log.last_t = t;
        if hit {
            log.hit = Some((prev_t, t));
        }
        hit
    }
}

// ---------------------------------------------------------------------------------------
// The simulation.
// ---------------------------------------------------------------------------------------

/// One recorded instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time from the release of the hip, s.
    pub t_s: f64,
    /// Phase index into [`Jump::phases`].
    pub phase: usize,
    /// Hip angle, rad.
    pub hip_rad: f64,
    /// Toe pitch, rad (CCW +; negative: tipped forward).
    pub tilt_rad: f64,
    /// Toe frame origin (the Tmt joint's centre line), m.
    pub toe_xz_m: Vector2<f64>,
    /// System Cg, m.
    pub cg_m: Vector2<f64>,
    /// System Cg velocity, m/s.
    pub cg_v_mps: Vector2<f64>,
    /// Body pitch rate, rad/s.
    pub omega_body_radps: f64,
    /// Contact forces.
    pub forces: Forces,
    /// Kinetic energy, J.
    pub kinetic_j: f64,
    /// Potential energy (gravity, from the toe frame's origin at z = 0, and the hip spring), J.
    pub potential_j: f64,
    /// The generalised coordinates q = (θ_hip rad, x m, z m, β rad) (the module doc).
    pub q: [f64; 4],
    /// Their rates q̇ (rad/s, m/s, m/s, rad/s).
    pub qd: [f64; 4],
    /// Their accelerations q̈ in the sample's mode (rad/s², m/s², m/s², rad/s²).
    pub qdd: [f64; 4],
}

/// The hip reaching its extended stop: a plastic impact (thesis eq. 3.8), on the ground
/// (the take-off transition) or in flight after lift-off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopImpact {
    /// Time from the release, s.
    pub t_s: f64,
    /// Whether it came after lift-off.
    pub in_flight: bool,
    /// q at the impact (the module doc's coordinates).
    pub q: [f64; 4],
    /// q̇ just before it.
    pub qd_before: [f64; 4],
    /// q̇ just after it.
    pub qd_after: [f64; 4],
}

/// How a simulation ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ending {
    /// No contact carries load any more.
    LiftOff,
    /// A part other than the toe came down onto the ground before lift-off: the body (the
    /// leg fell over) or a link ([`Jump::grounded`] says which). The model's contacts are
    /// the heel and the toe tip alone, so the simulation ends there.
    Fell,
    /// Still on the ground at the time limit.
    Timeout,
    /// The equations of motion could not be solved (a singular or chattering state).
    Failed,
}

/// The simulated take-off.
#[derive(Debug, Clone, PartialEq)]
pub struct Jump {
    /// Hold at the crouch, s.
    pub delay_s: f64,
    /// How it ended.
    pub ending: Ending,
    /// Lift-off time from the release, s.
    pub liftoff_s: f64,
    /// System Cg velocity at lift-off, m/s.
    pub v_mps: Vector2<f64>,
    /// Body pitch rate at lift-off (after the transition), rad/s.
    pub omega_radps: f64,
    /// Hip angle at lift-off, rad.
    pub hip_at_liftoff_rad: f64,
    /// Toe pitch at the release of the hip, rad (CCW +).
    pub tilt_at_release_rad: f64,
    /// Both contact points left the ground together.
    pub dynamically_stable: bool,
    /// Largest |F_t|/F_n needed while sticking (μ while sliding).
    pub max_friction_ratio: f64,
    /// Whether a contact slipped.
    pub slips: bool,
    /// The thesis's phases: (name, start from the release, s).
    pub phases: Vec<(String, f64)>,
    /// Contact modes: (label, start s).
    pub contacts: Vec<(String, f64)>,
    /// Recorded samples.
    pub samples: Vec<Sample>,
    /// Whether the take-off transition (the hip stop) came before lift-off.
    pub reached_stop: bool,
    /// Body velocity just before the stop, m/s (when it was reached).
    pub v_body_at_stop_mps: Option<Vector2<f64>>,
    /// Why the simulation stopped short, when it did (ending `Failed`).
    pub failure: Option<String>,
    /// The hip's impact at its extended stop: at the take-off transition, or, when the
    /// leg leaves the ground first, in the flight that follows (a massed run only).
    pub stop_impact: Option<StopImpact>,
    /// The part that came down onto the ground (ending [`Ending::Fell`]).
    pub grounded: Option<Grounded>,
}

/// A time from the release in words: "0.006 s after the release", "0.014 s before the
/// release (in the hold)".
pub fn from_release(t_s: f64) -> String {
    if t_s < 0.0 {
        format!("{:.3} s before the release (in the hold)", -t_s)
    } else {
        format!("{t_s:.3} s after the release")
    }
}

/// A part other than the toe reaching the ground, where a simulation ends.
#[derive(Debug, Clone, PartialEq)]
pub struct Grounded {
    /// The part: `body`, or a link such as `ankle_coupler`.
    pub part: String,
    /// When, s (a take-off: from the release; a landing: from touch-down).
    pub t_s: f64,
}

impl Jump {
    /// |V| at lift-off, m/s.
    pub fn speed_mps(&self) -> f64 {
        self.v_mps.norm()
    }

    /// Direction of V from +x, degrees.
    pub fn angle_deg(&self) -> f64 {
        self.v_mps.y.atan2(self.v_mps.x).to_degrees()
    }
}

/// Errors of a simulation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum JumpError {
    /// No spring: the hip has nothing to drive it.
    #[error("no spring: give [actuator] spring or target_takeoff_speed")]
    NoSpring,
    /// The leg's mass table cannot be made: the linkage does not assemble over the stroke.
    /// (An integrator that stops part-way is not an error: the [`Jump`] ends
    /// [`Ending::Failed`] and says why in `failure`.)
    #[error("the linkage does not assemble over the stroke, so its motion cannot be tabulated")]
    NoTable,
}

fn dense(model: &ContinuousOutputModel<f64, State>, t: f64) -> Option<State> {
    if !t.is_finite() {
        return None;
    }
    model.evaluate(t)
}

fn body_omega(table: &Table, y: &State) -> f64 {
    let (_, _, da) = table.body(y[0]);
    y[7] + da * y[4]
}

fn system_cg(table: &Table, y: &State) -> (Vector2<f64>, Vector2<f64>) {
    let m = table.at(y[0]);
    let x = Vector2::new(y[1], y[2]);
    let xd = Vector2::new(y[5], y[6]);
    let turn = Turn::of(y[3]);
    let pos = x + turn.apply(m.s) / table.mass_kg;
    let vel = xd + (perp(turn.apply(m.s)) * y[7] + turn.apply(m.p) * y[4]) / table.mass_kg;
    (pos, vel)
}

/// Simulates the take-off of a leg from rest in the crouch (see the module doc). The
/// spring is the design's, or the one sized for the target speed.
pub fn simulate(design: &Design, table: &Table, settings: &Settings) -> Result<Jump, JumpError> {
    let spring = table.spring_nm_per_rad.ok_or(JumpError::NoSpring)?;
    let g = &design.gear;
    let (hc, he) = (g.crouch.hip_rad, g.extended.hip_rad);
    let dy = Dynamics {
        table,
        spring,
        hip_rest: he,
        hip_stop: he,
        stop_sign: if hc > he { 1.0 } else { -1.0 },
        points: [Vector2::new(-design.segments.heel_m, 0.0), Vector2::new(design.segments.toe_m, 0.0)],
        r: settings.contact_radius_m,
        outline_lift_m: design.fabrication.link_width_m / 2.0 - settings.contact_radius_m,
        mu: settings.friction,
        tolerances: settings.tolerances,
        event_time_s: settings.event_time_s,
        crouch_stop: None,
    };
    let delay = settings.delay_s.max(0.0);
    // Internal time τ = t + delay (τ ≥ 0 for the integrator's dense output).
    let q0 = [hc, 0.0, settings.contact_radius_m, 0.0];
    let mut y = join(&q0, &[0.0; 4]);
    let mut tau = 0.0;
    let mut hip = if delay > 0.0 { Hip::Held } else { Hip::Free };
    let mut mode = choose_mode(&dy, &y, hip, settings.clamp_toe)
        .unwrap_or(Mode { hip, contacts: [Contact::Stick, Contact::Stick] });
    let mut jump = Jump {
        delay_s: delay,
        ending: Ending::Timeout,
        liftoff_s: f64::NAN,
        v_mps: Vector2::zeros(),
        omega_radps: 0.0,
        hip_at_liftoff_rad: f64::NAN,
        tilt_at_release_rad: 0.0,
        dynamically_stable: false,
        max_friction_ratio: 0.0,
        slips: false,
        phases: vec![],
        contacts: vec![(mode.label().to_string(), -delay)],
        samples: vec![],
        reached_stop: false,
        v_body_at_stop_mps: None,
        failure: None,
        stop_impact: None,
        grounded: None,
    };
    if delay > 0.0 {
        jump.phases.push(("tilt".into(), -delay));
    } else {
        jump.phases.push(("extension".into(), 0.0));
    }
    let mut next_sample = 0.0;
    let mut switches = 0usize;
    // When each point (heel, toe tip) last left the ground.
    let mut left = [f64::NAN; 2];
    note_slip(&mut jump, &mode, settings.friction);
    let mut prev_contacts = mode.contacts;
    let t_max = delay + MAX_TIME_S;
    loop {
        switches += 1;
        if switches > 2000 {
            jump.ending = Ending::Failed;
            jump.failure = Some("the contact mode changed over 2000 times (chatter)".into());
            break;
        }
        let t_end = if hip == Hip::Held { delay } else { t_max };
        if t_end - tau <= 0.0 && hip == Hip::Held {
            // Release now.
            hip = Hip::Free;
            jump.tilt_at_release_rad = y[3];
            jump.phases.push(("extension".into(), 0.0));
            mode = next_mode(&dy, &mut y, hip, settings.clamp_toe, None).unwrap_or(Mode { hip, ..mode });
            note_slip(&mut jump, &mode, settings.friction);
            if mode.contacts != prev_contacts {
                jump.contacts.push((mode.label().to_string(), 0.0));
                for k in 0..2 {
                    if prev_contacts[k] != Contact::Off && mode.contacts[k] == Contact::Off {
                        left[k] = 0.0;
                    }
                }
                prev_contacts = mode.contacts;
            }
            continue;
        }
        let log = RefCell::new(EventLog::default());
        {
            let mut l = log.borrow_mut();
            l.last = dy
                .events(&y, &mode, settings.clamp_toe)
                .iter()
                .map(|(v, e)| (*v, *v > ARM || e.always_armed()))
                .collect();
            l.last_t = tau;
        }
        // An event that holds already (the hip at its stop as a contact changes): now.
        let due = dy
            .events(&y, &mode, settings.clamp_toe)
            .iter()
            .find(|(v, e)| e.always_armed() && *v <= 0.0)
            .map(|(_, e)| *e);
        let seg = Segment::new(&dy, mode, settings.clamp_toe, &log);
        let mut stepper = stepper(seg, tau, t_end, y);
        let mut cont = ContinuousOutputModel::default();
        if due.is_none()
            && let Err(e) = stepper.integrate_with_continuous_output_model(&mut cont)
        {
            // A state the rigid model cannot carry on from (a singular or stiff one): the
            // simulation ends there and says so, rather than failing the whole analysis.
            jump.ending = Ending::Failed;
            jump.failure = Some(format!(
                "the integrator stopped at t = {:.4} s ({}) in mode {}",
                tau - delay,
                e,
                mode.label()
            ));
            break;
        }
        let hit = log.borrow().hit;
        let seg_end = match (due, hit) {
            (Some(e), _) => (tau, Some(e)),
            (None, None) => (t_end, None),
            (None, Some((a, b))) => locate(&dy, &cont, &mode, settings.clamp_toe, &y, a, b),
        };
        // Record samples over this segment.
        let (t_stop, event) = seg_end;
        while next_sample <= t_stop && due.is_none() {
            if let Some(st) = dense(&cont, next_sample.max(tau)) {
                push_sample(&dy, &mut jump, &st, next_sample - delay, &mode, settings.clamp_toe);
            }
            next_sample += settings.sample_dt_s;
        }
        let last = stepper.y_out().last().copied();
        let y_end = if due.is_some() {
            Some(y)
        } else if event.is_some() {
            dense(&cont, t_stop)
        } else {
            dense(&cont, t_stop).or(last)
        };
        let Some(y_end) = y_end.or(if t_stop <= tau { Some(y) } else { None }) else {
            jump.ending = Ending::Failed;
            break;
        };
        // Friction demand over the segment (at the samples and the end).
        track_friction(&dy, &mut jump, &y_end, &mode, settings.clamp_toe);
        y = y_end;
        tau = t_stop;
        let t_now = tau - delay;
        match event {
            None => {
                if hip == Hip::Held {
                    continue; // the release, at the top of the loop
                }
                jump.ending = Ending::Timeout;
                break;
            }
            Some(Event::Fell) => {
                jump.ending = Ending::Fell;
                jump.grounded = Some(table.grounded(&y, t_now));
                push_sample(&dy, &mut jump, &y, t_now, &mode, settings.clamp_toe);
                break;
            }
            Some(Event::Stop) => {
                jump.reached_stop = true;
                let (_, vb) = body_velocity(table, &y);
                jump.v_body_at_stop_mps = Some(vb);
                jump.phases.push(("take-off transition".into(), t_now));
                hip = Hip::Stopped;
                if !table.massed {
                    // The thesis's transition: the leg's mass joins the body by momentum.
                    finish_massless(table, &mut jump, &y, t_now);
                    for (l, c) in left.iter_mut().zip(mode.contacts) {
                        if c != Contact::Off {
                            *l = t_now;
                        }
                    }
                    jump.dynamically_stable = (left[0] - left[1]).abs() <= TOGETHER_S;
                    break;
                }
                let before = y;
                y = impact(&dy, &y, hip, settings.clamp_toe);
                let (q, qd_before) = split(&before);
                jump.stop_impact =
                    Some(StopImpact { t_s: t_now, in_flight: false, q, qd_before, qd_after: split(&y).1 });
            }
            Some(Event::Touchdown(_)) => {
                y = impact(&dy, &y, hip, settings.clamp_toe);
            }
            Some(_) => {}
        }
        let before = mode;
        let ended = event.map(|e| (&before, e));
        mode = match next_mode(&dy, &mut y, hip, settings.clamp_toe, ended) {
            Some(m) => m,
            None if !table.massed && !settings.clamp_toe => Mode { hip, contacts: [Contact::Off; 2] },
            None => {
                jump.ending = Ending::Failed;
                break;
            }
        };
        note_slip(&mut jump, &mode, settings.friction);
        if mode.contacts != prev_contacts {
            jump.contacts.push((mode.label().to_string(), t_now));
            for k in 0..2 {
                if prev_contacts[k] != Contact::Off && mode.contacts[k] == Contact::Off {
                    left[k] = t_now;
                }
            }
            prev_contacts = mode.contacts;
        }
        if !mode.on_ground() {
            jump.dynamically_stable = (left[0] - left[1]).abs() <= TOGETHER_S;
            jump.phases.push(("lift-off".into(), t_now));
            if table.massed {
                let (_, v) = system_cg(table, &y);
                jump.v_mps = v;
                jump.omega_radps = body_omega(table, &y);
                jump.liftoff_s = t_now;
                jump.hip_at_liftoff_rad = y[0];
                jump.ending = Ending::LiftOff;
                if !jump.reached_stop && !settings.clamp_toe && settings.follow_to_stop {
                    jump.stop_impact = flight_to_stop(&dy, &y, tau, delay);
                }
            } else {
                finish_massless(table, &mut jump, &y, t_now);
            }
            push_sample(&dy, &mut jump, &y, t_now, &mode, settings.clamp_toe);
            break;
        }
    }
    Ok(jump)
}

/// The integrator of one mode's segment from `t0` to `t1` (the module doc's settings).
fn stepper<'a, 'b>(seg: Segment<'a, 'b>, t0: f64, t1: f64, y: State) -> Dopri5<f64, State, Segment<'a, 'b>> {
    let (rtol, atol) = seg.dyn_.tolerances;
    Dopri5::from_param(
        seg,
        t0,
        t1,
        1e-3,
        y,
        rtol,
        atol,
        0.9,
        0.04,
        0.2,
        10.0,
        MAX_STEP_S,
        0.0,
        200_000,
        1000,
        OutputType::Continuous,
    )
}

/// The earliest event of a mode in (a, b], by bisection on the dense output to the
/// settings' event time ([`EVENT_TIME_S`]):
/// (its time, the event).
fn locate(
    dy: &Dynamics,
    cont: &ContinuousOutputModel<f64, State>,
    mode: &Mode,
    clamp: bool,
    y: &State,
    a: f64,
    b: f64,
) -> (f64, Option<Event>) {
    let armed: Vec<bool> = {
        let st0 = dense(cont, a).unwrap_or(*y);
        dy.events(&st0, mode, clamp).iter().map(|(v, _)| *v > ARM).collect()
    };
    let crossed = |t: f64| -> Option<Event> {
        let st = dense(cont, t)?;
        dy.events(&st, mode, clamp)
            .iter()
            .zip(&armed)
            .find(|((v, _), arm)| **arm && *v <= 0.0)
            .map(|((_, e), _)| *e)
    };
    let (mut lo, mut hi) = (a, b);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if crossed(mid).is_some() {
            hi = mid;
        } else {
            lo = mid;
        }
        if hi - lo < dy.event_time_s {
            break;
        }
    }
    (hi, crossed(hi))
}

/// Longest flight followed after lift-off for the hip to reach its stop, s.
const FLIGHT_TO_STOP_S: f64 = 0.25;

/// After lift-off (state `y` at internal time `tau`): the flight, hip free, until the hip
/// reaches its extended stop, and the plastic impact there. `None` where a point touches
/// down first, the stop is not reached within [`FLIGHT_TO_STOP_S`], or the integrator fails.
fn flight_to_stop(dy: &Dynamics, y: &State, tau: f64, delay: f64) -> Option<StopImpact> {
    let mode = Mode { hip: Hip::Free, contacts: [Contact::Off; 2] };
    let log = RefCell::new(EventLog::default());
    {
        let mut l = log.borrow_mut();
        l.last = dy.events(y, &mode, false).iter().map(|(v, e)| (*v, *v > ARM || e.always_armed())).collect();
        l.last_t = tau;
    }
    let seg = Segment::new(dy, mode, false, &log);
    let mut stepper = stepper(seg, tau, tau + FLIGHT_TO_STOP_S, *y);
    let mut cont = ContinuousOutputModel::default();
    stepper.integrate_with_continuous_output_model(&mut cont).ok()?;
    let (a, b) = log.borrow().hit?;
    let (t, event) = locate(dy, &cont, &mode, false, y, a, b);
    if event != Some(Event::Stop) {
        return None;
    }
    let before = dense(&cont, t)?;
    let after = impact(dy, &before, Hip::Stopped, false);
    let (q, v) = split(&before);
    Some(StopImpact { t_s: t - delay, in_flight: true, q, qd_before: v, qd_after: split(&after).1 })
}

/// The body's Cg position and velocity (world).
fn body_velocity(table: &Table, y: &State) -> (Vector2<f64>, Vector2<f64>) {
    let (cg, dcg, _) = table.body(y[0]);
    let pos = Vector2::new(y[1], y[2]) + rot(y[3], cg);
    let vel = Vector2::new(y[5], y[6]) + perp(rot(y[3], cg)) * y[7] + rot(y[3], dcg) * y[4];
    (pos, vel)
}

/// The massless variant's take-off: the leg (at rest, massless until now) joins the body
/// by conservation of linear momentum (eq. 3.8) and of angular momentum about the whole
/// robot's Cg (eq. 3.9).
fn finish_massless(table: &Table, jump: &mut Jump, y: &State, t_now: f64) {
    let (pb, vb) = body_velocity(table, y);
    let wb = body_omega(table, y);
    let (mb, m_total) = (table.body_kg, table.full_mass_kg);
    jump.v_mps = vb * mb / m_total;
    // The whole robot's Cg and its inertia about it (parallel axes, from the toe frame).
    let c = Vector2::new(table.full_s[0].eval(y[0]).0, table.full_s[1].eval(y[0]).0) / m_total;
    let i_g = table.full_a.eval(y[0]).0 - m_total * c.norm_squared();
    let rg = Vector2::new(y[1], y[2]) + rot(y[3], c);
    let d = pb - rg;
    let l = table.body_inertia_kgm2 * wb + mb * (d.x * vb.y - d.y * vb.x);
    jump.omega_radps = l / i_g;
    jump.liftoff_s = t_now;
    jump.hip_at_liftoff_rad = y[0];
    jump.ending = Ending::LiftOff;
}

impl Dynamics<'_> {
    /// Kinetic and potential energy at a state, J.
    fn energy(&self, y: &State) -> (f64, f64) {
        let (q, v) = split(y);
        let m = self.table.at(q[0]);
        let turn = Turn::of(q[3]);
        let mm = self.mass_matrix(&turn, &m);
        let mut t = 0.0;
        for i in 0..4 {
            for j in 0..4 {
                t += 0.5 * v[i] * mm[i][j] * v[j];
            }
        }
        let vg = G_MPS2 * (self.table.mass_kg * q[2] + turn.apply(m.s).y);
        (t, vg + 0.5 * self.spring * (q[0] - self.hip_rest).powi(2))
    }
}

fn push_sample(dy: &Dynamics, jump: &mut Jump, y: &State, t: f64, mode: &Mode, clamp: bool) {
    let (pos, vel) = system_cg(dy.table, y);
    let (kinetic_j, potential_j) = dy.energy(y);
    let (q, v) = split(y);
    let solved = dy.solve(&q, &v, mode);
    let forces = if mode.on_ground() || clamp {
        solved.as_ref().map(|(s, _)| dy.forces(mode, s)).unwrap_or_default()
    } else {
        Forces::default()
    };
    let qdd = solved.map_or([f64::NAN; 4], |(s, _)| s.acc);
    if let Some(r) = friction_ratio(&forces).filter(|_| !clamp) {
        jump.max_friction_ratio = jump.max_friction_ratio.max(r);
    }
    jump.samples.push(Sample {
        t_s: t,
        phase: jump.phases.len().saturating_sub(1),
        hip_rad: y[0],
        tilt_rad: y[3],
        toe_xz_m: Vector2::new(y[1], y[2]),
        cg_m: pos,
        cg_v_mps: vel,
        omega_body_radps: body_omega(dy.table, y),
        forces,
        kinetic_j,
        potential_j,
        q,
        qd: v,
        qdd,
    });
}

/// Marks the jump as slipping when a contact of `mode` slides (then it needs μ itself):
/// wherever a mode is taken, the release's among them.
fn note_slip(jump: &mut Jump, mode: &Mode, friction: f64) {
    if mode.contacts.iter().any(|c| matches!(c, Contact::Slide(_))) {
        jump.slips = true;
        jump.max_friction_ratio = jump.max_friction_ratio.max(friction);
    }
}

/// |F_t|/F_n over both contacts, where the ground carries a load (1 µN or more).
fn friction_ratio(f: &Forces) -> Option<f64> {
    let n = f.heel_n + f.tip_n;
    (n > 1e-6).then(|| (f.heel_t + f.tip_t).abs() / n)
}

/// The friction needed at a segment's end (an event), beside the samples'.
fn track_friction(dy: &Dynamics, jump: &mut Jump, y: &State, mode: &Mode, clamp: bool) {
    let (q, v) = split(y);
    let Some((s, _)) = dy.solve(&q, &v, mode) else { return };
    if let Some(r) = friction_ratio(&dy.forces(mode, &s)).filter(|_| !clamp) {
        jump.max_friction_ratio = jump.max_friction_ratio.max(r);
    }
}

/// The candidate contact states of each point at a state.
fn candidates(dy: &Dynamics, q: &[f64; 4], v: &[f64; 4], k: usize) -> Vec<Contact> {
    let tol_gap = 1e-9;
    let tol_v = 1e-7;
    let turn = Turn::of(q[3]);
    if dy.gap(q, &turn, k) > tol_gap || dy.normal_velocity(&turn, v, k) > tol_v {
        return vec![Contact::Off];
    }
    let vt = dy.slip_velocity(&turn, v, k);
    if vt.abs() > tol_v {
        vec![Contact::Slide(vt.signum()), Contact::Off]
    } else {
        vec![Contact::Stick, Contact::Slide(1.0), Contact::Slide(-1.0), Contact::Off]
    }
}

/// Whether a mode may follow `prev` after `event` ended it: the contact whose force
/// reached zero leaves, a sticking contact that reached the friction cone does not stick
/// on, a sliding one that stopped does not slide on the same way (the state is a hair
/// past the event, within rounding of it, so this is decided by the event, not by the
/// rounding).
fn may_follow(m: &Mode, prev: Option<(&Mode, Event)>) -> bool {
    let Some((p, e)) = prev else { return true };
    match e {
        Event::Release(k) => m.contacts[k] == Contact::Off,
        Event::Slip => (0..2).all(|k| !(p.contacts[k] == Contact::Stick && m.contacts[k] == Contact::Stick)),
        Event::StopSliding => (0..2).all(|k| match (p.contacts[k], m.contacts[k]) {
            (Contact::Slide(a), Contact::Slide(b)) => a != b,
            _ => true,
        }),
        _ => true,
    }
}

/// The consistent contact mode at a state (see the module doc); `None` if none is.
fn choose_mode(dy: &Dynamics, y: &State, hip: Hip, clamp: bool) -> Option<Mode> {
    choose_mode_after(dy, y, hip, clamp, None)
}

fn choose_mode_after(
    dy: &Dynamics,
    y: &State,
    hip: Hip,
    clamp: bool,
    prev: Option<(&Mode, Event)>,
) -> Option<Mode> {
    match choose_mode_or_best(dy, y, hip, clamp, prev) {
        Some((m, true)) => Some(m),
        _ => None,
    }
}

/// The consistent contact mode at a state, or the least inconsistent one (`false`).
fn choose_mode_or_best(
    dy: &Dynamics,
    y: &State,
    hip: Hip,
    clamp: bool,
    prev: Option<(&Mode, Event)>,
) -> Option<(Mode, bool)> {
    let (q, v) = split(y);
    if clamp {
        return Some((Mode { hip, contacts: [Contact::Stick, Contact::Stick] }, true));
    }
    let (c0, c1) = (candidates(dy, &q, &v, 0), candidates(dy, &q, &v, 1));
    let mut modes = Vec::new();
    for a in &c0 {
        for b in &c1 {
            let both = *a != Contact::Off && *b != Contact::Off;
            let ok = match (a, b) {
                _ if !both => true,
                (Contact::Stick, Contact::Stick) => true,
                (Contact::Slide(x), Contact::Slide(y)) => x == y,
                _ => false,
            };
            if ok {
                modes.push(Mode { hip, contacts: [*a, *b] });
            }
        }
    }
    // More contacts first, sticking before sliding.
    let rank = |m: &Mode| {
        let on = m.contacts.iter().filter(|c| **c != Contact::Off).count();
        let slide = m.contacts.iter().filter(|c| matches!(c, Contact::Slide(_))).count();
        (2 - on) * 10 + slide
    };
    modes.sort_by_key(rank);
    modes.retain(|m| may_follow(m, prev));
    // The massless variant has no inertia of its own off the ground: flight is lift-off.
    if !dy.table.massed {
        modes.retain(|m| m.on_ground());
    }
    let turn = Turn::of(q[3]);
    // Strict: at an event the state is just past the crossing (a force a hair below zero),
    // and only rounding is forgiven.
    let tol_f = 1e-12 * dy.table.mass_kg * G_MPS2;
    let mut best: Option<(f64, Mode)> = None;
    for m in modes {
        let Some((s, _)) = dy.solve(&q, &v, &m) else { continue };
        let f = dy.forces(&m, &s);
        let mut viol = 0.0_f64;
        for k in 0..2 {
            let n = if k == 0 { f.heel_n } else { f.tip_n };
            match m.contacts[k] {
                Contact::Off => {
                    // A point at the ground must not accelerate into it.
                    if dy.gap(&q, &turn, k) <= 1e-9 && dy.normal_velocity(&turn, &v, k) <= 1e-7 {
                        let (row, bias) = dy.normal_row(&turn, &v, k);
                        let an: f64 = (0..4).map(|i| row[i] * s.acc[i]).sum::<f64>() + bias;
                        viol += (-an - 1e-12).max(0.0) * dy.table.mass_kg;
                    }
                }
                Contact::Stick => {
                    viol += (-n - tol_f).max(0.0);
                    viol += cone_excess(&m.contacts, &f, dy.mu, k).map_or(0.0, |e| (e - tol_f).max(0.0));
                }
                Contact::Slide(sg) => {
                    viol += (-n - tol_f).max(0.0);
                    if dy.slip_velocity(&turn, &v, k).abs() <= 1e-7 {
                        let (row, bias) = dy.tangent_row(&turn, &v, k);
                        let at: f64 = (0..4).map(|i| row[i] * s.acc[i]).sum::<f64>() + bias;
                        viol += (-sg * at - 1e-12).max(0.0) * dy.table.mass_kg;
                    }
                }
            }
        }
        if viol <= 0.0 {
            return Some((m, true));
        }
        if best.as_ref().is_none_or(|b| viol < b.0) {
            best = Some((viol, m));
        }
    }
    best.map(|b| (b.1, false))
}

/// The mode after an event: the consistent one; where the accelerations admit none
/// (Painlevé's paradox of rigid contact with friction), the contacts at the ground
/// jam: a plastic impact at the velocity level, then the choice again.
fn next_mode(
    dy: &Dynamics,
    y: &mut State,
    hip: Hip,
    clamp: bool,
    prev: Option<(&Mode, Event)>,
) -> Option<Mode> {
    if let Some(m) = choose_mode_after(dy, y, hip, clamp, prev) {
        return Some(m);
    }
    *y = impact(dy, y, hip, clamp);
    match choose_mode_or_best(dy, y, hip, clamp, prev) {
        Some((m, true)) => Some(m),
        // The massless variant cannot fly: no consistent mode on the ground is lift-off.
        _ if !dy.table.massed && !clamp => Some(Mode { hip, contacts: [Contact::Off; 2] }),
        other => other.map(|m| m.0),
    }
}

/// A plastic impact: the post-impact velocity with the hip (if stopped or held) and the
/// contacts at the ground, by enumeration of the impulse modes.
fn impact(dy: &Dynamics, y: &State, hip: Hip, clamp: bool) -> State {
    let (q, v) = split(y);
    let m = dy.table.at(q[0]);
    let turn = Turn::of(q[3]);
    let mm = dy.mass_matrix(&turn, &m);
    let at_ground: Vec<usize> = (0..2).filter(|k| dy.gap(&q, &turn, *k) <= 1e-9).collect();
    let options = [Contact::Stick, Contact::Off, Contact::Slide(1.0), Contact::Slide(-1.0)];
    let mut combos: Vec<[Contact; 2]> = Vec::new();
    for a in options {
        for b in options {
            let c = [a, b];
            if (0..2).any(|k| !at_ground.contains(&k) && c[k] != Contact::Off) {
                continue;
            }
            let both = c.iter().all(|x| *x != Contact::Off);
            if both
                && !(matches!(c, [Contact::Stick, Contact::Stick])
                    || matches!(c, [Contact::Slide(x), Contact::Slide(y)] if x == y))
            {
                continue;
            }
            if clamp && c != [Contact::Stick, Contact::Stick] {
                continue;
            }
            if !combos.contains(&c) {
                combos.push(c);
            }
        }
    }
    let mut best: Option<(f64, [f64; 4])> = None;
    for c in combos {
        let mode = Mode { hip, contacts: c };
        let rows = dy.rows(&turn, &v, &mode);
        let momentum: [f64; 4] = std::array::from_fn(|i| (0..4).map(|j| mm[i][j] * v[j]).sum());
        let Some(s) = kkt(&mm, momentum, &rows, &[0.0; MAX_ROWS][..rows.len()]) else { continue };
        let vp = s.acc;
        let f = dy.forces(&mode, &s);
        let mut viol = 0.0_f64;
        for kk in 0..2 {
            let nn = if kk == 0 { f.heel_n } else { f.tip_n };
            match c[kk] {
                Contact::Off => {
                    if at_ground.contains(&kk) {
                        viol += (-dy.normal_velocity(&turn, &vp, kk)).max(0.0);
                    }
                }
                Contact::Stick => {
                    viol += (-nn).max(0.0);
                    viol += cone_excess(&c, &f, dy.mu, kk).map_or(0.0, |e| e.max(0.0));
                }
                Contact::Slide(sg) => {
                    viol += (-nn).max(0.0);
                    viol += (-sg * dy.slip_velocity(&turn, &vp, kk)).max(0.0);
                }
            }
        }
        if best.as_ref().is_none_or(|bb| viol < bb.0 - 1e-12) {
            best = Some((viol, vp));
        }
        if viol <= 1e-10 {
            break;
        }
    }
    match best {
        Some((_, vp)) => join(&q, &vp),
        None => *y,
    }
}

/// The delay that gives a take-off angle.
#[derive(Debug, Clone, PartialEq)]
pub enum DelaySolve {
    /// Found: the delay and its simulated jump.
    Found(f64, Box<Jump>),
    /// No hold reaches the angle; why, in words.
    Unreachable(String),
}

/// Solves the hold at the crouch for a take-off angle (rad from +x) by bracketing the
/// angle over holds from 0 and refining by the Illinois method to 0.01°.
pub fn solve_delay(design: &Design, table: &Table, target_rad: f64) -> Result<DelaySolve, JumpError> {
    let target = target_rad.to_degrees();
    let mut s = Settings::of(design);
    let mut run = |d: f64| -> Result<Jump, JumpError> {
        s.delay_s = d;
        simulate(design, table, &s)
    };
    let j0 = run(0.0)?;
    if j0.ending != Ending::LiftOff {
        return Ok(DelaySolve::Unreachable(format!(
            "the leg does not leave the ground with no hold ({})",
            j0.failure.as_deref().unwrap_or("it stays down")
        )));
    }
    let f0 = j0.angle_deg() - target;
    if f0.abs() < 0.01 {
        return Ok(DelaySolve::Found(0.0, Box::new(j0)));
    }
    let probe = run(0.1)?;
    if probe.tilt_at_release_rad.abs() < 1e-9 {
        return Ok(DelaySolve::Unreachable(format!(
            "no hold reaches {target:.1}°: the crouch is stable (the whole robot's Cg is inside the contact span), so a hold changes nothing: the take-off angle is {:.1}° at any hold",
            j0.angle_deg()
        )));
    }
    let step = 0.02;
    let (mut a, mut fa, mut ja) = (0.0, f0, j0);
    let mut d = step;
    while d <= crate::design::MAX_DELAY_S {
        let j = run(d)?;
        if j.ending != Ending::LiftOff {
            let why = match j.ending {
                Ending::Fell => {
                    "a part other than the toe comes down onto the ground before it leaves".to_string()
                }
                Ending::Failed => {
                    format!("the simulation stops short ({})", j.failure.as_deref().unwrap_or(""))
                }
                _ => "the leg does not leave the ground".to_string(),
            };
            return Ok(DelaySolve::Unreachable(format!(
                "no hold reaches {target:.1}°: at a hold of {d:.2} s {why}; the lowest angle reached is {:.1}° at {a:.2} s",
                ja.angle_deg()
            )));
        }
        let f = j.angle_deg() - target;
        if f.abs() < 0.01 {
            return Ok(DelaySolve::Found(d, Box::new(j)));
        }
        if f.signum() != fa.signum() {
            // Illinois (regula falsi) between a and d.
            let (mut b, mut fb, mut jb) = (d, f, j);
            let mut side = 0;
            for _ in 0..60 {
                let c = (a * fb - b * fa) / (fb - fa);
                let jc = run(c)?;
                if jc.ending != Ending::LiftOff {
                    break;
                }
                let fc = jc.angle_deg() - target;
                if fc.abs() < 0.01 || (b - a).abs() < 1e-6 {
                    return Ok(DelaySolve::Found(c, Box::new(jc)));
                }
                if fc.signum() == fb.signum() {
                    (b, fb, jb) = (c, fc, jc);
                    if side == -1 {
                        fa /= 2.0;
                    }
                    side = -1;
                } else {
                    (a, fa, ja) = (c, fc, jc);
                    if side == 1 {
                        fb /= 2.0;
                    }
                    side = 1;
                }
            }
            let best = if fa.abs() < fb.abs() { (a, ja) } else { (b, jb) };
            return Ok(DelaySolve::Found(best.0, Box::new(best.1)));
        }
        (a, fa, ja) = (d, f, j);
        d += step;
    }
    Ok(DelaySolve::Unreachable(format!(
        "no hold up to {} s reaches {target:.1}°",
        crate::design::MAX_DELAY_S
    )))
}

/// A part's rigid body and the two ends of its bar, world frame, m.
pub type Bar = (Rigid, Vector2<f64>, Vector2<f64>);

/// The parts placed in the world at a sample (for drawings): each part's bar ends.
pub fn world_bars(design: &Design, model: Model, parts: &Parts, sample: &Sample) -> Option<Vec<Bar>> {
    let w = world_at(design, model, sample.hip_rad)?;
    let to_world = |p: Point2<f64>| sample.toe_xz_m + rot(sample.tilt_rad, p.coords);
    Some(
        parts
            .parts
            .iter()
            .map(|p| (p.rigid, to_world(p.a.at(&w, parts.heel_m)), to_world(p.b.at(&w, parts.heel_m))))
            .collect(),
    )
}

/// A point of the leg in the world at a sample.
pub fn world_point(design: &Design, model: Model, sample: &Sample, a: Anchor) -> Option<Vector2<f64>> {
    let w = world_at(design, model, sample.hip_rad)?;
    Some(sample.toe_xz_m + rot(sample.tilt_rad, a.at(&w, design.segments.heel_m).coords))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stack_contact_solve_is_nalgebras_dynamic_lu_to_the_bit() {
        // The independent construction: the same system as a heap matrix, solved by
        // nalgebra's LU with partial pivoting, at every size the contact modes give (4 to
        // 8), with rows that need pivoting (a zero block on the diagonal).
        let mm =
            [[2.0, 0.3, -0.1, 0.05], [0.3, 1.7, 0.0, 0.2], [-0.1, 0.0, 1.7, -0.4], [0.05, 0.2, -0.4, 0.9]];
        let b = [0.7, -1.1, -16.7, 0.25];
        let all = [
            Row { a: [1.0, 0.0, 0.0, 0.0], bias: 0.0, force: [1.0, 0.0, 0.0, 0.0] },
            Row { a: [0.0, 0.0, 1.0, 0.031], bias: 0.2, force: [0.0, 0.0, 1.0, 0.031] },
            Row { a: [0.0, 1.0, 0.0, 0.004], bias: -0.3, force: [0.0, 0.3, 1.0, 0.031] },
            Row { a: [0.0, 0.0, 1.0, -0.012], bias: 0.1, force: [0.0, 0.0, 1.0, -0.012] },
        ];
        for len in 0..=MAX_ROWS {
            let rows = &all[..len];
            let c: Vec<f64> = rows.iter().map(|r| -r.bias).collect();
            let n = 4 + len;
            // [M −Fᵀ; A 0] and [b; c], entry by entry.
            let k = nalgebra::DMatrix::<f64>::from_fn(n, n, |i, j| match (i < 4, j < 4) {
                (true, true) => mm[i][j],
                (true, false) => -rows[j - 4].force[i],
                (false, true) => rows[i - 4].a[j],
                (false, false) => 0.0,
            });
            let rhs = nalgebra::DVector::<f64>::from_fn(n, |i, _| if i < 4 { b[i] } else { c[i - 4] });
            let x = k.lu().solve(&rhs).unwrap();
            let s = kkt(&mm, b, rows, &c).unwrap();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&s.acc), bits(&x.as_slice()[..4]), "{len} rows");
            assert_eq!(bits(&s.lambda[..len]), bits(&x.as_slice()[4..]), "{len} rows");
            assert!(s.lambda[len..].iter().all(|l| *l == 0.0));
        }
    }

    #[test]
    fn splines_fitted_side_by_side_are_each_columns_own() {
        // Each column's spline is the one fitted to it alone, to the bit.
        let h = 0.02;
        let cols: Vec<Vec<f64>> = (0..3)
            .map(|c| (0..41).map(|k| ((c + 1) as f64 * k as f64 * h).cos() + c as f64).collect())
            .collect();
        let sweep = Sweep::new(41);
        let together = Spline::fit_all(&sweep, -0.4, h, cols.clone());
        for (col, fitted) in cols.into_iter().zip(&together) {
            let alone = Spline::fit_all(&sweep, -0.4, h, vec![col]);
            assert_eq!(&alone[0], fitted);
            assert!(fitted.m.iter().any(|m| *m != 0.0));
        }
    }

    #[test]
    fn the_spline_interpolates_a_cubic_exactly_inside() {
        // A natural spline reproduces a straight line exactly, and a smooth function to h⁴.
        let h = 0.01;
        let f = |x: f64| (1.3 * x).sin();
        let s = Spline::new(0.0, h, (0..=200).map(|k| f(k as f64 * h)).collect());
        for k in 10..190 {
            let x = k as f64 * h + 0.37 * h;
            let (v, d) = s.eval(x);
            assert!((v - f(x)).abs() < 1e-9, "{x}");
            assert!((d - 1.3 * (1.3 * x).cos()).abs() < 1e-6, "{x}");
        }
        let l = Spline::new(1.0, 0.5, vec![1.0, 2.0, 3.0, 4.0]);
        assert!((l.eval(1.8).0 - 2.6).abs() < 1e-12 && (l.eval(1.8).1 - 2.0).abs() < 1e-12);
    }
}
