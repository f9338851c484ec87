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

use crate::kinematics::{GearModel, Posture, Segments};
use serde::Deserialize;
use std::fmt;
use std::path::Path;
use toml::Spanned;

/// Tolerance on a stand posture's distance from the gear line before it is reported (docs/design-toml.md).
pub const STAND_OFF_GEAR_TOLERANCE_DEG: f64 = 0.5;
/// Largest disagreement, in degrees, between a given extended posture and the one the
/// `[gear]` ratios imply, when both forms are given.
pub const FORMS_AGREE_TOLERANCE_DEG: f64 = 0.01;

/// Every numeric (floating-point) key of design.toml, dotted: the keys a sweep may vary.
/// The per-segment, per-joint and per-posture keys are made from the leg's tables
/// ([`crate::kinematics::SEGMENTS`], [`crate::kinematics::CHAIN_JOINTS`], [`crate::kinematics::Joint::DRIVEN`]),
/// so a leg of another arity gets its keys from its tables.
pub fn numeric_keys() -> &'static [&'static str] {
    static KEYS: std::sync::OnceLock<Vec<&'static str>> = std::sync::OnceLock::new();
    KEYS.get_or_init(|| {
        use crate::kinematics::Joint;
        use crate::kinematics::{CHAIN_JOINTS, Rigid, SEGMENTS};
        let leak = |s: String| -> &'static str { Box::leak(s.into_boxed_str()) };
        // A segment's key: its name, but the body's strut is `hip_cg`.
        let seg_key =
            |r: Rigid, name: &str| if r == Rigid::Body { "hip_cg".to_string() } else { name.to_string() };
        let leg_segments: Vec<_> = SEGMENTS.iter().filter(|s| s.rigid != Rigid::Body).collect();
        let mut k: Vec<&'static str> = Vec::new();
        k.extend(SEGMENTS.iter().map(|s| leak(format!("segments.{}", seg_key(s.rigid, s.name)))));
        k.push("segments.heel");
        for posture in ["crouch", "stand", "extended"] {
            k.extend(CHAIN_JOINTS.iter().map(|j| leak(format!("postures.{posture}.{}", j.name()))));
        }
        k.extend(Joint::DRIVEN.iter().map(|j| leak(format!("gear.ratios.{}", j.name()))));
        k.push("gear.hip_extended");
        k.extend(["mass.body", "mass.leg", "mass.body_inertia"]);
        k.extend(leg_segments.iter().map(|s| leak(format!("mass.parts.{}", s.name))));
        k.extend([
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
        ]);
        k
    })
}

/// A key's axis name with its unit, for plots: `segments.foot` → `foot segment (mm)`,
/// `postures.crouch.knee` → `crouch knee angle (°)`, `linkage.max_link` → `max link
/// (× the ground segment)`. A dimensionless key gets `(–)`.
pub fn key_label(key: &str) -> String {
    let unit = match key {
        "jump.delay_s" => "s",
        "jump.target_angle_deg" => "°",
        "jump.friction" => "–",
        "landing.drop_height_m" => "m",
        "landing.pitch_deg" => "°",
        "landing.forward_speed_mps" => "m/s",
        _ => limits_of(key).map_or("–", |(_, _, u)| if u.is_empty() { "–" } else { u }),
    };
    let parts: Vec<&str> = key.split('.').collect();
    let words = |s: &str| s.replace('_', " ");
    let name = match parts.as_slice() {
        ["segments", "hip_cg"] => "hip–Cg strut".to_string(),
        ["segments", "heel"] => "heel length".to_string(),
        ["segments", seg] => format!("{} segment", words(seg)),
        ["postures", posture, joint] => format!("{posture} {} angle", words(joint)),
        ["gear", "ratios", joint] => format!("{} gear ratio", words(joint)),
        ["gear", "hip_extended"] => "extended hip angle".to_string(),
        ["mass", "parts", seg] => format!("{} mass", words(seg)),
        ["jump", "delay_s"] => "hold at the crouch".to_string(),
        ["jump", "target_angle_deg"] => "target take-off angle".to_string(),
        ["landing", "drop_height_m"] => "landing drop".to_string(),
        ["landing", "pitch_deg"] => "landing pitch".to_string(),
        ["landing", "forward_speed_mps"] => "landing forward speed".to_string(),
        [.., last] => words(last),
        [] => String::new(),
    };
    format!("{name} ({unit})")
}

/// Whether `key` is one of [`numeric_keys`].
pub fn is_numeric_key(key: &str) -> bool {
    numeric_keys().contains(&key)
}

/// The range each number of design.toml must lie in, in the file's units: what a
/// bird-sized leg can physically be, with a wide margin. Outside it a design is unusable
/// input (and would ask the search for unbounded work).
pub const LIMITS: &[(&str, f64, f64, &str)] = &[
    ("segments.", 0.01, 10_000.0, "mm"),
    ("segments.heel", 0.0, 10_000.0, "mm"),
    ("postures.", -360.0, 360.0, "°"),
    ("gear.hip_extended", -360.0, 360.0, "°"),
    ("gear.ratios.", -100.0, 100.0, ""),
    ("mass.body", 0.001, 1e6, "g"),
    ("mass.leg", 0.001, 1e6, "g"),
    ("mass.parts.", 0.001, 1e6, "g"),
    ("mass.body_inertia", 1e-12, 1e3, "kg·m²"),
    ("actuator.spring", 1e-9, 1e4, "N·m/rad"),
    ("actuator.target_takeoff_speed", 1e-6, 100.0, "m/s"),
    ("linkage.min_transmission", 0.0, 89.999, "°"),
    ("linkage.max_link", 0.01, 20.0, "× the ground segment"),
    ("linkage.max_error", 0.001, 90.0, "°"),
    ("fabrication.link_width", 0.1, 1000.0, "mm"),
    ("fabrication.pin_diameter", 0.05, 500.0, "mm"),
    ("fabrication.clearance", 0.0, 100.0, "mm"),
    ("fabrication.thickness", 0.01, 1000.0, "mm"),
    ("fabrication.density", 1.0, 1e5, "kg/m³"),
    ("fabrication.layer_gap", 0.0, 100.0, "mm"),
    ("fabrication.pin_fit", -1.0, 10.0, "mm"),
    ("fabrication.kerf", 0.0, 5.0, "mm"),
    ("body.", 0.1, 10_000.0, "mm"),
];

/// The range of a key, from [`LIMITS`] (the longest matching prefix).
pub fn limits_of(key: &str) -> Option<(f64, f64, &'static str)> {
    LIMITS
        .iter()
        .filter(|(k, ..)| if k.ends_with('.') { key.starts_with(k) } else { key == *k })
        .max_by_key(|(k, ..)| k.len())
        .map(|(_, lo, hi, u)| (*lo, *hi, *u))
}

/// Whether a design name can name output files and the folder `out/<name>/`: 1 to 100
/// letters, digits, `-`, `_` or `.`, not starting with `.` (so never `..`, a path or empty).
pub fn is_file_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 100
        && name.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
        && !name.starts_with('.')
}

