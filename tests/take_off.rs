//! Take-off (issue 28): the motion in phases, the parked start, the
//! rotation couple, lift-off and the climb-out, each against a known
//! answer: the phases' closed forms, the lift-off speed, the deck's energy
//! after the last lift-off.

mod common;

use common::run_with;
use landing_fsi::config::AbsorbingZone;
use landing_fsi::observe::{ContactChange, Energy};
use landing_fsi::structure::motion::Motion;
use landing_fsi::Config;
use serde_json::{json, Value};
use std::sync::Mutex;

/// The paper's §7.2 document as a take-off: parked at X = −5 m on its
/// gear (unilateral), a roll at 0.4 m/s² to t = 4 s, the wings carrying the
/// weight at 1.2 m/s (t = 3 s, X = −3.2 m).
fn take_off_doc() -> Value {
    let mut d: Value = serde_json::from_str(landing_fsi::config::PAPER_7_2).unwrap();
    let o = d.as_object_mut().unwrap();
    o.remove("touchdown");
    o.insert("start".into(), json!({ "x": -5.0 }));
    o.insert(
        "motion".into(),
        json!([{ "ax": 0.4, "until": { "time": 4.0 } }]),
    );
    o.insert("gear_contact".into(), json!("unilateral"));
    o.insert(
        "lift".into(),
        json!({ "law": "speed-squared", "reference_speed": 1.2 }),
    );
    d
}

/// `take_off_doc` on one stiff unit (1000 × the paper's K: a static
/// stroke of 9.8 µm) and a 200-element surface, resolved. `edit` changes
/// the document first.
fn take_off(edit: impl FnOnce(&mut Value)) -> Config {
    let mut d = take_off_doc();
    d["gear"] = json!({ "stiffness": 2.0e7, "damping": 3.0e5, "free_length": 0.1 });
    d["water"]["free_surface_elements_per_side"] = json!(200);
    d["water"]["log_kernel_length"] = Value::Null;
    d["time"]["end"] = json!(4.0);
    edit(&mut d);
    let c = Config::from_json(&d.to_string()).expect("a valid take-off");
    landing_fsi::plan::resolve(c).expect("a valid take-off")
}

fn refusal(d: Value) -> String {
    match Config::from_json(&d.to_string()).map(landing_fsi::plan::resolve) {
        Ok(Ok(_)) => panic!("accepted: {d}"),
        Ok(Err(e)) | Err(e) => e.to_string(),
    }
}

