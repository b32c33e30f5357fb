//! `landing-fsi sweep`: running a sweep, or its plan, index and headline
//! for a runner elsewhere.

use crate::cli::input::{plural_errors, Failure};
use anyhow::Context;
use std::path::Path;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

pub(crate) fn sweep_plan(sweep: &Path, dir: &Path) -> Result<ExitCode, Failure> {
    let plan = landing_fsi::tools::sweep::plan(sweep, dir)
        .map_err(|e| Failure::Input(format!("error: {e:#}")))?;
    println!(
        "{}",
        serde_json::to_string_pretty(&plan).expect("plan serialises")
    );
    Ok(ExitCode::SUCCESS)
}

pub(crate) fn sweep_headline(archive: &Path) -> Result<ExitCode, Failure> {
    let h = landing_fsi::tools::sweep::headline(archive)
        .map_err(|e| Failure::Input(format!("error: {e:#}")))?;
    println!(
        "{}",
        serde_json::to_string(&h).expect("a headline serialises")
    );
    Ok(ExitCode::SUCCESS)
}

pub(crate) fn sweep_index_from(
    sweep: &Path,
    dir: &Path,
    records: &Path,
) -> Result<ExitCode, Failure> {
    let input = |e: anyhow::Error| Failure::Input(format!("error: {e:#}"));
    let text = std::fs::read_to_string(records)
        .with_context(|| format!("cannot read {}", records.display()))
        .map_err(input)?;
    let records = serde_json::from_str(&text)
        .with_context(|| format!("{}", records.display()))
        .map_err(input)?;
    let index = landing_fsi::tools::sweep::index_from(sweep, dir, &records).map_err(input)?;
    Ok(print_index(dir, &index))
}

pub(crate) fn run_sweep(
    sweep: &Path,
    dir: &Path,
    jobs: Option<usize>,
    force: bool,
) -> Result<ExitCode, Failure> {
    // Every case checked before any runs: refused ones are named now (and
    // recorded as failed), not when their turn comes.
    if let Ok(checked) = landing_fsi::tools::sweep::validate(sweep) {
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
    let index = landing_fsi::tools::sweep::run(sweep, dir, jobs, force, &stop)
        .map_err(|e| Failure::Input(format!("error: {e:#}")))?;
    Ok(print_index(dir, &index))
}

/// One line per case and where the index is; exit 1 when a case failed.
pub(crate) fn print_index(dir: &Path, index: &[landing_fsi::tools::sweep::IndexEntry]) -> ExitCode {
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
