//! Gear units (issue: nose and main gear, lift-off and re-contact, pitch,
//! wing lift): known answers for the list of units, the unilateral
//! contact law, the touchdown attitude and the lift.

mod common;

use common::{run, run_with, small};
use landing_fsi::config::{GearContact, GearSpec, GearUnit, Lift, LiftLaw};
use landing_fsi::observe::{ContactChange, Energy};
use landing_fsi::{Config, Model};
use std::sync::Mutex;

fn unit(name: &str, position: f64, k: f64, c: f64, l: f64) -> GearUnit {
    GearUnit {
        name: name.into(),
        position,
        stiffness: k,
        damping: c,
        free_length: l,
        lateral: 0.0,
        footprint: None,
    }
}

fn unit_mut(c: &mut Config, i: usize) -> &mut GearUnit {
    match &mut c.gear {
        GearSpec::Units(u) => &mut u[i],
        GearSpec::Single(_) => panic!("the object form has no unit list"),
    }
}

/// Everything a step shows that the gear changes, exactly as computed.
#[derive(Debug, Clone, PartialEq)]
struct Step {
    head: [f64; 10],
    energy: Energy,
    q: Vec<f64>,
    big_q: Vec<f64>,
    unit_force: Vec<f64>,
    unit_compression: Vec<f64>,
    in_contact: Vec<bool>,
    events: Vec<(usize, ContactChange, f64)>,
}

fn steps(c: &Config) -> (Model, Vec<Step>) {
    let out = Mutex::new(Vec::new());
    let model = run_with(c, |f| {
        let o = f.obs;
        out.lock().unwrap().push(Step {
            head: landing_fsi::observe::headline(f),
            energy: o.energy,
            q: o.q.clone(),
            big_q: o.big_q.clone(),
            unit_force: o.gear.force.clone(),
            unit_compression: o.gear.compression.clone(),
            in_contact: o.gear.in_contact.clone(),
            events: o
                .events
                .iter()
                .map(|e| (e.unit, e.kind, e.t_crossing))
                .collect(),
        })
    });
    (model, out.into_inner().unwrap())
}

/// The paper's gear as a list of one unit at x̄ = 0 is the object form,
/// bit for bit; two units at one place with K/2, C/2 are one unit with
/// K, C to round-off.
#[test]
fn one_unit_in_array_form_is_the_object_form_and_halves_add_up() {
    let c = small();
    let g = c.gear.single().unwrap().clone();
    let mut arr = c.clone();
    arr.gear = GearSpec::Units(vec![unit(
        "gear",
        0.0,
        g.stiffness,
        g.damping,
        g.free_length,
    )]);
    let (_, a) = steps(&c);
    let (_, b) = steps(&arr);
    assert_eq!(a.len(), 51);
    assert_eq!(a, b, "array form differs from the object form");

    let mut halves = c.clone();
    halves.gear = GearSpec::Units(vec![
        unit(
            "left",
            0.0,
            g.stiffness / 2.0,
            g.damping / 2.0,
            g.free_length,
        ),
        unit(
            "right",
            0.0,
            g.stiffness / 2.0,
            g.damping / 2.0,
            g.free_length,
        ),
    ]);
    let (_, h) = steps(&halves);
    let mut worst = 0.0f64;
    for (x, y) in a.iter().zip(&h) {
        for (u, v) in x.head.iter().zip(&y.head).skip(2) {
            worst = worst.max((u - v).abs() / u.abs().max(1e-3));
        }
        // Each half carries half the force.
        let f = x.unit_force[0];
        for &fh in &y.unit_force {
            assert!(
                (2.0 * fh - f).abs() <= 1e-9 * f.abs().max(1.0),
                "{fh} vs {f}"
            );
        }
    }
    println!("two halves vs one unit: largest relative difference {worst:.2e}");
    assert!(worst < 1e-9, "halves differ by {worst:e}");
}