/// Where a dotted key (`segments.thigh`) is written in a design's text: the 1-based
/// line and column of its value, when the key is written as `leaf = …` under its
/// `[table]` header (or as `table.leaf = …` at the top).
pub fn key_position(text: &str, dotted: &str) -> Option<(usize, usize)> {
    let (table, leaf) = dotted.rsplit_once('.').unwrap_or(("", dotted));
    let mut current = String::new();
    for (i, line) in text.lines().enumerate() {
        let t = line.trim_start();
        if t.starts_with('[') {
            current = t.trim_start_matches('[').split(']').next().unwrap_or("").trim().to_string();
            continue;
        }
        let Some((k, v)) = t.split_once('=') else { continue };
        let k = k.trim();
        let hit = (current == table && k == leaf) || (current.is_empty() && k == dotted);
        if hit {
            let col = line.len() - v.trim_start().len() + 1;
            return Some((i + 1, col));
        }
    }
    None
}

/// Largest design file synth reads, bytes (a design is about 2 KB).
pub const MAX_DESIGN_BYTES: u64 = 1 << 20;

/// Longest hold at the crouch `[jump] delay_s` may ask for, s.
pub const MAX_DELAY_S: f64 = 5.0;
/// Largest Coulomb coefficient `[jump] friction` may give.
pub const MAX_FRICTION: f64 = 10.0;

// ---------------------------------------------------------------------------------------
// Raw file, one to one with design.toml.
// ---------------------------------------------------------------------------------------

type Num = Spanned<f64>;

/// `design.toml` exactly as written (docs/design-toml.md). Lengths in mm, angles in degrees, masses in g.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignFile {
    /// Names the output files.
    pub name: Spanned<String>,
    /// `[segments]`, mm.
    pub segments: SegmentsFile,
    /// `[postures]`, degrees.
    pub postures: PosturesFile,
    /// `[gear]`: ratios and the extended hip angle, instead of (or beside) the extended posture.
    pub gear: Option<GearFile>,
    /// `[mass]`.
    pub mass: MassFile,
    /// `[actuator]`.
    pub actuator: Option<ActuatorFile>,
    /// `[linkage]`, synthesis settings.
    pub linkage: Option<LinkageFile>,
    /// `[fabrication]`.
    pub fabrication: Option<FabricationFile>,
    /// `[body]`: the body's outline for the interference check and drawings.
    pub body: Option<BodyFile>,
    /// `[jump]`: the take-off simulation.
    pub jump: Option<JumpFile>,
    /// `[landing]`: the landing simulation.
    pub landing: Option<LandingFile>,
    /// `[export]`: what the robot descriptions carry.
    pub export: Option<ExportFile>,
}

/// `[landing]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct LandingFile {
    /// m the lowest contact point falls before it meets the ground.
    pub drop_height_m: Option<Num>,
    /// degrees, the toe's pitch as it meets the ground (CCW +: toe tip up).
    pub pitch_deg: Option<Num>,
    /// m/s forward as it meets the ground.
    pub forward_speed_mps: Option<Num>,
}

/// `[export]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct ExportFile {
    /// `"layers"`, `"ground-only"` or `"none"`.
    pub collisions: Option<Spanned<String>>,
}

/// `[jump]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct JumpFile {
    /// s the hip is held at the crouch before release.
    pub delay_s: Option<Num>,
    /// degrees from +x: solve the delay for this take-off angle.
    pub target_angle_deg: Option<Num>,
    /// Coulomb coefficient at the heel and the toe tip.
    pub friction: Option<Num>,
}

/// `[segments]`, mm.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct SegmentsFile {
    pub toe: Num,
    pub foot: Num,
    pub shin: Num,
    pub thigh: Num,
    pub hip_cg: Num,
    pub heel: Option<Num>,
}

/// One posture's four joint angles, degrees.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct PostureFile {
    pub hip: Num,
    pub knee: Num,
    pub ankle: Num,
    pub tmt: Num,
}

/// `[postures]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct PosturesFile {
    pub crouch: Spanned<PostureFile>,
    pub stand: Option<Spanned<PostureFile>>,
    pub extended: Option<Spanned<PostureFile>>,
}

/// `[gear]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct GearFile {
    pub ratios: RatiosFile,
    pub hip_extended: Num,
}

/// `[gear] ratios`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct RatiosFile {
    pub knee: Num,
    pub ankle: Num,
    pub tmt: Num,
}

/// `[mass]`, grams (inertia kg·m²).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct MassFile {
    pub body: Num,
    pub leg: Num,
    pub body_inertia: Num,
    /// Optional per-part masses (g) of the segments; the rest of `leg` goes to the linkage.
    pub parts: Option<PartMassesFile>,
}

/// `[mass.parts]`, grams.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct PartMassesFile {
    pub toe: Option<Num>,
    pub foot: Option<Num>,
    pub shin: Option<Num>,
    pub thigh: Option<Num>,
}

/// `[actuator]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct ActuatorFile {
    /// N·m/rad at the hip.
    pub spring: Option<Num>,
    /// m/s, take-off speed V⁺ the spring is sized for.
    pub target_takeoff_speed: Option<Num>,
    /// N·m/rad, the rotational stiffness of the hip's extended stop (its bumper).
    pub stop_stiffness: Option<Num>,
}

/// `[linkage]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct LinkageFile {
    pub min_transmission: Option<Num>,
    pub max_link: Option<Num>,
    pub max_error: Option<Num>,
    pub interference: Option<bool>,
    pub in_series: Option<bool>,
    pub objective: Option<Spanned<String>>,
    pub knee: Option<FourBarFile>,
    pub ankle: Option<FourBarFile>,
    pub tmt: Option<FourBarFile>,
}

/// `[linkage.knee]` and its siblings.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct FourBarFile {
    pub layer: Option<Spanned<i64>>,
}

/// `[fabrication]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct FabricationFile {
    pub link_width: Option<Num>,
    pub pin_diameter: Option<Num>,
    pub clearance: Option<Num>,
    pub thickness: Option<Num>,
    pub density: Option<Num>,
    pub layer_gap: Option<Num>,
    pub pin_fit: Option<Num>,
    pub kerf: Option<Num>,
    pub sheet: Option<Spanned<SheetFile>>,
    /// The plate's material by name (one of [`crate::materials::PLATE_MATERIALS`], or any
    /// name with `density`).
    pub material: Option<Spanned<String>>,
    /// The pins' material (one of [`crate::materials::PIN_MATERIALS`]).
    pub pin_material: Option<Spanned<String>>,
    /// The least factor of capacity over load every part must have.
    pub safety_factor: Option<Num>,
    /// GPa, the plate's Young's modulus (beside or instead of the table's).
    pub modulus_gpa: Option<Num>,
    /// MPa, the plate's tensile strength.
    pub strength_mpa: Option<Num>,
    /// MPa, the plate's bearing strength at a pin hole.
    pub bearing_mpa: Option<Num>,
}

/// `[fabrication] sheet`: a paper size by name, or `[width, height]` in mm.
#[derive(Debug, Deserialize)]
#[serde(untagged, expecting = "give \"A4\", \"A3\" or [width, height] in mm")]
#[allow(missing_docs)]
pub enum SheetFile {
    Named(String),
    Size([f64; 2]),
}

/// `[body]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct BodyFile {
    pub shape: Option<Spanned<String>>,
    /// Layer of the outline; absent: beside the leg (meets only the ground).
    pub layer: Option<Spanned<i64>>,
    pub length: Option<Num>,
    pub height: Option<Num>,
}

