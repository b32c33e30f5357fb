//! The floating platform's dry modes, whichever it is: a beam's (2-D, per
//! unit width) or a plate's (3-D). What the gear rows, the structure and
//! the observers ask of it is here; each basis is its own module.

use crate::structure::beam_modes::BeamModes;
use crate::structure::plate_modes::PlateModes;

/// The floating platform's dry modes: a beam's (2-D, per unit width) or a
/// plate's (3-D).
#[derive(Debug, Clone)]
pub enum Floating {
    /// Φ_m(X), X from the beam's centre.
    Beam(BeamModes),
    /// Φ_m(X, Y), from the plate's centre.
    Plate(PlateModes),
}

impl Floating {
    /// Number of modes M_f.
    pub fn len(&self) -> usize {
        match self {
            Floating::Beam(b) => b.len(),
            Floating::Plate(p) => p.len(),
        }
    }

    /// Whether there are none (never).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Dry circular frequencies (rad/s), rigid modes (0) first.
    pub fn omega(&self) -> &[f64] {
        match self {
            Floating::Beam(b) => b.omega(),
            Floating::Plate(p) => p.omega(),
        }
    }

    /// The beam's modes (the 2-D model's paths: its water, its outputs).
    pub fn beam(&self) -> Option<&BeamModes> {
        match self {
            Floating::Beam(b) => Some(b),
            Floating::Plate(_) => None,
        }
    }

    /// The plate's modes.
    pub fn plate(&self) -> Option<&PlateModes> {
        match self {
            Floating::Plate(p) => Some(p),
            Floating::Beam(_) => None,
        }
    }
}
