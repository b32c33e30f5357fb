//! Boundary-element numerics (docs/model.md §5, DECISIONS.md D3, D11) against
//! known answers: closed-form element integrals against quadrature, the
//! φ ≡ 1 and harmonic-φ identities on closed polygons, the mirror-block
//! reduction of the landing mesh, and G̃ against a brute-force adaptive
//! reference.

use faer::Mat;
use landing_fsi::config::{GtildeRule, WettedSurface};
use landing_fsi::structure::beam_modes::BeamModes;
use landing_fsi::water::bem::{layers, Mirror, MirrorLayers};
use landing_fsi::water::green::{element_integrals, Rule};
use landing_fsi::water::gtilde::gtilde;
use landing_fsi::water::mesh::{Element, ElementKind, Mesh, Point};
use std::f64::consts::PI;

// ---------------------------------------------------------------- helpers

/// Closed polygon through `v` (counter-clockwise), one element per side,
/// normals outward of the enclosed domain: n = (t_z, −t_x).
fn polygon(v: &[Point]) -> Vec<Element> {
    (0..v.len())
        .map(|k| {
            let (a, b) = (v[k], v[(k + 1) % v.len()]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let l = d[0].hypot(d[1]);
            Element::new(a, b, [d[1] / l, -d[0] / l], ElementKind::Interface)
        })
        .collect()
}

/// Regular N-gon inscribed in the circle of radius `r` about `c`.
fn circle(n: usize, r: f64, c: Point) -> Vec<Element> {
    let v: Vec<Point> = (0..n)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / n as f64;
            [c[0] + r * t.cos(), c[1] + r * t.sin()]
        })
        .collect();
    polygon(&v)
}

/// N-gon on the ellipse (A cos t, B sin t), uniform in t (so element sizes
/// vary smoothly by a factor A/B along the boundary).
fn ellipse(n: usize, a: f64, b: f64) -> Vec<Element> {
    let v: Vec<Point> = (0..n)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / n as f64 + 0.1;
            [a * t.cos(), b * t.sin()]
        })
        .collect();
    polygon(&v)
}

/// Rectangle [0, 3] × [0, 1.2] with mixed element sizes: the bottom graded
/// geometrically (ratio 1.4), the right side in three unequal pieces, the
/// top uniform, the left in two. `refine` halves every element that many
/// times (keeping the size mix).
fn rectangle(refine: u32) -> Vec<Element> {
    let (w, h) = (3.0, 1.2);
    let mut v: Vec<Point> = Vec::new();
    // Bottom, left to right, graded.
    let ratio: f64 = 1.4;
    let nb = 6;
    let total: f64 = (0..nb).map(|k| ratio.powi(k)).sum();
    let mut x = 0.0;
    for k in 0..nb {
        v.push([x, 0.0]);
        x += w * ratio.powi(k) / total;
    }
    // Right, bottom to top: 0.1, 0.3, 0.6 of the height.
    for &z in &[0.0, 0.1, 0.4] {
        v.push([w, z * h]);
    }
    // Top, right to left, 7 equal.
    for k in 0..7 {
        v.push([w - w * k as f64 / 7.0, h]);
    }
    // Left, top to bottom: 0.65 and 0.35 of the height.
    v.push([0.0, h]);
    v.push([0.0, 0.35 * h]);
    for _ in 0..refine {
        let mut fine = Vec::with_capacity(2 * v.len());
        for k in 0..v.len() {
            let (a, b) = (v[k], v[(k + 1) % v.len()]);
            fine.push(a);
            fine.push([0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]);
        }
        v = fine;
    }
    polygon(&v)
}

fn sci(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.3e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn matvec(a: &Mat<f64>, x: &[f64]) -> Vec<f64> {
    (0..a.nrows())
        .map(|i| (0..a.ncols()).map(|j| a[(i, j)] * x[j]).sum())
        .collect()
}

/// Σ_j |A_ij x_j| per row: the round-off scale of (A x)_i.
fn abs_matvec(a: &Mat<f64>, x: &[f64]) -> Vec<f64> {
    (0..a.nrows())
        .map(|i| (0..a.ncols()).map(|j| (a[(i, j)] * x[j]).abs()).sum())
        .collect()
}

/// A small deterministic generator (xorshift64*), uniform in [−1, 1).
struct Random(u64);
impl Random {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        2.0 * (u as f64 / (1u64 << 53) as f64) - 1.0
    }
    fn vector(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.next()).collect()
    }
}

fn landing_mesh(surface: WettedSurface, n_interface: usize) -> Mesh {
    Mesh::landing(15.0, 0.05, n_interface, 20, 15.0 / 8.0, surface)
}

const SURFACES: [WettedSurface; 3] = [
    WettedSurface::Draft,
    WettedSurface::Waterline,
    WettedSurface::Closed,
];

