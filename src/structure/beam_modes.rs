//! Dry modes of a uniform free–free Euler–Bernoulli beam (paper eq. 17–19,
//! docs/model.md §3).
//!
//! Coordinates are the beam's own: `x ∈ [−a, a]` with `a` the half length
//! (m). Mode 1 is heave (`f = 1/2`), mode 2 pitch (`f = √3 x / 2a`), modes
//! m ≥ 3 alternate symmetric (odd m) and antisymmetric (even m) elastic
//! shapes. Every mode is normalised so that `∫ f_i f_j dx = (a/2) δ_ij`.
//!
//! The hyperbolic parts are evaluated as ratios (`cosh(μξ)/cosh μ`) in a
//! form that neither overflows nor cancels, so high modes (μ ≈ 98 at
//! m = 64, ≈ 310 at m = 200) are as accurate as low ones.

use std::f64::consts::PI;

/// Tolerance to which the roots μ_m are resolved (absolute, dimensionless).
/// Bisection runs to the floating-point limit; this is the guaranteed bound.
pub const ROOT_TOLERANCE: f64 = 1e-13;

/// The dry free–free modes of one beam.
#[derive(Debug, Clone)]
pub struct BeamModes {
    /// Half length a (m).
    half_length: f64,
    /// μ_m for every mode (0 for the two rigid modes).
    mu: Vec<f64>,
    /// Circular natural frequencies ω_m (rad/s); 0 for the rigid modes.
    omega: Vec<f64>,
}

