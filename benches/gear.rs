//! The cost of several gear units: the §7.2 step (1000 steps) with the
//! paper's one unit against three unilateral units (nose, two mains), run
//! alternately in one process. Prints each variant's time per step (best
//! and median of the repeats) and their ratio. `cargo bench --bench gear
//! [-- REPEATS]`.

use landing_fsi::config::{GearContact, GearSpec, GearUnit};
use landing_fsi::observe::Discard;
use landing_fsi::{Model, Simulation};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

fn per_step(model: &Model) -> f64 {
    let mut sim = Simulation::new(model);
    let t = Instant::now();
    sim.run(&mut Discard, &AtomicBool::new(false)).expect("run");
    t.elapsed().as_secs_f64() / model.steps() as f64
}

fn main() {
    let repeats: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(7);
    let one = landing_fsi::plan::paper();
    let mut three = one.clone();
    let unit = |name: &str, position: f64, k: f64, c: f64| GearUnit {
        name: name.into(),
        position,
        stiffness: k,
        damping: c,
        free_length: 0.1,
        lateral: 0.0,
        footprint: None,
    };
    three.gear_contact = GearContact::Unilateral;
    three.gear = GearSpec::Units(vec![
        unit("main-left", -0.1, 9e3, 4.5e3),
        unit("main-right", -0.05, 9e3, 4.5e3),
        unit("nose", 0.4, 2e3, 1e3),
    ]);
    let (m1, m3) = (Model::new(&one).unwrap(), Model::new(&three).unwrap());
    let (mut t1, mut t3) = (Vec::new(), Vec::new());
    for _ in 0..repeats {
        t1.push(per_step(&m1));
        t3.push(per_step(&m3));
    }
    for t in [&mut t1, &mut t3] {
        t.sort_by(f64::total_cmp);
    }
    let med = |t: &[f64]| t[t.len() / 2];
    println!(
        "§7.2, {} steps, {repeats} alternating repeats each",
        m1.steps()
    );
    println!(
        "one unit (attached):        best {:.4} ms/step, median {:.4} ms/step",
        t1[0] * 1e3,
        med(&t1) * 1e3
    );
    println!(
        "three units (unilateral):   best {:.4} ms/step, median {:.4} ms/step",
        t3[0] * 1e3,
        med(&t3) * 1e3
    );
    println!(
        "ratio three / one:          best {:.3}, median {:.3}",
        t3[0] / t1[0],
        med(&t3) / med(&t1)
    );
}
