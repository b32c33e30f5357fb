//! The coupled model and its time stepping (paper eq. 44, Appendix A,
//! docs/model.md §7).
//!
//! [`Model`] holds everything fixed for a run (modes, water operator,
//! constant structural matrices); [`Simulation`] holds the state and steps
//! it. Each step: contact position → fluid history h(t) → the small
//! structural solve (A.12) → Newmark updates (A.10, A.11) → the fluid
//! potentials (A.3–A.5) → observations. The step is written once in the
//! weights of [`Scheme`]: Newmark's rule or generalized-α.

use crate::config::{Config, GearContact, InitialState};
use crate::design::DesignBasis;
use crate::fluid::{Water, WaterError, WaterState, WaterWork};
use crate::gear::{solve_small, Gear, MAX_CONTACT_ITERATIONS};
use crate::kinematics::Rollout;
use crate::mesh::{ElementKind, Mesh};
use crate::observe::{
    ContactChange, ContactEvent, Energy, Frame, Observation, Observer, RunEnd, Scales,
};
use crate::scheme::Scheme;
use crate::structure::Structure;
use nalgebra::{DMatrix, DVector};
use std::sync::atomic::{AtomicBool, Ordering};

/// Why a model could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The configuration breaks a rule.
    #[error("{0}")]
    Config(#[from] crate::config::ConfigErrors),
    /// The water operator is singular.
    #[error(transparent)]
    Water(#[from] WaterError),
    /// The structural system matrix cannot be inverted.
    #[error("the structural step matrix K̃ + m6 M̃ + a9 C̃ is singular")]
    SingularStructure,
}

/// Everything fixed during a run.
pub struct Model {
    /// The resolved configuration.
    pub config: Config,
    /// Modes, masses, stiffnesses, gear.
    pub structure: Structure,
    /// The water operator.
    pub water: Water,
    /// The time scheme's weights.
    pub scheme: Scheme,
    /// Prescribed horizontal motion.
    pub rollout: Rollout,
    /// Reference scales.
    pub scales: Scales,
    /// Mode values and derivatives at the output positions, for the
    /// design quantities observers derive (M, V, accelerations).
    pub design: DesignBasis,
    /// C̃0 = C_d C_2, the fluid's constant damping block (M_f × M_f).
    fluid_damping: DMatrix<f64>,
    /// (K0 + m6 M̃ + a9 C̃0)⁻¹: the gear enters each step as a rank-one term.
    system_inverse: DMatrix<f64>,
    /// Floating modes at interface centres (N_S × M_f).
    modes_at_centres: DMatrix<f64>,
    /// Floating modes at the output points.
    modes_at_points: DMatrix<f64>,
    /// Floating modes at X = 0.
    modes_at_mid: DVector<f64>,
    /// Landing modes at the landing output points.
    landing_at_points: DMatrix<f64>,
    /// x̄ of the landing output points (m).
    pub landing_points: Vec<f64>,
    /// Landing modes at the landing beam's centre, ψ(0) (for w(0), D7).
    landing_at_centre: DVector<f64>,
    /// Wing lift's modal load on the heave coordinate at touchdown speed,
    /// ½ f m_l l g (N per unit width); scaled by (V_X/V_X0)² each step.
    lift_at_touchdown: Option<f64>,
    /// ∫ f_m dX and ∫ X f_m dX over the beam (exact).
    mode_integrals: Vec<(f64, f64)>,
    /// Interface elements bracketing X = 0 and the weight of the first (D5).
    mid_pressure: (usize, usize, f64),
}

impl Model {
    /// Validate the configuration and build the model (the expensive setup).
    pub fn new(config: &Config) -> Result<Model, ModelError> {
        let config = config.clone().validated()?;
        let c = &config;
        let structure = Structure::new(c);
        let nm = Scheme::from_config(&c.time);
        let w = &c.water;
        let fb = &c.floating_beam;
        let mesh = Mesh::from_config(c);
        let water = Water::new(mesh, &structure.floating, c, nm)?;
        let (nl, nf) = (structure.n_landing(), structure.n_floating());
        let n = nl + nf;
        let mesh = &water.mesh;
        let ns = mesh.interface.len();
        // C_d C_2 with C_2 the interface rows of C.
        let fluid_damping = DMatrix::from_fn(nf, nf, |i, j| {
            (0..ns)
                .map(|k| water.cd[(i, k)] * water.c[(mesh.interface.start + k, j)])
                .sum()
        });
        let mut s0 = DMatrix::zeros(n, n);
        for i in 0..n {
            s0[(i, i)] = structure.stiffness[i] + nm.m6 * structure.mass[i];
        }
        for i in 0..nf {
            for j in 0..nf {
                s0[(nl + i, nl + j)] += nm.a9 * fluid_damping[(i, j)];
            }
        }
        let system_inverse = s0.try_inverse().ok_or(ModelError::SingularStructure)?;
        let fl = &structure.floating;
        let centres: Vec<f64> = mesh.elements[mesh.interface.clone()]
            .iter()
            .map(|e| e.centre[0])
            .collect();
        let modes_at_centres = DMatrix::from_fn(ns, nf, |i, m| fl.value(m, centres[i]));
        let pts = c.output.floating_points.clone().expect("resolved");
        let modes_at_points = DMatrix::from_fn(pts.len(), nf, |i, m| fl.value(m, pts[i]));
        let modes_at_mid = DVector::from_fn(nf, |m, _| fl.value(m, 0.0));
        let nlp = c.output.landing_points.expect("resolved");
        let half_l = 0.5 * c.landing_beam.length;
        let landing_points: Vec<f64> = (0..nlp)
            .map(|i| -half_l + c.landing_beam.length * i as f64 / (nlp - 1) as f64)
            .collect();
        let landing_at_points = DMatrix::from_fn(nlp, nl, |i, m| {
            structure.landing.value(m, landing_points[i])
        });
        let landing_at_centre = DVector::from_fn(nl, |m, _| structure.landing.value(m, 0.0));
        // A uniform load p along the landing beam loads only heave:
        // p ∫ψ dx̄ = (p l/2) e_1, the weight's own distribution.
        let lift_at_touchdown = c.lift.as_ref().map(|l| {
            0.5 * l.fraction * c.landing_beam.mass_per_length * c.landing_beam.length * c.gravity
        });
        let half = 0.5 * fb.length;
        let mode_integrals = (0..nf)
            .map(|m| (fl.integral(m, -half, half), fl.first_moment(m, -half, half)))
            .collect();
        let mid_pressure = interpolation(&centres, 0.0);
        let design = DesignBasis::new(
            (fl, fb.bending_stiffness),
            (&structure.landing, c.landing_beam.bending_stiffness),
            &pts,
            &centres,
            &landing_points,
            c.gravity,
        )
        .with_gear_units(
            fl,
            &structure.landing,
            &structure
                .gear
                .units
                .iter()
                .map(|u| u.position)
                .collect::<Vec<_>>(),
        );
        let scales = Scales {
            length: fb.draft,
            pressure: w.density * c.gravity * fb.draft,
            force: w.density * c.gravity * fb.draft * c.landing_beam.length,
            moment: w.density * c.gravity * fb.draft * c.landing_beam.length * fb.draft,
        };
        Ok(Model {
            rollout: config.rollout(),
            structure,
            water,
            scheme: nm,
            scales,
            design,
            fluid_damping,
            system_inverse,
            modes_at_centres,
            modes_at_points,
            modes_at_mid,
            landing_at_points,
            landing_points,
            landing_at_centre,
            lift_at_touchdown,
            mode_integrals,
            mid_pressure,
            config,
        })
    }

    /// Number of time steps of the configured run.
    pub fn steps(&self) -> usize {
        self.config.steps()
    }

    /// The boundary mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.water.mesh
    }

    /// Static modal solution of the whole structure under gravity and the
    /// gear preloads with the aircraft parked at `x_contact`, every unit
    /// acting: K̃ x = R.
    pub fn static_solution(&self, x_contact: f64) -> DVector<f64> {
        let st = &self.structure;
        let n = st.dim();
        let nl = st.n_landing();
        let mut k = DMatrix::from_diagonal(&st.stiffness);
        let mut r = DVector::zeros(n);
        r.rows_mut(0, nl).copy_from(&st.constant_load_landing);
        r.rows_mut(nl, n - nl).copy_from(&st.constant_load_floating);
        let mut g = DVector::zeros(n);
        for (u, unit) in st.gear.units.iter().enumerate() {
            st.gear_row(u, x_contact, &mut g);
            k += &g * g.transpose() * unit.spring;
            r += &g * (unit.spring * unit.precompression);
        }
        // A mode with no stiffness and no load (the landing beam's pitch on
        // units all at its centre): hold it at zero.
        for i in 0..n {
            if k.row(i).iter().all(|&v| v == 0.0) {
                k[(i, i)] = 1.0;
            }
        }
        k.lu().solve(&r).expect("static stiffness is regular")
    }

    /// Wing lift's modal load on the landing beam's heave coordinate at
    /// time `t` (N per unit width): ½ f m_l l g (V_X(t)/V_X0)², 0 without lift.
    pub fn lift_load(&self, t: f64) -> f64 {
        match self.lift_at_touchdown {
            Some(l0) => {
                let r = self.rollout.velocity(t) / self.rollout.v0;
                l0 * r * r
            }
            None => 0.0,
        }
    }

    /// Floating-beam deflection W(X) = Φ(X) Q for modal coordinates `q`.
    pub fn floating_deflection(&self, q: &[f64], x: f64) -> f64 {
        q.iter()
            .enumerate()
            .map(|(m, qm)| self.structure.floating.value(m, x) * qm)
            .sum()
    }
}

