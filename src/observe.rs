//! What a run shows each step, and the one trait through which every sink
//! (CSV history, archive, tests) receives it.

use crate::design::DesignBasis;
use crate::fluid::WaterState;
use crate::mesh::Mesh;
use std::fmt;
use std::io::Write;

/// The paper's reference scales (docs/model.md §9).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Scales {
    /// Reference length d (m).
    pub length: f64,
    /// p0 = ρ g d (Pa).
    pub pressure: f64,
    /// F0 = ρ g d l (N per unit width).
    pub force: f64,
    /// T0 = F0 d (N m per unit width).
    pub moment: f64,
}

/// Energy components (J per unit width) and the balance (D8).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Energy {
    /// ½ ẋᵀ M̃ ẋ.
    pub kinetic: f64,
    /// ½ qᵀK^(l)q + ½ QᵀK^(f)Q.
    pub strain: f64,
    /// ½ K e², e the spring's extension from free length.
    pub gear_spring: f64,
    /// −F_gᵀ x: the landing beam's weight (and any buoyancy imbalance).
    pub gravity: f64,
    /// ½ QᵀK_dQ.
    pub hydrostatic: f64,
    /// ½ ρ ∮ φ ∂φ/∂n dl.
    pub water_kinetic: f64,
    /// ½ (ρ/g) ∫ φ̇² dX on the free surface.
    pub free_surface: f64,
    /// ∫ C (ẇ(0) − Ẇ(X_C))² dt so far.
    pub damper_dissipated: f64,
    /// Work done on the structure by the contact sliding along the
    /// deflected deck so far, ∫ −K e V_X ∂W/∂X dt (every acting unit).
    pub contact_work: f64,
    /// Energy put in (+) or taken out (−) by unilateral units touching down
    /// or lifting off between steps, beyond the work of their forces: a
    /// unit's ½ K e² appears or vanishes with its contact. Zero for
    /// attached units; → 0 as Δt → 0 for undamped contact.
    pub gear_switching: f64,
    /// Work done by the wing lift so far (J per unit width).
    pub lift_work: f64,
    /// Energy the time scheme removed from the structure so far, beyond the
    /// work of the forces on it (J per unit width): generalized-α's
    /// numerical dissipation; exactly 0 under Newmark's average
    /// acceleration, which conserves the discrete energy.
    pub numerical_dissipated: f64,
    /// Energy taken out of the water by the absorbing zone so far (D12):
    /// ∫ (ρ/g) ∫_zone (N₁ φ̇² + N₀ φ φ̇) dX dt, the φ̇² part by the
    /// trapezoidal rule, the N₀ part as its exact integral ½(ρ/g)∫N₀ φ²;
    /// absent without a zone.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zone_absorbed: Option<f64>,
    /// Sum of the stored terms.
    pub total: f64,
    /// total − total(0) + dissipated (damper and scheme) − contact work −
    /// switching − lift work + zone absorbed: zero for an exact
    /// energy-consistent scheme.
    pub residual: f64,
}

/// Every gear unit's state at one step (one entry per unit, in the
/// configuration's order; D7 signs: forces negative in compression).
#[derive(Debug, Clone, Default)]
pub struct GearObservation {
    /// Contact point X_C + x̄_u on the deck (m).
    pub x_contact: Vec<f64>,
    /// Compression −e from free length (m; negative: extended, off the deck).
    pub compression: Vec<f64>,
    /// Compression rate −ė (m/s).
    pub compression_rate: Vec<f64>,
    /// Spring force K e while acting, else 0 (N/m width).
    pub spring: Vec<f64>,
    /// Damper force C ė while acting, else 0 (N/m width).
    pub damper: Vec<f64>,
    /// spring + damper (N/m width).
    pub force: Vec<f64>,
    /// Whether the unit acts at this step.
    pub in_contact: Vec<bool>,
}

impl GearObservation {
    fn with_units(n: usize) -> GearObservation {
        GearObservation {
            x_contact: vec![0.0; n],
            compression: vec![0.0; n],
            compression_rate: vec![0.0; n],
            spring: vec![0.0; n],
            damper: vec![0.0; n],
            force: vec![0.0; n],
            in_contact: vec![false; n],
        }
    }
}