/// A rigid aircraft (heave and pitch only) parked on units: the static
/// loads of the modal static solution. On two units the split is the lever
/// rule whatever the platform; on three it depends on the platform's
/// compliance, and tends to the rigid-deck split as the platform stiffens.
#[test]
fn parked_rigid_aircraft_splits_by_the_lever_rule_or_by_compliance() {
    let lever = |units: Vec<GearUnit>, ei: f64| -> Vec<f64> {
        let mut c = common::parked(landing_fsi::plan::paper(), 0.0);
        c.landing_beam.modes = 2;
        c.landing_beam.length = 4.0;
        c.landing_beam.mass_per_length = 5.0;
        c.floating_beam.bending_stiffness = ei;
        c.water.free_surface_elements_per_side = 20;
        c.time.end = 0.01;
        c.gear = GearSpec::Units(units);
        let model = Model::new(&c).unwrap();
        let x = model.static_solution(0.0);
        let st = &model.structure;
        let mut g = nalgebra::DVector::zeros(st.dim());
        (0..st.gear.len())
            .map(|u| {
                st.gear_row(u, 0.0, &mut g);
                let unit = &st.gear.units[u];
                unit.spring * (g.dot(&x) - unit.precompression)
            })
            .collect()
    };
    let weight = 5.0 * 4.0 * 9.8;
    // Two units at x̄ = −0.5 and +1.5: the rear carries 3/4 of the weight.
    for ei in [2e2, 2e3, 2e6] {
        let f = lever(
            vec![
                unit("main", -0.5, 2e4, 1e3, 0.1),
                unit("nose", 1.5, 5e3, 1e3, 0.1),
            ],
            ei,
        );
        let expect = [-0.75 * weight, -0.25 * weight];
        for (a, b) in f.iter().zip(expect) {
            assert!(
                (a - b).abs() < 1e-6 * weight,
                "E_fI_f = {ei}: {f:?} vs {expect:?}"
            );
        }
    }
    // Three units: statically indeterminate. On a rigid deck the aircraft
    // (heave z, pitch θ) solves Σ K_u (z + θ x̄_u) = −W, Σ K_u x̄_u (z + θ x̄_u) = 0.
    let three = || {
        vec![
            unit("a", -1.5, 1e4, 0.0, 0.1),
            unit("b", 0.0, 3e4, 0.0, 0.1),
            unit("c", 1.8, 2e4, 0.0, 0.1),
        ]
    };
    let (xs, ks) = ([-1.5, 0.0, 1.8], [1e4, 3e4, 2e4]);
    let (s0, s1, s2): (f64, f64, f64) = (0..3).fold((0.0, 0.0, 0.0), |(a, b, c), i| {
        (a + ks[i], b + ks[i] * xs[i], c + ks[i] * xs[i] * xs[i])
    });
    let det = s0 * s2 - s1 * s1;
    let (z, th) = (-weight * s2 / det, weight * s1 / det);
    let rigid: Vec<f64> = (0..3).map(|i| ks[i] * (z + th * xs[i])).collect();
    let stiff = lever(three(), 2e9);
    let stiffer = lever(three(), 2e12);
    let soft = lever(three(), 2e2);
    let gap = |f: &[f64]| {
        f.iter()
            .zip(&rigid)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / weight
    };
    for f in [&stiff, &soft] {
        let total: f64 = f.iter().sum();
        let moment: f64 = f.iter().zip(xs).map(|(a, x)| a * x).sum();
        assert!((total + weight).abs() < 1e-9 * weight, "Σ F = {total}");
        assert!(moment.abs() < 1e-9 * weight, "Σ F x̄ = {moment}");
    }
    println!(
        "three units: rigid deck {rigid:.4?}; E_fI_f = 2e12 gap {:.1e} W, 2e9 gap {:.1e} W; 2e2 {soft:.4?} (gap {:.3} W)",
        gap(&stiffer),
        gap(&stiff),
        gap(&soft)
    );
    // The elastic part of the deck's deflection falls as 1/E_fI_f.
    assert!(gap(&stiffer) < 1e-6, "a stiff platform is a rigid deck");
    assert!(
        gap(&stiffer) < 2e-3 * gap(&stiff),
        "gap does not fall as 1/EI"
    );
    assert!(gap(&soft) > 1e-3, "a soft platform shifts the split");
}

