//! The designs shipped with synth, for `synth init --template NAME`.
//!
//! Entry points: [`TEMPLATES`], [`template`].

/// (name, text) of every shipped template.
pub const TEMPLATES: &[(&str, &str)] = &[
    ("rook", include_str!("../templates/rook.toml")),
    ("rook-initial", include_str!("../templates/rook-initial.toml")),
];

/// The text of a template by name.
pub fn template(name: &str) -> Option<&'static str> {
    TEMPLATES.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}
