//! What floats and what lands: the beams' dry free–free modes
//! ([`beam_modes`]), the structure's modal mass, stiffness and loads with
//! the gear coupling ([`modal`]), the gear units and their contact law
//! ([`gear`]), the aircraft's prescribed horizontal motion ([`motion`]).

pub mod beam_modes;
pub mod gear;
pub mod modal;
pub mod motion;
pub mod parked;
pub mod sampling;