/// A rigid aircraft on two undamped unilateral units, dropped from above
/// the deck, bounces: while airborne every unit force is exactly 0 and the
/// heave coordinate follows the ballistic parabola; no step ends with a
/// pulling unit or a free one below the deck; the energy the switching
/// adds or removes shrinks under Δt refinement.
fn bounce(dt: f64) -> (Model, Vec<Step>) {
    let mut c = common::parked(landing_fsi::plan::paper(), 0.0);
    c.landing_beam.modes = 2;
    c.water.free_surface_elements_per_side = 100;
    c.water.wetted_surface = landing_fsi::config::WettedSurface::Closed;
    c.gear_contact = GearContact::Unilateral;
    c.gear = GearSpec::Units(vec![
        unit("main", -0.2, 2e4, 0.0, 0.1),
        unit("nose", 0.3, 1e4, 0.0, 0.1),
    ]);
    c.touchdown.z = 0.16; // 1 cm above the deck
    c.touchdown.vz = -0.3;
    c.time.step = dt;
    c.time.end = 1.0;
    steps(&c)
}

#[test]
fn unilateral_undamped_bounce_is_ballistic_in_the_air_and_never_pulls() {
    let (_, s) = bounce(0.002);
    let dt = 0.002;
    let g = 9.8;
    let (mut airborne_steps, mut lift_offs, mut touchdowns) = (0, 0, 0);
    for (k, st) in s.iter().enumerate() {
        for u in 0..2 {
            if st.in_contact[u] {
                assert!(st.unit_force[u] < 0.0, "step {k}: unit {u} pulls");
                assert!(
                    st.unit_compression[u] >= 0.0,
                    "step {k}: unit {u} acts off the deck"
                );
            } else {
                assert_eq!(st.unit_force[u], 0.0, "step {k}");
                // Undamped: the would-be force K e is compressive iff e < 0.
                assert!(
                    st.unit_compression[u] <= 0.0,
                    "step {k}: unit {u} free below the deck"
                );
            }
        }
        for &(_, kind, tc) in &st.events {
            let t = k as f64 * dt;
            assert!(
                tc > t - dt - 1e-12 && tc <= t + 1e-12,
                "crossing {tc} outside step {k}"
            );
            match kind {
                ContactChange::Touchdown => touchdowns += 1,
                ContactChange::LiftOff => lift_offs += 1,
            }
        }
    }
    assert!(
        touchdowns >= 3 && lift_offs >= 2,
        "{touchdowns} touchdowns, {lift_offs} lift-offs"
    );
    // Every airborne stretch (from a step with no unit acting to the next
    // such step) follows q₁ = q₁(t0) + q̇₁(t0) τ − g τ² (q̈₁ = −2g: f₁ = ½).
    let mut k = 0;
    while k + 1 < s.len() {
        if s[k].in_contact.iter().any(|&a| a) || s[k + 1].in_contact.iter().any(|&a| a) {
            k += 1;
            continue;
        }
        // Stretch k..=e with no unit acting at any of its steps.
        let mut e = k + 1;
        while e + 1 < s.len() && !s[e + 1].in_contact.iter().any(|&a| a) {
            e += 1;
        }
        if e - k >= 4 {
            // A parabola through three points predicts the rest exactly.
            let q = |i: usize| s[i].q[0];
            let tau = dt;
            let v0 = (q(k + 1) - q(k)) / tau + g * tau; // q(k+1) = q(k) + v0 τ − g τ²
            let mut worst = 0.0f64;
            for (i, step) in s.iter().enumerate().take(e + 1).skip(k) {
                let t = (i - k) as f64 * tau;
                let pred = q(k) + v0 * t - g * t * t;
                worst = worst.max((step.q[0] - pred).abs());
                assert!(
                    step.unit_force.iter().all(|&f| f == 0.0),
                    "airborne step {i} carries a force"
                );
            }
            assert!(
                worst < 1e-9,
                "airborne stretch {k}..{e}: off the parabola by {worst:e} m"
            );
            airborne_steps += e - k + 1;
        }
        k = e + 1;
    }
    assert!(
        airborne_steps > 100,
        "only {airborne_steps} airborne steps checked"
    );
}