/// Linear interpolation between ascending sample positions: (i, i+1, w_i).
fn interpolation(xs: &[f64], x: f64) -> (usize, usize, f64) {
    if xs.len() == 1 || x <= xs[0] {
        return (0, 0, 1.0);
    }
    for i in 0..xs.len() - 1 {
        if x <= xs[i + 1] {
            let w = (xs[i + 1] - x) / (xs[i + 1] - xs[i]);
            return (i, i + 1, w);
        }
    }
    let k = xs.len() - 1;
    (k, k, 1.0)
}

/// The state of a run and its stepping.
pub struct Simulation<'m> {
    model: &'m Model,
    step: usize,
    x: DVector<f64>,
    xd: DVector<f64>,
    xdd: DVector<f64>,
    water: WaterState,
    work: WaterWork,
    // scratch (allocated once)
    rhs_base: DVector<f64>,
    rhs: DVector<f64>,
    u: DVector<f64>,
    y: DVector<f64>,
    x_new: DVector<f64>,
    xd_new: DVector<f64>,
    h2: Vec<f64>,
    cdh: Vec<f64>,
    gear: GearState,
    obs: Observation,
    energy0: f64,
    /// x, ẋ, ẍ and the gear of the previous step, for the discrete energy
    /// balance and the contact events.
    prev_x: DVector<f64>,
    prev_xd: DVector<f64>,
    prev_xdd: DVector<f64>,
    prev_gear: GearState,
    /// C_d Φ̇_S of the last observed state (the equation residual's, reused
    /// by generalized-α's r-terms in the next step).
    cd_old: Vec<f64>,
    /// The structure's equation residual M̃ẍ + K̃x − f at this step and the
    /// previous one (generalized-α's numerical dissipation; zero under
    /// Newmark, whose every step satisfies the equation).
    resid: DVector<f64>,
    resid_prev: DVector<f64>,
    /// The absorbing zone's power (ρ/g)∫N₁φ̇² and spring energy
    /// ½(ρ/g)∫N₀φ² at the previous step (D12).
    zone_power: f64,
    zone_spring: f64,
}

/// Per-unit gear state of one step (every vector one entry per unit).
#[derive(Debug, Clone)]
struct GearState {
    /// Rows g_u at this step's contact points.
    rows: Vec<DVector<f64>>,
    /// S0⁻¹ g_u (the step's Woodbury columns).
    z: Vec<DVector<f64>>,
    /// Extension e_u = g_u·x − s_u (m).
    ext: Vec<f64>,
    /// ė_u = g_u·ẋ (m/s).
    ext_rate: Vec<f64>,
    /// ë_u = g_u·ẍ (m/s²), for the contact-time estimate.
    ext_acc: Vec<f64>,
    /// K e + C ė, the force the unit would carry if acting (N).
    force: Vec<f64>,
    /// Whether the unit acts (carries its force) at this step.
    acts: Vec<bool>,
    /// Right-side coefficients c_u = K s + C g_u·u of the step.
    coef: Vec<f64>,
    /// Units in the candidate contact set and the small Woodbury system.
    set: Vec<usize>,
    small: Vec<f64>,
    small_rhs: Vec<f64>,
}

impl GearState {
    fn new(n: usize, units: usize) -> GearState {
        GearState {
            rows: vec![DVector::zeros(n); units],
            z: vec![DVector::zeros(n); units],
            ext: vec![0.0; units],
            ext_rate: vec![0.0; units],
            ext_acc: vec![0.0; units],
            force: vec![0.0; units],
            acts: vec![true; units],
            coef: vec![0.0; units],
            set: Vec::with_capacity(units),
            small: vec![0.0; units * units],
            small_rhs: vec![0.0; units],
        }
    }

