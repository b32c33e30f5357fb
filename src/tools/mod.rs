//! What is done with configurations and archives: [`check`] (what a
//! configuration implies, [`plate_check`] for a plate's, with [`critical_speeds`]: the motion against the
//! water's critical speeds), [`diff`] (where and by how much two runs
//! differ), [`sweep`] (parameter sweeps), [`sweep_index`] (what their
//! index reports of each case) and [`sweep_bands`] (the bands of its
//! spectral estimates, from each case's configuration).

pub mod check;
pub mod critical_speeds;
pub mod diff;
pub mod plate_check;
pub mod plausibility;
pub mod rao;
pub mod sweep;
pub mod sweep_bands;
pub mod sweep_index;
pub mod warning;
pub mod wave_report;
pub mod zone_reflection;