// ------------------------------------------------- closed-form integrals

/// ∫ ln r and ∫ ∂ln r/∂n_q over `e` seen from `p` by 64-point
/// Gauss–Legendre (fine for p at least ~ℓ/2 off the element: the integrand
/// is analytic in a Bernstein ellipse of parameter ≥ 2.4, error ≲ 2.4⁻¹²⁸).
fn gauss_integrals(p: Point, e: &Element) -> (f64, f64) {
    let rule = Rule::gauss(64);
    let h = 0.5 * e.length;
    let lnr = rule.integrate(-h, h, |s| {
        let q = e.at(s);
        0.5 * ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).ln()
    });
    let dn = rule.integrate(-h, h, |s| {
        let q = e.at(s);
        let d = [q[0] - p[0], q[1] - p[1]];
        (d[0] * e.normal[0] + d[1] * e.normal[1]) / (d[0] * d[0] + d[1] * d[1])
    });
    (lnr, dn)
}

#[test]
fn element_integrals_match_gauss_legendre_off_the_element() {
    // Elements of several lengths and orientations (normals on either side
    // of the tangent); field points in element coordinates (along t, along
    // n) in units of ℓ. Tolerance 1e-12·ℓ for ∫ln r and 1e-12 absolute for
    // the angle: the closed forms lose only the round-off of
    // ξ ln r differences of size ~dist·ln(dist), ~1e-14 ℓ at 30ℓ.
    let elements = [
        Element::new([0.0, 0.0], [1.0, 0.0], [0.0, 1.0], ElementKind::FreeSurface),
        Element::new([2.0, -1.0], [2.3, -0.6], [0.8, -0.6], ElementKind::Side),
        Element::new([-4.0, 3.0], [3.5, 3.0], [0.0, -1.0], ElementKind::Interface),
        Element::new(
            [1.0, 1.0],
            [-2.0, 5.0],
            [-0.8, -0.6],
            ElementKind::Interface,
        ),
    ];
    let positions: [(&str, f64, f64); 8] = [
        ("far (30ℓ, oblique)", 18.0, 24.0),
        ("one length beyond the end, in line", 1.5, 0.0),
        ("one length behind the start, in line", -1.5, 0.0),
        ("one length above the centre", 0.0, 1.0),
        ("oblique, front side", 0.8, 0.6),
        ("behind (negative side)", 0.1, -0.5),
        ("behind and beyond", -1.2, -0.9),
        ("level with the end, off the line", 0.5, 0.7),
    ];
    let mut worst = (0.0f64, 0.0f64);
    for e in &elements {
        for &(name, a, b) in &positions {
            let l = e.length;
            let p = [
                e.centre[0] + l * (a * e.tangent[0] + b * e.normal[0]),
                e.centre[1] + l * (a * e.tangent[1] + b * e.normal[1]),
            ];
            let (cl, cd) = element_integrals(p, e);
            let (gl, gd) = gauss_integrals(p, e);
            let (el, ed) = ((cl - gl).abs() / l, (cd - gd).abs());
            worst = (worst.0.max(el), worst.1.max(ed));
            assert!(el <= 1e-12, "{name}, ℓ = {l}: ∫ln r {cl} vs {gl} ({el:e})");
            assert!(
                ed <= 1e-12,
                "{name}, ℓ = {l}: ∫∂ln r/∂n {cd} vs {gd} ({ed:e})"
            );
        }
    }
    eprintln!(
        "element integrals vs Gauss-64: ln r {:e} (·ℓ), angle {:e}",
        worst.0, worst.1
    );
    // Very far points (the paper's mesh spans ~2000 element lengths, the
    // moving-load case ~9000): the textbook ∫ln r, a difference of two
    // values ξ(ln r − 1) of size ~dist·ln(dist), loses ε·dist·ln(dist)
    // while the value itself is only ℓ·ln(dist). The form used off the
    // element, ℓ(ln r₂ − 1) + ξ₁ ln(r₂/r₁), keeps the value's own
    // precision. Asserted: ≤ 16ε·(1 + |ln dist|)·ℓ whatever the distance
    // (the textbook form reaches ~0.3·2ε·(dist/ℓ)(1 + |ln dist|)·ℓ, over
    // 10× this bound from 100ℓ on); the angle stays ≤ 1e-15.
    for e in &elements {
        // Oblique, and in line with the element (a free surface's far pairs).
        for (k, (ua, ub)) in [100.0, 1000.0, 3000.0, 10000.0]
            .into_iter()
            .flat_map(|k| [(k, (0.6, 0.8)), (k, (1.0, 0.0))])
        {
            let l = e.length;
            let (a, b) = (ua * k, ub * k);
            let p = [
                e.centre[0] + l * (a * e.tangent[0] + b * e.normal[0]),
                e.centre[1] + l * (a * e.tangent[1] + b * e.normal[1]),
            ];
            let (cl, cd) = element_integrals(p, e);
            let (gl, gd) = gauss_integrals(p, e);
            let dist = k * l;
            let bound = 16.0 * f64::EPSILON * (1.0 + dist.ln().abs()) * l;
            eprintln!(
                "  far {k}ℓ (ℓ = {l:.3}): ∫ln r error {:.2e}·ℓ (bound {:.2e}·ℓ), angle {:.1e}, value {:.3}·ℓ",
                (cl - gl).abs() / l,
                bound / l,
                (cd - gd).abs(),
                gl / l
            );
            assert!((cl - gl).abs() <= bound);
            assert!((cd - gd).abs() <= 1e-15);
        }
    }
}

