//! The plate's water stepped in time through the stepper's seam
//! (src/water/plane/water.rs, `Hydrodynamics`): the 3-D Cauchy–Poisson
//! problem, energy, dense against fast (docs/validation.md §25).

use landing_fsi::config::{AbsorbingZone, ZoneForm, ZoneRamp};
use landing_fsi::time::scheme::Scheme;
use landing_fsi::water::plane::grid::PlaneGrid;
use landing_fsi::water::plane::water::{PlaneOperator, PlaneSea, PlaneWater};
use landing_fsi::water::plane::zone::PlaneZone;
use landing_fsi::water::zone::default_strength;
use landing_fsi::water::{Hydrodynamics, WaterState};
use std::f64::consts::PI;

const G: f64 = 9.81;

/// A zone of `length` m with the defaults the configuration resolves.
fn zone_of(length: f64) -> AbsorbingZone {
    AbsorbingZone {
        length,
        strength: Some(default_strength(length, G)),
        form: Some(ZoneForm::Both),
        ramp: Some(ZoneRamp::Quadratic),
    }
}

/// Deep water of `density` without a zone.
fn sea(density: f64) -> PlaneSea {
    PlaneSea {
        density,
        gravity: G,
        zone: None,
        depth: None,
    }
}

/// Panel centres, η after each step, and the energy before and after each.
type Hump = (Vec<(f64, f64)>, Vec<Vec<f64>>, Vec<f64>);

/// Free water on a square grid: an initial hump η₀ = A e^{−ρ²/2σ²} at rest
/// (Φ = 0, Φ̇ = −g η₀, Φ̈ = 0: the equation at t = 0), stepped `steps`
/// times; returns the grid's centres and η = −Φ̇/g after each step.
fn hump(n: usize, panel: f64, dt: f64, steps: usize, sigma: f64) -> Hump {
    hump_in(n, panel, dt, steps, sigma, None, None)
}

/// [`hump`] with an absorbing zone of `zone` m (default strength, form
/// and ramp) along the grid's four edges, over a bed `depth` m down.
fn hump_in(
    n: usize,
    panel: f64,
    dt: f64,
    steps: usize,
    sigma: f64,
    zone: Option<f64>,
    depth: Option<f64>,
) -> Hump {
    let grid = PlaneGrid::centred(n, n, panel);
    let centres = grid.centres();
    let zone = zone.map(|length| PlaneZone::new(&grid, &zone_of(length)));
    let water = PlaneWater::new(
        grid,
        vec![false; n * n],
        &[],
        PlaneSea {
            density: 1000.0,
            gravity: G,
            zone,
            depth,
        },
        Scheme::newmark(dt, 0.25, 0.5),
        PlaneOperator::Fast,
    )
    .expect("water");
    let mut s = WaterState::rest(n * n);
    for (p, (x, y)) in s.phi_dot.iter_mut().zip(&centres) {
        *p = -G * 0.01 * (-(x * x + y * y) / (2.0 * sigma * sigma)).exp();
    }
    let mut work = water.work();
    let (mut etas, mut energy) = (Vec::new(), vec![energy_of(&s, panel)]);
    for k in 1..=steps {
        water.history(&s, &[], k as f64 * dt, &mut work);
        water.advance(&mut s, &[], &mut work);
        etas.push(s.phi_dot.iter().map(|p| -p / G).collect());
        energy.push(energy_of(&s, panel));
    }
    (centres, etas, energy)
}

/// ρ h² [½ Σ Φ̇²/g + ½ Σ Φ σ] with σ = φ_n = −Φ̈/g: the potential energy
/// ½ρg∫η² and the kinetic ½ρ∫φ φ_n (ρ = 1000 kg/m³; J).
fn energy_of(s: &WaterState, panel: f64) -> f64 {
    let area = panel * panel;
    1000.0
        * area
        * s.phi
            .iter()
            .zip(&s.phi_dot)
            .zip(&s.phi_ddot)
            .map(|((p, pd), pdd)| 0.5 * pd * pd / G - 0.5 * p * pdd / G)
            .sum::<f64>()
}

/// J₀(x) = (1/π) ∫₀^π cos(x sin θ) dθ, by 64-point Gauss on four panels.
fn bessel_j0(x: f64) -> f64 {
    let (t, w) = landing_fsi::numerics::quadrature::composite_gauss(0.0, PI, 4, 16);
    t.iter()
        .zip(&w)
        .map(|(t, w)| w * (x * t.sin()).cos())
        .sum::<f64>()
        / PI
}

