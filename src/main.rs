//! The `synth` command: parses arguments, runs the library, maps outcomes to exit codes
//! (0 every check passes, 1 the design breaks a check, 2 the input is unusable).

use anyhow::Context as _;
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use synth::design::{Design, DesignError};
use synth::kinematics::pose;
use synth::output::{OutputFile, write_files};
use synth::pipeline::{Options, analyse};
use synth::synthesis::Effort;

const EXAMPLES: &str = "\
Examples:
  synth templates/rook.toml                 synthesise, verify, write out/rook/
  synth templates/rook.toml --out /tmp/r    write the outputs to /tmp/r
  synth templates/rook.toml --json          the report as JSON on stdout
  synth check my-leg.toml                   validate and print the gear model only
  synth init --template rook-initial leg.toml   start a design from a shipped template
  synth view templates/rook.toml            write out/rook/view.html (the leg moving) and open it
  synth sweep templates/rook.toml --vary segments.foot=62:76:15
                                            a parametric study: out/rook/sweep.csv, sweep.svg
  synth sweep templates/rook.toml --sample 200 --vary segments.foot=62:76 --vary segments.shin=96:108
                                            200 designs of a Latin hypercube
  synth sweep templates/rook.toml --vary segments.foot=62:76:1000 --shard 2/8
  synth sweep merge out/rook/shard-*        a study in 8 slices, then joined
  synth sweep templates/rook.toml --vary segments.foot=62:76:1000 --effort quick
                                            explore at about twice the speed

Exit status: 0 all checks pass, 1 the design breaks a check (outputs are still
written and the report says what failed), 2 the input is unusable (the message names
the file, line and key; nothing is written), 3 the outputs cannot be written (the
output folder or standard output).";

#[derive(Parser)]
#[command(
    name = "synth",
    version,
    about = "Synthesise the four-bar linkages of a singly actuated jumping leg from its gear model",
    args_conflicts_with_subcommands = true,
    after_help = EXAMPLES
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(Args)]
struct RunArgs {
    /// The design file (design.toml).
    design: Option<PathBuf>,
    /// Output folder [default: out/<name>/].
    #[arg(long, short)]
    out: Option<PathBuf>,
    /// Print the report as JSON on stdout instead of the readable table.
    #[arg(long)]
    json: bool,
    /// Print nothing on stdout.
    #[arg(long, short, conflicts_with = "json")]
    quiet: bool,
    /// How hard the search works: quick takes about 0.85 of the time of a rook run (a third
    /// to a half with a leg-level `[linkage] objective`) for a leg that may be a little
    /// worse (the report says so); full is what to fabricate from.
    #[arg(long, value_enum, default_value_t = EffortArg::Full)]
    effort: EffortArg,
}

/// `--effort`: the search's effort ([`Effort`]).
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum EffortArg {
    /// The whole search (the default).
    Full,
    /// A shorter search for exploring: fewer evaluations, fewer samples, one round of
    /// the leg-level block search.
    Quick,
}