    /// Copy of the per-step values of `src` (buffers reused).
    fn assign(&mut self, src: &GearState) {
        for (a, b) in self.rows.iter_mut().zip(&src.rows) {
            a.copy_from(b);
        }
        self.ext.copy_from_slice(&src.ext);
        self.ext_rate.copy_from_slice(&src.ext_rate);
        self.ext_acc.copy_from_slice(&src.ext_acc);
        self.force.copy_from_slice(&src.force);
        self.acts.copy_from_slice(&src.acts);
    }

    /// e, ė and K e + C ė of every unit for the state (x, ẋ).
    fn measure(&mut self, gear: &Gear, x: &DVector<f64>, xd: &DVector<f64>) {
        for (u, unit) in gear.units.iter().enumerate() {
            let e = self.rows[u].dot(x) - unit.precompression;
            let ed = self.rows[u].dot(xd);
            self.ext[u] = e;
            self.ext_rate[u] = ed;
            self.force[u] = unit.spring * e + unit.damper * ed;
        }
    }
}

impl<'m> Simulation<'m> {
    /// The state at t = 0 (eq. 14–16 with the initial accelerations of D2).
    pub fn new(model: &'m Model) -> Simulation<'m> {
        let st = &model.structure;
        let (nl, nf, n) = (st.n_landing(), st.n_floating(), st.dim());
        let water_len = model.water.len();
        let ns = model.mesh().interface.len();
        let units = st.gear.len();
        let mut sim = Simulation {
            model,
            step: 0,
            x: DVector::zeros(n),
            xd: DVector::zeros(n),
            xdd: DVector::zeros(n),
            water: WaterState::rest(water_len),
            work: model.water.work(),
            rhs_base: DVector::zeros(n),
            rhs: DVector::zeros(n),
            u: DVector::zeros(n),
            y: DVector::zeros(n),
            x_new: DVector::zeros(n),
            xd_new: DVector::zeros(n),
            h2: vec![0.0; ns],
            cdh: vec![0.0; nf],
            gear: GearState::new(n, units),
            obs: Observation::with_units(units),
            energy0: 0.0,
            prev_x: DVector::zeros(n),
            prev_xd: DVector::zeros(n),
            prev_xdd: DVector::zeros(n),
            prev_gear: GearState::new(n, units),
            cd_old: vec![0.0; nf],
            resid: DVector::zeros(n),
            resid_prev: DVector::zeros(n),
            zone_power: 0.0,
            zone_spring: 0.0,
        };
        // Landing beam moves rigidly down at V_Z0: w = q₁ f₁ with f₁ = 1/2;
        // its attitude θ, θ̇ is the pitch mode f₂ = √3 x̄/l: q₂ = θ l/√3.
        sim.xd[0] = 2.0 * model.config.touchdown.vz;
        let td = &model.config.touchdown;
        let to_pitch = model.config.landing_beam.length / 3f64.sqrt();
        sim.x[1] = td.pitch * to_pitch;
        sim.xd[1] = td.pitch_rate * to_pitch;
        if td.settled {
            // At rest in the static equilibrium with the aircraft at X_0: the
            // residual below, hence ẍ(0), is round-off.
            sim.x = model.static_solution(model.rollout.position(0.0));
        }
        sim.initial_accelerations(nl);
        sim.observe_state();
        sim.energy0 = sim.obs.energy.total;
        sim.obs.energy.residual = 0.0;
        sim
    }

    fn initial_accelerations(&mut self, nl: usize) {
        let m = self.model;
        let st = &m.structure;
        let n = st.dim();
        let nf = n - nl;
        let x0c = m.rollout.position(0.0);
        for u in 0..st.gear.len() {
            st.gear_row(u, x0c, &mut self.gear.rows[u]);
        }
        self.gear.measure(&st.gear, &self.x, &self.xd);
        // R(0) − K x(0) − Σ_acting g_u (K_u e_u + C_u ė_u); Q̇(0) = 0 so the
        // fluid damping is idle, and only the pitch can displace x(0), which
        // has no stiffness of its own.
        let mut r = DVector::zeros(n);
        r.rows_mut(0, nl).copy_from(&st.constant_load_landing);
        r.rows_mut(nl, nf).copy_from(&st.constant_load_floating);
        r[0] += m.lift_load(0.0);
        for i in 0..n {
            r[i] -= st.stiffness[i] * self.x[i];
        }
        for (u, unit) in st.gear.units.iter().enumerate() {
            let g = &self.gear.rows[u];
            let acts = st.gear.acts(self.gear.ext[u], self.gear.force[u]);
            self.gear.acts[u] = acts;
            if acts {
                let coef = (unit.spring * unit.precompression - unit.damper * g.dot(&self.xd))
                    - unit.spring * g.dot(&self.x);
                r.axpy(coef, g, 1.0);
            }
        }
        let mut mass = DMatrix::from_diagonal(&st.mass);
        let consistent = m.config.time.initial_state == InitialState::Consistent;
        let mesh = m.mesh();
        let offset = mesh.interface.start - mesh.structure_range().start;
        if consistent {
            // Added mass M_a = C_d S_2 of the instantaneous water response.
            let w = &m.water;
            for i in 0..nf {
                for j in 0..nf {
                    let mut acc = 0.0;
                    for k in 0..mesh.interface.len() {
                        acc += w.cd[(i, k)] * w.added_mass_map[(offset + k, j)];
                    }
                    mass[(nl + i, nl + j)] += acc;
                }
            }
        }
        self.xdd = mass.lu().solve(&r).expect("mass matrix is regular");
        if consistent {
            let st_range = mesh.structure_range();
            for (k, i) in st_range.enumerate() {
                let mut acc = 0.0;
                for j in 0..nf {
                    acc += m.water.added_mass_map[(k, j)] * self.xdd[nl + j];
                }
                self.water.phi_dot[i] = acc;
            }
        }
    }

    /// Current step number.
    pub fn step_number(&self) -> usize {
        self.step
    }

    /// Observation of the current state.
    pub fn observation(&self) -> &Observation {
        &self.obs
    }

    /// Water potentials of the current state.
    pub fn water_state(&self) -> &WaterState {
        &self.water
    }

    /// Modal displacement x = [q; Q].
    pub fn modal(&self) -> &DVector<f64> {
        &self.x
    }

    /// The frame observers see for the current state.
    pub fn frame(&self) -> Frame<'_> {
        Frame {
            obs: &self.obs,
            water: &self.water,
            mesh: self.model.mesh(),
            scales: self.model.scales,
            gravity: self.model.config.gravity,
            design: &self.model.design,
        }
    }