// ---------------------------------------------------------------------------------------
// Errors.
// ---------------------------------------------------------------------------------------

/// A design that cannot be used, with the place in the file that makes it so.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignError {
    /// The file (or the name given for the source text).
    pub file: String,
    /// 1-based line, when the place is known.
    pub line: Option<usize>,
    /// 1-based column, when the place is known.
    pub column: Option<usize>,
    /// The dotted key, when one is to blame (`segments.toe`).
    pub key: Option<String>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for DesignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let (Some(l), Some(c)) = (self.line, self.column) {
            write!(f, ":{l}:{c}")?;
        }
        write!(f, ": ")?;
        if let Some(k) = &self.key {
            write!(f, "key `{k}`: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for DesignError {}

/// Turns byte offsets into line and column for error messages.
struct Source<'a> {
    file: &'a str,
    text: &'a str,
}

impl Source<'_> {
    fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = floor_boundary(self.text, offset);
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let col = before.rfind('\n').map_or(offset, |i| offset - i - 1) + 1;
        (line, col)
    }

    fn error_at(&self, span: std::ops::Range<usize>, key: &str, message: String) -> DesignError {
        let (l, c) = self.line_col(span.start);
        DesignError {
            file: self.file.to_string(),
            line: Some(l),
            column: Some(c),
            key: Some(key.to_string()),
            message,
        }
    }

    fn error_for<T>(&self, v: &Spanned<T>, key: &str, message: impl Into<String>) -> DesignError {
        self.error_at(v.span(), key, message.into())
    }

    /// A finite number, inside the key's range of [`LIMITS`] if it has one.
    fn finite(&self, v: &Num, key: &str) -> Result<f64, DesignError> {
        let x = *v.get_ref();
        if !x.is_finite() {
            return Err(self.error_for(v, key, format!("must be a finite number, not {}", short(x))));
        }
        if let Some((lo, hi, unit)) = limits_of(key)
            && !(x >= lo && x <= hi)
        {
            let unit = match unit {
                "" => String::new(),
                "°" => "°".to_string(),
                u => format!(" {u}"),
            };
            return Err(self.error_for(
                v,
                key,
                format!("{} is out of range: give a value from {lo} to {hi}{unit}", short(x)),
            ));
        }
        Ok(x)
    }

    /// A positive finite number.
    fn positive(&self, v: &Num, key: &str) -> Result<f64, DesignError> {
        let x = *v.get_ref();
        if x.is_finite() && x <= 0.0 {
            let range = limits_of(key).map_or(String::new(), |(lo, hi, unit)| {
                let unit =
                    if unit.is_empty() || unit == "°" { unit.to_string() } else { format!(" {unit}") };
                format!(": give a value from {lo} to {hi}{unit}")
            });
            return Err(self.error_for(v, key, format!("must be positive, not {}{range}", short(x))));
        }
        self.finite(v, key)
    }

    fn nonnegative(&self, v: &Num, key: &str) -> Result<f64, DesignError> {
        let x = *v.get_ref();
        if x.is_finite() && x < 0.0 {
            let range = limits_of(key).map_or(String::new(), |(lo, hi, unit)| {
                let unit =
                    if unit.is_empty() || unit == "°" { unit.to_string() } else { format!(" {unit}") };
                format!(": give a value from {lo} to {hi}{unit}")
            });
            return Err(self.error_for(v, key, format!("must not be negative, not {}{range}", short(x))));
        }
        self.finite(v, key)
    }
}

/// `x` rounded up to `p` decimals (what was computed as 6.000000000000001 is 6).
fn rounded_up(x: f64, p: i32) -> f64 {
    let k = 10f64.powi(p);
    (x * k - 1e-6).ceil() / k
}

/// A number for a message with at most `p` decimals, trailing zeros dropped.
pub fn decimals(x: f64, p: usize) -> String {
    if x != 0.0 && (x.abs() >= 1e6 || x.abs() < 10f64.powi(-(p as i32))) {
        return short(x);
    }
    let t = format!("{x:.p$}");
    let t = if t.contains('.') { t.trim_end_matches('0').trim_end_matches('.').to_string() } else { t };
    if t == "-0" { "0".into() } else { t }
}

/// A mass in grams for a message, with as many decimals as tell two close masses apart.
fn grams(g: f64) -> String {
    let mut p = 1;
    while p < 6 && format!("{g:.p$}").parse::<f64>().is_ok_and(|r| r != g) {
        p += 1;
    }
    format!("{g:.p$}")
}

/// A number for a message: short, whatever its size (`1.000e300`, not 301 digits).
pub fn short(x: f64) -> String {
    if x != 0.0 && (x.abs() >= 1e6 || x.abs() < 1e-3) { format!("{x:.3e}") } else { format!("{x}") }
}

/// Maps a TOML or serde error onto the file, line, column and key.
fn toml_error(src: &Source, e: &toml::de::Error) -> DesignError {
    let msg = e.message().trim().to_string();
    let (line, column) = match e.span() {
        Some(s) => {
            let (l, c) = src.line_col(s.start);
            (Some(l), Some(c))
        }
        None => (None, None),
    };
    // serde names the field in backticks: "unknown field `x`, expected …", "missing field `x`".
    let key = msg.split('`').nth(1).filter(|_| msg.contains("field")).map(str::to_string);
    let key = match (&key, e.span()) {
        (Some(k), Some(s))
            if msg.starts_with("missing field")
                && src.text[floor_boundary(src.text, s.start)..].starts_with('{') =>
        {
            // An inline table `key = { … }`: the key is the inline table's own.
            key_at(src.text, s.start).map(|t| format!("{t}.{k}"))
        }
        (Some(k), Some(s)) if msg.starts_with("missing field") => {
            // The span is the table the key is missing from, starting at its header:
            // read the table name up to the end of that line.
            let start = floor_boundary(src.text, s.start);
            let end = src.text[start..].find('\n').map_or(src.text.len(), |i| start + i);
            let table = enclosing_table(src.text, end);
            Some(if table.is_empty() { k.clone() } else { format!("{table}.{k}") })
        }
        (Some(k), Some(s)) => {
            // An unknown table `[zzz]`: its span is in the header.
            let ls = src.text[..floor_boundary(src.text, s.start)].rfind('\n').map_or(0, |i| i + 1);
            if src.text[ls..].trim_start().starts_with('[') {
                key_at(src.text, s.start)
            } else {
                let table = enclosing_table(src.text, s.start);
                Some(if table.is_empty() { k.clone() } else { format!("{table}.{k}") })
            }
        }
        // Wrong types, duplicate keys and the like: the key the span's value belongs to.
        (None, Some(s)) => key_at(src.text, s.start).or_else(|| {
            let t = enclosing_table(src.text, s.start);
            (!t.is_empty()).then_some(t)
        }),
        _ => key,
    };
    // `[[x]]` makes an array of tables, which no key of a design is.
    let at_array_header = e.span().is_some_and(|s| {
        let o = floor_boundary(src.text, s.start);
        let ls = src.text[..o].rfind('\n').map_or(0, |i| i + 1);
        src.text[ls..].trim_start().starts_with("[[")
    });
    let msg = match (&key, at_array_header) {
        (Some(k), true) => format!("`[[{k}]]` makes an array of tables: write the table as `[{k}]`"),
        _ => in_designer_words(
            &msg,
            key.as_deref(),
            e.span().map(|s| &src.text[floor_boundary(src.text, s.start)..]),
        ),
    };
    DesignError { file: src.file.to_string(), line, column, key, message: msg }
}

