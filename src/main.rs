//! `landing-fsi`: the command line over the library. Parsing, files and
//! terminal output live here; the physics lives in the library.

use anyhow::Context;
use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use landing_fsi::archive::{ArchiveError, ArchiveOptions, ArchiveReader, ArchiveWriter, Topic};
use landing_fsi::check::CheckReport;
use landing_fsi::observe::{time_of, time_text};
use landing_fsi::observe::{CsvHistory, Fanout, Frame, Observer, Peaks, RunEnd};
use landing_fsi::{Config, Model, Simulation};
use std::io::{BufWriter, IsTerminal};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

const EXAMPLES: &str = "\
Examples:
  landing-fsi run                                  # the paper's §7.2 landing -> landing.mcap
  landing-fsi run examples/paper-7.2.json -o paper.mcap --history paper.csv
  landing-fsi run my-case.json --every 10 --no-free-surface -o light.mcap
  landing-fsi info paper.mcap                      # build, config, topics, how it ended
  landing-fsi reproduce paper.mcap -o again.mcap   # re-run from the archived config
  landing-fsi diff paper.mcap again.mcap --rtol 1e-9  # where, when, by how much two runs differ
  landing-fsi verify paper.mcap                    # check every byte: CRCs, indexes, schemas
  landing-fsi sweep examples/sweep-gear-damping.json -o sweeps/damping
  landing-fsi check examples/car-running-7.1.json  # what a config implies
  landing-fsi config > my-case.json                # start a new case from the default";