/// (a) Position and speed at each phase's end are the closed forms of
/// constant acceleration, to 1e-12; the landing shorthand is today's
/// X_0 + V_0 t + a t²/2 to a stop, bit for bit.
#[test]
fn phase_kinematics_are_exact() {
    let c = take_off(|d| {
        d["start"]["vx"] = json!(0.5);
        d["motion"] = json!([
            { "ax": 0.4, "until": { "time": 1.5 } },
            { "ax": 0.1, "until": { "speed": 1.3 } },
            { "ax": -0.25, "until": { "x": -1.0 } },
            { "ax": 0.0, "until": { "time": 8.0 } }
        ]);
        d["lift"] = Value::Null;
        d["time"]["end"] = json!(9.0);
        d["water"]["free_surface_elements_per_side"] = json!(40);
    });
    let m = Motion::of(&c);
    let ends = m.phase_ends();
    assert_eq!(ends.len(), 4);
    // Phase 1: 1.5 s at 0.4 from (−5, 0.5).
    let (x1, v1) = (-5.0 + 0.5 * 1.5 + 0.5 * 0.4 * 1.5 * 1.5, 0.5 + 0.4 * 1.5);
    // Phase 2: to 1.3 m/s at 0.1: 1.9 s.
    let t2: f64 = 1.5 + (1.3 - v1) / 0.1;
    let x2 = x1 + v1 * (t2 - 1.5) + 0.5 * 0.1 * (t2 - 1.5).powi(2);
    // Phase 3: to X = −1 at −0.25 from (x2, 1.3): the first root.
    let tau = (1.3 - (1.3f64 * 1.3 - 2.0 * 0.25 * (-1.0 - x2)).sqrt()) / 0.25;
    let (t3, v3) = (t2 + tau, 1.3 - 0.25 * tau);
    let expected = [
        (1.5, x1, v1),
        (t2, x2, 1.3),
        (t3, -1.0, v3),
        (8.0, -1.0 + v3 * (8.0 - t3), v3),
    ];
    for (i, (&t, &(te, xe, ve))) in ends.iter().zip(&expected).enumerate() {
        assert!(
            (t - te).abs() <= 1e-12 * te,
            "phase {i} ends at {t}, not {te}"
        );
        let (x, v) = (m.position(t), m.velocity(t));
        assert!(
            (x - xe).abs() <= 1e-12 * (1.0 + xe.abs()),
            "phase {i}: X = {x}, not {xe}"
        );
        assert!(
            (v - ve).abs() <= 1e-12 * (1.0 + ve.abs()),
            "phase {i}: V = {v}, not {ve}"
        );
        // Continuous across the phase's end, from the phase before.
        let before = m.position(t * (1.0 - 1e-15));
        assert!(
            (before - x).abs() < 1e-9,
            "phase {i}: X jumps {before} → {x}"
        );
    }
    // After the last phase the speed holds.
    assert_eq!(m.velocity(8.5), m.velocity(8.0));
    assert_eq!(m.acceleration(8.5), 0.0);
    // When |V| first reaches a speed, and how long it stays within a band.
    let tr = m.first_reaching(1.0, 9.0).unwrap();
    assert!(
        (tr - 1.25).abs() < 1e-12,
        "first reaching 1 m/s at {tr}, not (1 − 0.5)/0.4"
    );
    // Within [1.2, 1.3] m/s: from 1.2 m/s in phase 2 on (phase 3 slows to
    // v3 = 1.22 m/s only), to the end.
    assert!(v3 > 1.2);
    let within = m.time_within(1.2, 1.3, 9.0);
    let expect_within = 9.0 - (1.5 + (1.2 - v1) / 0.1);
    assert!(
        (within - expect_within).abs() < 1e-12,
        "{within} vs {expect_within}"
    );

    // The landing shorthand: the paper's roll-out, bit for bit.
    let p = landing_fsi::plan::paper();
    let m = Motion::of(&p);
    let (x0, v0, a) = (-2.5, 2.0, -0.4);
    for k in 0..=1000 {
        let t = k as f64 * 0.005;
        let ts = t.min(5.0);
        assert_eq!(m.position(t), x0 + v0 * ts + 0.5 * a * ts * ts, "t = {t}");
        let v = if t >= 5.0 { 0.0 } else { v0 + a * t };
        assert_eq!(m.velocity(t), v, "t = {t}");
    }
    assert_eq!(m.stop_time(), Some(5.0));
}

