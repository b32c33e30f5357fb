//! What a run shows at one step: the quantities every observer shares,
//! computed once per step from the state ([`crate::observe::line`] for the
//! beam on a line of boundary elements), and the paper's reference scales.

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

impl Scales {
    /// The scales of a configuration: d the floating beam's draft, l the
    /// landing beam's length (the floating beam's without an aircraft: F₀
    /// is then the platform's buoyancy per unit width).
    pub fn of(c: &crate::config::Config) -> Scales {
        let (rho, g) = (c.water.density, c.gravity);
        let l = if c.has_aircraft() {
            c.landing_beam.length
        } else {
            c.floating_beam.length
        };
        let d = c.floating_beam.draft;
        Scales {
            length: d,
            pressure: rho * g * d,
            force: rho * g * d * l,
            moment: rho * g * d * l * d,
        }
    }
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
    /// Work done by the aerodynamic loads so far, the wing lift and the
    /// rotation couple (J per unit width).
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
    /// Work done by the incident waves on the platform and the disturbance
    /// so far: ∫ −ρ ∫_S (φ̇_I V_n + φ̇_D ∂φ_I/∂n) dl dt, the Froude–Krylov
    /// pressure's work on the structure and the incident normal velocity's
    /// on the disturbance (J per unit width); absent in calm water.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub incident_work: Option<f64>,
    /// Sum of the stored terms.
    pub total: f64,
    /// total − total(0) + dissipated (damper and scheme) − contact work −
    /// switching − lift work + zone absorbed − incident work: zero for an
    /// exact energy-consistent scheme.
    pub residual: f64,
}

impl Energy {
    /// The stored total and the balance's residual against the initial
    /// state's total `energy0` (J), with every work term (a zone's and the
    /// incident waves' where present).
    pub(crate) fn close(&mut self, energy0: f64) {
        let e = self;
        e.total = e.kinetic
            + e.strain
            + e.gear_spring
            + e.gravity
            + e.hydrostatic
            + e.water_kinetic
            + e.free_surface;
        e.residual = e.total - energy0 + e.damper_dissipated + e.numerical_dissipated
            - e.contact_work
            - e.gear_switching
            - e.lift_work;
        if let Some(z) = e.zone_absorbed {
            e.residual += z;
        }
        if let Some(w) = e.incident_work {
            e.residual -= w;
        }
    }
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
    pub(crate) fn with_units(n: usize) -> GearObservation {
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
    /// The incident waves' elevation on every free-surface element (m),
    /// in /mesh order; empty in calm water. The disturbance's is −φ̇/g of
    /// the water state.
    pub eta_incident: Vec<f64>,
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
            eta_incident,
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
        eta_incident.clone_from(&src.eta_incident);
    }
}