/// Aircraft landing on a floating airport (Jin & Xing 2007): elastic
/// landing beam, elastic floating beam, boundary-element water.
#[derive(Parser)]
#[command(name = "landing-fsi", version, about, after_help = EXAMPLES)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a landing (default: the paper's §7.2 case) into a run archive.
    #[command(after_help = EXAMPLES)]
    Run(RunArgs),
    /// Run a parameter sweep: each case to its own archive, plus an index.
    Sweep {
        /// The sweep file (JSON: base configuration, cases and/or grid).
        #[arg(required_unless_present = "headline")]
        sweep: Option<PathBuf>,
        /// Output folder (default: the sweep file's name without .json).
        #[arg(short, long, value_name = "DIR")]
        output: Option<PathBuf>,
        /// Cases run at once (default: the number of cores).
        #[arg(short, long, value_name = "N")]
        jobs: Option<usize>,
        /// Run nothing: print the plan as JSON (per case its changes, archive,
        /// resolved configuration and hash, and whether DIR holds it complete),
        /// for a runner elsewhere such as scripts/sweep-dask.
        #[arg(long, conflicts_with_all = ["jobs", "index_from"])]
        plan: bool,
        /// Run nothing: write DIR/index.{json,csv} from the archives in DIR and
        /// the records of a runner elsewhere (JSON: case → {"status", "error"}).
        #[arg(long, value_name = "RECORDS", conflicts_with = "jobs")]
        index_from: Option<PathBuf>,
        /// Run nothing: print as JSON the headline results the index reports
        /// of one archive (peaks, dominant frequencies), for a runner elsewhere
        /// to hand back in its record (scripts/sweep-dask reads each case back
        /// on its worker right after the run).
        #[arg(long, value_name = "ARCHIVE", conflicts_with_all = ["jobs", "index_from", "plan"])]
        headline: Option<PathBuf>,
        /// Replace archives in the folder that do not hold a completed run of
        /// their case's configuration (default: keep them, the case fails),
        /// and write into a folder that is not a sweep folder.
        #[arg(long)]
        force: bool,
    },
    /// Re-run the configuration archived in a run archive.
    Reproduce {
        /// The archive whose configuration to run again.
        archive: PathBuf,
        #[command(flatten)]
        output: OutputArgs,
    },
    /// Describe a run archive: build, configuration, topics, how it ended.
    Info {
        /// The archive.
        archive: PathBuf,
        /// Print the description as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Check every byte of a run archive: framing, CRCs, indexes,
    /// statistics, every message against its schema, metadata and
    /// config.json. Exit 0 whole, 1 problems found, 2 not a landing-fsi archive.
    Verify {
        /// The archive.
        archive: PathBuf,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Compare two run archives: build, configuration, and per topic where,
    /// when and by how much the runs differ. Exit 0 equal within tolerance,
    /// 1 different, 2 an input cannot be read.
    Diff(DiffArgs),
    /// Validate a configuration, or every case of a sweep file, and print
    /// what the run implies, with warnings where it looks implausible.
    Check {
        /// Configuration or sweep file (JSON); default: the paper's §7.2 case.
        config: Option<PathBuf>,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Print a configuration with every default filled in: a new case
    /// (the paper's §7.2 values without its description), or a given file's.
    /// Defaults that follow from other fields (output points, element and
    /// kernel lengths, operator, zone strength) or from the time scheme (its
    /// parameters) are left out where they hold, so that they follow edits:
    /// a longer beam gets output points along it, and `time.scheme` alone
    /// switches the scheme.
    /// Its `$schema` is the absolute path of the configuration schema where
    /// one is found, else left out.
    Config {
        /// Configuration file (JSON); default: the paper's §7.2 case.
        config: Option<PathBuf>,
    },
}

#[derive(Args)]
struct RunArgs {
    /// Configuration file (JSON); default: the paper's §7.2 case.
    config: Option<PathBuf>,
    /// Archive every N-th step only (t = 0 always).
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    every: u64,
    /// Per-step topics to archive, comma-separated (default: all), e.g.
    /// `gear,loads,energy`. /mesh and /summary are always written.
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    topics: Option<Vec<String>>,
    /// Leave out /free_surface (most of an archive's size).
    #[arg(long)]
    no_free_surface: bool,
    #[command(flatten)]
    output: OutputArgs,
}

#[derive(Args)]
struct DiffArgs {
    /// The first archive (A).
    a: PathBuf,
    /// The second archive (B), the reference: relative differences are on its values.
    b: PathBuf,
    /// Relative tolerance: values differ when |a − b| > atol + rtol·|b| (default 0: exact).
    #[arg(long, value_name = "X", default_value_t = 0.0, value_parser = tolerance_value)]
    rtol: f64,
    /// Absolute tolerance (default 0: exact).
    #[arg(long, value_name = "X", default_value_t = 0.0, value_parser = tolerance_value)]
    atol: f64,
    /// A topic's own tolerance, TOPIC=RTOL or TOPIC=RTOL:ATOL (without ATOL
    /// the topic keeps --atol); repeatable, e.g. `--tol /free_surface=1e-9`.
    #[arg(long = "tol", value_name = "TOPIC=RTOL[:ATOL]")]
    tol: Vec<String>,
    /// Compare only these topics, comma-separated, e.g. `gear,loads,summary`.
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    topics: Option<Vec<String>>,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
}

fn tolerance_value(s: &str) -> Result<f64, String> {
    landing_fsi::diff::parse_tolerance_value(s)
}

#[derive(Args)]
struct OutputArgs {
    /// The run archive to write (MCAP).
    #[arg(short, long, value_name = "FILE", default_value = "landing.mcap")]
    output: PathBuf,
    /// Overwrite the archive and the --history file if they exist
    /// (default: refuse, keeping them).
    #[arg(long)]
    force: bool,
    /// Write no archive.
    #[arg(long)]
    no_archive: bool,
    /// Also write the headline histories (paper scales) to this CSV file.
    #[arg(long, value_name = "FILE")]
    history: Option<PathBuf>,
    /// No progress bar and no summary.
    #[arg(long, short)]
    quiet: bool,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
}

/// Exit codes: 0 success, 1 failure, 2 bad input, 3 diverged, 130 interrupted.
const EXIT_INPUT: u8 = 2;
const EXIT_DIVERGED: u8 = 3;
const EXIT_INTERRUPTED: u8 = 130;

fn main() -> ExitCode {
    // Output piped into `head` and the like: end quietly, as Unix tools do,
    // instead of panicking on the broken pipe.
    #[cfg(unix)]
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => run(args),
        Command::Reproduce { archive, output } => reproduce(&archive, output),
        Command::Info { archive, json } => info(&archive, json),
        Command::Diff(args) => diff(args),
        Command::Verify { archive, json } => Ok(verify(&archive, json)),
        Command::Sweep {
            sweep,
            output,
            jobs,
            plan,
            index_from,
            headline,
            force,
        } => match (headline, sweep) {
            (Some(archive), _) => sweep_headline(&archive),
            (None, None) => unreachable!("clap requires the sweep file without --headline"),
            (None, Some(sweep)) => {
                let dir = output.unwrap_or_else(|| landing_fsi::sweep::default_dir(&sweep));
                if plan {
                    sweep_plan(&sweep, &dir)
                } else if let Some(records) = index_from {
                    sweep_index_from(&sweep, &dir, &records)
                } else {
                    run_sweep(&sweep, &dir, jobs, force)
                }
            }
        },
        Command::Check { config, json } => check(config.as_deref(), json),
        Command::Config { config } => load(config.as_deref()).map(|mut c| {
            if config.is_none() {
                // A new case: the paper's values, not its words.
                c.description = None;
            }
            c.schema = schema_path();
            let text = serde_json::to_string_pretty(&c.written()).expect("config serialises");
            println!("{text}");
            ExitCode::SUCCESS
        }),
    };
    match result {
        Ok(code) => code,
        Err(Failure::Input(msg)) => {
            eprintln!("{msg}");
            ExitCode::from(EXIT_INPUT)
        }
        Err(Failure::Other(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// The configuration schema's absolute path, for `$schema`: installed
/// beside the binary (`../share/landing-fsi/config.schema.json`) or in the
/// source tree it was built from; `None` where neither exists (a relative
/// path would resolve only from one folder).
fn schema_path() -> Option<String> {
    let installed = std::env::current_exe().ok().and_then(|e| {
        Some(
            e.parent()?
                .parent()?
                .join("share/landing-fsi/config.schema.json"),
        )
    });
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("schemas/config.schema.json");
    installed
        .into_iter()
        .chain([source])
        .find(|p| p.is_file())
        .and_then(|p| p.canonicalize().ok())
        .map(|p| p.display().to_string())
}

enum Failure {
    /// Bad input: the message says which file, field, value and rule.
    Input(String),
    Other(anyhow::Error),
}

impl From<anyhow::Error> for Failure {
    fn from(e: anyhow::Error) -> Self {
        Failure::Other(e)
    }
}

fn load(path: Option<&Path>) -> Result<Config, Failure> {
    let (name, text) = match path {
        None => (
            "(default: paper §7.2)".to_string(),
            landing_fsi::config::PAPER_7_2.to_string(),
        ),
        Some(p) => (
            p.display().to_string(),
            std::fs::read_to_string(p)
                .map_err(|e| Failure::Input(format!("error: cannot read {}: {e}", p.display())))?,
        ),
    };
    Config::from_json(&text).map_err(|errors| {
        let lines: Vec<String> = errors
            .0
            .iter()
            .map(|e| format!("error: {name}: {e}"))
            .collect();
        Failure::Input(lines.join("\n"))
    })
}

fn plural_errors(n: usize) -> String {
    if n == 1 {
        "an error".into()
    } else {
        format!("{n} errors")
    }
}

/// Whether the file at `path` is a sweep file (a JSON object with `base`).
fn is_sweep_file(path: &Path) -> bool {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|v| v.get("base").is_some())
}

/// `check` of a sweep file: every case expanded and validated, then each
/// case's report, its name on every line of it.
fn check_sweep(path: &Path, json: bool) -> Result<ExitCode, Failure> {
    let checked =
        landing_fsi::sweep::validate(path).map_err(|e| Failure::Input(format!("error: {e:#}")))?;
    if !checked.refused.is_empty() {
        return Err(Failure::Input(format!(
            "error: {}: {} in its cases:\n{}",
            path.display(),
            plural_errors(checked.refused.len()),
            checked.refused.join("\n")
        )));
    }
    let cases = checked.cases;
    let reports: Vec<(String, CheckReport)> = cases
        .iter()
        .map(|(case, config)| (case.name.clone(), CheckReport::new(config)))
        .collect();
    if json {
        let cases: Vec<serde_json::Value> = cases
            .iter()
            .zip(&reports)
            .map(|((case, _), (_, report))| {
                serde_json::json!({ "case": case.name, "changes": case.set, "report": report })
            })
            .collect();
        let doc = serde_json::json!({ "sweep": path, "cases": cases });
        println!(
            "{}",
            serde_json::to_string_pretty(&doc).expect("report serialises")
        );
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "{}: {} cases, every one valid",
        path.display(),
        reports.len()
    );
    for (name, report) in &reports {
        println!();
        for line in report.to_string().lines() {
            match line.strip_prefix("warning         ") {
                Some(w) => println!("case {name}: warning: {w}"),
                None => println!("case {name}: {line}"),
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn check(path: Option<&Path>, json: bool) -> Result<ExitCode, Failure> {
    if let Some(p) = path.filter(|p| is_sweep_file(p)) {
        return check_sweep(p, json);
    }
    let config = load(path)?;
    let report = CheckReport::new(&config);
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).expect("report serialises")
        );
    } else {
        println!("{report}");
    }
    Ok(ExitCode::SUCCESS)
}

fn run(args: RunArgs) -> Result<ExitCode, Failure> {
    let config = load(args.config.as_deref())?;
    let mut topics: std::collections::BTreeSet<Topic> = match &args.topics {
        None => Topic::selectable().collect(),
        Some(names) => names
            .iter()
            .map(|n| {
                Topic::from_name(n.trim())
                    .filter(|t| !matches!(t, Topic::Mesh | Topic::Summary))
                    .ok_or_else(|| {
                        let known: Vec<&str> = Topic::selectable().map(Topic::name).collect();
                        Failure::Input(format!(
                            "error: --topics: unknown topic {n:?} (known: {})",
                            known.join(", ")
                        ))
                    })
            })
            .collect::<Result<_, _>>()?,
    };
    if args.no_free_surface {
        topics.remove(&Topic::FreeSurface);
    }
    let options = ArchiveOptions {
        every: args.every as usize,
        topics,
    };
    simulate(&config, &options, &args.output)
}

fn sweep_plan(sweep: &Path, dir: &Path) -> Result<ExitCode, Failure> {
    let plan = landing_fsi::sweep::plan(sweep, dir)
        .map_err(|e| Failure::Input(format!("error: {e:#}")))?;
    println!(
        "{}",
        serde_json::to_string_pretty(&plan).expect("plan serialises")
    );
    Ok(ExitCode::SUCCESS)
}

fn sweep_headline(archive: &Path) -> Result<ExitCode, Failure> {
    let h = landing_fsi::sweep::headline(archive)
        .map_err(|e| Failure::Input(format!("error: {e:#}")))?;
    println!(
        "{}",
        serde_json::to_string(&h).expect("a headline serialises")
    );
    Ok(ExitCode::SUCCESS)
}

fn sweep_index_from(sweep: &Path, dir: &Path, records: &Path) -> Result<ExitCode, Failure> {
    let input = |e: anyhow::Error| Failure::Input(format!("error: {e:#}"));
    let text = std::fs::read_to_string(records)
        .with_context(|| format!("cannot read {}", records.display()))
        .map_err(input)?;
    let records = serde_json::from_str(&text)
        .with_context(|| format!("{}", records.display()))
        .map_err(input)?;
    let index = landing_fsi::sweep::index_from(sweep, dir, &records).map_err(input)?;
    Ok(print_index(dir, &index))
}

fn run_sweep(
    sweep: &Path,
    dir: &Path,
    jobs: Option<usize>,
    force: bool,
) -> Result<ExitCode, Failure> {
    // Every case checked before any runs: refused ones are named now (and
    // recorded as failed), not when their turn comes.
    if let Ok(checked) = landing_fsi::sweep::validate(sweep) {
        if !checked.refused.is_empty() {
            eprintln!(
                "{}: {} in its cases; those cases are refused (failed in the index), the others run:\n{}",
                sweep.display(),
                plural_errors(checked.refused.len()),
                checked.refused.join("\n")
            );
        }
    }
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst))
            .context("installing the Ctrl-C handler")?;
    }
    let index = landing_fsi::sweep::run(sweep, dir, jobs, force, &stop)
        .map_err(|e| Failure::Input(format!("error: {e:#}")))?;
    Ok(print_index(dir, &index))
}

/// One line per case and where the index is; exit 1 when a case failed.
fn print_index(dir: &Path, index: &[landing_fsi::sweep::IndexEntry]) -> ExitCode {
    let mut failed = 0;
    for e in index {
        let status = serde_json::to_value(&e.status).expect("status serialises");
        let status = status.as_str().unwrap_or("?");
        match &e.error {
            Some(err) => {
                failed += 1;
                println!("{:<24} {status:<9} {err}", e.case);
            }
            None => println!(
                "{:<24} {status:<9} F_d {} Hz, p_mid {} Hz",
                e.case,
                e.fd_frequency.map_or("-".into(), |f| format!("{f:.2}")),
                e.p_mid_frequency.map_or("-".into(), |f| format!("{f:.2}"))
            ),
        }
    }
    if index
        .iter()
        .any(|e| e.error.is_none() && (e.fd_frequency.is_none() || e.p_mid_frequency.is_none()))
    {
        println!(
            "(- : no clear peak in the band; the index's `spectra` give band, window and reason)"
        );
    }
    println!(
        "index: {} and {}",
        dir.join("index.json").display(),
        dir.join("index.csv").display()
    );
    if failed > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

fn reproduce(archive: &Path, output: OutputArgs) -> Result<ExitCode, Failure> {
    // Only the head is needed (configuration and archive options): a
    // truncated archive reproduces as well as a finished one.
    let (json, meta) = match ArchiveReader::open(archive) {
        Ok(reader) => (
            reader
                .config_json()
                .map_err(|e| Failure::Input(format!("error: {e}")))?,
            reader.metadata().clone(),
        ),
        Err(ArchiveError::Truncated { .. }) => {
            let r = landing_fsi::archive::recover(archive)
                .map_err(|e| Failure::Input(format!("error: {e}")))?;
            match (r.config_json, r.metadata) {
                (Some(json), Some(meta)) => {
                    eprintln!(
                        "note: {} is truncated (the run did not finish); reproducing its configuration from the file's head",
                        archive.display()
                    );
                    (json, meta)
                }
                _ => {
                    return Err(Failure::Input(format!(
                        "error: {}: truncated before its configuration and metadata were written: nothing to reproduce",
                        archive.display()
                    )))
                }
            }
        }
        Err(e) => return Err(Failure::Input(format!("error: {e}"))),
    };
    let text = String::from_utf8_lossy(&json);
    let config = Config::from_json(&text).map_err(|e| {
        Failure::Input(format!(
            "error: {}: its config.json is refused: {e}",
            archive.display()
        ))
    })?;
    let every = meta.get("every").and_then(|v| v.parse().ok()).unwrap_or(1);
    let topics = meta
        .get("topics")
        .map(|t| t.split(',').filter_map(Topic::from_name).collect())
        .unwrap_or_else(|| Topic::selectable().collect());
    simulate(&config, &ArchiveOptions { every, topics }, &output)
}

fn info(archive: &Path, json: bool) -> Result<ExitCode, Failure> {
    let reader = match ArchiveReader::open(archive) {
        Ok(r) => r,
        Err(ArchiveError::Truncated { .. }) => return info_truncated(archive, json),
        Err(e) => return Err(Failure::Input(format!("error: {e}"))),
    };
    let info = reader
        .info()
        .map_err(|e| Failure::Input(format!("error: {e}")))?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&info).expect("info serialises")
        );
        return Ok(ExitCode::SUCCESS);
    }
    let m = &info.metadata;
    let dt = info.config["time"]["step"].as_f64().unwrap_or(f64::NAN);
    println!(
        "{} ({} bytes, {} chunks)",
        info.path.display(),
        info.bytes,
        info.chunks
    );
    print_head(m, &info.config);
    println!(
        "          sha256 {} ({})",
        m.get("config_sha256").map(String::as_str).unwrap_or("?"),
        if info.config_hash_matches {
            "matches config.json"
        } else {
            "DOES NOT match config.json"
        }
    );
    print_topics(&info.topics, dt);
    match &info.summary {
        Some(s) => {
            let end = s["end"].as_str().unwrap_or("?");
            let done = s["steps_done"].as_u64().unwrap_or(0);
            print!(
                "ended     {end} after {done} of {} steps (t = {} s)",
                s["steps_planned"],
                time_text(done, dt)
            );
            if end == "diverged" {
                print!(
                    " (at step {}: {})",
                    s["diverged_at_step"],
                    s["cause"].as_str().unwrap_or("?")
                );
            }
            println!();
            print_design_extremes(s, dt);
            print_gear_units(s, dt);
            print_unit_envelopes(s, dt);
            let peaks = s["peaks"].as_array().map(Vec::as_slice).unwrap_or_default();
            if !peaks.is_empty() {
                println!("peaks     (largest magnitude, paper scales)");
            }
            for p in peaks {
                println!(
                    "  {:<24} {:>12.5} at t = {} s",
                    p["series"].as_str().unwrap_or("?"),
                    p["value"].as_f64().unwrap_or(f64::NAN),
                    time_of(p["t"].as_f64().unwrap_or(f64::NAN), dt)
                );
            }
        }
        None => println!("ended     (no /summary: the run did not finish the file)"),
    }
    println!("checked   {}", info.checked);
    Ok(ExitCode::SUCCESS)
}