    /// Advance one step. On a non-finite state (or a gear contact set that
    /// cannot be made consistent) the step is not taken and the cause is
    /// returned.
    pub fn advance(&mut self) -> Result<(), String> {
        let m = self.model;
        let st = &m.structure;
        let nm = &m.scheme;
        let (nl, n) = (st.n_landing(), st.dim());
        let nf = n - nl;
        let t = (self.step + 1) as f64 * nm.dt;
        let xc = m.rollout.position(t);
        self.prev_x.copy_from(&self.x);
        self.prev_xd.copy_from(&self.xd);
        self.prev_xdd.copy_from(&self.xdd);
        self.prev_gear.assign(&self.gear);
        std::mem::swap(&mut self.resid, &mut self.resid_prev);
        for u in 0..st.gear.len() {
            st.gear_row(u, xc, &mut self.gear.rows[u]);
        }

        // Fluid history h(t) and its interface rows.
        m.water
            .history(&self.water, &self.xd.as_slice()[nl..], &mut self.work);
        let iface = m.mesh().interface.clone();
        self.h2.copy_from_slice(&self.work.h[iface]);
        m.water.cd_times(&self.h2, &mut self.cdh);

        // Right side of A.12 without the gear: R + M̃(m6 x + m7 ẋ + m8 ẍ)
        // + C̃0(a9 x + a10 ẋ + a11 ẍ) (Newmark: m = a).
        for i in 0..n {
            let (x, v, a) = (self.x[i], self.xd[i], self.xdd[i]);
            self.rhs_base[i] = st.mass[i] * (nm.m6 * x + nm.m7 * v + nm.m8 * a);
            self.u[i] = nm.a9 * x + nm.a10 * v + nm.a11 * a;
        }
        for i in 0..nl {
            self.rhs_base[i] += st.constant_load_landing[i];
        }
        if m.lift_at_touchdown.is_some() {
            self.rhs_base[0] += m.lift_load(t);
        }
        for i in 0..nf {
            let mut acc = st.constant_load_floating[i] - self.cdh[i];
            for j in 0..nf {
                acc += m.fluid_damping[(i, j)] * self.u[nl + j];
            }
            self.rhs_base[nl + i] += acc;
        }
        if nm.weighs_old() {
            self.add_old_terms(t - nm.dt);
        }
        // Each acting unit adds c_u g_u to the right and β_u g_u g_uᵀ to the
        // matrix (β = K + a9 C): with S0⁻¹ known, Woodbury over the set.
        for (u, unit) in st.gear.units.iter().enumerate() {
            let g = &self.gear.rows[u];
            self.gear.coef[u] = unit.spring * unit.precompression + unit.damper * g.dot(&self.u);
            self.gear.z[u].gemv(1.0, &m.system_inverse, g, 0.0);
        }
        // The contact set: attached units always act; unilateral ones start
        // from the previous step's set and flip until consistent.
        let mut iterations = 0;
        loop {
            self.solve_with_contact_set();
            if let Some(k) = self.x_new.iter().position(|v| !v.is_finite()) {
                return Err(self.name_coordinate("displacement", k));
            }
            if st.gear.contact == GearContact::Attached {
                break;
            }
            for i in 0..n {
                let dx = self.x_new[i] - self.x[i];
                self.xd_new[i] = nm.a9 * dx - nm.a10 * self.xd[i] - nm.a11 * self.xdd[i];
            }
            self.gear.measure(&st.gear, &self.x_new, &self.xd_new);
            let g = &mut self.gear;
            let wrong = (0..st.gear.len())
                .filter(|&u| !st.gear.consistent(g.acts[u], g.ext[u], g.force[u]))
                .count();
            if wrong == 0 {
                break;
            }
            iterations += 1;
            if iterations >= MAX_CONTACT_ITERATIONS {
                return Err(format!(
                    "the gear's contact set did not settle in {MAX_CONTACT_ITERATIONS} iterations"
                ));
            }
            // Flip every inconsistent unit at first (an active-set Newton
            // step); later only the first, which cannot cycle for long.
            let mut flipped = false;
            for u in 0..st.gear.len() {
                if !st.gear.consistent(g.acts[u], g.ext[u], g.force[u])
                    && (!flipped || iterations <= 4)
                {
                    g.acts[u] = !g.acts[u];
                    flipped = true;
                }
            }
        }
        // A.10, A.11.
        for i in 0..n {
            let dx = self.x_new[i] - self.x[i];
            let (v, a) = (self.xd[i], self.xdd[i]);
            self.xdd[i] = nm.a6 * dx - nm.a7 * v - nm.a8 * a;
            self.xd[i] = nm.a9 * dx - nm.a10 * v - nm.a11 * a;
        }
        self.x.copy_from(&self.x_new);
        m.water
            .advance(&mut self.water, &self.xd.as_slice()[nl..], &mut self.work);
        if let Some(k) = self.xd.iter().position(|v| !v.is_finite()) {
            return Err(self.name_coordinate("velocity", k));
        }
        if let Some(i) = self.water.phi_dot.iter().position(|v| !v.is_finite()) {
            let kind = m.mesh().elements[i].kind;
            return Err(format!(
                "water potential rate φ̇ on element {i} ({kind:?}) is not finite"
            ));
        }
        self.step += 1;
        self.observe_state();
        Ok(())
    }

    /// x_new for the acting units of `self.gear.acts`:
    /// (S0 + Σ β_u g_u g_uᵀ) x = rhs_base + Σ c_u g_u, by Woodbury on S0⁻¹
    /// (Sherman–Morrison for one unit).
    fn solve_with_contact_set(&mut self) {
        let m = self.model;
        let gear = &m.structure.gear;
        let a9 = m.scheme.a9;
        let gs = &mut self.gear;
        self.rhs.copy_from(&self.rhs_base);
        gs.set.clear();
        for u in 0..gear.len() {
            if gs.acts[u] {
                gs.set.push(u);
                self.rhs.axpy(gs.coef[u], &gs.rows[u], 1.0);
            }
        }
        self.y.gemv(1.0, &m.system_inverse, &self.rhs, 0.0);
        self.x_new.copy_from(&self.y);
        let k = gs.set.len();
        if k == 0 {
            return;
        }
        // (I + B GᵀZ) w = B Gᵀ y, x = y − Z w, B = diag(β).
        for (a, &ua) in gs.set.iter().enumerate() {
            let unit = &gear.units[ua];
            let beta = unit.spring + a9 * unit.damper;
            for (b, &ub) in gs.set.iter().enumerate() {
                let d = if a == b { 1.0 } else { 0.0 };
                gs.small[a * k + b] = d + beta * gs.rows[ua].dot(&gs.z[ub]);
            }
            gs.small_rhs[a] = beta * gs.rows[ua].dot(&self.y);
        }
        if !solve_small(&mut gs.small[..k * k], &mut gs.small_rhs[..k], k) {
            // A singular update leaves a non-finite state, reported by name.
            self.x_new.fill(f64::NAN);
            return;
        }
        for (b, &ub) in gs.set.iter().enumerate() {
            self.x_new.axpy(-gs.small_rhs[b], &gs.z[ub], 1.0);
        }
    }

