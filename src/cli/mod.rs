//! The command line's modules: one per command group, over the library.

pub(crate) mod args;
pub(crate) mod check;
pub(crate) mod compare;
pub(crate) mod info;
pub(crate) mod input;
pub(crate) mod plate_run;
pub(crate) mod rao;
pub(crate) mod run;
pub(crate) mod sweep;
