//! The static limit: an aircraft parked on the deck with its damper. Once
//! the drop transient has rung down, the mean deflection is the static
//! solution of the same modal model, and that approaches the closed-form
//! free–free beam on a Winkler foundation (k = ρg, Hetényi) as modes are
//! added.

mod common;
use common::*;
use landing_fsi::structure::beam_modes::BeamModes;
use landing_fsi::Config;

/// Static floating-beam deflection under a downward point load `p` (N/m
/// width) at `xc`, from `n` dry modes: (K^(f) + K_d) Q = −p Φ(xc)ᵀ.
fn modal_static(c: &Config, n: usize, p: f64, xc: f64, x: f64) -> f64 {
    let fb = &c.floating_beam;
    let modes = BeamModes::new(fb.length, fb.bending_stiffness, fb.mass_per_length, n);
    let m = fb.mass_per_length * fb.length / 4.0;
    let kd = c.water.density * c.gravity * fb.length / 4.0;
    (0..n)
        .map(|k| {
            let q = -p * modes.value(k, xc) / (m * modes.omega()[k].powi(2) + kd);
            q * modes.value(k, x)
        })
        .sum()
}

/// The paper's beam with the aircraft's weight 196 N/m parked at
/// X = 2.5 m: the modal static solution converges to the closed form as
/// modes are added, the gap (modal truncation) shrinking at every doubling
/// (16 → 32 → 64: 2.8 %, 0.37 %, 0.04 % of the peak deflection, about
/// 1/n³ as a point load's modal series should); at 64 modes below 0.1 %.
#[test]
fn modal_static_approaches_hetenyi() {
    let c = landing_fsi::plan::paper();
    let fb = &c.floating_beam;
    let p = c.landing_beam.mass_per_length * c.landing_beam.length * c.gravity;
    let k = c.water.density * c.gravity;
    let xc = 2.5;
    let xs: Vec<f64> = (0..=300).map(|i| -7.5 + 15.0 * i as f64 / 300.0).collect();
    let exact: Vec<f64> = xs
        .iter()
        .map(|&x| hetenyi(fb.bending_stiffness, k, fb.length, p, xc, x))
        .collect();
    let peak = exact.iter().fold(0.0f64, |m, w| m.max(w.abs()));
    // Sanity of the closed form: vertical equilibrium ∫ k W dx = −p.
    let integral: f64 = exact.iter().map(|w| w * 15.0 / 300.0).sum::<f64>()
        - 0.5 * (exact[0] + exact[300]) * 15.0 / 300.0;
    assert!(
        (k * integral + p).abs() < 1e-3 * p,
        "foundation reaction {} vs load {p}",
        -k * integral
    );
    let mut gaps = Vec::new();
    for n in [16, 32, 64] {
        let gap = xs
            .iter()
            .zip(&exact)
            .map(|(&x, e)| (modal_static(&c, n, p, xc, x) - e).abs())
            .fold(0.0, f64::max)
            / peak;
        gaps.push(gap);
    }
    println!(
        "modal truncation gap (max-norm / peak): 16 {:.3e}, 32 {:.3e}, 64 {:.3e}",
        gaps[0], gaps[1], gaps[2]
    );
    assert!(gaps[0] > gaps[1] && gaps[1] > gaps[2], "gaps {gaps:?}");
    assert!(gaps[2] < 1e-3, "64 modes: {}", gaps[2]);
}

/// Dropped with no sink rate onto the deck at X = 2.5 m and left parked
/// for 30 s with the paper's damper: the mean over 15–30 s of W along the
/// beam equals the static solution of the same modal model (K̃ x = R,
/// `Model::static_solution`) to 1 % of the peak static deflection, and the
/// mean gear force is the weight −m_l l g to 0.1 %. The residual ring of
/// the floating beam on the water averages out over the 15 s window (its
/// periods are below 1 s); 1 % bounds what remains.
#[test]
fn parked_aircraft_settles_on_the_static_solution() {
    let mut c = parked(landing_fsi::plan::paper(), 2.5);
    c.water.wetted_surface = landing_fsi::config::WettedSurface::Closed;
    c.water.log_kernel_length = None; // the default (D11)
    c.time.end = 30.0;
    c.time.step = 0.01;
    let pts: Vec<f64> = (0..=12).map(|i| -7.5 + 1.25 * i as f64).collect();
    c.output.floating_points = Some(pts.clone());
    let mut t = Vec::new();
    let mut w: Vec<Vec<f64>> = Vec::new();
    let mut fi = Vec::new();
    let model = run_with(&c, |f| {
        t.push(f.obs.t);
        w.push(f.obs.w_points.clone());
        fi.push(f.obs.fi());
    });
    let nl = model.structure.n_landing();
    let stat = model.static_solution(2.5);
    let q = &stat.as_slice()[nl..];
    let static_w: Vec<f64> = pts
        .iter()
        .map(|&x| model.floating_deflection(q, x))
        .collect();
    let peak = static_w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (k, &x) in pts.iter().enumerate() {
        let series: Vec<f64> = w.iter().map(|r| r[k]).collect();
        let mean = mean_in(&t, &series, 15.0, 30.0);
        assert!(
            (mean - static_w[k]).abs() < 0.01 * peak,
            "X = {x}: mean W {mean} vs static {} (peak {peak})",
            static_w[k]
        );
    }
    let weight = -c.landing_beam.mass_per_length * c.landing_beam.length * c.gravity;
    let mean_fi = mean_in(&t, &fi, 15.0, 30.0);
    assert!(
        (mean_fi / weight - 1.0).abs() < 1e-3,
        "mean F_i {mean_fi} vs {weight}"
    );
}
