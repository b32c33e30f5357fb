//! Convergence of the §7.2 landing (examples/paper-7.2.json) under time-step
//! halving and mesh doubling: mid-point W and F_i at t = 1, 2, 3 s. The
//! printed tables are the ones in docs/validation.md.

mod common;
use landing_fsi::Config;

const TIMES: [f64; 3] = [1.0, 2.0, 3.0];

/// (W_mid/d, F_i/F_0) at each of TIMES.
fn samples(c: &Config) -> Vec<(f64, f64)> {
    let (_, h) = common::run(c);
    let t = h.series("t");
    let w = h.series("floating_w_mid_over_d");
    let f = h.series("fi_over_f0");
    TIMES
        .iter()
        .map(|&ti| (common::at(&t, &w, ti), common::at(&t, &f, ti)))
        .collect()
}

fn table(label: &str, runs: &[Vec<(f64, f64)>]) -> Vec<[f64; 2]> {
    println!("{label}");
    let mut out = Vec::new();
    for (k, &ti) in TIMES.iter().enumerate() {
        let w: Vec<f64> = runs.iter().map(|r| r[k].0).collect();
        let f: Vec<f64> = runs.iter().map(|r| r[k].1).collect();
        let order = |v: &[f64]| ((v[0] - v[1]) / (v[1] - v[2])).abs().log2();
        let (ow, of) = (order(&w), order(&f));
        println!(
            "| {ti} s | W/d {:.6} {:.6} {:.6} | order {ow:.2} | F_i/F0 {:.6} {:.6} {:.6} | order {of:.2} |",
            w[0], w[1], w[2], f[0], f[1], f[2]
        );
        out.push([ow, of]);
    }
    out
}

/// Δt = 5, 2.5, 1.25 ms. Newmark's average-acceleration rule is second
/// order: the observed order log2(|u₁ − u₂| / |u₂ − u₃|) of the mid-point
/// deflection is asserted in [1.7, 2.3] at each time; F_i, which carries
/// the landing beam's modes above the Nyquist frequency (their aliasing
/// changes as Δt halves), is asserted to converge (changes shrink) with an
/// order above 1.
#[test]
fn time_step_halving_converges_at_second_order() {
    let runs: Vec<_> = [1.0, 0.5, 0.25]
        .iter()
        .map(|&f| {
            let mut c = landing_fsi::plan::paper();
            c.time.step = 0.005 * f;
            samples(&c)
        })
        .collect();
    let orders = table("Δt halving (5, 2.5, 1.25 ms)", &runs);
    for (k, [ow, of]) in orders.iter().enumerate() {
        assert!((1.7..=2.3).contains(ow), "t = {}: W order {ow}", TIMES[k]);
        assert!(*of > 1.0, "t = {}: F_i order {of}", TIMES[k]);
    }
}

/// N_S = 40, 80, 160 with N_f = 1000, 2000, 4000 (the same 375 m of free
/// surface each side, elements halved). The changes of W_mid and F_i must
/// shrink from one doubling to the next at every time.
#[test]
fn mesh_doubling_changes_shrink() {
    let runs: Vec<_> = [1, 2, 4]
        .iter()
        .map(|&r| {
            let mut c = landing_fsi::plan::paper();
            c.water.interface_elements = 40 * r;
            c.water.free_surface_elements_per_side = 1000 * r;
            samples(&c)
        })
        .collect();
    table(
        "mesh doubling (N_S 40, 80, 160; N_f 1000, 2000, 4000)",
        &runs,
    );
    for k in 0..TIMES.len() {
        let dw = [
            (runs[0][k].0 - runs[1][k].0).abs(),
            (runs[1][k].0 - runs[2][k].0).abs(),
        ];
        let df = [
            (runs[0][k].1 - runs[1][k].1).abs(),
            (runs[1][k].1 - runs[2][k].1).abs(),
        ];
        assert!(dw[1] < dw[0], "t = {}: W changes {dw:?}", TIMES[k]);
        assert!(df[1] < df[0], "t = {}: F_i changes {df:?}", TIMES[k]);
    }
}

/// The same halving under generalized-α at the default ρ∞ (time.scheme
/// "generalized-alpha"): second order too, W_mid's observed order in
/// [1.7, 2.3] at each time. F_i, whose error under Newmark is dominated by
/// the aliased landing modes above the Nyquist frequency, is here both
/// smaller at Δt = 5 ms (0.014 against 0.075 F_0 at 1 s) and of order
/// near 2 (docs/validation.md §17), asserted above 1.
#[test]
fn generalized_alpha_converges_at_second_order() {
    let runs: Vec<_> = [1.0, 0.5, 0.25]
        .iter()
        .map(|&f| {
            let mut c = landing_fsi::plan::paper();
            c.time.scheme = landing_fsi::config::SchemeName::GeneralizedAlpha;
            c.time.newmark_alpha = None;
            c.time.newmark_delta = None;
            c.time.step = 0.005 * f;
            samples(&c)
        })
        .collect();
    let orders = table("generalized-α, Δt halving (5, 2.5, 1.25 ms)", &runs);
    for (k, [ow, of]) in orders.iter().enumerate() {
        assert!((1.7..=2.3).contains(ow), "t = {}: W order {ow}", TIMES[k]);
        assert!(*of > 1.0, "t = {}: F_i order {of}", TIMES[k]);
    }
}
