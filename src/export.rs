//! The exporters: robot descriptions (URDF, gear-model URDF, loop sidecar, MJCF) and
//! the SVG drawings, each checked before it is handed back.
//!
//! Entry point: [`files`] (every output of an analysis, all or nothing).

pub mod chrono;
pub mod collision;
pub mod cut;
pub mod decimal;
pub mod dxf;
pub mod front;
pub mod mjcf;
pub mod stack;
pub mod step;
pub mod stl;
pub mod svg;
pub mod sweep;
pub mod urdf;
pub mod view;

use crate::kinematics::FourBarName;
use crate::output::OutputFile;
use crate::pipeline::Analysis;

/// A file that failed its own check and so is not written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExportError {
    /// The linkage does not assemble where the description is built.
    #[error("export check failed: the linkage does not assemble at a posture the file is built in")]
    NotAssembled,
    /// A link's mass or inertia is not finite and positive definite.
    #[error(
        "export check failed: link {link}: mass {mass_kg:e} kg or inertia (iyy {iyy:e} kg·m²) is not valid"
    )]
    Inertia {
        /// The link.
        link: String,
        /// Its mass, kg.
        mass_kg: f64,
        /// Its pitch inertia, kg·m².
        iyy: f64,
    },
    /// The writer failed.
    #[error("export check failed: the writer failed: {0}")]
    Writer(String),
    /// The text does not parse back.
    #[error("export check failed: does not read back: {0}")]
    ReadBack(String),
    /// A joint names a link the file does not have.
    #[error("export check failed: joint {joint} names a missing link {link}")]
    MissingLink {
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
    },
    /// A link has two parents.
    #[error("export check failed: link {0} has two parents")]
    TwoParents(String),
    /// A mimic names a missing joint.
    #[error("export check failed: joint {joint} mimics a missing joint {target}")]
    MimicMissing {
        /// The mimic joint.
        joint: String,
        /// What it names.
        target: String,
    },
    /// A mimic of a mimic.
    #[error("export check failed: joint {0} mimics a mimic joint: chains and cycles are not written")]
    MimicChain(String),
    /// Not a single root `body`.
    #[error("export check failed: the tree must have the one root `body`, it has {0:?}")]
    Roots(Vec<String>),
    /// A joint has no position in the self-check.
    #[error("export check failed: no position for joint {0}")]
    NoPosition(String),
    /// Forward kinematics of the file disagrees with the leg's.
    #[error("export check failed: forward kinematics puts {link} off by {off_m:.3e} m")]
    Kinematics {
        /// The link.
        link: String,
        /// By how much, m.
        off_m: f64,
    },
    /// A loop does not close in the file.
    #[error("export check failed: {fourbar} loop does not close in the file: residual {residual_m:.3e} m at hip {:.2}°", hip_rad.to_degrees())]
    LoopOpen {
        /// Which four-bar.
        fourbar: FourBarName,
        /// The residual, m.
        residual_m: f64,
        /// Where, rad of hip.
        hip_rad: f64,
    },
    /// A CSV file's rows could not be written (a row of the wrong width).
    #[error("{file}: {message}")]
    Csv {
        /// The file.
        file: &'static str,
        /// What the csv writer said.
        message: String,
    },
    /// The parts cannot be made cut-ready or nested.
    #[error("fabrication: {0}")]
    Cut(#[from] cut::CutError),
    /// The MJCF read back breaks a rule.
    #[error("export check failed: MJCF: {0}")]
    Mjcf(String),
}

/// `jump.csv`: the simulated take-off of the linkage with every part's mass, one row per
/// sample (every 0.5 ms and at lift-off), written with the csv crate.
pub fn jump_csv(an: &Analysis) -> Result<String, ExportError> {
    let run = an.jump.linkage_massed.as_ref().ok().map(|r| &r.jump);
    let pins = an.loads.as_ref().map(|l| l.takeoff.as_slice());
    run_csv("jump.csv", run, pins)
}

/// `landing.csv`: the simulated landing, as jump.csv (every 0.2 ms, times from touch-down).
pub fn landing_csv(an: &Analysis) -> Result<String, ExportError> {
    let run = an.jump.landing.as_ref().ok().map(|l| &l.run);
    let pins = an.loads.as_ref().map(|l| l.landing.as_slice());
    run_csv("landing.csv", run, pins)
}

