//! The coupled step (paper eq. 44, Appendix A, docs/model.md §7), written
//! once over the structure's modal matrices and gear rows
//! ([`crate::structure::modal::Structure`]) and the water's
//! [`Hydrodynamics`] interface, in the weights of [`crate::time::scheme::Scheme`]:
//! Newmark's rule or generalized-α.
//!
//! [`Stepper`] holds a run's state and advances it. Each step: contact
//! position → water history h(t) → the small structural solve (A.12) → the
//! scheme's updates (A.10, A.11) → the water's potentials (A.3–A.5). What a
//! step shows is derived from the state by the observation layer
//! ([`crate::observe`]).

use crate::config::{GearContact, InitialState};
use crate::structure::gear::{solve_small, Gear, MAX_CONTACT_ITERATIONS};
use crate::time::coupled::Coupled;
use crate::time::model::Model;
use crate::water::{Hydrodynamics, WaterState, WaterWork};
use nalgebra::{DMatrix, DVector};

/// The state of a run and its stepping, of the 2-D [`Model`] unless said
/// otherwise.
pub struct Stepper<'m, M: Coupled = Model> {
    model: &'m M,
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
    cdh: Vec<f64>,
    gear: GearState,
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
}

/// Per-unit gear state of one step (every vector one entry per unit).
#[derive(Debug, Clone)]
pub struct GearState {
    /// Rows g_u at this step's contact points.
    pub rows: Vec<DVector<f64>>,
    /// S0⁻¹ g_u (the step's Woodbury columns).
    z: Vec<DVector<f64>>,
    /// Extension e_u = g_u·x − s_u (m).
    pub ext: Vec<f64>,
    /// ė_u = g_u·ẋ (m/s).
    pub ext_rate: Vec<f64>,
    /// ë_u = g_u·ẍ (m/s²), for the contact-time estimate.
    pub ext_acc: Vec<f64>,
    /// K e + C ė, the force the unit would carry if acting (N).
    pub force: Vec<f64>,
    /// Whether the unit acts (carries its force) at this step.
    pub acts: Vec<bool>,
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

impl<'m, M: Coupled> Stepper<'m, M> {
    /// The state at t = 0 (eq. 14–16 with the initial accelerations of D2).
    pub fn new(model: &'m M) -> Stepper<'m, M> {
        let st = model.structure();
        let (nl, nf, n) = (st.n_landing(), st.n_floating(), st.dim());
        let water: &dyn Hydrodynamics = model.hydrodynamics();
        let units = st.gear.len();
        let mut sim = Stepper {
            model,
            step: 0,
            x: DVector::zeros(n),
            xd: DVector::zeros(n),
            xdd: DVector::zeros(n),
            water: WaterState::rest(water.len()),
            work: water.work(),
            rhs_base: DVector::zeros(n),
            rhs: DVector::zeros(n),
            u: DVector::zeros(n),
            y: DVector::zeros(n),
            x_new: DVector::zeros(n),
            xd_new: DVector::zeros(n),
            cdh: vec![0.0; nf],
            gear: GearState::new(n, units),
            prev_x: DVector::zeros(n),
            prev_xd: DVector::zeros(n),
            prev_xdd: DVector::zeros(n),
            prev_gear: GearState::new(n, units),
            cd_old: vec![0.0; nf],
            resid: DVector::zeros(n),
            resid_prev: DVector::zeros(n),
        };
        // Landing beam moves rigidly down at V_Z0: w = q₁ f₁ with f₁ = 1/2;
        // its attitude θ, θ̇ is the pitch mode f₂ = √3 x̄/l: q₂ = θ l/√3.
        if nl > 0 {
            sim.xd[0] = 2.0 * model.config().touchdown.vz;
            let td = &model.config().touchdown;
            let to_pitch = model.config().landing_beam.length / 3f64.sqrt();
            sim.x[1] = td.pitch * to_pitch;
            sim.xd[1] = td.pitch_rate * to_pitch;
        }
        if model.config().touchdown.settled {
            // At rest in the static equilibrium with the aircraft at X_0: the
            // residual below, hence ẍ(0), is round-off.
            sim.x = model
                .structure()
                .static_solution(model.motion().position(0.0));
        }
        sim.initial_accelerations(nl);
        sim.complete_state();
        sim
    }

    fn initial_accelerations(&mut self, nl: usize) {
        let m = self.model;
        let st = m.structure();
        let n = st.dim();
        let nf = n - nl;
        let x0c = m.motion().position(0.0);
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
        if m.has_rotation() {
            r[1] += m.rotation_load(0.0);
        }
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
        let consistent = m.config().time.initial_state == InitialState::Consistent;
        let water: &dyn Hydrodynamics = m.hydrodynamics();
        if consistent {
            // Added mass M_a = C_d S_2 of the instantaneous water response.
            let added = water.added_mass();
            for i in 0..nf {
                for j in 0..nf {
                    mass[(nl + i, nl + j)] += added[(i, j)];
                }
            }
        }
        self.xdd = mass.lu().solve(&r).expect("mass matrix is regular");
        if consistent {
            water.start(&mut self.water, &self.xdd.as_slice()[nl..]);
        }
    }

    /// Current step number.
    pub fn step_number(&self) -> usize {
        self.step
    }

    /// Water potentials of the current state.
    pub fn water_state(&self) -> &WaterState {
        &self.water
    }

    /// Modal displacement x = [q; Q].
    pub fn modal(&self) -> &DVector<f64> {
        &self.x
    }

    /// Modal velocity ẋ.
    pub fn modal_velocity(&self) -> &DVector<f64> {
        &self.xd
    }

    /// Modal acceleration ẍ.
    pub fn modal_acceleration(&self) -> &DVector<f64> {
        &self.xdd
    }

    /// x, ẋ, ẍ of the previous step (the initial state's own at step 0).
    pub fn previous(&self) -> (&DVector<f64>, &DVector<f64>, &DVector<f64>) {
        (&self.prev_x, &self.prev_xd, &self.prev_xdd)
    }

    /// Every gear unit at this step.
    pub fn gear(&self) -> &GearState {
        &self.gear
    }

    /// Every gear unit at the previous step.
    pub fn previous_gear(&self) -> &GearState {
        &self.prev_gear
    }

    /// The model it steps.
    pub fn model(&self) -> &'m M {
        self.model
    }

