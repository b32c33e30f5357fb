//! Limits with known exact answers: nothing happens without a load, and an
//! unsupported aircraft falls freely.

mod common;

/// An absent gear (K = C = 0): the floating beam and the water receive no
/// load, so they stay exactly at rest (every modal coordinate, potential
/// and pressure is 0.0 bit for bit) while the aircraft rolls over them.
/// Newmark's average-acceleration rule integrates the free fall under
/// constant gravity exactly: w(0, t) = V_Z0 t − g t²/2 to round-off
/// (1e-12 relative).
#[test]
fn absent_gear_leaves_deck_and_water_at_rest_and_aircraft_falls_freely() {
    let mut c = landing_fsi::plan::paper();
    c.gear.single_mut().unwrap().stiffness = 0.0;
    c.gear.single_mut().unwrap().damping = 0.0;
    c.time.end = 1.0;
    let (vz, g) = (c.touchdown.vz, c.gravity);
    let mut checked = 0;
    common::run_with(&c, |f| {
        let o = f.obs;
        assert!(o
            .big_q
            .iter()
            .chain(&o.big_q_dot)
            .chain(&o.big_q_ddot)
            .all(|&v| v == 0.0));
        assert!(f
            .water
            .phi
            .iter()
            .chain(&f.water.phi_dot)
            .chain(&f.water.phi_ddot)
            .all(|&v| v == 0.0));
        assert!(o.p_total.iter().all(|&p| p == 0.0) && o.fd() == 0.0 && o.td() == 0.0);
        let exact = vz * o.t - 0.5 * g * o.t * o.t;
        assert!(
            (o.landing_z - exact).abs() <= 1e-12 * (1.0 + exact.abs()),
            "t {}: {} vs {exact}",
            o.t,
            o.landing_z
        );
        // The landing beam falls rigidly: no bending.
        let spread = o
            .landing_w
            .iter()
            .fold(0.0f64, |m, w| m.max((w - o.landing_z).abs()));
        assert!(spread <= 1e-12 * (1.0 + exact.abs()));
        checked += 1;
    });
    assert_eq!(checked, 201);
}

/// The floating beam in its own equilibrium (m_f = ρd) with no load on it
/// (no gear, the aircraft parked with no sink rate) stays exactly at rest:
/// gravity and buoyancy cancel in the modal load to the bit.
#[test]
fn floating_equilibrium_is_exactly_kept() {
    let mut c = common::parked(landing_fsi::plan::paper(), 0.0);
    c.gear.single_mut().unwrap().stiffness = 0.0;
    c.gear.single_mut().unwrap().damping = 0.0;
    c.time.end = 0.5;
    common::run_with(&c, |f| {
        assert!(f.obs.big_q.iter().all(|&v| v == 0.0));
        assert!(f.water.phi_dot.iter().all(|&v| v == 0.0));
        assert!(f.obs.energy.hydrostatic == 0.0 && f.obs.energy.water_kinetic == 0.0);
    });
}
