//! `design.toml` as written, one to one (docs/design-toml.md): millimetres, degrees and
//! grams, every value with its place in the file.

use serde::Deserialize;
use toml::Spanned;

// ---------------------------------------------------------------------------------------
// Raw file, one to one with design.toml.
// ---------------------------------------------------------------------------------------

/// A number with its place in the file.
pub type Num = Spanned<f64>;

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
    pub paired: Option<bool>,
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