/// The build, run and configuration lines of `info`.
fn print_head(m: &std::collections::BTreeMap<String, String>, c: &serde_json::Value) {
    let get = |k: &str| m.get(k).map(String::as_str).unwrap_or("?");
    println!(
        "build     landing-fsi {} at {}{}, {}, {}",
        get("crate_version"),
        get("git_commit"),
        if get("git_dirty") == "true" {
            " (dirty)"
        } else {
            ""
        },
        get("rustc"),
        get("target")
    );
    println!(
        "run       {} elements ({} interface, {} free surface, {} side; {} surface), {} + {} modes, Δt = {} s, {} steps planned, every {}",
        get("elements"),
        get("interface_elements"),
        get("free_surface_elements"),
        get("side_elements"),
        get("wetted_surface"),
        get("landing_modes"),
        get("floating_modes"),
        get("dt"),
        get("steps_planned"),
        get("every"),
    );
    let (fb, lb, g, td) = (
        &c["floating_beam"],
        &c["landing_beam"],
        &c["gear"],
        &c["touchdown"],
    );
    println!(
        "floating  L = {} m, E_fI_f = {} N m², m_f = {} kg/m, draft d = {} m, {} modes",
        fb["length"], fb["bending_stiffness"], fb["mass_per_length"], fb["draft"], fb["modes"]
    );
    // The gear: the paper's one unit (K, C) or every unit by name.
    let gear = match g.as_array() {
        Some(units) => {
            let list: Vec<String> = units
                .iter()
                .map(|u| {
                    format!(
                        "{} at x̄ = {} m: K = {} N/m, C = {} N s/m",
                        u["name"].as_str().unwrap_or("?"),
                        u["position"],
                        u["stiffness"],
                        u["damping"]
                    )
                })
                .collect();
            format!(
                "gear ({}) {}",
                c["gear_contact"].as_str().unwrap_or("attached"),
                list.join("; ")
            )
        }
        None => format!(
            "gear K = {} N/m, C = {} N s/m",
            g["stiffness"], g["damping"]
        ),
    };
    println!(
        "aircraft  l = {} m, E_lI_l = {} N m², m_l = {} kg/m, {} modes; {gear}",
        lb["length"], lb["bending_stiffness"], lb["mass_per_length"], lb["modes"]
    );
    println!(
        "touchdown X = {} m, V_X = {} m/s, V_Z = {} m/s, a_X = {} m/s²; run to t = {} s",
        td["x"], td["vx"], td["vz"], td["ax"], c["time"]["end"]
    );
}

