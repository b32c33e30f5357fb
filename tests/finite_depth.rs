//! Water of finite depth (D13): a flat bed at Z = −h by the image of the
//! kernel about it. What must hold, each with a known answer: free-surface
//! waves follow ω² = g k tanh(kh); a very deep bed is deep water; the bed
//! does not move the static state; the energy balance still closes.

mod common;
use faer::Mat;
use landing_fsi::config::{WaterOperator, WettedSurface};
use landing_fsi::numerics::linalg::Lu;
use landing_fsi::water::bem::layers_with;
use landing_fsi::water::green::Kernel;
use landing_fsi::water::mesh::{Element, ElementKind};
use landing_fsi::Config;
use std::f64::consts::PI;

/// The free surface's Dirichlet-to-Neumann map on a line of `n` elements
/// from −x_end to x_end at Z = 0 over depth h: impose φ = cos kX, solve the
/// boundary integral equation D φ = L φ_n for φ_n, and fit φ_n ≈ κ cos kX
/// over the middle third. Linear waves need κ = k tanh(kh) (so that
/// ω² = g κ): the bed image supplies every bit of the tanh.
fn dtn(k: f64, h: Option<f64>, per_wave: usize, half_waves: usize) -> f64 {
    let lambda = 2.0 * PI / k;
    // The ends at whole half-waves: sin kX = 0 there, so the truncated
    // integrals' boundary terms vanish to leading order.
    let x_end = half_waves as f64 * 0.5 * lambda;
    let n = 2 * half_waves * per_wave / 2;
    let len = 2.0 * x_end / n as f64;
    let els: Vec<Element> = (0..n)
        .map(|i| {
            let a = -x_end + i as f64 * len;
            Element::new(
                [a, 0.0],
                [a + len, 0.0],
                [0.0, 1.0],
                ElementKind::FreeSurface,
            )
        })
        .collect();
    let kernel = Kernel::new(2.0 * x_end, h);
    let (l, d) = layers_with(&els, &kernel);
    let phi: Vec<f64> = els.iter().map(|e| (k * e.centre[0]).cos()).collect();
    let rhs = Mat::from_fn(n, 1, |i, _| (0..n).map(|j| d[(i, j)] * phi[j]).sum::<f64>());
    let phi_n = Lu::new(l).expect("L is invertible").solve(rhs.as_ref());
    let (mut num, mut den) = (0.0, 0.0);
    for (i, e) in els.iter().enumerate() {
        if e.centre[0].abs() < x_end / 3.0 {
            num += phi_n[(i, 0)] * phi[i];
            den += phi[i] * phi[i];
        }
    }
    num / den
}

/// (b) ω² = g k tanh(kh) at kh = 0.3, 1 and 3 within 1 %, and deep water's
/// ω² = g k at the same k: 40 elements a wavelength, 40 half-waves. The
/// tolerance: constant elements carry a discretisation error of a few
/// 0.1 % at 40 per wavelength (measured below), well inside 1 %; the
/// shallowest case's tanh is 0.29, so a bed that did nothing would be off
/// by 240 %.
#[test]
fn free_surface_waves_follow_the_finite_depth_dispersion_relation() {
    let h = 1.0;
    for kh in [0.3, 1.0, 3.0] {
        let k = kh / h;
        let got = dtn(k, Some(h), 40, 40);
        let want = k * kh.tanh();
        let deep = dtn(k, None, 40, 40);
        println!(
            "kh = {kh}: κ/(k tanh kh) − 1 = {:+.2e}; deep κ/k − 1 = {:+.2e}",
            got / want - 1.0,
            deep / k - 1.0
        );
        assert!(
            (got / want - 1.0).abs() < 0.01,
            "kh = {kh}: {got} vs {want}"
        );
        assert!((deep / k - 1.0).abs() < 0.01, "deep, k = {k}: {deep}");
    }
}

/// A small landing on the dense operator (the one that takes a bed).
fn small_dense() -> Config {
    let mut c = common::small();
    c.water.operator = Some(WaterOperator::Dense);
    c.time.end = 0.5;
    c
}