/// One simulated run as csv, with each pin's force at each sample.
fn run_csv(
    file: &'static str,
    run: Option<&crate::jump::Jump>,
    pin_loads: Option<&[(f64, Option<crate::loads::Wrenches>)]>,
) -> Result<String, ExportError> {
    let fail = |e: csv::Error| ExportError::Csv { file, message: e.to_string() };
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(
        [
            "t_s",
            "phase",
            "hip_deg",
            "toe_tilt_deg",
            "cg_x_m",
            "cg_z_m",
            "cg_vx_mps",
            "cg_vz_mps",
            "omega_body_radps",
            "heel_normal_n",
            "heel_tangential_n",
            "toe_normal_n",
            "toe_tangential_n",
            "kinetic_j",
            "potential_j",
        ]
        .into_iter()
        .map(String::from)
        .chain(crate::loads::PINS.iter().map(|p| format!("pin_{}_n", p.name().replace(' ', "_")))),
    )
    .map_err(fail)?;
    if let Some(j) = run {
        // Each field formatted into one buffer and written from it (a String a field
        // made most of the file's time): the same text as `format!("{x}")`.
        let mut buf = String::new();
        let mut field = |w: &mut csv::Writer<Vec<u8>>, x: Option<f64>| {
            buf.clear();
            if let Some(x) = x {
                decimal::push_shortest(&mut buf, x);
            }
            w.write_field(&buf)
        };
        for (k, s) in j.samples.iter().enumerate() {
            let phase = j.phases.get(s.phase).map_or("", |p| p.0.as_str());
            field(&mut w, Some(s.t_s)).map_err(fail)?;
            w.write_field(phase).map_err(fail)?;
            for x in [
                s.hip_rad.to_degrees(),
                s.tilt_rad.to_degrees(),
                s.cg_m.x,
                s.cg_m.y,
                s.cg_v_mps.x,
                s.cg_v_mps.y,
                s.omega_body_radps,
                s.forces.heel_n,
                s.forces.heel_t,
                s.forces.tip_n,
                s.forces.tip_t,
                s.kinetic_j,
                s.potential_j,
            ] {
                field(&mut w, Some(x)).map_err(fail)?;
            }
            let loads = pin_loads.and_then(|l| l.get(k)).and_then(|(_, w)| w.as_ref());
            for i in 0..crate::loads::PINS.len() {
                field(&mut w, loads.map(|l| l.pins[i].norm())).map_err(fail)?;
            }
            w.write_record(None::<&[u8]>).map_err(fail)?;
        }
    }
    crate::output::csv_text(w).map_err(fail)
}

/// One file to make: its name, and how.
type Make<'a> = (String, Box<dyn Fn() -> Result<OutputFile, ExportError> + Sync + 'a>);

/// A file made by a function that may fail.
fn file<'a, E>(name: String, f: impl Fn() -> Result<String, E> + Sync + 'a) -> Make<'a>
where
    ExportError: From<E>,
{
    let n = name.clone();
    (name, Box::new(move || Ok(OutputFile::text(n.clone(), f()?))))
}

/// A file made by a function that cannot fail.
fn text<'a>(name: String, f: impl Fn() -> String + Sync + 'a) -> Make<'a> {
    let n = name.clone();
    (name, Box::new(move || Ok(OutputFile::text(n.clone(), f()))))
}

/// A file that could not be made, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct NotWritten {
    /// The file (or the set of files, for the cut sheets).
    pub file: String,
    /// Why.
    pub error: ExportError,
}

/// The files of an analysis: those made, and those that could not be.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Made {
    /// Made and checked, in the order of [`files`].
    pub files: Vec<OutputFile>,
    /// Not made: each file's own check failed (a linkage that does not assemble at a
    /// posture the file is built in, say).
    pub not_written: Vec<NotWritten>,
    /// What the files had to do that the designer should know (a part larger than the
    /// stock sheet, say).
    pub warnings: Vec<String>,
}