/// The topics of `info`, times to Δt's precision.
fn print_topics(topics: &[landing_fsi::archive::TopicInfo], dt: f64) {
    println!("topics");
    for t in topics {
        println!(
            "  {:<16} {:>8} messages  t = {} … {} s",
            t.topic,
            t.messages,
            time_of(t.first_time, dt),
            time_of(t.last_time, dt)
        );
    }
}

/// `info` of a truncated archive: what its head and complete chunks hold.
fn info_truncated(archive: &Path, json: bool) -> Result<ExitCode, Failure> {
    let r = landing_fsi::archive::recover(archive)
        .map_err(|e| Failure::Input(format!("error: {e}")))?;
    let config: Option<serde_json::Value> = r
        .config_json
        .as_deref()
        .and_then(|j| serde_json::from_slice(j).ok());
    let dt = config
        .as_ref()
        .and_then(|c| c["time"]["step"].as_f64())
        .unwrap_or(f64::NAN);
    let dt_ns = r
        .metadata
        .as_ref()
        .and_then(|m| m.get("dt_ns")?.parse::<u64>().ok());
    let last_step = match (r.last_time_ns, dt_ns) {
        (Some(t), Some(d)) if d > 0 => Some(t / d),
        _ => None,
    };
    if json {
        let doc = serde_json::json!({
            "truncated": true,
            "path": r.path,
            "bytes": r.bytes,
            "metadata": r.metadata,
            "config": config,
            "topics": r.topics,
            "messages": r.messages,
            "last_step": last_step,
            "last_time": r.last_time_ns.map(|t| t as f64 / 1e9),
            "stopped": r.stopped,
            "checked": landing_fsi::archive::RECOVER_CHECKED,
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&doc).expect("info serialises")
        );
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "{} ({} bytes): TRUNCATED — the writer did not finish the file (no summary section); what its complete chunks hold:",
        r.path.display(),
        r.bytes
    );
    match (&r.metadata, &config) {
        (Some(m), Some(c)) => print_head(m, c),
        _ => println!("head      cut before the metadata and configuration"),
    }
    print_topics(&r.topics, dt);
    match last_step {
        Some(step) => println!(
            "readable  {} messages, up to step {step} (t = {} s)",
            r.messages,
            time_text(step, dt)
        ),
        None => println!("readable  {} messages", r.messages),
    }
    println!(
        "ended     unknown (no /summary){}",
        if config.is_some() {
            "; `landing-fsi reproduce` runs its configuration again"
        } else {
            ""
        }
    );
    println!("checked   {}", landing_fsi::archive::RECOVER_CHECKED);
    Ok(ExitCode::SUCCESS)
}

