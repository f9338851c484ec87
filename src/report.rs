//! The report: `report.json` (the machine-readable contract) and the readable report
//! printed on stdout and written as `report.md`.
//!
//! Entry points: [`Report::new`], [`Report::to_json`], [`Report::to_markdown`].
//! Angles of the four-bars are in each four-bar's own frame (origin at the input
//! pivot, x toward the output pivot, CCW positive in the sagittal view), at the crouch.

use crate::pipeline::Analysis;
use crate::synthesis::Effort;
use crate::verify::JointCheck;
use serde::Serialize;
use std::fmt::Write as _;

/// knee, ankle, tmt ratios.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[allow(missing_docs)]
pub struct Ratios {
    pub knee: f64,
    pub ankle: f64,
    pub tmt: f64,
}

/// A point in mm.
pub type PointMm = [f64; 2];

/// The objective of the synthesis (`[linkage] objective`) in report.json.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ObjectiveReport {
    /// `joints`, `body`, `takeoff` or `jump`.
    pub name: &'static str,
    /// What its figure is.
    pub figure: &'static str,
    /// For an objective other than `joints`: whether the leg-level search's leg was
    /// adopted over the `joints` leg.
    pub adopted: Option<bool>,
    /// The figure of the `joints` leg (dense samples).
    pub figure_joints_leg: Option<f64>,
    /// The figure of the leg-level search's leg (dense samples).
    pub figure_searched_leg: Option<f64>,
    /// Objective evaluations of the leg-level search.
    pub evaluations: Option<usize>,
    /// The bounds the searched leg sits on.
    pub binding: Vec<String>,
    /// Why the searched leg was not adopted.
    pub rejected: Option<String>,
    /// The instantaneous ratios dθ/dθ_hip at the extended posture against the gear
    /// model's, % (all zero: the toe-flat take-off vector is the gear model's).
    pub rates_at_extended_pct: Ratios,
}

/// One plate of the stack in report.json.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct PlateReport {
    /// `shin.L+2`, …
    pub name: String,
    /// Its layer.
    pub layer: i64,
    /// The parts cut in it (its body's segment bar, the horns).
    pub parts: Vec<String>,
}

/// One pin of the stack in report.json.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct PinReport {
    /// As on the cut sheet (`knee`, `ankle A`, `body fix 1`).
    pub name: String,
    /// `pin`, `rivet` or `screw`.
    pub kind: &'static str,
    /// The plates it passes through, in layer order.
    pub plates: Vec<String>,
    /// The layers it crosses with a spacer.
    pub spacer_layers: Vec<i64>,
    /// Its length (a screw: the grip of the bracket alone), mm.
    pub length_mm: f64,
}

/// The plate stack in report.json.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct StackReport {
    /// Whether every plate keeps clear of its layer's others and every pin passes
    /// through its own plates and spacers (false: no stack of at most 9 layers does).
    pub solved: bool,
    /// Layers.
    pub layers: usize,
    /// Thickness across the plane, mm.
    pub thickness_mm: f64,
    /// Every plate.
    pub plates: Vec<PlateReport>,
    /// Every pin, rivet and screw.
    pub pins: Vec<PinReport>,
}

/// Pin positions of one four-bar in its frame, mm.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[allow(missing_docs)]
pub struct Pins {
    pub o_in: PointMm,
    pub o_out: PointMm,
    pub a1: PointMm,
    pub b1: PointMm,
    pub a2: PointMm,
    pub b2: PointMm,
    pub a2_inverted: PointMm,
}

/// One four-bar in report.json.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FourBarReport {
    /// `knee`, `ankle`, `tmt`.
    pub name: &'static str,
    /// The ground segment.
    pub ground: &'static str,
    /// Ground link, mm.
    pub d_mm: f64,
    /// Input horn, mm.
    pub a_mm: f64,
    /// Output horn, mm.
    pub b_mm: f64,
    /// Coupler, mm.
    pub c_mm: f64,
    /// Input horn angle at the crouch, degrees.
    pub phi1_deg: f64,
    /// Output horn angle at the crouch, degrees.
    pub psi1_deg: f64,
    /// Signed input stroke, crouch → extended, degrees.
    pub dphi_deg: f64,
    /// Signed output stroke, degrees.
    pub dpsi_deg: f64,
    /// Δψ/Δφ.
    pub ratio: f64,
    /// Worst structural error of the four-bar alone (its input ideal), degrees.
    pub worst_error_deg: f64,
    /// Where, as a fraction of the stroke from the crouch.
    pub worst_at_stroke: f64,
    /// Exact transmission angle range, degrees.
    pub mu_min_deg: f64,
    /// Exact transmission angle range, degrees.
    pub mu_max_deg: f64,
    /// Grashof class.
    pub grashof: &'static str,
    /// Assembly branch.
    pub branch: crate::fourbar::Branch,
    /// Whether the search met every limit.
    pub feasible: bool,
    /// Pin positions in the four-bar's frame, mm.
    pub pins_mm: Pins,
}

/// One joint in report.json.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[allow(missing_docs)]
pub struct JointReport {
    pub name: &'static str,
    pub ideal_ratio: f64,
    pub worst_error_deg: f64,
    pub worst_at_hip_deg: f64,
    pub rms_error_deg: f64,
    pub stand_error_deg: Option<f64>,
    pub ratio_min: f64,
    pub ratio_max: f64,
}

/// One interference in report.json.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[allow(missing_docs)]
pub struct InterferenceReport {
    pub parts: [String; 2],
    pub hip_from_deg: f64,
    pub hip_to_deg: f64,
    pub depth_mm: f64,
}

/// The least distance of one checked pair in report.json.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[allow(missing_docs)]
pub struct ClearanceReport {
    pub parts: [String; 2],
    pub min_mm: f64,
    pub at_hip_deg: f64,
}

/// How the interference check ran.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[allow(missing_docs)]
pub struct InterferenceCheckReport {
    pub clearance_mm: f64,
    pub grid_step_deg: f64,
    pub placements: usize,
    pub in_search: bool,
    pub steered: Vec<&'static str>,
}

/// One take-off estimate in report.json.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[allow(missing_docs)]
pub struct TakeoffReport {
    pub spring_nm_per_rad: f64,
    pub v_minus_mps: f64,
    pub v_minus_xz_mps: [f64; 2],
    pub angle_deg: f64,
    pub points_backward: bool,
    pub v_plus_mps: f64,
    pub omega_body_minus_radps: f64,
    pub omega_plus_radps: f64,
    pub hip_rate_radps: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spring_for_target_nm_per_rad: Option<f64>,
}

/// Gear model and linkage side by side.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[allow(missing_docs)]
pub struct TakeoffSection {
    pub gear: Option<TakeoffReport>,
    pub linkage: Option<TakeoffReport>,
    pub gear_massed: Option<TakeoffReport>,
    pub linkage_massed: Option<TakeoffReport>,
    pub note: &'static str,
}

/// Stability of one posture in report.json.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[allow(missing_docs)]
pub struct StabilityReport {
    pub cg_x_mm: f64,
    pub linkage_cg_x_mm: f64,
    pub total_cg_x_mm: f64,
    pub counts_leg_mass: bool,
    pub margin_mm: f64,
    pub stable: bool,
    pub note: String,
}

/// A phase or contact mode and when it starts, s from the release of the hip.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[allow(missing_docs)]
pub struct PhaseReport {
    pub name: String,
    pub start_s: f64,
}

/// One simulated take-off in report.json.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[allow(missing_docs)]
pub struct JumpReport {
    /// "lift-off", "fell" (a part other than the toe came down onto the ground before it
    /// left: `grounded` says which), "timeout" or "failed".
    pub ending: &'static str,
    pub delay_s: f64,
    pub liftoff_s: Option<f64>,
    pub v_mps: Option<f64>,
    pub v_xz_mps: Option<[f64; 2]>,
    pub angle_deg: Option<f64>,
    pub omega_radps: Option<f64>,
    pub hip_at_liftoff_deg: Option<f64>,
    pub tilt_at_release_deg: f64,
    pub dynamically_stable: bool,
    pub reached_stop: bool,
    pub max_friction_ratio: f64,
    pub slips: bool,
    pub phases: Vec<PhaseReport>,
    pub contacts: Vec<PhaseReport>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solved_delay_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unreachable: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
    /// The part that came down onto the ground (ending "fell"): `body`, `ankle_coupler`, ….
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grounded: Option<String>,
    /// When it did, s from the release.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grounded_s: Option<f64>,
}