    /// Generalized-α: r times every term of the old state but its inertia
    /// (which is in m8), moved to the right side: the loads at `t0`, minus
    /// the stiffness, gear and water forces of the old state. The water's
    /// force C_d Φ̇_S of the old state is in `cd_old` since its observation
    /// ([`Simulation::structural_residual`]). The water's own r-term
    /// (r C Q̇₀) is in h.
    fn add_old_terms(&mut self, t0: f64) {
        let m = self.model;
        let st = &m.structure;
        let r = m.scheme.r;
        let nl = st.n_landing();
        for i in 0..st.dim() {
            self.rhs_base[i] -= r * st.stiffness[i] * self.x[i];
        }
        for i in 0..nl {
            self.rhs_base[i] += r * st.constant_load_landing[i];
        }
        if m.lift_at_touchdown.is_some() {
            self.rhs_base[0] += r * m.lift_load(t0);
        }
        for (i, &cd) in self.cd_old.iter().enumerate() {
            self.rhs_base[nl + i] += r * (st.constant_load_floating[i] - cd);
        }
        let g = &self.prev_gear;
        for u in 0..st.gear.len() {
            if g.acts[u] {
                self.rhs_base.axpy(-r * g.force[u], &g.rows[u], 1.0);
            }
        }
    }

    /// The structure's equation residual M̃ẍ + K̃x − f(t) of the current
    /// state into `self.resid`, f the loads, the acting units' forces and
    /// the water's −C_d Φ̇_S.
    fn structural_residual(&mut self, t: f64) {
        let m = self.model;
        let st = &m.structure;
        let nl = st.n_landing();
        let iface = m.mesh().interface.clone();
        m.water
            .cd_times(&self.water.phi_dot[iface], &mut self.cd_old);
        for i in 0..st.dim() {
            self.resid[i] = st.mass[i] * self.xdd[i] + st.stiffness[i] * self.x[i];
        }
        for i in 0..nl {
            self.resid[i] -= st.constant_load_landing[i];
        }
        self.resid[0] -= m.lift_load(t);
        for (i, &cd) in self.cd_old.iter().enumerate() {
            self.resid[nl + i] += cd - st.constant_load_floating[i];
        }
        let g = &self.gear;
        for u in 0..st.gear.len() {
            if g.acts[u] {
                self.resid.axpy(g.force[u], &g.rows[u], 1.0);
            }
        }
    }

    fn name_coordinate(&self, what: &str, k: usize) -> String {
        let nl = self.model.structure.n_landing();
        if k < nl {
            format!("landing-beam modal {what} q[{k}] is not finite")
        } else {
            format!("floating-beam modal {what} Q[{}] is not finite", k - nl)
        }
    }

    /// Run to the configured end (or until `stop` is set), feeding
    /// `observer` the initial state and every step.
    ///
    /// The loop runs on a worker of the rayon pool, so each step's two
    /// mirror blocks are shared through the worker's own queue: the loop
    /// allocates nothing.
    pub fn run(
        &mut self,
        observer: &mut dyn Observer,
        stop: &AtomicBool,
    ) -> anyhow::Result<RunEnd> {
        rayon::scope(|_| self.run_here(observer, stop))
    }

    fn run_here(
        &mut self,
        observer: &mut dyn Observer,
        stop: &AtomicBool,
    ) -> anyhow::Result<RunEnd> {
        let total = self.model.steps();
        if self.step == 0 {
            observer.observe(&self.frame())?;
        }
        let end = loop {
            if self.step >= total {
                break RunEnd::Completed { steps: self.step };
            }
            if stop.load(Ordering::Relaxed) {
                break RunEnd::Interrupted { steps: self.step };
            }
            if let Err(cause) = self.advance() {
                break RunEnd::Diverged {
                    step: self.step + 1,
                    cause,
                };
            }
            observer.observe(&self.frame())?;
        };
        observer.finish(&end)?;
        Ok(end)
    }

    /// What the scheme itself changed the structure's energy by over the
    /// last step, beyond the trapezoidal work of every force on it
    /// (docs/model.md §8): with R the equation residual at the step's ends,
    /// ΔE − ½Δxᵀ(f₀ + f₁) = (α_f − ½) Δxᵀ ΔR − Δt² (β − γ/2) Δẍᵀ M̃ ((1 − γ) ẍ₀ + γ ẍ₁),
    /// an identity of the scheme's updates for any (α_m, α_f, β, γ) with
    /// γ = ½ − α_m + α_f. Zero for Newmark's (¼, ½): R = 0 at every step.
    fn scheme_energy_change(&self) -> f64 {
        let sc = &self.model.scheme;
        let mass = &self.model.structure.mass;
        let (mut work, mut inertia) = (0.0, 0.0);
        for i in 0..self.x.len() {
            let dx = self.x[i] - self.prev_x[i];
            let da = self.xdd[i] - self.prev_xdd[i];
            let abar = (1.0 - sc.gamma) * self.prev_xdd[i] + sc.gamma * self.xdd[i];
            work += dx * (self.resid[i] - self.resid_prev[i]);
            inertia += da * mass[i] * abar;
        }
        (sc.alpha_f - 0.5) * work - sc.dt * sc.dt * (sc.beta - 0.5 * sc.gamma) * inertia
    }

