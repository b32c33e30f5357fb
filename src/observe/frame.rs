//! The observer protocol: what observers see of a step ([`Frame`]), how
//! they receive it ([`Observer`]) and how a run ended ([`RunEnd`]).

use crate::observe::observation::{Observation, Scales};
use crate::observe::times::time_text;
use crate::structure::sampling::DesignBasis;
use crate::water::mesh::Mesh;
use crate::water::WaterState;
use std::fmt;

/// One step as observers see it.
pub struct Frame<'a> {
    /// Derived quantities.
    pub obs: &'a Observation,
    /// Potentials on every element.
    pub water: &'a WaterState,
    /// The boundary (element order of `water`).
    pub mesh: &'a Mesh,
    /// Reference scales.
    pub scales: Scales,
    /// g (m/s²), for η = −φ̇/g.
    pub gravity: f64,
    /// What turns the modal state into M, V and accelerations.
    pub design: &'a DesignBasis,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum RunEnd {
    /// Every step done.
    Completed {
        /// Steps taken.
        steps: usize,
    },
    /// Stopped on request (Ctrl-C) after `steps` steps.
    Interrupted {
        /// Steps taken.
        steps: usize,
    },
    /// The state became non-finite at `step`.
    Diverged {
        /// The step that failed (not observed).
        step: usize,
        /// Which quantity.
        cause: String,
    },
}

impl RunEnd {
    /// How the run ended with the time reached, from the step number to
    /// Δt's precision ([`time_text`]): `interrupted after 882 steps
    /// (t = 4.410 s)`, `diverged at step 12 (t = 0.060 s): …`.
    pub fn describe(&self, dt: f64) -> String {
        match self {
            RunEnd::Completed { steps } => {
                format!(
                    "completed ({steps} steps, t = {} s)",
                    time_text(*steps as u64, dt)
                )
            }
            RunEnd::Interrupted { steps } => format!(
                "interrupted after {steps} steps (t = {} s)",
                time_text(*steps as u64, dt)
            ),
            RunEnd::Diverged { step, cause } => format!(
                "diverged at step {step} (t = {} s): {cause}",
                time_text(*step as u64, dt)
            ),
        }
    }
}

impl fmt::Display for RunEnd {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunEnd::Completed { steps } => write!(f, "completed ({steps} steps)"),
            RunEnd::Interrupted { steps } => write!(f, "interrupted after {steps} steps"),
            RunEnd::Diverged { step, cause } => write!(f, "diverged at step {step}: {cause}"),
        }
    }
}

/// A sink for the steps of a run. Observers are `Send`: the run loop
/// executes on a worker thread of the solver's pool.
pub trait Observer: Send {
    /// Called for the initial state and after every step.
    fn observe(&mut self, frame: &Frame<'_>) -> anyhow::Result<()>;
    /// Called once when the run ends, however it ends.
    fn finish(&mut self, _end: &RunEnd) -> anyhow::Result<()> {
        Ok(())
    }
}

/// An observer that keeps nothing (a run for its timing or its end).
#[derive(Debug, Clone, Copy, Default)]
pub struct Discard;

impl Observer for Discard {
    fn observe(&mut self, _frame: &Frame<'_>) -> anyhow::Result<()> {
        Ok(())
    }
}

/// Several observers fed in order.
pub struct Fanout<'a>(pub Vec<&'a mut dyn Observer>);

impl Observer for Fanout<'_> {
    fn observe(&mut self, frame: &Frame<'_>) -> anyhow::Result<()> {
        self.0.iter_mut().try_for_each(|o| o.observe(frame))
    }
    fn finish(&mut self, end: &RunEnd) -> anyhow::Result<()> {
        self.0.iter_mut().try_for_each(|o| o.finish(end))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// How a run's end reads, with its time at the step's precision.
    #[test]
    fn a_run_end_says_how_and_when() {
        assert_eq!(
            RunEnd::Interrupted { steps: 505 }.describe(0.005),
            "interrupted after 505 steps (t = 2.525 s)"
        );
        assert_eq!(
            RunEnd::Diverged {
                step: 1699,
                cause: "x".into()
            }
            .describe(0.005),
            "diverged at step 1699 (t = 8.495 s): x"
        );
        assert_eq!(
            RunEnd::Completed { steps: 3 }.describe(0.0025),
            "completed (3 steps, t = 0.0075 s)"
        );
    }
}
