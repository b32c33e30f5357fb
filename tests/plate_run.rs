//! The landing beam over a floating plate on 3-D water, stepped (issue 26,
//! docs/validation.md §26): hydrostatics of the settled start against
//! closed forms and the infinite plate's patch integral, the energy
//! balance, the dense and the fast water in one run, the gear's place
//! across the deck, and the command line.

mod common;

use common::{bin, temp_path};
use landing_fsi::observe::plate::{PlateHistory, PlateSimulation};
use landing_fsi::structure::plate_static::patch_centre_deflection;
use landing_fsi::time::plate_model::PlateModel;
use landing_fsi::water::plane::steady::FloatingPlate;
use landing_fsi::Config;
use serde_json::{json, Value};
use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;

const RHO: f64 = 1000.0;
const G: f64 = 9.81;

/// A 20 m × 10 m plate (draft 0.5 m) under a 4 m landing beam of 400 kg
/// on one undamped unit, parked at X = 0 on the centreline and settled,
/// on 1 m panels with 4 m of free surface around, 8 × 4 plate functions.
fn case() -> Value {
    json!({
        "gravity": G,
        "landing_beam": { "length": 4.0, "bending_stiffness": 1.0e8, "mass_per_length": 100.0, "modes": 4 },
        "floating_plate": { "length": 20.0, "breadth": 10.0, "thickness": 1.0, "draft": 0.5,
                            "bending_stiffness": 2.0e7, "poisson_ratio": 0.3, "mass_per_area": 500.0,
                            "modes": { "x": 8, "y": 4 } },
        "gear": [{ "name": "main", "position": 0.0, "stiffness": 1.0e6, "damping": 0.0, "free_length": 1.0 }],
        "touchdown": { "x": 0.0, "z": 1.5, "vx": 0.0, "vz": 0.0, "ax": 0.0, "settled": true },
        "water": { "density": RHO, "panel_size": 1.0, "margin": 4.0 },
        "time": { "step": 0.01, "end": 0.5 }
    })
}

fn config(v: &Value) -> Config {
    Config::from_json(&v.to_string()).expect("a valid plate case")
}

/// Every step of a run of `v`.
fn run(v: &Value) -> (PlateModel, PlateHistory) {
    let model = PlateModel::new(&config(v)).expect("model");
    let mut h = PlateHistory::default();
    PlateSimulation::new(&model)
        .run(&mut h, &AtomicBool::new(false))
        .expect("run");
    (model, h)
}

/// (c) A rigid plate (D = 10¹⁴ N m) under the settled aircraft's weight P
/// sinks and tilts as a rigid body on ρg, −W = P/(ρgA) + P X₀ x/(ρg I_y) +
/// P Y₀ y/(ρg I_x), with the unit at (X₀, Y₀) = (3, 2) m (touchdown.y
/// 1 m and the unit's lateral 1 m). The elastic modes' share is of order
/// P/(D k⁴ A) ≈ 1e-12 of it; asserted 1e-6 at the centre and two
/// corners, at t = 0 and after 50 steps (calm water: the settled state
/// is an equilibrium of the coupled step).
#[test]
fn a_rigid_plate_sinks_and_tilts_under_the_weight_as_on_rho_g() {
    let mut v = case();
    v["floating_plate"]["bending_stiffness"] = json!(1.0e14);
    v["touchdown"]["x"] = json!(3.0);
    v["touchdown"]["y"] = json!(1.0);
    v["gear"][0]["lateral"] = json!(1.0);
    let (model, h) = run(&v);
    let p = 100.0 * 4.0 * G;
    let (l, b) = (20.0, 10.0);
    let k = RHO * G;
    let want = |x: f64, y: f64| {
        -(p / (k * l * b)
            + p * 3.0 * x / (k * b * l.powi(3) / 12.0)
            + p * 2.0 * y / (k * l * b.powi(3) / 12.0))
    };
    let nl = model.structure.n_landing();
    let sim = PlateSimulation::new(&model);
    let q0 = sim.stepper().modal().as_slice()[nl..].to_vec();
    for (x, y) in [(0.0, 0.0), (10.0, 5.0), (-10.0, 5.0)] {
        let got = model.deflection(&q0, x, y);
        println!("W({x}, {y}) = {got:e}, rigid {:e}", want(x, y));
        assert!(
            (got / want(x, y) - 1.0).abs() < 1e-6,
            "W({x}, {y}) = {got:e} vs {:e}",
            want(x, y)
        );
    }
    let first = h.steps.first().unwrap();
    let last = h.steps.last().unwrap();
    assert_eq!(h.steps.len(), 51);
    assert!(
        (last.w_mid / first.w_mid - 1.0).abs() < 1e-9,
        "the settled state moved: W(0,0) {} → {}",
        first.w_mid,
        last.w_mid
    );
    // The unit carries the weight, the water the same in hydrostatics.
    assert!((first.fi() / -p - 1.0).abs() < 1e-9, "F_i {}", first.fi());
    assert!(
        (first.heave_parts.1 / p - 1.0).abs() < 1e-6,
        "hydrostatic heave {} vs {p}",
        first.heave_parts.1
    );
}

