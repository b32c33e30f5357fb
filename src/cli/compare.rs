//! `landing-fsi verify` and `diff`.

use crate::cli::args::DiffArgs;
use crate::cli::input::Failure;
use landing_fsi::archive::ArchiveError;
use landing_fsi::observe::time_text;
use std::path::Path;
use std::process::ExitCode;

pub(crate) fn verify(archive: &Path, json: bool) -> ExitCode {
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

pub(crate) fn diff(args: DiffArgs) -> Result<ExitCode, Failure> {
    use landing_fsi::tools::diff::{parse_topic, DiffOptions, Tolerance, ROUNDOFF_PEAK_RTOL};
    let preset = if args.roundoff {
        ROUNDOFF_PEAK_RTOL
    } else {
        0.0
    };
    let mut options = DiffOptions {
        tolerance: Tolerance {
            rtol: args.rtol,
            atol: args.atol,
            peak_rtol: args.peak_rtol.unwrap_or(preset),
        },
        roundoff: args.roundoff,
        ..DiffOptions::default()
    };
    for spec in &args.tol {
        options
            .set_topic_tolerance(spec)
            .map_err(|e| Failure::Input(format!("error: --tol {e}")))?;
    }
    for spec in &args.peak_tol {
        options
            .set_topic_peak_tolerance(spec)
            .map_err(|e| Failure::Input(format!("error: --peak-tol {e}")))?;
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
    let report =
        landing_fsi::tools::diff::diff(&args.a, &args.b, &options).map_err(|e| match e {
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
pub(crate) fn truncated_for_diff(path: &Path) -> String {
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
