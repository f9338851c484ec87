//! Will it survive? The strength check of every part and pin (docs/loads.md), against
//! the pins' loads of every load case ([`crate::loads`]).
//!
//! Each part is a plate of `thickness` t × `link_width` w; each hole is the pin's
//! diameter d plus `pin_fit`. At every instant of every load case:
//! - **pin shear**: |F| against τ_pin π d²/4 (single shear);
//! - **bearing** at every hole: the force the part takes there against σ_br d t;
//! - **net-section tension** beside every hole: the same force, all of it as tension,
//!   against σ_t (w − d_hole) t;
//! - **Euler buckling** of the couplers and of the foot, shin and thigh between their
//!   joints, in compression: π² E I / L² pinned–pinned about the plate's weak axis,
//!   I = w t³ / 12;
//! - **bending** of each horn, a cantilever from its joint: the coupler's force across
//!   the horn, F⊥, against σ_t t w² / (6 L); the horn's root moment passes into the
//!   segment it is fixed to through the same section, so that segment carries the same
//!   factor at that joint.
//!
//! A segment's load at a joint is the joint pin's force plus the coupler forces of the
//! horns fixed to it there. The factor is capacity / load; the part's verdict is its
//! least factor over every mode, case and instant, and below `[fabrication]
//! safety_factor` it is a failed check.
//!
//! Entry points: [`check`], [`Strength`]; the materials are [`crate::materials`].

use crate::design::Design;
use crate::kinematics::LegLinkage;
use crate::kinematics::{Anchor, FOURBARS, Rigid};
use crate::loads::{LoadCase, PINS, PinLoads, Wrenches};
use crate::materials::{PIN_MATERIALS, PLATE_MATERIALS};
use crate::parts::{PartKind, Parts};
use nalgebra::Vector2;

/// How a part fails.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// A pin shears.
    PinShear,
    /// A hole's edge crushes.
    Bearing,
    /// The plate beside a hole tears.
    NetTension,
    /// A part in compression buckles.
    Buckling,
    /// A horn (and the segment at its root) bends.
    Bending,
}

impl Mode {
    /// Its name in the outputs.
    pub fn name(self) -> &'static str {
        match self {
            Mode::PinShear => "pin shear",
            Mode::Bearing => "bearing",
            Mode::NetTension => "net-section tension",
            Mode::Buckling => "buckling",
            Mode::Bending => "bending",
        }
    }

    /// What the part does at its capacity, in words.
    pub fn verb(self) -> &'static str {
        match self {
            Mode::PinShear => "shears",
            Mode::Bearing => "crushes at its hole",
            Mode::NetTension => "tears beside its hole",
            Mode::Buckling => "buckles",
            Mode::Bending => "yields in bending",
        }
    }
}

/// One part's worst check.
#[derive(Debug, Clone, PartialEq)]
pub struct PartStrength {
    /// The part (`knee_coupler`, …) or pin (`knee B pin`).
    pub part: String,
    /// How it fails first.
    pub mode: Mode,
    /// Where (a hole's name, or the joint of a bending root), when it matters.
    pub at: Option<String>,
    /// The load at the worst instant, N.
    pub load_n: f64,
    /// What the part takes in that mode, N.
    pub capacity_n: f64,
    /// capacity / load.
    pub factor: f64,
    /// The load case.
    pub case: LoadCase,
    /// The instant, s from the release (`None`: the crouch hold, at rest).
    pub t_s: Option<f64>,
}

/// The strength check.
#[derive(Debug, Clone, PartialEq)]
pub struct Strength {
    /// The plate material's name.
    pub material: String,
    /// The pins' material.
    pub pin_material: String,
    /// The factor every part must reach.
    pub safety_factor: f64,
    /// Every part and pin, its worst case (parts first, in the layout's order, then the pins).
    pub parts: Vec<PartStrength>,
}

impl Strength {
    /// The weakest part.
    pub fn weakest(&self) -> Option<&PartStrength> {
        self.parts.iter().min_by(|a, b| a.factor.total_cmp(&b.factor))
    }

    /// The parts below the safety factor.
    pub fn failing(&self) -> impl Iterator<Item = &PartStrength> {
        self.parts.iter().filter(|p| p.factor < self.safety_factor)
    }
}

/// Euler's critical load of a pinned–pinned strut, N (Timoshenko & Gere, *Theory of
/// Elastic Stability*, §2.1: P = π² E I / L²), of a w × t plate about its weak axis.
pub fn euler_buckling_n(modulus_pa: f64, width_m: f64, thickness_m: f64, length_m: f64) -> f64 {
    let i = width_m * thickness_m.powi(3) / 12.0;
    std::f64::consts::PI.powi(2) * modulus_pa * i / (length_m * length_m)
}

