//! The single layer of deep water on a plane grid (src/water/plane/):
//! exact panel integrals, the dense and fast products, and the
//! Neumann-to-Dirichlet map against closed forms (docs/validation.md §25).

use landing_fsi::water::plane::grid::PlaneGrid;
use landing_fsi::water::plane::single_layer::{
    rectangle_inverse_distance, DenseSingleLayer, FastSingleLayer,
};
use std::f64::consts::PI;

#[test]
fn a_panel_seen_from_its_centre_and_from_afar() {
    // At its own centre: 4h asinh 1 = 4h ln(1 + √2).
    let h = 0.7;
    let own = rectangle_inverse_distance(-0.5 * h, 0.5 * h, -0.5 * h, 0.5 * h);
    assert!((own - 4.0 * h * (1.0 + 2f64.sqrt()).ln()).abs() < 1e-15);
    // A corner and an edge: by symmetry a quarter and a half of a panel
    // twice as large, seen from its centre.
    let quarter = rectangle_inverse_distance(0.0, h, 0.0, h);
    let big = rectangle_inverse_distance(-h, h, -h, h);
    assert!((4.0 * quarter - big).abs() < 1e-14 * big);
    // From afar: h²/r, the next term of order (h/r)².
    for r in [5.0, 20.0, 80.0] {
        let far = rectangle_inverse_distance(r - 0.5 * h, r + 0.5 * h, -0.5 * h, 0.5 * h);
        let rel = far / (h * h / r) - 1.0;
        assert!(rel.abs() < (h / r).powi(2), "r = {r}: {rel:e}");
    }
}

/// A deterministic spread of values on every panel.
fn probe(n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| ((k as f64 * 0.7548776662).fract() - 0.5) + 0.1 * (k as f64).sin())
        .collect()
}

#[test]
fn dense_and_fast_products_agree() {
    for (nx, ny) in [(1, 1), (7, 1), (13, 9), (24, 30)] {
        let grid = PlaneGrid::centred(nx, ny, 0.5);
        let dense = DenseSingleLayer::new(&grid);
        let fast = FastSingleLayer::new(&grid);
        let x = probe(grid.len());
        let (mut a, mut b) = (vec![0.0; grid.len()], vec![0.0; grid.len()]);
        dense.apply(&x, &mut a);
        let mut s = fast.scratch();
        fast.apply(&x, &mut b, &mut s);
        let peak = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = a
            .iter()
            .zip(&b)
            .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
        println!("{nx} × {ny}: dense − fast {worst:.2e} of a peak {peak:.3e}");
        assert!(worst <= 1e-13 * peak, "{nx} × {ny}: {worst:e} of {peak:e}");
        // The same scratch again gives the same bits.
        let mut c = vec![0.0; grid.len()];
        fast.apply(&x, &mut c, &mut s);
        assert_eq!(b, c);
    }
}

#[test]
fn the_single_layer_is_symmetric_and_positive_definite() {
    let grid = PlaneGrid::centred(9, 6, 1.0);
    let s = DenseSingleLayer::new(&grid);
    let n = s.dim();
    let m = nalgebra::DMatrix::from_fn(n, n, |i, j| s.get(i, j));
    assert_eq!(m, m.transpose());
    // 1/r is a positive kernel: every panel field has positive energy.
    assert!(m.clone().cholesky().is_some());
    let smallest = m.symmetric_eigenvalues().min();
    println!(
        "smallest eigenvalue {smallest:.4e} m, S_00 = {:.4e} m",
        s.get(0, 0)
    );
    assert!(smallest > 0.0, "{smallest}");
}

/// The modified Bessel function I₀ by its series (|x| ≤ 20 here).
fn bessel_i0(x: f64) -> f64 {
    let (mut term, mut sum) = (1.0, 1.0);
    for k in 1..200 {
        term *= (0.5 * x / k as f64).powi(2);
        sum += term;
        if term < 1e-17 * sum {
            break;
        }
    }
    sum
}

/// The largest error of S φ_n against the exact φ at the panel centres,
/// relative to φ(0), for φ_n = exp(−ρ²/2σ²) on a grid of `per_sigma`
/// panels a σ spanning ±8σ: deep water's potential of that normal velocity
/// is φ(ρ) = σ √(π/2) e^{−ρ²/4σ²} I₀(ρ²/4σ²) (the Hankel transform of
/// the Gaussian over |κ|).
fn gaussian_error(per_sigma: usize) -> f64 {
    let sigma = 1.0;
    let n = 16 * per_sigma;
    let grid = PlaneGrid::centred(n, n, sigma / per_sigma as f64);
    let centres = grid.centres();
    let vn: Vec<f64> = centres
        .iter()
        .map(|(x, y)| (-(x * x + y * y) / (2.0 * sigma * sigma)).exp())
        .collect();
    let fast = FastSingleLayer::new(&grid);
    let mut phi = vec![0.0; grid.len()];
    fast.apply(&vn, &mut phi, &mut fast.scratch());
    let exact = |rho2: f64| {
        let z = rho2 / (4.0 * sigma * sigma);
        sigma * (0.5 * PI).sqrt() * (-z).exp() * bessel_i0(z)
    };
    let scale = exact(0.0);
    centres
        .iter()
        .zip(&phi)
        .filter(|((x, y), _)| x * x + y * y < 9.0 * sigma * sigma)
        .map(|((x, y), p)| (p - exact(x * x + y * y)).abs() / scale)
        .fold(0.0, f64::max)
}