/// Largest |a − b| over the run relative to the largest |a|, per series.
fn worst(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    let peak = a.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = a
        .iter()
        .zip(b)
        .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs()))
        .fold(0.0f64, f64::max);
    diff / peak
}

/// Per step: W at the centres, p_d, w on the landing beam, Q, and
/// (F_d, F_i, W(0)).
fn series(c: &Config) -> [Vec<Vec<f64>>; 5] {
    let mut out: [Vec<Vec<f64>>; 5] = Default::default();
    common::run_with(c, |f| {
        let o = f.obs;
        out[0].push(o.w_centres.clone());
        out[1].push(o.p_total.clone());
        out[2].push(o.landing_w.clone());
        out[3].push(o.big_q.clone());
        out[4].push(vec![o.fd(), o.fi(), o.w_mid]);
    });
    out
}

/// (a) A bed far down is deep water, and the difference vanishes as the
/// bed recedes: every series within 2e-7 of its peak at h = 10⁴ platform
/// lengths (measured: W 2.3e-8, p_d 4.0e-10, landing w 6.8e-9, Q 1.25e-7,
/// F_d, F_i, W(0) below those), and about 10× closer at 10⁵ (asserted 8×;
/// measured 10.0×). The image term is ln(1 + (Z + Z')/2h + …): first
/// order in the draft over h on the interface's rows and columns, which
/// meets the truncated surface's net flux (not zero on an open surface).
#[test]
fn a_very_deep_bed_is_deep_water() {
    let deep = small_dense();
    let at = |factor: f64| {
        let mut c = deep.clone();
        c.water.depth = Some(factor * deep.floating_beam.length);
        series(&c)
    };
    let a = series(&deep);
    let (b4, b5) = (at(1e4), at(1e5));
    let names = ["W centres", "p_d", "landing w", "Q", "F_d, F_i, W(0)"];
    for (i, name) in names.iter().enumerate() {
        let (r4, r5) = (worst(&a[i], &b4[i]), worst(&a[i], &b5[i]));
        println!("{name}: largest difference {r4:.3e} of the peak at 1e4 L, {r5:.3e} at 1e5 L");
        assert!(r4 < 2e-7, "{name}: {r4:e}");
        assert!(
            r5 < r4 / 8.0,
            "{name}: {r5:e} at 1e5 L against {r4:e} at 1e4 L"
        );
    }
    // And a bed at a tenth of the platform's length is not.
    let c = at(0.1);
    assert!(worst(&a[0], &c[0]) > 1e-3, "{:e}", worst(&a[0], &c[0]));
}

/// (c) The bed does not move the static state: parked and settled, the
/// deck stays where it was put over 0.5 s (to 1e-9 of its deflection), as
/// on deep water, and starts from the same equilibrium.
#[test]
fn a_bed_leaves_the_static_state_alone() {
    let mut c = common::parked(small_dense(), 2.5);
    c.touchdown.settled = true;
    let mut shallow = c.clone();
    shallow.water.depth = Some(1.0);
    let deep = series(&c);
    let bed = series(&shallow);
    let w0 = deep[0][0].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(w0 > 0.0);
    let start: f64 = deep[0][0]
        .iter()
        .zip(&bed[0][0])
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(start <= 1e-9 * w0, "the start differs by {start:e} m");
    let drift = bed[0]
        .iter()
        .flat_map(|w| w.iter().zip(&bed[0][0]).map(|(a, b)| (a - b).abs()))
        .fold(0.0f64, f64::max);
    println!("settled over h = 1 m: W drifts {drift:.3e} m of {w0:.3e} m");
    assert!(drift <= 1e-9 * w0, "drift {drift:e} m of {w0:e} m");
}

