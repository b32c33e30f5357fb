//! The 2-D Rankine Green function G = ln r and its integrals over straight
//! constant elements (docs/model.md §5).
//!
//! For an element with centre c, unit tangent t, length ℓ and normal n, and
//! a field point p, put u = (p − c)·t, v = (p − c)·n and ξ = s − u for
//! s ∈ [−ℓ/2, ℓ/2]. Then, in closed form,
//!
//! * `∫ ln r ds = [ξ ln √(ξ² + v²) − ξ]ξ₁^ξ₂ + v θ`,
//! * `∫ ∂(ln r)/∂n_q ds = −θ`,
//!
//! with θ = atan(ξ₂/v) − atan(ξ₁/v) the angle the element subtends at p
//! (signed; 0 when p lies on the element's line, the self element included).

use crate::water::mesh::{Element, Point};

/// Element coordinates of `p` seen from `e`: the ends ξ₁, ξ₂ (m), the
/// normal offset v (m) and the subtended angle θ.
#[inline]
fn seen_from(p: Point, e: &Element) -> (f64, f64, f64, f64) {
    let dx = [p[0] - e.centre[0], p[1] - e.centre[1]];
    let u = dx[0] * e.tangent[0] + dx[1] * e.tangent[1];
    let v = dx[0] * e.normal[0] + dx[1] * e.normal[1];
    let h = 0.5 * e.length;
    let (x1, x2) = (-h - u, h - u);
    // θ by one atan2: atan(a) − atan(b) = atan2(a − b, 1 + ab), scaled by v².
    // On the element's line (to round-off: a point placed on a slanted
    // element picks up v ~ 1e-17) the double layer vanishes.
    let theta = if v.abs() <= 1e-14 * e.length {
        0.0
    } else {
        (v * (x2 - x1)).atan2(v * v + x1 * x2)
    };
    (x1, x2, v, theta)
}

/// Closed-form element integrals `(∫ ln r ds, ∫ ∂ ln r/∂n_q ds)` (m, 1)
/// of the element `e` seen from the point `p`.
#[inline]
pub fn element_integrals(p: Point, e: &Element) -> (f64, f64) {
    let (x1, x2, v, theta) = seen_from(p, e);
    // Squared distances to the element's ends.
    let (r1_sq, r2_sq) = (x1 * x1 + v * v, x2 * x2 + v * v);
    let len = x2 - x1;
    let single = if r1_sq > len * len && r2_sq > len * len {
        // Off the element: [ξ(ln r − 1)] from ξ₁ to ξ₂ written as
        // ℓ(ln r₂ − 1) + ξ₁ ln(r₂/r₁) with r₂² − r₁² = ℓ(ξ₁ + ξ₂): the
        // textbook difference of two nearly equal products loses ~d/ℓ·ε
        // at distance d, which made the far blocks of the fast operator's
        // couplings look full-rank at 1e-11 of their norm.
        len * (0.5 * r2_sq.ln() - 1.0) + x1 * 0.5 * (len * (x1 + x2) / r1_sq).ln_1p()
    } else {
        let prim = |x: f64, r_sq: f64| {
            if x == 0.0 {
                0.0
            } else {
                x * (0.5 * r_sq.ln() - 1.0)
            }
        };
        prim(x2, r2_sq) - prim(x1, r1_sq)
    };
    (single + v * theta, -theta)
}

/// The kernel of the water's boundary integral equation (D11, D13):
/// G = ln(r/R0) on infinitely deep water; over a flat bed at Z = −h, plus
/// the image of the source about the bed, G = ln(r/R0) + ln(r'/(2h)) with
/// r' = |p − q'|, q' = (X_q, −2h − Z_q). The image makes ∂G/∂n = 0 on the
/// bed exactly, so the bed needs no elements; it depends on X only through
/// X_p − X_q, so the free-surface blocks stay Toeplitz. Its length 2h is
/// the distance from the free surface to its image: the image term is
/// ln(1 + O(Z/h, (X/h)²)) and vanishes as h → ∞, so deep water is the limit
/// of finite depth, with R0 (D11) unchanged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kernel {
    /// R0 (m).
    pub length: f64,
    /// h (m), None for infinitely deep water.
    pub depth: Option<f64>,
    ln_r0: f64,
    ln_image: f64,
}

impl Kernel {
    /// ln(r/R0) over water of `depth` (None: infinitely deep).
    pub fn new(length: f64, depth: Option<f64>) -> Kernel {
        Kernel {
            length,
            depth,
            ln_r0: length.ln(),
            ln_image: depth.map_or(0.0, |h| (2.0 * h).ln()),
        }
    }

    /// ln(r/R0) on infinitely deep water (the paper's kernel).
    pub fn deep(length: f64) -> Kernel {
        Kernel::new(length, None)
    }

    /// ln R0.
    pub fn ln_length(&self) -> f64 {
        self.ln_r0
    }

    /// The image of `p` about the bed and ln of the image term's length
    /// (2h), if there is a bed. Since reflection is an isometry,
    /// ln|p − q'| = ln|p' − q|: the image term of an element seen from p is
    /// the element's own integral seen from p'.
    pub fn image(&self, p: Point) -> Option<(Point, f64)> {
        self.depth.map(|h| ([p[0], -2.0 * h - p[1]], self.ln_image))
    }