/// Root μ_m (m ≥ 3) of the free–free frequency equation (eq. 18):
/// `tan μ + tanh μ = 0` for odd m, `tan μ − tanh μ = 0` for even m.
///
/// Solved in the smooth form `sin μ ± cos μ tanh μ = 0` (the equation times
/// `cos μ`), which has exactly one root in `[μ₀ − π/4, μ₀ + π/4]` with
/// `μ₀ = (2m − 3)π/4`; bisection brackets it to the last bit.
pub fn free_free_root(m: usize) -> f64 {
    assert!(m >= 3, "elastic modes start at m = 3");
    let sign = if m % 2 == 1 { 1.0 } else { -1.0 };
    let f = |mu: f64| mu.sin() + sign * mu.cos() * mu.tanh();
    let centre = (2 * m - 3) as f64 * PI / 4.0;
    let (mut lo, mut hi) = (centre - PI / 4.0, centre + PI / 4.0);
    let mut f_lo = f(lo);
    debug_assert!(f_lo * f(hi) < 0.0, "root of mode {m} not bracketed");
    // 2⁻⁶⁰ of a π/2 bracket is below one ulp of μ: the loop ends on ulps.
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let f_mid = f(mid);
        if f_mid == 0.0 {
            return mid;
        }
        if (f_mid < 0.0) == (f_lo < 0.0) {
            lo = mid;
            f_lo = f_mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// `cosh(μξ)/cosh μ` for |ξ| ≤ 1, without overflow.
#[inline]
fn cosh_ratio(mu: f64, xi: f64) -> f64 {
    let ax = xi.abs();
    ((mu * (ax - 1.0)).exp() * (1.0 + (-2.0 * mu * ax).exp())) / (1.0 + (-2.0 * mu).exp())
}

/// `sinh(μξ)/sinh μ` for |ξ| ≤ 1, without overflow.
#[inline]
fn sinh_ratio(mu: f64, xi: f64) -> f64 {
    let ax = xi.abs();
    let r = ((mu * (ax - 1.0)).exp() * (-(-2.0 * mu * ax).exp_m1())) / (-(-2.0 * mu).exp_m1());
    r.copysign(xi)
}

impl BeamModes {
    /// Modes 1..=`count` of a beam of `length` (m), bending stiffness `ei`
    /// (N m²) and mass per length `mass` (kg/m).
    pub fn new(length: f64, ei: f64, mass: f64, count: usize) -> Self {
        let a = 0.5 * length;
        let mu: Vec<f64> = (1..=count)
            .map(|m| if m <= 2 { 0.0 } else { free_free_root(m) })
            .collect();
        // ω² = (μ/a)⁴ EI/m (docs/model.md §3).
        let omega = mu
            .iter()
            .map(|&u| (u / a).powi(2) * (ei / mass).sqrt())
            .collect();
        BeamModes {
            half_length: a,
            mu,
            omega,
        }
    }

    /// Number of modes.
    pub fn len(&self) -> usize {
        self.mu.len()
    }

    /// Whether there are no modes.
    pub fn is_empty(&self) -> bool {
        self.mu.is_empty()
    }

    /// Half length a (m).
    pub fn half_length(&self) -> f64 {
        self.half_length
    }

    /// The roots μ_m (0 for the rigid modes 1, 2).
    pub fn roots(&self) -> &[f64] {
        &self.mu
    }

    /// Circular natural frequencies ω_m (rad/s).
    pub fn omega(&self) -> &[f64] {
        &self.omega
    }

    /// Value of mode `k` (0-based) at `x` (m).
    pub fn value(&self, k: usize, x: f64) -> f64 {
        self.derivative(k, x, 0)
    }

    /// The `order`-th x-derivative (0, 1, 2 or 3) of mode `k` at `x`
    /// (units: m^-order). Exact: the closed forms differentiated, each
    /// written with the same overflow-free ratios as the shape.
    ///
    /// Panics if `order > 3`.
    pub fn derivative(&self, k: usize, x: f64, order: u8) -> f64 {
        let a = self.half_length;
        let xi = x / a;
        assert!(order <= 3, "mode derivatives are of order 0 to 3");
        match (k, order) {
            (0, 0) => 0.5,
            (0, _) => 0.0,
            (1, 0) => 3f64.sqrt() * x / (2.0 * a),
            (1, 1) => 3f64.sqrt() / (2.0 * a),
            (1, _) => 0.0,
            _ => {
                let mu = self.mu[k];
                let s = mu / a;
                let (ux, uu) = (mu * xi, mu);
                if k % 2 == 0 {
                    // Symmetric (odd mode number m = k + 1).
                    match order {
                        0 => 0.5 * (cosh_ratio(mu, xi) + ux.cos() / uu.cos()),
                        1 => 0.5 * s * (sinh_ratio(mu, xi) * uu.tanh() - ux.sin() / uu.cos()),
                        2 => 0.5 * s * s * (cosh_ratio(mu, xi) - ux.cos() / uu.cos()),
                        _ => {
                            0.5 * s * s * s * (sinh_ratio(mu, xi) * uu.tanh() + ux.sin() / uu.cos())
                        }
                    }
                } else {
                    match order {
                        0 => 0.5 * (sinh_ratio(mu, xi) + ux.sin() / uu.sin()),
                        1 => 0.5 * s * (cosh_ratio(mu, xi) / uu.tanh() + ux.cos() / uu.sin()),
                        2 => 0.5 * s * s * (sinh_ratio(mu, xi) - ux.sin() / uu.sin()),
                        _ => {
                            0.5 * s * s * s * (cosh_ratio(mu, xi) / uu.tanh() - ux.cos() / uu.sin())
                        }
                    }
                }
            }
        }
    }

    /// Whether mode `k` is symmetric (even) about the beam's centre: heave
    /// and the odd mode numbers m = k + 1; pitch and the others are odd.
    pub fn is_symmetric(&self, k: usize) -> bool {
        k % 2 == 0
    }

    /// The value and the first three x-derivatives of mode `k` at `x`
    /// (m^-order), bit for bit [`BeamModes::derivative`]'s, with the
    /// transcendental functions evaluated once for all four.
    pub fn derivatives(&self, k: usize, x: f64) -> [f64; 4] {
        let a = self.half_length;
        let xi = x / a;
        match k {
            0 => [0.5, 0.0, 0.0, 0.0],
            1 => [
                3f64.sqrt() * x / (2.0 * a),
                3f64.sqrt() / (2.0 * a),
                0.0,
                0.0,
            ],
            _ => {
                let mu = self.mu[k];
                let s = mu / a;
                let (ux, uu) = (mu * xi, mu);
                if k % 2 == 0 {
                    let (ch, sh) = (cosh_ratio(mu, xi), sinh_ratio(mu, xi) * uu.tanh());
                    let (c, sn) = (ux.cos() / uu.cos(), ux.sin() / uu.cos());
                    [
                        0.5 * (ch + c),
                        0.5 * s * (sh - sn),
                        0.5 * s * s * (ch - c),
                        0.5 * s * s * s * (sh + sn),
                    ]
                } else {
                    let (sh, ch) = (sinh_ratio(mu, xi), cosh_ratio(mu, xi) / uu.tanh());
                    let (sn, c) = (ux.sin() / uu.sin(), ux.cos() / uu.sin());
                    [
                        0.5 * (sh + sn),
                        0.5 * s * (ch + c),
                        0.5 * s * s * (sh - sn),
                        0.5 * s * s * s * (ch - c),
                    ]
                }
            }
        }
    }

    /// Antiderivative F1 of mode `k` (∫ f dx, a fixed constant chosen), m.
    pub fn antiderivative(&self, k: usize, x: f64) -> f64 {
        let a = self.half_length;
        match k {
            0 => 0.5 * x,
            1 => 3f64.sqrt() * x * x / (4.0 * a),
            _ => {
                let mu = self.mu[k];
                let (xi, c) = (x / a, a / mu);
                if k % 2 == 0 {
                    0.5 * c * (sinh_ratio(mu, xi) * mu.tanh() + (mu * xi).sin() / mu.cos())
                } else {
                    0.5 * c * (cosh_ratio(mu, xi) / mu.tanh() - (mu * xi).cos() / mu.sin())
                }
            }
        }
    }

    /// Second antiderivative F2 of mode `k` (F2' = F1), m².
    pub fn second_antiderivative(&self, k: usize, x: f64) -> f64 {
        let a = self.half_length;
        match k {
            0 => 0.25 * x * x,
            1 => 3f64.sqrt() * x * x * x / (12.0 * a),
            _ => {
                let mu = self.mu[k];
                let (xi, c) = (x / a, a / mu);
                if k % 2 == 0 {
                    0.5 * c * c * (cosh_ratio(mu, xi) - (mu * xi).cos() / mu.cos())
                } else {
                    0.5 * c * c * (sinh_ratio(mu, xi) - (mu * xi).sin() / mu.sin())
                }
            }
        }
    }

    /// `∫_{x0}^{x1} f_k dx` (m), exact.
    pub fn integral(&self, k: usize, x0: f64, x1: f64) -> f64 {
        self.antiderivative(k, x1) - self.antiderivative(k, x0)
    }

    /// `∫_{x0}^{x1} x f_k dx` (m²), exact (by parts).
    pub fn first_moment(&self, k: usize, x0: f64, x1: f64) -> f64 {
        (x1 * self.antiderivative(k, x1) - self.second_antiderivative(k, x1))
            - (x0 * self.antiderivative(k, x0) - self.second_antiderivative(k, x0))
    }

    /// All mode values at `x` into `out` (length = number of modes).
    pub fn values_into(&self, x: f64, out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate() {
            *o = self.value(k, x);
        }
    }

    /// All mode slopes at `x` into `out` (1/m · m = dimensionless per m).
    pub fn slopes_into(&self, x: f64, out: &mut [f64]) {
        self.derivatives_into(x, 1, out);
    }

    /// The `order`-th derivative of every mode at `x` into `out` (m^-order):
    /// order 2 gives the curvatures (M = EI Σ f″ q), order 3 the shear
    /// shapes (V = EI Σ f‴ q).
    pub fn derivatives_into(&self, x: f64, order: u8, out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate() {
            *o = self.derivative(k, x, order);
        }
    }
}
