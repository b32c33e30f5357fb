//! `landing-fsi`: the command line over the library. Parsing, files and
//! terminal output live here; the physics lives in the library.

use anyhow::Context;
use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use landing_fsi::check::CheckReport;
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
  landing-fsi run                                  # the paper's §7.2 landing
  landing-fsi run examples/paper-7.2.json --history landing.csv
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
    /// Simulate a landing (default: the paper's §7.2 case).
    #[command(after_help = EXAMPLES)]
    Run(RunArgs),
    /// Validate a configuration and print what the run implies.
    Check {
        /// Configuration file (JSON); default: the paper's §7.2 case.
        config: Option<PathBuf>,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Print a configuration with every default filled in.
    Config {
        /// Configuration file (JSON); default: the paper's §7.2 case.
        config: Option<PathBuf>,
    },
}

#[derive(Args)]
struct RunArgs {
    /// Configuration file (JSON); default: the paper's §7.2 case.
    config: Option<PathBuf>,
    /// Write the headline histories (paper scales) to this CSV file.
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
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => run(args),
        Command::Check { config, json } => check(config.as_deref(), json),
        Command::Config { config } => load(config.as_deref()).map(|c| {
            let text = serde_json::to_string_pretty(&c).expect("config serialises");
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

fn check(path: Option<&Path>, json: bool) -> Result<ExitCode, Failure> {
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
    if let Some(n) = args.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build_global()
            .context("setting up the thread pool")?;
    }
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst))
            .context("installing the Ctrl-C handler")?;
    }
    let mut csv = match &args.history {
        Some(p) => Some(CsvHistory::new(BufWriter::new(
            std::fs::File::create(p).with_context(|| format!("creating {}", p.display()))?,
        ))),
        None => None,
    };
    let model = Model::new(&config).map_err(|e| Failure::Input(format!("error: {e}")))?;
    let mut progress = Progress::new(model.steps(), args.quiet);
    let mut peaks = Peaks::default();
    let mut sinks: Vec<&mut dyn Observer> = vec![&mut progress, &mut peaks];
    if let Some(c) = csv.as_mut() {
        sinks.push(c);
    }
    let mut sim = Simulation::new(&model);
    let end = sim.run(&mut Fanout(sinks), &stop)?;
    if !args.quiet {
        println!("{end}");
        for (name, value, t) in &peaks.peaks {
            println!("  peak {name:<24} {value:>12.5} at t = {t:.4} s");
        }
    }
    Ok(match end {
        RunEnd::Completed { .. } => ExitCode::SUCCESS,
        RunEnd::Interrupted { .. } => {
            eprintln!("interrupted: the history holds every step done");
            ExitCode::from(EXIT_INTERRUPTED)
        }
        RunEnd::Diverged { step, cause } => {
            eprintln!("error: the run diverged at step {step}: {cause}");
            ExitCode::from(EXIT_DIVERGED)
        }
    })
}

/// A progress bar on stderr that appears only once a run has taken a
/// second, and never when stderr is not a terminal or under `--quiet`.
struct Progress {
    bar: ProgressBar,
    start: Instant,
    shown: bool,
    enabled: bool,
}

impl Progress {
    fn new(steps: usize, quiet: bool) -> Progress {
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
            self.bar.set_message(format!("{:.3}", frame.obs.t));
        }
        Ok(())
    }
    fn finish(&mut self, _end: &RunEnd) -> anyhow::Result<()> {
        self.bar.finish_and_clear();
        Ok(())
    }
}