/// The force across a cantilever's tip that brings its root to `strength` in bending, N:
/// σ = M c / I = 6 F L / (t w²) for a t × w section bent in its plane.
pub fn bending_tip_force_n(strength_pa: f64, width_m: f64, thickness_m: f64, length_m: f64) -> f64 {
    strength_pa * thickness_m * width_m * width_m / (6.0 * length_m)
}

/// A pin's single-shear capacity, N: τ π d² / 4.
pub fn pin_shear_n(shear_pa: f64, diameter_m: f64) -> f64 {
    shear_pa * std::f64::consts::PI * diameter_m * diameter_m / 4.0
}

/// A hole's bearing capacity, N: σ_br d t (the projected area).
pub fn bearing_n(bearing_pa: f64, pin_m: f64, thickness_m: f64) -> f64 {
    bearing_pa * pin_m * thickness_m
}

/// The net section's tensile capacity beside a hole, N: σ (w − d_hole) t.
pub fn net_tension_n(strength_pa: f64, width_m: f64, hole_m: f64, thickness_m: f64) -> f64 {
    strength_pa * (width_m - hole_m).max(0.0) * thickness_m
}

/// One instant of a load case.
struct Instant<'a> {
    case: LoadCase,
    t_s: Option<f64>,
    w: &'a Wrenches,
}

/// The force a body takes at a pin (the pin's force, or its opposite), N; `None` if the
/// pin does not join that body.
fn on_body(pin: usize, body: Rigid, w: &Wrenches) -> Option<Vector2<f64>> {
    let p = &PINS[pin];
    if p.first == body {
        Some(w.pins[pin])
    } else if p.second == body {
        Some(-w.pins[pin])
    } else {
        None
    }
}

/// The row of a part's name, added at the end when new.
fn slot(name: &str, names: &mut Vec<String>, worst: &mut Vec<Option<PartStrength>>) -> usize {
    match names.iter().position(|n| n == name) {
        Some(i) => i,
        None => {
            names.push(name.to_string());
            worst.push(None);
            names.len() - 1
        }
    }
}

fn pin_index(a: Anchor) -> Option<usize> {
    PINS.iter().position(|p| p.anchor == a)
}