    /// Compute every derived quantity of the current state.
    fn observe_state(&mut self) {
        let m = self.model;
        let st = &m.structure;
        let c = &m.config;
        let (nl, n) = (st.n_landing(), st.dim());
        let t = self.step as f64 * m.scheme.dt;
        let xc = m.rollout.position(t);
        let vx = m.rollout.velocity(t);
        // The rows are this step's already; e, ė, K e + C ė of the solved state.
        self.gear.measure(&st.gear, &self.x, &self.xd);
        for u in 0..st.gear.len() {
            self.gear.ext_acc[u] = self.gear.rows[u].dot(&self.xdd);
        }
        if m.scheme.weighs_old() {
            self.structural_residual(t);
        }
        let o = &mut self.obs;
        o.step = self.step;
        o.t = t;
        o.x_contact = xc;
        o.v_contact = vx;
        let xs = self.x.as_slice();
        let vs = self.xd.as_slice();
        let as_ = self.xdd.as_slice();
        set(&mut o.q, &xs[..nl]);
        set(&mut o.q_dot, &vs[..nl]);
        set(&mut o.q_ddot, &as_[..nl]);
        set(&mut o.big_q, &xs[nl..]);
        set(&mut o.big_q_dot, &vs[nl..]);
        set(&mut o.big_q_ddot, &as_[nl..]);
        let bq = &xs[nl..];
        let bqd = &vs[nl..];
        products(
            &m.modes_at_centres,
            bq,
            bqd,
            &mut o.w_centres,
            &mut o.w_dot_centres,
        );
        products(
            &m.modes_at_points,
            bq,
            bqd,
            &mut o.w_points,
            &mut o.w_dot_points,
        );
        products(
            &m.landing_at_points,
            &xs[..nl],
            &vs[..nl],
            &mut o.landing_w,
            &mut o.landing_w_dot,
        );
        o.w_mid = m.modes_at_mid.iter().zip(bq).map(|(f, q)| f * q).sum();
        let mesh = m.mesh();
        let rho = m.water.density;
        let g = c.gravity;
        let ns = mesh.interface.len();
        o.p_hydrodynamic.resize(ns, 0.0);
        o.p_hydrostatic.resize(ns, 0.0);
        o.p_total.resize(ns, 0.0);
        let (mut fd_hd, mut td_hd) = (0.0, 0.0);
        for k in 0..ns {
            let e = &mesh.elements[mesh.interface.start + k];
            let ph = -rho * self.water.phi_dot[mesh.interface.start + k];
            let ps = -rho * g * o.w_centres[k];
            o.p_hydrodynamic[k] = ph;
            o.p_hydrostatic[k] = ps;
            o.p_total[k] = ph + ps;
            fd_hd += ph * e.length;
            td_hd += ph * e.length * e.centre[0];
        }
        let (i0, i1, w0) = m.mid_pressure;
        o.p_mid = w0 * o.p_total[i0] + (1.0 - w0) * o.p_total[i1];
        let (mut fd_hs, mut td_hs) = (0.0, 0.0);
        for (k, &(int, mom)) in m.mode_integrals.iter().enumerate() {
            fd_hs -= rho * g * int * bq[k];
            td_hs -= rho * g * mom * bq[k];
        }
        o.fd_parts = (fd_hd, fd_hs);
        o.td_parts = (td_hd, td_hs);

        // The gear: every unit, then the aircraft's totals (D7 signs).
        let gs = &self.gear;
        let gear_obs = &mut o.gear;
        let (mut spring, mut damper) = (0.0, 0.0);
        let mut compression = f64::NEG_INFINITY;
        o.events.clear();
        for (u, unit) in st.gear.units.iter().enumerate() {
            let acts = gs.acts[u];
            let (e, ed) = (gs.ext[u], gs.ext_rate[u]);
            let (fs, fdmp) = if acts {
                (unit.spring * e, unit.damper * ed)
            } else {
                (0.0, 0.0)
            };
            gear_obs.x_contact[u] = xc + unit.position;
            gear_obs.compression[u] = -e;
            gear_obs.compression_rate[u] = -ed;
            gear_obs.spring[u] = fs;
            gear_obs.damper[u] = fdmp;
            gear_obs.force[u] = fs + fdmp;
            gear_obs.in_contact[u] = acts;
            spring += fs;
            damper += fdmp;
            compression = compression.max(-e);
            if self.step > 0 && acts != self.prev_gear.acts[u] {
                o.events.push(ContactEvent {
                    unit: u,
                    kind: if acts {
                        ContactChange::Touchdown
                    } else {
                        ContactChange::LiftOff
                    },
                    t_crossing: crossing_time(
                        t - m.scheme.dt,
                        m.scheme.dt,
                        unit,
                        &self.prev_gear,
                        u,
                        (e, gs.force[u]),
                    ),
                });
            }
        }
        o.fi_spring = spring;
        o.fi_damper = damper;
        o.compression = compression;
        o.landing_z = m
            .landing_at_centre
            .iter()
            .zip(&xs[..nl])
            .map(|(p, q)| p * q)
            .sum();

        // Energies (D8).
        let mut e = Energy::default();
        for i in 0..n {
            e.kinetic += 0.5 * st.mass[i] * vs[i] * vs[i];
            let k_struct = if i < nl {
                st.stiffness[i]
            } else {
                st.stiffness[i] - st.hydrostatic
            };
            e.strain += 0.5 * k_struct * xs[i] * xs[i];
            if i >= nl {
                e.hydrostatic += 0.5 * st.hydrostatic * xs[i] * xs[i];
            }
        }
        for (u, unit) in st.gear.units.iter().enumerate() {
            if gs.acts[u] {
                e.gear_spring += 0.5 * unit.spring * gs.ext[u] * gs.ext[u];
            }
        }
        e.gravity = -st.constant_load_landing.dot(&self.x.rows(0, nl))
            - st.constant_load_floating.dot(&self.x.rows(nl, n - nl));
        let mut wk = 0.0;
        let mut fs = 0.0;
        for (i, el) in mesh.elements.iter().enumerate() {
            let dphi_dn = match el.kind {
                ElementKind::FreeSurface => {
                    fs += self.water.phi_dot[i] * self.water.phi_dot[i] * el.length;
                    -self.water.phi_ddot[i] / g
                }
                ElementKind::Interface => o.w_dot_centres[i - mesh.interface.start],
                ElementKind::Side => 0.0,
            };
            wk += self.water.phi[i] * dphi_dn * el.length;
        }
        // The zone (D12): φ_n = −(φ̈ + N₁φ̇ + N₀φ)/g on its elements; it
        // takes (ρ/g)∫(N₁φ̇² + N₀φφ̇) from the water.
        let mut zone_power = 0.0;
        let mut zone_spring = 0.0;
        if let Some(z) = &m.water.zone {
            let nw = mesh.len();
            for &l in &z.left {
                for i in [l, nw - 1 - l] {
                    let (p, pd, len) = (
                        self.water.phi[i],
                        self.water.phi_dot[i],
                        mesh.elements[i].length,
                    );
                    wk -= p * (z.n1[i] * pd + z.n0[i] * p) / g * len;
                    zone_power += z.n1[i] * pd * pd * len;
                    zone_spring += z.n0[i] * p * p * len;
                }
            }
            zone_power *= rho / g;
            zone_spring *= 0.5 * rho / g;
        }
        e.water_kinetic = 0.5 * rho * wk;
        e.free_surface = 0.5 * rho / g * fs;
        if m.water.zone.is_some() {
            // Dissipated so far (trapezoid) plus what the spring holds now.
            let prev = self.obs.energy;
            let spring_prev = self.zone_spring;
            let dissipated = if self.step > 0 {
                prev.zone_absorbed.unwrap_or(0.0) - spring_prev
                    + 0.5 * m.scheme.dt * (self.zone_power + zone_power)
            } else {
                0.0
            };
            e.zone_absorbed = Some(dissipated + zone_spring);
            self.zone_power = zone_power;
            self.zone_spring = zone_spring;
        }
        if self.step > 0 {
            let prev = self.obs.energy;
            e.damper_dissipated = prev.damper_dissipated;
            e.contact_work = prev.contact_work;
            e.gear_switching = prev.gear_switching;
            e.lift_work = prev.lift_work;
            let dt = m.scheme.dt;
            // Discrete work of each unit's damper and spring over the step,
            // in the form Newmark's average-acceleration rule balances
            // exactly: forces averaged over the step times the displacement
            // increment Δx = Δt v̄.
            for (u, unit) in st.gear.units.iter().enumerate() {
                let (a0, a1) = (self.prev_gear.acts[u], gs.acts[u]);
                if !a0 && !a1 {
                    continue;
                }
                let (g0, g1) = (&self.prev_gear.rows[u], &gs.rows[u]);
                let (mut vbar_g0, mut vbar_g1, mut dx_g0, mut dx_g1, mut r0) =
                    (0.0, 0.0, 0.0, 0.0, 0.0);
                for i in 0..n {
                    let vbar = 0.5 * (self.prev_xd[i] + vs[i]);
                    let dx = xs[i] - self.prev_x[i];
                    vbar_g0 += vbar * g0[i];
                    vbar_g1 += vbar * g1[i];
                    dx_g0 += dx * g0[i];
                    dx_g1 += dx * g1[i];
                    r0 += g0[i] * self.prev_xd[i];
                }
                let (e0, e1, r1) = (self.prev_gear.ext[u], gs.ext[u], gs.ext_rate[u]);
                let (k, cd) = (unit.spring, unit.damper);
                // The trapezoid's displacement increment: Δt v̄ under
                // Newmark (its Δx, the form it balances to the bit), Δx
                // itself under generalized-α (whose Δx ≠ Δt v̄).
                if m.scheme.weighs_old() {
                    (vbar_g0, vbar_g1) = (dx_g0 / dt, dx_g1 / dt);
                }
                if a0 && a1 {
                    e.damper_dissipated += 0.5 * dt * cd * (vbar_g0 * r0 + vbar_g1 * r1);
                    e.contact_work = e.contact_work + 0.5 * k * (e1 * e1 - e0 * e0)
                        - 0.5 * k * (dx_g0 * e0 + dx_g1 * e1);
                } else {
                    // A unit touched down or lifted off within the step: the
                    // trapezoid takes its force at one end only. What that
                    // leaves unbalanced against the stored ½ K e² is the
                    // switching term (→ 0 with Δt for undamped contact).
                    let (s0, s1) = (f64::from(u8::from(a0)), f64::from(u8::from(a1)));
                    e.damper_dissipated += 0.5 * dt * cd * (s0 * vbar_g0 * r0 + s1 * vbar_g1 * r1);
                    e.gear_switching += 0.5 * k * (s1 * e1 * e1 - s0 * e0 * e0)
                        - 0.5 * k * (s0 * dx_g0 * e0 + s1 * dx_g1 * e1);
                }
            }
            e.numerical_dissipated = prev.numerical_dissipated;
            if m.scheme.weighs_old() {
                e.numerical_dissipated -= self.scheme_energy_change();
            }
            if m.lift_at_touchdown.is_some() {
                // Trapezoidal work of the heave lift load over Δq₁.
                let (l0, l1) = (m.lift_load(t - dt), m.lift_load(t));
                e.lift_work += 0.5 * (l0 + l1) * (xs[0] - self.prev_x[0]);
            }
        }
        e.total = e.kinetic
            + e.strain
            + e.gear_spring
            + e.gravity
            + e.hydrostatic
            + e.water_kinetic
            + e.free_surface;
        e.residual = e.total - self.energy0 + e.damper_dissipated + e.numerical_dissipated
            - e.contact_work
            - e.gear_switching
            - e.lift_work;
        if let Some(z) = e.zone_absorbed {
            e.residual += z;
        }
        self.obs.energy = e;
    }
}

