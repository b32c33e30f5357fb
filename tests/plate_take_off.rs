//! A take-off from a plate (issue 28 in 3-D, docs/validation.md §28): the
//! parked start on the plate, lift-off at the lift-off speed, the nose
//! before the mains under the rotation couple, the deck after the last
//! lift-off, and the climb-out that ends the run.

use landing_fsi::observe::plate::{PlateHistory, PlateObservation, PlateSimulation};
use landing_fsi::observe::ContactChange;
use landing_fsi::time::plate_model::PlateModel;
use landing_fsi::{Config, RunEnd};
use serde_json::{json, Value};
use std::sync::atomic::AtomicBool;

const G: f64 = 9.81;

/// A 20 m × 10 m plate (draft 0.5 m, D = 2e7 N m, 8 × 4 functions) on 1 m
/// panels with 4 m of free surface around, the outer 2 m an absorbing
/// zone; a 4 m, 400 kg aircraft parked at X = −6 m on two stiff unilateral
/// units (K = 1e7 N/m each: a static stroke of 0.2 mm), rolling at 1 m/s²
/// for 5 s, the wings carrying the weight at 3 m/s (t = 3 s, X = −1.5 m).
fn take_off() -> Value {
    json!({
        "gravity": G,
        "landing_beam": { "length": 4.0, "bending_stiffness": 1.0e8, "mass_per_length": 100.0, "modes": 4 },
        "floating_plate": { "length": 20.0, "breadth": 10.0, "thickness": 1.0, "draft": 0.5,
                            "bending_stiffness": 2.0e7, "poisson_ratio": 0.3, "mass_per_area": 500.0,
                            "modes": { "x": 8, "y": 4 } },
        "gear": [
            { "name": "main", "position": -1.0, "stiffness": 1.0e7, "damping": 2.0e4, "free_length": 1.0 },
            { "name": "nose", "position": 1.5, "stiffness": 1.0e7, "damping": 2.0e4, "free_length": 1.0 }
        ],
        "gear_contact": "unilateral",
        "lift": { "law": "speed-squared", "reference_speed": 3.0 },
        "start": { "x": -6.0 },
        "motion": [{ "ax": 1.0, "until": { "time": 5.0 } }],
        "water": { "density": 1000.0, "panel_size": 1.0, "margin": 4.0,
                   "absorbing_zone": { "length": 2.0 } },
        "time": { "step": 0.01, "end": 5.0 }
    })
}

fn config(v: &Value) -> Config {
    Config::from_json(&v.to_string())
        .and_then(landing_fsi::plan::resolve)
        .expect("a valid take-off")
}

/// Every step of a run of `v`, and how it ended.
fn run(v: &Value) -> (PlateModel, Vec<PlateObservation>, RunEnd) {
    let model = PlateModel::new(&config(v)).expect("model");
    let mut h = PlateHistory::default();
    let end = PlateSimulation::new(&model)
        .run(&mut h, &AtomicBool::new(false))
        .expect("run");
    (model, h.steps, end)
}

/// One step: what it shows, and the modal displacements and velocities.
struct Step {
    o: PlateObservation,
    q: Vec<f64>,
    q_dot: Vec<f64>,
}

/// Every step of `model`'s run to its end, stepped by hand.
fn steps(model: &PlateModel) -> Vec<Step> {
    let mut sim = PlateSimulation::new(model);
    let keep = |sim: &PlateSimulation<'_>| Step {
        o: sim.observation().clone(),
        q: sim.stepper().modal().as_slice().to_vec(),
        q_dot: sim.stepper().modal_velocity().as_slice().to_vec(),
    };
    let mut out = vec![keep(&sim)];
    while sim.step_number() < model.config.steps() {
        sim.advance().expect("a step");
        out.push(keep(&sim));
    }
    out
}

/// (unit, time) of every lift-off in the run.
fn lift_offs(s: &[PlateObservation]) -> Vec<(usize, f64)> {
    s.iter()
        .flat_map(|o| o.events.iter())
        .filter(|e| e.kind == ContactChange::LiftOff)
        .map(|e| (e.unit, e.t_crossing))
        .collect()
}

/// (b) Parked and settled on the plate, the units carry the weight; with
/// the lift (V/V_LOF)² W and stiff gear each lifts off once, within one
/// step of the time V reaches V_LOF (t = 3 s).
#[test]
fn stiff_gear_lifts_off_the_plate_at_the_lift_off_speed() {
    let (model, s, _) = run(&take_off());
    let weight = 400.0 * G;
    let carried: f64 = s[0].gear.force.iter().sum();
    println!("parked: the units carry {carried:.6} N of −{weight} N");
    assert!((carried + weight).abs() < 1e-6 * weight, "{carried}");
    let t_lof = model
        .motion
        .first_reaching(3.0, 5.0)
        .expect("reaches V_LOF");
    assert!((t_lof - 3.0).abs() < 1e-12);
    let offs = lift_offs(&s);
    println!("lift-offs {offs:?} (V = V_LOF at {t_lof} s)");
    assert_eq!(offs.len(), 2, "each unit once, no re-contact: {offs:?}");
    for (unit, t) in offs {
        assert!(
            (t - t_lof).abs() <= model.config.time.step,
            "unit {unit} lifts off at {t} s"
        );
    }
}

