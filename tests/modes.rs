//! The dry free–free beam modes (docs/model.md §3) and the grounded landing beam
//! (docs/model.md §4, "Known check") against answers established here
//! independently of `src/structure/beam_modes.rs`.
//!
//! Reference integrals use a composite Gauss–Legendre rule (20 points on
//! each of up to 128 equal panels). Its own accuracy on the oscillatory and
//! exponential functions the modes are made of is checked first, so a
//! failure elsewhere points at the library, not at the reference.

use landing_fsi::structure::beam_modes::{free_free_root, BeamModes, ROOT_TOLERANCE};
use landing_fsi::structure::modal::Structure;
use landing_fsi::water::green::Rule;
use std::f64::consts::PI;

/// Free–free β_n L (n = 1..4), the roots of cos βL cosh βL = 1 (standard
/// tables, e.g. Blevins, to 16 digits). μ_{n+2} = β_n L / 2.
const BETA_L: [f64; 4] = [
    4.730040744862704,
    7.853204624095838,
    10.995607838001671,
    14.137165491257464,
];

/// docs/model.md §3's six-decimal values of μ_3..μ_6.
const MODEL_MU: [f64; 4] = [2.365020, 3.926602, 5.497804, 7.068583];

/// Nodes and weights of the composite 20-point Gauss–Legendre rule on
/// `panels` equal panels of [x0, x1].
fn composite(x0: f64, x1: f64, panels: usize) -> Vec<(f64, f64)> {
    let rule = Rule::gauss(20);
    let h = (x1 - x0) / panels as f64;
    let mut out = Vec::with_capacity(panels * 20);
    for p in 0..panels {
        let (a, b) = (x0 + p as f64 * h, x0 + (p + 1) as f64 * h);
        let (m, r) = (0.5 * (a + b), 0.5 * (b - a));
        for (&x, &w) in rule.nodes.iter().zip(&rule.weights) {
            out.push((m + r * x, w * r));
        }
    }
    out
}

fn quad(points: &[(f64, f64)], mut f: impl FnMut(f64) -> f64) -> f64 {
    points.iter().map(|&(x, w)| w * f(x)).sum()
}

/// Independent roots of the full-length equation cos x = 1/cosh x (the
/// well-conditioned form of cos x cosh x = 1), by Newton from (n + ½)π.
fn full_length_root(n: usize) -> f64 {
    let mut x = (n as f64 + 0.5) * PI;
    for _ in 0..50 {
        let g = x.cos() - 1.0 / x.cosh();
        let dg = -x.sin() + x.tanh() / x.cosh();
        let dx = g / dg;
        x -= dx;
        if dx.abs() < 1e-16 * x {
            break;
        }
    }
    x
}

/// tan μ ± tanh μ (+ for odd m, − for even m), evaluated directly. Near a
/// root tan μ ≈ ∓1, where tan has slope 2: the residual is ≈ 2|δμ| plus
/// one rounding of tan, i.e. a well-conditioned measure of the root error.
fn frequency_residual(m: usize, mu: f64) -> f64 {
    let sign = if m % 2 == 1 { 1.0 } else { -1.0 };
    mu.tan() + sign * mu.tanh()
}

#[test]
fn reference_quadrature_is_accurate() {
    // The reference rule must itself be good to ≲1e-14 on what the modes
    // contain: cos(kx) and cosh(kx) with k up to 2μ_64/a ≈ 196/a (the
    // highest frequency in a product of two 64th modes), on the beam
    // lengths used below. Exact: ∫cos = 2 sin(ka)/k, ∫cosh = 2 sinh(ka)/k.
    for &a in &[0.5, 7.5] {
        let pts = composite(-a, a, 128);
        for &k in &[1.0 / a, 50.0 / a, 196.5 / a] {
            let c = quad(&pts, |x| (k * x).cos());
            let c_exact = 2.0 * (k * a).sin() / k;
            // Relative to ∫|cos| ~ a (the sum's round-off scale).
            assert!(
                (c - c_exact).abs() <= 1e-14 * a,
                "cos k={k} a={a}: {c} vs {c_exact}"
            );
            // cosh scaled by 1/cosh(ka) (as the modes are), relative 1e-14.
            let ch = quad(&pts, |x| {
                (k * (x.abs() - a)).exp() * 0.5 * (1.0 + (-2.0 * k * x.abs()).exp())
            });
            let ch_exact = (-2.0 * k * a).exp_m1().abs() / k; // 2 sinh(ka)/k / e^{ka}
            assert!(
                (ch - ch_exact).abs() <= 1e-14 * ch_exact,
                "cosh k={k} a={a}: {ch} vs {ch_exact}"
            );
        }
    }
}