#[test]
fn element_integrals_near_and_on_the_element() {
    let e = Element::new([0.3, -0.2], [1.1, 0.4], [-0.6, 0.8], ElementKind::Interface);
    let (l, h) = (e.length, 0.5 * e.length);
    // On the element, at its centre (the self term): ∫ ln|s| ds over
    // [−h, h] = 2h(ln h − 1) and the angle 0; relative 1e-15.
    let (il, id) = element_integrals(e.centre, &e);
    let exact = 2.0 * h * (h.ln() - 1.0);
    assert!((il - exact).abs() <= 1e-15 * exact.abs(), "{il} vs {exact}");
    assert_eq!(id, 0.0);
    // On the element off its centre at u: [ξ ln|ξ| − ξ] from −h−u to h−u,
    // relative 1e-14·ℓ, angle exactly 0. An axis-aligned element, so that p
    // lies on its line exactly (v = 0 in floating point): for an oblique
    // element, e.at(u) is off the line by round-off (v ~ 1e-17) and the
    // angle is then the one-sided limit ∓π, not 0 (see the report).
    let f = Element::new([-0.4, 0.7], [0.9, 0.7], [0.0, -1.0], ElementKind::Interface);
    let (lf, hf) = (f.length, 0.5 * f.length);
    let prim = |x: f64| x * (x.abs().ln() - 1.0);
    for &a in &[0.31, -0.45, 0.0] {
        let u = a * lf;
        let (il, id) = element_integrals(f.at(u), &f);
        let exact = prim(hf - u) - prim(-hf - u);
        assert!((il - exact).abs() <= 1e-14 * lf, "{il} vs {exact}");
        assert_eq!(id, 0.0, "angle on the line");
    }
    // Very close above the element (v = 1e-3 ℓ, foot inside): graded
    // composite Gauss (split at the foot point, panels doubling away from
    // it from v). Tolerance 1e-12·ℓ and 1e-12; the angle tends to ∓π.
    for &(a, b) in &[(0.1, 1e-3), (-0.37, -1e-3), (0.5, 1e-4)] {
        let p = e.at(a * l);
        let p = [p[0] + b * l * e.normal[0], p[1] + b * l * e.normal[1]];
        let (cl, cd) = element_integrals(p, &e);
        // The reference integrates in the element coordinates of the
        // rounded point p (as the closed form does): the angle's condition
        // number is ~ℓ/v = 1e4 here, so the ~1e-16ℓ rounding of p along t
        // would otherwise show as a 1e-12 "error" of the formula.
        let dx = [p[0] - e.centre[0], p[1] - e.centre[1]];
        let u = dx[0] * e.tangent[0] + dx[1] * e.tangent[1];
        let v = dx[0] * e.normal[0] + dx[1] * e.normal[1];
        let lnr = |s: f64| 0.5 * ((s - u).powi(2) + v * v).ln();
        let dn = |s: f64| -v / ((s - u).powi(2) + v * v);
        let gl = graded(-h, h, u, v.abs(), &lnr);
        let gd = graded(-h, h, u, v.abs(), &dn);
        assert!(
            (cl - gl).abs() <= 1e-12 * l,
            "near ({a},{b}): ln r {cl} vs {gl}"
        );
        assert!(
            (cd - gd).abs() <= 1e-12,
            "near ({a},{b}): angle {cd} vs {gd}"
        );
    }
}

/// ∫_{s0}^{s1} g for g smooth on the scale `v` about s = `u` (|v| > 0):
/// split at u, then panels [u ± v 2^(k−1), u ± v 2^k] (the first [u, u ± v]),
/// 20-point Gauss on each.
fn graded(s0: f64, s1: f64, u: f64, v: f64, g: &impl Fn(f64) -> f64) -> f64 {
    let rule = Rule::gauss(20);
    let mut total = 0.0;
    for (from, to) in [(u.clamp(s0, s1), s1), (u.clamp(s0, s1), s0)] {
        let dir = (to - from).signum();
        let len = (to - from).abs();
        let mut a = 0.0;
        let mut b = v.min(len);
        while a < len {
            let (p, q) = (from + dir * a, from + dir * b);
            total += rule.integrate(p.min(q), p.max(q), g);
            a = b;
            b = (2.0 * b).min(len);
        }
    }
    total
}

