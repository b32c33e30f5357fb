//! The infinite floating plate's steady response to a moving footprint
//! (src/water/plane/steady.rs), the reference of issue 26 (d): its static
//! limit, its symmetry below c_min, its growth with speed, and its 2-D
//! limit against the floating beam's (docs/validation.md §25).

use landing_fsi::structure::plate_static::patch_centre_deflection;
use landing_fsi::water::plane::steady::FloatingPlate;
use landing_fsi::water::steady::FloatingBeam;

fn plate() -> FloatingPlate {
    // The Mega-Float plate of examples/megafloat-plate.json.
    FloatingPlate {
        bending_stiffness: 2.0374e10,
        mass: 1025.0,
        density: 1025.0,
        gravity: 9.8,
        depth: None,
    }
}

#[test]
fn at_rest_it_is_the_static_patch_integral() {
    let p = plate();
    let ell = p.characteristic_length();
    let w = p
        .steady_footprint_deflection(1.0, ell, 0.5 * ell, 0.0, 0.0, 0.0)
        .unwrap();
    let want = patch_centre_deflection(
        1.0,
        ell,
        0.5 * ell,
        p.bending_stiffness,
        p.density * p.gravity,
    );
    println!("U = 0: {w:e} vs static {want:e}");
    assert!((-w / want - 1.0).abs() < 1e-6, "{w} vs {want}");
}

#[test]
fn below_the_least_phase_speed_it_is_symmetric_and_deepens_with_speed() {
    let p = plate();
    let (ell, c) = (p.characteristic_length(), p.least_phase_speed());
    let mut last = 0.0;
    for f in [0.0, 0.25, 0.5, 0.75] {
        let u = f * c;
        let w = p
            .steady_footprint_deflection(1.0, ell, ell, u, 0.0, 0.0)
            .unwrap();
        let ahead = p
            .steady_footprint_deflection(1.0, ell, ell, u, 0.7 * ell, 0.3 * ell)
            .unwrap();
        let behind = p
            .steady_footprint_deflection(1.0, ell, ell, u, -0.7 * ell, -0.3 * ell)
            .unwrap();
        println!("U = {f} c_min: W(0) = {w:.5e}, ahead {ahead:.5e}, behind {behind:.5e}");
        assert!(
            (ahead - behind).abs() < 1e-9 * w.abs(),
            "no wake below c_min"
        );
        assert!(-w > last, "not deeper at {f} c_min");
        last = -w;
    }
    assert!(p
        .steady_footprint_deflection(1.0, ell, ell, c, 0.0, 0.0)
        .is_none());
}

#[test]
fn a_wide_footprint_deflects_as_the_floating_beam_under_its_line_load() {
    // A footprint ℓ/20 long and 40 ℓ wide carrying P: at its centre, per
    // metre of breadth, the floating beam's steady deflection under a line
    // load P/s_y with EI = D (cylindrical bending) and m = m_p, less the
    // footprint's finite width and length.
    let p = plate();
    let (ell, c) = (p.characteristic_length(), p.least_phase_speed());
    let beam = FloatingBeam {
        bending_stiffness: p.bending_stiffness,
        mass: p.mass,
        density: p.density,
        gravity: p.gravity,
        depth: None,
    };
    let (sx, sy) = (ell / 20.0, 40.0 * ell);
    for f in [0.0, 0.5] {
        let w3 = p
            .steady_footprint_deflection(sy, sx, sy, f * c, 0.0, 0.0)
            .unwrap();
        let (w2, _) = beam.steady_deflection(1.0, f * c, 0.0).unwrap();
        println!(
            "U = {f} c_min: plate {w3:.6e}, beam {w2:.6e}, ratio {:.5}",
            w3 / w2
        );
        assert!((w3 / w2 - 1.0).abs() < 0.01, "{w3} vs {w2}");
    }
}

/// Over a bed: at rest the depth does not matter (the static patch); at
/// speed the bed's larger added mass ρ coth(|k|h)/|k| deepens the response
/// at the same U, the more the shallower the bed, and a bed 100 ℓ down is
/// deep water (coth → 1 wherever the footprint's transform is not small;
/// within 1e-6). And c_min falls over a bed.
#[test]
fn over_a_bed_the_added_mass_deepens_the_response_and_a_deep_bed_is_deep_water() {
    let deep = plate();
    let ell = deep.characteristic_length();
    let over = |h: f64| FloatingPlate {
        depth: Some(h),
        ..deep
    };
    let u = 0.4 * over(ell).least_phase_speed();
    let at = |p: &FloatingPlate, u: f64| {
        p.steady_footprint_deflection(1.0, ell, ell, u, 0.0, 0.0)
            .unwrap()
    };
    let rest = at(&deep, 0.0);
    assert!((at(&over(ell), 0.0) / rest - 1.0).abs() < 1e-12);
    let (w_deep, w_far, w_1, w_half) = (
        at(&deep, u),
        at(&over(100.0 * ell), u),
        at(&over(ell), u),
        at(&over(0.5 * ell), u),
    );
    println!("U = {u:.3} m/s: deep {w_deep:e}, h = 100ℓ {w_far:e}, ℓ {w_1:e}, ℓ/2 {w_half:e}");
    assert!((w_far / w_deep - 1.0).abs() < 1e-6);
    assert!(w_half < w_1 && w_1 < w_deep && w_deep < rest);
    assert!(over(ell).least_phase_speed() < deep.least_phase_speed());
}
