//! The free rectangular plate's dry modes (src/structure/plate_modes.rs)
//! and the infinite plate's static references (src/structure/plate_static.rs):
//! published frequencies, the beam limit, orthogonality, and the static
//! response on a Winkler foundation (docs/validation.md §24).

use landing_fsi::numerics::quadrature::composite_gauss;
use landing_fsi::structure::beam_modes::BeamModes;
use landing_fsi::structure::plate_modes::{Integrals, PlateModes, RIGID_MODES};
use landing_fsi::structure::plate_static::{patch_centre_deflection, point_load_deflection};

/// λ = ω a² √(m/D) of the elastic modes of a free square plate of side 1.
fn square_parameters(nu: f64, count: usize) -> Vec<f64> {
    let p = PlateModes::new(1.0, 1.0, 1.0, nu, 1.0, count, count);
    assert!(p.omega()[..RIGID_MODES].iter().all(|&w| w == 0.0));
    p.omega()[RIGID_MODES..].to_vec()
}

#[test]
fn six_by_six_beam_functions_give_leissas_ritz_values() {
    // Leissa (1973, J. Sound Vib. 31(3), Table 12, after Barton 1951):
    // the same Ritz method with 36 products of free–free beam functions
    // (as quoted in code_aster's validation case SDLS01: 13.49, 19.79,
    // 24.43, 35.02, 35.02). Our assembly must reproduce them to their
    // printed rounding (±0.005).
    let lambda = square_parameters(0.3, 6);
    for (got, want) in lambda.iter().zip([13.49, 19.79, 24.43, 35.02, 35.02]) {
        assert!(
            (got - want).abs() <= 0.005,
            "λ = {got}, Leissa's Ritz {want}"
        );
    }
}

#[test]
fn free_square_plate_converges_to_the_published_frequencies_from_above() {
    // Issue 26 (a): 13.468, 19.596, 24.270, 34.801 (the free square, ν =
    // 0.3, Leissa 1969 / Gorman's superposition values) within 0.5 %.
    // Ritz values are upper bounds that fall as the basis grows.
    let reference = [13.468, 19.596, 24.270, 34.801, 34.801];
    let coarse = square_parameters(0.3, 10);
    let fine = square_parameters(0.3, 16);
    for i in 0..reference.len() {
        let err = fine[i] / reference[i] - 1.0;
        assert!(
            (0.0..0.005).contains(&err),
            "mode {}: λ = {} vs {} ({:+.3} %)",
            i + 4,
            fine[i],
            reference[i],
            100.0 * err
        );
        assert!(
            fine[i] <= coarse[i] + 1e-9,
            "mode {}: Ritz bound rose with the basis",
            i + 4
        );
    }
}

#[test]
fn with_no_poisson_coupling_the_plate_contains_the_beams_modes_exactly() {
    // ν = 0: f_i(x) g₀(y) is an exact eigenmode, ω² = (μ_i/a)⁴ D/m, the
    // beam's with EI = D·B and m = m_p·B.
    let (length, breadth, d, m) = (300.0, 60.0, 4.0e8, 250.0);
    let plate = PlateModes::new(length, breadth, d, 0.0, m, 10, 4);
    let beam = BeamModes::new(length, d * breadth, m * breadth, 10);
    for (i, wb) in beam.omega().iter().enumerate().skip(2) {
        let found = plate
            .omega()
            .iter()
            .map(|wp| (wp / wb - 1.0).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            found < 1e-12,
            "beam mode {} (ω = {wb}) not in the plate's: {found:e}",
            i + 1
        );
    }
}

#[test]
fn quadrature_reproduces_the_closed_form_integrals() {
    // The stiffness's rule (16 + 2n panels of 10 points) on the two
    // integrals that have closed forms, for up to 40 functions (μ ≈ 60).
    for n in [4, 12, 40] {
        let f = BeamModes::new(7.0, 1.0, 1.0, n);
        let q = Integrals::of(&f);
        let e = Integrals::of(&f).with_exact_diagonals(&f);
        let mut worst: f64 = 0.0;
        for i in 0..n {
            let s0 = e.d0d0[(i, i)];
            let s2 = e.d2d2[(i.max(2), i.max(2))];
            for k in 0..n {
                worst = worst.max((q.d0d0[(i, k)] - e.d0d0[(i, k)]).abs() / s0);
                worst = worst.max((q.d2d2[(i, k)] - e.d2d2[(i, k)]).abs() / s2);
            }
        }
        assert!(
            worst < 1e-11,
            "{n} functions: worst relative error {worst:e}"
        );
    }
}

/// ∫∫ over the plate by a tensor Gauss rule.
fn plate_rule(a: f64, b: f64) -> Vec<(f64, f64, f64)> {
    let (x, wx) = composite_gauss(-a, a, 40, 10);
    let (y, wy) = composite_gauss(-b, b, 24, 10);
    let mut r = Vec::new();
    for (xi, wi) in x.iter().zip(&wx) {
        for (yj, wj) in y.iter().zip(&wy) {
            r.push((*xi, *yj, wi * wj));
        }
    }
    r
}

