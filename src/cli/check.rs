//! `landing-fsi check`: what a configuration, or every case of a sweep
//! file, implies.

use crate::cli::input::{load, plural_errors, Failure};
use landing_fsi::tools::check::CheckReport;
use std::path::Path;
use std::process::ExitCode;

/// Whether the file at `path` is a sweep file (a JSON object with `base`).
pub(crate) fn is_sweep_file(path: &Path) -> bool {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|v| v.get("base").is_some())
}

/// `check` of a sweep file: every case expanded and validated, then each
/// case's report, its name on every line of it.
pub(crate) fn check_sweep(path: &Path, json: bool) -> Result<ExitCode, Failure> {
    let checked = landing_fsi::tools::sweep::validate(path)
        .map_err(|e| Failure::Input(format!("error: {e:#}")))?;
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

pub(crate) fn check(path: Option<&Path>, json: bool) -> Result<ExitCode, Failure> {
    if let Some(p) = path.filter(|p| is_sweep_file(p)) {
        return check_sweep(p, json);
    }
    let config = load(path)?;
    if config.is_plate() {
        print(
            &landing_fsi::tools::plate_check::PlateCheckReport::new(&config),
            json,
        );
    } else {
        print(&CheckReport::new(&config), json);
    }
    Ok(ExitCode::SUCCESS)
}

/// A report as JSON, or as its text.
fn print<R: serde::Serialize + std::fmt::Display>(report: &R, json: bool) {
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(report).expect("report serialises")
        );
    } else {
        println!("{report}");
    }
}