/// The strength check of a linkage under its pins' loads; `None` where the design's
/// material has no strength values (a named material outside the table without
/// `modulus_gpa`, `strength_mpa` and `bearing_mpa`).
pub fn check(design: &Design, linkage: &LegLinkage, loads: &PinLoads) -> Option<Strength> {
    let f = &design.fabrication;
    let props = f.material.props?;
    let (t, w_m, d) = (f.thickness_m, f.link_width_m, f.pin_diameter_m);
    let hole = d + f.pin_fit_m;
    let parts = Parts::for_linkage(design, linkage.link_lengths());
    let mut instants: Vec<Instant> = Vec::new();
    instants.push(Instant { case: LoadCase::CrouchHold, t_s: None, w: &loads.crouch_hold });
    for (case, ser) in [(LoadCase::TakeOff, &loads.takeoff), (LoadCase::Landing, &loads.landing)] {
        for (ts, w) in ser {
            let Some(w) = w else { continue };
            instants.push(Instant { case, t_s: Some(*ts), w });
        }
    }
    let peak_w = |s: &crate::loads::StopLoads| Wrenches {
        pins: s.pin_peaks_n,
        ground_n: Vector2::zeros(),
        ground_moment_nm: 0.0,
        hip_nm: s.peak_torque_nm,
        pin_at_m: s.pin_at_m,
    };
    let stops: Vec<(LoadCase, &crate::loads::StopLoads, Wrenches)> =
        [(LoadCase::StopImpact, &loads.stop), (LoadCase::CrouchStop, &loads.crouch_stop)]
            .into_iter()
            .filter_map(|(c, s)| s.as_ref().map(|s| (c, s, peak_w(s))))
            .collect();
    for (case, s, w) in &stops {
        instants.push(Instant { case: *case, t_s: Some(s.t_s), w });
    }
    let mut worst: Vec<Option<PartStrength>> = Vec::new();
    let mut names: Vec<String> = Vec::new();
    // The rows, parts first (in the layout's order, the body left out), then the pins;
    // and every hole's name, once: the loop below offers each part tens of loads at each
    // of thousands of instants.
    let part_slot: Vec<Option<usize>> =
        parts.parts.iter().map(|p| (!p.is_body()).then(|| slot(&p.name, &mut names, &mut worst))).collect();
    let holes: Vec<String> = PINS.iter().map(|pin| pin.name()).collect();
    let pin_names: Vec<String> = holes.iter().map(|h| format!("{h} pin")).collect();
    let pin_slot: Vec<usize> = pin_names.iter().map(|n| slot(n, &mut names, &mut worst)).collect();
    // The segment each rigid's horns are fixed to (its index in the layout).
    let segment_of: Vec<Option<usize>> = parts
        .parts
        .iter()
        .map(|p| parts.parts.iter().position(|s| s.kind == PartKind::Segment && s.rigid == p.rigid))
        .collect();
    let pin_shear = pin_shear_n(f.pin_material.shear_pa, d);
    let (bear, net) = (bearing_n(props.bearing_pa, d, t), net_tension_n(props.strength_pa, w_m, hole, t));
    for ins in &instants {
        let at = |a: Anchor| -> Option<Vector2<f64>> { pin_index(a).map(|i| ins.w.pin_at_m[i]) };
        // A load on row `i` (named `name`), kept when it is the row's worst so far.
        let mut offer = |i: usize, name: &str, mode: Mode, where_: Option<&str>, load: f64, cap: f64| {
            if !(load > 1e-9) || !cap.is_finite() {
                return;
            }
            let factor = cap / load;
            if worst[i].as_ref().is_none_or(|w| factor < w.factor) {
                worst[i] = Some(PartStrength {
                    part: name.to_string(),
                    mode,
                    at: where_.map(str::to_string),
                    load_n: load,
                    capacity_n: cap,
                    factor,
                    case: ins.case,
                    t_s: ins.t_s,
                });
            }
        };
        // Pins.
        for i in 0..PINS.len() {
            offer(pin_slot[i], &pin_names[i], Mode::PinShear, None, ins.w.pins[i].norm(), pin_shear);
        }
        // The coupler force each horn carries, on the horn, at its horn pin.
        let horn_force =
            |fb: crate::kinematics::FourBarName, input: bool| -> Option<(Anchor, Vector2<f64>)> {
                let spec = fb.spec();
                if input {
                    let i = pin_index(Anchor::PinA(fb))?;
                    Some((Anchor::PinA(fb), on_body(i, spec.input_body, ins.w)?))
                } else {
                    let i = pin_index(Anchor::PinB(fb))?;
                    Some((Anchor::PinB(fb), on_body(i, spec.output_body, ins.w)?))
                }
            };
        for (k, p) in parts.parts.iter().enumerate() {
            let Some(row) = part_slot[k] else { continue };
            match p.kind {
                PartKind::Body => {}
                PartKind::Coupler(fb) => {
                    let (ia, ib) = (pin_index(Anchor::PinA(fb)), pin_index(Anchor::PinB(fb)));
                    let (Some(ia), Some(ib)) = (ia, ib) else { continue };
                    let (Some(fa), Some(fbv)) = (on_body(ia, p.rigid, ins.w), on_body(ib, p.rigid, ins.w))
                    else {
                        continue;
                    };
                    for (i, fv) in [(ia, fa), (ib, fbv)] {
                        offer(row, &p.name, Mode::Bearing, Some(&holes[i]), fv.norm(), bear);
                        offer(row, &p.name, Mode::NetTension, Some(&holes[i]), fv.norm(), net);
                    }
                    if let (Some(a), Some(b)) = (at(Anchor::PinA(fb)), at(Anchor::PinB(fb))) {
                        let l = (b - a).norm();
                        if l > 0.0 {
                            let u = (b - a) / l;
                            let c = (fa.dot(&u)).max(-fbv.dot(&u));
                            offer(
                                row,
                                &p.name,
                                Mode::Buckling,
                                None,
                                c,
                                euler_buckling_n(props.modulus_pa, w_m, t, l),
                            );
                        }
                    }
                }
                PartKind::InHorn(fb) | PartKind::OutHorn(fb) => {
                    let input = matches!(p.kind, PartKind::InHorn(_));
                    let Some((pin_a, fv)) = horn_force(fb, input) else { continue };
                    let spec = fb.spec();
                    let pivot = Anchor::joint(if input { spec.input } else { spec.output });
                    let (Some(root), Some(tip)) = (at(pivot), at(pin_a)) else { continue };
                    // Both are pins (`at` found them), so their names are the pins'.
                    let (Some(ih), Some(ir)) = (pin_index(pin_a), pin_index(pivot)) else { continue };
                    let (hn, root_name) = (holes[ih].as_str(), holes[ir].as_str());
                    // The horn takes the coupler's force at its pin and passes it to its root.
                    offer(row, &p.name, Mode::Bearing, Some(hn), fv.norm(), bear);
                    offer(row, &p.name, Mode::NetTension, Some(hn), fv.norm(), net);
                    offer(row, &p.name, Mode::Bearing, Some(root_name), fv.norm(), bear);
                    offer(row, &p.name, Mode::NetTension, Some(root_name), fv.norm(), net);
                    let l = (tip - root).norm();
                    if l > 0.0 {
                        let u = (tip - root) / l;
                        let across = (u.x * fv.y - u.y * fv.x).abs();
                        let cap = bending_tip_force_n(props.strength_pa, w_m, t, l);
                        offer(row, &p.name, Mode::Bending, Some(root_name), across, cap);
                        // The segment the horn is fixed to carries its root moment there.
                        if let Some(j) = segment_of[k]
                            && let Some(seg_row) = part_slot[j]
                        {
                            offer(seg_row, &parts.parts[j].name, Mode::Bending, Some(root_name), across, cap);
                        }
                    }
                }
                PartKind::Segment => {
                    // The force entering at each joint: the joint pin's, and the coupler
                    // forces of the horns fixed to this body there.
                    let mut ends: Vec<(Anchor, Vector2<f64>)> = Vec::new();
                    for &a in &p.pins {
                        let Some(i) = pin_index(a) else { continue };
                        let Some(mut fv) = on_body(i, p.rigid, ins.w) else { continue };
                        for spec in &FOURBARS {
                            for input in [true, false] {
                                let (body, pivot) = if input {
                                    (spec.input_body, Anchor::joint(spec.input))
                                } else {
                                    (spec.output_body, Anchor::joint(spec.output))
                                };
                                if body == p.rigid
                                    && pivot == a
                                    && let Some((_, hf)) = horn_force(spec.name, input)
                                {
                                    fv += hf;
                                }
                            }
                        }
                        offer(row, &p.name, Mode::Bearing, Some(&holes[i]), ins.w.pins[i].norm(), bear);
                        offer(row, &p.name, Mode::NetTension, Some(&holes[i]), fv.norm(), net);
                        ends.push((a, fv));
                    }
                    if let [(a0, f0), (a1, f1)] = ends[..]
                        && let (Some(p0), Some(p1)) = (at(a0), at(a1))
                    {
                        let l = (p1 - p0).norm();
                        if l > 0.0 {
                            let u = (p1 - p0) / l;
                            let c = f0.dot(&u).min(-f1.dot(&u));
                            offer(
                                row,
                                &p.name,
                                Mode::Buckling,
                                None,
                                c,
                                euler_buckling_n(props.modulus_pa, w_m, t, l),
                            );
                        }
                    }
                }
            }
        }
    }
    Some(Strength {
        material: f.material.name.clone(),
        pin_material: f.pin_material.name.to_string(),
        safety_factor: f.safety_factor,
        parts: worst.into_iter().flatten().collect(),
    })
}