/// The Cauchy–Poisson elevation of the hump in infinitely deep water:
/// η(ρ, t) = A σ² ∫₀^∞ k e^{−σ²k²/2} cos(√(gk) t) J₀(kρ) dk.
fn cauchy_poisson(a: f64, sigma: f64, rho: f64, t: f64) -> f64 {
    cauchy_poisson_over(a, sigma, rho, t, None)
}

/// The same over a bed `depth` m down: ω² = g k tanh(kh) in place of gk.
fn cauchy_poisson_over(a: f64, sigma: f64, rho: f64, t: f64, depth: Option<f64>) -> f64 {
    let omega = |k: f64| match depth {
        Some(h) => (G * k * (k * h).tanh()).sqrt(),
        None => (G * k).sqrt(),
    };
    let (k, w) = landing_fsi::numerics::quadrature::composite_gauss(0.0, 9.0 / sigma, 120, 16);
    a * sigma
        * sigma
        * k.iter()
            .zip(&w)
            .map(|(k, w)| {
                w * k
                    * (-0.5 * sigma * sigma * k * k).exp()
                    * (omega(*k) * t).cos()
                    * bessel_j0(k * rho)
            })
            .sum::<f64>()
}

#[test]
fn a_hump_on_deep_water_spreads_as_cauchy_and_poisson_say() {
    // σ = 1 m on panels of σ/4 over ±12σ; Δt = 0.02 s (ω Δt ≈ 0.06 at the
    // hump's wavenumbers); compared within 4σ at t = 1 s and 2 s, before
    // what leaves the grid's edge could come back.
    let (sigma, panel, dt) = (1.0, 0.25, 0.02);
    let (centres, etas, _) = hump(96, panel, dt, 100, sigma);
    for (step, t) in [(50, 1.0), (100, 2.0)] {
        let eta = &etas[step - 1];
        let mut worst: f64 = 0.0;
        let mut peak: f64 = 0.0;
        for ((x, y), e) in centres.iter().zip(eta) {
            let rho = (x * x + y * y).sqrt();
            if rho < 4.0 * sigma && y.abs() < 0.5 * panel + 1e-9 {
                let want = cauchy_poisson(0.01, sigma, rho, t);
                worst = worst.max((e - want).abs());
                peak = peak.max(want.abs());
            }
        }
        println!(
            "t = {t} s: worst |η − η_CP| = {worst:.3e} m, of a peak {peak:.3e} m (A = 0.01 m)"
        );
        assert!(worst < 0.03 * 0.01, "t = {t}: {worst:e}");
    }
}

/// The hump of [`a_hump_on_deep_water_spreads_as_cauchy_and_poisson_say`]
/// on a grid of only ±6σ: without a zone the waves that reach its edge come
/// back and the water near the hump's centre is wrong by 8–26 % of the
/// hump's height A over t = 6…10 s (measured, where the closed form is
/// below 0.05 % of A); with a 4 m zone (of a 12 m grid, its inner edge 2σ
/// from the centre) within 1.6 % (measured 0.2–1.6 %), and the energy on
/// the grid after 10 s is below 1e-3 of the start's (measured 1.3e-4;
/// without the zone it is kept, the test above). Tolerances: 2.5 % of A
/// with the zone, and the grid without it must be off by more than 5 %.
#[test]
fn a_zone_on_four_sides_lets_the_hump_leave_the_grid() {
    let (sigma, panel, dt, a) = (1.0, 0.25, 0.02, 0.01);
    let worst_after = |etas: &[Vec<f64>], centres: &[(f64, f64)]| {
        let mut all = 0.0f64;
        for step in (300..=500).step_by(50) {
            let t = step as f64 * dt;
            let worst = centres
                .iter()
                .zip(&etas[step - 1])
                .filter(|((x, y), _)| x.hypot(*y) < 3.0 * sigma && y.abs() < 0.5 * panel + 1e-9)
                .map(|((x, y), e)| (e - cauchy_poisson(a, sigma, x.hypot(*y), t)).abs())
                .fold(0.0, f64::max);
            println!(
                "  t = {t} s: worst |η − η_CP| within 3σ {:.2} % of A",
                100.0 * worst / a
            );
            all = all.max(worst);
        }
        all
    };
    println!("no zone:");
    let (centres, etas, _) = hump_in(48, panel, dt, 500, sigma, None, None);
    let bare = worst_after(&etas, &centres);
    println!("a 4 m zone:");
    let (centres, etas, energy) = hump_in(48, panel, dt, 500, sigma, Some(4.0), None);
    let zoned = worst_after(&etas, &centres);
    let left = energy[500] / energy[0];
    println!("energy left after 10 s with the zone: {left:.2e}");
    assert!(zoned < 0.025 * a, "with the zone: {zoned:e}");
    assert!(bare > 0.05 * a, "without the zone: {bare:e}");
    assert!(left < 1e-3, "{left:e}");
}

