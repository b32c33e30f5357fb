//! What a step of the beam on a line of boundary elements shows (the
//! paper's model): profiles of both beams, pressures and their resultants
//! on the wetted interface, every gear unit and its contact events, and
//! the energy balance (D5–D8), derived from the stepper's state.

use crate::observe::observation::{ContactChange, ContactEvent, Energy, Observation};
use crate::time::stepper::{GearState, Stepper};
use crate::water::mesh::ElementKind;
use nalgebra::DMatrix;

/// The running part of the observation: what the energy balance carries
/// from step to step beyond the observation itself.
#[derive(Debug, Clone, Default)]
pub struct LineObservation {
    /// The stored energy of the initial state (J per unit width).
    energy0: f64,
    /// The absorbing zone's power (ρ/g)∫N₁φ̇² and spring energy
    /// ½(ρ/g)∫N₀φ² at the previous step (D12).
    zone_power: f64,
    zone_spring: f64,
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
        let (prev_x, prev_xd, _) = sim.previous();
        let prev_gear = sim.previous_gear();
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
        let gs = sim.gear();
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
            if step > 0 && acts != prev_gear.acts[u] {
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
                        prev_gear,
                        u,
                        (e, gs.force[u]),
                    ),
                });
            }
        }
        o.fi_spring = spring;
        o.fi_damper = damper;
        // No units (no aircraft): nothing compressed.
        o.compression = if st.gear.units.is_empty() {
            0.0
        } else {
            compression
        };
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
        e.gravity = -st.constant_load_landing.dot(&x.rows(0, nl))
            - st.constant_load_floating.dot(&x.rows(nl, n - nl));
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
            // Dissipated so far (trapezoid) plus what the spring holds now.
            let prev = obs.energy;
            let spring_prev = self.zone_spring;
            let dissipated = if step > 0 {
                prev.zone_absorbed.unwrap_or(0.0) - spring_prev
                    + 0.5 * m.scheme.dt * (self.zone_power + zone_power)
            } else {
                0.0
            };
            e.zone_absorbed = Some(dissipated + zone_spring);
            self.zone_power = zone_power;
            self.zone_spring = zone_spring;
        }
        if step > 0 {
            let prev = obs.energy;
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
                let (a0, a1) = (prev_gear.acts[u], gs.acts[u]);
                if !a0 && !a1 {
                    continue;
                }
                let (g0, g1) = (&prev_gear.rows[u], &gs.rows[u]);
                let (mut vbar_g0, mut vbar_g1, mut dx_g0, mut dx_g1, mut r0) =
                    (0.0, 0.0, 0.0, 0.0, 0.0);
                for i in 0..n {
                    let vbar = 0.5 * (prev_xd[i] + vs[i]);
                    let dx = xs[i] - prev_x[i];
                    vbar_g0 += vbar * g0[i];
                    vbar_g1 += vbar * g1[i];
                    dx_g0 += dx * g0[i];
                    dx_g1 += dx * g1[i];
                    r0 += g0[i] * prev_xd[i];
                }
                let (e0, e1, r1) = (prev_gear.ext[u], gs.ext[u], gs.ext_rate[u]);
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
                e.numerical_dissipated -= sim.scheme_energy_change();
            }
            if m.lift_at_touchdown.is_some() {
                // Trapezoidal work of the heave lift load over Δq₁.
                let (l0, l1) = (m.lift_load(t - dt), m.lift_load(t));
                e.lift_work += 0.5 * (l0 + l1) * (xs[0] - prev_x[0]);
            }
            if m.rotation.is_some() {
                // The rotation couple's, over Δq₂: aerodynamic work too.
                let (r0, r1) = (m.rotation_load(t - dt), m.rotation_load(t));
                e.lift_work += 0.5 * (r0 + r1) * (xs[1] - prev_x[1]);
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
        if let Some(w) = e.incident_work {
            e.residual -= w;
        }
        obs.energy = e;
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
    unit: &crate::structure::gear::Unit,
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