    /// Time of the current state (s).
    pub fn time(&self) -> f64 {
        self.step as f64 * self.model.scheme().dt
    }

    /// Advance one step. On a non-finite state (or a gear contact set that
    /// cannot be made consistent) the step is not taken and the cause is
    /// returned.
    pub fn advance(&mut self) -> Result<(), String> {
        let m = self.model;
        let st = m.structure();
        let nm = m.scheme();
        let (nl, n) = (st.n_landing(), st.dim());
        let nf = n - nl;
        let t = (self.step + 1) as f64 * nm.dt;
        let xc = m.motion().position(t);
        self.prev_x.copy_from(&self.x);
        self.prev_xd.copy_from(&self.xd);
        self.prev_xdd.copy_from(&self.xdd);
        self.prev_gear.assign(&self.gear);
        std::mem::swap(&mut self.resid, &mut self.resid_prev);
        for u in 0..st.gear.len() {
            st.gear_row(u, xc, &mut self.gear.rows[u]);
        }

        // The water's history h(t) and its load C_d h_S on the modes.
        let water: &dyn Hydrodynamics = m.hydrodynamics();
        water.history(&self.water, &self.xd.as_slice()[nl..], t, &mut self.work);
        water.history_load(&mut self.work, &mut self.cdh);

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
        if m.has_lift() {
            self.rhs_base[0] += m.lift_load(t);
        }
        if m.has_rotation() {
            self.rhs_base[1] += m.rotation_load(t);
        }
        for i in 0..nf {
            let mut acc = st.constant_load_floating[i] - self.cdh[i];
            for j in 0..nf {
                acc += m.fluid_damping()[(i, j)] * self.u[nl + j];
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
            self.gear.z[u].gemv(1.0, m.system_inverse(), g, 0.0);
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
        // A unit still on its wheels where the deck has ended: the take-off
        // left the deck before lift-off (the plan refuses what it foresees).
        if let Some(u) = (0..st.gear.len())
            .find(|&u| self.gear.acts[u] && !st.gear.over_deck(xc + st.gear.units[u].position))
        {
            return Err(format!(
                "gear unit {:?} is still on the ground past the deck's end (X = {:.3} m, the deck ends at ±{} m): the aircraft ran off the deck",
                st.gear.units[u].name,
                xc + st.gear.units[u].position,
                st.gear.deck_half
            ));
        }
        // A.10, A.11.
        for i in 0..n {
            let dx = self.x_new[i] - self.x[i];
            let (v, a) = (self.xd[i], self.xdd[i]);
            self.xdd[i] = nm.a6 * dx - nm.a7 * v - nm.a8 * a;
            self.xd[i] = nm.a9 * dx - nm.a10 * v - nm.a11 * a;
        }
        self.x.copy_from(&self.x_new);
        water.advance(&mut self.water, &self.xd.as_slice()[nl..], &mut self.work);
        if let Some(k) = self.xd.iter().position(|v| !v.is_finite()) {
            return Err(self.name_coordinate("velocity", k));
        }
        if let Some(i) = self.water.phi_dot.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "water potential rate φ̇ on {} is not finite",
                water.describe(i)
            ));
        }
        self.step += 1;
        self.complete_state();
        Ok(())
    }

    /// Why the state just solved cannot go on, if a gear unit has bottomed:
    /// compressed to its free length, the landing beam on the deck, which
    /// a spring–damper gear does not model. Units with neither spring nor
    /// damper carry nothing and are not checked.
    pub fn bottomed(&self) -> Option<String> {
        let gear = &self.model.structure().gear;
        gear.units.iter().enumerate().find_map(|(u, unit)| {
            let compression = -self.gear.ext[u];
            let carries = unit.spring != 0.0 || unit.damper != 0.0;
            (carries && self.gear.acts[u] && compression >= unit.free_length).then(|| {
                format!(
                    "gear unit {:?} bottomed: compressed {compression:.6} m, its free length {} m (the landing beam reached the deck; a stiffer gear, or a smaller sink rate)",
                    unit.name, unit.free_length
                )
            })
        })
    }