/// The overall extremes of the design quantities in /summary (format
/// version 2 on; nothing for older archives), one line per quantity.
/// Each gear unit's peak force and first touchdown (format 2).
fn print_gear_units(summary: &serde_json::Value, dt: f64) {
    let Some(units) = summary["gear_units"].as_array() else {
        return;
    };
    println!("gear      (over every step)");
    for u in units {
        let first = match u["first_touchdown_t"].as_f64() {
            Some(t) => format!("first touchdown at t = {t:.6} s"),
            None => "never touched the deck".into(),
        };
        println!(
            "  {:<12} peak force {:>12.5e} N/m at t = {} s, {first}",
            u["name"].as_str().unwrap_or("?"),
            u["peak_force"].as_f64().unwrap_or(f64::NAN),
            time_of(u["peak_force_t"].as_f64().unwrap_or(f64::NAN), dt)
        );
    }
}

/// Each gear unit's design envelopes (format 3): the largest and smallest
/// of every quantity under it, when and where on the deck.
fn print_unit_envelopes(summary: &serde_json::Value, dt: f64) {
    let Some(units) = summary["gear_unit_envelopes"].as_array() else {
        return;
    };
    if units.is_empty() {
        return;
    }
    println!("under gear (over the archived steps; X: the unit's contact point on the deck then)");
    for u in units {
        let name = u["name"].as_str().unwrap_or("?");
        for (i, (key, unit)) in landing_fsi::design::UNIT_QUANTITIES.iter().enumerate() {
            let e = &u[*key];
            let get = |k: &str| e[k].as_f64().unwrap_or(f64::NAN);
            let label = match *key {
                "w" => "deck w",
                "acceleration" => "deck accel.",
                "moment" => "deck moment",
                "shear_left" => "deck V left",
                "shear_right" => "deck V right",
                _ => "landing moment",
            };
            println!(
                "  {:<12} {label:<14} max {:>12.5e} {unit} at X = {:.3} m, t = {} s; min {:>12.5e} {unit} at X = {:.3} m, t = {} s",
                if i == 0 { name } else { "" },
                get("max"),
                get("x_max"),
                time_of(get("t_max"), dt),
                get("min"),
                get("x_min"),
                time_of(get("t_min"), dt),
            );
        }
    }
}

