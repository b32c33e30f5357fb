//! The moving-load case of issue #13 against the steady solution of a load
//! moving uniformly over an infinite floating beam on deep water
//! (src/water/steady.rs, whose own checks — the Winkler limit at U = 0, symmetry
//! — are its unit tests), and a short free surface with the absorbing zone
//! against a long one without it.
//!
//! The issue's own case is a measurement, ignored by default (`cargo test
//! --release --test moving_load -- --ignored --nocapture`; settings by
//! environment variables), because its 0.5 % target cannot hold there and
//! docs/validation.md §18 says why with the figures it prints: the 100 m
//! beam's own static deflection under a central load is 5.5 % deeper than
//! the infinite beam's (its ends are 2.35/β from the load). The test that
//! runs is the same case on a beam 100 × softer (EI = 5e6 N m²: 1/β =
//! 6.7 m, so the 100 m beam is infinite for the load to 0.05 %).

mod common;

use landing_fsi::config::{AbsorbingZone, GearContact, WettedSurface};
use landing_fsi::water::steady::FloatingBeam;
use landing_fsi::{Config, Model};

/// The issue's case: a 100 m floating beam (1 m thick, draft 0.5 m,
/// EI = 5e8 N m², 500 kg/m, `modes` modes), N_S interface elements at the
/// waterline, the paper's 1 m, 20 kg/m aircraft (196.2 N/m) on a soft
/// damped gear crossing at `speed` m/s from X = −`speed`·`end`, N_f
/// elements of 0.5 m per side, Δt = 10 ms.
fn case(modes: usize, ns: usize, nf: usize, zone: Option<f64>, speed: f64, end: f64) -> Config {
    let mut c: Config = Config::from_json(include_str!("../examples/moving-load-100m.json"))
        .and_then(landing_fsi::plan::resolve)
        .expect("example");
    c.floating_beam.modes = modes;
    c.water.interface_elements = ns;
    c.water.wetted_surface = WettedSurface::Waterline;
    c.water.free_surface_elements_per_side = nf;
    c.water.free_surface_element_length = Some(0.5);
    c.water.log_kernel_length = None;
    c.water.absorbing_zone = zone.map(|length| AbsorbingZone {
        length,
        strength: None,
        form: None,
        ramp: None,
    });
    c.landing_beam.length = 1.0;
    c.landing_beam.mass_per_length = 20.0;
    c.landing_beam.bending_stiffness = 200.0;
    c.landing_beam.modes = 2;
    let g = c.gear.single_mut().expect("one unit");
    g.stiffness = 2000.0;
    g.damping = 200.0;
    c.gear_contact = GearContact::Attached;
    c.touchdown.x = -speed * end;
    c.touchdown.vx = speed;
    c.touchdown.vz = 0.0;
    c.touchdown.ax = Some(0.0);
    c.time.step = 0.01;
    c.time.end = end;
    c
}

/// The aircraft's weight P (N/m).
fn weight(c: &Config) -> f64 {
    c.landing_beam.mass_per_length * c.landing_beam.length * c.gravity
}

/// The infinite beam's deflection under the load at 1 m/s (steady) and at
/// rest (Winkler), m.
fn under_the_load(c: &Config) -> (f64, f64) {
    let (p, b) = (weight(c), reference(c));
    let (steady, _) = b.steady_deflection(p, 1.0, 0.0).expect("subcritical");
    (steady, b.winkler(p, 0.0))
}

fn reference(c: &Config) -> FloatingBeam {
    FloatingBeam {
        bending_stiffness: c.floating_beam.bending_stiffness,
        mass: c.floating_beam.mass_per_length,
        density: c.water.density,
        gravity: c.gravity,
        depth: c.water.depth,
    }
}