/// Every robot description and drawing of an analysis (the report is added by
/// [`crate::files::output_files`]); each file that cannot be made is named with its reason.
pub fn files(an: &Analysis) -> Made {
    use rayon::prelude::*;
    let d = &an.design;
    let n = &d.name;
    let gear_layout = &an.takeoff.gear_layout;
    let mut made = Made::default();
    let cut = match cut::fabrication(an) {
        Ok(cut) => {
            for sh in &cut.sheets {
                if let Some(part) = &sh.oversize {
                    made.warnings.push(format!(
                        "{part} does not fit the stock sheet {} (fabrication.sheet): it is drawn on a sheet of its own, {} × {} mm",
                        cut.sheet_name, sh.size_mm.0, sh.size_mm.1
                    ));
                }
            }
            Some(cut)
        }
        Err(e) => {
            made.not_written.push(NotWritten {
                file: format!(
                    "the cut sheets (parts*.svg, parts_{}.dxf, part_*.dxf)",
                    d.fabrication.sheet.name.to_lowercase()
                ),
                error: e.into(),
            });
            None
        }
    };
    // Every file is independent of the others: made in parallel, kept in this order.
    let mut makers: Vec<Make> = vec![
        file(format!("{n}.urdf"), || urdf::mechanism_urdf(d, &an.linkage, &an.takeoff.layout)),
        file(format!("{n}_gear.urdf"), || urdf::gear_urdf(d, gear_layout)),
        file(format!("{n}_loops.json"), || urdf::loops_json(d, &an.linkage, &an.takeoff.layout)),
        file(format!("{n}.xml"), || {
            mjcf::mjcf(
                d,
                &an.linkage,
                &an.takeoff.layout,
                an.takeoff.spring_nm_per_rad,
                an.jump.hold_s(d),
                an.jump.landing.as_ref().ok().map(|l| (l.start_q, l.start_qd)).as_ref(),
            )
        }),
        text("assembly.svg".into(), || svg::assembly(an)),
        text("stack.svg".into(), || stack::stack_svg(an)),
        file("bom.csv".into(), || {
            an.bom.csv().map_err(|e| ExportError::Csv { file: "bom.csv", message: e.to_string() })
        }),
        text("construction.svg".into(), || svg::construction(an)),
        text("error.svg".into(), || svg::error_plot(an)),
        text("jump.svg".into(), || chrono::jump(an)),
        text("landing.svg".into(), || chrono::landing(an)),
        file("jump.csv".into(), || jump_csv(an)),
        file("landing.csv".into(), || landing_csv(an)),
        text("view.html".into(), || view::view_html(an)),
    ];
    if let Some(cut) = &cut {
        makers.insert(
            7,
            file(format!("parts_{}.dxf", cut.sheet_name.to_lowercase()), move || dxf::sheets_dxf(cut)),
        );
        // parts.svg is the first sheet, parts_2.svg the second, …, each at the sheet's size.
        for k in 0..cut.sheets.len() {
            let name = if k == 0 { "parts.svg".to_string() } else { format!("parts_{}.svg", k + 1) };
            makers.push(text(name, move || svg::sheet(cut, k)));
        }
        for (i, p) in cut.parts.iter().enumerate() {
            makers.push(file(format!("part_{}.dxf", p.name), move || dxf::part_dxf(cut, i)));
        }
        // The leg assembled at each posture, every plate a solid.
        // (A stand outside the stroke is no posture of the linkage: it has no file.)
        let mut postures = vec![("crouch", d.gear.crouch.hip_rad)];
        if let Some(st) = d.stand.as_ref().filter(|st| an.linkage.solve(st.hip_rad).is_some()) {
            postures.push(("stand", st.hip_rad));
        }
        postures.push(("extended", d.gear.extended.hip_rad));
        for (posture, hip) in postures {
            makers.push(file(format!("{n}_{posture}.step"), move || {
                let st = an.linkage.solve(hip).ok_or(ExportError::NotAssembled)?;
                Ok::<_, ExportError>(step::assembly_step(
                    an,
                    &cut.parts,
                    &an.linkage.pose_world(&st),
                    posture,
                ))
            }));
        }
        // Each plate's solid as designed: the contour without kerf, the holes at pin + fit.
        let f = &d.fabrication;
        let (t_mm, hole_mm) = (f.thickness_m * 1e3, (f.pin_diameter_m + f.pin_fit_m) * 1e3);
        for p in &cut.parts {
            let name = format!("part_{}.stl", p.name);
            let n = name.clone();
            makers.push((
                name,
                Box::new(move || {
                    stl::plate_stl(p, t_mm, hole_mm)
                        .map(|bytes| OutputFile { name: n.clone(), bytes })
                        .map_err(|e| ExportError::Writer(e.to_string()))
                }),
            ));
        }
    }
    // Every drawing of a design that fails a check says so (the cut sheets in their
    // title block, the others in a band at their foot).
    let fails = cut::fails_line(an);
    let flag = |f: OutputFile| -> OutputFile {
        let plain_drawing = f.name.ends_with(".svg") && !f.name.starts_with("parts");
        match (&fails, plain_drawing) {
            (Some(line), true) => {
                let t = String::from_utf8(f.bytes).unwrap_or_default();
                OutputFile::text(f.name, svg::flag_fails(t, Some(line)))
            }
            _ => f,
        }
    };
    // One file a task (the makers take from 0.1 to 10 ms: in rayon's default halves,
    // one thread is left with the long ones while the other idles), kept in order.
    let results: Vec<(String, Result<OutputFile, ExportError>)> =
        makers.par_iter().with_max_len(1).map(|(n, m)| (n.clone(), m())).collect();
    for (file, r) in results {
        match r {
            Ok(f) => made.files.push(flag(f)),
            Err(error) => made.not_written.push(NotWritten { file, error }),
        }
    }
    made
}
