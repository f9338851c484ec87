//! The one colour language of every drawing, plot and `view.html` (docs/outputs.md,
//! "Colours"): what a colour means is the same on every page.
//!
//! - [`FAILS`]: a failing check, a failing point, a failing cell: nothing else.
//! - [`LINKAGE`]: the synthesised leg; [`GEAR`]: its gear model (always drawn ghosted).
//! - [`CUT`] and [`ENGRAVE`]: the cut sheets, as the DXF's layers (red cuts, blue engraves);
//!   red means "cut" and appears nowhere else.
//! - [`LIMIT`]: a bound the design sets (drawn dashed, with its value).
//! - [`POSTURES`]: crouch, stand and extended, wherever the three are told apart.
//! - [`SERIES`]: the lines of one plot, each also with its own dash ([`DASHES`]) so
//!   that coinciding lines stay distinguishable.
//! - [`time_ramp`]: the one sequential ramp, for time (the chronophotograph) and for
//!   values (the sweep's heat map).
//!
//! Entry points: the constants and [`time_ramp`].

/// A failing check, anywhere.
pub const FAILS: &str = "#c000c0";
/// The synthesised linkage.
pub const LINKAGE: &str = "#1f4e79";
/// The gear model (drawn ghosted: this colour at reduced opacity, or dashed).
pub const GEAR: &str = "#8c8c8c";
/// The cut sheets' cut contours (the DXF's CUT layer colour, ACI 1).
pub const CUT: &str = "#ff0000";
/// The cut sheets' engraving (the DXF's ENGRAVE layer colour, ACI 5).
pub const ENGRAVE: &str = "#0000ff";
/// A bound the design sets: dashed lines at the limit.
pub const LIMIT: &str = "#d08000";
/// Crouch, stand and extended.
pub const POSTURES: [(&str, &str); 3] =
    [("crouch", "#1f77b4"), ("stand", "#2ca02c"), ("extended", "#ff7f0e")];
/// The colour of a posture by name; the linkage's colour for any other name.
pub fn posture(name: &str) -> &'static str {
    POSTURES.iter().find(|(n, _)| *n == name).map_or(LINKAGE, |(_, c)| c)
}
/// The lines of a plot, in order (never the fails, cut or limit colour).
pub const SERIES: [&str; 4] = ["#1f77b4", "#2ca02c", "#17becf", "#8c564b"];
/// The dash of each series, in order: solid, long dash, dots, dash-dot.
pub const DASHES: [&str; 4] = ["none", "3 1.2", "0.8 0.8", "3 1 0.8 1"];
/// The system Cg's path and the take-off velocity.
pub const CG: &str = "#000000";

/// The sequential ramp at `u` in [0, 1] (clamped): a perceptually ordered dark-blue →
/// teal → yellow ramp (the end points and middle of matplotlib's viridis), as `#rrggbb`.
pub fn time_ramp(u: f64) -> String {
    // viridis at 0, 0.25, 0.5, 0.75, 1 (matplotlib's table).
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let u = if u.is_finite() { u.clamp(0.0, 1.0) } else { 0.0 };
    let x = u * (STOPS.len() - 1) as f64;
    let k = (x.floor() as usize).min(STOPS.len() - 2);
    let t = x - k as f64;
    let c: Vec<u8> =
        (0..3).map(|i| (STOPS[k][i] + t * (STOPS[k + 1][i] - STOPS[k][i])).round() as u8).collect();
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ramp_hits_viridis_at_its_stops() {
        // matplotlib's viridis: #440154 at 0, #21918c at 0.5, #fde725 at 1.
        assert_eq!(time_ramp(0.0), "#440154");
        assert_eq!(time_ramp(0.5), "#21918c");
        assert_eq!(time_ramp(1.0), "#fde725");
        assert_eq!(time_ramp(f64::NAN), "#440154");
    }

    #[test]
    fn no_meaning_shares_a_colour() {
        let mut all = vec![FAILS, LINKAGE, GEAR, CUT, ENGRAVE, LIMIT, CG];
        all.extend(SERIES);
        for (n, c) in POSTURES {
            // A posture may be a series colour (both are "one of several lines"), but
            // never a colour with a meaning of its own.
            assert!(![FAILS, CUT, ENGRAVE, LIMIT, GEAR].contains(&c), "{n}");
        }
        let mut sorted = all.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), all.len(), "{all:?}");
    }
}