/// A phase that can never end is refused, naming the phase and why; so
/// is a take-off that leaves the deck before lift-off, a landing that
/// rolls off the end, and `start` beside `touchdown`.
#[test]
fn impossible_motions_are_refused_before_the_run() {
    let base = |edit: &dyn Fn(&mut Value)| {
        let mut d = take_off_doc();
        edit(&mut d);
        d
    };
    let e = refusal(base(&|d| {
        d["motion"] = json!([{ "ax": 0.4, "until": { "speed": -1.0 } }])
    }));
    assert!(
        e.contains("motion[0].until") && e.contains("never reached"),
        "{e}"
    );
    let e = refusal(base(
        &|d| d["motion"] = json!([{ "ax": 0.4, "until": { "time": 2.0 } }, { "ax": -0.1, "until": { "time": 1.0 } }]),
    ));
    assert!(
        e.contains("motion[1].until") && e.contains("not after the phase's start at t = 2 s"),
        "{e}"
    );
    let e = refusal(base(&|d| {
        d["motion"] = json!([{ "ax": -0.4, "until": { "x": 3.0 } }]);
        d["start"]["vx"] = json!(1.0);
    }));
    assert!(
        e.contains("motion[0].until") && e.contains("until.x = 3 m is never reached"),
        "{e}"
    );
    // Lift-off at 1.2 m/s needs 1.8 m of roll: from X = 6 the deck (±7.5 m) ends first.
    let e = refusal(base(&|d| d["start"]["x"] = json!(6.0)));
    assert!(
        e.contains("start") && e.contains("before lift-off (V = 1.2 m/s at t = 3 s)"),
        "{e}"
    );
    // Without lift it never lifts off: the whole run must stay on the deck.
    let e = refusal(base(&|d| {
        d["lift"] = Value::Null;
        d["time"]["end"] = json!(10.0);
    }));
    assert!(e.contains("before time.end = 10"), "{e}");
    let e =
        refusal(base(
            &|d| {
                d["touchdown"] = json!({ "x": -2.5, "z": 0.15, "vx": 2.0, "vz": -0.1, "ax": -0.4 })
            },
        ));
    assert!(e.contains("start: stands in place of touchdown"), "{e}");
    let e = refusal(base(&|d| {
        d.as_object_mut().unwrap().remove("motion");
    }));
    assert!(e.contains("start: needs a motion"), "{e}");
    let e = refusal(base(&|d| d["lift"] = json!({ "law": "speed-squared" })));
    assert!(
        e.contains("lift.reference_speed: is needed when the aircraft starts at rest"),
        "{e}"
    );
    // A landing that rolls off the end: the paper's, braking too gently.
    let mut d: Value = serde_json::from_str(landing_fsi::config::PAPER_7_2).unwrap();
    d["touchdown"]["ax"] = json!(-0.1);
    d["touchdown"]["vx"] = json!(3.0);
    let e = refusal(d.clone());
    assert!(
        e.contains("touchdown = x -2.5 vx 3 ax -0.1") && e.contains("leaves the deck"),
        "{e}"
    );
    d["touchdown"]["vx"] = json!(2.0);
    // touchdown.ax and motion together.
    d["touchdown"]["ax"] = json!(-0.4);
    d["motion"] = json!([{ "ax": -0.4, "until": { "speed": 0.0 } }]);
    let e = refusal(d);
    assert!(
        e.contains("touchdown.ax = -0.4: and motion both give the roll-out"),
        "{e}"
    );
}

/// A landing given as phases is the shorthand's run, bit for bit.
#[test]
fn a_landing_in_phases_is_the_shorthand() {
    let mut d: Value = serde_json::from_str(landing_fsi::config::PAPER_7_2).unwrap();
    d["touchdown"].as_object_mut().unwrap().remove("ax");
    d["motion"] = json!([{ "ax": -0.4, "until": { "speed": 0.0 } }]);
    d["water"]["free_surface_elements_per_side"] = json!(100);
    d["time"]["end"] = json!(1.0);
    let phases = landing_fsi::plan::resolve(Config::from_json(&d.to_string()).unwrap()).unwrap();
    d["touchdown"]["ax"] = json!(-0.4);
    d.as_object_mut().unwrap().remove("motion");
    let short = landing_fsi::plan::resolve(Config::from_json(&d.to_string()).unwrap()).unwrap();
    let run = |c: &Config| {
        let out = Mutex::new(Vec::new());
        run_with(c, |f| {
            out.lock()
                .unwrap()
                .push((f.obs.x_contact, f.obs.q.clone(), f.obs.big_q.clone()))
        });
        out.into_inner().unwrap()
    };
    assert_eq!(run(&phases), run(&short));
}

struct Step {
    t: f64,
    x_contact: f64,
    force: Vec<f64>,
    events: Vec<(ContactChange, f64)>,
    energy: Energy,
    q: Vec<f64>,
    q_dot: Vec<f64>,
}

fn steps(c: &Config) -> (landing_fsi::Model, Vec<Step>) {
    let out = Mutex::new(Vec::new());
    let model = run_with(c, |f| {
        let o = f.obs;
        out.lock().unwrap().push(Step {
            t: o.t,
            x_contact: o.x_contact,
            force: o.gear.force.clone(),
            events: o.events.iter().map(|e| (e.kind, e.t_crossing)).collect(),
            energy: o.energy,
            q: o.q.clone(),
            q_dot: o.q_dot.clone(),
        })
    });
    (model, out.into_inner().unwrap())
}

