//! Every gear unit at one step, whatever the platform: its contact point,
//! compression, forces and whether it acts, and the contact changes since
//! the step before with the time each happened.

use crate::observe::observation::{ContactChange, ContactEvent, GearObservation};
use crate::time::coupled::Coupled;
use crate::time::stepper::{GearState, Stepper};

/// Every unit of the state of `sim` into `gear_obs`, its contact changes
/// into `events`; returns the acting units' spring and damper forces
/// summed (N, per unit width in 2-D) and the largest compression (m).
pub(crate) fn observe_gear<M: Coupled>(
    sim: &Stepper<'_, M>,
    gear_obs: &mut GearObservation,
    events: &mut Vec<ContactEvent>,
) -> (f64, f64, f64) {
    let m = sim.model();
    let st = m.structure();
    let step = sim.step_number();
    let t = sim.time();
    let xc = m.motion().position(t);
    let prev_gear = sim.previous_gear();
    let gs = sim.gear();
    let (mut spring, mut damper) = (0.0, 0.0);
    let mut compression = f64::NEG_INFINITY;
    events.clear();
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
            events.push(ContactEvent {
                unit: u,
                kind: if acts {
                    ContactChange::Touchdown
                } else {
                    ContactChange::LiftOff
                },
                t_crossing: crossing_time(
                    t - m.scheme().dt,
                    m.scheme().dt,
                    unit,
                    prev_gear,
                    u,
                    (e, gs.force[u]),
                ),
            });
        }
    }
    // No units (no aircraft): nothing compressed.
    let compression = if st.gear.units.is_empty() {
        0.0
    } else {
        compression
    };
    (spring, damper, compression)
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