/// One pin's worst force (report.json `loads.pins[]`).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct PinLoadReport {
    /// The pin, as the parts sheet names its hole.
    pub pin: String,
    /// Its largest force over every load case, N.
    pub peak_n: f64,
    /// The load case.
    pub case: &'static str,
    /// The instant, s from the release (`null`: the crouch hold, at rest).
    pub t_s: Option<f64>,
    /// Its force held in the crouch, N.
    pub crouch_hold_n: f64,
    /// Its largest force along the take-off, N.
    pub takeoff_n: f64,
    /// Its impulse at the stop, N·s (`null`: the stop is not reached).
    pub stop_impulse_ns: Option<f64>,
    /// Its peak force at the stop, N.
    pub stop_peak_n: Option<f64>,
    /// Its largest force along the landing, N.
    pub landing_n: Option<f64>,
    /// Its peak force at the landing's crouch stop, N.
    pub crouch_stop_peak_n: Option<f64>,
}

/// The stop's impact (report.json `loads.stop`).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct StopReport {
    /// When, s from the release.
    pub t_s: f64,
    /// Whether it came after lift-off.
    pub in_flight: bool,
    /// The hip's rate taken up, rad/s.
    pub hip_rate_radps: f64,
    /// The stop's impulse, N·m·s.
    pub impulse_nms: f64,
    /// The hip's effective inertia, kg·m².
    pub inertia_kgm2: f64,
    /// The stop's stiffness used, N·m/rad (`[actuator] stop_stiffness`).
    pub stiffness_nm_per_rad: f64,
    /// Its peak torque, N·m.
    pub peak_torque_nm: f64,
    /// How long it takes, s.
    pub duration_s: f64,
}

/// The pins' loads (report.json `loads`).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct LoadsReport {
    /// Every pin's worst case.
    pub pins: Vec<PinLoadReport>,
    /// The stop's impact.
    pub stop: Option<StopReport>,
    /// How they are found.
    pub note: &'static str,
}

/// One part's worst strength check (report.json `strength.parts[]`).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct PartStrengthReport {
    /// The part or pin.
    pub part: String,
    /// How it fails first.
    pub mode: &'static str,
    /// At which hole or joint, when it matters.
    pub at: Option<String>,
    /// The load, N.
    pub load_n: f64,
    /// The capacity, N.
    pub capacity_n: f64,
    /// capacity / load.
    pub factor: f64,
    /// The load case.
    pub case: &'static str,
    /// The instant, s from the release (`null`: the crouch hold).
    pub t_s: Option<f64>,
}

/// The strength check (report.json `strength`).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct StrengthReport {
    /// The plate's material.
    pub material: String,
    /// The pins' material.
    pub pin_material: String,
    /// The factor every part must reach.
    pub safety_factor: f64,
    /// Whether every part reaches it.
    pub passed: bool,
    /// The weakest part.
    pub weakest: Option<String>,
    /// Every part and pin, its worst case.
    pub parts: Vec<PartStrengthReport>,
    /// Why there is no check, when there is none.
    pub not_checked: Option<String>,
}

fn loads_report(an: &Analysis) -> Option<LoadsReport> {
    let l = an.loads.as_ref()?;
    let pins = crate::loads::PINS
        .iter()
        .enumerate()
        .filter_map(|(i, pin)| {
            let w = l.worst(i)?;
            let takeoff_n = l
                .takeoff
                .iter()
                .filter_map(|(_, w)| w.as_ref())
                .map(|w| w.pins[i].norm())
                .fold(0.0, f64::max);
            Some(PinLoadReport {
                pin: pin.name(),
                peak_n: w.force_n.norm(),
                case: w.case.name(),
                t_s: w.t_s.is_finite().then_some(w.t_s),
                crouch_hold_n: l.crouch_hold.pins[i].norm(),
                takeoff_n,
                stop_impulse_ns: l.stop.as_ref().map(|s| s.pin_impulses_ns[i].norm()),
                stop_peak_n: l.stop.as_ref().map(|s| s.pin_peaks_n[i].norm()),
                landing_n: (!l.landing.is_empty()).then(|| {
                    l.landing
                        .iter()
                        .filter_map(|(_, w)| w.as_ref())
                        .map(|w| w.pins[i].norm())
                        .fold(0.0, f64::max)
                }),
                crouch_stop_peak_n: l.crouch_stop.as_ref().map(|s| s.pin_peaks_n[i].norm()),
            })
        })
        .collect();
    Some(LoadsReport {
        pins,
        stop: l.stop.as_ref().map(|s| StopReport {
            t_s: s.t_s,
            in_flight: s.in_flight,
            hip_rate_radps: s.hip_rate_radps,
            impulse_nms: s.impulse_nms,
            inertia_kgm2: s.inertia_kgm2,
            stiffness_nm_per_rad: s.stiffness_nm_per_rad,
            peak_torque_nm: s.peak_torque_nm,
            duration_s: s.duration_s,
        }),
        note: "Newton–Euler for every rigid body along the massed linkage's jump (docs/loads.md); forces in N, the pin's force on the part nearer the body",
    })
}

fn strength_report(an: &Analysis) -> StrengthReport {
    let f = &an.design.fabrication;
    match &an.strength {
        Some(s) => StrengthReport {
            material: s.material.clone(),
            pin_material: s.pin_material.clone(),
            safety_factor: s.safety_factor,
            passed: s.failing().next().is_none(),
            weakest: s.weakest().map(|p| p.part.clone()),
            parts: s
                .parts
                .iter()
                .map(|p| PartStrengthReport {
                    part: p.part.clone(),
                    mode: p.mode.name(),
                    at: p.at.clone(),
                    load_n: p.load_n,
                    capacity_n: p.capacity_n,
                    factor: p.factor,
                    case: p.case.name(),
                    t_s: p.t_s,
                })
                .collect(),
            not_checked: None,
        },
        None => StrengthReport {
            material: f.material.name.clone(),
            pin_material: f.pin_material.name.to_string(),
            safety_factor: f.safety_factor,
            passed: true,
            weakest: None,
            parts: Vec::new(),
            not_checked: Some(if an.loads.is_none() {
                "no loads: the massed linkage's jump could not be simulated".into()
            } else if f.material.props.is_none() && f.material.name == "plate" {
                "no material: name [fabrication] material (PMMA, carbon-fibre plate, aluminium 6061-T6, POM, PLA print) to check every part".into()
            } else {
                format!(
                    "{} has no strength values: give [fabrication] modulus_gpa, strength_mpa and bearing_mpa",
                    f.material.name
                )
            }),
        },
    }
}

/// The simulated landing (report.json `landing`, docs/landing.md).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct LandingReport {
    /// The drop, m.
    pub drop_height_m: f64,
    /// The toe's pitch at touch-down, degrees.
    pub pitch_deg: f64,
    /// Forward speed at touch-down, m/s.
    pub forward_speed_mps: f64,
    /// How it ends: `rebound`, `settles`, `falls` or `failed`.
    pub ending: &'static str,
    /// The part that came down onto the ground, where the landing ends `falls`: `body`,
    /// or a link (`ankle_in_horn`, …: the leg folded onto it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grounded: Option<String>,
    /// The ground's impulse at touch-down, N·s.
    pub touchdown_impulse_ns: f64,
    /// Peak ground force between impacts, N.
    pub peak_ground_force_n: f64,
    /// The same, in the robot's weights.
    pub peak_ground_force_weights: f64,
    /// When, s from touch-down.
    pub peak_at_s: f64,
    /// The hip's deepest angle (toward the crouch), degrees.
    pub min_hip_deg: f64,
    /// Whether the hip reaches its crouch stop.
    pub hits_crouch_stop: bool,
    /// When, s from touch-down.
    pub crouch_stop_at_s: Option<f64>,
    /// The crouch stop's impulse on the hip, N·m·s.
    pub crouch_stop_impulse_nms: Option<f64>,
    /// `no`, `forward` or `back`.
    pub tips: &'static str,
    /// The Cg's upward speed at the rebound's lift-off, m/s (0: no rebound).
    pub rebound_mps: f64,
    /// How high the Cg rises after it, m.
    pub rebound_height_m: f64,
    /// The most energy the spring holds, J.
    pub energy_spring_j: f64,
    /// The energy the landing takes (impacts and slipping), J.
    pub energy_lost_j: f64,
    /// Of that, what the impacts take, J.
    pub energy_impacts_j: f64,
    /// Why it stopped short, when it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
    /// What the figures are.
    pub note: &'static str,
}