fn print_design_extremes(summary: &serde_json::Value, dt: f64) {
    let Some(list) = summary["design_extremes"].as_array() else {
        return;
    };
    if list.is_empty() {
        return;
    }
    println!("extremes  (over the archived steps; x in each beam's frame)");
    for beam in ["floating", "landing"] {
        for quantity in ["w", "moment", "shear", "acceleration"] {
            let pick = |kind: &str| {
                list.iter()
                    .find(|e| e["beam"] == beam && e["quantity"] == quantity && e["kind"] == kind)
            };
            let (Some(hi), Some(lo)) = (pick("max"), pick("min")) else {
                continue;
            };
            let show = |e: &serde_json::Value| {
                format!(
                    "{:>12.5e} {} at x = {:.3} m, t = {} s",
                    e["value"].as_f64().unwrap_or(f64::NAN),
                    e["unit"].as_str().unwrap_or("?"),
                    e["x"].as_f64().unwrap_or(f64::NAN),
                    time_of(e["t"].as_f64().unwrap_or(f64::NAN), dt)
                )
            };
            println!(
                "  {beam:<8} {quantity:<12} max {}; min {}",
                show(hi),
                show(lo)
            );
        }
    }
}

fn verify(archive: &Path, json: bool) -> ExitCode {
    let report = landing_fsi::archive::verify(archive);
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).expect("report serialises")
        );
    } else if report.verdict == landing_fsi::archive::Verdict::NotAnArchive {
        eprint!("error: {report}");
    } else {
        print!("{report}");
    }
    ExitCode::from(report.verdict.exit_code())
}

