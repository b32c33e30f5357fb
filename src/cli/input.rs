//! What every command shares: reading a configuration (its rules and
//! defaults resolved), the failures a command reports, and the exit codes.

use landing_fsi::Config;
use std::path::Path;

/// Exit codes: 0 success, 1 failure, 2 bad input, 3 diverged, 130 interrupted.
pub(crate) const EXIT_INPUT: u8 = 2;

pub(crate) const EXIT_DIVERGED: u8 = 3;

pub(crate) const EXIT_INTERRUPTED: u8 = 130;

/// The configuration schema's absolute path, for `$schema`: installed
/// beside the binary (`../share/landing-fsi/config.schema.json`) or in the
/// source tree it was built from; `None` where neither exists (a relative
/// path would resolve only from one folder).
pub(crate) fn schema_path() -> Option<String> {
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

pub(crate) enum Failure {
    /// Bad input: the message says which file, field, value and rule.
    Input(String),
    Other(anyhow::Error),
}

impl From<anyhow::Error> for Failure {
    fn from(e: anyhow::Error) -> Self {
        Failure::Other(e)
    }
}

pub(crate) fn load(path: Option<&Path>) -> Result<Config, Failure> {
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
    Config::from_json(&text)
        .and_then(landing_fsi::plan::resolve)
        .map_err(|errors| {
            let lines: Vec<String> = errors
                .0
                .iter()
                .map(|e| format!("error: {name}: {e}"))
                .collect();
            Failure::Input(lines.join("\n"))
        })
}

pub(crate) fn plural_errors(n: usize) -> String {
    if n == 1 {
        "an error".into()
    } else {
        format!("{n} errors")
    }
}