// ------------------------------------------------------- closed polygons

#[test]
fn double_layer_rows_sum_to_zero_on_closed_polygons() {
    // φ ≡ 1: Σ_j H_ij = (subtended angle 2π·½ = π) − π = 0. Each row sums
    // N angles of size ≤ π, so the round-off is ≲ N·ε·π; tolerance 1e-12
    // (measured ≲ 1e-14 up to N = 256).
    let mut cases: Vec<(String, Vec<Element>)> = [16usize, 32, 64, 128, 256]
        .iter()
        .map(|&n| (format!("circle N = {n}"), circle(n, 1.7, [0.4, -2.0])))
        .collect();
    cases.push(("rectangle, mixed sizes".into(), rectangle(0)));
    cases.push(("rectangle, mixed sizes, refined ×4".into(), rectangle(2)));
    cases.push(("ellipse N = 100".into(), ellipse(100, 2.0, 0.5)));
    for (name, els) in &cases {
        let (_, d) = layers(els, 1.0);
        let mut worst: f64 = 0.0;
        for i in 0..els.len() {
            let s: f64 = (0..els.len()).map(|j| d[(i, j)]).sum();
            worst = worst.max(s.abs());
            // Self term: the element's own line, angle 0 ⇒ exactly −π.
            assert_eq!(d[(i, i)], -PI, "{name}: D_ii");
        }
        eprintln!("Σ_j H_ij, {name}: max |row sum| {worst:e}");
        assert!(worst <= 1e-12, "{name}: {worst:e}");
    }
}

/// Max-norm residual of D φ − L ∂φ/∂n on `els` (φ, ∂φ/∂n at the element
/// centres, the element's own outward normal) and the residual vector.
fn green_residual(
    els: &[Element],
    r0: f64,
    phi: &impl Fn(Point) -> f64,
    grad: &impl Fn(Point) -> Point,
) -> (f64, Vec<f64>, Vec<f64>) {
    let (l, d) = layers(els, r0);
    let f: Vec<f64> = els.iter().map(|e| phi(e.centre)).collect();
    let q: Vec<f64> = els
        .iter()
        .map(|e| {
            let g = grad(e.centre);
            g[0] * e.normal[0] + g[1] * e.normal[1]
        })
        .collect();
    let df = matvec(&d, &f);
    let lq = matvec(&l, &q);
    let res: Vec<f64> = df.iter().zip(&lq).map(|(a, b)| a - b).collect();
    let max = res.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    (max, res, q)
}