/// (b) With the lift (V/V_LOF)² W and a stiff gear, the settled aircraft
/// carries its weight on the gear, and the unit lifts off within one step
/// of the time V reaches V_LOF (t = 3 s here), once.
#[test]
fn stiff_gear_lifts_off_when_the_speed_reaches_the_lift_off_speed() {
    let c = take_off(|_| {});
    let (model, s) = steps(&c);
    let weight = 20.0 * 1.0 * 9.8;
    // Parked and settled: the unit carries the weight at t = 0.
    assert!(
        (s[0].force[0] + weight).abs() < 1e-6 * weight,
        "F(0) = {}",
        s[0].force[0]
    );
    let offs: Vec<f64> = s
        .iter()
        .flat_map(|x| {
            x.events
                .iter()
                .filter(|e| e.0 == ContactChange::LiftOff)
                .map(|e| e.1)
        })
        .collect();
    let t_lof = model.motion.first_reaching(1.2, 4.0).unwrap();
    assert!((t_lof - 3.0).abs() < 1e-12);
    println!(
        "lift-off at t = {:.5} s (V = V_LOF at {t_lof} s), events {offs:?}",
        offs[0]
    );
    assert_eq!(offs.len(), 1, "one lift-off, no re-contact: {offs:?}");
    assert!(
        (offs[0] - t_lof).abs() <= c.time.step,
        "lift-off at {} s",
        offs[0]
    );
    assert!(s
        .iter()
        .all(|x| (x.x_contact - model.motion.position(x.t)).abs() < 1e-15));
}

/// (c) After the last lift-off every unit's force is exactly 0, and the
/// deck and water's energy (the total less the aircraft's own) changes
/// only by what the absorbing zone takes and the water's own discrete
/// residual (D8, the constant elements'; /energy.residual): the aircraft's
/// energy changes by the lift's work alone, to round-off. Over the climb
/// the deck and water lose energy.
#[test]
fn after_lift_off_the_deck_only_loses_energy_to_the_zone() {
    let c = take_off(|d| {
        d["time"]["end"] = json!(6.0);
        d["motion"] = json!([{ "ax": 0.4, "until": { "speed": 1.5 } }]);
        d["water"]["absorbing_zone"] = json!({ "length": 5.0 });
    });
    assert!(c
        .water
        .absorbing_zone
        .as_ref()
        .is_some_and(|z: &AbsorbingZone| z.length == 5.0));
    let (model, s) = steps(&c);
    let st = &model.structure;
    let nl = st.n_landing();
    let last_off = s
        .iter()
        .filter(|x| x.events.iter().any(|e| e.0 == ContactChange::LiftOff))
        .map(|x| x.t)
        .next_back()
        .expect("it lifts off");
    let air = |x: &Step| -> f64 {
        (0..nl)
            .map(|i| {
                0.5 * st.mass[i] * x.q_dot[i] * x.q_dot[i] + 0.5 * st.stiffness[i] * x.q[i] * x.q[i]
                    - st.constant_load_landing[i] * x.q[i]
            })
            .sum()
    };
    let after: Vec<&Step> = s.iter().filter(|x| x.t > last_off).collect();
    assert!(
        after.len() > 200,
        "{} steps after lift-off at {last_off} s",
        after.len()
    );
    let deck = |x: &Step| x.energy.total - air(x);
    let scale = after.iter().map(|x| deck(x).abs()).fold(0.0, f64::max);
    let absorbed = |x: &Step| x.energy.zone_absorbed.unwrap();
    let (mut unexplained, mut residual_steps) = (0.0f64, 0.0f64);
    for w in after.windows(2) {
        assert!(
            w[1].force.iter().all(|&f| f == 0.0),
            "a unit carries {:?} at {} s",
            w[1].force,
            w[1].t
        );
        let change = (deck(w[1]) + absorbed(w[1])) - (deck(w[0]) + absorbed(w[0]));
        let residual = w[1].energy.residual - w[0].energy.residual;
        unexplained = unexplained.max((change - residual).abs());
        residual_steps = residual_steps.max(residual.abs());
    }
    let (first, last) = (after[0], after[after.len() - 1]);
    println!(
        "after lift-off at {last_off:.3} s: deck+water energy {:.4e} → {:.4e} J/m (largest {scale:.4e}), absorbed {:.4e} J/m; per step, the water's residual moves ≤ {residual_steps:.3e} J/m, what it leaves unexplained ≤ {unexplained:.3e} J/m",
        deck(first),
        deck(last),
        absorbed(last) - absorbed(first)
    );
    // Round-off: the deck's energy is the total less the aircraft's, which
    // grows with its climb (gravity and kinetic terms, and the lift's work,
    // to `air_scale`); a leak of the aircraft's energy into the deck would
    // be of the order of the lift's work in a step.
    let air_scale = after
        .iter()
        .map(|x| air(x).abs().max(x.energy.lift_work.abs()))
        .fold(0.0, f64::max);
    let lift_step = after
        .windows(2)
        .map(|w| (w[1].energy.lift_work - w[0].energy.lift_work).abs())
        .fold(0.0, f64::max);
    println!("aircraft's energy terms up to {air_scale:.4e} J/m, the lift's work in a step up to {lift_step:.4e} J/m");
    assert!(
        unexplained <= 1e-12 * air_scale,
        "the aircraft's energy leaks {unexplained} J/m into the deck in a step"
    );
    assert!(unexplained <= 1e-6 * lift_step);
    assert!(
        deck(last) < deck(first),
        "the deck and water gained energy over the climb"
    );
    assert!(absorbed(last) > absorbed(first));
}

