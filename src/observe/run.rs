//! A run: the stepper's state with what each step shows, fed to observers
//! until the end, an interruption or a divergence.

use crate::observe::frame::{Frame, Observer, RunEnd};
use crate::observe::line::LineObservation;
use crate::observe::observation::{Observation, Scales};
use crate::time::model::Model;
use crate::time::stepper::Stepper;
use crate::water::WaterState;
use nalgebra::DVector;
use std::sync::atomic::{AtomicBool, Ordering};

/// A run of a [`Model`]: its state, stepped, and the observation of the
/// current step.
pub struct Simulation<'m> {
    stepper: Stepper<'m>,
    running: LineObservation,
    obs: Observation,
    scales: Scales,
    /// w(0) of the landing beam at t = 0 (m): a climb-out's height is
    /// measured from it.
    start_height: f64,
}

impl<'m> Simulation<'m> {
    /// The state at t = 0 (eq. 14–16 with the initial accelerations of D2),
    /// observed.
    pub fn new(model: &'m Model) -> Simulation<'m> {
        let stepper = Stepper::new(model);
        let (running, obs) = LineObservation::start(&stepper);
        Simulation {
            stepper,
            running,
            start_height: obs.landing_z,
            obs,
            scales: Scales::of(&model.config),
        }
    }

    /// Current step number.
    pub fn step_number(&self) -> usize {
        self.stepper.step_number()
    }

    /// Observation of the current state.
    pub fn observation(&self) -> &Observation {
        &self.obs
    }

    /// Water potentials of the current state.
    pub fn water_state(&self) -> &WaterState {
        self.stepper.water_state()
    }

    /// Modal displacement x = [q; Q].
    pub fn modal(&self) -> &DVector<f64> {
        self.stepper.modal()
    }

    /// The state as the stepper holds it.
    pub fn stepper(&self) -> &Stepper<'m> {
        &self.stepper
    }

    /// The frame observers see for the current state.
    pub fn frame(&self) -> Frame<'_> {
        let model = self.stepper.model();
        Frame {
            obs: &self.obs,
            water: self.stepper.water_state(),
            mesh: model.mesh(),
            scales: self.scales,
            gravity: model.config.gravity,
            design: &model.design,
        }
    }

    /// Advance one step and observe it. On a non-finite state (or a gear
    /// contact set that cannot be made consistent) the step is not taken
    /// and the cause is returned.
    pub fn advance(&mut self) -> Result<(), String> {
        self.stepper.advance()?;
        self.running.update(&self.stepper, &mut self.obs);
        Ok(())
    }

    /// Whether a take-off has climbed out to its `start.climb_out_height`:
    /// every unit off the deck and the aircraft's centre that far above
    /// where it started.
    fn climbed_out(&self) -> bool {
        climbed_out(
            &self.stepper.model().config,
            &self.obs.gear.in_contact,
            self.obs.landing_z - self.start_height,
        )
    }

    /// Run to the configured end (or until `stop` is set), feeding
    /// `observer` the initial state and every step.
    ///
    /// The loop runs on a worker of the rayon pool, so each step's two
    /// mirror blocks are shared through the worker's own queue: the loop
    /// allocates nothing.
    pub fn run(
        &mut self,
        observer: &mut dyn Observer,
        stop: &AtomicBool,
    ) -> anyhow::Result<RunEnd> {
        rayon::scope(|_| self.run_here(observer, stop))
    }

    fn run_here(
        &mut self,
        observer: &mut dyn Observer,
        stop: &AtomicBool,
    ) -> anyhow::Result<RunEnd> {
        let total = self.stepper.model().steps();
        let end = step_loop(self, total, stop, |sim| observer.observe(&sim.frame()))?;
        observer.finish(&end)?;
        Ok(end)
    }
}

/// A run the loop below can drive: the 2-D [`Simulation`] and the plate's.
pub(crate) trait Stepping {
    /// Current step number.
    fn step_number(&self) -> usize;
    /// Advance one step and observe it; the cause if it cannot be taken.
    fn advance(&mut self) -> Result<(), String>;
    /// Why the state just solved cannot go on, if a gear unit bottomed.
    fn bottomed(&self) -> Option<String>;
    /// Whether a take-off has climbed out (the run ends there).
    fn climbed_out(&self) -> bool {
        false
    }
}

impl Stepping for Simulation<'_> {
    fn step_number(&self) -> usize {
        self.stepper.step_number()
    }
    fn advance(&mut self) -> Result<(), String> {
        Simulation::advance(self)
    }
    fn bottomed(&self) -> Option<String> {
        self.stepper.bottomed()
    }
    fn climbed_out(&self) -> bool {
        Simulation::climbed_out(self)
    }
}

/// Whether a take-off of `config` has climbed out: every unit off the deck
/// (`in_contact` all false) and the aircraft's centre `rise` m above where
/// it started, at least `start.climb_out_height` (never without one).
pub(crate) fn climbed_out(config: &crate::config::Config, in_contact: &[bool], rise: f64) -> bool {
    match config.start.as_ref().and_then(|s| s.climb_out_height) {
        Some(h) => in_contact.iter().all(|&c| !c) && rise >= h,
        None => false,
    }
}

/// Step `sim` to step `total` (or until `stop` is set, a step fails or a
/// unit bottoms, or it climbs out), calling `observe` on the initial state
/// (at step 0) and after every step taken; how it ended.
pub(crate) fn step_loop<S: Stepping>(
    sim: &mut S,
    total: usize,
    stop: &AtomicBool,
    mut observe: impl FnMut(&S) -> anyhow::Result<()>,
) -> anyhow::Result<RunEnd> {
    if sim.step_number() == 0 {
        observe(sim)?;
    }
    Ok(loop {
        let step = sim.step_number();
        if step >= total {
            break RunEnd::Completed { steps: step };
        }
        if stop.load(Ordering::Relaxed) {
            break RunEnd::Interrupted { steps: step };
        }
        if let Err(cause) = sim.advance() {
            break RunEnd::Diverged {
                step: step + 1,
                cause,
            };
        }
        // A bottomed unit ends the run at the step it bottoms (issue 29):
        // that step is not shown, as a diverged one is not.
        if let Some(cause) = sim.bottomed() {
            break RunEnd::Diverged {
                step: step + 1,
                cause,
            };
        }
        observe(sim)?;
        if sim.climbed_out() {
            break RunEnd::Completed { steps: step + 1 };
        }
    })
}
