//! The platform as a plate (issue 26): a rectangular Kirchhoff plate with
//! free edges in place of the floating beam, its fields, and its water's
//! margin. Its rules are in [`crate::config::plate_rules`], its dry modes
//! [`crate::structure::plate_modes`]'s, its run
//! [`crate::time::plate_model`]'s.

use serde::{Deserialize, Serialize};
use std::fmt;

/// The floating plate, centred on X = Y = 0, its length along X (the
/// aircraft's direction of travel) and its breadth along Y.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FloatingPlate {
    /// Length along X (m).
    pub length: f64,
    /// Breadth along Y (m).
    pub breadth: f64,
    /// Thickness h (m).
    pub thickness: f64,
    /// Draft d (m).
    pub draft: f64,
    /// Bending stiffness D = E h³ / 12(1 − ν²) (N m).
    pub bending_stiffness: f64,
    /// Poisson's ratio ν (dimensionless).
    pub poisson_ratio: f64,
    /// Mass per area m_p (kg/m²); must equal ρ d.
    pub mass_per_area: f64,
    /// The Ritz basis: free–free beam functions per direction.
    pub modes: PlateModeCount,
}

/// How many free–free beam functions the plate's Ritz basis takes along
/// each side (each including its heave and pitch): every product is a
/// trial function, and all `x · y` Ritz modes are kept.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(
    untagged,
    expecting = "a count, or an object {\"x\": count, \"y\": count}"
)]
pub enum PlateModeCount {
    /// Along the longer side; the shorter side takes the count scaled by
    /// the aspect ratio, rounded, and at least 3.
    Count(usize),
    /// Along X and along Y.
    PerDirection(FunctionCounts),
}

/// Beam functions along X and along Y.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FunctionCounts {
    /// Functions along X (the length).
    pub x: usize,
    /// Functions along Y (the breadth).
    pub y: usize,
}

/// Most functions along one side: 60 × 60 products make four symmetric
/// eigenproblems of 900, about a second.
pub const MAX_FUNCTIONS: usize = 60;

impl FloatingPlate {
    /// Functions along X and along Y.
    pub fn counts(&self) -> (usize, usize) {
        match self.modes {
            PlateModeCount::PerDirection(FunctionCounts { x, y }) => (x, y),
            PlateModeCount::Count(n) => {
                let short = |long: f64, short: f64| {
                    ((n as f64 * short / long).round() as usize).clamp(3, n.max(3))
                };
                if self.length >= self.breadth {
                    (n, short(self.length, self.breadth))
                } else {
                    (short(self.breadth, self.length), n)
                }
            }
        }
    }

    /// The ratio that makes the hydrostatic stiffness ρg and the plate's
    /// bending balance: ℓ = (D/ρg)^¼ (m), the length over which a load
    /// spreads.
    pub fn characteristic_length(&self, density: f64, gravity: f64) -> f64 {
        (self.bending_stiffness / (density * gravity)).powf(0.25)
    }
}

/// Free surface beyond a plate's edges (m): the same all round, or along
/// X (beyond each end) and along Y (beyond each side). Read from a number
/// or an object only (not an array, which serde would take for the pair).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Margin {
    /// Beyond every edge.
    Uniform(f64),
    /// Beyond the ends and beyond the sides.
    PerDirection(MarginXY),
}

/// A margin along X and along Y.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarginXY {
    /// Beyond each end (m).
    pub x: f64,
    /// Beyond each side (m).
    pub y: f64,
}

impl<'de> Deserialize<'de> for Margin {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Margin;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a length, or an object {\"x\": length, \"y\": length}")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Margin, E> {
                Ok(Margin::Uniform(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Margin, E> {
                Ok(Margin::Uniform(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Margin, E> {
                Ok(Margin::Uniform(v as f64))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<Margin, A::Error> {
                MarginXY::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(Margin::PerDirection)
            }
        }
        d.deserialize_any(V)
    }
}

impl Margin {
    /// (beyond each end, beyond each side) (m).
    pub fn xy(&self) -> (f64, f64) {
        match *self {
            Margin::Uniform(m) => (m, m),
            Margin::PerDirection(MarginXY { x, y }) => (x, y),
        }
    }
}