#[test]
fn first_roots_match_tables_model_and_the_full_length_equation() {
    for (n, (&bl, &model)) in BETA_L.iter().zip(&MODEL_MU).enumerate() {
        let m = n + 3;
        let mu = free_free_root(m);
        // Tables: the 16-digit βL/2, to 1e-9 (the brief's bound; the tables
        // carry ~1e-15, and the measured difference is at that level).
        let table = 0.5 * bl;
        assert!((mu - table).abs() <= 1e-9, "μ_{m} = {mu} vs table {table}");
        // And tighter, to show the agreement is to round-off: 4e-15 (a few
        // ulps of μ ≈ 2..7 plus the tables' last digit).
        assert!((mu - table).abs() <= 4e-15, "μ_{m} = {mu} vs table {table}");
        // MODEL.md prints six decimals: rounding error ≤ 5e-7.
        assert!(
            (mu - model).abs() <= 5e-7,
            "μ_{m} = {mu} vs MODEL.md {model}"
        );
        // The independent Newton solution of cos x = sech x (the full-length
        // form) halves to the same root: 2e-15 (Newton ends at round-off).
        let x = 0.5 * full_length_root(n + 1);
        assert!((mu - x).abs() <= 2e-15, "μ_{m} = {mu} vs Newton {x}");
        // Residual of tan μ ± tanh μ: 2·ulp-level error ⇒ ≤ 1e-14 here
        // (the brief asks ~1e-12; measured ≲ 2e-15).
        let res = frequency_residual(m, mu);
        assert!(res.abs() <= 1e-14, "residual of μ_{m}: {res:e}");
    }
}

#[test]
fn high_roots_satisfy_their_equation() {
    // Every root the configuration may ask for (m ≤ 200), and m = 64 in
    // particular. For large μ, tanh μ = 1 − O(e^{−2μ}) so the root is the
    // asymptote (2m − 3)π/4 to within e^{−2μ} ≲ 5e-15 once m ≥ 12;
    // tolerance 1e-13 = ROOT_TOLERANCE (≈ 2 ulps of μ_200 ≈ 312).
    let mut previous = 0.0;
    let mut worst: f64 = 0.0;
    for m in 3..=200usize {
        let mu = free_free_root(m);
        let res = frequency_residual(m, mu);
        // |residual| ≈ 2|δμ| + ulp(tan): ≤ 1e-12 admits δμ ≲ 5e-13 (≈ 9
        // ulps at μ ≈ 312); the measured max is printed below.
        assert!(res.abs() <= 1e-12, "m = {m}: μ = {mu}, residual {res:e}");
        worst = worst.max(res.abs());
        let asym = (2 * m - 3) as f64 * PI / 4.0;
        if m >= 12 {
            assert!(
                (mu - asym).abs() <= ROOT_TOLERANCE,
                "m = {m}: μ = {mu} vs {asym}"
            );
        } else {
            // Low roots: inside their own bracket (2m − 3)π/4 ± π/4, and
            // off the asymptote by the visible e^{−2μ} correction.
            assert!((mu - asym).abs() < PI / 4.0 && (mu - asym).abs() > 1e-15);
        }
        // Increasing, spaced by ≈ π/2 (one root per bracket).
        assert!(
            mu - previous > 1.5 && (m == 3 || mu - previous < 1.6),
            "m = {m}"
        );
        previous = mu;
    }
    let mu64 = free_free_root(64);
    let res = frequency_residual(64, mu64);
    eprintln!("μ_64 = {mu64:.15}, residual {res:e}; max residual m ≤ 200: {worst:e}");
    assert!(res.abs() <= 1e-12);
    // μ_64 = 125π/4 to round-off (e^{−196} is far below an ulp).
    assert!((mu64 - 125.0 * PI / 4.0).abs() <= 2e-14);
}

