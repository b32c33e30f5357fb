//! What is done with configurations and archives: [`check`] (what a
//! configuration implies), [`diff`] (where and by how much two runs
//! differ), [`sweep`] (parameter sweeps and their index).

pub mod check;
pub mod diff;
pub mod plausibility;
pub mod sweep;
pub mod warning;
pub mod zone_reflection;
