//! The aircraft parked on a rigid deck: what each gear unit carries and how
//! far it is compressed, and where each unit starts against the deck. The
//! plausibility rules (`plan`) and `check` read these.

use crate::config::Config;

/// One gear unit of the parked aircraft.
#[derive(Debug, Clone, PartialEq)]
pub struct ParkedUnit {
    /// Share of the weight it carries, by the lever rule about the landing
    /// beam's middle where that is statically determinate (one unit, or two
    /// at different places); None otherwise.
    pub share: Option<f64>,
    /// Its static stroke share × weight / K (m), where the share is known
    /// and K > 0.
    pub stroke: Option<f64>,
    /// Its free length l_K (m).
    pub free_length: f64,
    /// Height of its lower end above the deck at t = 0 (m; < 0: inside it).
    pub initial_gap: f64,
}

/// The weight per unit width the gear carries when parked (N/m): the
/// landing beam's, with no lift (no speed).
pub fn parked_weight(c: &Config) -> f64 {
    c.landing_beam.mass_per_length * c.landing_beam.length * c.gravity
}

/// Every unit of `c`'s gear, parked.
pub fn parked_units(c: &Config) -> Vec<ParkedUnit> {
    let units = c.gear.units();
    let weight = parked_weight(c);
    let gap0 = c.touchdown.z - 0.5 * c.deck_thickness();
    units
        .iter()
        .enumerate()
        .map(|(i, u)| {
            let share = match units.len() {
                1 => Some(1.0),
                2 if units[0].position != units[1].position => {
                    let other = units[1 - i].position;
                    Some(other / (other - u.position))
                }
                _ => None,
            };
            ParkedUnit {
                share,
                stroke: share
                    .filter(|_| u.stiffness > 0.0)
                    .map(|s| s * weight / u.stiffness),
                free_length: u.free_length,
                initial_gap: gap0 + c.touchdown.pitch * u.position - u.free_length,
            }
        })
        .collect()
}