/// (c) A footprint ℓ × ℓ at the centre of a plate 16ℓ square deflects as
/// the infinite plate's patch integral (src/structure/plate_static.rs),
/// settled, through the whole model (gear row averaged over the
/// footprint, the settled start, the water at rest). 20 functions a
/// side: 0.7 % under the integral in the structure's own test; asserted
/// 2 % (the bound), at t = 0 and after 20 steps.
#[test]
fn a_footprint_on_a_large_plate_deflects_as_on_the_infinite_plate() {
    let (d, m) = (4.0e8, 250.0);
    let k = 1025.0 * G;
    let ell = (d / k).powf(0.25);
    let side = 16.0 * ell;
    let weight = 2.0e5;
    let v = json!({
        "gravity": G,
        "landing_beam": { "length": 1.0, "bending_stiffness": 1.0e10, "mass_per_length": weight / G, "modes": 2 },
        "floating_plate": { "length": side, "breadth": side, "thickness": 1.0, "draft": m / 1025.0,
                            "bending_stiffness": d, "poisson_ratio": 0.3, "mass_per_area": m,
                            "modes": 20 },
        "gear": [{ "name": "main", "position": 0.0, "stiffness": 1.0e9, "damping": 0.0, "free_length": 1.0,
                   "footprint": { "length": ell, "width": ell } }],
        "touchdown": { "x": 0.0, "z": 1.5, "vx": 0.0, "vz": 0.0, "ax": 0.0, "settled": true },
        "water": { "density": 1025.0, "panel_size": side / 16.0, "margin": 2.0 * side / 16.0 },
        "time": { "step": 0.05, "end": 1.0 }
    });
    let (_, h) = run(&v);
    let want = -patch_centre_deflection(weight, ell, ell, d, k);
    let (w0, w1) = (h.steps[0].w_mid, h.steps.last().unwrap().w_mid);
    println!("ℓ × ℓ footprint: plate {w0:e} (after 20 steps {w1:e}), infinite plate {want:e}");
    assert!((w0 / want - 1.0).abs() < 0.02, "{w0:e} vs {want:e}");
    assert!((w1 / w0 - 1.0).abs() < 1e-9, "{w1:e} vs {w0:e}");
}