fn landing_report(an: &Analysis) -> Option<LandingReport> {
    let l = an.jump.landing.as_ref().ok()?;
    use crate::jump::Ending;
    let crouch = an.loads.as_ref().and_then(|x| x.crouch_stop.as_ref());
    Some(LandingReport {
        drop_height_m: l.drop_height_m,
        pitch_deg: l.pitch_rad.to_degrees(),
        forward_speed_mps: l.forward_speed_mps,
        ending: match l.run.ending {
            Ending::LiftOff => "rebound",
            Ending::Timeout => "settles",
            Ending::Fell => "falls",
            Ending::Failed => "failed",
        },
        grounded: l.run.grounded.as_ref().map(|g| g.part.clone()),
        touchdown_impulse_ns: l.touchdown_impulse_ns,
        peak_ground_force_n: l.peak_ground_force_n,
        peak_ground_force_weights: l.peak_ground_force_n / l.weight_n,
        peak_at_s: l.peak_at_s,
        min_hip_deg: l.deepest_hip_rad.to_degrees(),
        hits_crouch_stop: l.crouch_impact.is_some(),
        crouch_stop_at_s: l.crouch_impact.map(|c| c.t_s),
        crouch_stop_impulse_nms: crouch.map(|c| c.impulse_nms.abs()),
        tips: l.tips.name(),
        rebound_mps: l.rebound_mps,
        rebound_height_m: l.rebound_height_m,
        energy_spring_j: l.energy_spring_j,
        energy_lost_j: l.energy_lost_j,
        energy_impacts_j: l.energy_impacts_j,
        failure: l.run.failure.clone(),
        note: "the massed linkage falls with its hip at the extended stop and meets the ground at rest otherwise (docs/landing.md); times from touch-down; impacts are impulses, the peak force is the largest between them; min_hip_deg is the hip's angle at its deepest flexion, toward the crouch",
    })
}

/// The four simulated take-offs.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[allow(missing_docs)]
pub struct JumpSection {
    pub gear: Option<JumpReport>,
    pub gear_massed: Option<JumpReport>,
    pub linkage: Option<JumpReport>,
    pub linkage_massed: Option<JumpReport>,
    pub friction: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_angle_deg: Option<f64>,
    pub note: &'static str,
    /// The runs that could not be made, with why.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub not_simulated: Vec<NotSimulated>,
}

/// The design as run, in the file's units.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[allow(missing_docs)]
pub struct InputReport {
    pub segments_mm: SegmentsReport,
    pub postures_deg: std::collections::BTreeMap<&'static str, PostureReport>,
    pub body_g: f64,
    pub leg_g: f64,
    /// The hip spring the simulations and the MJCF use (given, or sized for the target speed).
    pub spring_nm_per_rad: Option<f64>,
    /// Where the spring comes from: `"design"` or `"sized for target_takeoff_speed"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spring_from: Option<&'static str>,
}

/// Segment lengths, mm.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[allow(missing_docs)]
pub struct SegmentsReport {
    pub toe: f64,
    pub foot: f64,
    pub shin: f64,
    pub thigh: f64,
    pub hip_cg: f64,
    pub heel: f64,
}

/// One posture's joint angles, degrees.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[allow(missing_docs)]
pub struct PostureReport {
    pub hip: f64,
    pub knee: f64,
    pub ankle: f64,
    pub tmt: f64,
}

/// A value converted back to the file's units, without the conversion's last-bit noise
/// (102.00000000000001 mm is the file's 102).
fn as_written(x: f64) -> f64 {
    let r = (x * 1e9).round() / 1e9;
    if (r - x).abs() <= 1e-12 * x.abs().max(1.0) { r } else { x }
}

/// A number as a person writes it: at most 4 decimals, no trailing zeros.
fn plain(x: f64) -> String {
    crate::design::decimals(x, 4)
}

impl PostureReport {
    fn of(p: &crate::kinematics::Posture) -> PostureReport {
        PostureReport {
            hip: as_written(p.hip_rad.to_degrees()),
            knee: as_written(p.knee_rad.to_degrees()),
            ankle: as_written(p.ankle_rad.to_degrees()),
            tmt: as_written(p.tmt_rad.to_degrees()),
        }
    }
}

fn input_report(an: &Analysis) -> InputReport {
    let d = &an.design;
    let sg = &d.segments;
    let mut postures = std::collections::BTreeMap::new();
    postures.insert("crouch", PostureReport::of(&d.gear.crouch));
    if let Some(st) = &d.stand {
        postures.insert("stand", PostureReport::of(st));
    }
    postures.insert("extended", PostureReport::of(&d.gear.extended));
    InputReport {
        segments_mm: SegmentsReport {
            toe: as_written(sg.toe_m * 1e3),
            foot: as_written(sg.foot_m * 1e3),
            shin: as_written(sg.shin_m * 1e3),
            thigh: as_written(sg.thigh_m * 1e3),
            hip_cg: as_written(sg.hip_cg_m * 1e3),
            heel: as_written(sg.heel_m * 1e3),
        },
        postures_deg: postures,
        body_g: as_written(d.masses.body_kg * 1e3),
        leg_g: as_written(d.masses.leg_kg * 1e3),
        spring_nm_per_rad: an.takeoff.spring_nm_per_rad,
        spring_from: match (d.actuator.spring_nm_per_rad, an.takeoff.spring_nm_per_rad) {
            (Some(_), _) => Some("design"),
            (None, Some(_)) => Some("sized for target_takeoff_speed"),
            _ => None,
        },
    }
}

/// A file that could not be made.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[allow(missing_docs)]
pub struct NotWrittenReport {
    pub file: String,
    pub reason: String,
}

/// A simulated take-off that could not be made.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[allow(missing_docs)]
pub struct NotSimulated {
    pub run: &'static str,
    pub reason: String,
}

fn jump_report(r: &crate::pipeline::JumpRun) -> JumpReport {
    use crate::jump::Ending;
    let j = &r.jump;
    let off = j.ending == Ending::LiftOff;
    let some = |x: f64| off.then_some(x);
    JumpReport {
        ending: match j.ending {
            Ending::LiftOff => "lift-off",
            Ending::Fell => "fell",
            Ending::Timeout => "timeout",
            Ending::Failed => "failed",
        },
        delay_s: j.delay_s,
        liftoff_s: some(j.liftoff_s),
        v_mps: some(j.speed_mps()),
        v_xz_mps: off.then_some([j.v_mps.x, j.v_mps.y]),
        angle_deg: some(j.angle_deg()),
        omega_radps: some(j.omega_radps),
        hip_at_liftoff_deg: some(j.hip_at_liftoff_rad.to_degrees()),
        tilt_at_release_deg: j.tilt_at_release_rad.to_degrees(),
        dynamically_stable: j.dynamically_stable,
        reached_stop: j.reached_stop,
        max_friction_ratio: j.max_friction_ratio,
        slips: j.slips,
        phases: j.phases.iter().map(|(n, t)| PhaseReport { name: n.clone(), start_s: *t }).collect(),
        contacts: j.contacts.iter().map(|(n, t)| PhaseReport { name: n.clone(), start_s: *t }).collect(),
        solved_delay_s: r.solved_delay_s,
        unreachable: r.unreachable.clone(),
        failure: j.failure.clone(),
        grounded: j.grounded.as_ref().map(|g| g.part.clone()),
        grounded_s: j.grounded.as_ref().map(|g| g.t_s),
    }
}

/// The linkage along the stroke: joint angles and the massed estimate of the body speed.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[allow(missing_docs)]
pub struct PathReport {
    pub hip_deg: Vec<f64>,
    pub knee_deg: Vec<f64>,
    pub ankle_deg: Vec<f64>,
    pub tmt_deg: Vec<f64>,
    /// Body speed (m/s) of the massed linkage estimate when the hip reaches each angle.
    pub body_speed_massed_mps: Vec<Option<f64>>,
    /// Positions of the URDF's coupler joints (`knee_coupler_joint`, …), degrees.
    pub coupler_joints_deg: [Vec<f64>; 3],
}

/// report.json.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Report {
    /// The tool's version.
    pub synth_version: &'static str,
    /// The design's name.
    pub name: String,
    /// The design as run: segments, postures, masses and the spring.
    pub input: InputReport,
    /// The acceptance bound on every joint against the gear model, degrees (`max_error`).
    pub max_error_deg: f64,
    /// Gear-model ratios.
    pub ratios: Ratios,
    /// The search that found the leg: "full", "quick" (`--effort`), or "custom" (the
    /// library called with settings of its own).
    pub search_effort: &'static str,
    /// Things worth knowing that broke nothing.
    pub warnings: Vec<String>,
    /// knee, ankle, tmt.
    pub fourbars: Vec<FourBarReport>,
    /// knee, ankle, tmt against the gear model.
    pub joints: Vec<JointReport>,
    /// Largest Cg distance between linkage and gear model, mm.
    pub cg_deviation_mm: f64,
    /// Where, hip degrees.
    pub cg_deviation_at_hip_deg: f64,
    /// Largest deviation of the body's pitch from the gear model's, degrees
    /// (e_tmt − e_ankle + e_knee).
    pub pitch_deviation_deg: f64,
    /// Where, hip degrees.
    pub pitch_deviation_at_hip_deg: f64,
    /// Hip samples of the verification (plus the stand posture).
    pub samples: usize,
    /// Every interference over the whole stroke (empty when none).
    pub interference: Vec<InterferenceReport>,
    /// The least distance of every pair that shares a layer, and of every part to the ground.
    pub clearances: Vec<ClearanceReport>,
    /// How the interference check ran.
    pub interference_check: InterferenceCheckReport,
    /// The leg as plates in layers (bom.csv lists its parts).
    pub stack: StackReport,
    /// Take-off estimates (docs/jump.md), CCW-positive angular velocities in the leg frame.
    pub takeoff: TakeoffSection,
    /// Static stability at crouch, stand and extended.
    pub stability: std::collections::BTreeMap<&'static str, StabilityReport>,
    /// The simulated take-off (docs/jump.md).
    pub jump: JumpSection,
    /// The simulated landing (docs/landing.md); `null` where it could not be simulated.
    pub landing: Option<LandingReport>,
    /// The pins' loads (docs/loads.md); `null` where the jump could not be simulated.
    pub loads: Option<LoadsReport>,
    /// The strength check of every part and pin (docs/loads.md).
    pub strength: StrengthReport,
    /// The linkage's joint angles along the stroke (crouch to extended, 201 samples).
    pub path: PathReport,
    /// What the synthesis minimised and what it found.
    pub objective: ObjectiveReport,
    /// Whether every check passed.
    pub passed: bool,
    /// What failed.
    pub failures: Vec<String>,
    /// Files that could not be made for this design, with why (a failing design only).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub not_written: Vec<NotWrittenReport>,
}

