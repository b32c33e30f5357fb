//! Response amplitude operators from a run in regular waves: the first
//! harmonic of the deck's deflection W at every output point and element
//! centre over the run's last whole wave periods, over the incident
//! amplitude (docs/model.md §5, "Incident waves"; `landing-fsi rao`).
//!
//! W(X, t) ≈ Re[Ŵ(X) e^{−iωt}] with Ŵ = (2/T_w) ∫ W e^{iωt} dt over the
//! window T_w of [`RAO_PERIODS`] whole periods ending at the last archived
//! step (the trapezoid on whole periods, which integrates the harmonics
//! exactly). The RAO is Ŵ / (a e^{iφ₀}): its modulus |W|/a, its phase
//! against the incident crest at X = 0. Settled means the same harmonic
//! over the [`RAO_PERIODS`] periods before that agrees with it to
//! [`SETTLED_TOLERANCE`] of the largest amplitude at every point.

use crate::archive::ArchiveError;
use crate::archive::ArchiveReader;
use crate::config::{Config, Waves};
use serde::Serialize;
use std::f64::consts::PI;
use std::path::Path;

/// Whole wave periods the harmonic is taken over.
pub const RAO_PERIODS: usize = 3;
/// How close the last window's harmonic must be to the one before it,
/// relative to the largest amplitude, for the run to count as settled.
pub const SETTLED_TOLERANCE: f64 = 0.01;

/// One point's response.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RaoPoint {
    /// X on the deck (m).
    pub x: f64,
    /// |Ŵ|/a (dimensionless).
    pub amplitude: f64,
    /// arg(Ŵ/(a e^{iφ₀})) (degrees, in (−180, 180]), with W = Re[Ŵ e^{−iωt}]
    /// and the incident elevation at X = 0 Re[a e^{iφ₀} e^{−iωt}]: 0 is
    /// W in phase with the incident wave at the deck's middle.
    pub phase_deg: f64,
}

/// What `landing-fsi rao` reports.
#[derive(Debug, Clone, Serialize)]
pub struct Rao {
    /// The wave's period T (s), wavelength λ (m) and amplitude a (m).
    pub period: f64,
    /// λ (m).
    pub wavelength: f64,
    /// a (m).
    pub amplitude: f64,
    /// The window: its start and end time (s) and periods.
    pub window: (f64, f64),
    /// Periods in the window.
    pub periods: usize,
    /// Whether the response has settled (see the module's doc).
    pub settled: bool,
    /// The largest change of the harmonic from the window before, over the
    /// largest amplitude.
    pub change: f64,
    /// At the output points (`/floating_beam.w_points`).
    pub points: Vec<RaoPoint>,
    /// At the interface element centres (`/floating_beam.w_centres`).
    pub centres: Vec<RaoPoint>,
}