/// (e) The energy balance closes over a bed as on deep water (the bed,
/// impermeable, does no work and holds no flux): parked, undamped, dropped
/// on the deck, `closed` surface over h = 2 m. The residual is the
/// discretisation's, as in tests/energy.rs: it must fall at second order
/// under refinement (N_S = 20 r, N_f = 500 r; asserted ≥ 1.8) and stay
/// within 1.5× of deep water's on the same mesh.
#[test]
fn the_energy_balance_closes_over_a_bed() {
    let residual = |r: usize, depth: Option<f64>| {
        let mut c = common::parked(landing_fsi::plan::paper(), 2.5);
        c.water.wetted_surface = WettedSurface::Closed;
        c.water.log_kernel_length = None;
        c.water.operator = Some(WaterOperator::Dense);
        c.water.depth = depth;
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
        res / grav
    };
    let (bed1, bed2, deep1) = (
        residual(1, Some(2.0)),
        residual(2, Some(2.0)),
        residual(1, None),
    );
    let order = (bed1 / bed2).log2();
    println!("h = 2 m: residual/peak gravity work {bed1:.3e} (r = 1), {bed2:.3e} (r = 2), order {order:.2}; deep {deep1:.3e} (r = 1)");
    assert!(order >= 1.8, "order {order}");
    assert!(bed1 < 1.5 * deep1, "{bed1} vs deep {deep1}");
}
/// The rules: the bed must lie below the beam's bottom, named by field.
#[test]
fn depth_rules_name_the_field() {
    let mut c = landing_fsi::plan::paper();
    c.water.depth = Some(0.5 * c.floating_beam.draft);
    let e = landing_fsi::plan::resolve(c.clone())
        .unwrap_err()
        .to_string();
    assert!(e.contains("water.depth") && e.contains("draft"), "{e}");
    c.water.depth = Some(f64::NAN);
    let e = landing_fsi::plan::resolve(c.clone())
        .unwrap_err()
        .to_string();
    assert!(e.contains("water.depth"), "{e}");
    c.water.depth = Some(2.0);
    let r = landing_fsi::plan::resolve(c).expect("a bed under the paper's case");
    assert_eq!(r.water.operator, Some(WaterOperator::Fast));
}

/// Both operators over a bed give the same run: every series within 1e-9
/// of its peak (the bound docs/validation.md holds them to on deep water),
/// with Newmark and generalized-α, the consistent start and the paper's,
/// with and without the absorbing zone, at h = 2 m and 0.5 m (kh of the
/// run's waves from about 0.1 to 10).
#[test]
fn the_fast_operator_over_a_bed_is_the_dense_one() {
    type Edit = Box<dyn Fn(&mut Config)>;
    let cases: Vec<(&str, Edit)> = vec![
        ("newmark", Box::new(|_| {})),
        (
            "generalized-alpha",
            Box::new(|c: &mut Config| {
                c.time.scheme = landing_fsi::config::SchemeName::GeneralizedAlpha;
                c.time.newmark_alpha = None;
                c.time.newmark_delta = None;
            }),
        ),
        (
            "paper start",
            Box::new(|c: &mut Config| {
                c.time.initial_state = landing_fsi::config::InitialState::Paper
            }),
        ),
        (
            // N_S × modes ≥ 4096: the fast path sums G̃'s direct term as
            // matrix products and adds the image row by row.
            "G̃ by products",
            Box::new(|c: &mut Config| {
                c.water.interface_elements = 100;
                c.floating_beam.modes = 50;
            }),
        ),
        (
            "zone",
            Box::new(|c: &mut Config| {
                c.water.absorbing_zone = Some(landing_fsi::config::AbsorbingZone {
                    length: 10.0,
                    strength: None,
                    form: None,
                    ramp: None,
                })
            }),
        ),
    ];
    for h in [2.0, 0.5] {
        for (name, edit) in &cases {
            let mut c = small_dense();
            c.water.depth = Some(h);
            edit(&mut c);
            let dense = series(&c);
            c.water.operator = Some(WaterOperator::Fast);
            let fast = series(&c);
            for (i, what) in ["W centres", "p_d", "landing w", "Q", "F_d, F_i, W(0)"]
                .iter()
                .enumerate()
            {
                let r = worst(&dense[i], &fast[i]);
                println!("h = {h}, {name}, {what}: fast − dense {r:.2e} of the peak");
                assert!(r < 1e-9, "h = {h}, {name}, {what}: {r:e}");
            }
        }
    }
}

