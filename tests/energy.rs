//! The energy balance of D8. The aircraft is parked at X = 2.5 m with no
//! damper, dropped onto the deck with no sink rate; over 2 s no wave
//! reaches the truncated ends (375 m away), so the total energy must stay
//! at its initial value up to the discretisation error. Refining the mesh
//! (N_S and N_f doubled together, the free-surface extent kept) must shrink
//! that drift at second order for the energy-consistent surfaces.

mod common;
use landing_fsi::config::WettedSurface;

/// (max |E(t) − E(0)| over the run, peak |gravity work|) for a refinement
/// level r: N_S = 20 r, N_f = 500 r.
fn drift(surface: WettedSurface, r: usize) -> (f64, f64) {
    let mut c = common::parked(landing_fsi::plan::paper(), 2.5);
    c.water.wetted_surface = surface;
    c.water.log_kernel_length = None;
    c.gear.single_mut().unwrap().damping = 0.0;
    c.time.end = 2.0;
    c.water.interface_elements = 20 * r;
    c.water.free_surface_elements_per_side = 500 * r;
    let (_, h) = common::run(&c);
    let res = h
        .energy
        .iter()
        .map(|e| e.residual.abs())
        .fold(0.0, f64::max);
    let grav = h.energy.iter().map(|e| e.gravity.abs()).fold(0.0, f64::max);
    // Parked and undamped: nothing dissipates and the contact does no work.
    assert!(h
        .energy
        .iter()
        .all(|e| e.damper_dissipated == 0.0 && e.contact_work.abs() < 1e-12));
    (res, grav)
}

fn orders(surface: WettedSurface) -> (Vec<f64>, Vec<f64>) {
    let d: Vec<(f64, f64)> = [1, 2, 4].iter().map(|&r| drift(surface, r)).collect();
    let rel: Vec<f64> = d.iter().map(|(r, g)| r / g).collect();
    let ord = vec![(d[0].0 / d[1].0).log2(), (d[1].0 / d[2].0).log2()];
    println!("{surface:?}: drift/peak gravity work {rel:?}, observed orders {ord:.2?}");
    (rel, ord)
}

/// `closed` (measured: drift 3.1 %, 0.54 %, 0.088 % of the peak gravity
/// work; orders 2.4, 2.6). Asserted: both orders ≥ 1.8 (second order with
/// margin for the pre-asymptotic first level) and the finest drift below
/// 0.2 %.
#[test]
fn closed_surface_conserves_energy_at_second_order() {
    let (rel, ord) = orders(WettedSurface::Closed);
    assert!(ord.iter().all(|&o| o >= 1.8), "orders {ord:?}");
    assert!(rel[2] < 2e-3, "finest drift {}", rel[2]);
}

/// `waterline` (measured: 3.1 %, 0.50 %, 0.062 %; orders 2.5, 3.0).
#[test]
fn waterline_surface_conserves_energy_at_second_order() {
    let (rel, ord) = orders(WettedSurface::Waterline);
    assert!(ord.iter().all(|&o| o >= 1.8), "orders {ord:?}");
    assert!(rel[2] < 2e-3, "finest drift {}", rel[2]);
}

/// `draft` (the paper's mesh) leaves the boundary open at the two gaps of
/// height d between the free surface and the beam bottom: Green's identity
/// loses their contribution whatever the element size, so the drift does
/// not converge. Measured: 3.0 %, 0.28 %, 0.51 % — it stops falling and
/// grows again at the finest level, where the gaps are a larger part of an
/// element. Asserted: the finest drift is not below half the middle one
/// (no second-order fall), and it stays under 1 % over these 2 s.
#[test]
fn draft_surface_energy_drift_stalls_under_refinement() {
    let (rel, _) = orders(WettedSurface::Draft);
    assert!(rel[2] > 0.5 * rel[1], "draft drift {rel:?}");
    assert!(rel.iter().all(|&r| r < 0.05));
    assert!(rel[2] < 0.01);
}

/// The full balance with the damper and the moving contact (the paper's
/// landing on the `closed` surface): E(t) − E(0) + dissipated − contact
/// work stays below 1 % of the peak gravity work over 2 s, while the
/// damper dissipates and the contact works by tens of percent of it.
#[test]
fn balance_closes_with_damper_and_moving_contact() {
    let mut c = landing_fsi::plan::paper();
    c.water.wetted_surface = WettedSurface::Closed;
    c.water.log_kernel_length = None;
    c.time.end = 2.0;
    let (_, h) = common::run(&c);
    let grav = h.energy.iter().map(|e| e.gravity.abs()).fold(0.0, f64::max);
    let res = h
        .energy
        .iter()
        .map(|e| e.residual.abs())
        .fold(0.0, f64::max);
    let last = h.energy.last().expect("steps");
    println!(
        "residual {res:.3e}, dissipated {:.3e}, contact work {:.3e}, peak gravity {grav:.3e}",
        last.damper_dissipated, last.contact_work
    );
    assert!(res < 0.01 * grav, "residual {res} vs {grav}");
    assert!(last.damper_dissipated > 0.1 * grav && last.contact_work.abs() > 0.1 * grav);
}
