//! `landing-fsi check` of a plate configuration: the plate, the length
//! over which a load spreads on it, its dry modes, and its water's grid
//! (issue 26). A plate's run writes its headline history; its 3-D
//! archive is still to come, and the report says so.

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
    /// The water's grid of square panels.
    pub grid: GridReport,
    /// Each gear unit's place on the deck (none without an aircraft).
    pub gear: Vec<UnitPlace>,
    /// Whether the aircraft rolls (it has a roll inertia).
    pub rolls: bool,
    /// What `run` says of the configuration.
    pub run: String,
    /// The aircraft's motion: its phases, a take-off's rotation, lift-off
    /// and climb-out, and the critical speeds it crosses (as in 2-D).
    pub motion: Option<crate::tools::critical_speeds::MotionReport>,
}

/// Where a gear unit meets the deck.
#[derive(Debug, Clone, Serialize)]
pub struct UnitPlace {
    pub name: String,
    /// Along the fuselage from its centre (m).
    pub position: f64,
    /// Y on the deck: touchdown.y + lateral (m).
    pub y: f64,
    /// The tyres' contact rectangle, length × width (m); None: a point.
    pub footprint: Option<[f64; 2]>,
}

/// The plate's water as the run lays it out.
#[derive(Debug, Clone, Serialize)]
pub struct GridReport {
    /// Side of the square panels (m), and whether it differs from the
    /// default.
    pub panel_size: f64,
    pub panel_size_given: bool,
    /// Panels along X and Y, and under the plate.
    pub panels_x: usize,
    pub panels_y: usize,
    pub plate_panels: usize,
    /// Free surface beyond the ends and the sides (m, whole panels).
    pub margin_x: f64,
    pub margin_y: f64,
    /// "fast" or "dense".
    pub operator: String,
    /// The absorbing zone along the grid's four sides, if any.
    pub absorbing_zone: Option<PlateZoneReport>,
    /// The bed's depth below the waterline (m); None: deep water.
    pub depth: Option<f64>,
}

/// The absorbing zone of the plate's water as `check` reports it.
#[derive(Debug, Clone, Serialize)]
pub struct PlateZoneReport {
    /// Its depth in from each edge of the grid (m).
    pub length: f64,
    /// ν_max (1/s), resolved.
    pub strength: f64,
    /// "both" or "kinematic", and "quadratic" or "cubic".
    pub form: String,
    pub ramp: String,
    /// Undamped free surface between the plate's ends, and its sides, and
    /// the zone (m).
    pub gap_x: f64,
    pub gap_y: f64,
    /// The longest wave it absorbs to 2 % in 2-D (m): about its length.
    pub longest_absorbed: f64,
}

impl PlateCheckReport {
    /// The report of a resolved plate configuration (panics on a beam's).
    pub fn new(c: &Config) -> PlateCheckReport {
        let fp: &FloatingPlate = c.floating_plate.as_ref().expect("a plate configuration");
        let (nx, ny) = fp.counts();
        let modes = PlateModes::of(fp);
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
            grid: grid_report(c),
            gear: c
                .gear
                .units()
                .into_iter()
                .map(|u| UnitPlace {
                    y: c.touchdown.y + u.lateral,
                    position: u.position,
                    footprint: u.footprint.map(|f| [f.length, f.width]),
                    name: u.name,
                })
                .collect(),
            rolls: c.has_aircraft() && c.landing_beam.roll_inertia.is_some(),
            motion: c.has_aircraft().then(|| {
                crate::tools::critical_speeds::MotionReport::new(
                    c,
                    &crate::structure::motion::Motion::of(c),
                )
            }),
            run: "runs with --no-archive and --history FILE (the plate's headline history; its 3-D archive is still to come)".into(),
        }
    }
}

fn grid_report(c: &Config) -> GridReport {
    let fp = c.floating_plate.as_ref().expect("a plate");
    let h = c.water.panel_size.expect("resolved");
    let (nx, ny) = crate::config::plate_rules::grid_counts(c).expect("a resolved grid");
    let (px, py) = (
        (fp.length / h).round() as usize,
        (fp.breadth / h).round() as usize,
    );
    let (margin_x, margin_y) = (0.5 * (nx - px) as f64 * h, 0.5 * (ny - py) as f64 * h);
    GridReport {
        panel_size: h,
        panel_size_given: Some(h)
            != crate::config::plate_rules::default_panel_size(fp.length, fp.breadth),
        panels_x: nx,
        panels_y: ny,
        plate_panels: px * py,
        margin_x,
        margin_y,
        operator: match c.water.operator {
            Some(crate::config::WaterOperator::Dense) => "dense".into(),
            _ => "fast".into(),
        },
        depth: c.water.depth,
        absorbing_zone: c.water.absorbing_zone.as_ref().map(|z| PlateZoneReport {
            length: z.length,
            strength: z.strength.expect("resolved"),
            form: format!("{:?}", z.form.expect("resolved")).to_lowercase(),
            ramp: format!("{:?}", z.ramp.expect("resolved")).to_lowercase(),
            gap_x: margin_x - z.length,
            gap_y: margin_y - z.length,
            longest_absorbed: crate::tools::check::ZONE_BAND * z.length,
        }),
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
        let g = &self.grid;
        writeln!(
            f,
            "water           {}, on {} × {} = {} square panels of {} m ({}; the plate {} of them), {} m of free surface beyond each end and {} m beyond each side (water.margin; default the breadth), {} operator",
            match g.depth {
                Some(h) => format!("{h} m deep over a flat bed (water.depth: the layer's images in the kernel)"),
                None => "deep".into(),
            },
            g.panels_x,
            g.panels_y,
            g.panels_x * g.panels_y,
            g.panel_size,
            if g.panel_size_given {
                "water.panel_size"
            } else {
                "the default: the largest side at most a tenth of the plate's shorter side that divides both"
            },
            g.plate_panels,
            g.margin_x,
            g.margin_y,
            g.operator
        )?;
        if let Some(z) = &g.absorbing_zone {
            writeln!(
                f,
                "absorbing zone  {} m in from each of the grid's four edges, starting {} m beyond the plate's ends and {} m beyond its sides, ν up to {:.4} 1/s ({}, {}): absorbs waves up to about {} m",
                z.length, z.gap_x, z.gap_y, z.strength, z.form, z.ramp, z.longest_absorbed
            )?;
        }
        for u in &self.gear {
            writeln!(
                f,
                "gear unit       {:?} at x̄ = {} m on the fuselage, on the deck at Y = {} m, {}",
                u.name,
                u.position,
                u.y,
                match u.footprint {
                    Some([l, w]) => format!("its load spread over {l} m × {w} m"),
                    None => "a point load".into(),
                }
            )?;
        }
        if !self.gear.is_empty() {
            writeln!(
                f,
                "aircraft        {}",
                if self.rolls {
                    "rolls (landing_beam.roll_inertia): its units' lateral offsets couple it"
                } else {
                    "does not roll (no landing_beam.roll_inertia)"
                }
            )?;
        }
        if let Some(m) = &self.motion {
            write!(f, "{m}")?;
        }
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