/// The issue's case (200 modes, N_S = 500, N_f = 400 of 0.5 m, a 100 m
/// zone, 40 s): W under the load at t = 40 s against the steady solution,
/// the infinite beam's static (Winkler) deflection and the finite beam's
/// static one, and the deflection history's approach.
#[test]
#[ignore]
fn moving_load_against_the_steady_solution() {
    let modes: usize = env_or("MODES", 200);
    let ns: usize = env_or("NS", 500);
    let nf: usize = env_or("NF", 400);
    let la: f64 = env_or("LA", 100.0);
    let end: f64 = env_or("END", 40.0);
    let ei: f64 = env_or("EI", 5e8);
    let mut c = case(modes, ns, nf, (la > 0.0).then_some(la), 1.0, end);
    c.floating_beam.bending_stiffness = ei;
    let (p, b) = (weight(&c), reference(&c));
    let (steady, winkler) = under_the_load(&c);
    let model = Model::new(&c).expect("model");
    let w_static_finite = common::static_deflection(&model, 0.0, 0.0);
    println!("P {p} N/m: steady infinite {steady:.6e}, Winkler infinite {winkler:.6e}, finite static {w_static_finite:.6e}; c_min {:.2}", b.least_phase_speed());
    let t0 = std::time::Instant::now();
    let (_, h) = common::run(&c);
    for r in h.rows.iter().step_by(200) {
        let ws = common::static_deflection(&model, r[1], r[1]);
        println!(
            "  t {:.1} X {:.1} W_mid {:.4e} F_i/F0 {:.4}  quasi-static W(X_C) {:.4e}",
            r[0],
            r[1],
            r[2] * c.floating_beam.draft,
            r[6],
            ws
        );
    }
    let last = h.rows.last().expect("rows");
    let w = last[2] * c.floating_beam.draft;
    println!(
        "t = {}: W_mid {w:.6e} ({:+.3} % of steady, {:+.3} % of finite static), F_i {:.4}; {:.1} s",
        last[0],
        100.0 * (w / steady - 1.0),
        100.0 * (w / w_static_finite - 1.0),
        last[6],
        t0.elapsed().as_secs_f64()
    );
}

/// The moving load on a soft beam (EI = 5e6 N m², 60 modes, N_S = 200 at
/// the waterline, 1 m/s from X = −40 m, 40 s, Δt = 10 ms) on 600 m of
/// free surface a side (N_f = 1200 of 0.5 m) with a 500 m zone: W under
/// the load at t = 40 s is the steady infinite-beam solution to 0.5 %
/// (measured −0.13 %; 200 modes and N_S = 500: +0.055 %), closer to it
/// than to the static Winkler deflection (the speed deepens the steady one
/// by 0.82 %; measured 0.74 % from the static). Without the zone the same
/// surface is 1.6 % off (asserted > 1 %): the waves of the load's
/// application come back. The 100 m beam's static deflection is the
/// infinite one's to 0.1 % (measured 0.045 %), so the comparison is fair.
/// The zone must be long: the load's application radiates waves hundreds
/// of metres long (200 m + 100 m zone: 3.3 %, 400 m + 300 m: 0.30 %).
#[test]
fn moving_load_on_a_soft_beam_matches_the_steady_solution() {
    let make = |zone: Option<f64>| {
        let mut c = case(60, 200, 1200, zone, 1.0, 40.0);
        c.floating_beam.bending_stiffness = 5e6;
        c
    };
    let c = make(Some(500.0));
    let (steady, winkler) = under_the_load(&c);
    let model = Model::new(&c).expect("model");
    let finite = common::static_deflection(&model, 0.0, 0.0);
    assert!(
        (finite / winkler - 1.0).abs() < 1e-3,
        "finite {finite} vs {winkler}"
    );
    let under = |c: &Config| {
        let (_, h) = common::run(c);
        let last = h.rows.last().expect("rows");
        assert!((last[0] - 40.0).abs() < 1e-9 && last[1].abs() < 1e-9);
        last[2] * c.floating_beam.draft
    };
    let with = under(&c);
    let without = under(&make(None));
    let err = with / steady - 1.0;
    println!(
        "W(0, 40 s): steady {steady:.5e}, Winkler {winkler:.5e}, with the zone {with:.5e} ({:+.3} %), without {without:.5e} ({:+.3} %)",
        100.0 * err,
        100.0 * (without / steady - 1.0)
    );
    assert!(err.abs() < 5e-3, "with the zone: {err}");
    assert!((with - steady).abs() < (with - winkler).abs());
    assert!((without / steady - 1.0).abs() > 0.01);
}