fn diff(args: DiffArgs) -> Result<ExitCode, Failure> {
    use landing_fsi::diff::{parse_topic, parse_topic_tolerance, DiffOptions, Tolerance};
    let mut options = DiffOptions {
        tolerance: Tolerance {
            rtol: args.rtol,
            atol: args.atol,
        },
        ..DiffOptions::default()
    };
    for spec in &args.tol {
        let (topic, tol) = parse_topic_tolerance(spec, args.atol)
            .map_err(|e| Failure::Input(format!("error: --tol {e}")))?;
        options.per_topic.insert(topic, tol);
    }
    if let Some(names) = &args.topics {
        options.topics = Some(
            names
                .iter()
                .map(|n| {
                    parse_topic(n).map_err(|e| Failure::Input(format!("error: --topics: {e}")))
                })
                .collect::<Result<_, _>>()?,
        );
    }
    let report = landing_fsi::diff::diff(&args.a, &args.b, &options).map_err(|e| match e {
        ArchiveError::Truncated { path, .. } => Failure::Input(truncated_for_diff(&path)),
        e => Failure::Input(format!("error: {e}")),
    })?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).expect("report serialises")
        );
    } else {
        print!("{report}");
    }
    Ok(if report.differs() {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

/// Why `diff` refuses a truncated archive, what it holds, and what works.
fn truncated_for_diff(path: &Path) -> String {
    let held = match landing_fsi::archive::recover(path) {
        Ok(r) => {
            let dt_ns = r
                .metadata
                .as_ref()
                .and_then(|m| m.get("dt_ns")?.parse::<u64>().ok());
            let dt = r
                .config_json
                .as_deref()
                .and_then(|j| serde_json::from_slice::<serde_json::Value>(j).ok())
                .and_then(|c| c["time"]["step"].as_f64());
            match (r.last_time_ns, dt_ns, dt) {
                (Some(t), Some(d), Some(dt)) if d > 0 => format!(
                    "{} messages up to step {} (t = {} s) are readable",
                    r.messages,
                    t / d,
                    time_text(t / d, dt)
                ),
                _ => format!("{} messages are readable", r.messages),
            }
        }
        Err(e) => format!("its head cannot be read ({e})"),
    };
    format!(
        "error: {}: truncated (the writer did not finish the file: no summary section); diff compares finished archives only: it needs both files' summaries (how each run ended, its topics and counts) to compare them fairly. {held}: `landing-fsi info {}` lists them, the replay plays them, and `landing-fsi reproduce {} -o FILE` re-runs its configuration to a finished archive to diff",
        path.display(),
        path.display(),
        path.display()
    )
}

fn simulate(
    config: &Config,
    options: &ArchiveOptions,
    args: &OutputArgs,
) -> Result<ExitCode, Failure> {
    if let Some(n) = args.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build_global()
            .context("setting up the thread pool")?;
    }
    if !args.no_archive && !args.force && args.output.exists() {
        return Err(Failure::Input(format!(
            "error: {} exists; use --force to overwrite it or -o to name another file",
            args.output.display()
        )));
    }
    if let Some(h) = args.history.as_ref().filter(|h| !args.force && h.exists()) {
        return Err(Failure::Input(format!(
            "error: {} exists; use --force to overwrite it or --history to name another file",
            h.display()
        )));
    }
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst))
            .context("installing the Ctrl-C handler")?;
    }
    let model = Model::new(config).map_err(|e| Failure::Input(format!("error: {e}")))?;
    let mut csv = match &args.history {
        Some(p) => Some(CsvHistory::new(
            BufWriter::new(
                std::fs::File::create(p).with_context(|| format!("creating {}", p.display()))?,
            ),
            config.time.step,
        )),
        None => None,
    };
    let mut archive = if args.no_archive {
        None
    } else {
        Some(
            ArchiveWriter::create(&args.output, &model, options, args.force)
                .map_err(|e| Failure::Input(format!("error: {e:#}")))?,
        )
    };
    let mut progress = Progress::new(model.steps(), config.time.step, args.quiet);
    let mut peaks = Peaks::default();
    let mut sinks: Vec<&mut dyn Observer> = vec![&mut progress, &mut peaks];
    if let Some(c) = csv.as_mut() {
        sinks.push(c);
    }
    if let Some(a) = archive.as_mut() {
        sinks.push(a);
    }
    let mut sim = Simulation::new(&model);
    let end = sim.run(&mut Fanout(sinks), &stop)?;
    let dt = config.time.step;
    if !args.quiet {
        println!("{}", end.describe(dt));
        for (name, value, t) in &peaks.peaks {
            println!(
                "  peak {name:<24} {value:>12.5} at t = {} s",
                landing_fsi::observe::time_of(*t, config.time.step)
            );
        }
        if !args.no_archive {
            println!("archive: {}", args.output.display());
        }
    }
    Ok(match end {
        RunEnd::Completed { .. } => ExitCode::SUCCESS,
        RunEnd::Interrupted { steps } => {
            eprintln!(
                "interrupted at step {steps} (t = {} s): the archive and history hold every step done",
                time_text(steps as u64, dt)
            );
            ExitCode::from(EXIT_INTERRUPTED)
        }
        end @ RunEnd::Diverged { .. } => {
            eprintln!("error: the run {}", end.describe(dt));
            ExitCode::from(EXIT_DIVERGED)
        }
    })
}