#[test]
fn modes_are_orthogonal_and_their_rayleigh_quotients_are_their_frequencies() {
    // From the shapes' values and derivatives alone: mass ∫∫ m Φ_m Φ_n =
    // m ab/4 δ_mn, strain energy's bilinear form = ω_n² m ab/4 δ_mn.
    let (length, breadth, d, nu, m) = (12.0, 5.0, 3.0e3, 0.3, 20.0);
    let plate = PlateModes::new(length, breadth, d, nu, m, 8, 5);
    let (a, b) = plate.half_sizes();
    let count = 18;
    let mut mass = vec![vec![0.0; count]; count];
    let mut stiff = vec![vec![0.0; count]; count];
    for (x, y, w) in plate_rule(a, b) {
        let s: Vec<_> = (0..count).map(|n| plate.derivatives(n, x, y)).collect();
        for i in 0..count {
            assert!((s[i].value - plate.value(i, x, y)).abs() < 1e-12);
            for j in 0..count {
                mass[i][j] += w * m * s[i].value * s[j].value;
                stiff[i][j] += w
                    * d
                    * (s[i].dxx * s[j].dxx
                        + s[i].dyy * s[j].dyy
                        + nu * (s[i].dxx * s[j].dyy + s[i].dyy * s[j].dxx)
                        + 2.0 * (1.0 - nu) * s[i].dxy * s[j].dxy);
            }
        }
    }
    let modal_mass = m * plate.norm();
    let k_scale = plate.omega()[count - 1].powi(2) * modal_mass;
    for i in 0..count {
        for j in 0..count {
            let want_m = if i == j { modal_mass } else { 0.0 };
            let want_k = if i == j {
                plate.omega()[i].powi(2) * modal_mass
            } else {
                0.0
            };
            assert!(
                (mass[i][j] - want_m).abs() < 1e-10 * modal_mass,
                "mass ({i},{j}) = {}",
                mass[i][j]
            );
            assert!(
                (stiff[i][j] - want_k).abs() < 1e-9 * k_scale,
                "stiffness ({i},{j}) = {} vs {want_k}",
                stiff[i][j]
            );
        }
    }
}

#[test]
fn footprint_integrals_are_exact() {
    let plate = PlateModes::new(10.0, 4.0, 1.0, 0.3, 1.0, 7, 5);
    let (x0, x1, y0, y1) = (1.3, 2.9, -1.7, 0.4);
    let (x, wx) = composite_gauss(x0, x1, 8, 10);
    let (y, wy) = composite_gauss(y0, y1, 8, 10);
    for n in 0..plate.len() {
        let mut q = 0.0;
        for (xi, wi) in x.iter().zip(&wx) {
            for (yj, wj) in y.iter().zip(&wy) {
                q += wi * wj * plate.value(n, *xi, *yj);
            }
        }
        let exact = plate.integral(n, x0, x1, y0, y1);
        assert!(
            (exact - q).abs() < 1e-12,
            "mode {n}: {exact} vs quadrature {q}"
        );
    }
}

#[test]
fn rigid_modes_are_heave_pitch_and_roll() {
    let plate = PlateModes::new(10.0, 4.0, 1.0, 0.3, 1.0, 6, 4);
    assert_eq!(plate.dominant(0), (0, 0));
    assert_eq!(plate.dominant(1), (1, 0));
    assert_eq!(plate.dominant(2), (0, 1));
    let (x, y) = (3.1, -1.2);
    assert!((plate.value(0, x, y) - 0.25).abs() < 1e-15);
    let (a, b) = plate.half_sizes();
    assert!((plate.value(1, x, y) - 0.5 * 3f64.sqrt() * x / (2.0 * a)).abs() < 1e-15);
    assert!((plate.value(2, x, y) - 0.5 * 3f64.sqrt() * y / (2.0 * b)).abs() < 1e-15);
    assert!(plate.omega()[RIGID_MODES] > 0.0);
}

const RHO_G: f64 = 1025.0 * 9.81;

#[test]
fn a_uniform_load_sinks_a_rigid_plate_by_p_over_rho_g_a() {
    // Only heave is loaded by a uniform pressure (∫∫ Φ_n = 0 otherwise).
    let (length, breadth, m) = (300.0, 60.0, 250.0);
    let plate = PlateModes::new(length, breadth, 4.0e8, 0.3, m, 8, 4);
    let (a, b) = plate.half_sizes();
    let total = 2.0e6;
    let p = total / (length * breadth);
    let load: Vec<f64> = (0..plate.len())
        .map(|n| p * plate.integral(n, -a, a, -b, b))
        .collect();
    let q = plate.settled(&load, m, RHO_G);
    let want = total / (RHO_G * length * breadth);
    for (x, y) in [(0.0, 0.0), (a, b), (-0.7 * a, 0.3 * b)] {
        let w: f64 = q
            .iter()
            .enumerate()
            .map(|(n, qn)| qn * plate.value(n, x, y))
            .sum();
        assert!(
            (w / want - 1.0).abs() < 1e-12,
            "at ({x}, {y}): {w} vs {want}"
        );
    }
}

