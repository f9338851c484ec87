//! The design input: `design.toml` as the user writes it, and the validated design.
//!
//! Two stages, as in docs/design-toml.md:
//! - [`DesignFile`] mirrors `design.toml` one to one (millimetres, degrees, grams),
//!   with every value's place in the file kept for error messages;
//! - [`Design`] is the validated design in SI units (metres, radians, kilograms).
//!
//! Entry points: [`Design::load`] (read a file), [`Design::from_toml_str`] (parse text
//! that came from a named source). Every problem is a [`DesignError`] that names the
//! file, the line and column, and the key.
//!
//! The module's files: `keys.rs` (the numeric keys a sweep may vary and their ranges),
//! `file.rs` (the file as written), `error.rs` (errors with their place, in a designer's
//! words), `validate.rs` (one function per table of the file, each with its defaults),
//! and here the validated design.

mod error;
mod file;
mod keys;
mod validate;

pub use error::{DesignError, decimals, short};
pub use file::*;
pub use keys::{LIMITS, is_file_name, is_numeric_key, key_label, key_position, limits_of, numeric_keys};
pub use validate::MAX_LAYER;

use crate::kinematics::{GearModel, Posture, Segments};
use error::Source;
use std::path::Path;

/// Tolerance on a stand posture's distance from the gear line before it is reported (docs/design-toml.md).
pub const STAND_OFF_GEAR_TOLERANCE_DEG: f64 = 0.5;
/// Largest disagreement, in degrees, between a given extended posture and the one the
/// `[gear]` ratios imply, when both forms are given.
pub const FORMS_AGREE_TOLERANCE_DEG: f64 = 0.01;

/// Largest design file synth reads, bytes (a design is about 2 KB).
pub const MAX_DESIGN_BYTES: u64 = 1 << 20;

/// Longest hold at the crouch `[jump] delay_s` may ask for, s.
pub const MAX_DELAY_S: f64 = 5.0;
/// Largest Coulomb coefficient `[jump] friction` may give.
pub const MAX_FRICTION: f64 = 10.0;

/// Mass layout of the design.
#[derive(Debug, Clone, PartialEq)]
pub struct Masses {
    /// Body mass m_B, kg.
    pub body_kg: f64,
    /// Leg mass m_L, kg.
    pub leg_kg: f64,
    /// Body inertia about the pitch axis, kg·m².
    pub body_inertia_kgm2: f64,
    /// Per-segment masses (toe, foot, shin, thigh), kg, when the design gives them.
    pub parts_kg: [Option<f64>; 4],
}

/// Hip actuator.
#[derive(Debug, Clone, PartialEq)]
pub struct Actuator {
    /// Torsional spring at the hip, N·m/rad, unstretched at the extended hip angle.
    pub spring_nm_per_rad: Option<f64>,
    /// Take-off speed V⁺ the spring is to be sized for, m/s.
    pub target_takeoff_speed_mps: Option<f64>,
    /// Rotational stiffness of the hip's extended stop, N·m/rad (`stop_stiffness`; default
    /// [`DEFAULT_STOP_STIFFNESS_NM_PER_RAD`]): it turns the stop's impulse
    /// into a peak force (docs/loads.md).
    pub stop_stiffness_nm_per_rad: f64,
}

/// Synthesis settings (`[linkage]`).
#[derive(Debug, Clone, PartialEq)]
pub struct LinkageSettings {
    /// Every four-bar keeps μ in [min, π − min], rad.
    pub min_transmission_rad: f64,
    /// Longest horn or coupler as a multiple of its ground segment.
    pub max_link_ratio: f64,
    /// Acceptance bound on any joint vs the gear model, rad.
    pub max_error_rad: f64,
    /// Whether the synthesis search rejects interfering candidates.
    pub interference_in_search: bool,
    /// Layer of each four-bar's horns and coupler in the search's interference check:
    /// knee, ankle, tmt.
    pub layers: [i64; 3],
    /// The layers the design gives (`[linkage.<fourbar>] layer`): each fixes that
    /// four-bar's coupler's layer in the plate stack, counted from the body bracket's.
    pub layers_given: [Option<i64>; 3],
    /// Search the ankle and tmt four-bars against the real output of the four-bars
    /// before them, minimising their joints' errors in series.
    pub in_series: bool,
    /// Make the `joints` leg from the four-bars' candidate sets, paired where their errors
    /// cancel in the joints ([`crate::pipeline::search`]); off, each four-bar's own best.
    pub paired: bool,
    /// What the search minimises (`[linkage] objective`).
    pub objective: Objective,
}