fn objective_report(an: &Analysis) -> ObjectiveReport {
    use crate::design::Objective;
    let ob = an.design.linkage.objective;
    let figure = match ob {
        Objective::Joints if an.design.linkage.paired => {
            "the worst joint error, over the four-bars' candidate sets"
        }
        Objective::Joints => "each four-bar's own worst structural error",
        Objective::Body => "largest Cg path deviation (mm) + largest body pitch deviation (°)",
        Objective::Takeoff => "toe-flat take-off: |direction error| (°) + 2 × |V⁻ error| (%)",
        Objective::Jump => "simulated take-off, every part's mass: |angle error| (°) / 2 + |speed error| (%)",
    };
    let pct = |i: usize| an.verification.extended_rate_errors.map_or(f64::NAN, |r| r[i] * 100.0);
    let r = an.refined.as_ref();
    ObjectiveReport {
        name: ob.name(),
        figure,
        adopted: r.map(|r| r.adopted),
        figure_joints_leg: r.and_then(|r| r.figure_before),
        figure_searched_leg: r.and_then(|r| r.figure_after),
        evaluations: r.map(|r| r.evaluations),
        binding: r.map(|r| r.binding.clone()).unwrap_or_default(),
        rejected: r.and_then(|r| r.rejected.clone()),
        rates_at_extended_pct: Ratios { knee: pct(0), ankle: pct(1), tmt: pct(2) },
    }
}

fn stack_report(an: &Analysis) -> StackReport {
    let st = &an.stack;
    use crate::bom::Item;
    // Each pin's row of the bill of materials: `pin knee`, `screw body fix 1`, …
    let row_of = |name: &str| {
        an.bom.rows.iter().find(|r| {
            matches!(r.item, Item::Pin | Item::Rivet | Item::Screw)
                && r.name == format!("{} {name}", r.item.name())
        })
    };
    StackReport {
        solved: st.solved,
        layers: st.layer_count(),
        thickness_mm: an.bom.stack_mm,
        plates: st
            .plates
            .iter()
            .map(|p| PlateReport {
                name: p.name.clone(),
                layer: p.layer,
                parts: p.members.iter().map(|&m| an.takeoff.layout.parts[m].name.clone()).collect(),
            })
            .collect(),
        pins: st
            .pins
            .iter()
            .map(|p| {
                let (lo, hi) = p.span(st);
                let row = row_of(&p.name);
                PinReport {
                    name: p.name.clone(),
                    kind: row.map_or("pin", |r| r.item.name()),
                    plates: p.plates.iter().map(|&k| st.plates[k].name.clone()).collect(),
                    spacer_layers: p.spacers.clone(),
                    length_mm: row
                        .and_then(|r| r.length_mm)
                        .unwrap_or_else(|| crate::bom::grip_mm(&an.design, lo, hi)),
                }
            })
            .collect(),
    }
}

fn mm(p: nalgebra::Point2<f64>) -> PointMm {
    [p.x * 1e3, p.y * 1e3]
}

impl Report {
    /// The report of an analysis.
    pub fn new(an: &Analysis) -> Report {
        let r = an.design.gear.ratios();
        let effort = Effort::of(&an.search).map_or("custom", Effort::name);
        let fourbars = an
            .outcomes
            .iter()
            .zip(an.verification.fourbars.iter())
            .map(|(o, chk)| {
                let s = &o.best;
                let (lo, hi) = chk.mu_range_rad.unwrap_or((f64::NAN, f64::NAN));
                let c = &s.construction;
                FourBarReport {
                    name: chk.name.name(),
                    ground: chk.name.ground(),
                    d_mm: s.fourbar.d_m * 1e3,
                    a_mm: s.fourbar.a_m * 1e3,
                    b_mm: s.fourbar.b_m * 1e3,
                    c_mm: s.fourbar.c_m * 1e3,
                    phi1_deg: s.phi1_rad.to_degrees(),
                    psi1_deg: s.psi1_rad.to_degrees(),
                    dphi_deg: s.task.dphi_rad.to_degrees(),
                    dpsi_deg: s.task.dpsi_rad.to_degrees(),
                    ratio: s.task.ratio(),
                    worst_error_deg: o.worst_error_rad.to_degrees(),
                    worst_at_stroke: o.worst_at_fraction,
                    mu_min_deg: lo.to_degrees(),
                    mu_max_deg: hi.to_degrees(),
                    grashof: s.fourbar.grashof(1e-9).label(),
                    branch: s.branch,
                    feasible: o.feasible,
                    pins_mm: Pins {
                        o_in: [0.0, 0.0],
                        o_out: [s.fourbar.d_m * 1e3, 0.0],
                        a1: mm(c.a1),
                        b1: mm(c.b1),
                        a2: mm(c.a2),
                        b2: mm(c.b2),
                        a2_inverted: mm(c.a2_inv),
                    },
                }
            })
            .collect();
        let joints = an.verification.joints.iter().map(joint_report).collect();
        Report {
            synth_version: env!("CARGO_PKG_VERSION"),
            name: an.design.name.clone(),
            input: input_report(an),
            max_error_deg: an.design.linkage.max_error_rad.to_degrees(),
            ratios: Ratios { knee: r[0], ankle: r[1], tmt: r[2] },
            search_effort: effort,
            warnings: an.warnings(),
            fourbars,
            joints,
            cg_deviation_mm: an.verification.cg_deviation_m * 1e3,
            cg_deviation_at_hip_deg: an.verification.cg_deviation_at_hip_rad.to_degrees(),
            pitch_deviation_deg: an.verification.pitch_deviation_rad.to_degrees(),
            pitch_deviation_at_hip_deg: an.verification.pitch_deviation_at_hip_rad.to_degrees(),
            samples: an.verification.samples,
            interference: an
                .interference
                .interference
                .iter()
                .map(|i| InterferenceReport {
                    parts: i.parts.clone(),
                    hip_from_deg: i.hip_from_rad.to_degrees(),
                    hip_to_deg: i.hip_to_rad.to_degrees(),
                    depth_mm: i.depth_m * 1e3,
                })
                .collect(),
            clearances: an
                .interference
                .clearances
                .iter()
                // A pair no distance was measured for is named in the warnings instead.
                .filter(|c| c.min_m.is_finite())
                .map(|c| ClearanceReport {
                    parts: c.parts.clone(),
                    min_mm: c.min_m * 1e3,
                    at_hip_deg: c.at_hip_rad.to_degrees(),
                })
                .collect(),
            interference_check: InterferenceCheckReport {
                clearance_mm: an.design.fabrication.clearance_m * 1e3,
                grid_step_deg: an.interference.step_rad.to_degrees(),
                placements: an.interference.placements,
                in_search: an.design.linkage.interference_in_search,
                steered: crate::kinematics::FOURBARS
                    .iter()
                    .filter(|f| an.interference_steered[f.name.index()])
                    .map(|f| f.label)
                    .collect(),
            },
            stack: stack_report(an),
            takeoff: TakeoffSection {
                gear: an.takeoff.gear.as_ref().map(takeoff_report),
                linkage: an.takeoff.linkage.as_ref().map(takeoff_report),
                gear_massed: an.takeoff.gear_massed.as_ref().map(takeoff_report),
                linkage_massed: an.takeoff.linkage_massed.as_ref().map(takeoff_report),
                note: "massless segments as in thesis eq. 3.20 (gear, linkage) and with every part's mass and \
                       inertia (…_massed); the leg is taken flat on its toe: a leg that tips about its toe as it \
                       extends (tilt & jump) leaves at another angle",
            },
            stability: an
                .takeoff
                .stability
                .iter()
                .map(|(n, st)| {
                    use crate::takeoff::Verdict;
                    let note = match st.verdict {
                        Verdict::TipsForward => {
                            "unstable: the Cg is ahead of the toe tip (it tips forward)".to_string()
                        }
                        Verdict::TipsBackward => {
                            "unstable: the Cg is behind the heel contact (it tips backward)".to_string()
                        }
                        Verdict::Marginal => format!(
                            "marginal: {:.1} mm from the edge of the contact span (the tilt & jump crouch sits here on purpose)",
                            st.margin_m * 1e3
                        ),
                        Verdict::Stable => "stable".to_string(),
                    };
                    (
                        *n,
                        StabilityReport {
                            cg_x_mm: st.cg_x_m * 1e3,
                            linkage_cg_x_mm: st.linkage_cg_x_m * 1e3,
                            total_cg_x_mm: st.total_cg_x_m * 1e3,
                            counts_leg_mass: st.counts_leg_mass,
                            margin_mm: st.margin_m * 1e3,
                            stable: st.stable,
                            note,
                        },
                    )
                })
                .collect(),
            jump: JumpSection {
                gear: an.jump.gear.as_ref().ok().map(jump_report),
                gear_massed: an.jump.gear_massed.as_ref().ok().map(jump_report),
                linkage: an.jump.linkage.as_ref().ok().map(jump_report),
                linkage_massed: an.jump.linkage_massed.as_ref().ok().map(jump_report),
                friction: an.design.jump.friction,
                target_angle_deg: an.design.jump.target_angle_rad.map(f64::to_degrees),
                note: "simulated from rest in the crouch with ground contact at the heel and the toe tip (docs/jump.md): \
                       the system Cg's velocity at lift-off, angles from +x CCW, times from the release of the hip",
                not_simulated: an
                    .jump
                    .named()
                    .into_iter()
                    .filter_map(|(run, r)| r.as_ref().err().map(|e| NotSimulated { run, reason: e.to_string() }))
                    .collect(),
            },
            landing: landing_report(an),
            loads: loads_report(an),
            strength: strength_report(an),
            path: path_report(an),
            objective: objective_report(an),
            passed: an.passed(),
            failures: an.failures().iter().map(ToString::to_string).collect(),
            not_written: Vec::new(),
        }
    }

