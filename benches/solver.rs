//! Solver speed on the paper's §7.2 case (1000 steps, N = 2040): setup,
//! time per step and total, solver only (no output). `cargo bench --bench
//! solver [-- REPEATS]`.

use landing_fsi::observe::Discard;
use landing_fsi::{Model, Simulation};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

fn main() {
    let repeats: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(3);
    let config = landing_fsi::plan::paper();
    println!(
        "§7.2: N = {} elements, {} steps, {} threads",
        2 * config.water.free_surface_elements_per_side + config.water.interface_elements,
        config.steps(),
        rayon::current_num_threads()
    );
    let mut rows = Vec::new();
    for k in 0..repeats {
        let t0 = Instant::now();
        let model = Model::new(&config).expect("paper case");
        let setup = t0.elapsed().as_secs_f64();
        let mut sim = Simulation::new(&model);
        let t1 = Instant::now();
        sim.run(&mut Discard, &AtomicBool::new(false)).expect("run");
        let stepping = t1.elapsed().as_secs_f64();
        let per_step = stepping / model.steps() as f64;
        println!(
            "run {}: setup {:.3} s, {:.3} ms/step, stepping {:.3} s, total {:.3} s",
            k + 1,
            setup,
            per_step * 1e3,
            stepping,
            setup + stepping
        );
        rows.push((setup, per_step, setup + stepping));
    }
    rows.sort_by(|a, b| a.2.total_cmp(&b.2));
    let best = rows[0];
    println!(
        "best: setup {:.3} s, {:.3} ms/step, total {:.3} s",
        best.0,
        best.1 * 1e3,
        best.2
    );
}