type Field = (&'static str, fn(Point) -> f64, fn(Point) -> Point);
const FIELDS: [Field; 2] = [
    ("φ = X", |p| p[0], |_| [1.0, 0.0]),
    (
        "φ = X² − Z²",
        |p| p[0] * p[0] - p[1] * p[1],
        |p| [2.0 * p[0], -2.0 * p[1]],
    ),
];

/// Residuals for N = 32…256 and the observed orders log2(r_N / r_2N).
fn orders(shape: &impl Fn(usize) -> Vec<Element>, field: &Field) -> (Vec<f64>, Vec<f64>) {
    let r: Vec<f64> = [32usize, 64, 128, 256]
        .iter()
        .map(|&n| green_residual(&shape(n), 1.0, &field.1, &field.2).0)
        .collect();
    let o = r.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    (r, o)
}

/// A family of polygons indexed by the number of elements.
type Shape = Box<dyn Fn(usize) -> Vec<Element>>;

#[test]
fn greens_identity_residual_is_second_order_on_smooth_polygons() {
    // Constant elements, exact kernel integrals: the only error is φ and
    // ∂φ/∂n taken constant on each element. On a smooth boundary the odd
    // part of that error integrates away against the locally symmetric
    // kernel, leaving O(ℓ²) (plus ℓ² ln ℓ from the near single layer).
    // Measured orders are printed; asserted in [1.7, 2.5] on the two finer
    // pairs (64→128, 128→256) as the brief asks.
    let shapes: [(&str, Shape); 2] = [
        (
            "circle R = 1.3 about (0.2, −0.1)",
            Box::new(|n| circle(n, 1.3, [0.2, -0.1])),
        ),
        ("ellipse 2 × 0.7", Box::new(|n| ellipse(n, 2.0, 0.7))),
    ];
    for (shape, make) in &shapes {
        for field in &FIELDS {
            let (r, o) = orders(make, field);
            eprintln!(
                "{shape}, {}: residuals {}, orders {o:.3?}",
                field.0,
                sci(&r)
            );
            for &order in &o[1..] {
                assert!(
                    (1.7..=2.5).contains(&order),
                    "{shape}, {}: order {order}",
                    field.0
                );
            }
        }
    }
}

#[test]
fn greens_identity_residual_on_a_rectangle_is_first_order_at_the_corners() {
    // The truth differs on a polygon with corners. The collocation point
    // next to a corner sees the element round the corner at distance ~ℓ/2,
    // where the kernel varies on the element's own scale, so the linear
    // variation of φ along that element no longer cancels: an O(ℓ) error
    // in that row. So in the max norm the order is 1, not 2 (measured
    // 0.97–1.01 for both fields; asserted in [0.8, 1.3], which excludes the
    // smooth-boundary range [1.7, 2.5]), the worst row sits next to a
    // corner, and on the rows at least 0.3 from every corner (a fixed
    // physical distance) the order is 2 again (asserted in [1.7, 2.5]).
    // Refinement halves every element (the size mix is kept).
    let corners: [Point; 4] = [[0.0, 0.0], [3.0, 0.0], [3.0, 1.2], [0.0, 1.2]];
    let to_corner = |p: Point| {
        corners
            .iter()
            .map(|c| (p[0] - c[0]).hypot(p[1] - c[1]))
            .fold(f64::INFINITY, f64::min)
    };
    for field in &FIELDS {
        let mut all = Vec::new();
        let mut away = Vec::new();
        for k in 1..=4 {
            let els = rectangle(k);
            let (max, res, _) = green_residual(&els, 1.0, &field.1, &field.2);
            let (imax, _) = res.iter().enumerate().fold((0, 0.0f64), |b, (i, r)| {
                if r.abs() > b.1 {
                    (i, r.abs())
                } else {
                    b
                }
            });
            // The worst row: the centre within one element length of a corner.
            let e = &els[imax];
            assert!(
                to_corner(e.centre) <= e.length,
                "rectangle, {}: worst row {imax}",
                field.0
            );
            let far = els
                .iter()
                .zip(&res)
                .filter(|(e, _)| to_corner(e.centre) >= 0.3)
                .fold(0.0f64, |m, (_, r)| m.max(r.abs()));
            all.push(max);
            away.push(far);
        }
        let order = |r: &[f64]| {
            r.windows(2)
                .map(|w| (w[0] / w[1]).log2())
                .collect::<Vec<_>>()
        };
        let (o_all, o_away) = (order(&all), order(&away));
        eprintln!(
            "rectangle, {}: max residuals {}, orders {o_all:.3?}; ≥ 0.3 from corners {}, orders {o_away:.3?}",
            field.0,
            sci(&all),
            sci(&away)
        );
        for &o in &o_all[1..] {
            assert!(
                (0.8..=1.3).contains(&o),
                "rectangle, {}: order {o}",
                field.0
            );
        }
        for &o in &o_away[1..] {
            assert!(
                (1.7..=2.5).contains(&o),
                "rectangle away from corners, {}: order {o}",
                field.0
            );
        }
    }
}

#[test]
fn kernel_length_cancels_on_a_closed_boundary_with_zero_flux() {
    // ln(r/R0) = ln r − ln R0 shifts every L_ij by −ℓ_j ln R0, so L q moves
    // by −ln R0 Σ_j ℓ_j q_j per row. For φ = X, q_j = n_x,j and Σ ℓ_j n_j = 0
    // exactly on a closed polygon; for X² − Z² the discrete flux also
    // vanishes (∂φ/∂n is linear along each side, so the centre value times
    // ℓ is the side's exact flux). Residuals with R0 = 1 and R0 = 37 must
    // agree to round-off: tolerance 1e-14·Σ_j ℓ_j|q_j|·(1 + ln 37)·√N
    // (the shift's rounding in N entries); measured well below.
    for n in [32usize, 256] {
        for els in [circle(n, 1.3, [0.2, -0.1]), ellipse(n, 2.0, 0.7)] {
            for field in &FIELDS {
                let (_, r1, q) = green_residual(&els, 1.0, &field.1, &field.2);
                let (_, r37, _) = green_residual(&els, 37.0, &field.1, &field.2);
                let flux: f64 = els.iter().zip(&q).map(|(e, q)| e.length * q).sum();
                let scale: f64 = els.iter().zip(&q).map(|(e, q)| e.length * q.abs()).sum();
                let tol = 1e-14 * scale * (1.0 + 37f64.ln()) * (n as f64).sqrt();
                let diff = r1
                    .iter()
                    .zip(&r37)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                eprintln!(
                    "R0 1 vs 37, N = {n}, {}: |Δres| {diff:e}, flux {flux:e}",
                    field.0
                );
                assert!(flux.abs() <= 1e-14 * scale, "discrete flux {flux:e}");
                assert!(diff <= tol, "N = {n}, {}: {diff:e} > {tol:e}", field.0);
            }
        }
    }
    // Counter-check: a flux that does not vanish (q ≡ 1) moves every row by
    // exactly −ln 37 × perimeter (relative 1e-13): R0 really is applied.
    let els = circle(64, 1.3, [0.2, -0.1]);
    let (l1, _) = layers(&els, 1.0);
    let (l37, _) = layers(&els, 37.0);
    let ones = vec![1.0; els.len()];
    let perimeter: f64 = els.iter().map(|e| e.length).sum();
    let (a, b) = (matvec(&l1, &ones), matvec(&l37, &ones));
    for (x, y) in a.iter().zip(&b) {
        let shift = y - x;
        let expect = -37f64.ln() * perimeter;
        assert!(
            (shift - expect).abs() <= 1e-13 * expect.abs(),
            "{shift} vs {expect}"
        );
    }
}

// ------------------------------------------------------------ landing mesh

#[test]
fn landing_mesh_is_mirror_symmetric() {
    // Built by reflection: element N−1−i is element i reflected (X → −X,
    // start and end swapped, horizontal normal flipped), bit for bit.
    for surface in SURFACES {
        for n_s in [8usize, 7] {
            let mesh = landing_mesh(surface, n_s);
            let n = mesh.len();
            let sides = if surface == WettedSurface::Closed {
                2
            } else {
                0
            };
            assert_eq!(n, 2 * 20 + n_s + sides, "{surface:?}, N_S = {n_s}");
            assert_eq!(mesh.interface.len(), n_s);
            for i in 0..n {
                let (e, m) = (&mesh.elements[i], &mesh.elements[n - 1 - i]);
                assert_eq!(m.start, [-e.end[0], e.end[1]], "{surface:?} {i}");
                assert_eq!(m.end, [-e.start[0], e.start[1]], "{surface:?} {i}");
                assert_eq!(m.centre, [-e.centre[0], e.centre[1]], "{surface:?} {i}");
                assert_eq!(m.normal, [-e.normal[0], e.normal[1]], "{surface:?} {i}");
                assert_eq!(m.length, e.length);
                assert_eq!(m.kind, e.kind);
            }
        }
    }
}

#[test]
fn mirror_blocks_reproduce_the_full_layers() {
    // (A x) = join(A₊ split_sym(x), A₋ split_anti(x)) for A = L and D. The
    // blocks are sums/differences of two full entries, so agreement is to
    // round-off of the products: tolerance 1e-12 relative to Σ_j|A_ij x_j|
    // per row (measured ≤ 7e-14: N·ε-level, N ≤ 49).
    let mut rng = Random(0x9E37_79B9_7F4A_7C15);
    for surface in SURFACES {
        for n_s in [8usize, 7] {
            let mesh = landing_mesh(surface, n_s);
            for r0 in [1.0, mesh.span()] {
                let n = mesh.len();
                let (l, d) = layers(&mesh.elements, r0);
                let ml = MirrorLayers::new(&mesh, r0);
                let mirror = Mirror { n };
                assert_eq!(ml.mirror.n, n);
                assert_eq!(
                    (ml.single_sym.nrows(), ml.single_sym.ncols()),
                    (n.div_ceil(2), n.div_ceil(2))
                );
                assert_eq!(
                    (ml.double_anti.nrows(), ml.double_anti.ncols()),
                    (n / 2, n / 2)
                );
                let mut worst: f64 = 0.0;
                for _ in 0..5 {
                    let x = rng.vector(n);
                    let (mut s, mut a) = (vec![0.0; mirror.n_sym()], vec![0.0; mirror.n_anti()]);
                    mirror.split(&x, &mut s, &mut a);
                    // split/join round-trip.
                    let mut back = vec![0.0; n];
                    mirror.join(&s, &a, &mut back);
                    for (p, q) in x.iter().zip(&back) {
                        assert!((p - q).abs() <= 2.0 * f64::EPSILON * p.abs());
                    }
                    for (full, sym, anti, name) in [
                        (&l, &ml.single_sym, &ml.single_anti, "L"),
                        (&d, &ml.double_sym, &ml.double_anti, "D"),
                    ] {
                        let y = matvec(full, &x);
                        let scale = abs_matvec(full, &x);
                        let mut z = vec![0.0; n];
                        mirror.join(&matvec(sym, &s), &matvec(anti, &a), &mut z);
                        for i in 0..n {
                            let e = (y[i] - z[i]).abs() / scale[i];
                            worst = worst.max(e);
                            assert!(
                                e <= 1e-12,
                                "{surface:?} N_S = {n_s} R0 = {r0} {name} row {i}: {e:e}"
                            );
                        }
                    }
                }
                eprintln!("mirror blocks, {surface:?}, N_S = {n_s}, R0 = {r0:.1}: worst {worst:e}");
            }
        }
    }
}

#[test]
fn waterline_double_layer_is_minus_pi_identity_exactly() {
    // Every element on Z = 0 with normal +Z: v = 0 exactly for every pair,
    // so every angle is exactly 0 and D = −πI with no round-off at all.
    for n_s in [8usize, 7] {
        let mesh = landing_mesh(WettedSurface::Waterline, n_s);
        let (_, d) = layers(&mesh.elements, mesh.span());
        for i in 0..mesh.len() {
            for j in 0..mesh.len() {
                let expect = if i == j { -PI } else { 0.0 };
                assert_eq!(d[(i, j)], expect, "D[{i},{j}]");
            }
        }
        let ml = MirrorLayers::new(&mesh, mesh.span());
        for b in [&ml.double_sym, &ml.double_anti] {
            for i in 0..b.nrows() {
                for j in 0..b.ncols() {
                    assert_eq!(b[(i, j)], if i == j { -PI } else { 0.0 });
                }
            }
        }
    }
    // The draft mesh is not collinear: there D has non-zero off-diagonals
    // (free-surface rows see the interface at Z = −d).
    let mesh = landing_mesh(WettedSurface::Draft, 8);
    let (_, d) = layers(&mesh.elements, 1.0);
    assert!(d[(0, mesh.interface.start)].abs() > 0.0);
}

// --------------------------------------------------------------------- G̃

/// Adaptive Gauss on [s0, s1] of a vector integrand: accept a panel when
/// 10-point Gauss on it and on its two halves agree to `tol` per unit
/// length. `g(s, out)` adds w·integrand into `out` scaled by `w`.
fn adaptive(
    s0: f64,
    s1: f64,
    tol: f64,
    depth: u32,
    rule: &Rule,
    g: &impl Fn(f64) -> Vec<f64>,
    out: &mut [f64],
) {
    let one = |a: f64, b: f64| {
        let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
        let mut acc = vec![0.0; out.len()];
        for (&x, &w) in rule.nodes.iter().zip(&rule.weights) {
            for (o, v) in acc.iter_mut().zip(g(m + h * x)) {
                *o += w * h * v;
            }
        }
        acc
    };
    let mid = 0.5 * (s0 + s1);
    let whole = one(s0, s1);
    let (left, right) = (one(s0, mid), one(mid, s1));
    let err = whole
        .iter()
        .zip(left.iter().zip(&right))
        .fold(0.0f64, |m, (w, (l, r))| m.max((w - l - r).abs()));
    // Accept on relative agreement (tol per unit length, relative to the
    // panel's mean |integrand| and at least 1), or when the disagreement
    // is absolutely negligible (< 1e-18: the last panels at a log
    // singularity at the panel end, whose relative error never shrinks),
    // or at depth 50 (a panel of 2⁻⁵⁰ ℓ).
    let len = (s1 - s0).abs();
    let mean = whole.iter().fold(0.0f64, |m, w| m.max(w.abs())) / len;
    if err <= tol * len * (1.0 + mean) || err <= 1e-18 || depth >= 50 {
        for (o, (l, r)) in out.iter_mut().zip(left.iter().zip(&right)) {
            *o += l + r;
        }
    } else {
        adaptive(s0, mid, tol, depth + 1, rule, g, out);
        adaptive(mid, s1, tol, depth + 1, rule, g, out);
    }
}

/// Brute-force G̃: Σ over interface elements of ∫ ln(r/R0) f_m(X_q) dl by
/// adaptive Gauss, each element split at the collocation point's foot when
/// that lies inside it (the log singularity of the self element then sits
/// at a panel end, never at a node). Per element: `(N × M)` per element
/// kept separate for the per-element checks.
fn brute_gtilde(mesh: &Mesh, modes: &BeamModes, r0: f64) -> Vec<Mat<f64>> {
    let rule = Rule::gauss(10);
    let nm = modes.len();
    let ln_r0 = r0.ln();
    mesh.interface
        .clone()
        .map(|j| {
            let e = &mesh.elements[j];
            let h = 0.5 * e.length;
            let mut out = Mat::zeros(mesh.len(), nm);
            for (i, pe) in mesh.elements.iter().enumerate() {
                let p = pe.centre;
                let dx = [p[0] - e.centre[0], p[1] - e.centre[1]];
                let u = dx[0] * e.tangent[0] + dx[1] * e.tangent[1];
                let v = dx[0] * e.normal[0] + dx[1] * e.normal[1];
                // r in element coordinates (no cancellation near p); a node
                // that rounds onto p itself (deep in the graded panels at
                // the self element's singularity) carries a weight ~1e-16ℓ
                // and is dropped.
                let g = |s: f64| {
                    let r2 = (s - u) * (s - u) + v * v;
                    let lnr = if r2 > 0.0 { 0.5 * r2.ln() - ln_r0 } else { 0.0 };
                    let x = e.at(s)[0];
                    (0..nm).map(|m| lnr * modes.value(m, x)).collect::<Vec<_>>()
                };
                let mut acc = vec![0.0; nm];
                // Tolerance 1e-14 per unit length, relative (|G̃| ~ 10).
                if u > -h && u < h {
                    adaptive(-h, u, 1e-14, 0, &rule, &g, &mut acc);
                    adaptive(u, h, 1e-14, 0, &rule, &g, &mut acc);
                } else {
                    adaptive(-h, h, 1e-14, 0, &rule, &g, &mut acc);
                }
                for (m, v) in acc.into_iter().enumerate() {
                    out[(i, m)] = v;
                }
            }
            out
        })
        .collect()
}

fn max_abs(a: &Mat<f64>) -> f64 {
    let mut m: f64 = 0.0;
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            m = m.max(a[(i, j)].abs());
        }
    }
    m
}

