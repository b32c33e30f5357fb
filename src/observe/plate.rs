//! What a step of the plate shows (issue 26's outputs): the deck at its
//! centre and under every gear unit, the water's pressure and its
//! resultants on the plate, every unit, the aircraft, and the energy
//! balance; the run loop that feeds them to observers, and the headline
//! history as CSV.
//!
//! Forces here are whole (N, N m), not per unit width as in 2-D.

use crate::observe::frame::RunEnd;
use crate::observe::gear::observe_gear;
use crate::observe::history::{csv_row, HISTORY_COLUMNS, HISTORY_LEN};
use crate::observe::observation::{ContactEvent, Energy, GearObservation, Scales};
use crate::observe::run::{step_loop, Stepping};
use crate::observe::work::{carry_work, stored_structure_energy, ZoneLedger};
use crate::time::plate_model::PlateModel;
use crate::time::stepper::Stepper;
use crate::water::WaterState;
use std::io::Write;
use std::sync::atomic::AtomicBool;

/// The deck under one gear unit (at its contact point).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DeckPoint {
    /// W (m).
    pub w: f64,
    /// Ẅ (m/s²).
    pub w_ddot: f64,
    /// M_x = −D(W_xx + ν W_yy) (N m/m).
    pub m_x: f64,
    /// M_y = −D(W_yy + ν W_xx) (N m/m).
    pub m_y: f64,
}

/// One step of the plate.
#[derive(Debug, Clone, Default)]
pub struct PlateObservation {
    /// Step number and time (s).
    pub step: usize,
    pub t: f64,
    /// Contact position X_C(t) and speed (m, m/s).
    pub x_contact: f64,
    pub v_contact: f64,
    /// W at the plate's centre X = Y = 0 (m).
    pub w_mid: f64,
    /// M_x, M_y, M_xy at the plate's centre (N m/m).
    pub m_mid: [f64; 3],
    /// p_d = −ρφ̇ − ρgW at the centre (the mean of the one, two or four
    /// panels nearest it) (Pa).
    pub p_mid: f64,
    /// The water's heave force ∫∫ p_d dA (N): (hydrodynamic, hydrostatic).
    pub heave_parts: (f64, f64),
    /// Its pitch moment ∫∫ p_d X dA (N m).
    pub pitch_parts: (f64, f64),
    /// Its roll moment ∫∫ p_d Y dA (N m).
    pub roll_parts: (f64, f64),
    /// The acting units' spring and damper forces, summed (N).
    pub fi_spring: f64,
    pub fi_damper: f64,
    /// Largest compression over the units (m).
    pub compression: f64,
    /// Every unit (forces in N).
    pub gear: GearObservation,
    /// The deck under every unit.
    pub deck: Vec<DeckPoint>,
    /// Contact changes at this step.
    pub events: Vec<ContactEvent>,
    /// w(0) and ẅ(0) of the landing beam's centre (m, m/s²).
    pub landing_z: f64,
    pub landing_a: f64,
    /// The aircraft's roll θ_x (rad); 0 when it does not roll.
    pub roll: f64,
    /// Energies (J) and the balance.
    pub energy: Energy,
}

impl PlateObservation {
    /// F_i = spring + damper (N), negative in compression.
    pub fn fi(&self) -> f64 {
        self.fi_spring + self.fi_damper
    }

    /// The headline row in the paper's scales, [`HISTORY_COLUMNS`] order:
    /// F₀ = ρ g d l B (the 2-D F₀ over the plate's breadth), T₀ = F₀ d, and
    /// the centre's M_x over T₀/B (a moment per length, as in 2-D).
    pub fn headline(&self, s: Scales, breadth: f64, gravity: f64) -> [f64; HISTORY_LEN] {
        [
            self.t,
            self.x_contact,
            self.w_mid / s.length,
            self.p_mid / s.pressure,
            (self.heave_parts.0 + self.heave_parts.1) / s.force,
            (self.pitch_parts.0 + self.pitch_parts.1) / s.moment,
            self.fi() / s.force,
            self.landing_z / s.length,
            self.m_mid[0] / (s.moment / breadth),
            self.landing_a / gravity,
        ]
    }
}