    /// The report with what making the files found: those that could not be made, and
    /// their warnings.
    pub fn with_exports(mut self, made: &crate::export::Made) -> Report {
        self.not_written = made
            .not_written
            .iter()
            .map(|n| NotWrittenReport { file: n.file.clone(), reason: n.error.to_string() })
            .collect();
        self.warnings.extend(made.warnings.iter().cloned());
        self
    }

    /// The objective's section of the readable report.
    fn objective_section(&self, o: &mut String) {
        let ob = &self.objective;
        let _ = writeln!(
            o,
            "### Objective: {} ({})
",
            ob.name, ob.figure
        );
        if let Some(adopted) = ob.adopted {
            let f = |x: Option<f64>| x.map_or("–".to_string(), |v| format!("{v:.3}"));
            let _ = writeln!(
                o,
                "Searched the three four-bars together from the joints leg ({} evaluations): figure {} on the joints leg, {} on the searched leg; {}.",
                ob.evaluations.unwrap_or(0),
                f(ob.figure_joints_leg),
                f(ob.figure_searched_leg),
                if adopted {
                    "the searched leg is used".to_string()
                } else {
                    format!("the joints leg is kept: {}", ob.rejected.as_deref().unwrap_or(""))
                }
            );
            if !ob.binding.is_empty() {
                let _ = writeln!(o, "\nBounds the searched leg sits on:");
                for b in &ob.binding {
                    let _ = writeln!(o, "- {b}");
                }
            }
            o.push('\n');
        }
        let r = &ob.rates_at_extended_pct;
        let _ = writeln!(
            o,
            "Instantaneous ratios at the extended posture against the gear model: knee {:+.2} %, ankle {:+.2} %, tmt {:+.2} %.\n",
            r.knee, r.ankle, r.tmt
        );
    }

    /// report.json text.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a report always serialises");
        s.push('\n');
        s
    }

    /// The readable report (Markdown, also fine in a terminal).
    pub fn to_markdown(&self) -> String {
        let mut o = String::new();
        let _ = writeln!(o, "# synth report: {}\n", self.name);
        self.summary_markdown(&mut o);
        self.input_markdown(&mut o);
        let _ = writeln!(
            o,
            "Gear model ratios: knee {:.4}, ankle {:.4}, tmt {:.4}\n",
            self.ratios.knee, self.ratios.ankle, self.ratios.tmt
        );
        let _ = writeln!(
            o,
            "## Four-bars (own frame: origin at input pivot, x toward output pivot; at crouch)\n"
        );
        let _ = writeln!(
            o,
            "a: input horn (O_in to A), b: output horn (O_out to B), c: coupler (A to B), d: ground (the segment, O_in to O_out); φ₁, ψ₁: the horns' angles at the crouch.\n"
        );
        let _ = writeln!(
            o,
            "| four-bar | ground | d mm | a mm | b mm | c mm | φ₁ ° | ψ₁ ° | Δφ ° | Δψ ° | worst err ° | μ range ° | class |"
        );
        let _ = writeln!(o, "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|");
        for f in &self.fourbars {
            let _ = writeln!(
                o,
                "| {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.3} | {:.1}–{:.1} | {} |",
                f.name,
                f.ground,
                f.d_mm,
                f.a_mm,
                f.b_mm,
                f.c_mm,
                f.phi1_deg,
                f.psi1_deg,
                f.dphi_deg,
                f.dpsi_deg,
                f.worst_error_deg,
                f.mu_min_deg,
                f.mu_max_deg,
                f.grashof
            );
        }
        let _ = writeln!(o, "\nPins at the crouch (mm, four-bar frame):\n");
        let _ = writeln!(o, "| four-bar | A₁ | B₁ | A₂ | B₂ | A₂′ |");
        let _ = writeln!(o, "|---|---|---|---|---|---|");
        let p = |x: PointMm| format!("({:.2}, {:.2})", x[0], x[1]);
        for f in &self.fourbars {
            let q = &f.pins_mm;
            let _ = writeln!(
                o,
                "| {} | {} | {} | {} | {} | {} |",
                f.name,
                p(q.a1),
                p(q.b1),
                p(q.a2),
                p(q.b2),
                p(q.a2_inverted)
            );
        }
        let _ = writeln!(o, "\n## Joints against the gear model ({} hip samples + stand)\n", self.samples);
        let _ = writeln!(
            o,
            "| joint | ideal ratio | worst err ° | at hip ° | RMS ° | stand err ° | dθ/dθ_hip range |"
        );
        let _ = writeln!(o, "|---|---:|---:|---:|---:|---:|---|");
        for j in &self.joints {
            let stand = j.stand_error_deg.map_or("–".to_string(), |x| format!("{x:+.3}"));
            let _ = writeln!(
                o,
                "| {} | {:.4} | {:.3} | {:.2} | {:.3} | {} | {:.4}–{:.4} |",
                j.name,
                j.ideal_ratio,
                j.worst_error_deg,
                j.worst_at_hip_deg,
                j.rms_error_deg,
                stand,
                j.ratio_min,
                j.ratio_max
            );
        }
        let _ = writeln!(
            o,
            "\nCg path deviation, linkage vs gear model: {:.3} mm (at hip {:.2}°)\n",
            self.cg_deviation_mm, self.cg_deviation_at_hip_deg
        );
        self.objective_section(&mut o);
        self.against_gear_model(&mut o);
        let ic = &self.interference_check;
        let _ = writeln!(
            o,
            "## Interference (clearance {:.2} mm, whole stroke: grid {:.4}°, {} placements{})\n",
            ic.clearance_mm,
            ic.grid_step_deg,
            ic.placements,
            if ic.steered.is_empty() {
                String::new()
            } else {
                format!("; the search steered {} clear", ic.steered.join(", "))
            }
        );
        if self.interference.is_empty() {
            let _ = writeln!(o, "No interference.\n");
        } else {
            let _ = writeln!(o, "| parts | hip from ° | hip to ° | depth mm |");
            let _ = writeln!(o, "|---|---:|---:|---:|");
            for i in &self.interference {
                let _ = writeln!(
                    o,
                    "| {} × {} | {:.2} | {:.2} | {:.3} |",
                    i.parts[0], i.parts[1], i.hip_from_deg, i.hip_to_deg, i.depth_mm
                );
            }
            o.push('\n');
        }
        let mut cl = self.clearances.clone();
        cl.sort_by(|a, b| a.min_mm.total_cmp(&b.min_mm));
        let _ = writeln!(o, "Least distances (closest first):\n");
        let _ = writeln!(o, "| parts | min mm | at hip ° |");
        let _ = writeln!(o, "|---|---:|---:|");
        for c in &cl {
            let _ =
                writeln!(o, "| {} × {} | {:.3} | {:.2} |", c.parts[0], c.parts[1], c.min_mm, c.at_hip_deg);
        }
        o.push('\n');
        self.stack_markdown(&mut o);
        self.takeoff_markdown(&mut o);
        self.jump_markdown(&mut o);
        self.landing_markdown(&mut o);
        self.strength_markdown(&mut o);
        if self.passed {
            let _ = writeln!(o, "Result: PASS");
        } else {
            let _ = writeln!(o, "Result: FAIL");
            for f in &self.failures {
                let _ = writeln!(o, "- {f}");
            }
            if !self.not_written.is_empty() {
                let _ = writeln!(o, "\nNot written, as this leg cannot be built into them:");
                for n in &self.not_written {
                    let _ = writeln!(o, "- {}: {}", n.file, n.reason);
                }
            }
        }
        o
    }
}