/// When unit `u`'s contact changed between `t0` and `t0 + dt`. Where its
/// gap e changed sign: the root of the Taylor expansion of e from the step
/// before, e₀ + ė₀ s + ë₀ s²/2 (the state before the change, untouched by
/// the new contact force: O(Δt³) for smooth motion); else (a unilateral
/// unit its damper pulled off while still compressed) where the force
/// K e + C ė, expanded the same way to first order, crossed zero. Linear
/// interpolation between the steps where no root lies in the step.
fn crossing_time(
    t0: f64,
    dt: f64,
    unit: &crate::gear::Unit,
    before: &GearState,
    u: usize,
    (e1, f1): (f64, f64),
) -> f64 {
    let (e0, ed0, edd0, f0) = (
        before.ext[u],
        before.ext_rate[u],
        before.ext_acc[u],
        before.force[u],
    );
    let within = |s: f64| (s.is_finite() && (0.0..=dt).contains(&s)).then_some(s);
    let linear = |a: f64, b: f64| (a - b != 0.0).then(|| (a / (a - b)).clamp(0.0, 1.0) * dt);
    let s = if (e0 <= 0.0) != (e1 <= 0.0) {
        // Smallest root in [0, Δt] of e₀ + ė₀ s + ½ ë₀ s².
        let (a, b, c) = (0.5 * edd0, ed0, e0);
        let root = if a.abs() < 1e-300 {
            within(-c / b)
        } else {
            let disc = b * b - 4.0 * a * c;
            if disc < 0.0 {
                None
            } else {
                let q = -0.5 * (b + b.signum() * disc.sqrt());
                let (r1, r2) = (q / a, c / q);
                let (lo, hi) = (r1.min(r2), r1.max(r2));
                within(lo).or_else(|| within(hi))
            }
        };
        root.or_else(|| linear(e0, e1))
    } else {
        let rate = unit.spring * ed0 + unit.damper * edd0;
        within(-f0 / rate).or_else(|| linear(f0, f1))
    };
    t0 + s.unwrap_or(dt)
}

fn set(dst: &mut Vec<f64>, src: &[f64]) {
    dst.clear();
    dst.extend_from_slice(src);
}

