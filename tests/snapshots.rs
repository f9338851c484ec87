//! Snapshots of the rook's outputs (insta): report.md, the URDF, the MJCF, parts.svg and
//! bom.csv.
//! Any change to them shows in review as a diff of the .snap files; accept an intended
//! one with `INSTA_UPDATE=always cargo test --release --test snapshots` (or cargo-insta).

use synth::design::Design;
use synth::pipeline::{Options, analyse};
use synth::templates::template;

#[test]
fn the_rook_outputs_are_as_reviewed() {
    let d = Design::from_toml_str(template("rook").unwrap(), "rook").unwrap();
    let an = analyse(&d, &Options::default()).unwrap();
    let files = synth::output_files(&an).unwrap();
    let text = |name: &str| {
        let f = files.iter().find(|f| f.name == name).unwrap_or_else(|| panic!("{name} missing"));
        String::from_utf8(f.bytes.clone()).unwrap()
    };
    insta::assert_snapshot!("rook_report_md", text("report.md"));
    insta::assert_snapshot!("rook_urdf", text("rook.urdf"));
    insta::assert_snapshot!("rook_mjcf", text("rook.xml"));
    insta::assert_snapshot!("rook_parts_svg", text("parts.svg"));
    insta::assert_snapshot!("rook_bom_csv", text("bom.csv"));
}