#[test]
fn a_gaussian_normal_velocity_gives_its_closed_form_potential_to_second_order() {
    // Within 3σ of the centre; the truncation at 8σ leaves 2e-14 of the
    // source. Constant panels collocated at their centres: O(h²).
    let coarse = gaussian_error(4);
    let fine = gaussian_error(8);
    let order = (coarse / fine).log2();
    println!("h = σ/4: {coarse:.3e}, σ/8: {fine:.3e}, order {order:.3}");
    assert!(fine < 2e-3, "h = σ/8: {fine:e}");
    assert!(
        (1.8..2.3).contains(&order),
        "order {order} ({coarse:e} → {fine:e})"
    );
}

#[test]
fn a_deep_water_wave_mode_has_potential_over_its_wavenumber() {
    // φ = e^{kZ} cos kX: φ_n = k φ on Z = 0, so S (k cos kX) = cos kX in
    // the infinite plane. On a grid 40 λ × 10 λ with 16 panels a
    // wavelength, in its middle third: 0.70 % (the truncation's share, of
    // order 1/(k × the distance to the edges), and the resolution's,
    // O((kh)²)); 2 % is the bound.
    let lambda = 1.0;
    let k = 2.0 * PI / lambda;
    let n = 40 * 16;
    let grid = PlaneGrid::centred(n, n / 4, lambda / 16.0);
    let centres = grid.centres();
    let vn: Vec<f64> = centres.iter().map(|(x, _)| k * (k * x).cos()).collect();
    let fast = FastSingleLayer::new(&grid);
    let mut phi = vec![0.0; grid.len()];
    fast.apply(&vn, &mut phi, &mut fast.scratch());
    let half_x = 0.5 * n as f64 * grid.panel;
    let half_y = 0.125 * n as f64 * grid.panel;
    let worst = centres
        .iter()
        .zip(&phi)
        .filter(|((x, y), _)| x.abs() < half_x / 3.0 && y.abs() < half_y / 3.0)
        .map(|((x, _), p)| (p - (k * x).cos()).abs())
        .fold(0.0, f64::max);
    println!("worst |S φ_n − cos kX| in the middle: {worst:.3e}");
    assert!(worst < 0.02, "{worst}");
}

/// The footprint of a disk of radius `a` on a grid of `per_radius` panels
/// a radius, with `margin` radii of free surface around it: the grid, the
/// wetted panels (centres within a), and the disk's equivalent radius
/// √(N_P h²/π).
fn disk(per_radius: usize, margin: f64) -> (PlaneGrid, Vec<bool>, f64) {
    let a = 1.0;
    let h = a / per_radius as f64;
    let n = (2.0 * (1.0 + margin) * per_radius as f64).round() as usize;
    let grid = PlaneGrid::centred(n, n, h);
    let wetted: Vec<bool> = grid
        .centres()
        .iter()
        .map(|(x, y)| x * x + y * y < a * a)
        .collect();
    let count = wetted.iter().filter(|&&w| w).count();
    (grid, wetted, (count as f64 * h * h / PI).sqrt())
}

fn disk_heave_added_mass(per_radius: usize, margin: f64) -> f64 {
    use landing_fsi::water::plane::impulsive::impulsive_added_mass;
    let (grid, wetted, a_eq) = disk(per_radius, margin);
    let fast = FastSingleLayer::new(&grid);
    let heave = vec![1.0; grid.len()];
    let m = impulsive_added_mass(&fast, &wetted, &[heave], grid.panel, 1.0).expect("CG converges");
    m[(0, 0)] / (4.0 / 3.0 * a_eq.powi(3))
}

#[test]
fn a_disk_on_the_surface_at_rest_heaves_with_half_the_added_mass_of_one_in_open_water() {
    // A disk moving broadside in open water has an odd potential in Z, 0
    // on its plane outside it, and the added mass (8/3) ρ a³ (Lamb, §108):
    // below a free surface held at φ = 0 (the impulsive start) its half,
    // (4/3) ρ a³. Measured with the staircase disk's equivalent radius;
    // the staircase edge, where σ is singular, makes the error first
    // order in h/a, so Richardson's extrapolation of two grids removes it.
    let coarse = disk_heave_added_mass(8, 2.0);
    let fine = disk_heave_added_mass(16, 2.0);
    let finer = disk_heave_added_mass(32, 2.0);
    let wider = disk_heave_added_mass(8, 3.0);
    let extrapolated = 2.0 * finer - fine;
    let order = ((coarse - 1.0) / (fine - 1.0)).log2();
    println!(
        "A / (4/3 ρ a³): {coarse:.5} (a/h = 8), {fine:.5} (16), {finer:.5} (32), extrapolated {extrapolated:.5}; order {order:.3}; margin 3a: {wider:.5}"
    );
    assert!((finer - 1.0).abs() < 0.015, "{finer}");
    assert!(
        (extrapolated - 1.0).abs() < 0.003,
        "extrapolated {extrapolated}"
    );
    assert!((0.8..1.2).contains(&order), "order {order}");
    assert!(
        (wider - coarse).abs() < 2e-3,
        "the margin matters: {coarse} vs {wider}"
    );
}