/// `check` over a bed: it reports √(gh) and the deck's least phase speed
/// over that depth, and warns when the touchdown speed comes within 10 %
/// of either, naming touchdown.vx and water.depth; on deep water it says
/// nothing of depth.
#[test]
fn check_reports_the_critical_speeds_of_the_depth() {
    use landing_fsi::tools::check::{warnings, CheckReport};
    let deep = landing_fsi::plan::paper();
    assert!(CheckReport::new(&deep).depth.is_none());
    let v = deep.touchdown.vx.abs();
    let g = deep.gravity;
    // √(gh) = 1.05 v: within 10 %.
    let mut c = deep.clone();
    c.water.depth = Some((1.05 * v).powi(2) / g);
    let c = landing_fsi::plan::resolve(c).expect("valid");
    let report = CheckReport::new(&c);
    let d = report.depth.as_ref().expect("a depth report");
    assert!((d.shallow_water_speed / (1.05 * v) - 1.0).abs() < 1e-12);
    assert!(d.minimum_phase_speed < d.shallow_water_speed);
    let w = warnings(&c);
    let near = w
        .iter()
        .find(|w| w.kind == "near_shallow_water_speed")
        .expect("warned");
    assert!(near.fields.contains(&"water.depth") && near.fields.contains(&"touchdown.vx"));
    assert!(report.to_string().contains("√(gh)"), "{report}");
    // Twice as deep: √(gh) is 1.48 v, no warning of it.
    let mut far = c.clone();
    far.water.depth = Some(2.0 * c.water.depth.unwrap());
    assert!(warnings(&far)
        .iter()
        .all(|w| w.kind != "near_shallow_water_speed"));
}

/// G̃ over a bed: the matrix-product sums of the fast path
/// (`gtilde_by_products_with`, the image's pairs joining the far-field
/// products) equal the reference row-by-row quadrature to 1e-12 of the
/// peak, for every wetted surface, both G̃ rules, a bed close under the
/// beam (h = 2d: image pairs in every distance class) and a far one, and
/// the bed's term is not nothing (it moves G̃ by more than 1e-3 of the
/// peak at h = 2d).
#[test]
fn gtilde_over_a_bed_by_products_matches_the_reference() {
    use landing_fsi::config::{GtildeRule, WettedSurface};
    use landing_fsi::water::gtilde::{gtilde_by_products_with, gtilde_with};
    for surface in [
        WettedSurface::Draft,
        WettedSurface::Closed,
        WettedSurface::Waterline,
    ] {
        for rule in [GtildeRule::Exact, GtildeRule::Centre] {
            let mut c = landing_fsi::plan::paper();
            c.water.free_surface_elements_per_side = 60;
            c.water.wetted_surface = surface;
            c.water.gtilde_rule = rule;
            c.floating_beam.modes = 30;
            let c = landing_fsi::plan::resolve(c).expect("valid");
            let st = landing_fsi::structure::modal::Structure::new(&c);
            let mesh = landing_fsi::water::mesh::Mesh::from_config(&c);
            let r0 = c.water.log_kernel_length.unwrap();
            let deep = gtilde_with(&mesh, st.floating_beam(), rule, &Kernel::deep(r0));
            for h in [2.0 * c.floating_beam.draft, 5.0] {
                let k = Kernel::new(r0, Some(h));
                let a = gtilde_with(&mesh, st.floating_beam(), rule, &k);
                let b = gtilde_by_products_with(&mesh, st.floating_beam(), rule, &k);
                let cells = || (0..a.nrows()).flat_map(|i| (0..a.ncols()).map(move |m| (i, m)));
                let peak = cells().fold(0.0f64, |p, (i, m)| p.max(a[(i, m)].abs()));
                let worst = cells().fold(0.0f64, |p, (i, m)| p.max((a[(i, m)] - b[(i, m)]).abs()));
                let bed = cells().fold(0.0f64, |p, (i, m)| p.max((a[(i, m)] - deep[(i, m)]).abs()));
                println!("{surface:?}, {rule:?}, h = {h}: products {:.1e}, the bed's term {:.1e} of the peak", worst / peak, bed / peak);
                assert!(
                    worst <= 1e-12 * peak,
                    "{surface:?}, {rule:?}, h = {h}: {worst:e} of {peak:e}"
                );
                if h < 1.0 {
                    assert!(bed > 1e-3 * peak, "{bed:e}");
                }
            }
        }
    }
}
