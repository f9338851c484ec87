//! The exporters: robot descriptions (URDF, gear-model URDF, loop sidecar, MJCF) and
//! the SVG drawings, each checked before it is handed back.
//!
//! Entry point: [`files`] (every output of an analysis, all or nothing).

pub mod frames;
pub mod mjcf;
pub mod svg;
pub mod urdf;

use crate::output::OutputFile;
use crate::pipeline::Analysis;
use crate::report::Report;

/// A file that failed its own check and so is not written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExportError {
    /// The description breaks a rule it must keep.
    #[error("export check failed: {0}")]
    Invalid(String),
}

/// Every output file of an analysis: the report, robot descriptions and drawings.
pub fn files(an: &Analysis, report: &Report) -> Result<Vec<OutputFile>, ExportError> {
    let d = &an.design;
    let n = &d.name;
    let gear_layout = crate::mass::MassLayout::for_gear(d);
    Ok(vec![
        OutputFile::text("report.json", report.to_json()),
        OutputFile::text("report.md", report.to_markdown()),
        OutputFile::text(format!("{n}.urdf"), urdf::mechanism_urdf(d, &an.linkage, &an.takeoff.layout)?),
        OutputFile::text(format!("{n}_gear.urdf"), urdf::gear_urdf(d, &gear_layout)?),
        OutputFile::text(format!("{n}_loops.json"), urdf::loops_json(d, &an.linkage)?),
        OutputFile::text(format!("{n}.xml"), mjcf::mjcf(d, &an.linkage, &an.takeoff.layout)?),
        OutputFile::text("assembly.svg", svg::assembly(an)),
        OutputFile::text("parts.svg", svg::parts(an)),
        OutputFile::text("construction.svg", svg::construction(an)),
        OutputFile::text("error.svg", svg::error_plot(an)),
    ])
}
