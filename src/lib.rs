//! synth: mechanism synthesis for a singly actuated, four-segment jumping leg.
//!
//! A designer writes the leg's gear model in `design.toml`; synth synthesises the three
//! serial four-bars that drive knee, ankle and Tmt from the hip by two-position
//! graphical synthesis, verifies them against the gear model over the whole stroke,
//! and writes the report and drawings.
//!
//! # Brief overview
//! - [`design`]: `design.toml` as written ([`design::DesignFile`]) and validated, in SI
//!   units ([`design::Design`]).
//! - [`kinematics`]: the leg as a kinematic chain: joints, segments, postures, the gear
//!   model and its Jacobians, the topology as data (four-bars, segments, rigid bodies,
//!   anchors) and the three four-bars solved in series (docs/conventions.md).
//! - [`fourbar`]: four-bar position and velocity analysis, transmission angle, Grashof.
//! - [`synthesis`]: the two-position construction and the search over its choices.
//! - [`verify`]: the leg against the gear model.
//! - [`interference`]: the parts as parry2d shapes, checked over the whole stroke.
//! - [`parts`]: the one part model (interference shapes, masses, links and drawings).
//! - [`takeoff`]: take-off estimates, the one spring policy, stability.
//! - [`jump`]: the take-off simulated: planar rigid bodies with ground contact (docs/jump.md).
//! - [`loads`]: the pins' forces by Newton–Euler along the jump and at the hip's stop
//!   (docs/loads.md).
//! - [`materials`]: the plate and pin materials with their strength values.
//! - [`strength`]: every part and pin checked against its loads.
//! - [`frames`]: the link frames of the robot descriptions and composite inertias.
//! - [`failure`]: broken checks as values.
//! - [`objective`]: the leg-level objectives (`[linkage] objective`) and the trade-off front.
//! - [`pipeline`]: the whole job on one design: every figure the outputs show is computed
//!   here, once, into an [`pipeline::Analysis`].
//! - [`export`]: URDF, gear URDF, loop sidecar, MJCF, the SVG and DXF drawings, jump.csv:
//!   formatting of the analysis.
//! - [`sweep`]: parametric studies: grids over one or two keys, Latin-hypercube samples
//!   over any number, shards and their merge, warm starts.
//! - [`templates`]: the shipped designs (thesis Tables 5.2 and 5.3).
//! - [`report`], [`files`], [`output`]: report.json / report.md, every output file of an
//!   analysis ([`output_files`]), and all-or-nothing writing.
//! - [`numeric`]: small shared kernels (golden section, Nelder–Mead, the angle wrap).
//! - [`palette`]: the one colour language of every drawing and view.html.
//! - [`plot`]: the one plotting engine of the drawings.
//!
//! # Example
//! ```
//! let text = synth::templates::template("rook").unwrap();
//! let design = synth::design::Design::from_toml_str(text, "rook.toml").unwrap();
//! let ratios = design.gear.ratios();
//! assert!((ratios[2] - 50.0 / 110.0).abs() < 1e-12); // thesis Table 5.3
//! ```
#![warn(missing_docs)]
// `!(x > 0.0)` is how this crate says "not positive, or NaN": degenerate geometry is a value.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod bom;
pub mod design;
pub mod export;
pub mod failure;
pub mod files;
pub mod fourbar;
pub mod frames;
pub mod interference;
pub mod jump;
pub mod kinematics;
pub mod loads;
pub mod materials;
pub mod numeric;
pub mod objective;
pub mod output;
pub mod palette;
pub mod parts;
pub mod pipeline;
pub mod plot;
pub mod report;
pub mod stack;
pub mod strength;
pub mod study;
pub mod sweep;
pub mod synthesis;
pub mod takeoff;
pub mod templates;
pub mod verify;

pub use files::output_files;
