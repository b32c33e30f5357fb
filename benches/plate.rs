//! The plate's water (src/water/plane/): one time step of the dense and
//! the fast operator side by side on growing grids, and the fast one alone
//! where the dense matrix would not fit; the FFT product of S against the
//! dense product; and the whole 3-D wide-body model
//! (examples/airport-widebody-3d.json): its setup and its first steps.
//! `cargo bench --bench plate [-- REPEATS]`.
//!
//! The grid holds a plate of a quarter of its panels (a centred rectangle)
//! with three shapes; the step is `history` + `history_load` + `advance`
//! with a prescribed modal velocity, Newmark (¼, ½), Δt = 0.05 s, panels
//! of 1 m.

use landing_fsi::observe::plate::{PlateHistory, PlateSimulation};
use landing_fsi::time::plate_model::PlateModel;
use landing_fsi::time::scheme::Scheme;
use landing_fsi::water::plane::grid::PlaneGrid;
use landing_fsi::water::plane::single_layer::{DenseSingleLayer, FastSingleLayer};
use landing_fsi::water::plane::water::{PlaneOperator, PlaneSea, PlaneWater};
use landing_fsi::water::{Hydrodynamics, WaterState};
use std::time::Instant;

fn water(n: usize, op: PlaneOperator) -> PlaneWater {
    water_over(n, op, None)
}

/// [`water`] over a bed `depth` m down (None: deep).
fn water_over(n: usize, op: PlaneOperator, depth: Option<f64>) -> PlaneWater {
    let grid = PlaneGrid::centred(2 * n, n, 1.0);
    let centres = grid.centres();
    let (hx, hy) = (0.5 * n as f64, 0.25 * n as f64);
    let wetted = centres
        .iter()
        .map(|(x, y)| x.abs() < hx && y.abs() < hy)
        .collect();
    let shapes: Vec<Vec<f64>> = vec![
        centres.iter().map(|_| 1.0).collect(),
        centres.iter().map(|(x, _)| *x / hx).collect(),
        centres
            .iter()
            .map(|(x, _)| (x / hx).powi(2) - 0.3)
            .collect(),
    ];
    PlaneWater::new(
        grid,
        wetted,
        &shapes,
        PlaneSea {
            density: 1025.0,
            gravity: 9.81,
            zone: None,
            depth,
        },
        Scheme::newmark(0.05, 0.25, 0.5),
        op,
    )
    .expect("water")
}

/// Best seconds per step over `repeats` runs of `steps` steps.
fn per_step(w: &PlaneWater, steps: usize, repeats: usize) -> f64 {
    let mut best = f64::INFINITY;
    let mut load = vec![0.0; 3];
    for _ in 0..repeats {
        let mut s = WaterState::rest(w.len());
        let mut work = w.work();
        let t = Instant::now();
        for k in 1..=steps {
            let tk = k as f64 * 0.05;
            let q = [0.01 * tk.sin(), 0.0, 0.001];
            w.history(&s, &q, tk, &mut work);
            w.history_load(&mut work, &mut load);
            w.advance(&mut s, &q, &mut work);
        }
        best = best.min(t.elapsed().as_secs_f64() / steps as f64);
    }
    best
}