#[test]
fn bounce_energy_balance_closes_under_refinement() {
    let mut rows = Vec::new();
    for dt in [0.004, 0.002, 0.001] {
        let (_, s) = bounce(dt);
        let scale = s.iter().map(|x| x.energy.gravity.abs()).fold(0.0, f64::max);
        // Σ |the switching term's change| over the run: each contact
        // change's own error, whatever their signs.
        let switching = s
            .windows(2)
            .map(|w| (w[1].energy.gear_switching - w[0].energy.gear_switching).abs())
            .sum::<f64>()
            / scale;
        let residual = s
            .iter()
            .map(|x| x.energy.residual.abs())
            .fold(0.0, f64::max)
            / scale;
        rows.push((dt, switching, residual));
    }
    for (dt, sw, res) in &rows {
        println!("bounce Δt = {dt}: |switching| {sw:.3e}, max |residual| {res:.3e} of peak |gravity work|");
    }
    // The switching error of each contact change is O(Δt²) in energy.
    assert!(
        rows[1].1 < rows[0].1 / 2.5 && rows[2].1 < rows[1].1 / 2.5,
        "{rows:?}"
    );
    // With the switching term, the balance closes as for the paper's case
    // (its residual is the water's discretisation, D8).
    assert!(rows.iter().all(|r| r.2 < 0.02), "{rows:?}");
}

/// Pitched touchdown: with the main unit carrying nothing (K = C = 0) the
/// aircraft flies ballistically, heave and pitch, so the nose unit's
/// touchdown time is the root of z − h/2 + θ(t) x̄ + V_Z0 t − g t²/2 = l_K
/// with θ(t) = θ₀ + θ̇₀ t; the event is at the first step after it.
#[test]
fn the_nose_gear_touches_when_the_rigid_body_motion_says() {
    let mut c = common::parked(landing_fsi::plan::paper(), 0.0);
    c.landing_beam.modes = 2;
    c.landing_beam.length = 4.0;
    c.water.free_surface_elements_per_side = 50;
    c.gear_contact = GearContact::Unilateral;
    let xn = 1.8;
    c.gear = GearSpec::Units(vec![
        unit("main", -1.0, 0.0, 0.0, 0.1),
        unit("nose", xn, 2e4, 2e3, 0.1),
    ]);
    let (z, th0, thd, vz, g) = (0.16, 0.05, -0.4, -0.05, 9.8);
    c.touchdown.z = z;
    c.touchdown.pitch = th0;
    c.touchdown.pitch_rate = thd;
    c.touchdown.vz = vz;
    c.time.end = 0.5;
    // Height of the nose unit's lower end above the deck: gap(t) = 0.
    let gap = |t: f64| z - 0.05 + (th0 + thd * t) * xn + vz * t - 0.5 * g * t * t - 0.1;
    let (mut lo, mut hi) = (0.0, 0.5);
    assert!(gap(lo) > 0.0 && gap(hi) < 0.0);
    for _ in 0..100 {
        let m = 0.5 * (lo + hi);
        if gap(m) > 0.0 {
            lo = m
        } else {
            hi = m
        }
    }
    let t_pred = 0.5 * (lo + hi);
    let mut last = Vec::new();
    for dt in [0.002, 0.001] {
        c.time.step = dt;
        let (_, s) = steps(&c);
        let (k, tc) = s
            .iter()
            .enumerate()
            .find_map(|(k, st)| {
                st.events
                    .iter()
                    .find(|e| e.0 == 1 && e.1 == ContactChange::Touchdown)
                    .map(|e| (k, e.2))
            })
            .expect("the nose touches down");
        println!(
            "Δt = {dt}: nose touchdown predicted {t_pred:.6} s; event at step {k} (t = {:.6} s), interpolated {tc:.6} s",
            k as f64 * dt
        );
        assert_eq!(k, (t_pred / dt).ceil() as usize, "touchdown step");
        // The estimate expands the gap from the step before the contact:
        // exact (to round-off) for this ballistic approach.
        assert!(
            (tc - t_pred).abs() < 1e-9,
            "estimated crossing {tc} vs {t_pred}"
        );
        last = s;
    }
    let s = last;
    // The main unit (no spring, no damper) never carries a force.
    assert!(s.iter().all(|st| st.unit_force[0] == 0.0));
}