    /// `(∫ G ds, ∫ ∂G/∂n_q ds)` (m, 1) of element `e` seen from `p`.
    #[inline]
    pub fn integrals(&self, p: Point, e: &Element) -> (f64, f64) {
        let (il, id) = element_integrals(p, e);
        let mut out = (il - e.length * self.ln_r0, id);
        if let Some((q, ln_len)) = self.image(p) {
            let (jl, jd) = element_integrals(q, e);
            out.0 += jl - e.length * ln_len;
            out.1 += jd;
        }
        out
    }
}

impl Kernel {
    /// `∫ ∂G/∂n_q ds` of element `e` seen from `p` alone.
    #[inline]
    pub fn double_layer(&self, p: Point, e: &Element) -> f64 {
        let d = element_double_layer(p, e);
        match self.image(p) {
            Some((q, _)) => d + element_double_layer(q, e),
            None => d,
        }
    }
}

/// The double layer `∫ ∂ ln r/∂n_q ds` alone (see [`element_integrals`]).
#[inline]
pub fn element_double_layer(p: Point, e: &Element) -> f64 {
    -seen_from(p, e).3
}

pub use crate::numerics::quadrature::gauss_legendre;

/// A fixed Gauss rule mapped onto pieces of an element.
#[derive(Debug, Clone)]
pub struct Rule {
    /// Nodes on [−1, 1].
    pub nodes: Vec<f64>,
    /// Weights on [−1, 1].
    pub weights: Vec<f64>,
}

impl Rule {
    /// The n-point Gauss–Legendre rule.
    pub fn gauss(n: usize) -> Rule {
        let (nodes, weights) = gauss_legendre(n);
        Rule { nodes, weights }
    }

    /// `∫_{s0}^{s1} f(s) ds` for a smooth f.
    pub fn integrate(&self, s0: f64, s1: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
        let (m, h) = (0.5 * (s0 + s1), 0.5 * (s1 - s0));
        self.nodes
            .iter()
            .zip(&self.weights)
            .map(|(&x, &w)| w * f(m + h * x))
            .sum::<f64>()
            * h
    }
}

/// Quadrature points `(s, weight · ln r)` on element `e` (s: arc parameter
/// from its centre) for `∫ ln r · g(s) ds` with g smooth and g = O(s − s_p)
/// where the element passes through p. Pieces closer to p than their own
/// length are bisected; the piece that ends at p itself uses s = τ³ to
/// remove the logarithmic singularity. `emit` is called once per point.
pub fn log_weighted_points(p: Point, e: &Element, rule: &Rule, emit: &mut impl FnMut(f64, f64)) {
    let dx = [p[0] - e.centre[0], p[1] - e.centre[1]];
    let u = dx[0] * e.tangent[0] + dx[1] * e.tangent[1];
    let v = dx[0] * e.normal[0] + dx[1] * e.normal[1];
    let h = 0.5 * e.length;
    let on_line = v.abs() <= 1e-14 * e.length;
    if on_line && u > -h && u < h {
        // p on the element: split at p; each half is singular at one end.
        singular_piece(u, -h, v, rule, emit);
        singular_piece(u, h, v, rule, emit);
    } else {
        piece(-h, h, u, v, rule, emit, 0);
    }
}

/// Piece [s0, s1] with p at (u, v) in element coordinates, off the piece.
fn piece(
    s0: f64,
    s1: f64,
    u: f64,
    v: f64,
    rule: &Rule,
    emit: &mut impl FnMut(f64, f64),
    depth: u32,
) {
    let nearest = u.clamp(s0.min(s1), s0.max(s1));
    let dist = (nearest - u).hypot(v);
    let len = (s1 - s0).abs();
    if len > dist && depth < 40 {
        // Split at p's foot point if it is inside, else cut a quarter of the
        // way from the near end: pieces shrink geometrically toward p.
        let mid = if nearest == s0 {
            s0 + 0.25 * (s1 - s0)
        } else if nearest == s1 {
            s1 - 0.25 * (s1 - s0)
        } else {
            nearest
        };
        piece(s0, mid, u, v, rule, emit, depth + 1);
        piece(mid, s1, u, v, rule, emit, depth + 1);
        return;
    }
    let (m, hh) = (0.5 * (s0 + s1), 0.5 * (s1 - s0));
    for (&x, &w) in rule.nodes.iter().zip(&rule.weights) {
        let s = m + hh * x;
        let r2 = (s - u) * (s - u) + v * v;
        emit(s, w * hh * 0.5 * r2.ln());
    }
}

/// Piece from p (at arc position `from`, distance `v` off the line ≈ 0)
/// to `to`, with the substitution s = from + (to − from) τ³, τ ∈ [0, 1].
fn singular_piece(from: f64, to: f64, v: f64, rule: &Rule, emit: &mut impl FnMut(f64, f64)) {
    let d = to - from;
    for (&x, &w) in rule.nodes.iter().zip(&rule.weights) {
        let tau = 0.5 * (x + 1.0);
        let s = from + d * tau * tau * tau;
        let ds = d * 3.0 * tau * tau * 0.5 * w;
        let r2 = (s - from) * (s - from) + v * v;
        let lnr = if r2 > 0.0 { 0.5 * r2.ln() } else { 0.0 };
        emit(s, ds.abs() * lnr);
    }
}
