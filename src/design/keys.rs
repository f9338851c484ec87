//! The numeric keys of design.toml (the keys a sweep may vary), their labels and ranges,
//! and where a key is written in a design's text.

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
