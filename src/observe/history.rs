//! The headline histories in the paper's scales: the columns, the CSV
//! writer, the in-memory history and the peaks of the summary.

use crate::observe::frame::{Frame, Observer, RunEnd};
use crate::observe::observation::{Energy, Observation, Scales};
use crate::observe::times::time_text;
use crate::structure::sampling::DesignBasis;
use std::io::Write;

/// Number of headline columns.
pub const HISTORY_LEN: usize = 10;

/// Header of the headline history (CSV and tests). Columns are only ever
/// appended, so readers by position keep working.
pub const HISTORY_COLUMNS: [&str; HISTORY_LEN] = [
    "t",
    "x_contact",
    "floating_w_mid_over_d",
    "p_mid_over_p0",
    "fd_over_f0",
    "td_over_t0",
    "fi_over_f0",
    "landing_z_mid_over_d",
    "floating_m_mid_over_f0d",
    "landing_a_mid_over_g",
];

/// The headline columns of the aircraft: 0 throughout (and left out of
/// what `run` and `info` print) for a platform in waves alone.
pub const AIRCRAFT_COLUMNS: [&str; 3] =
    ["fi_over_f0", "landing_z_mid_over_d", "landing_a_mid_over_g"];

/// The headline values of one step in the paper's scales, in
/// [`HISTORY_COLUMNS`] order.
pub fn headline(frame: &Frame<'_>) -> [f64; HISTORY_LEN] {
    headline_of(frame.obs, frame.scales, frame.design)
}

/// [`headline`] from an observation, the scales and the design basis (the
/// last two columns: the floating beam's mid-point bending moment over
/// F₀ d and the landing beam's centre acceleration over g).
pub fn headline_of(o: &Observation, s: Scales, d: &DesignBasis) -> [f64; HISTORY_LEN] {
    [
        o.t,
        o.x_contact,
        o.w_mid / s.length,
        o.p_mid / s.pressure,
        o.fd() / s.force,
        o.td() / s.moment,
        o.fi() / s.force,
        o.landing_z / s.length,
        d.moment_mid(o) / s.moment,
        d.landing_centre_acceleration(o) / d.gravity(),
    ]
}

/// One headline row as CSV: t from the step number to Δt's precision, the
/// other values in shortest round-trip form.
pub fn csv_row(step: usize, dt: f64, row: &[f64; HISTORY_LEN]) -> String {
    let mut line = time_text(step as u64, dt);
    line.reserve(200);
    for v in &row[1..] {
        line.push(',');
        // Display of f64 is the shortest string that reads back exactly.
        line.push_str(&v.to_string());
    }
    line
}

/// Writes the headline history as CSV: t from the step number to Δt's
/// precision, the other floats in shortest round-trip form.
pub struct CsvHistory<W: Write> {
    out: W,
    dt: f64,
    started: bool,
}

impl<W: Write> CsvHistory<W> {
    /// A writer over `out` for a run of step `dt` (s).
    pub fn new(out: W, dt: f64) -> Self {
        CsvHistory {
            out,
            dt,
            started: false,
        }
    }
}

impl<W: Write + Send> Observer for CsvHistory<W> {
    fn observe(&mut self, frame: &Frame<'_>) -> anyhow::Result<()> {
        if !self.started {
            writeln!(self.out, "{}", HISTORY_COLUMNS.join(","))?;
            self.started = true;
        }
        writeln!(
            self.out,
            "{}",
            csv_row(frame.obs.step, self.dt, &headline(frame))
        )?;
        Ok(())
    }
    fn finish(&mut self, _end: &RunEnd) -> anyhow::Result<()> {
        self.out.flush()?;
        Ok(())
    }
}

/// The headline histories kept in memory (for tests and summaries).
#[derive(Debug, Clone, Default)]
pub struct History {
    /// One row per observed step, [`HISTORY_COLUMNS`] order.
    pub rows: Vec<[f64; HISTORY_LEN]>,
    /// Energy per observed step.
    pub energy: Vec<Energy>,
    /// How the run ended.
    pub end: Option<RunEnd>,
}

impl History {
    /// Column `k` of [`HISTORY_COLUMNS`].
    pub fn column(&self, k: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r[k]).collect()
    }
    /// Column by name.
    pub fn series(&self, name: &str) -> Vec<f64> {
        let k = HISTORY_COLUMNS
            .iter()
            .position(|c| *c == name)
            .unwrap_or_else(|| panic!("no history column {name}"));
        self.column(k)
    }
}

impl Observer for History {
    fn observe(&mut self, frame: &Frame<'_>) -> anyhow::Result<()> {
        self.rows.push(headline(frame));
        self.energy.push(frame.obs.energy);
        Ok(())
    }
    fn finish(&mut self, end: &RunEnd) -> anyhow::Result<()> {
        self.end = Some(end.clone());
        Ok(())
    }
}

/// Largest magnitude of each headline series and when (for the summary).
#[derive(Debug, Clone, Default)]
pub struct Peaks {
    /// (column, value with sign, time) per headline column after `t`, `x`.
    pub peaks: Vec<(&'static str, f64, f64)>,
}

impl Peaks {
    /// Take one headline row into account.
    pub fn update(&mut self, row: &[f64; HISTORY_LEN]) {
        if self.peaks.is_empty() {
            self.peaks = HISTORY_COLUMNS[2..]
                .iter()
                .map(|c| (*c, 0.0, 0.0))
                .collect();
        }
        for (p, &v) in self.peaks.iter_mut().zip(&row[2..]) {
            if v.abs() > p.1.abs() {
                p.1 = v;
                p.2 = row[0];
            }
        }
    }
}

impl Observer for Peaks {
    fn observe(&mut self, frame: &Frame<'_>) -> anyhow::Result<()> {
        self.update(&headline(frame));
        Ok(())
    }
}
