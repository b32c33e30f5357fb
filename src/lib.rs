//! # landing-fsi
//!
//! An aircraft landing on a floating airport: the coupled landing beam –
//! floating beam – water model of Jin & Xing (2007), *J. Sound Vib.* 303,
//! 371–390. Both beams move in their dry free–free modes, the water is a
//! constant-element boundary-element model with a linear free surface on
//! infinitely deep water (or, opt-in, over a flat bed), and everything is
//! stepped with Newmark's scheme (or, opt-in, generalized-α).
//!
//! ```no_run
//! use landing_fsi::{Config, Model, Simulation, observe::history::History};
//! use std::sync::atomic::AtomicBool;
//! let model = Model::new(&Config::paper())?;
//! let mut history = History::default();
//! let end = Simulation::new(&model).run(&mut history, &AtomicBool::new(false))?;
//! println!("{end}: peak F_i/F_0 {:?}", history.series("fi_over_f0").iter().cloned().fold(0.0, f64::min));
//! # Ok::<(), anyhow::Error>(())
//! ```
//!
//! The modules are the layers of the model, each importing only from those
//! above it in this list (docs/architecture.md; `tests/layers.rs` holds
//! them to it):
//!
//! 1. [`config`]: the configuration as data, its parsing and its rules;
//! 2. [`numerics`]: linear algebra, Toeplitz matrices, spectra;
//! 3. [`structure`]: what floats and what lands, in modes; the gear; the motion;
//! 4. [`water`]: the boundary, its kernels and operators, the absorbing zone;
//! 5. [`plan`]: the defaults that follow from the physics, resolved;
//! 6. [`time`]: the time scheme, what is fixed for a run, the coupled step;
//! 7. [`observe`]: what each step shows, and the run loop that shows it;
//! 8. [`archive`]: the MCAP run archive, written and read;
//! 9. [`tools`]: check, diff, sweep.
//!
//! The command line (`src/main.rs`, `src/cli/`) is a thin layer over these.

pub mod archive;
pub mod config;
pub mod numerics;
pub mod observe;
pub mod plan;
pub mod structure;
pub mod time;
pub mod tools;
pub mod water;

pub use config::Config;
pub use observe::run::Simulation;
pub use observe::{Frame, Observer, RunEnd};
pub use time::model::{Model, ModelError};
