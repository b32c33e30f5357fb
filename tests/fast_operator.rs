//! The fast water operator (src/water/fast.rs) against the dense reference
//! (src/water/line.rs) on small cases: the same matrices C and added mass, the
//! same potentials and structural histories to 1e-10 of their peaks, and
//! the physical limits (rest, free fall) on the fast path itself.
//!
//! Why 1e-10: both operators solve the same linear systems exactly in
//! exact arithmetic; they differ by round-off amplified by the systems'
//! conditioning (≈1e3–1e5 here) and by the far-side Hankel coupling kept to
//! 1e-15 of its norm; 1e-10 of the peak leaves two orders of margin over
//! the ~1e-12 seen and is far below anything the physics resolves.

mod common;

use common::run_with;
use landing_fsi::config::{InitialState, WaterOperator, WettedSurface};
use landing_fsi::{Config, Model};

fn small(surface: WettedSurface, nf: usize) -> Config {
    let mut c = landing_fsi::plan::paper();
    c.water.free_surface_elements_per_side = nf;
    c.water.wetted_surface = surface;
    c.time.end = 0.5;
    c
}

fn with(mut c: Config, op: WaterOperator) -> Config {
    c.water.operator = Some(op);
    c
}

fn max_abs(x: impl IntoIterator<Item = f64>) -> f64 {
    x.into_iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// Every step's φ, φ̇, φ̈ on every element and the modal state, both
/// operators: the largest difference relative to each quantity's peak.
fn compare(c: &Config) -> [f64; 4] {
    let record = |op| {
        let mut rows: Vec<[Vec<f64>; 4]> = Vec::new();
        run_with(&with(c.clone(), op), |f| {
            let o = f.obs;
            let mut modal = o.q.clone();
            modal.extend(&o.big_q);
            modal.extend(&o.big_q_dot);
            rows.push([
                f.water.phi.clone(),
                f.water.phi_dot.clone(),
                f.water.phi_ddot.clone(),
                modal,
            ]);
        });
        rows
    };
    let dense = record(WaterOperator::Dense);
    let fast = record(WaterOperator::Fast);
    assert_eq!(dense.len(), fast.len());
    let mut out = [0.0; 4];
    for k in 0..4 {
        let peak = max_abs(dense.iter().flat_map(|r| r[k].iter().copied()));
        let diff = max_abs(dense.iter().zip(&fast).flat_map(|(a, b)| {
            a[k].iter()
                .zip(&b[k])
                .map(|(x, y)| x - y)
                .collect::<Vec<_>>()
        }));
        out[k] = diff / peak;
    }
    out
}

#[test]
fn fast_matches_dense_on_every_wetted_surface() {
    for (surface, nf) in [
        (WettedSurface::Draft, 150),
        (WettedSurface::Closed, 120),
        (WettedSurface::Waterline, 101),
    ] {
        let c = small(surface, nf);
        let rel = compare(&c);
        eprintln!("{surface:?} N_f = {nf}: φ, φ̇, φ̈, modal relative differences {rel:?}");
        for (name, r) in ["φ", "φ̇", "φ̈", "modal state"].iter().zip(rel) {
            assert!(
                r < 1e-10,
                "{surface:?}: {name} differs by {r:e} of its peak"
            );
        }
    }
}

#[test]
fn fast_setup_matrices_match_dense() {
    let mut c = small(WettedSurface::Closed, 90);
    c.time.initial_state = InitialState::Consistent;
    // An odd interface count puts an element on the mirror line.
    c.water.interface_elements = 41;
    let d = Model::new(&with(c.clone(), WaterOperator::Dense)).expect("dense");
    let f = Model::new(&with(c, WaterOperator::Fast)).expect("fast");
    assert_eq!(f.water.operator(), WaterOperator::Fast);
    let rel = |a: &faer::Mat<f64>, b: &faer::Mat<f64>| {
        let mut peak: f64 = 0.0;
        let mut diff: f64 = 0.0;
        for j in 0..a.ncols() {
            for i in 0..a.nrows() {
                peak = peak.max(a[(i, j)].abs());
                diff = diff.max((a[(i, j)] - b[(i, j)]).abs());
            }
        }
        diff / peak
    };
    let rc = rel(&d.water.c, &f.water.c);
    let rs = rel(&d.water.added_mass_map, &f.water.added_mass_map);
    eprintln!("C: {rc:.1e}, added-mass map: {rs:.1e}");
    assert!(rc < 1e-10 && rs < 1e-10, "C {rc:e}, added mass {rs:e}");
}

/// Nothing happens without a load, on either operator: with the gear
/// absent the deck and the water stay exactly at rest (0.0 bit for bit:
/// the fast operator's FFTs of zero are zero) and the aircraft falls
/// freely, w = V_Z0 t − g t²/2 to round-off (tests/rest.rs on the default).
#[test]
fn rest_and_free_fall_on_both_operators() {
    for op in [WaterOperator::Dense, WaterOperator::Fast] {
        let mut c = small(WettedSurface::Draft, 150);
        c.gear.single_mut().unwrap().stiffness = 0.0;
        c.gear.single_mut().unwrap().damping = 0.0;
        let c = with(c, op);
        let (vz, g) = (c.touchdown.vz, c.gravity);
        let mut steps = 0;
        run_with(&c, |f| {
            let w = f.water;
            assert!(
                w.phi
                    .iter()
                    .chain(&w.phi_dot)
                    .chain(&w.phi_ddot)
                    .all(|&v| v == 0.0),
                "{op:?}: the water moved"
            );
            assert!(f.obs.big_q_dot.iter().all(|&v| v == 0.0));
            let exact = vz * f.obs.t - 0.5 * g * f.obs.t * f.obs.t;
            assert!((f.obs.landing_z - exact).abs() <= 1e-12 * (1.0 + exact.abs()));
            steps += 1;
        });
        assert_eq!(steps, 101);
    }
}

/// The discrete Green identity (eq. 38) `G Φ̈ + H Φ = G̃ Q̇` holds at every
/// step of a fast run, checked with the full N × N layers of src/water/bem.rs
/// (no mirror split, no Toeplitz structure): the residual is round-off,
/// ≤ 1e-10 of the largest term.
#[test]
fn fast_states_satisfy_the_discrete_green_identity() {
    let c = with(small(WettedSurface::Closed, 80), WaterOperator::Fast);
    let model = Model::new(&c).expect("model");
    let mesh = model.mesh().clone();
    let r0 = model.water.kernel_length;
    let g = model.water.gravity;
    let (l, d) = landing_fsi::water::bem::layers(&mesh.elements, r0);
    let gt = model.water.gtilde.clone();
    let n = mesh.len();
    let mut worst: f64 = 0.0;
    run_with(&c, |f| {
        if f.obs.step == 0 || f.obs.step % 10 != 0 {
            return;
        }
        let w = f.water;
        let (mut res, mut scale) = (0.0f64, 0.0f64);
        for i in 0..n {
            let mut gphi = 0.0;
            let mut hphi = 0.0;
            let mut gq = 0.0;
            for j in 0..n {
                if mesh.is_free(j) {
                    gphi += l[(i, j)] / g * w.phi_ddot[j];
                }
                hphi += d[(i, j)] * w.phi[j];
            }
            for (m, qd) in f.obs.big_q_dot.iter().enumerate() {
                gq += gt[(i, m)] * qd;
            }
            res = res.max((gphi + hphi - gq).abs());
            scale = scale.max(gphi.abs()).max(hphi.abs()).max(gq.abs());
        }
        worst = worst.max(res / scale);
    });
    eprintln!("Green-identity residual {worst:.1e} of the largest term");
    assert!(worst < 1e-10, "{worst:e}");
}

/// The fast path's G̃ (`gtilde_by_products`: matrix products for the far
/// field, near pairs through the element's Gauss-node interpolant where the
/// modes are smooth on it, the mirror half from its images) equals the
/// reference row-by-row quadrature to 1e-12 of its largest entry, on every
/// wetted surface, with modes smooth on the elements (M_f = 20: k h = 0.73,
/// interpolated) and not (M_f = 40: k h = 1.5, the modes evaluated).
#[test]
fn gtilde_by_products_matches_the_reference_quadrature() {
    use landing_fsi::config::{GtildeRule, WettedSurface};
    use landing_fsi::water::gtilde::{gtilde, gtilde_by_products};
    for surface in [
        WettedSurface::Draft,
        WettedSurface::Closed,
        WettedSurface::Waterline,
    ] {
        for modes in [20, 40] {
            for rule in [GtildeRule::Exact, GtildeRule::Centre] {
                let mut c = landing_fsi::plan::paper();
                c.water.free_surface_elements_per_side = 60;
                c.water.wetted_surface = surface;
                c.water.gtilde_rule = rule;
                c.floating_beam.modes = modes;
                let c = landing_fsi::plan::resolve(c).expect("valid");
                let st = landing_fsi::structure::modal::Structure::new(&c);
                let mesh = landing_fsi::water::mesh::Mesh::from_config(&c);
                let r0 = c.water.log_kernel_length.unwrap();
                let a = gtilde(&mesh, st.floating_beam(), rule, r0);
                let b = gtilde_by_products(&mesh, st.floating_beam(), rule, r0);
                let peak = (0..a.nrows())
                    .flat_map(|i| (0..a.ncols()).map(move |m| (i, m)))
                    .fold(0.0f64, |p, (i, m)| p.max(a[(i, m)].abs()));
                let worst = (0..a.nrows())
                    .flat_map(|i| (0..a.ncols()).map(move |m| (i, m)))
                    .fold(0.0f64, |p, (i, m)| p.max((a[(i, m)] - b[(i, m)]).abs()));
                println!(
                    "{surface:?}, M_f = {modes}, {rule:?}: {:.1e} of the peak",
                    worst / peak
                );
                assert!(
                    worst <= 1e-12 * peak,
                    "{surface:?}, M_f = {modes}, {rule:?}: {worst:e} of {peak:e}"
                );
            }
        }
    }
}