#[test]
fn the_footprint_potential_leaves_the_free_surface_at_rest_and_matches_a_dense_solve() {
    use landing_fsi::water::plane::impulsive::footprint_potential;
    let (grid, wetted, _) = disk(4, 1.0);
    let fast = FastSingleLayer::new(&grid);
    let dense = DenseSingleLayer::new(&grid);
    let v: Vec<f64> = grid
        .centres()
        .iter()
        .map(|(x, y)| 1.0 + 0.3 * x - 0.2 * y * y)
        .collect();
    let phi = footprint_potential(&fast, &wetted, &v).unwrap();
    // Dense: the Schur complement by LU.
    let (p, f): (Vec<usize>, Vec<usize>) = (0..grid.len()).partition(|&i| wetted[i]);
    let block = |r: &[usize], c: &[usize]| {
        nalgebra::DMatrix::from_fn(r.len(), c.len(), |i, j| dense.get(r[i], c[j]))
    };
    let vp = nalgebra::DVector::from_iterator(p.len(), p.iter().map(|&i| v[i]));
    let sigma = block(&f, &f).lu().solve(&(-(block(&f, &p) * &vp))).unwrap();
    let want = block(&p, &p) * &vp + block(&p, &f) * sigma;
    let peak = want.amax();
    let worst = p
        .iter()
        .zip(want.iter())
        .fold(0.0f64, |m, (&i, w)| m.max((phi[i] - w).abs()));
    println!("footprint potential: CG − dense {worst:.2e} of {peak:.3e}");
    assert!(worst < 1e-10 * peak);
    assert!(f.iter().all(|&i| phi[i] == 0.0));
}

/// A plate L × B heaving with the free surface at rest: its impulsive
/// added mass per breadth over the 2-D strip's (π/8) ρ L², on `per_l`
/// panels a length with a margin of L on every side.
fn strip_ratio(b_over_l: f64, per_l: usize) -> f64 {
    use landing_fsi::water::plane::impulsive::impulsive_added_mass;
    let (l, b) = (1.0, b_over_l);
    let h = l / per_l as f64;
    let (nx, ny) = (3 * per_l, ((b + 2.0 * l) / h).round() as usize);
    let grid = PlaneGrid::centred(nx, ny, h);
    let wetted: Vec<bool> = grid
        .centres()
        .iter()
        .map(|(x, y)| x.abs() < 0.5 * l && y.abs() < 0.5 * b)
        .collect();
    let fast = FastSingleLayer::new(&grid);
    let m = impulsive_added_mass(&fast, &wetted, &[vec![1.0; grid.len()]], h, 1.0).unwrap();
    m[(0, 0)] / b / (PI / 8.0 * l * l)
}

#[test]
fn a_long_plates_added_mass_per_breadth_tends_to_the_2d_strips() {
    // The 2-D limit of the 3-D water: a strip of length L heaving under a
    // free surface at rest has the added mass (π/8) ρ L² per breadth, half
    // of a plate's π ρ (L/2)² in open water. A plate L × B falls short of
    // it by its two ends' share, of order L/B. Each ratio is extrapolated
    // in the panel size (4 and 8 panels a length: the edge singularity
    // makes the error first order; 8 and 16 give the same to 0.3 %).
    let ratio = |b_over_l: f64| 2.0 * strip_ratio(b_over_l, 8) - strip_ratio(b_over_l, 4);
    let (r2, r4, r8) = (ratio(2.0), ratio(4.0), ratio(8.0));
    let limit = 2.0 * r8 - r4;
    println!("A / (B π ρ L²/8): {r2:.4} (B = 2L), {r4:.4} (4L), {r8:.4} (8L); ends' share × B/L: {:.3} {:.3} {:.3}; extrapolated in B: {limit:.4}",
        (1.0 - r2) * 2.0, (1.0 - r4) * 4.0, (1.0 - r8) * 8.0);
    assert!(
        r2 < r4 && r4 < r8 && r8 < 1.0,
        "not rising toward the strip's"
    );
    for (r, bl) in [(r2, 2.0), (r4, 4.0), (r8, 8.0)] {
        let ends = (1.0 - r) * bl;
        assert!(
            (0.35..0.55).contains(&ends),
            "B = {bl} L: the ends' share × B/L = {ends}"
        );
    }
    assert!((limit - 1.0).abs() < 0.02, "extrapolated to B → ∞: {limit}");
}