    /// What the next step and the observers need of the state just solved:
    /// every unit's extension, its rates and force (the rows are this
    /// step's already), and under generalized-α the equation residual.
    fn complete_state(&mut self) {
        let m = self.model;
        let st = m.structure();
        let t = self.step as f64 * m.scheme().dt;
        self.gear.measure(&st.gear, &self.x, &self.xd);
        for u in 0..st.gear.len() {
            self.gear.ext_acc[u] = self.gear.rows[u].dot(&self.xdd);
        }
        if m.scheme().weighs_old() {
            self.structural_residual(t);
        }
    }

    /// x_new for the acting units of `self.gear.acts`:
    /// (S0 + Σ β_u g_u g_uᵀ) x = rhs_base + Σ c_u g_u, by Woodbury on S0⁻¹
    /// (Sherman–Morrison for one unit).
    fn solve_with_contact_set(&mut self) {
        let m = self.model;
        let gear = &m.structure().gear;
        let a9 = m.scheme().a9;
        let gs = &mut self.gear;
        self.rhs.copy_from(&self.rhs_base);
        gs.set.clear();
        for u in 0..gear.len() {
            if gs.acts[u] {
                gs.set.push(u);
                self.rhs.axpy(gs.coef[u], &gs.rows[u], 1.0);
            }
        }
        self.y.gemv(1.0, m.system_inverse(), &self.rhs, 0.0);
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
    /// ([`Stepper::structural_residual`]). The water's own r-term
    /// (r C Q̇₀) is in h.
    fn add_old_terms(&mut self, t0: f64) {
        let m = self.model;
        let st = m.structure();
        let r = m.scheme().r;
        let nl = st.n_landing();
        for i in 0..st.dim() {
            self.rhs_base[i] -= r * st.stiffness[i] * self.x[i];
        }
        for i in 0..nl {
            self.rhs_base[i] += r * st.constant_load_landing[i];
        }
        if m.has_lift() {
            self.rhs_base[0] += r * m.lift_load(t0);
        }
        if m.has_rotation() {
            self.rhs_base[1] += r * m.rotation_load(t0);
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
        let st = m.structure();
        let nl = st.n_landing();
        let water: &dyn Hydrodynamics = m.hydrodynamics();
        water.load(&self.water, t, &mut self.cd_old);
        for i in 0..st.dim() {
            self.resid[i] = st.mass[i] * self.xdd[i] + st.stiffness[i] * self.x[i];
        }
        for i in 0..nl {
            self.resid[i] -= st.constant_load_landing[i];
        }
        self.resid[0] -= m.lift_load(t);
        if m.has_rotation() {
            self.resid[1] -= m.rotation_load(t);
        }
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
        let nl = self.model.structure().n_landing();
        if k < nl {
            format!("landing-beam modal {what} q[{k}] is not finite")
        } else {
            format!("floating-beam modal {what} Q[{}] is not finite", k - nl)
        }
    }

    /// What the scheme itself changed the structure's energy by over the
    /// last step, beyond the trapezoidal work of every force on it
    /// (docs/model.md §8): with R the equation residual at the step's ends,
    /// ΔE − ½Δxᵀ(f₀ + f₁) = (α_f − ½) Δxᵀ ΔR − Δt² (β − γ/2) Δẍᵀ M̃ ((1 − γ) ẍ₀ + γ ẍ₁),
    /// an identity of the scheme's updates for any (α_m, α_f, β, γ) with
    /// γ = ½ − α_m + α_f. Zero for Newmark's (¼, ½): R = 0 at every step.
    pub fn scheme_energy_change(&self) -> f64 {
        let sc = self.model.scheme();
        let mass = &self.model.structure().mass;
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::config::SchemeName;

    /// The one-step map of a parked aircraft (attached gear, no roll-out:
    /// a time-invariant affine map s₁ = A s₀ + b of the whole state x, ẋ,
    /// ẍ, φ, φ̇, φ̈), column by column.
    fn one_step_map(c: &Config) -> DMatrix<f64> {
        let model = Model::new(c).expect("model");
        let (n, nw) = (model.structure.dim(), model.water.len());
        let dim = 3 * n + 3 * nw;
        let state = |sim: &Stepper<'_>| -> DVector<f64> {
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
            let mut sim = Stepper::new(&model);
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
            sim.complete_state();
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
        let mut c = crate::plan::paper();
        c.water.free_surface_elements_per_side = 40;
        c.water.interface_elements = 20;
        c.floating_beam.modes = 10;
        c.landing_beam.modes = 8;
        c.water.log_kernel_length = None;
        c.water.wetted_surface = crate::config::WettedSurface::Closed;
        c.touchdown.vx = 0.0;
        c.touchdown.ax = Some(0.0);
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