/// Wing lift f·W·(V/V_X0)²: with f = 1 at constant speed the wings carry
/// the aircraft and the gear force dies with the touchdown transient; with
/// braking the gear takes up the weight as W (1 − (V/V_X0)²).
#[test]
fn wing_lift_unloads_the_gear_as_the_speed_says() {
    let weight = 20.0 * 1.0 * 9.8;
    let mut c = landing_fsi::plan::paper();
    c.water.free_surface_elements_per_side = 200;
    c.lift = Some(Lift {
        fraction: 1.0,
        law: LiftLaw::SpeedSquared,
        reference_speed: None,
    });
    c.touchdown.ax = Some(0.0);
    c.touchdown.vx = 0.8;
    c.touchdown.x = -2.0;
    c.time.end = 5.0;
    let (_, h) = run(&c);
    let t = h.series("t");
    let fi = h.series("fi_over_f0");
    let f0 = 1000.0 * 9.8 * 0.05 * 1.0;
    let late: f64 = t
        .iter()
        .zip(&fi)
        .filter(|(t, _)| **t > 4.0)
        .map(|(_, f)| (f * f0).abs())
        .fold(0.0, f64::max);
    println!(
        "f = 1, constant speed: largest |F_i| after 4 s = {:.3e} W",
        late / weight
    );
    assert!(
        late < 0.02 * weight,
        "gear carries {late} N with the wings carrying all"
    );

    // Braking from 2 m/s at 0.4 m/s² (the paper's roll-out), f = 1: the
    // quasi-static gear load (mean over 0.25 s windows, which spans the
    // 7 Hz ringing) follows −W (1 − (V/V_X0)²).
    let mut c = landing_fsi::plan::paper();
    c.water.free_surface_elements_per_side = 200;
    c.lift = Some(Lift {
        fraction: 1.0,
        law: LiftLaw::SpeedSquared,
        reference_speed: None,
    });
    let (model, h) = run(&c);
    let t = h.series("t");
    let fi = h.series("fi_over_f0");
    let mut worst = 0.0f64;
    let w = 0.25;
    let mut a = 0.5;
    while a + w <= 5.0 {
        let (mut sum, mut expect, mut n) = (0.0, 0.0, 0.0);
        for (ti, f) in t.iter().zip(&fi) {
            if *ti >= a && *ti < a + w {
                let r = model.motion.velocity(*ti) / 2.0;
                sum += f * f0;
                expect += -weight * (1.0 - r * r);
                n += 1.0;
            }
        }
        worst = worst.max(((sum - expect) / n).abs());
        a += w;
    }
    println!(
        "f = 1, braking: quasi-static gear load within {:.4} W of W(1 − (V/V0)²)",
        worst / weight
    );
    assert!(worst < 0.02 * weight, "off by {worst} N");
}