/// A progress bar on stderr that appears only once a run has taken a
/// second, and never when stderr is not a terminal or under `--quiet`.
struct Progress {
    bar: ProgressBar,
    dt: f64,
    start: Instant,
    shown: bool,
    enabled: bool,
}

impl Progress {
    fn new(steps: usize, dt: f64, quiet: bool) -> Progress {
        let bar = ProgressBar::with_draw_target(Some(steps as u64), ProgressDrawTarget::hidden());
        bar.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] step {pos}/{len} t = {msg} s ({eta} left)",
            )
            .expect("template")
            .progress_chars("=> "),
        );
        Progress {
            bar,
            dt,
            start: Instant::now(),
            shown: false,
            enabled: !quiet && std::io::stderr().is_terminal(),
        }
    }
}

impl Observer for Progress {
    fn observe(&mut self, frame: &Frame<'_>) -> anyhow::Result<()> {
        if !self.enabled {
            return Ok(());
        }
        if !self.shown && self.start.elapsed() > Duration::from_secs(1) {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
            self.shown = true;
        }
        self.bar.set_position(frame.obs.step as u64);
        if self.shown {
            self.bar
                .set_message(time_text(frame.obs.step as u64, self.dt));
        }
        Ok(())
    }
    fn finish(&mut self, _end: &RunEnd) -> anyhow::Result<()> {
        self.bar.finish_and_clear();
        Ok(())
    }
}