/// The paper's scales for a plate: d its draft, l the landing beam's
/// length (the plate's without an aircraft), forces over the breadth B.
pub fn plate_scales(c: &crate::config::Config) -> Scales {
    let fp = c.floating_plate.as_ref().expect("a plate");
    let (rho, g, d) = (c.water.density, c.gravity, fp.draft);
    let l = if c.has_aircraft() {
        c.landing_beam.length
    } else {
        fp.length
    };
    let force = rho * g * d * l * fp.breadth;
    Scales {
        length: d,
        pressure: rho * g * d,
        force,
        moment: force * d,
    }
}

/// One step as a plate's observers see it.
pub struct PlateFrame<'a> {
    /// Derived quantities.
    pub obs: &'a PlateObservation,
    /// Potentials on every panel.
    pub water: &'a WaterState,
    /// The model.
    pub model: &'a PlateModel,
}

/// A sink for the steps of a plate's run.
pub trait PlateObserver: Send {
    /// Called for the initial state and after every step.
    fn observe(&mut self, frame: &PlateFrame<'_>) -> anyhow::Result<()>;
    /// Called once when the run ends, however it ends.
    fn finish(&mut self, _end: &RunEnd) -> anyhow::Result<()> {
        Ok(())
    }
}

/// A run of a [`PlateModel`]: its state, stepped, and the observation of
/// the current step.
pub struct PlateSimulation<'m> {
    stepper: Stepper<'m, PlateModel>,
    obs: PlateObservation,
    energy0: f64,
    /// The landing beam's centre height at t = 0 (m): where a take-off's
    /// climb-out is measured from.
    start_height: f64,
    /// The absorbing zone's account.
    zone: ZoneLedger,
    /// Mode values and derivatives scratch (one entry a plate mode).
    scratch: Vec<f64>,
}

impl<'m> PlateSimulation<'m> {
    /// The state at t = 0, observed.
    pub fn new(model: &'m PlateModel) -> PlateSimulation<'m> {
        let units = model.structure.gear.len();
        let mut sim = PlateSimulation {
            stepper: Stepper::new(model),
            obs: PlateObservation {
                gear: GearObservation::with_units(units),
                deck: vec![DeckPoint::default(); units],
                events: Vec::with_capacity(units),
                ..PlateObservation::default()
            },
            energy0: 0.0,
            start_height: 0.0,
            zone: ZoneLedger::default(),
            scratch: vec![0.0; model.plate().len()],
        };
        sim.update();
        sim.start_height = sim.obs.landing_z;
        sim.energy0 = sim.obs.energy.total;
        sim.obs.energy.residual = 0.0;
        sim
    }

    /// Current step number.
    pub fn step_number(&self) -> usize {
        self.stepper.step_number()
    }

    /// Observation of the current state.
    pub fn observation(&self) -> &PlateObservation {
        &self.obs
    }

    /// The state as the stepper holds it.
    pub fn stepper(&self) -> &Stepper<'m, PlateModel> {
        &self.stepper
    }

    /// Advance one step and observe it; on a non-finite state the step is
    /// not taken and the cause is returned.
    pub fn advance(&mut self) -> Result<(), String> {
        self.stepper.advance()?;
        self.update();
        Ok(())
    }

    /// Run to the configured end (or until `stop` is set), feeding
    /// `observer` the initial state and every step.
    pub fn run(
        &mut self,
        observer: &mut dyn PlateObserver,
        stop: &AtomicBool,
    ) -> anyhow::Result<RunEnd> {
        let total = self.stepper.model().steps();
        let end = step_loop(self, total, stop, |sim| observer.observe(&sim.frame()))?;
        observer.finish(&end)?;
        Ok(end)
    }