/// Bad gear configurations are refused before any work, naming the field,
/// the value and the rule.
#[test]
fn bad_gear_configurations_are_refused() {
    let base = {
        let mut c = landing_fsi::plan::paper();
        c.gear_contact = GearContact::Unilateral;
        c.gear = GearSpec::Units(vec![
            unit("main", -0.2, 2e4, 1e4, 0.1),
            unit("nose", 0.4, 1e4, 5e3, 0.1),
        ]);
        c
    };
    assert!(landing_fsi::plan::resolve(base.clone()).is_ok());
    let refused = |f: &dyn Fn(&mut Config), expect: &[&str]| {
        let mut c = base.clone();
        f(&mut c);
        let e = landing_fsi::plan::resolve(c)
            .expect_err("refused")
            .to_string();
        for x in expect {
            assert!(e.contains(x), "{e:?} lacks {x:?}");
        }
    };
    refused(
        &|c| unit_mut(c, 1).name = "main".into(),
        &["gear[1].name = main", "unique"],
    );
    refused(
        &|c| unit_mut(c, 1).position = 0.6,
        &["gear[1].position = 0.6", "on the landing beam"],
    );
    refused(
        &|c| {
            c.touchdown.x = -7.2;
            unit_mut(c, 0).position = -0.5
        },
        &["gear[0].position", "leaves the deck"],
    );
    refused(
        &|c| {
            c.touchdown.x = 7.4;
            c.touchdown.vx = 0.0;
            c.touchdown.ax = Some(0.0)
        },
        &["gear[1].position = 0.4", "leaves the deck"],
    );
    refused(
        &|c| {
            c.gear_contact = GearContact::Attached;
            c.touchdown.pitch = 0.05
        },
        &["touchdown.pitch = 0.05", "unilateral"],
    );
    refused(
        &|c| {
            c.lift = Some(Lift {
                fraction: 1.5,
                law: LiftLaw::SpeedSquared,
                reference_speed: None,
            })
        },
        &["lift.fraction = 1.5", "[0, 1]"],
    );
    refused(
        &|c| {
            c.lift = Some(Lift {
                fraction: 0.5,
                law: LiftLaw::SpeedSquared,
                reference_speed: None,
            });
            c.touchdown.vx = 0.0;
            c.touchdown.ax = Some(0.0)
        },
        &["lift.reference_speed", "touchdown.vx"],
    );
    refused(
        &|c| c.gear = GearSpec::Units(vec![]),
        &["gear = []", "at least one"],
    );
    refused(
        &|c| {
            c.touchdown.pitch = -0.3;
            c.touchdown.z = 0.16
        },
        &["gear[1].position", "starts below the deck"],
    );
    // The same rules through JSON, with the paths a user wrote.
    let text = r#"{"gear": [{"name": "main", "position": 0.0, "stiffness": 1, "damping": 1, "free_length": -1}]}"#;
    let mut doc: serde_json::Value = serde_json::from_str(landing_fsi::config::PAPER_7_2).unwrap();
    doc["gear"] = serde_json::from_str::<serde_json::Value>(text).unwrap()["gear"].clone();
    let e = Config::from_json(&doc.to_string()).unwrap_err().to_string();
    assert!(
        e.contains("gear[0].free_length = -1: must be a finite number > 0"),
        "{e}"
    );
    doc["gear"] = serde_json::json!([{"name": "main", "position": 0.0, "stiffness": 1}]);
    let e = Config::from_json(&doc.to_string()).unwrap_err().to_string();
    assert!(e.contains("gear[0]") && e.contains("damping"), "{e}");
}

