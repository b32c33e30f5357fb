//! Observation: what each step of a run shows and who receives it.
//!
//! [`observation`] holds the quantities of one step, [`line`] derives them
//! from the stepper's state for the beam on a line of boundary elements,
//! [`design`] the bending moments, shear forces and accelerations with
//! their envelopes; [`frame`] is the protocol every sink implements
//! (archive, CSV, tests), [`history`] the headline histories, [`times`]
//! how times print; [`run`] is the run loop that feeds them.

pub mod design;
pub mod frame;
pub(crate) mod gear;
pub mod history;
pub mod line;
pub mod observation;
pub mod plate;
pub mod run;
pub mod times;
pub(crate) mod work;

pub use frame::{Discard, Fanout, Frame, Observer, RunEnd};
pub use history::{
    headline, headline_of, CsvHistory, History, Peaks, HISTORY_COLUMNS, HISTORY_LEN,
};
pub use observation::{ContactChange, ContactEvent, Energy, GearObservation, Observation, Scales};
pub use times::{step_decimals, time_of, time_text};
