//! `landing-fsi`: the command line over the library. Parsing, files and
//! terminal output live here; the physics lives in the library.

mod cli;

use clap::Parser;
use std::process::ExitCode;

use cli::args::{Cli, Command};
use cli::check::check;
use cli::compare::{diff, verify};
use cli::info::info;
use cli::input::{load, schema_path, Failure, EXIT_INPUT};
use cli::rao::rao;
use cli::run::{reproduce, run};
use cli::sweep::{run_sweep, sweep_headline, sweep_index_from, sweep_plan};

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
        Command::Rao { archive, json } => rao(&archive, json),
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
                let dir = output.unwrap_or_else(|| landing_fsi::tools::sweep::default_dir(&sweep));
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
            let text = serde_json::to_string_pretty(&landing_fsi::plan::written(&c))
                .expect("config serialises");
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