impl Report {
    /// The landing.
    fn landing_markdown(&self, o: &mut String) {
        let Some(l) = &self.landing else { return };
        let _ = writeln!(
            o,
            "## Landing, simulated (from {:.2} m, pitch {:.1}°, {:.2} m/s forward)\n",
            l.drop_height_m, l.pitch_deg, l.forward_speed_mps
        );
        let ending = match l.ending {
            "rebound" => format!(
                "It rebounds at {:.2} m/s: its Cg rises {:.1} mm.",
                l.rebound_mps,
                l.rebound_height_m * 1e3
            ),
            "settles" => "It settles on its leg.".to_string(),
            "falls" => match l.grounded.as_deref() {
                // A fall that does not tip is a link come down (landing.rs).
                Some(part) if l.tips == "no" => {
                    format!(
                        "It comes down onto {part}, where the simulation ends (its contacts are the heel and the toe tip)."
                    )
                }
                _ => format!("It falls {}.", if l.tips == "back" { "back" } else { "forward" }),
            },
            _ => format!("The simulation stopped short: {}.", l.failure.as_deref().unwrap_or("")),
        };
        let _ = writeln!(
            o,
            "| peak ground force | deepest hip | crouch stop | tips | touch-down impulse | spring holds | lost (impacts) |"
        );
        let _ = writeln!(o, "|---:|---:|---|---|---:|---:|---:|");
        let _ = writeln!(
            o,
            "| {:.1} N ({:.2} × weight) at {:.1} ms | {:.1}° | {} | {} | {:.3} N·s | {:.2} J | {:.2} J ({:.2} J) |\n",
            l.peak_ground_force_n,
            l.peak_ground_force_weights,
            l.peak_at_s * 1e3,
            l.min_hip_deg,
            match (l.crouch_stop_at_s, l.crouch_stop_impulse_nms) {
                (Some(t), Some(j)) => format!("reached at {:.1} ms, {:.2} mN·m·s", t * 1e3, j * 1e3),
                (Some(t), None) => format!("reached at {:.1} ms", t * 1e3),
                _ => "not reached".into(),
            },
            l.tips,
            l.touchdown_impulse_ns,
            l.energy_spring_j,
            l.energy_lost_j,
            l.energy_impacts_j
        );
        let _ = writeln!(o, "{ending}\n");
    }

    /// The pins' loads and the strength table.
    fn strength_markdown(&self, o: &mut String) {
        let when = |case: &str, t: Option<f64>| match t {
            Some(t) => format!("{case}, t = {:.1} ms", t * 1e3),
            None => case.to_string(),
        };
        if let Some(l) = &self.loads {
            let _ = writeln!(
                o,
                "## Pin loads (Newton–Euler along the massed linkage's jump and landing)
"
            );
            if let Some(s) = &l.stop {
                let _ = writeln!(
                    o,
                    "The hip reaches its extended stop {} at t = {:.1} ms, at {:.1} rad/s: an impulse of {:.2} mN·m·s; against a stop of {:.0} N·m/rad (`[actuator] stop_stiffness`) it peaks at {:.2} N·m over {:.1} ms.\n",
                    if s.in_flight { "in flight" } else { "on the ground" },
                    s.t_s * 1e3,
                    s.hip_rate_radps.abs(),
                    s.impulse_nms.abs() * 1e3,
                    s.stiffness_nm_per_rad,
                    s.peak_torque_nm,
                    s.duration_s * 1e3
                );
            }
            let _ = writeln!(
                o,
                "| pin | crouch hold N | take-off N | stop N·s | stop peak N | landing N | crouch stop N | worst N | when |"
            );
            let _ = writeln!(o, "|---|---:|---:|---:|---:|---:|---:|---:|---|");
            let opt = |v: Option<f64>, scale: f64, p: usize| {
                v.map_or("–".to_string(), |v| format!("{:.*}", p, v * scale))
            };
            for p in &l.pins {
                let _ = writeln!(
                    o,
                    "| {} | {:.1} | {:.1} | {} | {} | {} | {} | {:.1} | {} |",
                    p.pin,
                    p.crouch_hold_n,
                    p.takeoff_n,
                    opt(p.stop_impulse_ns, 1.0, 4),
                    opt(p.stop_peak_n, 1.0, 1),
                    opt(p.landing_n, 1.0, 1),
                    opt(p.crouch_stop_peak_n, 1.0, 1),
                    p.peak_n,
                    when(p.case, p.t_s)
                );
            }
            o.push('\n');
        }
        let s = &self.strength;
        let _ = writeln!(
            o,
            "## Strength ({}, {} pins, safety factor {})\n",
            s.material, s.pin_material, s.safety_factor
        );
        if let Some(why) = &s.not_checked {
            let _ = writeln!(o, "Not checked: {why}.\n");
            return;
        }
        if let Some(w) = s.parts.iter().min_by(|a, b| a.factor.total_cmp(&b.factor)) {
            let _ = writeln!(
                o,
                "Weakest: {} in {}{}, factor {:.2} ({}).\n",
                w.part,
                w.mode,
                w.at.as_ref().map_or(String::new(), |a| format!(" at the {a}")),
                w.factor,
                when(w.case, w.t_s)
            );
        }
        let _ = writeln!(o, "| part | mode | at | load N | capacity N | factor | case |");
        let _ = writeln!(o, "|---|---|---|---:|---:|---:|---|");
        for p in &s.parts {
            let _ = writeln!(
                o,
                "| {} | {} | {} | {:.1} | {:.1} | {:.2}{} | {} |",
                p.part,
                p.mode,
                p.at.as_deref().unwrap_or(""),
                p.load_n,
                p.capacity_n,
                p.factor,
                if p.factor < s.safety_factor { " ✗" } else { "" },
                when(p.case, p.t_s)
            );
        }
        o.push('\n');
    }

    /// The plate stack: the layers with their plates, the pins with what they pass
    /// through.
    fn stack_markdown(&self, o: &mut String) {
        let st = &self.stack;
        let _ = writeln!(
            o,
            "## Plate stack ({} layers, {:.2} mm across; the fewest layers, then the fewest plates and spacers{})\n",
            st.layers,
            st.thickness_mm,
            if st.solved { "" } else { "; NO STACK keeps every plate clear: these are the design's layers" }
        );
        let _ = writeln!(o, "| plate | layer | parts |");
        let _ = writeln!(o, "|---|---:|---|");
        let mut plates = st.plates.clone();
        plates.sort_by_key(|p| p.layer);
        for p in &plates {
            let _ = writeln!(o, "| {} | {} | {} |", p.name, p.layer, p.parts.join(", "));
        }
        let _ = writeln!(o, "\n| pin | through (layer order) | spacers in | length mm |");
        let _ = writeln!(o, "|---|---|---|---:|");
        for p in &st.pins {
            let spacers: Vec<String> =
                p.spacer_layers.iter().map(|l| crate::stack::layer_label(*l)).collect();
            let _ = writeln!(
                o,
                "| {} {} | {} | {} | {:.2} |",
                p.kind,
                p.name,
                p.plates.join(" · "),
                if spacers.is_empty() { "-".to_string() } else { spacers.join(", ") },
                p.length_mm
            );
        }
        let _ = writeln!(o, "\nThe parts list is bom.csv; stack.svg draws each pin's section.\n");
    }