impl Strength {
    /// What would make a part that fails hold at today's loads, in words: a thicker
    /// plate (a larger pin), or a table material that holds at today's thickness.
    pub fn fix(&self, p: &PartStrength, design: &Design) -> String {
        let f = &design.fabrication;
        let need = self.safety_factor / p.factor;
        if p.mode == Mode::PinShear {
            let d_mm = (f.pin_diameter_m * need.sqrt() * 1e3 * 2.0).ceil() / 2.0;
            let better: Vec<&str> = PIN_MATERIALS
                .iter()
                .filter(|m| m.shear_pa >= f.pin_material.shear_pa * need)
                .map(|m| m.name)
                .collect();
            let mut s = format!("Ø{d_mm:.1} mm pins");
            if let Some(m) = better.first() {
                s.push_str(&format!(" or {m} pins"));
            }
            return s + " hold it";
        }
        let t_mm = f.thickness_m * 1e3 * if p.mode == Mode::Buckling { need.cbrt() } else { need };
        let t_mm = (t_mm * 2.0).ceil() / 2.0;
        let props = f.material.props;
        let better: Vec<&str> = PLATE_MATERIALS
            .iter()
            .filter(|m| m.name != f.material.name)
            .filter(|m| {
                let Some(pr) = props else { return false };
                let (new, old) = match p.mode {
                    Mode::Buckling => (m.modulus_pa, pr.modulus_pa),
                    Mode::Bearing => (m.bearing_pa, pr.bearing_pa),
                    _ => (m.strength_pa, pr.strength_pa),
                };
                new >= old * need
            })
            .map(|m| m.name)
            .collect();
        let mut s = format!("a {t_mm:.1} mm plate");
        if let Some(m) = better.first() {
            s.push_str(&format!(" or {m}"));
        }
        s + " holds it"
    }

    /// The failed checks: each part below the safety factor, with its fix.
    pub fn failures(&self, design: &Design) -> Vec<crate::failure::Failure> {
        self.failing()
            .map(|p| crate::failure::Failure::Weak {
                part: p.part.clone(),
                material: if p.mode == Mode::PinShear {
                    self.pin_material.clone()
                } else {
                    self.material.clone()
                },
                verb: p.mode.verb(),
                capacity_n: p.capacity_n,
                load_n: p.load_n,
                case: p.case.name(),
                factor: p.factor,
                bound: self.safety_factor,
                fix: self.fix(p, design),
            })
            .collect()
    }
}
