//! Where a value sits: its position on the beam or free surface in metres,
//! from `/mesh`, or its name in `/summary`.

use crate::tools::diff::report::Position;
use serde_json::Value;

/// What the entry of a /summary list holding `field` is: the headline
/// series of `/summary.peaks[i]` (HISTORY_COLUMNS after `t` and
/// `x_contact`, the order every format version writes, later versions
/// appending), or the beam, quantity and kind of `/summary.design_extremes[i]`
/// (floating then landing, each quantity's max then min).
pub(super) fn summary_entry(field: &str) -> Option<String> {
    let index = |rest: &str| -> Option<usize> { rest[..rest.find(']')?].parse().ok() };
    if let Some(rest) = field.strip_prefix("/summary.peaks[") {
        let i = index(rest)?;
        return crate::observe::HISTORY_COLUMNS
            .get(2 + i)
            .map(|s| s.to_string());
    }
    // Every archived step fills all of them (both beams have positions).
    use crate::observe::design::{EXTREME_BEAMS, EXTREME_KINDS, QUANTITIES};
    let i = index(field.strip_prefix("/summary.design_extremes[")?)?;
    let per_beam = QUANTITIES.len() * EXTREME_KINDS.len();
    let beam = EXTREME_BEAMS.get(i / per_beam)?;
    let quantity = QUANTITIES[(i % per_beam) / EXTREME_KINDS.len()].0;
    let kind = EXTREME_KINDS[i % EXTREME_KINDS.len()];
    Some(format!("{beam} {quantity} {kind}"))
}

/// Coordinates of the values of the beam and free-surface arrays, from
/// `/mesh`: element centres of the interface (the order of `/pressure`
/// and the floating beam's centre arrays) and of the free surface (the
/// order of `/free_surface`), and the output points of both beams.
pub(super) struct Positions {
    pub(super) interface: Vec<f64>,
    pub(super) free_surface: Vec<f64>,
    pub(super) floating_points: Vec<f64>,
    pub(super) landing_points: Vec<f64>,
    /// Gear unit names, /mesh `gear_units` order (format 2 on).
    pub(super) units: Vec<String>,
}

impl Positions {
    pub(super) fn from_mesh(mesh: &Value) -> Positions {
        let numbers = |k: &str| -> Vec<f64> {
            mesh[k]
                .as_array()
                .map(|a| a.iter().map(|v| v.as_f64().unwrap_or(f64::NAN)).collect())
                .unwrap_or_default()
        };
        let (sx, ex) = (numbers("start_x"), numbers("end_x"));
        let centres = |k: &str| -> Vec<f64> {
            mesh[k]
                .as_array()
                .map(|a| {
                    a.iter()
                        .map(|i| {
                            let i = i.as_u64().unwrap_or(u64::MAX) as usize;
                            match (sx.get(i), ex.get(i)) {
                                (Some(a), Some(b)) => 0.5 * (a + b),
                                _ => f64::NAN,
                            }
                        })
                        .collect()
                })
                .unwrap_or_default()
        };
        Positions {
            interface: centres("interface"),
            free_surface: centres("free_surface"),
            floating_points: numbers("floating_points"),
            landing_points: numbers("landing_points"),
            units: mesh["gear_units"]
                .as_array()
                .map(|a| {
                    a.iter()
                        .map(|u| u["name"].as_str().unwrap_or("?").to_string())
                        .collect()
                })
                .unwrap_or_default(),
        }
    }

    /// The gear unit the value at `field` belongs to, by name: the `i`-th
    /// of a per-unit array of /gear (`/gear.unit_force[1]`) or of a list
    /// of units (`/summary.gear_units[1].peak_force`,
    /// `/summary.gear_unit_envelopes[1].moment.max`, `/mesh.gear_units[1]…`).
    pub(super) fn unit_of(&self, field: &str) -> Option<String> {
        let index = |rest: &str| -> Option<usize> {
            let rest = rest.strip_prefix('[')?;
            rest[..rest.find(']')?].parse().ok()
        };
        let i = if let Some(rest) = field.strip_prefix("/gear.unit_") {
            let (_, idx) = rest.split_once('[')?;
            index(&format!("[{idx}"))?
        } else {
            [
                "/summary.gear_units",
                "/summary.gear_unit_envelopes",
                "/mesh.gear_units",
            ]
            .iter()
            .find_map(|p| index(field.strip_prefix(p)?))?
        };
        self.units.get(i).cloned()
    }

    /// The position of the value at `field`, e.g. `/pressure.total[12]`.
    pub(super) fn of(&self, field: &str) -> Option<Position> {
        let (name, index) = field.strip_suffix(']')?.rsplit_once('[')?;
        let i: usize = index.parse().ok()?;
        let (axis, along) = match name {
            "/floating_beam.w_points" | "/floating_beam.w_dot_points" => {
                ("X", &self.floating_points)
            }
            "/floating_beam.w_ddot_points"
            | "/floating_beam.moment_points"
            | "/floating_beam.shear_points" => ("X", &self.floating_points),
            "/floating_beam.w_centres"
            | "/floating_beam.w_dot_centres"
            | "/floating_beam.w_ddot_centres"
            | "/floating_beam.moment_centres"
            | "/floating_beam.shear_centres"
            | "/pressure.hydrodynamic"
            | "/pressure.hydrostatic"
            | "/pressure.total" => ("X", &self.interface),
            "/free_surface.phi" | "/free_surface.phi_dot" | "/free_surface.eta" => {
                ("X", &self.free_surface)
            }
            "/landing_beam.w"
            | "/landing_beam.w_dot"
            | "/landing_beam.w_ddot"
            | "/landing_beam.moment"
            | "/landing_beam.shear" => ("x", &self.landing_points),
            // /summary's design envelopes (format 2 on): per output position,
            // e.g. `/summary.design_envelope.floating_centres.moment.max[3]`.
            _ => match name
                .strip_prefix("/summary.design_envelope.")
                .and_then(|r| r.split_once('.'))
            {
                Some(("floating_points", _)) => ("X", &self.floating_points),
                Some(("floating_centres", _)) => ("X", &self.interface),
                Some(("landing_points", _)) => ("x", &self.landing_points),
                _ => return None,
            },
        };
        let m = *along.get(i)?;
        m.is_finite().then_some(Position { axis, m })
    }
}