    /// The verdict first: what failed, the three joints, the simulated take-off, and
    /// what is worth knowing.
    fn summary_markdown(&self, o: &mut String) {
        if self.passed {
            let _ = writeln!(o, "**Result: PASS**: every check passes.\n");
        } else {
            let n = self.failures.len();
            let _ = writeln!(o, "**Result: FAIL**: {n} check{} failed.\n", if n == 1 { "" } else { "s" });
            for f in &self.failures {
                let _ = writeln!(o, "- {f}");
            }
            o.push('\n');
        }
        let bound = self.max_error_deg;
        let joints: Vec<String> = self
            .joints
            .iter()
            .map(|j| {
                let flag = if j.worst_error_deg.abs() > bound { " (over the bound)" } else { "" };
                format!("{} {:.3}°{flag}", j.name, j.worst_error_deg)
            })
            .collect();
        let _ = writeln!(
            o,
            "- Worst joint errors against the gear model (bound ±{bound:.1}°): {}.",
            joints.join(", ")
        );
        let sim = match &self.jump.linkage_massed {
            Some(j) => match (j.v_mps, j.angle_deg, j.hip_at_liftoff_deg) {
                (Some(v), Some(a), Some(h)) => {
                    format!("{v:.2} m/s at {a:.1}° from +x, hip at {h:.1}° when the toe leaves the ground")
                }
                _ => match (&j.grounded, j.grounded_s) {
                    (Some(part), Some(t)) => format!(
                        "no lift-off: {part} comes down onto the ground {}, where the simulation ends (it models the heel and toe-tip contacts alone)",
                        crate::jump::from_release(t)
                    ),
                    _ => format!("no lift-off: the run ends in {}", j.ending),
                },
            },
            None => self
                .jump
                .not_simulated
                .iter()
                .find(|n| n.run == "linkage_massed")
                .map_or_else(|| "not simulated".to_string(), |n| format!("not simulated: {}", n.reason)),
        };
        let _ = writeln!(o, "- Simulated take-off (the linkage, every part's mass): {sim}.");
        for w in &self.warnings {
            let _ = writeln!(o, "- warning: {w}");
        }
        o.push('\n');
    }

    /// The design as it was run, so a reader sees what the figures are of.
    fn input_markdown(&self, o: &mut String) {
        let i = &self.input;
        let s = &i.segments_mm;
        let _ = writeln!(o, "## The design as run\n");
        let heel = if s.heel > 0.0 { format!(", heel {}", plain(s.heel)) } else { String::new() };
        let _ = writeln!(
            o,
            "Segments (mm): toe {}, foot {}, shin {}, thigh {}, hip to Cg {}{heel}. Body {} g, leg {} g.",
            plain(s.toe),
            plain(s.foot),
            plain(s.shin),
            plain(s.thigh),
            plain(s.hip_cg),
            plain(i.body_g),
            plain(i.leg_g)
        );
        let _ = match (i.spring_nm_per_rad, i.spring_from) {
            (Some(k), Some("design")) => writeln!(o, "Hip spring {} N·m/rad.\n", plain(k)),
            (Some(k), _) => writeln!(o, "Hip spring {k:.4} N·m/rad, sized for target_takeoff_speed.\n"),
            _ => writeln!(o, "No hip spring.\n"),
        };
        let _ = writeln!(o, "| posture | hip ° | knee ° | ankle ° | tmt ° |");
        let _ = writeln!(o, "|---|---:|---:|---:|---:|");
        for name in ["crouch", "stand", "extended"] {
            if let Some(p) = i.postures_deg.get(name) {
                let _ = writeln!(
                    o,
                    "| {name} | {} | {} | {} | {} |",
                    plain(p.hip),
                    plain(p.knee),
                    plain(p.ankle),
                    plain(p.tmt)
                );
            }
        }
        o.push('\n');
    }
}

/// Reads one figure of a take-off estimate.
type Field = fn(&TakeoffReport) -> f64;

/// Reads one figure of a simulated take-off, as text.
type JumpField = fn(&JumpReport) -> String;

impl Report {
    fn jump_markdown(&self, o: &mut String) {
        let j = &self.jump;
        let _ = writeln!(
            o,
            "## Take-off, simulated (ground contact at heel and toe tip, friction {:.2})\n",
            j.friction
        );
        let cols = [&j.gear, &j.gear_massed, &j.linkage, &j.linkage_massed];
        if cols.iter().all(|c| c.is_none()) {
            match j.not_simulated.first() {
                Some(n) if j.not_simulated.iter().all(|m| m.reason == n.reason) => {
                    let _ = writeln!(o, "No simulation: {}.\n", n.reason);
                }
                _ => {
                    let _ = writeln!(o, "No simulation:\n");
                    for n in &j.not_simulated {
                        let _ = writeln!(o, "- {}: {}", n.run, n.reason);
                    }
                    o.push('\n');
                }
            }
            return;
        }
        let _ = writeln!(o, "| | gear | gear, massed | linkage | linkage, massed |");
        let _ = writeln!(o, "|---|---:|---:|---:|---:|");
        let opt = |x: Option<f64>, p: usize| x.map_or("–".to_string(), |v| format!("{v:.p$}"));
        let rows: [(&str, JumpField); 11] = [
            ("ends in", |r| r.ending.to_string()),
            ("hold at the crouch s", |r| format!("{:.3}", r.solved_delay_s.unwrap_or(r.delay_s))),
            ("tilt at release °", |r| format!("{:.2}", r.tilt_at_release_deg)),
            ("lift-off s after release", |r| r.liftoff_s.map_or("–".into(), |v| format!("{v:.4}"))),
            ("V at lift-off m/s", |r| r.v_mps.map_or("–".into(), |v| format!("{v:.3}"))),
            ("angle from +x °", |r| r.angle_deg.map_or("–".into(), |v| format!("{v:.1}"))),
            ("ω rad/s", |r| r.omega_radps.map_or("–".into(), |v| format!("{v:.2}"))),
            ("hip at lift-off °", |r| r.hip_at_liftoff_deg.map_or("–".into(), |v| format!("{v:.1}"))),
            ("both points left together", |r| if r.dynamically_stable { "yes".into() } else { "no".into() }),
            ("largest friction ratio", |r| format!("{:.3}", r.max_friction_ratio)),
            ("slips", |r| if r.slips { "yes".into() } else { "no".into() }),
        ];
        for (label, f) in rows {
            let cell = |c: &Option<JumpReport>| c.as_ref().map_or("–".to_string(), f);
            let _ = writeln!(
                o,
                "| {label} | {} | {} | {} | {} |",
                cell(&j.gear),
                cell(&j.gear_massed),
                cell(&j.linkage),
                cell(&j.linkage_massed)
            );
        }
        if !j.not_simulated.is_empty() {
            let _ = writeln!(o, "\nNot simulated:");
            for n in &j.not_simulated {
                let _ = writeln!(o, "- {}: {}", n.run, n.reason);
            }
        }
        if let Some(t) = j.target_angle_deg {
            let runs = [
                ("gear", &j.gear),
                ("gear, massed", &j.gear_massed),
                ("linkage", &j.linkage),
                ("linkage, massed", &j.linkage_massed),
            ];
            let solved: Vec<&str> = runs
                .iter()
                .filter(|(_, c)| c.as_ref().is_some_and(|r| r.solved_delay_s.is_some()))
                .map(|(n, _)| *n)
                .collect();
            let _ = if solved.is_empty() {
                writeln!(o, "\nA hold was asked for a take-off angle of {t:.1}°; none reaches it:")
            } else if solved.len() == runs.len() {
                writeln!(o, "\nHold solved for a take-off angle of {t:.1}° (the hold row above).")
            } else {
                writeln!(
                    o,
                    "\nHold solved for a take-off angle of {t:.1}° for {}; not for:",
                    solved.join("; ")
                )
            };
            for (name, c) in runs {
                if let Some(why) = c.as_ref().and_then(|r| r.unreachable.as_ref()) {
                    let _ = writeln!(o, "- {name}: {why}");
                }
            }
        }
        // Against the toe-flat estimates.
        let t = &self.takeoff;
        let pairs = [
            ("gear", t.gear.as_ref(), j.gear.as_ref()),
            ("gear, massed", t.gear_massed.as_ref(), j.gear_massed.as_ref()),
            ("linkage", t.linkage.as_ref(), j.linkage.as_ref()),
            ("linkage, massed", t.linkage_massed.as_ref(), j.linkage_massed.as_ref()),
        ];
        let _ = writeln!(o, "\nSimulated against the toe-flat estimate (V⁺ and the direction of V⁻):\n");
        let _ = writeln!(
            o,
            "| | toe-flat V⁺ m/s | simulated V m/s | toe-flat angle ° | simulated angle ° | Δ angle ° |"
        );
        let _ = writeln!(o, "|---|---:|---:|---:|---:|---:|");
        let mut off = Vec::new();
        for (name, est, sim) in pairs {
            let (Some(e), Some(s)) = (est, sim) else { continue };
            let d = s.angle_deg.map(|a| a - e.angle_deg);
            let _ = writeln!(
                o,
                "| {name} | {:.3} | {} | {:.1} | {} | {} |",
                e.v_plus_mps,
                opt(s.v_mps, 3),
                e.angle_deg,
                opt(s.angle_deg, 1),
                d.map_or("–".into(), |x| format!("{x:+.1}"))
            );
            if d.is_some_and(|x| x.abs() > 5.0) {
                off.push(name);
            }
        }
        if !off.is_empty() {
            let _ = writeln!(
                o,
                "\nThe simulated direction differs from the toe-flat estimate by more than 5° for {}: the estimate leaves out the leg tipping about its toe, so the simulated figures are the ones to design with.",
                off.join("; ")
            );
        }
        o.push('\n');
    }
}