/// A unit's contact changing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ContactChange {
    /// It started to act.
    Touchdown,
    /// It stopped acting.
    LiftOff,
}

/// A contact change seen at a step: the unit acts (or not) from this step
/// on, where it did not (or did) at the previous one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactEvent {
    /// Index of the unit (configuration order).
    pub unit: usize,
    /// Touchdown or lift-off.
    pub kind: ContactChange,
    /// Estimated time of the change within the step (s): linear
    /// interpolation of the gap (or force) between the two steps.
    pub t_crossing: f64,
}

/// The quantities of one step, computed once and shared by every observer.
#[derive(Debug, Clone, Default)]
pub struct Observation {
    /// Step number (0 = initial state).
    pub step: usize,
    /// Time (s).
    pub t: f64,
    /// Contact point X_C (m).
    pub x_contact: f64,
    /// Contact speed V_X (m/s).
    pub v_contact: f64,
    /// q, q̇, q̈ (landing modes).
    pub q: Vec<f64>,
    /// q̇.
    pub q_dot: Vec<f64>,
    /// q̈.
    pub q_ddot: Vec<f64>,
    /// Q, Q̇, Q̈ (floating modes).
    pub big_q: Vec<f64>,
    /// Q̇.
    pub big_q_dot: Vec<f64>,
    /// Q̈.
    pub big_q_ddot: Vec<f64>,
    /// W at the interface element centres (m).
    pub w_centres: Vec<f64>,
    /// Ẇ at the interface element centres (m/s).
    pub w_dot_centres: Vec<f64>,
    /// W at the output points (m).
    pub w_points: Vec<f64>,
    /// Ẇ at the output points (m/s).
    pub w_dot_points: Vec<f64>,
    /// w at the landing-beam points (m).
    pub landing_w: Vec<f64>,
    /// ẇ at the landing-beam points (m/s).
    pub landing_w_dot: Vec<f64>,
    /// Hydrodynamic pressure −ρφ̇ per interface element (Pa).
    pub p_hydrodynamic: Vec<f64>,
    /// Hydrostatic pressure change −ρgW per interface element (Pa).
    pub p_hydrostatic: Vec<f64>,
    /// Their sum p_d (Pa).
    pub p_total: Vec<f64>,
    /// W at the floating beam's middle (m).
    pub w_mid: f64,
    /// p_d at the middle (D5) (Pa).
    pub p_mid: f64,
    /// F_d = ∫p_d dX (N/m width): (hydrodynamic, hydrostatic).
    pub fd_parts: (f64, f64),
    /// T_d = ∫p_d X dX (N m / m width): (hydrodynamic, hydrostatic).
    pub td_parts: (f64, f64),
    /// F_i spring part K e, summed over the acting units (N).
    pub fi_spring: f64,
    /// F_i damper part C(ẇ − Ẇ), summed over the acting units (N).
    pub fi_damper: f64,
    /// Largest gear compression from free length over the units (m).
    pub compression: f64,
    /// Every unit.
    pub gear: GearObservation,
    /// Contact changes at this step (empty at most steps).
    pub events: Vec<ContactEvent>,
    /// w(0): the landing beam's centre height change (m, D7).
    pub landing_z: f64,
    /// Energies.
    pub energy: Energy,
}

impl Observation {
    /// An observation with room for `units` gear units (so that filling it
    /// never allocates).
    pub fn with_units(units: usize) -> Observation {
        Observation {
            gear: GearObservation::with_units(units),
            events: Vec::with_capacity(units),
            ..Observation::default()
        }
    }

    /// F_d (N/m).
    pub fn fd(&self) -> f64 {
        self.fd_parts.0 + self.fd_parts.1
    }
    /// T_d (N).
    pub fn td(&self) -> f64 {
        self.td_parts.0 + self.td_parts.1
    }
    /// F_i (N), negative in compression (D7).
    pub fn fi(&self) -> f64 {
        self.fi_spring + self.fi_damper
    }
}