#[test]
fn the_patch_integral_has_the_point_and_the_uniform_limits() {
    let (d, k) = (4.0e8, RHO_G);
    let ell = (d / k).powf(0.25);
    let point = point_load_deflection(1.0, d, k);
    let tiny = patch_centre_deflection(1.0, 1e-3 * ell, 1e-3 * ell, d, k);
    assert!(
        (tiny / point - 1.0).abs() < 1e-5,
        "small patch {tiny} vs Hertz {point}"
    );
    // A patch 40ℓ square sinks as a uniform load, P/(k A): at its centre
    // the edges' share is of order e^{−20/√2} ≈ 7e-7.
    let side = 40.0 * ell;
    let wide = patch_centre_deflection(1.0, side, side, d, k);
    let uniform = 1.0 / (k * side * side);
    assert!(
        (wide / uniform - 1.0).abs() < 1e-6,
        "wide patch {wide} vs uniform {uniform}"
    );
}

/// The settled centre deflection of a square plate `side` wide under a
/// centred `s` × `s` footprint carrying 1 N.
fn plate_footprint_deflection(side: f64, s: f64, d: f64, m: f64, count: usize) -> f64 {
    let plate = PlateModes::new(side, side, d, 0.3, m, count, count);
    let h = 0.5 * s;
    let load: Vec<f64> = (0..plate.len())
        .map(|n| plate.integral(n, -h, h, -h, h) / (s * s))
        .collect();
    let q = plate.settled(&load, m, RHO_G);
    q.iter()
        .enumerate()
        .map(|(n, qn)| qn * plate.value(n, 0.0, 0.0))
        .sum()
}

#[test]
fn a_footprint_on_a_large_plate_deflects_as_on_the_infinite_plate() {
    // Issue 26 (c), static: a plate 16ℓ square, its edges 8ℓ from the load
    // (their influence e^{−8/√2} ≈ 0.4 %), 40 functions a side: 0.06 %
    // over the infinite plate's (0.7 % under with 20 a side).
    let (d, m) = (4.0e8, 250.0);
    let ell = (d / RHO_G).powf(0.25);
    let side = 16.0 * ell;
    let got = plate_footprint_deflection(side, ell, d, m, 40);
    let want = patch_centre_deflection(1.0, ell, ell, d, RHO_G);
    assert!(
        (got / want - 1.0).abs() < 0.02,
        "ℓ × ℓ footprint: plate {got:e}, infinite plate {want:e}"
    );
}

#[test]
fn a_small_footprint_approaches_hertzs_point_load() {
    // Issue 26 (c): a point load deflects P/(8√(Dρg)). A point is the
    // limit of a footprint; at ℓ/8 a side the patch differs from the point
    // by 0.33 % (patch integral). With 40 functions a side the plate is
    // 1.1 % under Hertz (the modal sum's tail, of order (2/π)/(κ_c ℓ)²
    // with κ_c ℓ = 40π/16 ≈ 7.9): 2 % is the bound.
    let (d, m) = (4.0e8, 250.0);
    let ell = (d / RHO_G).powf(0.25);
    let got = plate_footprint_deflection(16.0 * ell, ell / 8.0, d, m, 40);
    let want = point_load_deflection(1.0, d, RHO_G);
    assert!(
        (got / want - 1.0).abs() < 0.02,
        "plate {got:e}, Hertz {want:e}"
    );
}

#[test]
fn a_narrow_plate_bends_as_a_beam_of_stiffness_d_times_one_minus_nu_squared() {
    // B ≪ L: the breadth curves freely (anticlastically), so the plate
    // bends as a beam of EI = D(1 − ν²)B. The free edges' condition
    // w_yy + ν w_xx = 0 is natural, and the beam functions across have
    // g″ = 0 at the edges: the Ritz frequency converges from above as
    // about 1/n in the functions across (measured: +1.5 % at 3, +0.88 %
    // at 5, +0.47 % at 9, +0.28 % at 15, +0.17 % at 25).
    let (l, b, d, nu, m) = (100.0, 2.0, 1.0e8, 0.3, 100.0);
    let beam = BeamModes::new(l, d * (1.0 - nu * nu) * b, m * b, 8);
    let mut last = f64::INFINITY;
    for (ny, bound) in [(3, 0.02), (5, 0.01), (9, 0.006), (15, 0.004), (25, 0.0025)] {
        let plate = PlateModes::new(l, b, d, nu, m, 8, ny);
        let err = plate.omega()[RIGID_MODES] / beam.omega()[2] - 1.0;
        assert!(
            err > 0.0 && err < bound,
            "{ny} across: {:+.3} %",
            100.0 * err
        );
        assert!(err < last, "{ny} across: no better than with fewer");
        last = err;
    }
}