impl Report {
    fn takeoff_markdown(&self, o: &mut String) {
        let t = &self.takeoff;
        let _ = writeln!(o, "## Take-off (leg flat on its toe; CCW + in the leg frame)\n");
        let cols = [
            ("gear", &t.gear),
            ("linkage", &t.linkage),
            ("gear, massed", &t.gear_massed),
            ("linkage, massed", &t.linkage_massed),
        ];
        if cols.iter().all(|(_, c)| c.is_none()) {
            let _ = writeln!(o, "No estimate: give [actuator] spring or target_takeoff_speed.\n");
        } else {
            let _ = writeln!(o, "| | gear | linkage | Δ | gear, massed | linkage, massed | Δ |");
            let _ = writeln!(o, "|---|---:|---:|---:|---:|---:|---:|");
            let rows: [(&str, Field); 7] = [
                ("V⁻ m/s", |r| r.v_minus_mps),
                ("V⁻ angle from +x °", |r| r.angle_deg),
                ("V⁺ m/s", |r| r.v_plus_mps),
                ("ω_body⁻ rad/s", |r| r.omega_body_minus_radps),
                ("ω⁺ rad/s", |r| r.omega_plus_radps),
                ("hip rate rad/s", |r| r.hip_rate_radps),
                ("spring N·m/rad", |r| r.spring_nm_per_rad),
            ];
            let cell = |c: &Option<TakeoffReport>, f: Field| {
                c.as_ref().map_or("–".into(), |r| format!("{:.3}", f(r)))
            };
            let diff = |a: &Option<TakeoffReport>,
                        b: &Option<TakeoffReport>,
                        f: fn(&TakeoffReport) -> f64| match (a, b) {
                (Some(a), Some(b)) => format!("{:+.3}", f(b) - f(a)),
                _ => "–".into(),
            };
            for (label, f) in rows {
                let _ = writeln!(
                    o,
                    "| {label} | {} | {} | {} | {} | {} | {} |",
                    cell(&t.gear, f),
                    cell(&t.linkage, f),
                    diff(&t.gear, &t.linkage, f),
                    cell(&t.gear_massed, f),
                    cell(&t.linkage_massed, f),
                    diff(&t.gear_massed, &t.linkage_massed, f)
                );
            }
            if let Some(g) = &t.gear
                && let Some(k) = g.spring_for_target_nm_per_rad
            {
                let lk = t.linkage.as_ref().and_then(|l| l.spring_for_target_nm_per_rad);
                let _ = writeln!(
                    o,
                    "\nSpring for the target take-off speed: gear {k:.3} N·m/rad, linkage {}",
                    lk.map_or("–".into(), |x| format!("{x:.3} N·m/rad"))
                );
            }
            if t.gear.as_ref().is_some_and(|g| g.points_backward) {
                let _ = writeln!(o, "\nV⁻ points backward (above 90° from +x) with the toe flat.");
            }
            o.push('\n');
        }
        let _ = writeln!(o, "Static stability (contact span from the heel to the toe tip):\n");
        let _ = writeln!(
            o,
            "| posture | body Cg x mm (design) | body Cg x mm (linkage) | whole Cg x mm (linkage) | margin mm | |"
        );
        let _ = writeln!(o, "|---|---:|---:|---:|---:|---|");
        for name in ["crouch", "stand", "extended"] {
            if let Some(s) = self.stability.get(name) {
                let _ = writeln!(
                    o,
                    "| {name} | {:.2} | {:.2} | {:.2} | {:.2} | {} |",
                    s.cg_x_mm, s.linkage_cg_x_mm, s.total_cg_x_mm, s.margin_mm, s.note
                );
            }
        }
        if self.stability.values().next().is_some_and(|s| !s.counts_leg_mass) {
            let _ = writeln!(
                o,
                "\nJudged on the body Cg as designed; give [mass.parts] to judge the whole robot's Cg."
            );
        }
        o.push('\n');
    }
}

fn path_report(an: &Analysis) -> PathReport {
    let p = &an.path;
    let deg = |v: &[f64]| v.iter().map(|x| x.to_degrees()).collect::<Vec<_>>();
    PathReport {
        hip_deg: deg(&p.hip_rad),
        knee_deg: deg(&p.joints_rad[0]),
        ankle_deg: deg(&p.joints_rad[1]),
        tmt_deg: deg(&p.joints_rad[2]),
        body_speed_massed_mps: p.body_speed_massed_mps.clone(),
        coupler_joints_deg: [
            deg(&p.coupler_joints_rad[0]),
            deg(&p.coupler_joints_rad[1]),
            deg(&p.coupler_joints_rad[2]),
        ],
    }
}

fn takeoff_report(t: &crate::takeoff::Takeoff) -> TakeoffReport {
    TakeoffReport {
        spring_nm_per_rad: t.spring_nm_per_rad,
        v_minus_mps: t.speed_minus_mps,
        v_minus_xz_mps: [t.v_minus_mps.x, t.v_minus_mps.y],
        angle_deg: t.angle_deg,
        points_backward: t.angle_deg.abs() > 90.0,
        v_plus_mps: t.v_plus_mps,
        omega_body_minus_radps: t.omega_body_minus_radps,
        omega_plus_radps: t.omega_plus_radps,
        hip_rate_radps: t.hip_rate_radps,
        spring_for_target_nm_per_rad: t.spring_for_target_nm_per_rad,
    }
}

fn joint_report(j: &JointCheck) -> JointReport {
    JointReport {
        name: j.joint.name(),
        ideal_ratio: j.ideal_ratio,
        worst_error_deg: j.worst_error_rad.to_degrees(),
        worst_at_hip_deg: j.worst_at_hip_rad.to_degrees(),
        rms_error_deg: j.rms_error_rad.to_degrees(),
        stand_error_deg: j.stand_error_rad.map(f64::to_degrees),
        ratio_min: j.ratio_min,
        ratio_max: j.ratio_max,
    }
}

impl Report {
    /// The linkage against its gear model, side by side: the joints, the body's path and
    /// pitch, and the take-off (toe flat and simulated).
    fn against_gear_model(&self, o: &mut String) {
        use std::fmt::Write as _;
        let _ = writeln!(o, "### The linkage against its gear model\n");
        let _ = writeln!(o, "| figure | linkage | gear model | difference |");
        let _ = writeln!(o, "|---|---:|---:|---:|");
        let worst: Vec<String> =
            self.joints.iter().map(|j| format!("{} {:.3}°", j.name, j.worst_error_deg)).collect();
        let _ = writeln!(o, "| worst joint error | {} | 0 | |", worst.join(", "));
        let _ = writeln!(
            o,
            "| Cg path | | | {:.3} mm (at hip {:.2}°) |",
            self.cg_deviation_mm, self.cg_deviation_at_hip_deg
        );
        let _ = writeln!(
            o,
            "| body pitch | | | {:.3}° (at hip {:.2}°) |",
            self.pitch_deviation_deg, self.pitch_deviation_at_hip_deg
        );
        if let (Some(l), Some(g)) = (&self.takeoff.linkage, &self.takeoff.gear) {
            let _ = writeln!(
                o,
                "| take-off, toe flat (massless): V⁻, direction, ω_B⁻ | {:.4} m/s, {:.2}°, {:.2} rad/s | {:.4} m/s, {:.2}°, {:.2} rad/s | {:+.2} %, {:+.2}°, {:+.2} rad/s |",
                l.v_minus_mps,
                l.angle_deg,
                l.omega_body_minus_radps,
                g.v_minus_mps,
                g.angle_deg,
                g.omega_body_minus_radps,
                (l.v_minus_mps / g.v_minus_mps - 1.0) * 100.0,
                l.angle_deg - g.angle_deg,
                l.omega_body_minus_radps - g.omega_body_minus_radps
            );
        }
        let sim = |j: &JumpReport| match (j.v_mps, j.angle_deg, j.omega_radps) {
            (Some(v), Some(a), Some(w)) => Some((v, a, w)),
            _ => None,
        };
        match (self.jump.linkage_massed.as_ref().and_then(sim), self.jump.gear_massed.as_ref().and_then(sim))
        {
            (Some(l), Some(g)) => {
                let _ = writeln!(
                    o,
                    "| take-off, simulated (every part's mass): speed, angle, ω | {:.3} m/s, {:.2}°, {:.2} rad/s | {:.3} m/s, {:.2}°, {:.2} rad/s | {:+.2} %, {:+.2}°, {:+.2} rad/s |",
                    l.0,
                    l.1,
                    l.2,
                    g.0,
                    g.1,
                    g.2,
                    (l.0 / g.0 - 1.0) * 100.0,
                    l.1 - g.1,
                    l.2 - g.2
                );
            }
            _ => {
                let _ = writeln!(o, "| take-off, simulated | – | – | one of the two does not lift off |");
            }
        }
        let _ = writeln!(o);
    }
}