/// The same soft-beam moving load over a flat bed (D13), started settled
/// (no dropped weight, so only the start of the motion radiates): W under
/// the load at 40 s is the steady solution over that depth
/// (src/water/steady.rs with coth(kh)) to 0.5 % at h = 10, 3, 1 and 0.6 m
/// (√(gh) = 9.9 … 2.4 m/s against the load's 1 m/s; kh of the beam's 42 m
/// waves 1.5 … 0.09; the case's draft is 0.5 m, so 0.6 m is as shallow as
/// the rules allow), where the steady solution is 0.3 … 15 % deeper than
/// on deep water: the run follows the depth, not deep water.
#[test]
fn moving_load_over_a_bed_matches_the_steady_solution() {
    let make = |depth: Option<f64>| {
        let mut c = case(60, 200, 1200, Some(500.0), 1.0, 40.0);
        c.floating_beam.bending_stiffness = 5e6;
        c.touchdown.settled = true;
        c.water.depth = depth;
        c
    };
    let under = |c: &Config| {
        let (_, h) = common::run(c);
        let last = h.rows.last().expect("rows");
        assert!((last[0] - 40.0).abs() < 1e-9 && last[1].abs() < 1e-9);
        last[2] * c.floating_beam.draft
    };
    let (steady_deep, _) = under_the_load(&make(None));
    for h in [10.0, 3.0, 1.0, 0.6] {
        let c = make(Some(h));
        let (steady, _) = under_the_load(&c);
        let w = under(&c);
        let err = w / steady - 1.0;
        println!(
            "h = {h} m: W(0, 40 s) {w:.5e}, steady {steady:.5e} ({:+.3} %); deep steady {steady_deep:.5e} ({:+.2} % deeper over the bed)",
            100.0 * err,
            100.0 * (steady / steady_deep - 1.0)
        );
        assert!(err.abs() < 5e-3, "h = {h}: {err}");
        assert!(
            steady < steady_deep,
            "the steady solution deepens over a bed"
        );
    }
}

fn mid_history(c: &Config) -> Vec<f64> {
    let (_, h) = common::run(c);
    h.rows
        .iter()
        .map(|r| r[2] * c.floating_beam.draft)
        .collect()
}

/// A smaller version: W(0, t) on a short surface with the zone and without
/// it against a 4× longer one without it (all with the long one's R0).
#[test]
#[ignore]
fn moving_load_short_surface_against_a_long_one() {
    let modes: usize = env_or("MODES", 60);
    let ns: usize = env_or("NS", 200);
    let nf: usize = env_or("NF", 200);
    let la: f64 = env_or("LA", 50.0);
    let end: f64 = env_or("END", 20.0);
    let t0 = std::time::Instant::now();
    let mut long = case(modes, ns, 4 * nf, None, 1.0, end);
    let r0 = 100.0 + 2.0 * 4.0 * nf as f64 * 0.5;
    long.water.log_kernel_length = Some(r0);
    let mut short_zone = case(modes, ns, nf, Some(la), 1.0, end);
    if std::env::var("FORM").as_deref() == Ok("kinematic") {
        short_zone.water.absorbing_zone.as_mut().unwrap().form =
            Some(landing_fsi::config::ZoneForm::Kinematic);
        short_zone.water.absorbing_zone.as_mut().unwrap().strength =
            Some(1.3 * (2.0 * std::f64::consts::PI * 9.81 / la).sqrt());
    }
    short_zone.water.log_kernel_length = Some(r0);
    let mut short = case(modes, ns, nf, None, 1.0, end);
    short.water.log_kernel_length = Some(r0);
    let l = mid_history(&long);
    let z = mid_history(&short_zone);
    let s = mid_history(&short);
    let peak = l.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let off = |a: &[f64]| {
        a.iter()
            .zip(&l)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
            / peak
    };
    println!("modes {modes} N_S {ns} N_f {nf} zone {la} end {end}: short+zone {:.4}, short {:.4}, at end: long {:.5e} zone {:.5e} short {:.5e}; {:.1} s", off(&z), off(&s), l.last().unwrap(), z.last().unwrap(), s.last().unwrap(), t0.elapsed().as_secs_f64());
}