/// One step as observers see it.
pub struct Frame<'a> {
    /// Derived quantities.
    pub obs: &'a Observation,
    /// Potentials on every element.
    pub water: &'a WaterState,
    /// The boundary (element order of `water`).
    pub mesh: &'a Mesh,
    /// Reference scales.
    pub scales: Scales,
    /// g (m/s²), for η = −φ̇/g.
    pub gravity: f64,
    /// What turns the modal state into M, V and accelerations.
    pub design: &'a DesignBasis,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum RunEnd {
    /// Every step done.
    Completed {
        /// Steps taken.
        steps: usize,
    },
    /// Stopped on request (Ctrl-C) after `steps` steps.
    Interrupted {
        /// Steps taken.
        steps: usize,
    },
    /// The state became non-finite at `step`.
    Diverged {
        /// The step that failed (not observed).
        step: usize,
        /// Which quantity.
        cause: String,
    },
}

impl RunEnd {
    /// How the run ended with the time reached, from the step number to
    /// Δt's precision ([`time_text`]): `interrupted after 882 steps
    /// (t = 4.410 s)`, `diverged at step 12 (t = 0.060 s): …`.
    pub fn describe(&self, dt: f64) -> String {
        match self {
            RunEnd::Completed { steps } => {
                format!(
                    "completed ({steps} steps, t = {} s)",
                    time_text(*steps as u64, dt)
                )
            }
            RunEnd::Interrupted { steps } => format!(
                "interrupted after {steps} steps (t = {} s)",
                time_text(*steps as u64, dt)
            ),
            RunEnd::Diverged { step, cause } => format!(
                "diverged at step {step} (t = {} s): {cause}",
                time_text(*step as u64, dt)
            ),
        }
    }
}

impl fmt::Display for RunEnd {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunEnd::Completed { steps } => write!(f, "completed ({steps} steps)"),
            RunEnd::Interrupted { steps } => write!(f, "interrupted after {steps} steps"),
            RunEnd::Diverged { step, cause } => write!(f, "diverged at step {step}: {cause}"),
        }
    }
}

/// A sink for the steps of a run. Observers are `Send`: the run loop
/// executes on a worker thread of the solver's pool.
pub trait Observer: Send {
    /// Called for the initial state and after every step.
    fn observe(&mut self, frame: &Frame<'_>) -> anyhow::Result<()>;
    /// Called once when the run ends, however it ends.
    fn finish(&mut self, _end: &RunEnd) -> anyhow::Result<()> {
        Ok(())
    }
}

/// An observer that keeps nothing (a run for its timing or its end).
#[derive(Debug, Clone, Copy, Default)]
pub struct Discard;

impl Observer for Discard {
    fn observe(&mut self, _frame: &Frame<'_>) -> anyhow::Result<()> {
        Ok(())
    }
}

/// Several observers fed in order.
pub struct Fanout<'a>(pub Vec<&'a mut dyn Observer>);

impl Observer for Fanout<'_> {
    fn observe(&mut self, frame: &Frame<'_>) -> anyhow::Result<()> {
        self.0.iter_mut().try_for_each(|o| o.observe(frame))
    }
    fn finish(&mut self, end: &RunEnd) -> anyhow::Result<()> {
        self.0.iter_mut().try_for_each(|o| o.finish(end))
    }
}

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

/// Decimal places of Δt as written (its shortest round-trip form):
/// 0.005 → 3, 0.0025 → 4, 1 → 0.
pub fn step_decimals(dt: f64) -> usize {
    let s = dt.to_string();
    s.split_once('.').map_or(0, |(_, frac)| frac.len())
}

/// The time of step `step`, step × Δt, to Δt's precision: `8.495`, never
/// `8.495000000000001`.
pub fn time_text(step: u64, dt: f64) -> String {
    format!("{:.*}", step_decimals(dt), step as f64 * dt)
}

