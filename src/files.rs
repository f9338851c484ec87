//! Every output file of an analysis: report.json and report.md beside the robot
//! descriptions and drawings ([`crate::export::files`]), all checked, none written yet
//! (writing them is [`crate::output`]'s).
//!
//! Entry point: [`output_files`].

use crate::{export, output, pipeline, report};

/// Every output file of an analysis: report.json and report.md, then the robot
/// descriptions and drawings ([`export::files`]), all checked, none written yet.
///
/// A design that fails a check may have files that cannot be made (a linkage that does
/// not assemble at a posture a file is built in): those are left out and the report
/// names them. For a design that passes every check, a file that fails its own check is
/// an error.
pub fn output_files(an: &pipeline::Analysis) -> Result<Vec<output::OutputFile>, export::ExportError> {
    // The report and the exports are independent: made side by side.
    let (report, made) = rayon::join(|| report::Report::new(an), || export::files(an));
    if an.passed()
        && let Some(first) = made.not_written.first()
    {
        return Err(first.error.clone());
    }
    let report = report.with_exports(&made);
    let (json, md) = rayon::join(|| report.to_json(), || report.to_markdown());
    let mut files =
        vec![output::OutputFile::text("report.json", json), output::OutputFile::text("report.md", md)];
    files.extend(made.files);
    Ok(files)
}
