//! The water operators at scale, side by side in one process (issue #11):
//! setup, time per step and total of `dense` and `fast` on the same case,
//! and their ratio; solver only (no output). `cargo bench --bench scale
//! [-- CASE… [--reps R]]` with CASE among `big`, `8040`, `moving`, `depth`, `paper`
//! (default: all, `big` first so that its peak memory is its own); each
//! side-by-side case runs each operator R times (default 2) and keeps the
//! best, the figure least disturbed by the rest of the machine.
//!
//! - big: N = 20 040 (§7.2 with N_f = 10⁴ per side), 1000 steps, fast only,
//!   with the process's peak resident memory; dense would need the memory
//!   estimated from its matrices (printed).
//! - 8040: §7.2 with N_f = 4000 per side, 1000 steps.
//! - moving: examples/moving-load-100m.json (L = 100 m, 200 floating modes,
//!   N_S = 500, N_f = 1600 per side of 0.5 m, 4000 steps of 10 ms).
//! - depth: the moving-load case with the fast operator on deep water and
//!   over a bed at h = 20 m (D13), side by side, and their ratio: what the
//!   bed's image costs (one more FFT product of Ĥ a step, and S⁻¹D_SF and
//!   S⁻¹M_SF in place of S⁻¹K_S).
//! - paper: §7.2 as published (N = 2040, 1000 steps).

use landing_fsi::config::WaterOperator;
use landing_fsi::observe::Discard;
use landing_fsi::{Config, Model, Simulation};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// Setup, per step and total (s) of one run.
fn time(config: &Config, op: WaterOperator) -> (f64, f64, f64) {
    let mut c = config.clone();
    c.water.operator = Some(op);
    let t0 = Instant::now();
    let model = Model::new(&c).expect("valid case");
    let setup = t0.elapsed().as_secs_f64();
    if let Some((r, blocks)) = model.water.fast_ranks() {
        println!("  (fast: far-side rank {r}; per block N_st, ranks of S⁻¹K_S and P: {blocks:?})");
    }
    println!(
        "  (C's free-surface rows applied at inner dimensions {:?})",
        model.water.c_free_ranks()
    );
    let mut sim = Simulation::new(&model);
    let t1 = Instant::now();
    sim.run(&mut Discard, &AtomicBool::new(false)).expect("run");
    let stepping = t1.elapsed().as_secs_f64();
    assert_eq!(sim.step_number(), model.steps());

    (setup, stepping / model.steps() as f64, setup + stepping)
}

/// Peak resident memory of this process so far (MB), from /proc.
fn peak_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn row(name: &str, (setup, step, total): (f64, f64, f64)) {
    println!(
        "  {name:<6} setup {setup:8.3} s   {:8.3} ms/step   total {total:8.3} s",
        step * 1e3
    );
}

/// The best (smallest total) of `reps` runs: the figure least disturbed
/// by whatever else the machine did meanwhile.
fn best(c: &Config, op: WaterOperator, reps: usize) -> (f64, f64, f64) {
    (0..reps.max(1))
        .map(|_| time(c, op))
        .min_by(|a, b| a.2.total_cmp(&b.2))
        .expect("one run")
}

fn side_by_side(title: &str, c: &Config, reps: usize) {
    let n = 2 * c.water.free_surface_elements_per_side + c.water.interface_elements;
    println!("{title}: N = {n}, {} steps, best of {reps}", c.steps());
    let dense = best(c, WaterOperator::Dense, reps);
    row("dense", dense);
    let fast = best(c, WaterOperator::Fast, reps);
    row("fast", fast);
    println!(
        "  ratio dense/fast: setup {:.1}×, per step {:.1}×, total {:.1}×",
        dense.0 / fast.0,
        dense.1 / fast.1,
        dense.2 / fast.2
    );
}

fn paper_with(nf: usize) -> Config {
    let mut c = landing_fsi::plan::paper();
    c.water.free_surface_elements_per_side = nf;
    c
}

/// Bytes the dense operator's setup holds at once for N elements, N_f per
/// side: the four mirror layers (n² each per block), the LU of
/// a4 G + a1 H and of the consistent start's matrix (n² per block), EG
/// (n × N_f per block) — a lower bound.
fn dense_bytes(n: usize, nf: usize) -> f64 {
    let (ns, na) = (n.div_ceil(2) as f64, (n / 2) as f64);
    let sq = ns * ns + na * na;
    8.0 * (2.0 * sq + 2.0 * sq + (ns + na) * nf as f64)
}

fn main() {
    let all: Vec<String> = std::env::args().skip(1).collect();
    // `--reps R`: each operator run R times, the best kept (default 2).
    let reps = all
        .iter()
        .position(|a| a == "--reps")
        .and_then(|i| all.get(i + 1)?.parse().ok())
        .unwrap_or(2);
    let args: Vec<String> = all
        .iter()
        .filter(|a| !a.starts_with('-') && a.parse::<usize>().is_err())
        .cloned()
        .collect();
    let want = |k: &str| args.is_empty() || args.iter().any(|a| a == k);
    println!("{} threads", rayon::current_num_threads());
    if want("big") {
        let c = paper_with(10_000);
        let n = 2 * 10_000 + c.water.interface_elements;
        println!("big: N = {n}, {} steps, fast only", c.steps());
        row("fast", time(&c, WaterOperator::Fast));
        println!(
            "  peak resident memory {:.0} MB; dense would hold at least {:.1} GB",
            peak_mb(),
            dense_bytes(n, 10_000) / 1e9
        );
    }
    if want("8040") {
        side_by_side(
            "N = 8040 (§7.2, N_f = 4000 per side)",
            &paper_with(4000),
            reps,
        );
    }
    if want("moving") {
        let c =
            Config::from_json(include_str!("../examples/moving-load-100m.json")).expect("example");
        side_by_side("moving load (examples/moving-load-100m.json)", &c, reps);
    }
    if want("depth") {
        let c =
            Config::from_json(include_str!("../examples/moving-load-100m.json")).expect("example");
        let mut bed = c.clone();
        bed.water.depth = Some(20.0);
        let n = 2 * c.water.free_surface_elements_per_side + c.water.interface_elements;
        println!(
            "depth (examples/moving-load-100m.json, fast): N = {n}, {} steps, best of {reps}",
            c.steps()
        );
        let deep = best(&c, WaterOperator::Fast, reps);
        row("deep", deep);
        let over = best(&bed, WaterOperator::Fast, reps);
        row("h=20m", over);
        println!(
            "  ratio bed/deep: setup {:.2}×, per step {:.2}×, total {:.2}×",
            over.0 / deep.0,
            over.1 / deep.1,
            over.2 / deep.2
        );
    }
    if want("paper") {
        side_by_side(
            "§7.2 (examples/paper-7.2.json)",
            &landing_fsi::plan::paper(),
            reps,
        );
    }
}
