//! `landing-fsi run` and `reproduce`: a simulation into its archive, with
//! a progress bar, Ctrl-C and the run's last line.

use crate::cli::args::{OutputArgs, RunArgs};
use crate::cli::input::{load, Failure, EXIT_DIVERGED, EXIT_INTERRUPTED};
use anyhow::Context;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use landing_fsi::archive::{ArchiveError, ArchiveOptions, ArchiveReader, ArchiveWriter, Topic};
use landing_fsi::observe::plate::{PlateFrame, PlateObserver};
use landing_fsi::observe::time_text;
use landing_fsi::observe::{CsvHistory, Fanout, Frame, Observer, Peaks, RunEnd};
use landing_fsi::{Config, Model, Simulation};
use std::io::{BufWriter, IsTerminal};
use std::path::Path;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

pub(crate) fn run(args: RunArgs) -> Result<ExitCode, Failure> {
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

pub(crate) fn reproduce(archive: &Path, output: OutputArgs) -> Result<ExitCode, Failure> {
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
    let config = Config::from_json(&text)
        .and_then(landing_fsi::plan::resolve)
        .map_err(|e| {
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

pub(crate) fn simulate(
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
    if config.is_plate() && !args.no_archive {
        return Err(Failure::Input(
            "error: a floating_plate's run archive (its 3-D fields in MCAP) is not in this build yet: run it with --no-archive and --history FILE for its headline history".into(),
        ));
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
    if config.is_plate() {
        return crate::cli::plate_run::simulate_plate(config, args, &stop);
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
        let aircraft = config.has_aircraft();
        for (name, value, t) in &peaks.peaks {
            if !aircraft && landing_fsi::observe::history::AIRCRAFT_COLUMNS.contains(name) {
                continue;
            }
            // A peak at t = 0 is the start (a touchdown's impact, a parked
            // deck), not the response: said so, as `info` does.
            println!(
                "  peak {name:<24} {value:>12.5} at t = {} s{}",
                landing_fsi::observe::time_of(*t, config.time.step),
                if *t == 0.0 {
                    " (the initial state)"
                } else {
                    ""
                }
            );
        }
        if !args.no_archive {
            println!("archive: {}", args.output.display());
        }
    }
    Ok(exit_code(&end, dt, "the archive and history hold"))
}

/// The exit code of a run's end, with its message on stderr.
pub(crate) fn exit_code(end: &RunEnd, dt: f64, kept: &str) -> ExitCode {
    match end {
        RunEnd::Completed { .. } => ExitCode::SUCCESS,
        RunEnd::Interrupted { steps } => {
            eprintln!(
                "interrupted at step {steps} (t = {} s): {kept} every step done",
                time_text(*steps as u64, dt)
            );
            ExitCode::from(EXIT_INTERRUPTED)
        }
        end @ RunEnd::Diverged { .. } => {
            eprintln!("error: the run {}", end.describe(dt));
            ExitCode::from(EXIT_DIVERGED)
        }
    }
}

/// A progress bar on stderr that appears only once a run has taken a
/// second, and never when stderr is not a terminal or under `--quiet`.
pub(crate) struct Progress {
    bar: ProgressBar,
    dt: f64,
    start: Instant,
    shown: bool,
    enabled: bool,
}

impl Progress {
    pub(crate) fn new(steps: usize, dt: f64, quiet: bool) -> Progress {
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

impl Progress {
    fn at(&mut self, step: usize) {
        if !self.enabled {
            return;
        }
        if !self.shown && self.start.elapsed() > Duration::from_secs(1) {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
            self.shown = true;
        }
        self.bar.set_position(step as u64);
        if self.shown {
            self.bar.set_message(time_text(step as u64, self.dt));
        }
    }
}

impl Observer for Progress {
    fn observe(&mut self, frame: &Frame<'_>) -> anyhow::Result<()> {
        self.at(frame.obs.step);
        Ok(())
    }
    fn finish(&mut self, _end: &RunEnd) -> anyhow::Result<()> {
        self.bar.finish_and_clear();
        Ok(())
    }
}

impl PlateObserver for Progress {
    fn observe(&mut self, frame: &PlateFrame<'_>) -> anyhow::Result<()> {
        self.at(frame.obs.step);
        Ok(())
    }
    fn finish(&mut self, _end: &RunEnd) -> anyhow::Result<()> {
        self.bar.finish_and_clear();
        Ok(())
    }
}