/// Gram matrix ∫ f_i f_j dx on [−a, a], compared with (a/2) δ_ij; returns
/// the largest relative deviation.
fn orthogonality_error(length: f64, count: usize, panels: usize) -> f64 {
    let modes = BeamModes::new(length, 1.0, 1.0, count);
    let a = 0.5 * length;
    let pts = composite(-a, a, panels);
    let vals: Vec<Vec<f64>> = (0..count)
        .map(|k| pts.iter().map(|&(x, _)| modes.value(k, x)).collect())
        .collect();
    let mut worst: f64 = 0.0;
    for i in 0..count {
        for j in 0..=i {
            let g: f64 = pts
                .iter()
                .enumerate()
                .map(|(q, &(_, w))| w * vals[i][q] * vals[j][q])
                .sum();
            let expect = if i == j { 0.5 * a } else { 0.0 };
            worst = worst.max((g - expect).abs() / (0.5 * a));
        }
    }
    worst
}

#[test]
fn sixteen_modes_are_orthonormal_to_a_over_2() {
    // 16 modes, 64 panels × 20 points: ≤ 1e-10 relative to a/2 as asked;
    // measured ≤ 1.4e-14 (round-off of a 1280-term sum), so also
    // assert 1e-13.
    for &length in &[1.0, 15.0] {
        let e = orthogonality_error(length, 16, 64);
        eprintln!("orthogonality, L = {length}, 16 modes: {e:e}");
        assert!(e <= 1e-10);
        assert!(e <= 1e-13);
    }
}

#[test]
fn sixty_four_modes_are_orthonormal_to_a_over_2() {
    // 64 modes (μ up to ≈ 98): 128 panels keep ≲ 3 rad of the highest
    // product frequency per panel. Looser bound 1e-12: the modes' cos(μx/a)
    // carries an argument error ~ulp(μ) ≈ 1.4e-14 at μ ≈ 98; measured
    // ~1e-14.
    for &length in &[1.0, 15.0] {
        let e = orthogonality_error(length, 64, 128);
        eprintln!("orthogonality, L = {length}, 64 modes: {e:e}");
        assert!(e <= 1e-12);
    }
}

#[test]
fn bending_energy_is_diagonal_with_omega_squared() {
    // ∫ EI f_i'' f_j'' dx = (m L/4) ω_i² δ_ij. Relative 1e-9 (the brief)
    // against sqrt(K_ii K_jj) (K_ii for the diagonal); measured ~1e-14. The
    // rigid modes have f'' ≡ 0: their rows must vanish exactly.
    for &(length, ei, mass) in &[(1.0, 200.0, 20.0), (15.0, 2000.0, 50.0)] {
        let count = 16;
        let modes = BeamModes::new(length, ei, mass, count);
        let a = 0.5 * length;
        let pts = composite(-a, a, 64);
        let curv: Vec<Vec<f64>> = (0..count)
            .map(|k| {
                pts.iter()
                    .map(|&(x, _)| modes.derivative(k, x, 2))
                    .collect()
            })
            .collect();
        let diag: Vec<f64> = (0..count)
            .map(|k| mass * length / 4.0 * modes.omega()[k].powi(2))
            .collect();
        let mut worst: f64 = 0.0;
        for i in 0..count {
            for j in 0..=i {
                let k: f64 = pts
                    .iter()
                    .enumerate()
                    .map(|(q, &(_, w))| w * ei * curv[i][q] * curv[j][q])
                    .sum();
                if i < 2 || j < 2 {
                    assert_eq!(k, 0.0, "rigid mode curvature ({i},{j})");
                    continue;
                }
                let expect = if i == j { diag[i] } else { 0.0 };
                let rel = (k - expect).abs() / (diag[i] * diag[j]).sqrt();
                worst = worst.max(rel);
            }
        }
        eprintln!("bending energy, L = {length}: {worst:e}");
        assert!(worst <= 1e-9);
        // ω² = (μ/a)⁴ EI/m directly (docs/model.md §3), relative 1e-14.
        for k in 2..count {
            let w2 = (modes.roots()[k] / a).powi(4) * ei / mass;
            assert!((modes.omega()[k].powi(2) - w2).abs() <= 1e-14 * w2);
        }
    }
}