/// What the synthesis minimises (`[linkage] objective`). Every objective but `Joints`
/// starts from the `Joints` leg and searches the three four-bars together; the joint
/// bound `max_error`, the limits and the interference rules stay constraints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Objective {
    /// The worst joint error: each four-bar's own (the default), or over the four-bars'
    /// candidate sets with `paired`.
    Joints,
    /// The body's pose against the gear model over the stroke: Cg path (mm) + pitch (°).
    Body,
    /// The toe-flat take-off against the gear model's: direction (°) + 2 × V⁻ (%).
    Takeoff,
    /// The simulated take-off (every part's mass) against the gear model's: angle (°)/2
    /// + speed (%), at the design's hold.
    Jump,
}

impl Objective {
    /// Every objective, in the order of the documentation.
    pub const ALL: [Objective; 4] = [Objective::Joints, Objective::Body, Objective::Takeoff, Objective::Jump];

    /// Its name in design.toml.
    pub fn name(self) -> &'static str {
        match self {
            Objective::Joints => "joints",
            Objective::Body => "body",
            Objective::Takeoff => "takeoff",
            Objective::Jump => "jump",
        }
    }
}

/// Fabrication settings (`[fabrication]`), SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Fabrication {
    /// Width of every link, m.
    pub link_width_m: f64,
    /// Pin (and hole) diameter, m.
    pub pin_diameter_m: f64,
    /// Clearance between parts that share a layer, m.
    pub clearance_m: f64,
    /// Plate thickness, m.
    pub thickness_m: f64,
    /// Plate density, kg/m³.
    pub density_kg_m3: f64,
    /// Axial gap between two neighbouring layers (a washer's thickness), m: layer k's
    /// plates are centred at y = k × (thickness + layer_gap).
    pub layer_gap_m: f64,
    /// Hole diameter less pin diameter (a running clearance), m.
    pub pin_fit_m: f64,
    /// Width of the cutter's cut, m: contours are offset outward and holes inward by half.
    pub kerf_m: f64,
    /// The stock sheet the parts are nested on.
    pub sheet: Sheet,
    /// The plate's material, as every sheet names it.
    pub material: Material,
    /// The pins' material (`pin_material`, default `steel`).
    pub pin_material: crate::materials::PinMaterial,
    /// The least factor of capacity over load every part must have (`safety_factor`,
    /// default [`DEFAULT_SAFETY_FACTOR`]).
    pub safety_factor: f64,
}

/// The default `[fabrication] safety_factor`.
pub const DEFAULT_SAFETY_FACTOR: f64 = 2.0;

/// Default rotational stiffness of the hip's extended stop, N·m/rad (`[actuator]
/// stop_stiffness`): about a Ø8 × 2 mm Shore-A-70 rubber pad 20 mm from the hip
/// (docs/loads.md).
pub const DEFAULT_STOP_STIFFNESS_NM_PER_RAD: f64 = 50.0;

/// The plate's material.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Its name as the sheets print it (`PMMA`; `plate` when the design names none).
    pub name: String,
    /// Its density from [`crate::materials::PLATE_MATERIALS`], kg/m³, when it is one of them.
    pub table_density_kg_m3: Option<f64>,
    /// Its strength values (the table's, or the design's `modulus_gpa`, `strength_mpa`
    /// and `bearing_mpa`, which override the table's); `None`: not known, not checked.
    pub props: Option<crate::materials::Props>,
}

