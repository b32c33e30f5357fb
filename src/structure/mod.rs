//! What floats and what lands: the beams' dry free–free modes
//! ([`beam_modes`]), the structure's modal mass, stiffness and loads with
//! the gear coupling ([`modal`]), the gear units and their contact law
//! ([`gear`]), the aircraft's prescribed horizontal motion ([`motion`]);
//! a free plate's dry modes ([`plate_modes`]) and the infinite plate's
//! static references they are checked against ([`plate_static`]).

pub mod beam_modes;
pub mod floating;
pub mod gear;
pub mod modal;
pub mod motion;
pub mod parked;
pub mod plate_modes;
pub mod plate_static;
pub mod sampling;