#[test]
fn integrals_and_moments_match_quadrature() {
    // Tolerance 1e-12 relative to the L1 norm of the integrand over the
    // interval (∫|f| or ∫|x f|): the closed forms lose only the round-off of
    // a difference of antiderivatives of size ~a/μ. Measured ~1e-15.
    for &length in &[1.0, 15.0] {
        let modes = BeamModes::new(length, 1.0, 1.0, 16);
        let a = 0.5 * length;
        let intervals = [
            (-a, a),
            (-a, -0.3 * a),
            (-0.77 * a, 0.41 * a),
            (0.05 * a, 0.95 * a),
            (0.6 * a, a),
        ];
        let mut worst: f64 = 0.0;
        for k in 0..16 {
            // Full-length integrals: ∫ f_k = a δ_k0 and ∫ x f_k = (a²/√3) δ_k1
            // (orthogonality with f_1 = ½ and f_2 = √3x/2a).
            let full = modes.integral(k, -a, a);
            let moment = modes.first_moment(k, -a, a);
            let e_full = if k == 0 { a } else { 0.0 };
            let e_mom = if k == 1 { a * a / 3f64.sqrt() } else { 0.0 };
            assert!((full - e_full).abs() <= 1e-13 * a, "∫f_{k} = {full}");
            assert!(
                (moment - e_mom).abs() <= 1e-13 * a * a,
                "∫x f_{k} = {moment}"
            );
            for &(x0, x1) in &intervals {
                let pts = composite(x0, x1, 32);
                let q = quad(&pts, |x| modes.value(k, x));
                let l1 = quad(&pts, |x| modes.value(k, x).abs());
                let qm = quad(&pts, |x| x * modes.value(k, x));
                let l1m = quad(&pts, |x| (x * modes.value(k, x)).abs());
                let e1 = (modes.integral(k, x0, x1) - q).abs() / l1;
                let e2 = (modes.first_moment(k, x0, x1) - qm).abs() / l1m;
                // The antiderivatives themselves: F1(x1) − F1(x0) and
                // F2(x1) − F2(x0) = ∫ F1.
                let f1 = modes.antiderivative(k, x1) - modes.antiderivative(k, x0);
                let e3 = (f1 - q).abs() / l1;
                let q2 = quad(&pts, |x| modes.antiderivative(k, x));
                let l2 = quad(&pts, |x| modes.antiderivative(k, x).abs());
                let f2 = modes.second_antiderivative(k, x1) - modes.second_antiderivative(k, x0);
                let e4 = (f2 - q2).abs() / l2;
                worst = worst.max(e1).max(e2).max(e3).max(e4);
                assert!(
                    e1 <= 1e-12 && e2 <= 1e-12 && e3 <= 1e-12 && e4 <= 1e-12,
                    "mode {k} on [{x0}, {x1}]: {e1:e} {e2:e} {e3:e} {e4:e}"
                );
            }
        }
        eprintln!("integrals, L = {length}: worst relative {worst:e}");
    }
}