/// A stock sheet.
#[derive(Debug, Clone, PartialEq)]
pub struct Sheet {
    /// `A4`, `A3` or `W×H`.
    pub name: String,
    /// Width (the longer side), m.
    pub width_m: f64,
    /// Height, m.
    pub height_m: f64,
}

/// The default running clearance of a pin in its hole, mm: hole = pin + 0.1 mm.
pub const DEFAULT_PIN_FIT_MM: f64 = 0.1;

impl Fabrication {
    /// The lateral (y) position of a layer's mid-plane, m.
    pub fn layer_y_m(&self, layer: i64) -> f64 {
        layer as f64 * (self.thickness_m + self.layer_gap_m)
    }
}

/// What collision geometry the robot descriptions carry (`[export] collisions`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Collisions {
    /// Every part at its layer's depth, pin-joined pairs filtered, the heel and toe tip
    /// as the ground contacts.
    Layers,
    /// Only the heel and the toe tip, for the ground.
    GroundOnly,
    /// No collision geometry.
    None,
}

/// Export settings (`[export]`).
#[derive(Debug, Clone, PartialEq)]
pub struct ExportSettings {
    /// The robot descriptions' collision geometry.
    pub collisions: Collisions,
}

/// The body's outline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyShape {
    /// An ellipse with the given length and height as its axes.
    Ellipse,
    /// A box.
    Box,
}

/// The body outline, centred on the Cg, its length along the hip→Cg line.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Ellipse or box.
    pub shape: BodyShape,
    /// Along the hip→Cg line, m.
    pub length_m: f64,
    /// Across it, m.
    pub height_m: f64,
    /// Layer of the outline for the interference check; `None`: beside the leg, so it
    /// meets only the ground.
    pub layer: Option<i64>,
}

/// The take-off simulation's settings (`[jump]`).
#[derive(Debug, Clone, PartialEq)]
pub struct JumpSettings {
    /// Time the hip is held at the crouch before release, s.
    pub delay_s: f64,
    /// Take-off angle to solve the delay for, rad from +x (CCW).
    pub target_angle_rad: Option<f64>,
    /// Coulomb friction coefficient at the heel and the toe tip.
    pub friction: f64,
}

/// The landing simulation's settings (`[landing]`).
#[derive(Debug, Clone, PartialEq)]
pub struct LandingSettings {
    /// Height the robot falls from, m: the lowest contact point's, above the ground.
    pub drop_height_m: f64,
    /// The toe's pitch as it meets the ground, rad (CCW +).
    pub pitch_rad: f64,
    /// Forward speed as it meets the ground, m/s.
    pub forward_speed_mps: f64,
}

/// The default `[landing] drop_height_m`, m.
pub const DEFAULT_DROP_HEIGHT_M: f64 = 0.1;
/// The highest drop synth simulates, m.
pub const MAX_DROP_HEIGHT_M: f64 = 10.0;

/// A validated design in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// Names the output files.
    pub name: String,
    /// Segment lengths.
    pub segments: Segments,
    /// The gear model: crouch and extended postures and the ratios.
    pub gear: GearModel,
    /// The stand posture, when given.
    pub stand: Option<Posture>,
    /// Masses.
    pub masses: Masses,
    /// Hip actuator.
    pub actuator: Actuator,
    /// Synthesis settings.
    pub linkage: LinkageSettings,
    /// Fabrication settings.
    pub fabrication: Fabrication,
    /// The body outline.
    pub body: Body,
    /// The take-off simulation's settings.
    pub jump: JumpSettings,
    /// The landing simulation's settings.
    pub landing: LandingSettings,
    /// Export settings.
    pub export: ExportSettings,
    /// Each four-bar's problem (knee, ankle, tmt), resolved once here from the segments,
    /// the gear model and the bounds: what the synthesis, the checks and the leg-level
    /// searches all read.
    pub fourbars: [FourBarProblem; 3],
    /// The hip spring that drives every simulation and robot description, N·m/rad,
    /// resolved once here: `[actuator] spring`, or else the one the gear model's
    /// massless estimate (thesis eq. 3.20, inverted) sizes for `[actuator]
    /// target_takeoff_speed` ([`crate::kinematics::gear_spring_for_speed`]). `None` when
    /// the design gives neither, or no spring reaches the target. The take-off
    /// simulation, the MJCF and the report all read this value. (Each take-off
    /// estimate's own "spring for the target" is a separate figure: what that estimate
    /// would need.)
    pub hip_spring_nm_per_rad: Option<f64>,
    /// Things worth telling the user that do not stop the run.
    pub warnings: Vec<String>,
}