/// A unilateral run's archive: every /events message at the step where
/// the contact changed, also between the steps `--every` keeps; per-unit
/// arrays in /gear; units in /mesh; peaks and first touchdowns in
/// /summary; every message valid against its schema; the file read back
/// by the reader of every format version.
#[test]
fn the_archive_holds_every_unit_and_every_contact_change() {
    use landing_fsi::archive::{ArchiveOptions, ArchiveReader, ArchiveWriter, Topic};
    use landing_fsi::observe::{Fanout, Frame, Observer};
    use std::sync::atomic::AtomicBool;
    let (model, _) = bounce(0.002);
    let mut c = model.config.clone();
    c.time.end = 0.6;
    let model = Model::new(&c).unwrap();
    #[derive(Default)]
    struct Seen(Vec<(usize, usize, ContactChange, f64)>, Vec<Vec<f64>>);
    impl Observer for Seen {
        fn observe(&mut self, f: &Frame<'_>) -> anyhow::Result<()> {
            for e in &f.obs.events {
                self.0.push((f.obs.step, e.unit, e.kind, e.t_crossing));
            }
            self.1.push(f.obs.gear.force.clone());
            Ok(())
        }
    }
    let path = common::temp_path("gear", "events.mcap");
    let options = ArchiveOptions {
        every: 7,
        ..ArchiveOptions::default()
    };
    let mut seen = Seen::default();
    {
        let mut w = ArchiveWriter::create(&path, &model, &options, true).unwrap();
        let mut sinks = Fanout(vec![&mut w, &mut seen]);
        landing_fsi::Simulation::new(&model)
            .run(&mut sinks, &AtomicBool::new(false))
            .unwrap();
    }
    assert!(seen.0.len() >= 3, "{:?}", seen.0);
    assert!(
        seen.0.iter().any(|e| e.0 % 7 != 0),
        "some change falls between archived steps"
    );
    let r = ArchiveReader::open(&path).unwrap();
    let validators: std::collections::BTreeMap<String, jsonschema::Validator> = Topic::ALL
        .iter()
        .map(|t| {
            let s: serde_json::Value = serde_json::from_str(t.schema()).unwrap();
            (t.path(), jsonschema::validator_for(&s).unwrap())
        })
        .collect();
    let mut events = Vec::new();
    let mut gear_steps = Vec::new();
    let mut summary = None;
    let mut mesh = None;
    let mut last_time = 0;
    for m in r.messages() {
        let m = m.unwrap();
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        let errors: Vec<String> = validators[&m.topic]
            .iter_errors(&v)
            .map(|e| e.to_string())
            .collect();
        assert!(errors.is_empty(), "{}: {errors:?}", m.topic);
        assert!(m.log_time >= last_time, "log times out of order");
        last_time = m.log_time;
        match m.topic.as_str() {
            "/events" => {
                let step = v["step"].as_u64().unwrap() as usize;
                assert_eq!(m.log_time, step as u64 * 2_000_000);
                events.push((
                    step,
                    v["unit_index"].as_u64().unwrap() as usize,
                    v["event"].as_str().unwrap().to_string(),
                    v["t_crossing"].as_f64().unwrap(),
                ));
                assert_eq!(v["unit"], ["main", "nose"][events.last().unwrap().1]);
            }
            "/gear" => {
                let step = v["step"].as_u64().unwrap() as usize;
                assert_eq!(step % 7, 0);
                let f: Vec<f64> = serde_json::from_value(v["unit_force"].clone()).unwrap();
                assert_eq!(f, seen.1[step], "step {step}");
                let total: f64 = f.iter().sum();
                assert!(
                    (v["force"].as_f64().unwrap() - total).abs() <= 1e-12 * total.abs().max(1.0)
                );
                gear_steps.push(step);
            }
            "/summary" => summary = Some(v),
            "/mesh" => mesh = Some(v),
            _ => {}
        }
    }
    let expect: Vec<_> = seen
        .0
        .iter()
        .map(|&(s, u, k, t)| {
            let kind = match k {
                ContactChange::Touchdown => "touchdown",
                ContactChange::LiftOff => "lift-off",
            };
            (s, u, kind.to_string(), t)
        })
        .collect();
    assert_eq!(events, expect, "every contact change is archived");
    assert_eq!(gear_steps.len(), 300 / 7 + 1);
    let mesh = mesh.unwrap();
    assert_eq!(mesh["gear_contact"], "unilateral");
    assert_eq!(mesh["gear_units"][1]["name"], "nose");
    assert_eq!(mesh["gear_units"][1]["position"], 0.3);
    let s = summary.unwrap();
    let units = s["gear_units"].as_array().unwrap();
    for (u, unit) in units.iter().enumerate() {
        // Peaks over every step, not only the archived ones.
        let peak = seen
            .1
            .iter()
            .map(|f| f[u])
            .fold(0.0f64, |a, b| if b.abs() > a.abs() { b } else { a });
        assert_eq!(unit["peak_force"].as_f64().unwrap(), peak);
        let first = seen
            .0
            .iter()
            .find(|e| e.1 == u && e.2 == ContactChange::Touchdown)
            .unwrap()
            .3;
        assert_eq!(unit["first_touchdown_t"].as_f64().unwrap(), first);
    }
}

/// Damped unilateral units touching down on the paper's case (stiff
/// dampers: the damper force jumps to C ė at contact): every step finds a
/// consistent contact set — acting units push, free units have not reached
/// the deck pushing — and the run completes.
#[test]
fn damped_unilateral_units_always_find_a_consistent_contact_set() {
    let mut c = small();
    c.time.end = 0.5;
    c.gear_contact = GearContact::Unilateral;
    c.gear = GearSpec::Units(vec![
        unit("main-left", -0.1, 9e3, 4.5e3, 0.1),
        unit("main-right", -0.05, 9e3, 4.5e3, 0.1),
        unit("nose", 0.4, 2e3, 1e3, 0.1),
    ]);
    let (_, s) = steps(&c);
    assert_eq!(
        s.len(),
        101,
        "the run completes: a contact set was found at every step"
    );
    let mut acting = 0;
    for (k, st) in s.iter().enumerate() {
        for u in 0..3 {
            if st.in_contact[u] {
                acting += 1;
                assert!(st.unit_force[u] < 0.0, "step {k}: unit {u} acts but pulls");
            } else {
                assert_eq!(
                    st.unit_force[u], 0.0,
                    "step {k}: a free unit carries a force"
                );
            }
        }
    }
    assert!(acting > 100, "the units carry the aircraft");
}
