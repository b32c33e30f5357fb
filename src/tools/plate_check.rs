//! `landing-fsi check` of a plate configuration: the plate, the length
//! over which a load spreads on it, and its dry modes (issue 26). A plate
//! floats on 3-D water, which is not in this build yet: the report says
//! so, and `run` refuses.

use crate::config::{Config, FloatingPlate};
use crate::structure::plate_modes::{PlateModes, RIGID_MODES};
use serde::Serialize;
use std::f64::consts::PI;
use std::fmt;

/// How many modes the text report lists (the JSON lists all).
const LISTED: usize = 12;

/// What a plate configuration implies.
#[derive(Debug, Clone, Serialize)]
pub struct PlateCheckReport {
    /// "plate": which report this is.
    pub platform: &'static str,
    /// Length along X and breadth along Y (m).
    pub length: f64,
    pub breadth: f64,
    /// ℓ = (D/ρg)^¼ (m): the length over which a load spreads.
    pub characteristic_length: f64,
    /// Beam functions along X and along Y.
    pub functions_x: usize,
    pub functions_y: usize,
    /// Dry natural frequencies (Hz), ascending; 0 for heave, pitch, roll.
    pub floating_dry_frequencies: Vec<f64>,
    /// The trial product `[i, j]` that carries most of each mode.
    pub floating_dry_shapes: Vec<[usize; 2]>,
    /// What `run` says of the configuration.
    pub run: String,
}

impl PlateCheckReport {
    /// The report of a resolved plate configuration (panics on a beam's).
    pub fn new(c: &Config) -> PlateCheckReport {
        let fp: &FloatingPlate = c.floating_plate.as_ref().expect("a plate configuration");
        let (nx, ny) = fp.counts();
        let modes = PlateModes::new(
            fp.length,
            fp.breadth,
            fp.bending_stiffness,
            fp.poisson_ratio,
            fp.mass_per_area,
            nx,
            ny,
        );
        PlateCheckReport {
            platform: "plate",
            length: fp.length,
            breadth: fp.breadth,
            characteristic_length: fp.characteristic_length(c.water.density, c.gravity),
            functions_x: nx,
            functions_y: ny,
            floating_dry_frequencies: modes.omega().iter().map(|w| w / (2.0 * PI)).collect(),
            floating_dry_shapes: (0..modes.len())
                .map(|n| {
                    let (i, j) = modes.dominant(n);
                    [i, j]
                })
                .collect(),
            run: "refused: a plate floats on 3-D water, which is not in this build yet (issue 26)"
                .into(),
        }
    }
}

/// A plain name of a mode shape from its dominant product f_i(x) g_j(y):
/// f_i has i nodes along X (nodal lines across the deck), g_j has j
/// across (nodal lines along it).
fn shape_name(n: usize, [i, j]: [usize; 2]) -> String {
    match n {
        0 => "heave".into(),
        1 => "pitch (about Y)".into(),
        2 => "roll (about X)".into(),
        _ if [i, j] == [1, 1] => "twist".into(),
        _ if j == 0 => format!("bending along X: {i} nodal lines across"),
        _ if i == 0 => format!("bending across: {j} nodal lines along X"),
        _ => format!("{i} nodal lines across, {j} along X"),
    }
}

impl fmt::Display for PlateCheckReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "platform        a free plate {} m × {} m; a load spreads over ℓ = (D/ρg)^¼ = {:.3} m (L/ℓ = {:.1}, B/ℓ = {:.1})",
            self.length,
            self.breadth,
            self.characteristic_length,
            self.length / self.characteristic_length,
            self.breadth / self.characteristic_length
        )?;
        let n = self.floating_dry_frequencies.len();
        writeln!(
            f,
            "dry modes       {n} by Rayleigh–Ritz over {} × {} free–free beam functions (the lowest converge first; the highest are upper bounds)",
            self.functions_x, self.functions_y
        )?;
        for (k, (hz, shape)) in self
            .floating_dry_frequencies
            .iter()
            .zip(&self.floating_dry_shapes)
            .enumerate()
            .take(LISTED.max(RIGID_MODES))
        {
            writeln!(
                f,
                "                mode {:>3}: {:>10.5} Hz  {}",
                k + 1,
                hz,
                shape_name(k, *shape)
            )?;
        }
        if n > LISTED {
            writeln!(
                f,
                "                … {} more, to {:.5} Hz (check --json lists them all)",
                n - LISTED,
                self.floating_dry_frequencies[n - 1]
            )?;
        }
        write!(f, "run             {}", self.run)
    }
}
