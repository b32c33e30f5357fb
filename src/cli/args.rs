//! The command line: its commands, arguments and help (clap).

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

pub(crate) const EXAMPLES: &str = "\
Examples:
  landing-fsi run                                  # the paper's §7.2 landing -> landing.mcap
  landing-fsi run examples/paper-7.2.json -o paper.mcap --history paper.csv
  landing-fsi run my-case.json --every 10 --no-free-surface -o light.mcap
  landing-fsi info paper.mcap                      # build, config, topics, how it ended
  landing-fsi reproduce paper.mcap -o again.mcap   # re-run from the archived config
  landing-fsi diff paper.mcap again.mcap --rtol 1e-9  # where, when, by how much two runs differ
  landing-fsi diff new-build.mcap old-build.mcap --roundoff  # two builds: equal to round-off?
  landing-fsi verify paper.mcap                    # check every byte: CRCs, indexes, schemas
  landing-fsi sweep examples/sweep-gear-damping.json -o sweeps/damping
  landing-fsi check examples/car-running-7.1.json  # what a config implies
  landing-fsi config > my-case.json                # start a new case from the default";

/// Aircraft landing on a floating airport (Jin & Xing 2007): elastic
/// landing beam, elastic floating beam, boundary-element water.
#[derive(Parser)]
#[command(name = "landing-fsi", version, about, after_help = EXAMPLES)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub(crate) command: Command,
}

#[derive(Subcommand)]
pub(crate) enum Command {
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
    /// The response amplitude operator of a run in regular waves: the first
    /// harmonic of the deck's deflection over the last 3 whole periods,
    /// over the wave amplitude, at every output point and element centre.
    /// Exit 0 settled, 1 not settled (the harmonic still moved by more than
    /// 1 % over the 3 periods before), 2 no RAO in this file.
    Rao {
        /// The archive of a run with `waves.kind = "regular"`.
        archive: PathBuf,
        /// Print the RAO as JSON.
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
pub(crate) struct RunArgs {
    /// Configuration file (JSON); default: the paper's §7.2 case.
    pub(crate) config: Option<PathBuf>,
    /// Archive every N-th step only (t = 0 always).
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub(crate) every: u64,
    /// Per-step topics to archive, comma-separated (default: all), e.g.
    /// `gear,loads,energy`. /mesh and /summary are always written.
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    pub(crate) topics: Option<Vec<String>>,
    /// Leave out /free_surface (most of an archive's size).
    #[arg(long)]
    pub(crate) no_free_surface: bool,
    #[command(flatten)]
    pub(crate) output: OutputArgs,
}

#[derive(Args)]
pub(crate) struct DiffArgs {
    /// The first archive (A).
    pub(crate) a: PathBuf,
    /// The second archive (B), the reference: relative differences are on its values.
    pub(crate) b: PathBuf,
    /// Relative tolerance: values differ when |a − b| > atol + rtol·|b| +
    /// peak_rtol·peak (default 0: exact).
    #[arg(long, value_name = "X", default_value_t = 0.0, value_parser = tolerance_value)]
    pub(crate) rtol: f64,
    /// Absolute tolerance (default 0: exact).
    #[arg(long, value_name = "X", default_value_t = 0.0, value_parser = tolerance_value)]
    pub(crate) atol: f64,
    /// Tolerance on the field's peak: the peak is the largest |b| of the
    /// field (a path without its trailing indices, e.g. `/pressure.total`)
    /// over the messages compared (default 0; with --roundoff 1e-9).
    #[arg(long, value_name = "X", value_parser = tolerance_value)]
    pub(crate) peak_rtol: Option<f64>,
    /// A topic's own tolerance, TOPIC=RTOL or TOPIC=RTOL:ATOL (without ATOL
    /// the topic keeps --atol; its peak tolerance is kept); repeatable,
    /// e.g. `--tol /free_surface=1e-9`.
    #[arg(long = "tol", value_name = "TOPIC=RTOL[:ATOL]")]
    pub(crate) tol: Vec<String>,
    /// A topic's own tolerance on the field's peak, TOPIC=PEAK_RTOL (its
    /// rtol and atol are kept); repeatable, e.g. `--peak-tol /gear=1e-6`.
    #[arg(long = "peak-tol", value_name = "TOPIC=PEAK_RTOL")]
    pub(crate) peak_tol: Vec<String>,
    /// Compare two builds of the solver: --peak-rtol 1e-9 on every topic
    /// (the fast and dense water operators agree to 1e-9 of each peak);
    /// the flags given beside it win for what they set.
    #[arg(long)]
    pub(crate) roundoff: bool,
    /// Compare only these topics, comma-separated, e.g. `gear,loads,summary`.
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    pub(crate) topics: Option<Vec<String>>,
    /// Print the report as JSON.
    #[arg(long)]
    pub(crate) json: bool,
}

pub(crate) fn tolerance_value(s: &str) -> Result<f64, String> {
    landing_fsi::tools::diff::parse_tolerance_value(s)
}

#[derive(Args)]
pub(crate) struct OutputArgs {
    /// The run archive to write (MCAP).
    #[arg(short, long, value_name = "FILE", default_value = "landing.mcap")]
    pub(crate) output: PathBuf,
    /// Overwrite the archive and the --history file if they exist
    /// (default: refuse, keeping them).
    #[arg(long)]
    pub(crate) force: bool,
    /// Write no archive.
    #[arg(long)]
    pub(crate) no_archive: bool,
    /// Also write the headline histories (paper scales) to this CSV file.
    #[arg(long, value_name = "FILE")]
    pub(crate) history: Option<PathBuf>,
    /// No progress bar and no summary.
    #[arg(long, short)]
    pub(crate) quiet: bool,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, value_name = "N")]
    pub(crate) threads: Option<usize>,
}
