//! The structure's side of the energy balance (D8), shared by every
//! model: what the modal state stores (kinetic, strain, hydrostatic, the
//! gear's springs, gravity's potential) and the work done on it over a
//! step by the gear's dampers, the contact sliding along the deck, the
//! units touching down or lifting off, the aerodynamic loads and the
//! scheme itself. The water's terms are each model's own
//! ([`crate::observe::line`], [`crate::observe::plate`]), but for the
//! absorbing zone's ledger ([`ZoneLedger`]), which both keep alike.

use crate::observe::observation::Energy;
use crate::time::coupled::Coupled;
use crate::time::stepper::Stepper;

/// The structure's stored energy of the state of `sim` into `e`.
pub(crate) fn stored_structure_energy<M: Coupled>(sim: &Stepper<'_, M>, e: &mut Energy) {
    let st = sim.model().structure();
    let (nl, n) = (st.n_landing(), st.dim());
    let (x, xd) = (sim.modal(), sim.modal_velocity());
    let (xs, vs) = (x.as_slice(), xd.as_slice());
    let gs = sim.gear();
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
}

/// The work terms of `prev` carried on into `e` with this step's: the
/// dampers', the sliding contact's, the switching units', the lift's and
/// the scheme's (a step after the first).
pub(crate) fn carry_work<M: Coupled>(sim: &Stepper<'_, M>, prev: &Energy, e: &mut Energy) {
    let m = sim.model();
    let st = m.structure();
    let n = st.dim();
    let t = sim.time();
    let (x, xd) = (sim.modal(), sim.modal_velocity());
    let (xs, vs) = (x.as_slice(), xd.as_slice());
    let (prev_x, prev_xd, _) = sim.previous();
    let prev_gear = sim.previous_gear();
    let gs = sim.gear();
    e.damper_dissipated = prev.damper_dissipated;
    e.contact_work = prev.contact_work;
    e.gear_switching = prev.gear_switching;
    e.lift_work = prev.lift_work;
    let dt = m.scheme().dt;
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
        let (mut vbar_g0, mut vbar_g1, mut dx_g0, mut dx_g1, mut r0) = (0.0, 0.0, 0.0, 0.0, 0.0);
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
        if m.scheme().weighs_old() {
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
    if m.scheme().weighs_old() {
        e.numerical_dissipated -= sim.scheme_energy_change();
    }
    if m.has_lift() {
        // Trapezoidal work of the heave lift load over Δq₁.
        let (l0, l1) = (m.lift_load(t - dt), m.lift_load(t));
        e.lift_work += 0.5 * (l0 + l1) * (xs[0] - prev_x[0]);
    }
    if m.has_rotation() {
        // The rotation couple's, over Δq₂: aerodynamic work too.
        let (r0, r1) = (m.rotation_load(t - dt), m.rotation_load(t));
        e.lift_work += 0.5 * (r0 + r1) * (xs[1] - prev_x[1]);
    }
}

/// The absorbing zone's account (D12): its power (ρ/g)∫N₁φ̇² (W) and
/// spring energy ½(ρ/g)∫N₀φ² (J) at the step seen last, from which each
/// step's `zone_absorbed` follows.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct ZoneLedger {
    power: f64,
    spring: f64,
}

impl ZoneLedger {
    /// The energy the zone has taken up to this step (J): what it
    /// dissipated so far (the trapezoidal rule over the step of `dt` s,
    /// from `prev`, the previous step's figure, none at the first step)
    /// plus what its spring holds now; this step's `power` and `spring`
    /// are kept for the next.
    pub(crate) fn absorbed(&mut self, prev: Option<f64>, dt: f64, power: f64, spring: f64) -> f64 {
        let dissipated = match prev {
            Some(p) => p - self.spring + 0.5 * dt * (self.power + power),
            None => 0.0,
        };
        self.power = power;
        self.spring = spring;
        dissipated + spring
    }
}