impl EffortArg {
    fn effort(self) -> Effort {
        match self {
            EffortArg::Full => Effort::Full,
            EffortArg::Quick => Effort::Quick,
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Validate a design and print its gear model; writes nothing.
    Check {
        /// The design file.
        design: PathBuf,
        /// Print the gear model as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Parametric study: synthesise and verify the design over a grid of one or two keys,
    /// or a Latin-hypercube sample of any number; `synth sweep merge DIR…` joins shards.
    Sweep(SweepArgs),
    /// The trade-off between the worst joint error and the take-off direction error:
    /// front.csv and front.svg, with where each `[linkage] objective` lands.
    Front {
        /// The design file.
        design: PathBuf,
        /// Output folder [default: out/<name>/].
        #[arg(long, short)]
        out: Option<PathBuf>,
        /// Joint bounds of the ε sweep, from the joints leg's worst error to max_error.
        #[arg(long, default_value_t = 9, value_parser = clap::value_parser!(u16).range(2..=200))]
        steps: u16,
        /// How hard each search works (see `synth --help`): quick for a first look at the
        /// trade-off, in about a third of the time.
        #[arg(long, value_enum, default_value_t = EffortArg::Full)]
        effort: EffortArg,
    },
    /// Write view.html (the leg moving through its stroke and its simulated jump) and open it.
    View {
        /// The design file.
        design: PathBuf,
        /// Output folder [default: out/<name>/].
        #[arg(long, short)]
        out: Option<PathBuf>,
        /// Do not open a browser.
        #[arg(long)]
        no_open: bool,
    },
    /// Write a commented starting design, named after its file (`leg.toml` → `name =
    /// "leg"`, so its outputs go to out/leg/).
    Init {
        /// Where to write it.
        #[arg(default_value = "design.toml")]
        path: PathBuf,
        /// Which shipped template to start from: rook (thesis Table 5.3, the final design)
        /// or rook-initial (Table 5.2, the first iteration).
        #[arg(long, short, default_value = "rook", value_parser = clap::builder::PossibleValuesParser::new(synth::templates::TEMPLATES.iter().map(|(n, _)| *n)))]
        template: String,
        /// The design's name (names its output folder) [default: the file's name without .toml].
        #[arg(long)]
        name: Option<String>,
        /// Overwrite an existing file.
        #[arg(long)]
        force: bool,
    },
}

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true)]
struct SweepArgs {
    #[command(subcommand)]
    action: Option<SweepAction>,
    /// The design file.
    design: Option<PathBuf>,
    /// KEY=FROM:TO:STEPS for a grid (once or twice), or KEY=FROM:TO with --sample (any
    /// number); KEY is a dotted design key (segments.foot, postures.crouch.tmt, …).
    #[arg(long, value_name = "KEY=FROM:TO[:STEPS]")]
    vary: Vec<String>,
    /// Output folder [default: out/<name>/, a shard's out/<name>/shard-K-of-N/].
    #[arg(long, short)]
    out: Option<PathBuf>,
    /// Threads [default: all cores]; 1 runs serially.
    #[arg(long, short)]
    jobs: Option<usize>,
    /// Exit 1 when any point fails a check.
    #[arg(long)]
    fail_on_any: bool,
    /// Run the K-th of N interleaved slices of the study (points K−1, K−1+N, …): writes
    /// its sweep.csv and sweep_shard.json, for `synth sweep merge`.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// N designs of a Latin hypercube over the --vary ranges instead of a grid.
    #[arg(long, value_name = "N")]
    sample: Option<usize>,
    /// Seed of the --sample draw: the same seed gives the same designs everywhere.
    #[arg(long, default_value_t = 1, requires = "sample")]
    seed: u64,
    /// Warm starts: after every point has run alone, each point tries its grid
    /// neighbours' legs and keeps one that is better (never worse than alone; along a
    /// bound that only loosens, never worse than the tighter neighbour). Grids only.
    #[arg(long)]
    warm: bool,
    /// How hard each point's search works (see `synth --help`); a shard records it, and
    /// merge joins only shards of one effort.
    #[arg(long, value_enum, default_value_t = EffortArg::Full)]
    effort: EffortArg,
}

#[derive(Subcommand)]
enum SweepAction {
    /// Join shard folders into one sweep.csv and sweep.svg, the same bytes as the study
    /// run at once.
    Merge {
        /// The shard folders (each with sweep.csv and sweep_shard.json), every K of N once.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder [default: out/<name>/, <name> being the design's name that the
        /// shards' sweep_shard.json records; never a shard folder].
        #[arg(long, short)]
        out: Option<PathBuf>,
    },
}

/// An error with the exit code it maps to; `quiet`: end without a message (a closed pipe).
struct Failure {
    code: u8,
    err: anyhow::Error,
    quiet: bool,
}

/// Exit status when the outputs cannot be written (the output folder or standard output).
const EXIT_OUTPUT: u8 = 3;

impl Failure {
    fn new(code: u8, err: anyhow::Error) -> Failure {
        Failure { code, err, quiet: false }
    }

    /// The output folder or standard output failed.
    fn output(err: anyhow::Error) -> Failure {
        Failure::new(EXIT_OUTPUT, err)
    }
}

/// Writes to standard output. A closed pipe ends the run quietly with exit 0 (the outputs
/// are written before anything is printed); any other failure (a full disk) is exit 3.
fn emit(s: &str) -> Result<(), Failure> {
    use std::io::Write as _;
    let mut o = std::io::stdout().lock();
    match o.write_all(s.as_bytes()).and_then(|_| o.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            Err(Failure { code: 0, err: anyhow::anyhow!("standard output closed"), quiet: true })
        }
        Err(e) => Err(Failure::output(anyhow::anyhow!("cannot write to standard output: {e}"))),
    }
}

