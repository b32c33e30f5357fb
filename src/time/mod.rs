//! Time: the scheme as a value ([`scheme`]: Newmark's and generalized-α's
//! weights), everything fixed for a run ([`model`]) and the coupled step
//! written once over the structure's modal matrices and the water's
//! [`crate::water::Hydrodynamics`] interface ([`stepper`]).

pub mod coupled;
pub mod model;
pub mod plate_model;
pub mod scheme;
pub mod stepper;
