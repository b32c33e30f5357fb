//! What a step of the beam on a line of boundary elements shows (the
//! paper's model): profiles of both beams, pressures and their resultants
//! on the wetted interface, every gear unit and its contact events, and
//! the energy balance (D5–D8), derived from the stepper's state.

use crate::observe::gear::observe_gear;
use crate::observe::observation::{Energy, Observation};
use crate::observe::work::{carry_work, stored_structure_energy, ZoneLedger};
use crate::time::stepper::Stepper;
use crate::water::mesh::ElementKind;
use nalgebra::DMatrix;

/// The running part of the observation: what the energy balance carries
/// from step to step beyond the observation itself.
#[derive(Debug, Clone, Default)]
pub struct LineObservation {
    /// The stored energy of the initial state (J per unit width).
    energy0: f64,
    /// The absorbing zone's account (D12).
    zone: ZoneLedger,
    /// Incident waves: u_I on the structure's elements, φ̇_I at the
    /// interface centres, the Froude–Krylov load C_d φ̇_I on the modes and
    /// the disturbance's source power Σ ℓ φ̇_D u_I, at this step (and the
    /// last two at the previous one).
    u_incident: Vec<f64>,
    phi_dot_incident: Vec<f64>,
    froude_krylov: Vec<f64>,
    froude_krylov_prev: Vec<f64>,
    source_power: f64,
}

impl LineObservation {
    /// The observation of the initial state of `sim`, and the running part
    /// that continues it.
    pub fn start(sim: &Stepper<'_>) -> (LineObservation, Observation) {
        let mut running = LineObservation::default();
        let mut obs = Observation::with_units(sim.model().structure.gear.len());
        running.update(sim, &mut obs);
        running.energy0 = obs.energy.total;
        obs.energy.residual = 0.0;
        (running, obs)
    }

    /// Every derived quantity of the state `sim` into `obs` (which holds
    /// the previous step's, whose energy terms it carries on).
    pub fn update(&mut self, sim: &Stepper<'_>, obs: &mut Observation) {
        let m = sim.model();
        let st = &m.structure;
        let c = &m.config;
        let (nl, n) = (st.n_landing(), st.dim());
        let step = sim.step_number();
        let t = step as f64 * m.scheme.dt;
        let xc = m.motion.position(t);
        let vx = m.motion.velocity(t);
        let (x, xd, xdd) = (sim.modal(), sim.modal_velocity(), sim.modal_acceleration());
        let (prev_x, _, _) = sim.previous();
        let water = sim.water_state();
        let o = &mut *obs;
        o.step = step;
        o.t = t;
        o.x_contact = xc;
        o.v_contact = vx;
        let xs = x.as_slice();
        let vs = xd.as_slice();
        let as_ = xdd.as_slice();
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
        let waves = m.water.waves.as_ref();
        if let Some(wv) = waves {
            self.phi_dot_incident.resize(ns, 0.0);
            wv.interface_potential.rate(t, &mut self.phi_dot_incident);
            self.u_incident.resize(wv.normal_velocity.len(), 0.0);
            wv.normal_velocity.value(t, &mut self.u_incident);
            o.eta_incident.resize(wv.free_surface_potential.len(), 0.0);
            wv.free_surface_potential.rate(t, &mut o.eta_incident);
            o.eta_incident.iter_mut().for_each(|e| *e /= -g);
        }
        let (mut fd_hd, mut td_hd) = (0.0, 0.0);
        for k in 0..ns {
            let e = &mesh.elements[mesh.interface.start + k];
            let phi_dot = water.phi_dot[mesh.interface.start + k];
            // Calm water keeps its own arithmetic (no + 0.0, which would
            // turn a −0.0 into +0.0).
            let ph = match waves {
                Some(_) => -rho * (phi_dot + self.phi_dot_incident[k]),
                None => -rho * phi_dot,
            };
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
        (o.fi_spring, o.fi_damper, o.compression) = observe_gear(sim, &mut o.gear, &mut o.events);
        o.landing_z = m
            .landing_at_centre
            .iter()
            .zip(&xs[..nl])
            .map(|(p, q)| p * q)
            .sum();

        // Energies (D8).
        let mut e = Energy::default();
        stored_structure_energy(sim, &mut e);
        let mut wk = 0.0;
        let mut fs = 0.0;
        // With waves the water state is the disturbance: on the structure
        // ∂φ_D/∂n = V_n − u_I.
        let st0 = mesh.structure_range().start;
        let mut source_power = 0.0;
        for (i, el) in mesh.elements.iter().enumerate() {
            let mut dphi_dn = match el.kind {
                ElementKind::FreeSurface => {
                    fs += water.phi_dot[i] * water.phi_dot[i] * el.length;
                    -water.phi_ddot[i] / g
                }
                ElementKind::Interface => o.w_dot_centres[i - mesh.interface.start],
                ElementKind::Side => 0.0,
            };
            if waves.is_some() && el.kind != ElementKind::FreeSurface {
                let u = self.u_incident[i - st0];
                source_power += water.phi_dot[i] * u * el.length;
                dphi_dn -= u;
            }
            wk += water.phi[i] * dphi_dn * el.length;
        }
        if let Some(wv) = waves {
            // The incident waves' work: the Froude–Krylov load's over ΔQ (the
            // form Newmark balances), the source power's by the trapezoid.
            std::mem::swap(&mut self.froude_krylov, &mut self.froude_krylov_prev);
            self.froude_krylov.resize(n - nl, 0.0);
            wv.froude_krylov.rate(t, &mut self.froude_krylov);
            let work = if step > 0 {
                let mut fk = 0.0;
                for (k, (f0, f1)) in self
                    .froude_krylov_prev
                    .iter()
                    .zip(&self.froude_krylov)
                    .enumerate()
                {
                    fk -= 0.5 * (f0 + f1) * (xs[nl + k] - prev_x[nl + k]);
                }
                let source = -rho * 0.5 * m.scheme.dt * (self.source_power + source_power);
                obs.energy.incident_work.unwrap_or(0.0) + fk + source
            } else {
                0.0
            };
            e.incident_work = Some(work);
            self.source_power = source_power;
        }
        // The zone (D12): φ_n = −(φ̈ + N₁φ̇ + N₀φ)/g on its elements; it
        // takes (ρ/g)∫(N₁φ̇² + N₀φφ̇) from the water.
        let mut zone_power = 0.0;
        let mut zone_spring = 0.0;
        if let Some(z) = &m.water.zone {
            let nw = mesh.len();
            for &l in &z.left {
                for i in [l, nw - 1 - l] {
                    let (p, pd, len) = (water.phi[i], water.phi_dot[i], mesh.elements[i].length);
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
            let prev = (step > 0).then(|| obs.energy.zone_absorbed.unwrap_or(0.0));
            e.zone_absorbed = Some(
                self.zone
                    .absorbed(prev, m.scheme.dt, zone_power, zone_spring),
            );
        }
        if step > 0 {
            carry_work(sim, &obs.energy, &mut e);
        }
        e.close(self.energy0);
        obs.energy = e;
    }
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
