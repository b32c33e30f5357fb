//! `landing-fsi rao`: the response amplitude operator of a regular-wave run.

use crate::cli::input::Failure;
use landing_fsi::tools::rao::{rao as compute, Rao, RaoError};
use std::path::Path;
use std::process::ExitCode;

/// Print the RAO of the archive; exit 0 when the response has settled, 1
/// when it has not (the figures are printed all the same), 2 when the file
/// or its run cannot give one.
pub(crate) fn rao(archive: &Path, json: bool) -> Result<ExitCode, Failure> {
    let r = compute(archive).map_err(|e| match e {
        RaoError::Archive(e) => Failure::Input(format!("error: {e}")),
        RaoError::Unsuitable(why) => Failure::Input(format!("error: {}: {why}", archive.display())),
    })?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&r).expect("the RAO serialises")
        );
    } else {
        print(&r);
    }
    Ok(if r.settled {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn print(r: &Rao) {
    println!(
        "regular waves: T = {:.4} s, λ = {:.3} m, a = {} m; first harmonic of W over t = {:.3}–{:.3} s ({} periods)",
        r.period, r.wavelength, r.amplitude, r.window.0, r.window.1, r.periods
    );
    println!(
        "{}: the harmonic moved {:.2} % of its largest amplitude from the {} periods before",
        if r.settled {
            "settled"
        } else {
            "NOT SETTLED (run longer)"
        },
        100.0 * r.change,
        r.periods
    );
    println!("{:>12}  {:>10}  {:>10}", "X (m)", "|W|/a", "phase (°)");
    for p in &r.points {
        println!(
            "{:>12.3}  {:>10.5}  {:>10.2}",
            p.x, p.amplitude, p.phase_deg
        );
    }
    let (lo, hi) = r
        .centres
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
            (lo.min(p.amplitude), hi.max(p.amplitude))
        });
    println!(
        "over the {} element centres: |W|/a from {lo:.5} to {hi:.5} (--json lists them)",
        r.centres.len()
    );
}