/// Why no RAO.
#[derive(Debug, thiserror::Error)]
pub enum RaoError {
    /// The file.
    #[error(transparent)]
    Archive(#[from] ArchiveError),
    /// Not a regular-wave run, or too short.
    #[error("{0}")]
    Unsuitable(String),
}

/// The RAO of the regular-wave run archived at `path`.
pub fn rao(path: &Path) -> Result<Rao, RaoError> {
    let reader = ArchiveReader::open(path)?;
    let config: Config = serde_json::from_slice(&reader.config_json()?)
        .map_err(|e| RaoError::Unsuitable(format!("its configuration does not read: {e}")))?;
    let Some(
        waves @ Waves::Regular {
            amplitude, phase, ..
        },
    ) = &config.waves
    else {
        return Err(RaoError::Unsuitable(match &config.waves {
            None => "the run has no incident waves (calm water): an RAO needs a run in regular waves".into(),
            Some(w) => format!(
                "the run's waves are {}: an RAO needs regular waves (one period; sweep the period for the curve)",
                w.kind()
            ),
        }));
    };
    let (g, depth) = (config.gravity, config.water.depth);
    let period = crate::water::incident::period(waves, g, depth);
    let omega = 2.0 * PI / period;
    let wavelength =
        2.0 * PI / crate::water::dispersion::wavenumber_of_frequency(1.0 / period, g, depth);
    // Positions.
    let mesh = reader
        .messages()
        .find_map(|m| match m {
            Ok(m) if m.topic == "/mesh" => Some(Ok(m)),
            Ok(_) => None,
            Err(e) => Some(Err(e)),
        })
        .transpose()?
        .ok_or_else(|| RaoError::Unsuitable("the archive has no /mesh".into()))?;
    let mesh: serde_json::Value = serde_json::from_slice(&mesh.data)
        .map_err(|e| RaoError::Unsuitable(format!("/mesh does not read: {e}")))?;
    let numbers = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .map(|a| a.iter().filter_map(serde_json::Value::as_f64).collect())
            .unwrap_or_default()
    };
    let x_points = numbers(&mesh["floating_points"]);
    let (sx, ex) = (numbers(&mesh["start_x"]), numbers(&mesh["end_x"]));
    let x_centres: Vec<f64> = mesh["interface"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(serde_json::Value::as_u64)
                .filter_map(|i| Some(0.5 * (sx.get(i as usize)? + ex.get(i as usize)?)))
                .collect()
        })
        .unwrap_or_default();
    // The histories.
    let (mut t, mut wp, mut wc) = (Vec::new(), Vec::new(), Vec::new());
    for m in reader.messages() {
        let m = m?;
        if m.topic != "/floating_beam" {
            continue;
        }
        let v: serde_json::Value = serde_json::from_slice(&m.data).map_err(|e| {
            RaoError::Unsuitable(format!("a /floating_beam message does not read: {e}"))
        })?;
        t.push(v["t"].as_f64().unwrap_or(f64::NAN));
        wp.push(numbers(&v["w_points"]));
        wc.push(numbers(&v["w_centres"]));
    }
    if t.len() < 3 {
        return Err(RaoError::Unsuitable(
            "the archive holds fewer than 3 steps".into(),
        ));
    }
    let dt = t[1] - t[0];
    let per = period / dt;
    let span = (RAO_PERIODS as f64 * per).round() as usize;
    if 2 * span + 1 > t.len() {
        return Err(RaoError::Unsuitable(format!(
            "the run is {:.3} s long: an RAO takes its last {} periods and the {} before them (to see it has settled), {:.3} s of {period:.4} s periods",
            t[t.len() - 1],
            RAO_PERIODS,
            RAO_PERIODS,
            2.0 * RAO_PERIODS as f64 * period
        )));
    }
    let last = t.len() - 1;
    let harmonic = |rows: &[Vec<f64>], i: usize, from: usize| -> (f64, f64) {
        // The trapezoid over [from, from + span]: whole periods to within
        // one step (the window is `span` steps, the nearest to 3 T).
        let (mut re, mut im) = (0.0, 0.0);
        for k in from..=from + span {
            let w = if k == from || k == from + span {
                0.5
            } else {
                1.0
            };
            let (s, c) = (omega * t[k]).sin_cos();
            re += w * rows[k][i] * c;
            im += w * rows[k][i] * s;
        }
        let norm = 2.0 / span as f64;
        (re * norm, im * norm)
    };
    let ref_phase = *phase;
    let a = *amplitude;
    let mut change: f64 = 0.0;
    let mut largest: f64 = 0.0;
    let mut points_of = |rows: &[Vec<f64>], xs: &[f64]| -> Vec<RaoPoint> {
        xs.iter()
            .enumerate()
            .map(|(i, &x)| {
                let (re, im) = harmonic(rows, i, last - span);
                let (re0, im0) = harmonic(rows, i, last - 2 * span);
                change = change.max((re - re0).hypot(im - im0));
                let amp = re.hypot(im);
                largest = largest.max(amp);
                // Ŵ = re + i·im with W = Re[Ŵ e^{−iωt}]; divide by a e^{iφ₀}.
                let mut ph = (im.atan2(re) - ref_phase).to_degrees().rem_euclid(360.0);
                if ph > 180.0 {
                    ph -= 360.0;
                }
                RaoPoint {
                    x,
                    amplitude: amp / a,
                    phase_deg: ph,
                }
            })
            .collect()
    };
    let points = points_of(&wp, &x_points);
    let centres = points_of(&wc, &x_centres);
    let change = if largest > 0.0 { change / largest } else { 0.0 };
    Ok(Rao {
        period,
        wavelength,
        amplitude: a,
        window: (t[last - span], t[last]),
        periods: RAO_PERIODS,
        settled: change <= SETTLED_TOLERANCE,
        change,
        points,
        centres,
    })
}