/// The unit a key's number is read in, for messages (`mm`, `°`, `g`, …).
fn unit_of(key: &str) -> Option<&'static str> {
    limits_of(key).map(|(_, _, u)| u).filter(|u| !u.is_empty() && !u.starts_with('×'))
}

/// A parser's message in a designer's words: what the file should say, in its units.
/// `rest`: the text from where the error is.
fn in_designer_words(msg: &str, key: Option<&str>, rest: Option<&str>) -> String {
    let number = match key.and_then(unit_of) {
        Some(u) => format!("a number ({u})"),
        None => "a number".to_string(),
    };
    if msg.starts_with("string values must be quoted") {
        // `shin = 102mm`: a number with its unit written after it.
        let word: String =
            rest.unwrap_or("").chars().take_while(|c| !c.is_whitespace() && *c != '#').collect();
        let digits = word
            .trim_start_matches(['-', '+'])
            .chars()
            .take_while(|c| c.is_ascii_digit() || *c == '.')
            .count();
        if digits > 0 && digits < word.trim_start_matches(['-', '+']).len() {
            let unit = key.and_then(unit_of).unwrap_or("the file's units");
            return format!("`{word}`: give a bare number in {unit}, without its unit");
        }
        return format!("`{word}` is not a value: give {number}, or text in quotes");
    }
    if let Some(got) = msg.strip_prefix("invalid type: ") {
        let got = got.split(", expected").next().unwrap_or(got);
        let want = msg.split(", expected ").nth(1).unwrap_or("");
        let want = match want {
            "f64" | "i64" | "a number" => number,
            "struct PostureFile" => {
                "a table like { hip = …, knee = …, ankle = …, tmt = … } (degrees)".to_string()
            }
            "struct RatiosFile" => "a table like { knee = …, ankle = …, tmt = … }".to_string(),
            "a boolean" | "bool" => "true or false".to_string(),
            w if w.starts_with("struct ") => "a table".to_string(),
            w => w.to_string(),
        };
        return format!("{got} is not what this key takes: give {want}");
    }
    if let Some(rest) = msg.strip_prefix("missing field `") {
        let field = rest.split('`').next().unwrap_or(rest);
        return format!("missing: give `{field}`");
    }
    msg.to_string()
}

/// The `[table]` header in force at a byte offset, plus the keys of the inline tables
/// (`key = { … }`, on this line or opened on an earlier one) the offset sits inside.
fn enclosing_table(text: &str, offset: usize) -> String {
    let offset = floor_boundary(text, offset);
    let before = &text[..offset];
    let mut table = String::new();
    let mut header_end = 0;
    let mut pos = 0;
    for line in before.split_inclusive('\n') {
        let t = line.trim();
        if t.starts_with('[')
            && !t.starts_with("[[")
            && let Some(end) = t.find(']')
        {
            table = t[1..end].trim().to_string();
            header_end = pos + line.len();
        }
        pos += line.len();
    }
    // Unclosed `{` between the header and the offset, each after its `key =`.
    let body = &before[header_end.min(before.len())..];
    let mut stack: Vec<String> = Vec::new();
    let mut in_str = false;
    for (i, ch) in body.char_indices() {
        match ch {
            '"' => in_str = !in_str,
            '{' if !in_str => {
                let head = &body[..i];
                let k = head.rfind('=').map(|e| {
                    let k = head[..e].trim_end();
                    let from = key_start(k);
                    k[from..].to_string()
                });
                stack.push(k.unwrap_or_default());
            }
            '}' if !in_str => {
                stack.pop();
            }
            _ => {}
        }
    }
    let mut path: Vec<String> = Vec::new();
    if !table.is_empty() {
        path.push(table);
    }
    path.extend(stack.into_iter().filter(|k| !k.is_empty()));
    path.join(".")
}

/// Where the bare key that ends a text starts (the text may hold any characters).
fn key_start(k: &str) -> usize {
    k.char_indices()
        .rev()
        .find(|(_, c)| !(c.is_ascii_alphanumeric() || *c == '_' || *c == '-' || *c == '.'))
        .map_or(0, |(j, c)| j + c.len_utf8())
}

/// The largest char boundary of a text at or below an offset.
fn floor_boundary(text: &str, offset: usize) -> usize {
    let mut o = offset.min(text.len());
    while !text.is_char_boundary(o) {
        o -= 1;
    }
    o
}

/// The dotted key of the value at a byte offset: the key before `=` that the offset
/// follows (on its line, or inside an inline table), in its table.
fn key_at(text: &str, offset: usize) -> Option<String> {
    let offset = floor_boundary(text, offset);
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line = &text[line_start..];
    // An unknown table: its header is the key.
    let t = line.trim_start();
    if let Some(rest) = t.strip_prefix("[[") {
        return rest.find("]]").map(|e| rest[..e].trim().to_string());
    }
    if t.starts_with('[') && !t.starts_with("[[") {
        return t.find(']').map(|e| t[1..e].trim().to_string());
    }
    let head = &text[line_start..offset];
    let Some(eq) = head.rfind('=') else {
        // At the key itself (a duplicate): the key is what follows, up to its `=`.
        let rest = &text[offset..];
        let e = rest.find('=')?;
        let k = rest[..e].trim();
        let table = enclosing_table(text, offset);
        return (!k.is_empty())
            .then(|| if table.is_empty() { k.to_string() } else { format!("{table}.{k}") });
    };
    let k = head[..eq].trim_end();
    let from = key_start(k);
    let k = &k[from..];
    if k.is_empty() {
        return None;
    }
    let table = enclosing_table(text, offset);
    Some(if table.is_empty() { k.to_string() } else { format!("{table}.{k}") })
}

// ---------------------------------------------------------------------------------------
// The validated design, SI units.
// ---------------------------------------------------------------------------------------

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
    /// What the search minimises (`[linkage] objective`).
    pub objective: Objective,
}

/// What the synthesis minimises (`[linkage] objective`). Every objective but `Joints`
/// starts from the `Joints` leg and searches the three four-bars together; the joint
/// bound `max_error`, the limits and the interference rules stay constraints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Objective {
    /// Each four-bar's own worst structural error (the default).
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

const MM: f64 = 1e-3;
const G: f64 = 1e-3;

/// Most layers a leg may stack on either side of the segments' layer 0.
pub const MAX_LAYER: i64 = 16;

/// A layer number within ±[`MAX_LAYER`].
fn check_layer(src: &Source, layer: &Spanned<i64>, key: &str) -> Result<i64, DesignError> {
    let l = *layer.get_ref();
    if l.abs() > MAX_LAYER {
        return Err(src.error_for(
            layer,
            key,
            format!("{} is out of range: give a layer from -{MAX_LAYER} to {MAX_LAYER}", short(l as f64)),
        ));
    }
    Ok(l)
}