/// The period (s) of the water waves whose group velocity is `u` (m/s),
/// seen from the load: ω − Uk at the k where ∂ω/∂k = U, ω² = gk tanh(kh)
/// (g/(4U) on deep water); by bisection (the group velocity falls with k
/// from √(gh)).
fn accompanying_period(u: f64, depth: Option<f64>) -> f64 {
    let omega = |k: f64| match depth {
        Some(h) => (G * k * (k * h).tanh()).sqrt(),
        None => (G * k).sqrt(),
    };
    let group = |k: f64| (omega(k * (1.0 + 1e-6)) - omega(k * (1.0 - 1e-6))) / (2e-6 * k);
    let (mut lo, mut hi) = (1e-8f64, 1e3f64);
    for _ in 0..200 {
        let mid = (lo * hi).sqrt();
        if group(mid) > u {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let k = (lo * hi).sqrt();
    2.0 * PI / (omega(k) - u * k)
}

/// The moving footprint of (d) over water `depth` deep (None: deep), run
/// to `end` s: the steady and static deflections under it, the run's mean
/// over the last period of the waves that go with it, its worst step
/// there, and that period.
fn moving_footprint(depth: Option<f64>, end: f64) -> (f64, f64, f64, f64, f64) {
    let (d, m) = (4.0e8, 250.0);
    let k = 1025.0 * G;
    let ell = (d / k).powf(0.25);
    let plate = FloatingPlate {
        bending_stiffness: d,
        mass: m,
        density: 1025.0,
        gravity: G,
        depth,
    };
    let u = 0.5 * plate.least_phase_speed();
    let weight = 2.0e5;
    let mut v = json!({
        "gravity": G,
        "landing_beam": { "length": 1.0, "bending_stiffness": 1.0e10, "mass_per_length": weight / G, "modes": 2 },
        "floating_plate": { "length": 32.0 * ell, "breadth": 8.0 * ell, "thickness": 1.0, "draft": m / 1025.0,
                            "bending_stiffness": d, "poisson_ratio": 0.3, "mass_per_area": m,
                            "modes": { "x": 40, "y": 10 } },
        "gear": [{ "name": "main", "position": 0.0, "stiffness": 1.0e9, "damping": 0.0, "free_length": 1.0,
                   "footprint": { "length": ell, "width": ell } }],
        "touchdown": { "x": -13.0 * ell, "z": 1.5, "vx": 0.0, "vz": 0.0, "settled": true },
        "motion": [{ "ax": 1.0, "until": { "speed": u } }],
        "water": { "density": 1025.0, "panel_size": 0.5 * ell, "margin": 3.0 * ell,
                   "absorbing_zone": { "length": 2.0 * ell } },
        "time": { "step": 0.05, "end": end }
    });
    if let Some(h) = depth {
        v["water"]["depth"] = json!(h);
    }
    let (_, h) = run(&v);
    let steady = plate
        .steady_footprint_deflection(weight, ell, ell, u, 0.0, 0.0)
        .expect("below c_min");
    let stat = -patch_centre_deflection(weight, ell, ell, d, k);
    let period = accompanying_period(u, depth);
    let last = h.steps.last().expect("steps").t;
    let window: Vec<f64> = h
        .steps
        .iter()
        .filter(|s| s.t > last - period)
        .map(|s| s.deck[0].w)
        .collect();
    let mean = window.iter().sum::<f64>() / window.len() as f64;
    let worst = window
        .iter()
        .map(|w| (w / steady - 1.0).abs())
        .fold(0.0, f64::max);
    println!(
        "depth {depth:?}, U = {u:.3} m/s: steady {steady:.5e} m, static {stat:.5e} m ({:+.2} %); the run's mean over the last {period:.1} s {mean:.5e} m ({:+.2} % of steady), worst step {:.2} %",
        100.0 * (steady / stat - 1.0),
        100.0 * (mean / steady - 1.0),
        100.0 * worst
    );
    (steady, stat, mean, worst, period)
}

/// (d) A moving footprint against the infinite plate's steady solution
/// (src/water/plane/steady.rs). A footprint ℓ × ℓ on the centreline of a
/// plate 32ℓ × 8ℓ (D = 4e8 N m, 250 kg/m², ℓ = 14.1 m; 40 × 10 plate
/// functions, panels of ℓ/2, 3ℓ of free surface with a 2ℓ zone), settled
/// at rest at X = −13ℓ, accelerates at 1 m/s² to U = 0.5 c_min = 7.75 m/s
/// (7.7 s) and rolls on at U to t = 30 s. There the infinite plate's
/// steady deflection under the load is 9.8 % deeper than the static one
/// (and the finite plate's static is the infinite one's to 0.2 % along
/// the path, measured). What the run leaves behind is long water waves
/// whose group velocity √(g/k)/2 is U (k = g/4U², 154 m): they go with
/// the load, at ω − Uk = g/(4U) in its frame (a period of 8πU/g = 19.8
/// s), and fade slowly (+4.1 % at 11.5 s, −2.0 % at 21 s, +1.9 % at 29.5
/// s, measured). Over the last such period of the run W under the load
/// averages the steady deflection within 1 % (the bound; measured
/// +0.55 %), and stays within 5 % of it at every step of that period
/// (measured 4.1 %, at its start).
#[test]
fn a_moving_footprint_averages_the_infinite_plates_steady_deflection() {
    let (steady, stat, mean, worst, period) = moving_footprint(None, 30.0);
    assert!((period - 8.0 * PI * 7.745 / G).abs() < 0.01, "{period}");
    assert!((steady / stat - 1.0) > 0.05, "the speed must tell");
    assert!((mean / steady - 1.0).abs() < 0.01, "{mean:e} vs {steady:e}");
    assert!(worst < 0.05, "{worst}");
}
/// (d) over a bed ℓ deep (h = 14.1 m): the same run with `water.depth`,
/// against the infinite plate's steady deflection over that depth (added
/// mass ρ coth(|k|h)/|k|). Over the bed c_min is lower, U = 0.5 c_min(h),
/// and the waves that go with the load have the period of ω² = gk tanh kh
/// at group velocity U (17.7 s). Those waves fade more slowly here: to t =
/// 30 s the mean over the last period is +1.2 % off the steady (worst step
/// 2.6 %; with margins of 5ℓ and a 4ℓ zone +1.4 %, so not the grid's
/// truncation); to t = 40 s, as run here, −0.50 % (worst step 1.2 %),
/// the steady deflection 9.4 % deeper than the static (measured).
/// Asserted as on deep water.
#[test]
fn over_a_bed_a_moving_footprint_averages_the_steady_deflection_over_that_depth() {
    let depth = (4.0e8 / (1025.0 * G)).powf(0.25);
    let (steady, stat, mean, worst, _) = moving_footprint(Some(depth), 40.0);
    assert!((steady / stat - 1.0) > 0.05, "the speed must tell");
    assert!((mean / steady - 1.0).abs() < 0.01, "{mean:e} vs {steady:e}");
    assert!(worst < 0.05, "{worst}");
}

/// Over a bed the plate's water tends to deep water's as the depth grows:
/// the aircraft dropped onto the plate (as in (e)), W at the centre over
/// 50 steps, with the bed 10² and 10⁴ plate lengths down against no bed.
/// The images add about (1/2πh) ln(R₀/(4h e^{−γ})) to the kernel
/// (src/water/plane/bed.rs), R₀ the grid's 33.3 m diagonal, so the
/// difference falls as ln(h)/h: by 100 × 4.9/9.5 = 52 from h = 2 km to
/// 200 km (measured 4.7e-4 and 9.0e-6 of the peak, a factor 52.6).
/// Asserted: below 1e-3 and 2e-5, and the factor between 40 and 65.
#[test]
fn a_deep_bed_gives_deep_water() {
    let mut v = case();
    v["touchdown"]["settled"] = json!(false);
    v["touchdown"]["x"] = json!(2.5);
    let (_, deep) = run(&v);
    let peak = deep.steps.iter().map(|s| s.w_mid.abs()).fold(0.0, f64::max);
    let mut diffs = Vec::new();
    for lengths in [1e2, 1e4] {
        v["water"]["depth"] = json!(20.0 * lengths);
        let (_, bed) = run(&v);
        let diff = deep
            .steps
            .iter()
            .zip(&bed.steps)
            .map(|(a, b)| (a.w_mid - b.w_mid).abs())
            .fold(0.0, f64::max);
        println!(
            "bed {lengths:e} plate lengths down: |ΔW(0, 0)| ≤ {:.2e} of the peak {peak:.3e} m",
            diff / peak
        );
        diffs.push(diff / peak);
    }
    assert!(diffs[0] < 1e-3 && diffs[1] < 2e-5, "{diffs:?}");
    let factor = diffs[0] / diffs[1];
    assert!((40.0..65.0).contains(&factor), "{factor}");
}

/// (e) The energy balance closes: the aircraft dropped from rest onto an
/// elastic plate (not settled) on an undamped unit, off the centre, for
/// 50 steps. The plane water's discrete energy is exact under Newmark's
/// average acceleration (S symmetric, the footprint's load the transpose
/// of its velocity), so the residual is round-off: asserted below 1e-9 of
/// the peak gravity work, while the water takes up a visible share.
#[test]
fn the_energy_balance_closes_to_round_off() {
    let mut v = case();
    v["touchdown"]["settled"] = json!(false);
    v["touchdown"]["x"] = json!(2.5);
    v["touchdown"]["y"] = json!(1.0);
    let (_, h) = run(&v);
    let grav = h
        .steps
        .iter()
        .map(|s| s.energy.gravity.abs())
        .fold(0.0, f64::max);
    let res = h
        .steps
        .iter()
        .map(|s| s.energy.residual.abs())
        .fold(0.0, f64::max);
    let water = h
        .steps
        .iter()
        .map(|s| s.energy.water_kinetic + s.energy.free_surface)
        .fold(0.0, f64::max);
    println!("residual {res:e}, peak gravity work {grav:e}, peak water energy {water:e}");
    assert!(res < 1e-9 * grav, "residual {res:e} vs {grav:e}");
    assert!(water > 1e-3 * grav, "the water takes part: {water:e}");
}

/// (f) The dense reference water and the fast one, in the same run of the
/// model (a rolling, braking aircraft dropped on the plate): W at the
/// centre, the gear force and the deck under the unit agree to 1e-9 of
/// their peaks (the CG solves' tolerance is 1e-13).
#[test]
fn dense_and_fast_water_give_the_same_run() {
    let mut v = case();
    v["touchdown"] = json!({ "x": -4.0, "y": -1.0, "z": 1.5, "vx": 6.0, "vz": -0.3, "ax": -2.0 });
    let mut runs = Vec::new();
    for op in ["dense", "fast"] {
        v["water"]["operator"] = json!(op);
        runs.push(run(&v).1);
    }
    type Pick = fn(&landing_fsi::observe::plate::PlateObservation) -> f64;
    let fields: [(&str, Pick); 3] = [
        ("w_mid", |o| o.w_mid),
        ("fi", |o| o.fi()),
        ("deck w", |o| o.deck[0].w),
    ];
    for (name, pick) in fields {
        let a: Vec<f64> = runs[0].steps.iter().map(pick).collect();
        let b: Vec<f64> = runs[1].steps.iter().map(pick).collect();
        let peak = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let diff = a
            .iter()
            .zip(&b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        println!("{name}: dense − fast {diff:e} of peak {peak:e}");
        assert!(
            peak > 0.0 && diff <= 1e-9 * peak,
            "{name}: {diff:e} vs {peak:e}"
        );
    }
}

/// Two units across the fuselage at ±2 m on an aircraft that rolls: the
/// settled parked state is level (no roll), each unit carries half the
/// weight, and the deck under them sinks alike; moved 1 m across the deck
/// (touchdown.y), the plate rolls toward the load (W larger on that side).
#[test]
fn units_across_the_fuselage_share_the_weight_and_roll_the_plate() {
    let mut v = case();
    v["landing_beam"]["roll_inertia"] = json!(500.0);
    v["gear"] = json!([
        { "name": "left", "position": 0.0, "lateral": 2.0, "stiffness": 1.0e6, "damping": 0.0, "free_length": 1.0 },
        { "name": "right", "position": 0.0, "lateral": -2.0, "stiffness": 1.0e6, "damping": 0.0, "free_length": 1.0 }
    ]);
    let (model, h) = run(&v);
    assert!(model.structure.rolls());
    let s = &h.steps[0];
    let half = -0.5 * 100.0 * 4.0 * G;
    for u in 0..2 {
        assert!(
            (s.gear.force[u] / half - 1.0).abs() < 1e-9,
            "unit {u}: {}",
            s.gear.force[u]
        );
    }
    assert!(s.roll.abs() < 1e-12, "roll {}", s.roll);
    assert!((s.deck[0].w - s.deck[1].w).abs() < 1e-12 * s.deck[0].w.abs());
    v["touchdown"]["y"] = json!(1.0);
    let (_, h) = run(&v);
    let s = &h.steps[0];
    println!("deck under the units {:e}, {:e}", s.deck[0].w, s.deck[1].w);
    assert!(s.deck[0].w < s.deck[1].w, "the +Y side sinks more");
    assert!(s.roll_parts.1 > 0.0);
}

/// The command line runs a plate into its headline history, the same
/// bytes with one thread or two; refuses the archive, which is the next
/// issue's; a plate's 2-D-only fields and a unit off the deck are refused
/// by name.
#[test]
fn run_writes_a_plate_history_that_does_not_depend_on_threads() {
    let path = temp_path("plate_run", "plate_case.json");
    std::fs::write(&path, case().to_string()).unwrap();
    let mut texts = Vec::new();
    for threads in ["1", "2"] {
        let csv = temp_path("plate_run", &format!("plate_{threads}.csv"));
        let out = bin()
            .args([
                "run",
                "--quiet",
                "--no-archive",
                "--force",
                "--threads",
                threads,
            ])
            .arg(&path)
            .arg("--history")
            .arg(&csv)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        texts.push(std::fs::read_to_string(&csv).unwrap());
    }
    assert_eq!(texts[0], texts[1]);
    let lines: Vec<&str> = texts[0].lines().collect();
    assert_eq!(lines.len(), 52);
    assert!(lines[0].starts_with("t,x_contact,floating_w_mid_over_d,"));
    let out = bin().args(["run", "--quiet"]).arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--no-archive"), "{err}");
}

#[test]
fn a_plates_rules_name_the_field() {
    let refused = |v: &Value, words: &str| {
        let e = Config::from_json(&v.to_string())
            .and_then(landing_fsi::plan::resolve)
            .expect_err("refused");
        assert!(e.to_string().contains(words), "want {words}, got {e}");
    };
    let mut v = case();
    v["gear"][0]["lateral"] = json!(5.5);
    refused(&v, "gear[0].lateral = 5.5: puts the unit's contact");
    let mut v = case();
    v["water"]["panel_size"] = json!(0.3);
    refused(
        &v,
        "water.panel_size = 0.3: must divide floating_plate.length = 20 m",
    );
    let mut v = case();
    v["gear"][0]["footprint"] = json!({ "length": 0.5, "width": -1.0 });
    refused(&v, "gear[0].footprint.width = -1");
    let mut v = case();
    v["landing_beam"]["roll_inertia"] = json!(0.0);
    refused(&v, "landing_beam.roll_inertia = 0");
    let mut v = case();
    v["water"]["margin"] = json!(40.0);
    v["water"]["operator"] = json!("dense");
    refused(&v, "water.operator = \"dense\": factors the grid's");
    // A beam cannot hold a plate's fields.
    let mut paper: Value =
        serde_json::from_str(landing_fsi::config::PAPER_7_2).expect("the paper's case");
    paper["touchdown"]["y"] = json!(0.5);
    refused(&paper, "touchdown.y = 0.5: belongs to a floating_plate");
    // The default grid: a tenth of the shorter side that divides both.
    let c = landing_fsi::plan::resolve(config(&{
        let mut v = case();
        v["water"] = json!({ "density": RHO });
        v
    }))
    .unwrap();
    assert_eq!(c.water.panel_size, Some(1.0));
}

/// (b) The 2-D limit: a plate ten times broader than long (4 m × 40 m,
/// ν = 0) under a line load across its whole breadth (ten units side by
/// side, each a footprint 4 m wide and 0.25 m long, under one landing
/// beam dropped at 0.5 m/s onto attached, undamped gear) against the 2-D
/// model of the same landing per metre of breadth (waterline geometry,
/// 0.25 m elements along X and 8 m of free surface each side, as the 3-D
/// grid's panels and margin along X; 2 m of free surface beyond the
/// plate's sides). W at the plate's centre over 1 s (100 steps) agrees to
/// 1.8 % of its peak (12 × 8 functions; 12 × 16: 1.7 %; margins of 1 m
/// across: 1.6 %): the 3-D water's ends, 5 L away, and the two grids'
/// different truncations. Asserted: the 2 %.
#[test]
fn a_line_load_across_a_broad_plate_deflects_its_middle_as_the_2d_model() {
    let (l, b, units) = (4.0, 40.0, 10);
    let (rho, g, d) = (1000.0, 9.81, 0.1);
    let (ml, k, fl) = (50.0, 2.0e5, 0.5);
    let two = json!({
        "gravity": g,
        "landing_beam": { "length": 1.0, "bending_stiffness": 1.0e6, "mass_per_length": ml, "modes": 4 },
        "floating_beam": { "length": l, "thickness": 0.2, "draft": d, "bending_stiffness": 2.0e4,
                           "mass_per_length": rho * d, "modes": 12 },
        "gear": { "stiffness": k, "damping": 0.0, "free_length": fl },
        "touchdown": { "x": 0.6, "z": 0.1 + fl, "vx": 0.0, "vz": -0.5, "ax": 0.0 },
        "water": { "density": rho, "interface_elements": 16, "free_surface_elements_per_side": 32,
                   "wetted_surface": "waterline", "free_surface_element_length": 0.25 },
        "time": { "step": 0.01, "end": 1.0 }
    });
    let width = b / units as f64;
    let gear: Vec<Value> = (0..units)
        .map(|u| {
            json!({ "name": format!("u{u}"), "position": 0.0,
                    "lateral": -0.5 * b + width * (u as f64 + 0.5),
                    "stiffness": k * b / units as f64, "damping": 0.0, "free_length": fl,
                    "footprint": { "length": 0.25, "width": width } })
        })
        .collect();
    let three = json!({
        "gravity": g,
        "landing_beam": { "length": 1.0, "bending_stiffness": 1.0e6 * b, "mass_per_length": ml * b, "modes": 4 },
        "floating_plate": { "length": l, "breadth": b, "thickness": 0.2, "draft": d,
                            "bending_stiffness": 2.0e4, "poisson_ratio": 0.0, "mass_per_area": rho * d,
                            "modes": { "x": 12, "y": 8 } },
        "gear": gear,
        "touchdown": { "x": 0.6, "z": 0.1 + fl, "vx": 0.0, "vz": -0.5, "ax": 0.0 },
        "water": { "density": rho, "panel_size": 0.25, "margin": { "x": 8.0, "y": 2.0 } },
        "time": { "step": 0.01, "end": 1.0 }
    });
    let model = landing_fsi::Model::new(&config(&two)).expect("2-D model");
    let mut h2 = landing_fsi::observe::History::default();
    landing_fsi::Simulation::new(&model)
        .run(&mut h2, &AtomicBool::new(false))
        .expect("2-D run");
    let w2: Vec<f64> = h2
        .series("floating_w_mid_over_d")
        .iter()
        .map(|w| w * d)
        .collect();
    let (_, h3) = run(&three);
    let w3: Vec<f64> = h3.steps.iter().map(|s| s.w_mid).collect();
    assert_eq!(w2.len(), w3.len());
    let peak = w2.iter().fold(0.0f64, |m, w| m.max(w.abs()));
    let diff = w2
        .iter()
        .zip(&w3)
        .fold(0.0f64, |m, (a, c)| m.max((a - c).abs()));
    println!(
        "W(0, 0): 2-D {:e} m, 3-D {:e} m at 1 s; largest difference {diff:e} m, {:.4} of the 2-D peak {peak:e} m",
        w2.last().unwrap(),
        w3.last().unwrap(),
        diff / peak
    );
    assert!(peak > 0.01 * d, "the deck moves: {peak:e}");
    assert!(diff < 0.02 * peak, "{diff:e} vs peak {peak:e}");
}

/// Ctrl-C (SIGINT) during a plate's run ends it at the current step: exit
/// 130, the history whole up to that step, and the message says so.
#[test]
fn interrupting_a_plate_run_leaves_a_complete_history() {
    let mut v = case();
    v["time"]["end"] = json!(2000.0);
    let cfg = temp_path("plate_run", "long_plate.json");
    std::fs::write(&cfg, v.to_string()).unwrap();
    let csv = temp_path("plate_run", "long_plate.csv");
    let _ = std::fs::remove_file(&csv);
    let child = bin()
        .args(["run", "--no-archive", "-q", "--force"])
        .arg(&cfg)
        .arg("--history")
        .arg(&csv)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn");
    let start = std::time::Instant::now();
    while std::fs::metadata(&csv).map(|m| m.len()).unwrap_or(0) < 20_000 {
        assert!(start.elapsed().as_secs() < 120, "run did not start");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let status = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(status.success());
    let out = child.wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    let text = std::fs::read_to_string(&csv).expect("csv");
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert!(
        rows.len() > 10 && rows.len() < 200_000,
        "{} rows",
        rows.len()
    );
    let last = rows.len() - 1;
    let t = rows[last].split(',').next().unwrap();
    assert!(
        err.contains(&format!(
            "interrupted at step {last} (t = {t} s): the history holds every step done"
        )),
        "{err}"
    );
    for (k, r) in rows.iter().enumerate() {
        let v: Vec<f64> = r.split(',').map(|x| x.parse().expect("float")).collect();
        assert_eq!(v.len(), 10);
        assert!((v[0] - k as f64 * 0.01).abs() < 1e-9);
    }
}