/// A time `t` (s) of a run with step Δt, printed as [`time_text`] of the
/// nearest step.
pub fn time_of(t: f64, dt: f64) -> String {
    if dt > 0.0 && t.is_finite() && t >= 0.0 {
        time_text((t / dt).round() as u64, dt)
    } else {
        t.to_string()
    }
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
        let row = headline(frame);
        let mut line = time_text(frame.obs.step as u64, self.dt);
        line.reserve(200);
        for v in &row[1..] {
            line.push(',');
            // Display of f64 is the shortest string that reads back exactly.
            line.push_str(&v.to_string());
        }
        writeln!(self.out, "{line}")?;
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

impl Observation {
    /// Overwrite with `src`, reusing this observation's buffers.
    pub fn assign(&mut self, src: &Observation) {
        let Observation {
            step,
            t,
            x_contact,
            v_contact,
            q,
            q_dot,
            q_ddot,
            big_q,
            big_q_dot,
            big_q_ddot,
            w_centres,
            w_dot_centres,
            w_points,
            w_dot_points,
            landing_w,
            landing_w_dot,
            p_hydrodynamic,
            p_hydrostatic,
            p_total,
            w_mid,
            p_mid,
            fd_parts,
            td_parts,
            fi_spring,
            fi_damper,
            compression,
            gear,
            events,
            landing_z,
            energy,
        } = self;
        *step = src.step;
        *t = src.t;
        *x_contact = src.x_contact;
        *v_contact = src.v_contact;
        q.clone_from(&src.q);
        q_dot.clone_from(&src.q_dot);
        q_ddot.clone_from(&src.q_ddot);
        big_q.clone_from(&src.big_q);
        big_q_dot.clone_from(&src.big_q_dot);
        big_q_ddot.clone_from(&src.big_q_ddot);
        w_centres.clone_from(&src.w_centres);
        w_dot_centres.clone_from(&src.w_dot_centres);
        w_points.clone_from(&src.w_points);
        w_dot_points.clone_from(&src.w_dot_points);
        landing_w.clone_from(&src.landing_w);
        landing_w_dot.clone_from(&src.landing_w_dot);
        p_hydrodynamic.clone_from(&src.p_hydrodynamic);
        p_hydrostatic.clone_from(&src.p_hydrostatic);
        p_total.clone_from(&src.p_total);
        *w_mid = src.w_mid;
        *p_mid = src.p_mid;
        *fd_parts = src.fd_parts;
        *td_parts = src.td_parts;
        *fi_spring = src.fi_spring;
        *fi_damper = src.fi_damper;
        *compression = src.compression;
        gear.x_contact.clone_from(&src.gear.x_contact);
        gear.compression.clone_from(&src.gear.compression);
        gear.compression_rate.clone_from(&src.gear.compression_rate);
        gear.spring.clone_from(&src.gear.spring);
        gear.damper.clone_from(&src.gear.damper);
        gear.force.clone_from(&src.gear.force);
        gear.in_contact.clone_from(&src.gear.in_contact);
        events.clone_from(&src.events);
        *landing_z = src.landing_z;
        *energy = src.energy;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Times from the step number to Δt's decimals: 1699 × 0.005 is
    /// 8.495000000000001 in floating point, printed 8.495.
    #[test]
    fn times_print_to_the_steps_precision() {
        assert_eq!(1699.0 * 0.005, 8.495000000000001);
        assert_eq!(time_text(1699, 0.005), "8.495");
        assert_eq!(time_text(505, 0.005), "2.525");
        assert_eq!(time_text(0, 0.005), "0.000");
        assert_eq!(time_text(3, 0.0025), "0.0075");
        assert_eq!(time_text(7, 1.0), "7");
        assert_eq!(step_decimals(1e-5), 5);
        assert_eq!(time_of(2.5250000000000004, 0.005), "2.525");
        assert_eq!(
            RunEnd::Interrupted { steps: 505 }.describe(0.005),
            "interrupted after 505 steps (t = 2.525 s)"
        );
        assert_eq!(
            RunEnd::Diverged {
                step: 1699,
                cause: "x".into()
            }
            .describe(0.005),
            "diverged at step 1699 (t = 8.495 s): x"
        );
        assert_eq!(
            RunEnd::Completed { steps: 3 }.describe(0.0025),
            "completed (3 steps, t = 0.0075 s)"
        );
    }
}