fn main() {
    let repeats: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(3);
    println!(
        "one step of the plane water, best of {repeats} (grid 2n × n panels, plate a quarter):"
    );
    println!(
        "{:>10} {:>8} {:>14} {:>14} {:>8}",
        "grid", "panels", "dense (ms)", "fast (ms)", "ratio"
    );
    for n in [8, 16, 24, 32] {
        let (dense, fast) = (
            water(n, PlaneOperator::Dense),
            water(n, PlaneOperator::Fast),
        );
        let (d, f) = (per_step(&dense, 20, repeats), per_step(&fast, 20, repeats));
        println!(
            "{:>10} {:>8} {:>14.3} {:>14.3} {:>8.2}",
            format!("{}×{n}", 2 * n),
            2 * n * n,
            1e3 * d,
            1e3 * f,
            d / f
        );
    }
    for n in [64, 128] {
        let fast = water(n, PlaneOperator::Fast);
        let f = per_step(&fast, 10, repeats);
        println!(
            "{:>10} {:>8} {:>14} {:>14.3} {:>8}",
            format!("{}×{n}", 2 * n),
            2 * n * n,
            "-",
            1e3 * f,
            "-"
        );
    }
    println!("\none fast step deep and over a bed n/4 m down, side by side, best of {repeats}:");
    println!(
        "{:>10} {:>8} {:>14} {:>14} {:>8}",
        "grid", "panels", "deep (ms)", "bed (ms)", "ratio"
    );
    for n in [32, 64] {
        let deep = water(n, PlaneOperator::Fast);
        let bed = water_over(n, PlaneOperator::Fast, Some(0.25 * n as f64));
        let (d, b) = (per_step(&deep, 10, repeats), per_step(&bed, 10, repeats));
        println!(
            "{:>10} {:>8} {:>14.3} {:>14.3} {:>8.2}",
            format!("{}×{n}", 2 * n),
            2 * n * n,
            1e3 * d,
            1e3 * b,
            b / d
        );
    }
    println!("\nthe product S x alone, best of {repeats}:");
    println!(
        "{:>10} {:>8} {:>14} {:>14} {:>8}",
        "grid", "panels", "dense (ms)", "FFT (ms)", "ratio"
    );
    for n in [16, 32, 48] {
        let grid = PlaneGrid::centred(2 * n, n, 1.0);
        let (dense, fast) = (DenseSingleLayer::new(&grid), FastSingleLayer::new(&grid));
        let x: Vec<f64> = (0..grid.len()).map(|k| (k as f64 * 0.37).sin()).collect();
        let mut y = vec![0.0; grid.len()];
        let mut s = fast.scratch();
        let (mut d, mut f) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..repeats {
            let t = Instant::now();
            dense.apply(&x, &mut y);
            d = d.min(t.elapsed().as_secs_f64());
            let t = Instant::now();
            fast.apply(&x, &mut y, &mut s);
            f = f.min(t.elapsed().as_secs_f64());
        }
        println!(
            "{:>10} {:>8} {:>14.3} {:>14.3} {:>8.1}",
            format!("{}×{n}", 2 * n),
            grid.len(),
            1e3 * d,
            1e3 * f,
            d / f
        );
    }
    wide_body(repeats);
}

/// The 3-D wide-body landing: PlateModel::new (the plate's 240 modes, the
/// water's impulsive and C columns on 8064 panels) and the first 300 steps
/// (touchdown at t = 0: the water is busy from the first step).
fn wide_body(repeats: usize) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/airport-widebody-3d.json"
    );
    let mut c = landing_fsi::Config::from_json(&std::fs::read_to_string(path).unwrap()).unwrap();
    c.time.end = 3.0;
    let (mut setup, mut step) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..repeats.min(2) {
        let t = Instant::now();
        let model = PlateModel::new(&c).expect("the wide-body plate model");
        setup = setup.min(t.elapsed().as_secs_f64());
        let mut sim = PlateSimulation::new(&model);
        let t = Instant::now();
        let mut h = PlateHistory::default();
        sim.run(&mut h, &std::sync::atomic::AtomicBool::new(false))
            .expect("run");
        step = step.min(t.elapsed().as_secs_f64() / model.steps() as f64);
    }
    println!(
        "\nthe 3-D wide-body model (examples/airport-widebody-3d.json, 8064 panels, 240 plate modes), best of {}:",
        repeats.min(2)
    );
    println!(
        "  setup {setup:.2} s, a step {:.1} ms over the first 300 (2500 steps: {:.1} min)",
        1e3 * step,
        2500.0 * step / 60.0
    );
}
