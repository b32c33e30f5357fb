//! `landing-fsi run` of a floating plate: the 3-D model stepped to its
//! end, its headline history written as CSV (the 3-D archive is still to
//! come), with the progress bar, Ctrl-C and the run's last lines.

use crate::cli::args::OutputArgs;
use crate::cli::input::Failure;
use crate::cli::run::{exit_code, Progress};
use anyhow::Context;
use landing_fsi::observe::plate::plate_scales;
use landing_fsi::observe::plate::{
    PlateCsvHistory, PlateFanout, PlateFrame, PlateObserver, PlateSimulation,
};
use landing_fsi::observe::{time_of, ContactChange, HISTORY_COLUMNS, HISTORY_LEN};
use landing_fsi::time::plate_model::PlateModel;
use landing_fsi::Config;
use std::io::BufWriter;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;

/// The largest magnitude of each headline column after t and X, and when.
#[derive(Default)]
struct PlatePeaks {
    peaks: Vec<(f64, f64)>,
    scales: Option<(landing_fsi::observe::Scales, f64, f64)>,
    /// Every unit's touchdowns and lift-offs: (unit, what, when in s).
    events: Vec<(usize, ContactChange, f64)>,
}

impl PlateObserver for PlatePeaks {
    fn observe(&mut self, frame: &PlateFrame<'_>) -> anyhow::Result<()> {
        let c = &frame.model.config;
        let (s, b, g) = *self.scales.get_or_insert_with(|| {
            (
                plate_scales(c),
                c.floating_plate.as_ref().expect("a plate").breadth,
                c.gravity,
            )
        });
        let row: [f64; HISTORY_LEN] = frame.obs.headline(s, b, g);
        self.events.extend(
            frame
                .obs
                .events
                .iter()
                .map(|e| (e.unit, e.kind, e.t_crossing)),
        );
        if self.peaks.is_empty() {
            self.peaks = vec![(0.0, 0.0); HISTORY_LEN - 2];
        }
        for (p, &v) in self.peaks.iter_mut().zip(&row[2..]) {
            if v.abs() > p.0.abs() {
                *p = (v, row[0]);
            }
        }
        Ok(())
    }
}

/// Run a plate's configuration (validated, not yet resolved).
pub(crate) fn simulate_plate(
    config: &Config,
    args: &OutputArgs,
    stop: &AtomicBool,
) -> Result<ExitCode, Failure> {
    let model = PlateModel::new(config).map_err(|e| Failure::Input(format!("error: {e}")))?;
    let dt = config.time.step;
    let mut csv = match &args.history {
        Some(p) => Some(PlateCsvHistory::new(
            BufWriter::new(
                std::fs::File::create(p).with_context(|| format!("creating {}", p.display()))?,
            ),
            dt,
        )),
        None => None,
    };
    let mut progress = Progress::new(model.steps(), dt, args.quiet);
    let mut peaks = PlatePeaks::default();
    let mut sinks: Vec<&mut dyn PlateObserver> = vec![&mut progress, &mut peaks];
    if let Some(c) = csv.as_mut() {
        sinks.push(c);
    }
    let mut sim = PlateSimulation::new(&model);
    let end = rayon::scope(|_| sim.run(&mut PlateFanout(sinks), stop))?;
    if !args.quiet {
        println!("{}", end.describe(dt));
        for (name, (value, t)) in HISTORY_COLUMNS[2..].iter().zip(&peaks.peaks) {
            println!(
                "  peak {name:<24} {value:>12.5} at t = {} s{}",
                time_of(*t, dt),
                if *t == 0.0 {
                    " (the initial state)"
                } else {
                    ""
                }
            );
        }
        let units = config.gear.units();
        for &(u, kind, t) in &peaks.events {
            let what = match kind {
                ContactChange::Touchdown => "touches down",
                ContactChange::LiftOff => "lifts off",
            };
            println!("  {:?} {what} at t = {t:.4} s", units[u].name);
        }
        if let Some(h) = &args.history {
            println!("history: {}", h.display());
        }
    }
    Ok(exit_code(&end, dt, "the history holds"))
}