    fn frame(&self) -> PlateFrame<'_> {
        PlateFrame {
            obs: &self.obs,
            water: self.stepper.water_state(),
            model: self.stepper.model(),
        }
    }

    /// Every derived quantity of the current state into the observation.
    fn update(&mut self) {
        let sim = &self.stepper;
        let m = sim.model();
        let st = &m.structure;
        let plate = m.plate();
        let fp = m.config.floating_plate.as_ref().expect("a plate");
        let (rho, g) = (m.config.water.density, m.config.gravity);
        let (nl, nb) = (st.n_landing(), st.landing.len());
        let (x, xd, xdd) = (sim.modal(), sim.modal_velocity(), sim.modal_acceleration());
        let (xs, vs, as_) = (x.as_slice(), xd.as_slice(), xdd.as_slice());
        let (bq, bqd, bqdd) = (&xs[nl..], &vs[nl..], &as_[nl..]);
        let water = sim.water_state();
        let o = &mut self.obs;
        o.step = sim.step_number();
        o.t = sim.time();
        o.x_contact = m.motion.position(o.t);
        o.v_contact = m.motion.velocity(o.t);
        o.w_mid = m.modes_at_centre.iter().zip(bq).map(|(f, q)| f * q).sum();
        o.m_mid = plate.moments(bq, 0.0, 0.0, fp.bending_stiffness, fp.poisson_ratio);
        // Pressures and their resultants on the footprint's panels
        // (midpoint rule, as the water's own load C_d).
        let area = m.water.grid().panel.powi(2);
        let footprint = m.water.footprint();
        let (mut heave, mut pitch, mut roll) = ((0.0, 0.0), (0.0, 0.0), (0.0, 0.0));
        let mut p_mid = 0.0;
        for (k, (&i, &(px, py))) in footprint.iter().zip(&m.footprint_centres).enumerate() {
            let w: f64 = (0..bq.len())
                .map(|n| m.modes_at_footprint[(k, n)] * bq[n])
                .sum();
            let (ph, ps) = (-rho * water.phi_dot[i], -rho * g * w);
            heave.0 += ph * area;
            heave.1 += ps * area;
            pitch.0 += ph * area * px;
            pitch.1 += ps * area * px;
            roll.0 += ph * area * py;
            roll.1 += ps * area * py;
            if m.centre_panels.contains(&i) {
                p_mid += ph + ps;
            }
        }
        o.p_mid = p_mid / m.centre_panels.len() as f64;
        (o.heave_parts, o.pitch_parts, o.roll_parts) = (heave, pitch, roll);
        (o.fi_spring, o.fi_damper, o.compression) = observe_gear(sim, &mut o.gear, &mut o.events);
        // The deck under each unit, at its contact point.
        for (u, unit) in st.gear.units.iter().enumerate() {
            let (px, py) = (o.x_contact + unit.position, st.gear.axis_y + unit.lateral);
            let d = &mut o.deck[u];
            if st.gear.over_deck(px) {
                plate.values_into(px, py, &mut self.scratch);
                d.w = self.scratch.iter().zip(bq).map(|(f, q)| f * q).sum();
                d.w_ddot = self.scratch.iter().zip(bqdd).map(|(f, q)| f * q).sum();
                [d.m_x, d.m_y, _] =
                    plate.moments(bq, px, py, fp.bending_stiffness, fp.poisson_ratio);
            } else {
                *d = DeckPoint::default();
            }
        }
        o.landing_z = m
            .landing_at_centre
            .iter()
            .zip(&xs[..nb])
            .map(|(p, q)| p * q)
            .sum();
        o.landing_a = m
            .landing_at_centre
            .iter()
            .zip(&as_[..nb])
            .map(|(p, q)| p * q)
            .sum();
        o.roll = if st.rolls() { xs[nb] } else { 0.0 };

        // Energies (D8): the structure's, then the water's, ½ρ∫φ φ_n over
        // Z = 0 (φ_n the plate's velocity on the footprint, −φ̈/g on the
        // free surface, −(φ̈ + N₁φ̇ + N₀φ)/g in the zone) and ½(ρ/g)∫φ̇²
        // over the free surface; the zone takes (ρ/g)∫(N₁φ̇² + N₀φφ̇), as
        // in 2-D (src/observe/line.rs).
        let mut e = Energy::default();
        stored_structure_energy(sim, &mut e);
        let (mut wk, mut fs) = (0.0, 0.0);
        let wetted = m.water.wetted();
        let mut k = 0;
        for (i, &under) in wetted.iter().enumerate() {
            let dphi_dn = if under {
                let v: f64 = (0..bqd.len())
                    .map(|n| m.modes_at_footprint[(k, n)] * bqd[n])
                    .sum();
                k += 1;
                v
            } else {
                fs += water.phi_dot[i] * water.phi_dot[i];
                -water.phi_ddot[i] / g
            };
            wk += water.phi[i] * dphi_dn;
        }
        let (mut zone_power, mut zone_spring) = (0.0, 0.0);
        if let Some(z) = m.water.zone() {
            for &i in &z.panels {
                let (p, pd) = (water.phi[i], water.phi_dot[i]);
                wk -= p * (z.n1[i] * pd + z.n0[i] * p) / g;
                zone_power += z.n1[i] * pd * pd;
                zone_spring += z.n0[i] * p * p;
            }
            zone_power *= rho / g * area;
            zone_spring *= 0.5 * rho / g * area;
            let prev = (o.step > 0).then(|| o.energy.zone_absorbed.unwrap_or(0.0));
            e.zone_absorbed = Some(
                self.zone
                    .absorbed(prev, m.scheme.dt, zone_power, zone_spring),
            );
        }
        e.water_kinetic = 0.5 * rho * wk * area;
        e.free_surface = 0.5 * rho / g * fs * area;
        if o.step > 0 {
            let prev = o.energy;
            carry_work(sim, &prev, &mut e);
        }
        e.close(self.energy0);
        o.energy = e;
    }
}