macro_rules! out {
    ($($t:tt)*) => { emit(&format!($($t)*))? };
}

macro_rules! outln {
    ($($t:tt)*) => { emit(&(format!($($t)*) + "\n"))? };
}

impl From<DesignError> for Failure {
    fn from(e: DesignError) -> Self {
        Failure::new(2, e.into())
    }
}

impl From<anyhow::Error> for Failure {
    fn from(e: anyhow::Error) -> Self {
        Failure::new(2, e)
    }
}

/// A mistaken first word (`synth run x.toml`): synth takes the design itself.
fn not_a_subcommand(args: &[String]) -> Option<String> {
    use clap::CommandFactory as _;
    let (first, rest) = (args.get(1)?, &args[2.min(args.len())..]);
    let known = Cli::command().get_subcommands().any(|c| c.get_name() == first.as_str());
    let design = rest.iter().find(|a| a.ends_with(".toml"))?;
    (!known && !first.starts_with('-') && !first.ends_with(".toml") && !Path::new(first).exists()).then(|| {
        format!("synth has no subcommand `{first}`: try `synth {design}` (or `synth --help` for the subcommands)")
    })
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let cli = match Cli::try_parse_from(&args) {
        Ok(cli) => cli,
        Err(e) => {
            if e.use_stderr()
                && let Some(m) = not_a_subcommand(&args)
            {
                let _ = writeln!(std::io::stderr(), "error: {m}");
                return ExitCode::from(2);
            }
            // clap's own message (and exit 2 for a usage error, 0 for --help and --version).
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    let result = match cli.command {
        Some(Command::Check { design, json }) => check(&design, json),
        Some(Command::Init { path, template, name, force }) => init(&path, &template, name, force),
        Some(Command::View { design, out, no_open }) => view(&design, out, no_open),
        Some(Command::Front { design, out, steps, effort }) => {
            front(&design, out, steps as usize, effort.effort())
        }
        Some(Command::Sweep(args)) => match args.action {
            Some(SweepAction::Merge { ref dirs, ref out }) => sweep_merge(dirs, out.clone()),
            None => sweep(&args),
        },
        None => match cli.run.design {
            Some(ref d) => run(d, &cli.run),
            None => Err(Failure::new(
                2,
                anyhow::anyhow!("no design given: try `synth templates/rook.toml`, or `synth --help`"),
            )),
        },
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(f) => {
            if !f.quiet {
                // A standard error that cannot be written (closed, full) loses the
                // message, not the exit status.
                let _ = writeln!(std::io::stderr(), "error: {:#}", f.err);
            }
            ExitCode::from(f.code)
        }
    }
}

/// The output folder, checked before any work.
fn out_dir(out: Option<PathBuf>, name: &str) -> Result<PathBuf, Failure> {
    let dir = out.unwrap_or_else(|| Path::new("out").join(name));
    synth::output::check_dir(&dir).map_err(|e| {
        Failure::output(anyhow::anyhow!("cannot write the outputs to {}: {e}", dir.display()))
    })?;
    Ok(dir)
}

fn run(path: &Path, args: &RunArgs) -> Result<u8, Failure> {
    let file = path.display().to_string();
    let text = Design::read_text(path)?;
    let design = Design::from_toml_str(&text, &file)?;
    let out = out_dir(args.out.clone(), &design.name)?;
    // A design from which no linkage, or no valid file, can be made is unusable (exit 2):
    // nothing is written, and the folder is left as an earlier run left it.
    let analysis = analyse(&design, &Options::with_effort(args.effort.effort()))
        .map_err(|e| Failure::from(no_linkage(&text, &file, e)))?;
    let files = synth::output_files(&analysis).map_err(|e| Failure::new(2, e.into()))?;
    let text = |name: &str| {
        files.iter().find(|f| f.name == name).map(|f| String::from_utf8_lossy(&f.bytes).into_owned())
    };
    let (json, markdown) = (text("report.json").unwrap_or_default(), text("report.md").unwrap_or_default());
    write_files(&out, &files, "run").map_err(|e| {
        Failure::output(anyhow::anyhow!("cannot write the outputs to {}: {e}", out.display()))
    })?;
    if args.json {
        out!("{json}");
    } else if !args.quiet {
        out!("{markdown}");
        outln!("\nWrote {} files to {}", files.len(), out.display());
    }
    Ok(if analysis.passed() { 0 } else { 1 })
}

/// A design no linkage can be made for, as input that names the four-bar's ground
/// segment (the length that makes its task degenerate) and its place in the file.
fn no_linkage(text: &str, file: &str, e: synth::pipeline::PipelineError) -> DesignError {
    let synth::pipeline::PipelineError::NoCandidate(label) = &e;
    let seg = synth::kinematics::FOURBARS
        .iter()
        .find(|f| f.label == *label)
        .map_or("segments", |f| f.ground.segment_name());
    let key = format!("segments.{seg}");
    let at = synth::design::key_position(text, &key);
    DesignError {
        file: file.to_string(),
        line: at.map(|a| a.0),
        column: at.map(|a| a.1),
        message: format!(
            "{e}: no four-bar can be built on this {seg}; change its length or the [linkage] limits"
        ),
        key: Some(key),
    }
}

fn front(path: &Path, out: Option<PathBuf>, steps: usize, effort: Effort) -> Result<u8, Failure> {
    let file = path.display().to_string();
    let text = Design::read_text(path)?;
    let mut design = Design::from_toml_str(&text, &file)?;
    let out = out_dir(out, &design.name)?;
    // The front starts from the joints leg whatever the design's objective.
    design.linkage.objective = synth::design::Objective::Joints;
    let opts = Options::with_effort(effort);
    let an = analyse(&design, &opts).map_err(|e| Failure::from(no_linkage(&text, &file, e)))?;
    let start = an.linkage.fourbars;
    let bar = Progress::new("steps");
    let front = synth::objective::front(
        &design,
        &start,
        steps,
        &opts.refine,
        opts.samples,
        opts.interference_tolerance_m,
        &|done, total| bar.set(done, total),
    );
    bar.finish();
    let max_error_deg = design.linkage.max_error_rad.to_degrees();
    // A quick front says so where it is read: under its drawing's title and the table.
    let quick = effort != Effort::Full;
    let note = format!("Found by a {} search: the full search may find better legs", effort.name());
    let files = [
        OutputFile::text("front.csv", synth::export::front::csv(&front)),
        OutputFile::text(
            "front.svg",
            synth::export::front::svg(&front, &design.name, max_error_deg, quick.then_some(note.as_str())),
        ),
    ];
    write_files(&out, &files, "front").map_err(|e| {
        Failure::output(anyhow::anyhow!("cannot write the outputs to {}: {e}", out.display()))
    })?;
    outln!(
        "{:<16} {:>9} {:>11} {:>11} {:>9} {:>9}  front",
        "source",
        "joint °",
        "toe-flat °",
        "simulated °",
        "Cg mm",
        "checks"
    );
    for (p, on) in front.points.iter().zip(synth::export::front::on_fronts(&front)) {
        let f = &p.figures;
        let o = |x: Option<(f64, f64)>| x.map_or("–".to_string(), |t| format!("{:+.2}", t.1));
        outln!(
            "{:<16} {:>9.3} {:>11} {:>11} {:>9.3} {:>9}  {}",
            p.source,
            f.worst_joint_rad().to_degrees(),
            o(f.toe_flat),
            o(f.simulated),
            f.cg_deviation_m * 1e3,
            p.failed_checks.len(),
            match on {
                (true, true) => "both",
                (true, false) => "toe-flat",
                (false, true) => "simulated",
                (false, false) => "",
            }
        );
    }
    if quick {
        outln!("\n{note}.");
    }
    outln!("\nWrote front.csv and front.svg to {}", out.display());
    Ok(0)
}

fn view(path: &Path, out: Option<PathBuf>, no_open: bool) -> Result<u8, Failure> {
    let file = path.display().to_string();
    let text = Design::read_text(path)?;
    let design = Design::from_toml_str(&text, &file)?;
    let out = out_dir(out, &design.name)?;
    let analysis =
        analyse(&design, &Options::default()).map_err(|e| Failure::from(no_linkage(&text, &file, e)))?;
    let html = synth::export::view::view_html(&analysis);
    let written = write_files(&out, &[OutputFile::text("view.html", html)], "view").map_err(|e| {
        Failure::output(anyhow::anyhow!("cannot write the outputs to {}: {e}", out.display()))
    })?;
    let file = written.first().cloned().unwrap_or_else(|| out.join("view.html"));
    outln!("{}", file.display());
    // Open it where a desktop can: macOS and Windows always have one; elsewhere a display
    // and an opener on the PATH.
    let desktop = cfg!(any(target_os = "macos", windows))
        || std::env::var_os("DISPLAY").is_some()
        || std::env::var_os("WAYLAND_DISPLAY").is_some();
    let openers: &[&str] = if cfg!(target_os = "macos") {
        &["open"]
    } else if cfg!(windows) {
        &["explorer"]
    } else {
        &["xdg-open", "open"]
    };
    if !no_open && desktop {
        for opener in openers {
            if std::process::Command::new(opener)
                .arg(&file)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null())
                .spawn()
                .is_ok()
            {
                break;
            }
        }
    }
    Ok(0)
}

fn check(path: &Path, json: bool) -> Result<u8, Failure> {
    let d = Design::load(path)?;
    let r = d.gear.ratios();
    let mut postures = vec![("crouch", d.gear.crouch)];
    if let Some(s) = d.stand {
        postures.push(("stand", s));
    }
    postures.push(("extended", d.gear.extended));
    if json {
        let ps: Vec<_> = postures
            .iter()
            .map(|(n, p)| {
                let lp = pose(&d.segments, p);
                serde_json::json!({
                    "posture": n,
                    "hip_deg": p.hip_rad.to_degrees(), "knee_deg": p.knee_rad.to_degrees(),
                    "ankle_deg": p.ankle_rad.to_degrees(), "tmt_deg": p.tmt_rad.to_degrees(),
                    "cg_mm": [lp.cg.x * 1e3, lp.cg.y * 1e3],
                })
            })
            .collect();
        let v = serde_json::json!({
            "name": d.name,
            "ratios": { "knee": r[0], "ankle": r[1], "tmt": r[2] },
            "postures": ps,
            "warnings": d.warnings,
        });
        outln!("{}", serde_json::to_string_pretty(&v).map_err(anyhow::Error::from)?);
        return Ok(0);
    }
    outln!("{}: design `{}` is valid", path.display(), d.name);
    outln!("gear ratios: knee {:.4}, ankle {:.4}, tmt {:.4}", r[0], r[1], r[2]);
    outln!("| posture | hip ° | knee ° | ankle ° | tmt ° | Cg x mm | Cg z mm |");
    outln!("|---|---:|---:|---:|---:|---:|---:|");
    for (n, p) in &postures {
        let lp = pose(&d.segments, p);
        outln!(
            "| {n} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
            p.hip_rad.to_degrees(),
            p.knee_rad.to_degrees(),
            p.ankle_rad.to_degrees(),
            p.tmt_rad.to_degrees(),
            lp.cg.x * 1e3,
            lp.cg.y * 1e3
        );
    }
    for w in &d.warnings {
        outln!("warning: {w}");
    }
    Ok(0)
}

fn init(path: &Path, template: &str, name: Option<String>, force: bool) -> Result<u8, Failure> {
    let Some(text) = synth::templates::template(template) else {
        let names: Vec<_> = synth::templates::TEMPLATES.iter().map(|(n, _)| *n).collect();
        return Err(anyhow::anyhow!("no template `{template}`: choose one of {}", names.join(", ")).into());
    };
    if path.is_dir() {
        return Err(anyhow::anyhow!(
            "{} is a folder: give the path of the design file to write",
            path.display()
        )
        .into());
    }
    if path.exists() && !force {
        return Err(anyhow::anyhow!("{} exists already: pass --force to overwrite it", path.display()).into());
    }
    path.file_name().context("the path names no file")?;
    // The design is named after its file, so that its outputs never land on another's.
    let name = match name {
        Some(n) => n,
        None => path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
    };
    if !synth::design::is_file_name(&name) {
        return Err(anyhow::anyhow!(
            "`{name}` cannot name a design's outputs: give --name with at most 100 letters, digits, `-`, `_` or `.`"
        )
        .into());
    }
    let text: String = text
        .lines()
        .map(|l| if l.starts_with("name = ") { format!("name = \"{name}\"") } else { l.to_string() })
        .map(|l| l + "\n")
        .collect();
    synth::output::write_new_file(path, text.as_bytes(), force).map_err(|e| {
        if e.kind() == std::io::ErrorKind::AlreadyExists {
            Failure::new(
                2,
                anyhow::anyhow!("{} exists already: pass --force to overwrite it", path.display()),
            )
        } else {
            Failure::output(anyhow::anyhow!("cannot write {}: {e}", path.display()))
        }
    })?;
    outln!(
        "Wrote {} (design `{name}`, from template `{template}`); run `synth {}`, which writes out/{name}/",
        path.display(),
        path.display()
    );
    Ok(0)
}

fn sweep(args: &SweepArgs) -> Result<u8, Failure> {
    use synth::sweep::{Execution, Shard, ShardRecord, Study, Vary, csv, run, svg};
    let Some(path) = args.design.as_deref() else {
        return Err(anyhow::anyhow!("synth sweep: give the design file, or `synth sweep merge DIR…`").into());
    };
    if args.vary.is_empty() {
        return Err(anyhow::anyhow!("synth sweep: give at least one --vary KEY=FROM:TO[:STEPS]").into());
    }
    let vary: Vec<Vary> =
        args.vary.iter().map(|v| Vary::parse(v)).collect::<Result<_, _>>().map_err(anyhow::Error::from)?;
    let study = Study::new(&vary, args.sample.map(|n| (n, args.seed))).map_err(anyhow::Error::from)?;
    let shard = args.shard.as_deref().map(Shard::parse).transpose().map_err(anyhow::Error::from)?;
    let fail_on_any = args.fail_on_any;
    if args.jobs == Some(0) {
        return Err(anyhow::anyhow!("--jobs must be at least 1").into());
    }
    // More threads than points or cores do no work: at most both.
    let points_here = shard.map_or(study.len(), |s| (study.len() + s.n - s.k) / s.n);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let jobs = args.jobs.map(|j| {
        let most = cores.min(points_here).max(1);
        if j > most {
            let _ = writeln!(
                std::io::stderr(),
                "warning: --jobs {j} is more than this sweep can use ({points_here} points on {cores} cores): using {most}"
            );
        }
        j.min(most)
    });
    let file = path.display().to_string();
    let text = Design::read_text(path)?;
    let design = Design::from_toml_str(&text, &file)?;
    let out = match (&args.out, shard) {
        (None, Some(s)) => out_dir(
            Some(Path::new("out").join(&design.name).join(format!("shard-{}-of-{}", s.k, s.n))),
            &design.name,
        )?,
        _ => out_dir(args.out.clone(), &design.name)?,
    };
    let start = std::time::Instant::now();
    let bar = Progress::new("points");
    let progress = |done: usize, total: usize| bar.set(done, total);
    let how = Execution { shard, jobs, warm: args.warm };
    let effort = args.effort.effort();
    let (points, warm) = run(&text, &file, &study, &Options::with_effort(effort), how, &progress)
        .map_err(anyhow::Error::from)?;
    bar.finish();
    let unusable = points.iter().filter(|p| p.result.is_err()).count();
    if !points.is_empty() && unusable == points.len() {
        // Nothing to show: nothing is written.
        let why =
            points.first().and_then(|p| p.result.as_ref().err()).map(ToString::to_string).unwrap_or_default();
        return Err(anyhow::anyhow!("every point of the sweep is unusable, e.g. {why}").into());
    }
    let max_error_deg = design.linkage.max_error_rad.to_degrees();
    let min_transmission_deg = Some(design.linkage.min_transmission_rad.to_degrees());
    let bounds = synth::export::sweep::Bounds { max_error_deg, min_transmission_deg };
    let files = match shard {
        // A shard: its rows and what they are a slice of; the plot comes with the merge.
        Some(s) => {
            let rec = ShardRecord {
                design: design.name.clone(),
                study: study.clone(),
                shard: s,
                total: study.len(),
                max_error_deg,
                min_transmission_deg,
                effort: effort.name().to_string(),
                design_fingerprint: synth::sweep::design_fingerprint(&text),
            };
            let json = serde_json::to_string_pretty(&rec).map_err(anyhow::Error::from)? + "\n";
            vec![
                OutputFile::text("sweep.csv", csv(&vary, &points).context("sweep.csv")?),
                OutputFile::text("sweep_shard.json", json),
            ]
        }
        None => vec![
            OutputFile::text("sweep.csv", csv(&vary, &points).context("sweep.csv")?),
            OutputFile::text("sweep.svg", svg(&study, &points, bounds)),
        ],
    };
    write_files(&out, &files, if shard.is_some() { "shard" } else { "sweep" }).map_err(|e| {
        Failure::output(anyhow::anyhow!("cannot write the outputs to {}: {e}", out.display()))
    })?;
    let failed = points.iter().filter(|p| !matches!(&p.result, Ok(r) if r.passed)).count();
    outln!(
        "{} in {:.2} s: {} pass, {failed} fail; wrote {} to {}",
        count(points.len(), "point"),
        start.elapsed().as_secs_f64(),
        points.len() - failed,
        if shard.is_some() { "sweep.csv and sweep_shard.json" } else { "sweep.csv and sweep.svg" },
        out.display()
    );
    if let Some(hint) = effort_hint(effort.name()) {
        outln!("{hint}");
    }
    if let Some(w) = warm {
        outln!(
            "warm starts: {} of {} points took a leg from a neighbour's, in {} rounds{}",
            w.improved,
            points.len(),
            w.rounds,
            if w.settled { "" } else { " (stopped at the cap: the rounds had not settled)" }
        );
    }
    Ok(if fail_on_any && failed > 0 { 1 } else { 0 })
}

/// A progress bar on standard error, drawn only when it is a terminal (indicatif hides
/// it otherwise, so a piped or logged run prints nothing extra).
struct Progress(indicatif::ProgressBar);

impl Progress {
    fn new(unit: &str) -> Progress {
        let bar = indicatif::ProgressBar::with_draw_target(None, indicatif::ProgressDrawTarget::stderr());
        let style = indicatif::ProgressStyle::with_template(&format!(
            "{{bar:30}} {{pos}}/{{len}} {unit}, {{elapsed}} ({{eta}} left)"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
        bar.set_style(style);
        Progress(bar)
    }

    /// `done` of `total`, from any thread.
    fn set(&self, done: usize, total: usize) {
        self.0.set_length(total as u64);
        self.0.set_position(done as u64);
    }

    fn finish(&self) {
        self.0.finish_and_clear();
    }
}

/// `1 point`, `2 points`.
fn count(n: usize, noun: &str) -> String {
    if n == 1 { format!("1 {noun}") } else { format!("{n} {noun}s") }
}

/// What a sweep at an effort other than the full one tells its user.
fn effort_hint(effort: &str) -> Option<String> {
    (effort != Effort::Full.name())
        .then(|| format!("searched at effort {effort}: run the points you keep again without --effort"))
}

fn sweep_merge(dirs: &[PathBuf], out: Option<PathBuf>) -> Result<u8, Failure> {
    use synth::sweep::{csv, merge, svg};
    let (rec, points) = merge(dirs).map_err(anyhow::Error::from)?;
    // The merged study goes beside the shards, never into one (that would end it as a shard).
    let out = out.unwrap_or_else(|| Path::new("out").join(&rec.design));
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if out.join("sweep_shard.json").exists() || dirs.iter().any(|d| same(d, &out)) {
        return Err(anyhow::anyhow!(
            "sweep merge: --out {} is a shard folder; write the merged study elsewhere",
            out.display()
        )
        .into());
    }
    let out = out_dir(Some(out), &rec.design)?;
    let files = [
        OutputFile::text("sweep.csv", csv(&rec.study.vary(), &points).context("sweep.csv")?),
        OutputFile::text(
            "sweep.svg",
            svg(
                &rec.study,
                &points,
                synth::export::sweep::Bounds {
                    max_error_deg: rec.max_error_deg,
                    min_transmission_deg: rec.min_transmission_deg,
                },
            ),
        ),
    ];
    write_files(&out, &files, "sweep").map_err(|e| {
        Failure::output(anyhow::anyhow!("cannot write the outputs to {}: {e}", out.display()))
    })?;
    outln!(
        "joined {}, {}; wrote sweep.csv and sweep.svg to {}",
        count(dirs.len(), "shard"),
        count(points.len(), "point"),
        out.display()
    );
    if let Some(hint) = effort_hint(&rec.effort) {
        outln!("{hint}");
    }
    Ok(0)
}