#[test]
fn slopes_and_curvatures_match_central_differences() {
    // Fourth-order central differences with step h = 1e-3/s (s = μ/a the
    // mode's wavenumber): truncation ~h⁴s⁵/30 ≈ 3e-14 s, round-off
    // ~1e-16/h ≈ 1e-13 s. Tolerance 1e-10 relative to s (resp. s² for the
    // curvature, differenced from the slopes); measured ~1e-12.
    for &length in &[1.0, 15.0] {
        let modes = BeamModes::new(length, 1.0, 1.0, 16);
        let a = 0.5 * length;
        let mut worst: f64 = 0.0;
        for k in 0..16 {
            let s = modes.roots()[k].max(1.0) / a;
            let h = 1e-3 / s;
            let cd = |order: u8, x: f64| {
                let g = |x| modes.derivative(k, x, order);
                (-g(x + 2.0 * h) + 8.0 * g(x + h) - 8.0 * g(x - h) + g(x - 2.0 * h)) / (12.0 * h)
            };
            for i in 0..41 {
                let x = -a + 2.0 * h + (2.0 * a - 4.0 * h) * i as f64 / 40.0;
                let e1 = (modes.derivative(k, x, 1) - cd(0, x)).abs() / s;
                let e2 = (modes.derivative(k, x, 2) - cd(1, x)).abs() / (s * s);
                worst = worst.max(e1).max(e2);
                assert!(
                    e1 <= 1e-10 && e2 <= 1e-10,
                    "mode {k} at x = {x}: {e1:e} {e2:e}"
                );
            }
        }
        eprintln!("derivatives, L = {length}: worst relative {worst:e}");
    }
}