/// `check` says when and where the roll crosses the water's critical
/// speeds and how long it stays within 10 % of each, from the closed form:
/// from rest at a, |V| = c at t = c/a, X = X_0 + c²/(2a), within
/// [0.9 c, 1.1 c] for 0.2 c/a.
#[test]
fn check_times_the_critical_speeds_of_the_roll() {
    // Over 0.1 m of water √(gh) = 0.99 m/s, which the roll to 1.2 m/s crosses.
    let c = take_off(|d| d["water"]["depth"] = json!(0.1));
    let r = landing_fsi::tools::critical_speeds::MotionReport::new(&c, &Motion::of(&c));
    let shallow = r
        .critical_speeds
        .iter()
        .find(|s| s.name.contains("√(gh)"))
        .expect("a finite depth has √(gh)");
    let (cs, a) = ((9.8f64 * 0.1).sqrt(), 0.4);
    assert!((shallow.speed - cs).abs() < 1e-15);
    let [w] = &shallow.crossings[..] else {
        panic!("{:?}", shallow.crossings)
    };
    assert!(
        (w.t - cs / a).abs() < 1e-12 && (w.x - (-5.0 + cs * cs / (2.0 * a))).abs() < 1e-12,
        "{w:?}"
    );
    assert!((shallow.time_within_margin - 0.2 * cs / a).abs() < 1e-12);
    // c_min over a finite depth is at most √(gh), met on the way too.
    let cmin = &r.critical_speeds[0];
    assert!(cmin.speed <= cs && cmin.starts_below);
    let [w] = &cmin.crossings[..] else {
        panic!("{:?}", cmin.crossings)
    };
    assert!((w.t - cmin.speed / a).abs() < 1e-12, "{w:?}");
    // On deep water the paper's deck's c_min (3.3 m/s) is above the roll's 1.2 m/s.
    let deep_c = take_off(|_| {});
    let deep =
        landing_fsi::tools::critical_speeds::MotionReport::new(&deep_c, &Motion::of(&deep_c));
    let [only] = &deep.critical_speeds[..] else {
        panic!("deep water: c_min only")
    };
    assert!(
        only.speed > 3.0
            && only.crossings.is_empty()
            && only.starts_below
            && only.time_within_margin == 0.0
    );
    // Lift-off at V_LOF = 1.2 m/s: t = 3 s, X = −3.2 m.
    let l = r.lift_off_speed.expect("a take-off with lift");
    assert!((l.t - 3.0).abs() < 1e-12 && (l.x + 3.2).abs() < 1e-12);
    let text = landing_fsi::tools::check::CheckReport::new(&c).to_string();
    assert!(text.contains("critical speed  the shallow-water speed √(gh) = 0.9899 m/s: crossed at t = 2.475 s at X = -3.775 m"), "{text}");
    assert!(
        text.contains("lift-off        the lift reaches the weight at t = 3.000 s at X = -3.200 m"),
        "{text}"
    );
}