/// Over a bed σ deep (h = 1 m) the hump (σ = 1 m, panels σ/4 over ±8σ,
/// Δt = 0.04 s) spreads as the finite-depth Cauchy–Poisson integral
/// (ω² = gk tanh kh): within 4σ of the centre at t = 1 s and 2 s, before
/// what leaves the grid could come back (its fastest waves, √(gh) = 3.1
/// m/s, reach the edge and return within 4σ after 3.8 s). Measured: 0.22
/// and 0.17 % of A against the finite-depth integral, 14.8 and 12.4 %
/// against the deep one; asserted 1.5 % (the deep water's test above
/// allows 3 %), and the deep integral must be off by more than 2 %, so
/// that the test tells the depth. (On ±6σ the truncation shows by t = 2
/// s: 1.7 %.) The free water's energy is kept to the
/// solves' tolerance (Newmark's average acceleration, the bed's map
/// symmetric).
#[test]
fn over_a_bed_the_hump_spreads_as_finite_depth_cauchy_poisson_says() {
    let (sigma, panel, depth, a) = (1.0, 0.25, 1.0, 0.01);
    let (centres, etas, energy) = hump_in(64, panel, 0.04, 50, sigma, None, Some(depth));
    for (step, t) in [(25, 1.0), (50, 2.0)] {
        let (mut worst, mut worst_deep) = (0.0f64, 0.0f64);
        for ((x, y), e) in centres.iter().zip(&etas[step - 1]) {
            let rho = x.hypot(*y);
            if rho < 4.0 * sigma && y.abs() < 0.5 * panel + 1e-9 {
                worst = worst.max((e - cauchy_poisson_over(a, sigma, rho, t, Some(depth))).abs());
                worst_deep = worst_deep.max((e - cauchy_poisson(a, sigma, rho, t)).abs());
            }
        }
        println!(
            "t = {t} s over a bed 1 m down: worst |η − η_CP(h)| {:.2} % of A; against deep water's η_CP {:.2} %",
            100.0 * worst / a,
            100.0 * worst_deep / a
        );
        assert!(worst < 0.015 * a, "t = {t}: {worst:e}");
        assert!(worst_deep > 0.02 * a, "t = {t}: the depth must tell");
    }
    let drift = energy
        .iter()
        .map(|e| (e / energy[0] - 1.0).abs())
        .fold(0.0, f64::max);
    println!("energy: largest relative drift over 50 steps {drift:.2e}");
    assert!(drift < 1e-9, "{drift:e}");
}

#[test]
fn the_average_acceleration_rule_keeps_the_free_waters_energy() {
    // Newmark's (¼, ½) conserves ½ẋᵀMẋ + ½xᵀKx of a linear system exactly;
    // here (1/g) Φ̈ + S⁻¹ Φ = 0: the potential and kinetic energy of the
    // water. What is left is the free-surface solves' tolerance.
    let (_, _, energy) = hump(32, 0.25, 0.02, 200, 1.0);
    let e0 = energy[0];
    let drift = energy
        .iter()
        .map(|e| (e / e0 - 1.0).abs())
        .fold(0.0, f64::max);
    println!("energy {e0:.6e} J, largest relative drift over 200 steps {drift:.2e}");
    assert!(drift < 1e-9, "{drift:e}");
}