/// The exact (continuous) symmetric natural frequency of a free–free beam
/// with a grounded spring K at its centre: with w = A cosh βx + B cos βx +
/// C (sinh βx − sin βx) on [0, a] (w'(0) = 0), the jump 2EI w'''(0⁺) = −K w(0)
/// and the free end w''(a) = w'''(a) = 0 give a 3×3 determinant in β.
fn exact_spring_frequency(length: f64, ei: f64, mass: f64, k: f64, lo: f64, hi: f64) -> f64 {
    let a = 0.5 * length;
    let det = |f: f64| {
        let w = 2.0 * PI * f;
        let beta = (mass * w * w / ei).powf(0.25);
        let kappa = 4.0 * ei * beta.powi(3) / k;
        let (ch, sh, c, s) = (
            (beta * a).cosh(),
            (beta * a).sinh(),
            (beta * a).cos(),
            (beta * a).sin(),
        );
        let m = [[1.0, 1.0, kappa], [ch, -c, sh + s], [sh, s, ch + c]];
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let (mut lo, mut hi) = (lo, hi);
    assert!(det(lo) * det(hi) < 0.0, "bracket");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if (det(mid) < 0.0) == (det(lo) < 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

fn first_nonzero(freqs: &[f64]) -> f64 {
    // Rigid pitch stays at 0 (ψ_2(0) = 0): its computed value is round-off
    // of an eigenvalue of a matrix with entries up to ~ω_16², i.e. ≲ 1e-4 Hz.
    // Anything above 1e-2 Hz is a real frequency.
    let zeros = freqs.iter().filter(|&&f| f < 1e-2).count();
    assert_eq!(zeros, 1, "exactly one rigid (pitch) mode: {freqs:?}");
    freqs.iter().copied().find(|&f| f >= 1e-2).unwrap()
}

#[test]
fn grounded_landing_beam_frequency_is_the_papers_4_31_hz() {
    let config = landing_fsi::plan::paper();
    let lb = &config.landing_beam;
    assert_eq!(
        (
            lb.length,
            lb.bending_stiffness,
            lb.mass_per_length,
            lb.modes,
            config.gear.single().unwrap().stiffness
        ),
        (1.0, 200.0, 20.0, 16, 2e4)
    );
    let f16 = first_nonzero(&Structure::new(&config).grounded_landing_frequencies());
    let with = |modes: usize| {
        let mut c = config.clone();
        c.landing_beam.modes = modes;
        first_nonzero(&Structure::new(&c).grounded_landing_frequencies())
    };
    let (f32_, f64_, f128, f200) = (with(32), with(64), with(128), with(200));
    // Between the first symmetric elastic mode (11.3 Hz) and 0: only the
    // heave-on-spring root lies in [0.5, 11] Hz.
    let exact = exact_spring_frequency(1.0, 200.0, 20.0, 2e4, 0.5, 11.0);
    eprintln!(
        "grounded landing beam: 16 modes {f16:.9} Hz, 32 {f32_:.9}, 64 {f64_:.9}, 128 {f128:.9}, 200 {f200:.9}, continuous {exact:.9}"
    );
    // MODEL.md's 4.3107 Hz to 5e-5 Hz (its last printed digit), and the
    // paper's "4.31 Hz" to its rounding.
    assert!((f16 - 4.3107).abs() <= 5e-5, "{f16}");
    assert!((f16 - 4.31).abs() <= 5e-3);
    // Rayleigh–Ritz on nested mode sets: the frequency can only fall as
    // modes are added, and stays above the continuous value. Checked up to
    // 64 modes: the eigen-solver's round-off is ~ε·ω_M² relative to ω², i.e.
    // ~2e-8 Hz at M = 64 (ω_64² ≈ 1.5e10) but ~1e-6 Hz at M = 200
    // (ω_200² ≈ 1.5e12), which is larger than the truncation error left
    // there (measured: the 200-mode value lies 7e-8 Hz *below* the
    // continuous one). So beyond 64 modes only closeness is asserted.
    assert!(f16 > f32_ && f32_ > f64_ && f64_ > exact);
    assert!((f128 - exact).abs() < 1e-6 && (f200 - exact).abs() < 1e-6);
    // Convergence: a point spring excites mode m with amplitude ~ψ_m(0)/ω_m²
    // ~ μ⁻⁴, so the frequency error falls like Σ_{μ>μ_M} μ⁻⁴ ~ M⁻³: 16 → 32
    // modes shrinks it ~8×. Bounds from the measured figures, with margin.
    assert!(f16 - f32_ < 1e-3, "16 vs 32 modes differ by {}", f16 - f32_);
    // Measured: 16 → 32 modes moves the frequency by 1.5e-4 Hz; the
    // truncation errors 1.7e-4 (16), 1.8e-5 (32), 2.1e-6 Hz (64), orders
    // ≈ 3.2 and 3.1.
    assert!(f16 - f32_ < 2e-4);
    for (fa, fb) in [(f16, f32_), (f32_, f64_)] {
        let order = ((fa - exact) / (fb - exact)).log2();
        eprintln!(
            "modal truncation error {:e} → {:e} Hz: observed order {order:.3}",
            fa - exact,
            fb - exact
        );
        assert!((2.7..=3.5).contains(&order), "order {order}");
    }
}

/// `derivatives` (all four orders at once, for the design basis) is
/// `derivative` order by order, bit for bit, rigid and elastic modes of
/// both parities, inside and at the ends of the beam.
#[test]
fn all_orders_at_once_equal_each_order_bit_for_bit() {
    let modes = BeamModes::new(100.0, 5e8, 500.0, 200);
    for k in 0..200 {
        for x in [-50.0, -49.9, -13.37, 0.0, 0.1, 27.5, 50.0] {
            let all = modes.derivatives(k, x);
            for order in 0..4u8 {
                assert_eq!(
                    all[order as usize].to_bits(),
                    modes.derivative(k, x, order).to_bits(),
                    "mode {k}, x = {x}, order {order}"
                );
            }
        }
    }
}

/// `is_symmetric` names the modes whose shapes are even about the centre:
/// f(−x) = f(x) for them, f(−x) = −f(x) for the others.
#[test]
fn symmetric_modes_are_the_even_shapes() {
    let modes = BeamModes::new(100.0, 5e8, 500.0, 40);
    for k in 0..40 {
        let sign = if modes.is_symmetric(k) { 1.0 } else { -1.0 };
        for x in [3.7, 21.0, 50.0] {
            let (a, b) = (modes.value(k, x), modes.value(k, -x));
            assert!(
                (b - sign * a).abs() <= 1e-12 * (1.0 + a.abs()),
                "mode {k} at {x}"
            );
        }
    }
}
