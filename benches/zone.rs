//! The absorbing zone (D12): reflection coefficients by forced heave
//! (docs/validation.md), and the cost of a step with the zone in both
//! operators.
//!
//! `cargo bench --bench zone -- reflection [element] [zone length]` prints
//! R(λ) over the band; `cargo bench --bench zone -- cost` times the step.

use landing_fsi::config::{AbsorbingZone, WaterOperator, ZoneForm, ZoneRamp};
use landing_fsi::tools::zone_reflection::forced_heave;
use std::f64::consts::PI;

/// The §7.2 platform forced in heave at wavelength λ, on a free surface of
/// elements `el` long reaching a zone of length `la` (m) after a window of
/// 2.5 λ beyond one λ from the beam.
fn case(el: f64, la: f64, lambda: f64, zone: Option<(f64, ZoneForm, ZoneRamp)>) -> (f64, f64, f64) {
    let mut c = landing_fsi::plan::paper();
    c.water.log_kernel_length = None;
    c.water.free_surface_element_length = Some(el);
    let g = c.gravity;
    let omega = (2.0 * PI * g / lambda).sqrt();
    let period = 2.0 * PI / omega;
    let w0 = lambda + 1.0;
    let w1 = w0 + 2.5 * lambda;
    let extent = w1 + 0.25 * lambda + la;
    c.water.free_surface_elements_per_side = (extent / el).ceil() as usize;
    c.water.absorbing_zone = zone.map(|(ratio, form, ramp)| AbsorbingZone {
        length: la,
        strength: Some(ratio * (2.0 * PI * g / la).sqrt()),
        form: Some(form),
        ramp: Some(ramp),
    });
    let steps_per_period = 40.0;
    c.time.step = (period / steps_per_period * 1e6).round() / 1e6;
    let cg = g / (2.0 * omega);
    let t_end = 2.0 * (extent + la) / cg + 12.0 * period;
    c.time.end = t_end;
    let r = forced_heave(&c, omega, (w0, w1), t_end, 6).expect("water");
    (r.coefficient(), r.misfit, r.k / (omega * omega / g))
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let what = args.first().map(String::as_str).unwrap_or("reflection");
    match what {
        "reflection" => {
            let el: f64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(0.375);
            let la: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(30.0);
            let ratio: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1.0);
            let form = match args.get(4).map(String::as_str) {
                Some("both") => ZoneForm::Both,
                _ => ZoneForm::Kinematic,
            };
            let ramp = match args.get(5).map(String::as_str) {
                Some("quadratic") => ZoneRamp::Quadratic,
                _ => ZoneRamp::Cubic,
            };
            let none = args.get(6).map(String::as_str) == Some("none");
            println!("element {el} m, zone {la} m, strength {ratio} ω_a, {form:?}, {ramp:?}");
            println!("lambda_m  lambda/La  f_Hz  R  misfit  k/k0");
            // λ from 8 elements to 1.6 L_a (or the list in LAMBDAS, in units of L_a).
            let lambdas: Vec<f64> = match std::env::var("LAMBDAS") {
                Ok(s) => s
                    .split(',')
                    .map(|x| x.parse::<f64>().expect("number") * la)
                    .collect(),
                Err(_) => {
                    let mut v = vec![8.0 * el];
                    for r in [
                        0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.4, 1.6,
                    ] {
                        if r * la > v[v.len() - 1] * 1.2 {
                            v.push(r * la);
                        }
                    }
                    v
                }
            };
            for lambda in lambdas {
                let f = (9.8 / (2.0 * PI * lambda)).sqrt();
                let (r, mis, kr) = case(el, la, lambda, (!none).then_some((ratio, form, ramp)));
                println!(
                    "{lambda:.3} {:.3} {f:.4} {r:.5} {mis:.2e} {kr:.4}",
                    lambda / la
                );
            }
        }
        "growth" => {
            // σ of the paper's mesh with ln r in metres, with and without a zone.
            use landing_fsi::config::WettedSurface;
            use landing_fsi::water::mesh::Mesh;
            use landing_fsi::water::stability::free_surface_growth_rate_with;
            use landing_fsi::water::zone::ZoneRates;
            let nf: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1000);
            let la: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(60.0);
            let ratio: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1.3);
            let form = match args.get(4).map(String::as_str) {
                Some("both") => ZoneForm::Both,
                _ => ZoneForm::Kinematic,
            };
            let mesh = Mesh::landing(15.0, 0.05, 40, nf, 0.375, WettedSurface::Draft);
            let t = std::time::Instant::now();
            let none = free_surface_growth_rate_with(&mesh, 9.8, 1.0, None);
            let t1 = t.elapsed().as_secs_f64();
            let z = AbsorbingZone {
                length: la,
                strength: Some(ratio * (2.0 * PI * 9.8 / la).sqrt()),
                form: Some(form),
                ramp: Some(ZoneRamp::Quadratic),
            };
            let rates = ZoneRates::new(&mesh, &z);
            let t = std::time::Instant::now();
            let with = free_surface_growth_rate_with(&mesh, 9.8, 1.0, Some(&rates));
            println!(
                "N_f {nf}: σ without zone {none:.5} 1/s ({t1:.1} s), with a {la} m {form:?} zone at {ratio} ω_a {with:.3e} 1/s ({:.1} s)",
                t.elapsed().as_secs_f64()
            );
        }
        "cost" => {
            // The water's step (history + advance) alone, four variants side
            // by side: the §7.2 mesh (N_f = 1000 per side) with a 60 m zone
            // (160 elements) and with a 150 m one (400 elements).
            for (nf, la) in [(1000usize, 60.0), (1000, 150.0), (400, 60.0)] {
                let mut c = landing_fsi::plan::paper();
                c.water.free_surface_elements_per_side = nf;
                c.water.log_kernel_length = None;
                println!(
                    "§7.2 mesh, N_f = {nf}, zone {la} m ({} elements per side)",
                    (la / 0.375f64).round()
                );
                let mut times = Vec::new();
                for (op, zone) in [
                    (WaterOperator::Dense, false),
                    (WaterOperator::Dense, true),
                    (WaterOperator::Fast, false),
                    (WaterOperator::Fast, true),
                ] {
                    let mut c = c.clone();
                    c.water.operator = Some(op);
                    c.water.absorbing_zone = zone.then_some(AbsorbingZone {
                        length: la,
                        strength: None,
                        form: None,
                        ramp: None,
                    });
                    let c = landing_fsi::plan::resolve(c).expect("valid");
                    let t0 = std::time::Instant::now();
                    let model = landing_fsi::Model::new(&c).expect("model");
                    let setup = t0.elapsed().as_secs_f64();
                    let water = &model.water;
                    let mut state = landing_fsi::water::WaterState::rest(water.mesh.len());
                    let mut work = water.line_work();
                    let m = model.structure.floating.len();
                    let mut q = vec![0.0; m];
                    let q_old = vec![0.0; m];
                    let steps = 2000;
                    let t1 = std::time::Instant::now();
                    for k in 0..steps {
                        q[0] = 1e-3 * (0.01 * k as f64).sin();
                        water.history(&state, &q_old, k as f64 * c.time.step, &mut work);
                        water.advance(&mut state, &q, &mut work);
                    }
                    let per = t1.elapsed().as_secs_f64() / steps as f64;
                    println!(
                        "  {op:?}{}: setup {setup:.2} s, water step {:.1} µs",
                        if zone { " + zone" } else { "" },
                        1e6 * per
                    );
                    times.push(per);
                }
                println!(
                    "  ratios per step: dense zone/none {:.2}, fast zone/none {:.2}, dense/fast with zone {:.1}",
                    times[1] / times[0],
                    times[3] / times[2],
                    times[1] / times[3]
                );
            }
        }
        "release" => {
            // tests/absorbing_zone.rs's heave release: W(0, t) of the three
            // surfaces, every 5th step, as columns t, long, short + zone, short.
            use landing_fsi::config::WettedSurface;
            let run = |nf: usize, la: Option<f64>| {
                let mut c = landing_fsi::plan::paper();
                c.touchdown.x = 0.0;
                c.touchdown.vx = 0.0;
                c.touchdown.ax = Some(0.0);
                c.touchdown.vz = 0.0;
                c.water.wetted_surface = WettedSurface::Closed;
                c.water.log_kernel_length = Some(15.0 + 2.0 * 1600.0 * 0.375);
                c.water.free_surface_elements_per_side = nf;
                c.water.absorbing_zone = la.map(|length| AbsorbingZone {
                    length,
                    strength: None,
                    form: None,
                    ramp: None,
                });
                c.time.step = 0.01;
                c.time.end = 60.0;
                let model = landing_fsi::Model::new(&c).expect("model");
                let mut h = landing_fsi::observe::History::default();
                landing_fsi::Simulation::new(&model)
                    .run(&mut h, &std::sync::atomic::AtomicBool::new(false))
                    .expect("run");
                h.rows
                    .iter()
                    .map(|r| (r[0], r[2] * c.floating_beam.draft))
                    .collect::<Vec<_>>()
            };
            let long = run(1600, None);
            let zone = run(200, Some(60.0));
            let short = run(200, None);
            println!("t long short_zone short");
            for i in (0..long.len()).step_by(5) {
                println!(
                    "{} {:e} {:e} {:e}",
                    long[i].0, long[i].1, zone[i].1, short[i].1
                );
            }
        }
        _ => {
            let _ = WaterOperator::Fast;
            eprintln!("unknown: {what}");
        }
    }
}