/// With the rotation couple from V_R = 2.4 m/s (t = 2.4 s), before the
/// wings carry the weight, the nose unloads and lifts off first, in the
/// step the couple begins (measured at 2.393 s, the force's zero crossing
/// interpolated in the step that ends at 2.40 s), and the mains after it
/// (issue 28's order; measured 3.98 s, the aircraft pivoting on them past
/// V_LOF), each once.
#[test]
fn under_the_rotation_couple_the_nose_lifts_off_before_the_mains() {
    let mut v = take_off();
    v["rotation"] = json!({ "speed": 2.4, "moment": 4000.0 });
    let (_, s, _) = run(&v);
    let offs = lift_offs(&s);
    println!("lift-offs (unit, t): {offs:?}");
    assert_eq!(offs.len(), 2, "{offs:?}");
    assert_eq!((offs[0].0, offs[1].0), (1, 0), "the nose (1) first");
    assert!(offs[0].1 > 2.4 - 0.01 && offs[0].1 < offs[1].1 - 0.05);
}

/// (c) After the last lift-off every unit's force is exactly 0; the
/// aircraft's own energy (its modal kinetic and strain terms, less the
/// constant loads' potential) then changes only by the lift's work, to
/// round-off (nothing passes between it and the deck); the deck and water
/// lose energy, and the zone takes it up. The balance with the zone closes
/// to the step's O(Δt²): the zone's loss is a trapezoid of N₁φ̇² (the
/// residual is 4.8e-5 of what the zone took, measured; asserted 1e-3).
#[test]
fn after_lift_off_the_plate_only_loses_energy_to_the_zone() {
    let model = PlateModel::new(&config(&take_off())).expect("model");
    let s = steps(&model);
    let st = &model.structure;
    let nl = st.n_landing();
    let obs: Vec<PlateObservation> = s.iter().map(|x| x.o.clone()).collect();
    let last_off = lift_offs(&obs).iter().map(|o| o.1).fold(0.0, f64::max);
    let after: Vec<&Step> = s.iter().filter(|x| x.o.t > last_off + 0.01).collect();
    assert!(after.len() > 150, "{} steps after lift-off", after.len());
    let air = |x: &Step| -> f64 {
        (0..nl)
            .map(|i| {
                0.5 * st.mass[i] * x.q_dot[i] * x.q_dot[i] + 0.5 * st.stiffness[i] * x.q[i] * x.q[i]
                    - st.constant_load_landing[i] * x.q[i]
            })
            .sum()
    };
    let deck = |x: &Step| x.o.energy.total - air(x);
    let absorbed = |x: &Step| x.o.energy.zone_absorbed.expect("a zone");
    let mut unexplained = 0.0f64;
    for w in after.windows(2) {
        assert!(
            w[1].o.gear.force.iter().all(|&f| f == 0.0),
            "a unit carries {:?} at {} s",
            w[1].o.gear.force,
            w[1].o.t
        );
        let change = (deck(w[1]) + absorbed(w[1])) - (deck(w[0]) + absorbed(w[0]));
        let residual = w[1].o.energy.residual - w[0].o.energy.residual;
        unexplained = unexplained.max((change - residual).abs());
    }
    let (first, last) = (after[0], after[after.len() - 1]);
    let air_scale = after
        .iter()
        .map(|x| air(x).abs().max(x.o.energy.lift_work.abs()))
        .fold(0.0, f64::max);
    let took = absorbed(last);
    let residual = last.o.energy.residual;
    println!(
        "after the last lift-off at {last_off:.3} s: deck and water {:.4e} → {:.4e} J; the zone took {took:.4e} J in all; the balance's residual {residual:.3e} J; unexplained per step {unexplained:.2e} J of the aircraft's {air_scale:.3e} J",
        deck(first),
        deck(last)
    );
    assert!(unexplained <= 1e-12 * air_scale, "{unexplained:e}");
    assert!(deck(last) < deck(first), "the deck gained energy");
    assert!(absorbed(last) > absorbed(first));
    assert!(residual.abs() < 1e-3 * took, "{residual:e} vs {took:e}");
}

/// The climb-out: once every unit is off the deck and the aircraft's
/// centre is `start.climb_out_height` above its parked start the run ends,
/// completed, before `time.end`.
#[test]
fn the_climb_out_ends_a_plate_run_at_the_stated_height() {
    let mut v = take_off();
    v["start"]["climb_out_height"] = json!(0.05);
    let (model, s, end) = run(&v);
    let RunEnd::Completed { steps } = end else {
        panic!("{end}")
    };
    let (z0, last) = (s[0].landing_z, s.last().unwrap());
    println!(
        "climbed {:.4} m at t = {:.2} s ({steps} of {} steps)",
        last.landing_z - z0,
        last.t,
        model.config.steps()
    );
    assert_eq!(steps + 1, s.len());
    assert!(steps < model.config.steps());
    assert!(last.gear.in_contact.iter().all(|&c| !c) && last.landing_z - z0 >= 0.05);
    assert!(s[s.len() - 2].landing_z - z0 < 0.05);
    // `check` times the roll: the lift-off speed, the critical speed.
    let text = landing_fsi::tools::plate_check::PlateCheckReport::new(&model.config).to_string();
    assert!(
        text.contains("lift-off        the lift reaches the weight at t = 3.000 s at X = -1.500 m"),
        "{text}"
    );
    assert!(text.contains("climb-out       the run ends once every unit is off the deck and the aircraft is 0.05 m above its parked start"));
    assert!(text.contains("critical speed  the flexural–gravity waves' minimum phase speed"));
}