/// `out = A x` and `out_dot = A x_dot` in one pass over A's columns (A is
/// column-major: contiguous columns, and A read once for both).
fn products(
    a: &DMatrix<f64>,
    x: &[f64],
    x_dot: &[f64],
    out: &mut Vec<f64>,
    out_dot: &mut Vec<f64>,
) {
    let n = a.nrows();
    out.clear();
    out.resize(n, 0.0);
    out_dot.clear();
    out_dot.resize(n, 0.0);
    for (j, col) in a.column_iter().enumerate() {
        let (c, cd) = (x[j], x_dot[j]);
        let col = col.as_slice();
        for ((o, od), &v) in out.iter_mut().zip(out_dot.iter_mut()).zip(col) {
            *o += v * c;
            *od += v * cd;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::SchemeName;

    /// The one-step map of a parked aircraft (attached gear, no roll-out:
    /// a time-invariant affine map s₁ = A s₀ + b of the whole state x, ẋ,
    /// ẍ, φ, φ̇, φ̈), column by column.
    fn one_step_map(c: &Config) -> DMatrix<f64> {
        let model = Model::new(c).expect("model");
        let (n, nw) = (model.structure.dim(), model.water.len());
        let dim = 3 * n + 3 * nw;
        let state = |sim: &Simulation<'_>| -> DVector<f64> {
            let mut s = DVector::zeros(dim);
            for i in 0..n {
                s[i] = sim.x[i];
                s[n + i] = sim.xd[i];
                s[2 * n + i] = sim.xdd[i];
            }
            for i in 0..nw {
                s[3 * n + i] = sim.water.phi[i];
                s[3 * n + nw + i] = sim.water.phi_dot[i];
                s[3 * n + 2 * nw + i] = sim.water.phi_ddot[i];
            }
            s
        };
        let from = |s: &DVector<f64>| -> DVector<f64> {
            let mut sim = Simulation::new(&model);
            for i in 0..n {
                sim.x[i] = s[i];
                sim.xd[i] = s[n + i];
                sim.xdd[i] = s[2 * n + i];
            }
            for i in 0..nw {
                sim.water.phi[i] = s[3 * n + i];
                sim.water.phi_dot[i] = s[3 * n + nw + i];
                sim.water.phi_ddot[i] = s[3 * n + 2 * nw + i];
            }
            sim.observe_state();
            sim.advance().expect("a step");
            state(&sim)
        };
        let zero = DVector::zeros(dim);
        let b = from(&zero);
        let mut a = DMatrix::zeros(dim, dim);
        for j in 0..dim {
            let mut e = zero.clone();
            e[j] = 1.0;
            a.set_column(j, &(from(&e) - &b));
        }
        a
    }

    fn parked_small(scheme: SchemeName) -> Config {
        let mut c = Config::paper();
        c.water.free_surface_elements_per_side = 40;
        c.water.interface_elements = 20;
        c.floating_beam.modes = 10;
        c.landing_beam.modes = 8;
        c.water.log_kernel_length = None;
        c.water.wetted_surface = crate::config::WettedSurface::Closed;
        c.touchdown.vx = 0.0;
        c.touchdown.ax = 0.0;
        c.touchdown.x = 0.6;
        c.time.scheme = scheme;
        if scheme == SchemeName::GeneralizedAlpha {
            c.time.newmark_alpha = None;
            c.time.newmark_delta = None;
        }
        c
    }

    /// The coupled model's one-step map (both beams' modes, the gear, the
    /// water with its algebraic unknowns on the structure; 360 states):
    /// under generalized-α its oscillating modes have modulus ≤ 1 to 10⁻⁹
    /// and the neutral modes at λ = 1 (a defective eigenvalue: round-off
    /// ε moves it by √ε) stay within 10⁻⁶, while under Newmark the
    /// modes at the Nyquist frequency (λ ≈ −1, the step-to-step ringing)
    /// have |λ| up to 1.00029 a step on this mesh: the trapezoid's neutral
    /// high modes are nudged outward by the non-symmetric water coupling,
    /// and generalized-α damps them (docs/validation.md §17).
    #[test]
    fn coupled_spectral_radius_is_bounded() {
        let eigen = |c: &Config| one_step_map(c).complex_eigenvalues();
        let largest = |ev: &DVector<nalgebra::Complex<f64>>| {
            *ev.iter()
                .max_by(|p, q| p.norm().total_cmp(&q.norm()))
                .unwrap()
        };
        let nm = eigen(&parked_small(SchemeName::Newmark));
        let top = largest(&nm);
        println!(
            "Newmark: spectral radius {:.9} at ωΔt = {:.4}",
            top.norm(),
            top.arg().abs()
        );
        // Newmark's growing Nyquist modes, far beyond both tolerances below.
        assert!(top.norm() > 1.0 + 1e-4 && top.arg().abs() > 3.0, "{top}");
        let nm: Vec<f64> = nm.iter().map(|z| z.norm()).collect();
        let mut best = Vec::new();
        for rho in [0.5, 0.8] {
            let mut c = parked_small(SchemeName::GeneralizedAlpha);
            c.time.rho_infinity = Some(rho);
            let ev = eigen(&c);
            let r = largest(&ev).norm();
            // Away from λ = 1 (the parked system's neutral modes, a defective
            // eigenvalue whose computed position moves by √ε ≈ 1e-8 with
            // the round-off of the map): the oscillating modes.
            let oscillating = ev
                .iter()
                .filter(|z| z.arg().abs() > 0.1)
                .map(|z| z.norm())
                .fold(0.0f64, f64::max);
            let ga: Vec<f64> = ev.iter().map(|z| z.norm()).collect();
            println!(
                "ρ∞ = {rho}: spectral radius {r:.12}, of the oscillating modes {oscillating:.12}; \
                 moduli above 0.99: {} (Newmark {})",
                ga.iter().filter(|&&m| m > 0.99).count(),
                nm.iter().filter(|&&m| m > 0.99).count()
            );
            assert!(
                oscillating <= 1.0 + 1e-9,
                "ρ∞ = {rho}: oscillating modes' radius {oscillating}"
            );
            assert!(r <= 1.0 + 1e-6, "ρ∞ = {rho}: spectral radius {r}");
            best.push(ga);
        }
        // Fewer eigenvalues near the unit circle: the unresolved modes are
        // damped (Newmark keeps them at modulus 1).
        let near = |m: &[f64]| m.iter().filter(|&&v| v > 0.99).count();
        assert!(
            near(&best[1]) < near(&nm),
            "{} vs {}",
            near(&best[1]),
            near(&nm)
        );
    }
}