/// A settled start on unilateral units where one would pull is refused.
#[test]
fn a_settled_start_with_a_unit_that_would_pull_is_refused() {
    let mut d = take_off_doc();
    let o = d.as_object_mut().unwrap();
    // Both units ahead of the mass centre: by the lever rule the outer one
    // would carry −1/3 of the weight.
    o.insert(
        "gear".into(),
        json!([
            { "name": "main", "position": 0.1, "stiffness": 2.0e4, "damping": 1.0e4, "free_length": 0.1 },
            { "name": "nose", "position": 0.4, "stiffness": 2.0e4, "damping": 1.0e4, "free_length": 0.1 }
        ]),
    );
    let e = refusal(d);
    assert!(
        e.contains("gear[1].position")
            && e.contains("leaves gear unit \"nose\" carrying nothing in the settled start"),
        "{e}"
    );
}

/// (d) A slowly accelerating load tracks the steady moving-load response
/// at its instantaneous speed. The soft 100 m-class beam of
/// tests/moving_load.rs (EI = 5e6 N m², 500 kg/m, deep water: c_min =
/// 8.70 m/s, flexural wavelength λ = 2π (ρg/EI)^(-1/4) = 29.9 m), 300 m
/// long, the paper's 1 m aircraft on a soft attached gear, started parked
/// at X = −120 m: 0.15 m/s² to 0.2 c_min, then phases whose acceleration
/// adds 8 % of c_min per wavelength travelled (a = 0.08 c_min V/λ at each
/// phase's start) to 0.65 c_min. W under the load when |V| reaches 0.2,
/// 0.3, …, 0.6 c_min is the infinite beam's steady deflection at that speed
/// (src/water/steady.rs) within 1 %, the tolerance (measured
/// −0.07 … −0.15 %; with 4 % per wavelength on a 500 m beam −0.11 … −0.23 %,
/// so what is left is the discretisation, not the acceleration), and
/// closer to it than to the static (Winkler) deflection, from which the
/// steady one departs by 2.5 % at 0.2 c_min and 31 % at 0.6 c_min.
#[test]
fn a_slowly_accelerating_load_tracks_the_steady_response() {
    let (ei, m, rho, g) = (5e6, 500.0, 1000.0, 9.81);
    let beam = landing_fsi::water::steady::FloatingBeam {
        bending_stiffness: ei,
        mass: m,
        density: rho,
        gravity: g,
        depth: None,
    };
    let cmin = beam.least_phase_speed();
    let lambda = 2.0 * std::f64::consts::PI * (rho * g / ei).powf(-0.25);
    let mut phases = vec![json!({ "ax": 0.15, "until": { "speed": 0.2 * cmin } })];
    let (mut v, mut end) = (0.2 * cmin, 0.2 * cmin / 0.15);
    for target in [0.3, 0.4, 0.5, 0.6, 0.65] {
        let a = 0.08 * cmin * v / lambda;
        phases.push(json!({ "ax": a, "until": { "speed": target * cmin } }));
        end += (target * cmin - v) / a;
        v = target * cmin;
    }
    let doc = json!({
        "gravity": g,
        "landing_beam": { "length": 1.0, "bending_stiffness": 200.0, "mass_per_length": 20.0, "modes": 2 },
        "floating_beam": { "length": 300.0, "thickness": 1.0, "draft": 0.5, "bending_stiffness": ei,
                           "mass_per_length": m, "modes": 180 },
        "gear": { "stiffness": 2000.0, "damping": 200.0, "free_length": 0.5 },
        "start": { "x": -120.0 },
        "motion": phases,
        "water": { "density": rho, "interface_elements": 600, "free_surface_elements_per_side": 1200,
                   "free_surface_element_length": 0.5, "wetted_surface": "waterline",
                   "absorbing_zone": { "length": 500.0 } },
        "time": { "step": 0.01, "end": (end * 100.0).floor() / 100.0 }
    });
    let c = landing_fsi::plan::resolve(Config::from_json(&doc.to_string()).unwrap()).unwrap();
    let out = Mutex::new(Vec::new());
    let model = run_with(&c, |f| {
        out.lock()
            .unwrap()
            .push((f.obs.x_contact, f.obs.big_q.clone()))
    });
    let s = out.into_inner().unwrap();
    let fl = model.structure.floating_beam();
    let p = 20.0 * 1.0 * g;
    let winkler = beam.winkler(p, 0.0);
    for target in [0.2, 0.3, 0.4, 0.5, 0.6] {
        let t = model
            .motion
            .first_reaching(target * cmin, c.time.end)
            .unwrap();
        let (x, q) = &s[(t / c.time.step).round() as usize];
        let w: f64 = (0..fl.len()).map(|k| fl.value(k, *x) * q[k]).sum();
        let u = model.motion.velocity(t);
        let (steady, _) = beam.steady_deflection(p, u, 0.0).expect("below c_min");
        let err = w / steady - 1.0;
        println!(
            "V = {u:.3} m/s ({target} c_min) at t = {t:.2} s, X = {x:.1} m: W {w:.5e} m, steady {steady:.5e} ({:+.3} %), Winkler {winkler:.5e}",
            100.0 * err
        );
        assert!(err.abs() < 0.01, "{target} c_min: {err}");
        assert!((w - steady).abs() < (w - winkler).abs());
    }
}