/// One four-bar's problem: its two-position task and the limits its links and its
/// transmission angle must keep (docs/synthesis.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FourBarProblem {
    /// The ground length and the two rockers' strokes.
    pub task: crate::synthesis::Task,
    /// Links from 3 × pin_diameter to max_link × d, μ within [min, π − min].
    pub limits: crate::synthesis::Limits,
}

impl Design {
    /// The problem of four-bar `spec` (resolved at validation).
    pub fn fourbar(&self, spec: &crate::kinematics::FourBarSpec) -> &FourBarProblem {
        &self.fourbars[spec.name.index()]
    }
}

impl Design {
    /// Reads and validates a design file.
    pub fn load(path: &Path) -> Result<Design, DesignError> {
        Design::from_toml_str(&Design::read_text(path)?, &path.display().to_string())
    }

    /// The text of a design file, or an error that names it.
    pub fn read_text(path: &Path) -> Result<String, DesignError> {
        use std::io::Read as _;
        let err = |message: String| DesignError {
            file: path.display().to_string(),
            line: None,
            column: None,
            key: None,
            message,
        };
        let f = std::fs::File::open(path).map_err(|e| err(format!("cannot read the design: {e}")))?;
        let mut bytes = Vec::new();
        // At most one byte past the limit is read, whatever the file is (/dev/zero too).
        f.take(MAX_DESIGN_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(|e| err(format!("cannot read the design: {e}")))?;
        if bytes.len() as u64 > MAX_DESIGN_BYTES {
            return Err(err(format!(
                "the file is larger than {} KB: a design is a short text file",
                MAX_DESIGN_BYTES >> 10
            )));
        }
        String::from_utf8(bytes).map_err(|e| {
            err(format!(
                "cannot read the design: it is not UTF-8 text (at byte {})",
                e.utf8_error().valid_up_to()
            ))
        })
    }

    /// Parses and validates design text; `file` names its source in messages.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Design, DesignError> {
        let src = Source { file, text };
        let raw: DesignFile = toml::from_str(text).map_err(|e| error::toml_error(&src, &e))?;
        validate::validate(&src, &raw)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_numeric_key_has_an_axis_name_with_a_unit() {
        // The units are LIMITS' (the file's own units); a plot's axis reads `name (unit)`.
        assert_eq!(key_label("segments.foot"), "foot segment (mm)");
        assert_eq!(key_label("postures.crouch.knee"), "crouch knee angle (°)");
        assert_eq!(key_label("linkage.max_link"), "max link (× the ground segment)");
        assert_eq!(key_label("jump.friction"), "friction (–)");
        for k in numeric_keys() {
            let l = key_label(k);
            let unit = l.rsplit_once(" (").map(|(_, u)| u.trim_end_matches(')'));
            assert!(matches!(unit, Some(u) if !u.is_empty()) && !l.starts_with(' '), "{k}: {l}");
            assert!(!l.contains('_') && !l.contains('.'), "{k}: {l}");
        }
    }

    const ROOK: &str = include_str!("../../templates/rook.toml");

    #[test]
    fn line_and_column_are_one_based() {
        let src = Source { file: "x", text: "ab\ncd\n" };
        assert_eq!(src.line_col(0), (1, 1));
        assert_eq!(src.line_col(4), (2, 2));
    }

    #[test]
    fn every_numeric_key_is_in_the_schema() {
        // Each key, set on the rook, is read by the parser (no "unknown field"), and the
        // template's own numeric keys are all listed.
        for key in numeric_keys() {
            let mut t: toml::Table = toml::from_str(ROOK).unwrap();
            let parts: Vec<&str> = key.split('.').collect();
            let mut cur = &mut t;
            for p in &parts[..parts.len() - 1] {
                cur = cur
                    .entry(p.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                    .as_table_mut()
                    .unwrap();
            }
            cur.insert(parts[parts.len() - 1].to_string(), toml::Value::Float(1.0));
            let text = toml::to_string(&t).unwrap();
            if let Err(e) = Design::from_toml_str(&text, "x") {
                assert!(!e.message.contains("unknown field"), "{key}: {e}");
                assert!(!e.message.contains("invalid type"), "{key}: {e}");
                assert!(!e.message.contains("is not what this key takes"), "{key}: {e}");
            }
        }
        fn leaves(prefix: &str, t: &toml::Table, out: &mut Vec<String>) {
            for (k, v) in t {
                let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                match v {
                    toml::Value::Table(t) => leaves(&key, t, out),
                    toml::Value::Float(_) | toml::Value::Integer(_) => out.push(key),
                    _ => {}
                }
            }
        }
        for (_, text) in crate::templates::TEMPLATES {
            let mut keys = Vec::new();
            leaves("", &toml::from_str(text).unwrap(), &mut keys);
            for k in keys {
                assert!(is_numeric_key(&k), "{k} missing from numeric_keys()");
            }
        }
    }

    #[test]
    fn rook_template_validates() {
        let d = Design::from_toml_str(ROOK, "rook.toml").unwrap();
        assert_eq!(d.name, "rook");
        assert!(d.warnings.is_empty(), "{:?}", d.warnings);
        assert!((d.segments.toe_m - 0.054).abs() < 1e-15);
    }

    #[test]
    fn the_keys_made_from_the_tables_are_the_schema_s() {
        // The list as it was written out by hand before it was made from the tables.
        let today: &[&str] = &[
            "segments.toe",
            "segments.foot",
            "segments.shin",
            "segments.thigh",
            "segments.hip_cg",
            "segments.heel",
            "postures.crouch.hip",
            "postures.crouch.knee",
            "postures.crouch.ankle",
            "postures.crouch.tmt",
            "postures.stand.hip",
            "postures.stand.knee",
            "postures.stand.ankle",
            "postures.stand.tmt",
            "postures.extended.hip",
            "postures.extended.knee",
            "postures.extended.ankle",
            "postures.extended.tmt",
            "gear.ratios.knee",
            "gear.ratios.ankle",
            "gear.ratios.tmt",
            "gear.hip_extended",
            "mass.body",
            "mass.leg",
            "mass.body_inertia",
            "mass.parts.toe",
            "mass.parts.foot",
            "mass.parts.shin",
            "mass.parts.thigh",
            "actuator.spring",
            "actuator.target_takeoff_speed",
            "linkage.min_transmission",
            "linkage.max_link",
            "linkage.max_error",
            "fabrication.link_width",
            "fabrication.pin_diameter",
            "fabrication.clearance",
            "fabrication.thickness",
            "fabrication.density",
            "fabrication.layer_gap",
            "fabrication.pin_fit",
            "fabrication.kerf",
            "body.length",
            "body.height",
            "jump.delay_s",
            "jump.target_angle_deg",
            "jump.friction",
            "landing.drop_height_m",
            "landing.pitch_deg",
            "landing.forward_speed_mps",
        ];
        assert_eq!(numeric_keys(), today);
    }
}