/// The plate's material (`[fabrication] material`): one of
/// [`crate::materials::PLATE_MATERIALS`], or any short name beside an explicit `density`;
/// its strength values from the table, each overridden by `modulus_gpa`, `strength_mpa`
/// or `bearing_mpa` where the design gives it.
fn material_of(src: &Source, f: Option<&FabricationFile>) -> Result<Material, DesignError> {
    use crate::materials::{PLATE_MATERIALS, Props};
    let (name, table) = match f.and_then(|f| f.material.as_ref()) {
        None => ("plate".to_string(), None),
        Some(m) => {
            let given = m.get_ref().trim();
            match PLATE_MATERIALS.iter().find(|p| p.name.eq_ignore_ascii_case(given)) {
                Some(p) => (p.name.to_string(), Some(p)),
                None if f.and_then(|f| f.density.as_ref()).is_some()
                    && !given.is_empty()
                    && given.len() <= 60
                    && !given.contains(|c: char| c.is_control()) =>
                {
                    (given.to_string(), None)
                }
                None => {
                    let names: Vec<String> =
                        PLATE_MATERIALS.iter().map(|p| format!("\"{}\"", p.name)).collect();
                    return Err(src.error_for(
                        m,
                        "fabrication.material",
                        format!(
                            "`{given}` is not a material synth knows: use one of {}, or give its `density` beside it (at most 60 characters)",
                            names.join(", ")
                        ),
                    ));
                }
            }
        }
    };
    let value = |v: Option<&Num>, key: &str, unit: f64| -> Result<Option<f64>, DesignError> {
        v.map(|v| src.positive(v, key).map(|x| x * unit)).transpose()
    };
    let modulus = value(f.and_then(|f| f.modulus_gpa.as_ref()), "fabrication.modulus_gpa", 1e9)?;
    let strength = value(f.and_then(|f| f.strength_mpa.as_ref()), "fabrication.strength_mpa", 1e6)?;
    let bearing = value(f.and_then(|f| f.bearing_mpa.as_ref()), "fabrication.bearing_mpa", 1e6)?;
    let props = match (
        modulus.or(table.map(|t| t.modulus_pa)),
        strength.or(table.map(|t| t.strength_pa)),
        bearing.or(table.map(|t| t.bearing_pa)),
    ) {
        (Some(modulus_pa), Some(strength_pa), Some(bearing_pa)) => {
            Some(Props { modulus_pa, strength_pa, bearing_pa })
        }
        _ => None,
    };
    Ok(Material { name, table_density_kg_m3: table.map(|t| t.density_kg_m3), props })
}

/// The pins' material (`[fabrication] pin_material`), default `steel`.
fn pin_material_of(
    src: &Source,
    f: Option<&FabricationFile>,
) -> Result<crate::materials::PinMaterial, DesignError> {
    use crate::materials::PIN_MATERIALS;
    let Some(m) = f.and_then(|f| f.pin_material.as_ref()) else { return Ok(PIN_MATERIALS[0]) };
    let given = m.get_ref().trim();
    PIN_MATERIALS.iter().find(|p| p.name.eq_ignore_ascii_case(given)).copied().ok_or_else(|| {
        let names: Vec<String> = PIN_MATERIALS.iter().map(|p| format!("\"{}\"", p.name)).collect();
        src.error_for(
            m,
            "fabrication.pin_material",
            format!("`{given}` is not a pin material synth knows: use one of {}", names.join(", ")),
        )
    })
}

/// Each four-bar's links must be at least 3 pin diameters (a hole with a wall) and at most
/// max_link times its ground segment: where the two contradict, no four-bar can be made at
/// all, whatever the search does. The error names the segment, with `metres_hint` first
/// when the segments look like metres.
fn check_link_limits(
    src: &Source,
    s: &SegmentsFile,
    segments: &Segments,
    linkage: &LinkageSettings,
    fabrication: &Fabrication,
    metres_hint: Option<&str>,
) -> Result<(), DesignError> {
    let min_link_m = 3.0 * fabrication.pin_diameter_m;
    for spec in &crate::kinematics::FOURBARS {
        let d_m = spec.ground_length_m(segments);
        let max_link_m = linkage.max_link_ratio * d_m;
        if min_link_m > max_link_m {
            let seg = spec.ground.segment_name();
            let key = format!("segments.{seg}");
            let span = match seg {
                "thigh" => &s.thigh,
                "shin" => &s.shin,
                "foot" => &s.foot,
                "toe" => &s.toe,
                _ => &s.hip_cg,
            };
            let hint = metres_hint.map_or(String::new(), |h| format!("{h}. "));
            return Err(src.error_for(
                span,
                &key,
                format!(
                    "{hint}the {seg} ({} mm) is too short for the {} four-bar: its links must be at least 3 × pin_diameter = {} mm and at most max_link × {seg} = {} mm, which contradict; make the {seg} at least {} mm, linkage.max_link at least {}, or fabrication.pin_diameter at most {} mm",
                    decimals(d_m / MM, 3),
                    spec.label,
                    decimals(min_link_m / MM, 3),
                    decimals(max_link_m / MM, 3),
                    decimals(rounded_up(min_link_m / linkage.max_link_ratio / MM, 2), 2),
                    decimals(rounded_up(min_link_m / d_m, 2), 2),
                    decimals(-rounded_up(-max_link_m / 3.0 / MM, 3), 3),
                ),
            ));
        }
    }
    Ok(())
}

/// Each four-bar's problem, resolved once from the validated design's parts.
fn fourbar_problems(
    segments: &Segments,
    gear: &GearModel,
    linkage: &LinkageSettings,
    fabrication: &Fabrication,
) -> [FourBarProblem; 3] {
    crate::kinematics::FOURBARS.map(|spec| FourBarProblem {
        task: spec.task(segments, gear),
        limits: crate::synthesis::Limits {
            min_link_m: 3.0 * fabrication.pin_diameter_m,
            max_link_m: linkage.max_link_ratio * spec.ground_length_m(segments),
            min_transmission_rad: linkage.min_transmission_rad,
        },
    })
}

fn posture_deg(src: &Source, p: &PostureFile, key: &str) -> Result<[f64; 4], DesignError> {
    Ok([
        src.finite(&p.hip, &format!("{key}.hip"))?,
        src.finite(&p.knee, &format!("{key}.knee"))?,
        src.finite(&p.ankle, &format!("{key}.ankle"))?,
        src.finite(&p.tmt, &format!("{key}.tmt"))?,
    ])
}