/// The climb-out ends the run at a stated height: at the first step with
/// every unit off the deck and the aircraft's centre `climb_out_height`
/// above its parked start, completed (before `time.end`).
#[test]
fn the_climb_out_ends_the_run_at_the_stated_height() {
    let c = take_off(|d| {
        d["start"]["climb_out_height"] = json!(0.5);
        d["time"]["end"] = json!(10.0);
        d["motion"] = json!([{ "ax": 0.4, "until": { "speed": 1.5 } }]);
    });
    let text = landing_fsi::tools::check::CheckReport::new(&c).to_string();
    assert!(text.contains("climb-out       the run ends once every unit is off the deck and the aircraft is 0.5 m above its parked start"), "{text}");
    let model = landing_fsi::Model::new(&c).unwrap();
    let mut sim = landing_fsi::Simulation::new(&model);
    let z0 = sim.observation().landing_z;
    let seen = Mutex::new(Vec::new());
    struct Keep<'a>(&'a Mutex<Vec<(f64, f64, bool)>>);
    impl landing_fsi::observe::Observer for Keep<'_> {
        fn observe(&mut self, f: &landing_fsi::observe::Frame<'_>) -> anyhow::Result<()> {
            let o = f.obs;
            self.0
                .lock()
                .unwrap()
                .push((o.t, o.landing_z, o.gear.in_contact.iter().any(|&c| c)));
            Ok(())
        }
    }
    let end = sim
        .run(&mut Keep(&seen), &std::sync::atomic::AtomicBool::new(false))
        .unwrap();
    let s = seen.into_inner().unwrap();
    let landing_fsi::RunEnd::Completed { steps } = end else {
        panic!("{end}")
    };
    assert_eq!(steps + 1, s.len());
    let (t, z, touching) = *s.last().unwrap();
    println!(
        "climbed 0.5 m at t = {t:.3} s ({} of {} steps)",
        steps,
        c.steps()
    );
    assert!(steps < c.steps() && !touching && z - z0 >= 0.5);
    // The step before had not climbed that far.
    let (_, z_before, _) = s[s.len() - 2];
    assert!(z_before - z0 < 0.5);
}
