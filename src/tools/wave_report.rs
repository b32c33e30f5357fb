//! What `check` says of the incident waves: the field as resolved (periods,
//! wavelengths over the run's depth, the ramp) and whether the mesh, the
//! time step and the absorbing zone can carry it.

use crate::config::{Config, Waves};
use crate::tools::warning::{fmt_len, sig, Warning};
use crate::water::incident::IncidentWaves;
use serde::Serialize;
use std::f64::consts::PI;

/// Free-surface elements the shortest component's wavelength should span
/// (constant elements disperse by a few 0.1 % at 40, ~1 % at 10).
pub const ELEMENTS_PER_WAVE: f64 = 10.0;
/// Time steps the shortest component's period should span (Newmark's
/// period error is (ωΔt)²/12: 0.8 % at 20).
pub const STEPS_PER_PERIOD: f64 = 20.0;

/// The incident waves as `check` reports them.
#[derive(Debug, Clone, Serialize)]
pub struct WaveReport {
    /// `regular` or `irregular`.
    pub kind: &'static str,
    /// Number of components.
    pub components: usize,
    /// The (peak) period (s) and its wavelength over the run's depth (m).
    pub period: f64,
    /// λ of `period` (m).
    pub wavelength: f64,
    /// The amplitude (regular) or H_s (irregular) (m).
    pub height: f64,
    /// The shortest and longest component's wavelength (m).
    pub wavelengths: (f64, f64),
    /// The shortest component's period (s).
    pub shortest_period: f64,
    /// The ramp (s).
    pub ramp: f64,
    /// Free-surface elements over the shortest wavelength.
    pub elements_per_shortest: f64,
    /// Time steps over the shortest period.
    pub steps_per_shortest: f64,
}

/// The report, for a resolved configuration with waves.
pub fn wave_report(c: &Config) -> Option<WaveReport> {
    let w = c.waves.as_ref()?;
    let field = IncidentWaves::new(w, c.gravity, c.water.depth);
    let lengths: Vec<f64> = field
        .components
        .iter()
        .map(|k| 2.0 * PI / k.wavenumber)
        .collect();
    let shortest = lengths.iter().cloned().fold(f64::INFINITY, f64::min);
    let longest = lengths.iter().cloned().fold(0.0, f64::max);
    let fastest = field.components.iter().map(|k| k.omega).fold(0.0, f64::max);
    let period = crate::water::incident::period(w, c.gravity, c.water.depth);
    let free_len = c.water.free_surface_element_length.expect("resolved");
    Some(WaveReport {
        kind: w.kind(),
        components: field.components.len(),
        period,
        wavelength: 2.0 * PI
            / crate::water::dispersion::wavenumber_of_frequency(
                1.0 / period,
                c.gravity,
                c.water.depth,
            ),
        height: match w {
            Waves::Regular { amplitude, .. } => *amplitude,
            Waves::Irregular {
                significant_height, ..
            } => *significant_height,
        },
        wavelengths: (shortest, longest),
        shortest_period: 2.0 * PI / fastest,
        ramp: w.ramp().expect("resolved"),
        elements_per_shortest: shortest / free_len,
        steps_per_shortest: 2.0 * PI / fastest / c.time.step,
    })
}

impl WaveReport {
    /// One line for `check`.
    pub fn line(&self) -> String {
        let what = if self.kind == "regular" {
            format!(
                "regular, a = {} m, T = {} s",
                fmt_len(self.height),
                sig(self.period, 6)
            )
        } else {
            format!(
                "irregular, H_s = {} m, T_p = {} s, {} components over {}–{} s",
                fmt_len(self.height),
                sig(self.period, 6),
                self.components,
                sig(self.shortest_period, 4),
                sig(self.period / crate::water::incident::SEA_BAND.0, 4)
            )
        };
        format!(
            "incident waves  {what}: λ = {} m (shortest {} m: {:.1} elements, {:.1} steps a period), ramped in over {} s",
            sig(self.wavelength, 5),
            sig(self.wavelengths.0, 5),
            self.elements_per_shortest,
            self.steps_per_shortest,
            sig(self.ramp, 5)
        )
    }
}

/// Where the waves outrun the mesh, the time step, the zone or the run.
/// `zone_band`: the longest wave a zone absorbs, over its length.
pub(crate) fn wave_warnings(c: &Config, zone_band: f64, out: &mut Vec<Warning>) {
    let Some(r) = wave_report(c) else {
        return;
    };
    if r.elements_per_shortest < ELEMENTS_PER_WAVE {
        out.push(Warning {
            kind: "wave_elements",
            fields: vec!["water.free_surface_element_length", "waves"],
            message: format!(
                "the shortest incident wave ({} m) spans {:.1} free-surface elements, fewer than {ELEMENTS_PER_WAVE:.0}: the scattered waves it makes travel at the wrong speed and the total field drifts from the incident; use elements of at most {} m",
                sig(r.wavelengths.0, 4),
                r.elements_per_shortest,
                sig(r.wavelengths.0 / ELEMENTS_PER_WAVE, 3)
            ),
        });
    }
    if r.steps_per_shortest < STEPS_PER_PERIOD {
        out.push(Warning {
            kind: "wave_time_step",
            fields: vec!["time.step", "waves"],
            message: format!(
                "the shortest incident wave's period ({} s) spans {:.1} time steps, fewer than {STEPS_PER_PERIOD:.0}: Newmark's period error (ωΔt)²/12 is {:.1} %; use time.step ≤ {} s",
                sig(r.shortest_period, 4),
                r.steps_per_shortest,
                100.0 * (2.0 * PI / r.steps_per_shortest).powi(2) / 12.0,
                sig(r.shortest_period / STEPS_PER_PERIOD, 3)
            ),
        });
    }
    match &c.water.absorbing_zone {
        None => out.push(Warning {
            kind: "waves_without_zone",
            fields: vec!["water.absorbing_zone", "waves"],
            message: "incident waves without an absorbing zone: the waves the platform scatters come back from the free surface's cut ends; add water.absorbing_zone at least as long as the longest incident wave".into(),
        }),
        Some(z) if z.length * zone_band < r.wavelengths.1 => out.push(Warning {
            kind: "zone_shorter_than_waves",
            fields: vec!["water.absorbing_zone.length", "waves"],
            message: format!(
                "the absorbing zone ({} m) is shorter than the longest incident wave ({} m): it absorbs waves up to its own length, and the scattered waves of that length come back from it",
                fmt_len(z.length),
                sig(r.wavelengths.1, 4)
            ),
        }),
        _ => {}
    }
    if c.time.end < r.ramp {
        out.push(Warning {
            kind: "run_within_ramp",
            fields: vec!["time.end", "waves.ramp"],
            message: format!(
                "the run ends at {} s, before the waves' ramp ({} s) does: the waves never reach their full height",
                c.time.end,
                sig(r.ramp, 4)
            ),
        });
    }
}