impl Stepping for PlateSimulation<'_> {
    fn step_number(&self) -> usize {
        self.stepper.step_number()
    }
    fn advance(&mut self) -> Result<(), String> {
        PlateSimulation::advance(self)
    }
    fn bottomed(&self) -> Option<String> {
        self.stepper.bottomed()
    }
    /// Every unit off the deck and the aircraft's centre
    /// `start.climb_out_height` above where it stood parked, as in 2-D.
    fn climbed_out(&self) -> bool {
        crate::observe::run::climbed_out(
            &self.stepper.model().config,
            &self.obs.gear.in_contact,
            self.obs.landing_z - self.start_height,
        )
    }
}

/// Writes a plate run's headline history as CSV, in the 2-D history's
/// columns ([`HISTORY_COLUMNS`]) and formats.
pub struct PlateCsvHistory<W: Write> {
    out: W,
    dt: f64,
    started: bool,
}

impl<W: Write> PlateCsvHistory<W> {
    /// A writer over `out` for a run of step `dt` (s).
    pub fn new(out: W, dt: f64) -> Self {
        PlateCsvHistory {
            out,
            dt,
            started: false,
        }
    }
}

impl<W: Write + Send> PlateObserver for PlateCsvHistory<W> {
    fn observe(&mut self, frame: &PlateFrame<'_>) -> anyhow::Result<()> {
        if !self.started {
            writeln!(self.out, "{}", HISTORY_COLUMNS.join(","))?;
            self.started = true;
        }
        let c = &frame.model.config;
        let breadth = c.floating_plate.as_ref().expect("a plate").breadth;
        let row = frame.obs.headline(plate_scales(c), breadth, c.gravity);
        writeln!(self.out, "{}", csv_row(frame.obs.step, self.dt, &row))?;
        Ok(())
    }
    fn finish(&mut self, _end: &RunEnd) -> anyhow::Result<()> {
        self.out.flush()?;
        Ok(())
    }
}

/// Several plate observers fed in order.
pub struct PlateFanout<'a>(pub Vec<&'a mut dyn PlateObserver>);

impl PlateObserver for PlateFanout<'_> {
    fn observe(&mut self, frame: &PlateFrame<'_>) -> anyhow::Result<()> {
        self.0.iter_mut().try_for_each(|o| o.observe(frame))
    }
    fn finish(&mut self, end: &RunEnd) -> anyhow::Result<()> {
        self.0.iter_mut().try_for_each(|o| o.finish(end))
    }
}

/// The headline rows and energies kept in memory (tests, summaries).
#[derive(Debug, Clone, Default)]
pub struct PlateHistory {
    /// Every observation, in order.
    pub steps: Vec<PlateObservation>,
    /// How the run ended.
    pub end: Option<RunEnd>,
}

impl PlateObserver for PlateHistory {
    fn observe(&mut self, frame: &PlateFrame<'_>) -> anyhow::Result<()> {
        self.steps.push(frame.obs.clone());
        Ok(())
    }
    fn finish(&mut self, end: &RunEnd) -> anyhow::Result<()> {
        self.end = Some(end.clone());
        Ok(())
    }
}