fn posture_from_deg(p: [f64; 4]) -> Posture {
    Posture {
        hip_rad: p[0].to_radians(),
        knee_rad: p[1].to_radians(),
        ankle_rad: p[2].to_radians(),
        tmt_rad: p[3].to_radians(),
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
        let raw: DesignFile = toml::from_str(text).map_err(|e| toml_error(&src, &e))?;
        Design::validate(&src, &raw)
    }

    fn validate(src: &Source, raw: &DesignFile) -> Result<Design, DesignError> {
        let mut warnings = Vec::new();
        let name = raw.name.get_ref().trim().to_string();
        if !is_file_name(&name) {
            return Err(src.error_for(
                &raw.name,
                "name",
                format!(
                    "`{}` cannot name output files: use at most 100 letters, digits, `-`, `_` or `.`",
                    raw.name.get_ref()
                ),
            ));
        }

        let s = &raw.segments;
        let segments = Segments {
            toe_m: src.positive(&s.toe, "segments.toe")? * MM,
            foot_m: src.positive(&s.foot, "segments.foot")? * MM,
            shin_m: src.positive(&s.shin, "segments.shin")? * MM,
            thigh_m: src.positive(&s.thigh, "segments.thigh")? * MM,
            hip_cg_m: src.positive(&s.hip_cg, "segments.hip_cg")? * MM,
            heel_m: match &s.heel {
                Some(h) => src.nonnegative(h, "segments.heel")? * MM,
                None => 0.0,
            },
        };

        // Units a designer may have mixed up: metres for millimetres, radians for degrees.
        let all_mm = [segments.toe_m, segments.foot_m, segments.shin_m, segments.thigh_m, segments.hip_cg_m];
        let metres_hint = all_mm.iter().all(|l| *l < 2.0 * MM).then(|| {
            format!(
                "every segment is under 2 mm: they look like metres, but synth reads millimetres (toe = {} is {} mm; for {} m write {})",
                short(segments.toe_m / MM),
                short(segments.toe_m / MM),
                short(segments.toe_m / MM),
                short(segments.toe_m / MM * 1e3)
            )
        });
        if let Some(h) = &metres_hint {
            warnings.push(h.clone());
        }

        let crouch = posture_deg(src, raw.postures.crouch.get_ref(), "postures.crouch")?;
        let names = ["hip", "knee", "ankle", "tmt"];

        // Extended posture from either form.
        let from_gear = match &raw.gear {
            Some(g) => {
                let hip_ext = src.finite(&g.hip_extended, "gear.hip_extended")?;
                let dh = hip_ext - crouch[0];
                if dh == 0.0 {
                    return Err(src.error_for(
                        &g.hip_extended,
                        "gear.hip_extended",
                        "the hip does not move: it equals the crouch hip angle",
                    ));
                }
                let r = [
                    src.finite(&g.ratios.knee, "gear.ratios.knee")?,
                    src.finite(&g.ratios.ankle, "gear.ratios.ankle")?,
                    src.finite(&g.ratios.tmt, "gear.ratios.tmt")?,
                ];
                let spans = [&g.ratios.knee, &g.ratios.ankle, &g.ratios.tmt];
                for (i, ri) in r.iter().enumerate() {
                    if *ri == 0.0 {
                        return Err(src.error_for(
                            spans[i],
                            &format!("gear.ratios.{}", names[i + 1]),
                            "a ratio of 0 leaves the joint still: every joint must move",
                        ));
                    }
                }
                Some([hip_ext, crouch[1] + r[0] * dh, crouch[2] + r[1] * dh, crouch[3] + r[2] * dh])
            }
            None => None,
        };
        let extended = match (&raw.postures.extended, from_gear) {
            (Some(e), g) => {
                let ext = posture_deg(src, e.get_ref(), "postures.extended")?;
                if let Some(g) = g {
                    for i in 0..4 {
                        if (g[i] - ext[i]).abs() > FORMS_AGREE_TOLERANCE_DEG {
                            let key = format!("postures.extended.{}", names[i]);
                            let span =
                                [&e.get_ref().hip, &e.get_ref().knee, &e.get_ref().ankle, &e.get_ref().tmt]
                                    [i];
                            return Err(src.error_for(
                                span,
                                &key,
                                format!(
                                    "disagrees with [gear]: the extended posture says {:.4}°, the ratios and hip_extended give {:.4}°",
                                    ext[i], g[i]
                                ),
                            ));
                        }
                    }
                }
                ext
            }
            (None, Some(g)) => g,
            (None, None) => {
                return Err(src.error_at(
                    raw.postures.crouch.span(),
                    "postures.extended",
                    "missing: give the extended posture, or [gear] ratios with hip_extended".into(),
                ));
            }
        };
        if extended[0] == crouch[0] {
            let span =
                raw.postures.extended.as_ref().map_or(raw.postures.crouch.span(), |e| e.get_ref().hip.span());
            return Err(src.error_at(
                span,
                "postures.extended.hip",
                "the hip does not move: crouch and extended hip angles are equal".into(),
            ));
        }
        for i in 1..4 {
            if extended[i] == crouch[i] {
                let span = raw.postures.extended.as_ref().map_or(raw.postures.crouch.span(), |e| {
                    [&e.get_ref().hip, &e.get_ref().knee, &e.get_ref().ankle, &e.get_ref().tmt][i].span()
                });
                return Err(src.error_at(
                    span,
                    &format!("postures.extended.{}", names[i]),
                    format!(
                        "the {} does not move: crouch and extended angles are equal; every joint must be driven",
                        names[i]
                    ),
                ));
            }
        }
        // A joint may turn at most a full turn over the stroke.
        for i in 0..4 {
            if (extended[i] - crouch[i]).abs() > 360.0 {
                let span = raw.postures.extended.as_ref().map_or(raw.postures.crouch.span(), |e| {
                    [&e.get_ref().hip, &e.get_ref().knee, &e.get_ref().ankle, &e.get_ref().tmt][i].span()
                });
                return Err(src.error_at(
                    span,
                    &format!("postures.extended.{}", names[i]),
                    format!(
                        "the {} turns {:.1}° from the crouch: a joint's stroke may be at most 360°",
                        names[i],
                        (extended[i] - crouch[i]).abs()
                    ),
                ));
            }
        }
        for (label, p) in [("crouch", &crouch), ("extended", &extended)] {
            for (i, a) in p.iter().enumerate() {
                if !(0.0..=360.0).contains(a) {
                    warnings.push(format!(
                        "{label} posture: the {} angle {a}° is outside 0–360° (the thesis's tables use 0–360°)",
                        names[i]
                    ));
                }
            }
        }
        let stand_deg = match &raw.postures.stand {
            Some(st) => Some(posture_deg(src, st.get_ref(), "postures.stand")?),
            None => None,
        };
        let every_angle = crouch.iter().chain(&extended).chain(stand_deg.iter().flatten());
        if every_angle.clone().all(|a| a.abs() <= std::f64::consts::TAU) {
            warnings.push(format!(
                "every posture angle is within ±2π: they look like radians, but synth reads degrees (the hip's stroke is {}°)",
                decimals((extended[0] - crouch[0]).abs(), 2)
            ));
        }
        let gear = GearModel::new(posture_from_deg(crouch), posture_from_deg(extended));

        // The stand's angles were parsed above, with the other postures'.
        let stand = match stand_deg {
            Some(pd) => {
                let (lo, hi) = (crouch[0].min(extended[0]), crouch[0].max(extended[0]));
                if pd[0] == crouch[0] {
                    warnings.push("stand posture: its hip angle equals the crouch's".to_string());
                } else if !(lo..=hi).contains(&pd[0]) {
                    warnings.push(format!(
                        "stand posture: its hip angle {}° is outside the stroke ({lo}° to {hi}°); it is not checked against the linkage",
                        pd[0]
                    ));
                }
                let p = posture_from_deg(pd);
                let on_line = gear.posture_at(p.hip_rad);
                let off = [
                    p.knee_rad - on_line.knee_rad,
                    p.ankle_rad - on_line.ankle_rad,
                    p.tmt_rad - on_line.tmt_rad,
                ];
                for (i, o) in off.iter().enumerate() {
                    if o.to_degrees().abs() > STAND_OFF_GEAR_TOLERANCE_DEG {
                        warnings.push(format!(
                            "stand posture: the {} is {:+.2}° off the gear line (tolerance {STAND_OFF_GEAR_TOLERANCE_DEG}°)",
                            names[i + 1],
                            o.to_degrees()
                        ));
                    }
                }
                Some(p)
            }
            None => None,
        };

        let m = &raw.mass;
        let mut parts_kg = [None; 4];
        if let Some(p) = &m.parts {
            for (i, (v, k)) in [(&p.toe, "toe"), (&p.foot, "foot"), (&p.shin, "shin"), (&p.thigh, "thigh")]
                .into_iter()
                .enumerate()
            {
                if let Some(v) = v {
                    parts_kg[i] = Some(src.positive(v, &format!("mass.parts.{k}"))? * G);
                }
            }
        }
        let masses = Masses {
            body_kg: src.positive(&m.body, "mass.body")? * G,
            leg_kg: src.positive(&m.leg, "mass.leg")? * G,
            body_inertia_kgm2: src.positive(&m.body_inertia, "mass.body_inertia")?,
            parts_kg,
        };
        let given: f64 = parts_kg.iter().flatten().sum();
        if given > masses.leg_kg {
            let p = m.parts.as_ref().expect("parts given");
            let first = [&p.toe, &p.foot, &p.shin, &p.thigh].into_iter().flatten().next().expect("one given");
            return Err(src.error_for(
                first,
                "mass.parts",
                format!(
                    "the parts weigh {} g, more than mass.leg = {} g: give mass.leg at least their sum, or lighter parts",
                    grams(given / G),
                    grams(masses.leg_kg / G)
                ),
            ));
        }

        let actuator = match &raw.actuator {
            Some(a) => Actuator {
                spring_nm_per_rad: a
                    .spring
                    .as_ref()
                    .map(|v| src.positive(v, "actuator.spring"))
                    .transpose()?,
                target_takeoff_speed_mps: a
                    .target_takeoff_speed
                    .as_ref()
                    .map(|v| src.positive(v, "actuator.target_takeoff_speed"))
                    .transpose()?,
                stop_stiffness_nm_per_rad: a
                    .stop_stiffness
                    .as_ref()
                    .map(|v| src.positive(v, "actuator.stop_stiffness"))
                    .transpose()?
                    .unwrap_or(DEFAULT_STOP_STIFFNESS_NM_PER_RAD),
            },
            None => Actuator {
                spring_nm_per_rad: None,
                target_takeoff_speed_mps: None,
                stop_stiffness_nm_per_rad: DEFAULT_STOP_STIFFNESS_NM_PER_RAD,
            },
        };

        let l = raw.linkage.as_ref();
        let min_transmission_deg = match l.and_then(|l| l.min_transmission.as_ref()) {
            Some(v) => {
                let x = src.nonnegative(v, "linkage.min_transmission")?;
                if x >= 90.0 {
                    return Err(src.error_for(v, "linkage.min_transmission", "must be below 90°"));
                }
                x
            }
            None => 40.0,
        };
        let max_link_ratio = match l.and_then(|l| l.max_link.as_ref()) {
            Some(v) => src.positive(v, "linkage.max_link")?,
            None => 1.5,
        };
        let max_error_deg = match l.and_then(|l| l.max_error.as_ref()) {
            Some(v) => src.positive(v, "linkage.max_error")?,
            None => 4.0,
        };
        let mut layers = crate::kinematics::FOURBARS.map(|f| f.default_layer);
        let mut layers_given = [None; 3];
        if let Some(l) = l {
            for (i, (f, k)) in
                [(&l.knee, "knee"), (&l.ankle, "ankle"), (&l.tmt, "tmt")].into_iter().enumerate()
            {
                if let Some(layer) = f.as_ref().and_then(|f| f.layer.as_ref()) {
                    check_layer(src, layer, &format!("linkage.{k}.layer"))?;
                    if *layer.get_ref() == 0 {
                        return Err(src.error_for(
                            layer,
                            &format!("linkage.{k}.layer"),
                            "layer 0 belongs to the segments: give the four-bar a layer of its own",
                        ));
                    }
                    layers[i] = *layer.get_ref();
                    layers_given[i] = Some(layers[i]);
                }
            }
        }
        let linkage = LinkageSettings {
            min_transmission_rad: min_transmission_deg.to_radians(),
            max_link_ratio,
            max_error_rad: max_error_deg.to_radians(),
            interference_in_search: l.and_then(|l| l.interference).unwrap_or(true),
            layers,
            layers_given,
            in_series: l.and_then(|l| l.in_series).unwrap_or(false),
            objective: match l.and_then(|l| l.objective.as_ref()) {
                None => Objective::Joints,
                Some(o) => match Objective::ALL.into_iter().find(|x| x.name() == o.get_ref().as_str()) {
                    Some(x) => x,
                    None => {
                        return Err(src.error_for(
                            o,
                            "linkage.objective",
                            format!(
                                "`{}` is not an objective: use \"joints\", \"body\", \"takeoff\" or \"jump\"",
                                o.get_ref()
                            ),
                        ));
                    }
                },
            },
        };

        let f = raw.fabrication.as_ref();
        let get = |v: Option<&Num>, key: &str, default: f64, positive: bool| -> Result<f64, DesignError> {
            match v {
                Some(v) if positive => src.positive(v, key),
                Some(v) => src.nonnegative(v, key),
                None => Ok(default),
            }
        };
        let material = material_of(src, f)?;
        let fabrication = Fabrication {
            link_width_m: get(f.and_then(|f| f.link_width.as_ref()), "fabrication.link_width", 6.0, true)?
                * MM,
            pin_diameter_m: get(
                f.and_then(|f| f.pin_diameter.as_ref()),
                "fabrication.pin_diameter",
                3.0,
                true,
            )? * MM,
            clearance_m: get(f.and_then(|f| f.clearance.as_ref()), "fabrication.clearance", 1.0, false)? * MM,
            thickness_m: get(f.and_then(|f| f.thickness.as_ref()), "fabrication.thickness", 3.0, true)? * MM,
            density_kg_m3: match (f.and_then(|f| f.density.as_ref()), &material.table_density_kg_m3) {
                (Some(v), _) => src.positive(v, "fabrication.density")?,
                (None, Some(rho)) => *rho,
                (None, None) => 1600.0,
            },
            material: material.clone(),
            pin_material: pin_material_of(src, f)?,
            safety_factor: get(
                f.and_then(|f| f.safety_factor.as_ref()),
                "fabrication.safety_factor",
                DEFAULT_SAFETY_FACTOR,
                true,
            )?,
            layer_gap_m: get(f.and_then(|f| f.layer_gap.as_ref()), "fabrication.layer_gap", 0.5, false)? * MM,
            pin_fit_m: match f.and_then(|f| f.pin_fit.as_ref()) {
                Some(v) => src.finite(v, "fabrication.pin_fit")?,
                None => DEFAULT_PIN_FIT_MM,
            } * MM,
            kerf_m: get(f.and_then(|f| f.kerf.as_ref()), "fabrication.kerf", 0.0, false)? * MM,
            sheet: match f.and_then(|f| f.sheet.as_ref()) {
                None => Sheet { name: "A4".into(), width_m: 0.297, height_m: 0.210 },
                Some(s) => match s.get_ref() {
                    SheetFile::Named(n) if n.eq_ignore_ascii_case("a4") => {
                        Sheet { name: "A4".into(), width_m: 0.297, height_m: 0.210 }
                    }
                    SheetFile::Named(n) if n.eq_ignore_ascii_case("a3") => {
                        Sheet { name: "A3".into(), width_m: 0.420, height_m: 0.297 }
                    }
                    SheetFile::Size([w, h])
                        if w.is_finite() && h.is_finite() && w.min(*h) >= 20.0 && w.max(*h) <= 5000.0 =>
                    {
                        Sheet {
                            name: format!("{}x{}", w.max(*h), w.min(*h)),
                            width_m: w.max(*h) * MM,
                            height_m: w.min(*h) * MM,
                        }
                    }
                    SheetFile::Size(_) => {
                        return Err(src.error_for(
                            s,
                            "fabrication.sheet",
                            "a sheet's sides must be from 20 to 5000 mm",
                        ));
                    }
                    SheetFile::Named(other) => {
                        return Err(src.error_for(
                            s,
                            "fabrication.sheet",
                            format!("`{other}` is not a sheet: use \"A4\", \"A3\" or [width, height] in mm"),
                        ));
                    }
                },
            },
        };
        let hole_m = fabrication.pin_diameter_m + fabrication.pin_fit_m - fabrication.kerf_m;
        if !(hole_m > 0.0 && hole_m < fabrication.link_width_m) {
            let message = format!(
                "the cut hole (pin_diameter + pin_fit − kerf = {:.2} mm) must be wider than nothing and narrower than link_width = {:.2} mm",
                hole_m / MM,
                fabrication.link_width_m / MM
            );
            // The key of a value the file gives (a default is never to blame alone).
            let given = if hole_m > 0.0 {
                [
                    ("fabrication.link_width", f.and_then(|f| f.link_width.as_ref())),
                    ("fabrication.pin_diameter", f.and_then(|f| f.pin_diameter.as_ref())),
                    ("fabrication.pin_fit", f.and_then(|f| f.pin_fit.as_ref())),
                    ("fabrication.kerf", f.and_then(|f| f.kerf.as_ref())),
                ]
            } else {
                [
                    ("fabrication.kerf", f.and_then(|f| f.kerf.as_ref())),
                    ("fabrication.pin_fit", f.and_then(|f| f.pin_fit.as_ref())),
                    ("fabrication.pin_diameter", f.and_then(|f| f.pin_diameter.as_ref())),
                    ("fabrication.link_width", f.and_then(|f| f.link_width.as_ref())),
                ]
            };
            return Err(match given.iter().find_map(|(k, v)| v.map(|v| (*k, v))) {
                Some((key, v)) => src.error_for(v, key, message),
                None => DesignError {
                    file: src.file.to_string(),
                    line: None,
                    column: None,
                    key: Some("fabrication.link_width".into()),
                    message,
                },
            });
        }
        if fabrication.pin_diameter_m >= fabrication.link_width_m {
            let v = f.and_then(|f| f.pin_diameter.as_ref()).or(f.and_then(|f| f.link_width.as_ref()));
            let e = DesignError {
                file: src.file.to_string(),
                line: None,
                column: None,
                key: Some("fabrication.pin_diameter".into()),
                message: "the pin hole must be narrower than the link".into(),
            };
            return Err(match v {
                Some(v) => src.error_for(v, "fabrication.pin_diameter", e.message),
                None => e,
            });
        }

        check_link_limits(src, s, &segments, &linkage, &fabrication, metres_hint.as_deref())?;

        // Thesis §5.4.2: the rook's body is about 10 × 5 cm.
        let b = raw.body.as_ref();
        let shape = match b.and_then(|b| b.shape.as_ref()) {
            None => BodyShape::Ellipse,
            Some(s) => match s.get_ref().as_str() {
                "ellipse" => BodyShape::Ellipse,
                "box" => BodyShape::Box,
                other => {
                    return Err(src.error_for(
                        s,
                        "body.shape",
                        format!("`{other}` is not a body shape: use \"ellipse\" or \"box\""),
                    ));
                }
            },
        };
        let body = Body {
            shape,
            length_m: get(b.and_then(|b| b.length.as_ref()), "body.length", 100.0, true)? * MM,
            height_m: get(b.and_then(|b| b.height.as_ref()), "body.height", 50.0, true)? * MM,
            layer: match b.and_then(|b| b.layer.as_ref()) {
                Some(l) => Some(check_layer(src, l, "body.layer")?),
                None => None,
            },
        };

        let jf = raw.jump.as_ref();
        let in_range = |v: &Num, key: &str, lo: f64, hi: f64, open_lo: bool| -> Result<f64, DesignError> {
            let x = src.finite(v, key)?;
            let ok = if open_lo { x > lo } else { x >= lo } && x <= hi;
            if ok {
                Ok(x)
            } else {
                Err(src.error_for(
                    v,
                    key,
                    format!(
                        "{x} is out of range: give a value from {lo}{} to {hi}",
                        if open_lo { " (not)" } else { "" }
                    ),
                ))
            }
        };
        let jump = JumpSettings {
            delay_s: match jf.and_then(|j| j.delay_s.as_ref()) {
                Some(v) => in_range(v, "jump.delay_s", 0.0, MAX_DELAY_S, false)?,
                None => 0.0,
            },
            target_angle_rad: match jf.and_then(|j| j.target_angle_deg.as_ref()) {
                Some(v) => Some(in_range(v, "jump.target_angle_deg", 0.0, 180.0, true)?.to_radians()),
                None => None,
            },
            friction: match jf.and_then(|j| j.friction.as_ref()) {
                Some(v) => in_range(v, "jump.friction", 0.0, MAX_FRICTION, false)?,
                None => 1.0,
            },
        };

        let lf = raw.landing.as_ref();
        let landing = LandingSettings {
            drop_height_m: match lf.and_then(|l| l.drop_height_m.as_ref()) {
                Some(v) => in_range(v, "landing.drop_height_m", 0.0, MAX_DROP_HEIGHT_M, false)?,
                None => DEFAULT_DROP_HEIGHT_M,
            },
            pitch_rad: match lf.and_then(|l| l.pitch_deg.as_ref()) {
                Some(v) => in_range(v, "landing.pitch_deg", -45.0, 45.0, false)?.to_radians(),
                None => 0.0,
            },
            forward_speed_mps: match lf.and_then(|l| l.forward_speed_mps.as_ref()) {
                Some(v) => in_range(v, "landing.forward_speed_mps", -10.0, 10.0, false)?,
                None => 0.0,
            },
        };

        let collisions = match raw.export.as_ref().and_then(|e| e.collisions.as_ref()) {
            None => Collisions::Layers,
            Some(c) => {
                match c.get_ref().as_str() {
                    "layers" => Collisions::Layers,
                    "ground-only" => Collisions::GroundOnly,
                    "none" => Collisions::None,
                    other => {
                        return Err(src.error_for(
                        c,
                        "export.collisions",
                        format!("`{other}` is not a collision mode: use \"layers\", \"ground-only\" or \"none\""),
                    ));
                    }
                }
            }
        };
        let export = ExportSettings { collisions };

        let fourbars = fourbar_problems(&segments, &gear, &linkage, &fabrication);
        Ok(Design {
            fourbars,
            name,
            segments,
            gear,
            stand,
            masses,
            actuator,
            linkage,
            fabrication,
            body,
            jump,
            landing,
            export,
            warnings,
        })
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

    const ROOK: &str = include_str!("../templates/rook.toml");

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