#[test]
fn gtilde_exact_matches_brute_force_and_centre_rule_is_what_it_says() {
    // Floating beam of the paper: 15 m, 16 modes.
    let modes = BeamModes::new(15.0, 2000.0, 50.0, 16);
    for surface in SURFACES {
        let mesh = landing_mesh(surface, 8);
        let r0 = mesh.span();
        let exact = gtilde(&mesh, &modes, GtildeRule::Exact, r0);
        let centre = gtilde(&mesh, &modes, GtildeRule::Centre, r0);
        let per_element = brute_gtilde(&mesh, &modes, r0);
        let mut reference = Mat::<f64>::zeros(mesh.len(), modes.len());
        for b in &per_element {
            reference += b;
        }
        let scale = max_abs(&reference);
        // D3: "accurate to ≲1e-10"; tolerance 1e-10 relative to max|G̃|.
        let err = max_abs(&(&exact - &reference)) / scale;
        // Centre rule vs exact: a visible difference (> 1e-6 relative).
        let diff = max_abs(&(&centre - &exact)) / scale;
        eprintln!("G̃ {surface:?}: max |G̃| {scale:.3}, exact vs brute force {err:e}, centre vs exact {diff:e}");
        assert!(err <= 1e-10, "{surface:?}: {err:e}");
        // And what is measured (~2e-15), with margin: 1e-13.
        assert!(err <= 1e-13, "{surface:?}: {err:e}");
        assert!(
            diff > 1e-6,
            "{surface:?}: centre rule differs by only {diff:e}"
        );

        // Per element: a copy of the mesh whose interface is element j
        // alone makes gtilde return that element's contribution.
        let (l, _) = layers(&mesh.elements, r0);
        let mut worst = (0.0f64, 0.0f64);
        for (k, j) in mesh.interface.clone().enumerate() {
            let mut one = mesh.clone();
            one.interface = j..j + 1;
            let ex = gtilde(&one, &modes, GtildeRule::Exact, r0);
            let ce = gtilde(&one, &modes, GtildeRule::Centre, r0);
            let e = &mesh.elements[j];
            for i in 0..mesh.len() {
                for m in 0..modes.len() {
                    // Exact per element vs brute force: relative to max|G̃|
                    // as above.
                    let d = (ex[(i, m)] - per_element[k][(i, m)]).abs() / scale;
                    worst.0 = worst.0.max(d);
                    assert!(
                        d <= 1e-10,
                        "{surface:?} row {i} element {j} mode {m}: {d:e}"
                    );
                    // Centre rule = f_m(c_j) L_ij: the same products in a
                    // different order; tolerance 1e-13 relative to
                    // |f|·(|∫ln r| + ℓ|ln R0|) (the rounding of the R0
                    // shift); measured ~1e-16.
                    let fc = modes.value(m, e.centre[0]);
                    let want = fc * l[(i, j)];
                    let (il, _) = element_integrals(mesh.elements[i].centre, e);
                    let sc = fc.abs().max(1e-300) * (il.abs() + e.length * r0.ln().abs());
                    let c = (ce[(i, m)] - want).abs() / sc;
                    worst.1 = worst.1.max(c);
                    assert!(
                        c <= 1e-13,
                        "{surface:?} centre rule row {i} element {j} mode {m}: {c:e}"
                    );
                }
            }
        }
        eprintln!(
            "  per element: exact vs brute {:e}, centre vs f(c)·L {:e}",
            worst.0, worst.1
        );
    }
}
