//! Helpers shared by the integration tests: a design loader whose edits must apply, the
//! binary run in a folder, and one seeded random-number generator.
#![allow(dead_code)]

use synth::design::Design;

/// The synth binary, ready to run.
pub fn synth() -> assert_cmd::Command {
    assert_cmd::Command::cargo_bin("synth").unwrap()
}

/// Runs synth with `args` in `cwd`; (exit code, stdout, stderr).
pub fn run_in(cwd: &std::path::Path, args: &[&str]) -> (i32, String, String) {
    let o = synth().current_dir(cwd).args(args).output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// A shipped template's text with each `(from, to)` edit made; panics when an edit's
/// `from` is not in the text (an edit that silently does nothing tests nothing).
pub fn text(template: &str, edits: &[(&str, &str)]) -> String {
    let mut t =
        synth::templates::template(template).unwrap_or_else(|| panic!("no template {template}")).to_string();
    for (from, to) in edits {
        assert!(t.contains(from), "the edit `{from}` → `{to}` does not apply to {template}");
        t = t.replacen(from, to, 1);
    }
    t
}

/// The validated design of a template with edits ([`text`]).
pub fn design(template: &str, edits: &[(&str, &str)]) -> Design {
    let t = text(template, edits);
    Design::from_toml_str(&t, &format!("{template}.toml")).unwrap_or_else(|e| panic!("{e}"))
}

/// The tests' one random-number generator: SplitMix64 (Steele, Lea and Flood 2014), so a
/// seed gives the same sequence on every machine.
pub struct Rng(pub u64);

impl Rng {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// A design's text with segment lengths scaled (`[segments]` key, factor, written to
/// 0.1 mm) and `[linkage]` keys set (key, value as written).
pub fn variant(base: &str, scales: &[(&str, f64)], linkage: &[(&str, String)]) -> String {
    let mut section = String::new();
    base.lines()
        .map(|l| {
            if l.starts_with('[') {
                section = l.split_whitespace().next().unwrap_or("").to_string();
            }
            let key = l.split('=').next().unwrap_or("").trim();
            let value = || l.split('=').nth(1)?.split('#').next()?.trim().parse::<f64>().ok();
            if section == "[segments]"
                && let Some((k, s)) = scales.iter().find(|(k, _)| *k == key)
                && let Some(v) = value()
            {
                return format!("{k} = {:.1}", v * s);
            }
            if section == "[linkage]"
                && let Some((k, v)) = linkage.iter().find(|(k, _)| *k == key)
            {
                return format!("{k} = {v}");
            }
            l.to_string()
        })
        .collect::<Vec<_>>()
        .join("\n")
}