/// A measurement's parameter from the environment variable `name`, else
/// `default` (the ignored measurements above take their sizes this way).
fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// The issue's own sizing — 200 modes, N_S = 500 at the waterline, N_f =
/// 400 elements of 0.5 m a side (a quarter of the 1600 of a long-domain
/// run) with a 100 m zone, the 196.2 N/m aircraft on its soft gear at
/// 1 m/s from X = −40 m, 40 s, Δt = 10 ms — on the beam that is infinite
/// for the load (EI = 5e6 N m², above), started settled (`touchdown.settled`:
/// at rest in the static equilibrium with the aircraft parked at −40 m, so
/// no weight is applied suddenly): W under the load at t = 40 s is the
/// steady solution to 0.5 %. Measured +0.147 % (a 150 m zone: +0.057 %;
/// without the zone −0.133 %; the same case started by the paper's
/// touchdown, the full weight at once, +3.28 %: its long waves need the
/// 400 m + 300 m surface of the test above). On the #11 example's EI = 5e8
/// the same run ends +5.7 % off, the finite beam's own static excess
/// (docs/validation.md §18).
#[test]
fn issue_sizing_started_settled_matches_the_steady_solution() {
    let mut c = case(200, 500, 400, Some(100.0), 1.0, 40.0);
    c.floating_beam.bending_stiffness = 5e6;
    c.touchdown.settled = true;
    let (steady, winkler) = under_the_load(&c);
    let (_, h) = common::run(&c);
    let last = h.rows.last().expect("rows");
    assert!((last[0] - 40.0).abs() < 1e-9 && last[1].abs() < 1e-9);
    let w = last[2] * c.floating_beam.draft;
    let err = w / steady - 1.0;
    println!(
        "W(0, 40 s) {w:.6e}: steady {steady:.6e} ({:+.3} %), Winkler {winkler:.6e}",
        100.0 * err
    );
    assert!(err.abs() < 5e-3, "{err}");
    assert!((w - steady).abs() < (w - winkler).abs());
}

/// A settled start is a rest state: parked (V_X0 = 0) it stays where it
/// starts — the static solution — with every velocity and acceleration
/// round-off, the water at rest and the gear carrying the weight; and it
/// is refused with a touchdown motion or unilateral units.
#[test]
fn a_settled_start_is_at_rest() {
    let mut c = case(20, 100, 100, None, 0.0, 1.0);
    c.touchdown.x = -20.0;
    c.touchdown.settled = true;
    let model = Model::new(&c).expect("model");
    let x0 = model.static_solution(-20.0);
    let scale = x0.amax();
    let mut worst = 0.0f64;
    let mut water = 0.0f64;
    common::run_with(&c, |f| {
        let q = f.obs.q.iter().chain(&f.obs.big_q);
        let moved = q
            .zip(x0.iter())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let rates = f
            .obs
            .q_dot
            .iter()
            .chain(&f.obs.big_q_dot)
            .chain(&f.obs.q_ddot)
            .chain(&f.obs.big_q_ddot)
            .fold(0.0f64, |m, v| m.max(v.abs()));
        worst = worst.max(moved / scale).max(rates / scale);
        water = f
            .water
            .phi_dot
            .iter()
            .chain(&f.water.phi)
            .fold(water, |m, v| m.max(v.abs()));
        assert!(f.obs.q[0] < 0.0, "the aircraft has settled on its gear");
    });
    println!(
        "settled and parked: largest drift or rate {worst:.1e} of the static state, water {water:.1e}"
    );
    assert!(worst < 1e-9, "{worst}");
    assert!(water < 1e-9 * scale, "{water}");
    // Unilateral units that all push when parked may start settled (a
    // take-off's start); one that would pull is refused (tests/take_off.rs).
    let mut unilateral = c.clone();
    unilateral.gear_contact = GearContact::Unilateral;
    assert!(Model::new(&unilateral).is_ok());
    // A settled start with a sink rate is refused, naming the field.
    let mut bad = c.clone();
    bad.touchdown.vz = -0.5;
    let e = Model::new(&bad).err().expect("refused").to_string();
    assert!(e.contains("touchdown.vz"), "touchdown.vz: {e}");
}