/// A small plate on a small grid: a 4 × 3 footprint in a 12 × 10 grid,
/// three shapes (heave, pitch, a bending), a hump beside it.
/// With `zone`, a 1 m zone (two panels) along the grid's edges; with
/// `bed`, a bed 0.8 m down.
fn small(
    op: PlaneOperator,
    scheme: Scheme,
    zone: bool,
    bed: bool,
) -> (PlaneWater, WaterState, usize) {
    let grid = PlaneGrid::centred(12, 10, 0.5);
    let centres = grid.centres();
    let wetted: Vec<bool> = centres
        .iter()
        .map(|(x, y)| x.abs() < 1.0 && y.abs() < 0.75)
        .collect();
    let shapes: Vec<Vec<f64>> = vec![
        centres.iter().map(|_| 1.0).collect(),
        centres.iter().map(|(x, _)| *x).collect(),
        centres.iter().map(|(x, y)| x * x - 0.4 + 0.3 * y).collect(),
    ];
    let mut sea = sea(1025.0);
    sea.zone = zone.then(|| PlaneZone::new(&grid, &zone_of(1.0)));
    sea.depth = bed.then_some(0.8);
    let water = PlaneWater::new(grid, wetted, &shapes, sea, scheme, op).expect("water");
    let mut s = WaterState::rest(centres.len());
    for (i, (x, y)) in centres.iter().enumerate() {
        s.phi_dot[i] = -G * 0.01 * (-((x - 1.5).powi(2) + y * y)).exp();
    }
    (water, s, shapes.len())
}

#[test]
fn dense_and_fast_plane_operators_agree_under_both_schemes_with_a_zone_and_a_bed() {
    let (newmark, alpha) = (
        Scheme::newmark(0.05, 0.25, 0.5),
        Scheme::generalized_alpha(0.05, 0.8),
    );
    for (scheme, zone, bed) in [
        (newmark, false, false),
        (alpha, false, false),
        (newmark, true, false),
        (alpha, true, false),
        (newmark, false, true),
        (alpha, true, true),
    ] {
        let (dense, mut sd, m) = small(PlaneOperator::Dense, scheme, zone, bed);
        let (fast, mut sf, _) = small(PlaneOperator::Fast, scheme, zone, bed);
        let (mut wd, mut wf) = (dense.work(), fast.work());
        let (mut ld, mut lf) = (vec![0.0; m], vec![0.0; m]);
        let (mut worst, mut peak, mut worst_load, mut peak_load) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let mut q_old = vec![0.0; m];
        for k in 1..=40 {
            let t = k as f64 * 0.05;
            let q_dot = [0.02 * (3.0 * t).sin(), 0.01 * (2.0 * t).cos(), 0.005 * t];
            dense.history(&sd, &q_old, t, &mut wd);
            fast.history(&sf, &q_old, t, &mut wf);
            dense.history_load(&mut wd, &mut ld);
            fast.history_load(&mut wf, &mut lf);
            for (a, b) in ld.iter().zip(&lf) {
                worst_load = worst_load.max((a - b).abs());
                peak_load = peak_load.max(a.abs());
            }
            dense.advance(&mut sd, &q_dot, &mut wd);
            fast.advance(&mut sf, &q_dot, &mut wf);
            q_old = q_dot.to_vec();
            for (a, b) in sd.phi_dot.iter().zip(&sf.phi_dot) {
                worst = worst.max((a - b).abs());
                peak = peak.max(a.abs());
            }
        }
        println!(
            "{:?}, zone {zone}, bed {bed}: dense − fast Φ̇ {worst:.2e} of a peak {peak:.3e} m²/s², history load {worst_load:.2e} of {peak_load:.3e} N",
            scheme.kind
        );
        // Issue 26 (f): 1e-9. The fast operator's solves stop at 1e-13 of
        // their right-hand sides and 40 steps carry what is left.
        assert!(worst < 1e-9 * peak, "{worst:e}");
        assert!(worst_load < 1e-9 * peak_load, "{worst_load:e}");
        let (a, b) = (dense.damping(), fast.damping());
        assert!((&a - &b).amax() < 1e-9 * a.amax());
        assert!(
            (dense.added_mass() - fast.added_mass()).amax() < 1e-12 * dense.added_mass().amax()
        );
    }
}

#[test]
fn the_waters_damping_and_added_mass_are_symmetric_and_positive() {
    // Both are Schur complements of symmetric positive definite blocks
    // (reciprocity), seen through the same modes on both sides.
    let (water, _, _) = small(
        PlaneOperator::Fast,
        Scheme::newmark(0.05, 0.25, 0.5),
        false,
        false,
    );
    for (name, m) in [
        ("damping", water.damping()),
        ("added mass", water.added_mass()),
    ] {
        let asym = (&m - m.transpose()).amax() / m.amax();
        println!(
            "{name}: asymmetry {asym:.2e}, eigenvalues {:?}",
            m.clone().symmetric_eigenvalues().as_slice()
        );
        assert!(asym < 1e-10, "{name}: {asym:e}");
        assert!(m.symmetric_eigenvalues().min() > 0.0, "{name} not positive");
    }
}
