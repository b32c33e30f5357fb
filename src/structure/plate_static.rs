//! Closed forms and integrals for an infinite Kirchhoff plate on a Winkler
//! foundation (the static limit of a floating plate: the foundation is
//! ρg): the references the plate modes are checked against
//! (docs/validation.md §24).
//!
//! With `D` the bending stiffness (N m) and `k` the foundation's stiffness
//! (N/m³), the deflection under a pressure p(x, y) is
//! `w(x, y) = (1/4π²) ∫∫ p̂(κ) e^{iκ·r} / (D|κ|⁴ + k) dκ`,
//! with ℓ = (D/k)^¼ the characteristic length.

use crate::numerics::quadrature::{composite_gauss, graded_gauss};
use std::f64::consts::PI;

/// Hertz's deflection under a point load `p` (N): `P / (8 √(D k))` (m).
pub fn point_load_deflection(p: f64, d: f64, k: f64) -> f64 {
    p / (8.0 * (d * k).sqrt())
}

/// The deflection (m) at the centre of a uniform pressure patch of
/// `sx` × `sy` (m) carrying the total load `p` (N): the Fourier integral
/// with the patch's transform `P sinc(κx sx/2) sinc(κy sy/2)`, in polar
/// coordinates (κ, θ) over the first quadrant (the integrand is even in κx
/// and κy).
///
/// κ runs to 400/ℓ + 400/min(sx, sy): the integrand falls as κ⁻³ beyond
/// 1/ℓ and faster beyond the sincs' 2/s, so what is left out is below
/// 1e-6 of the whole. The panels of the 16-point Gauss rule are at most a
/// quarter of the distance from 0 (the denominator's scale, geometric),
/// at least 0.1/ℓ, and at most 2π/max(sx, sy) (one wave of the sincs).
pub fn patch_centre_deflection(p: f64, sx: f64, sy: f64, d: f64, k: f64) -> f64 {
    let ell = (d / k).powf(0.25);
    let kmax = 400.0 / ell + 400.0 / sx.min(sy);
    let wave = 2.0 * PI / sx.max(sy);
    let (kappa, wk) = graded_gauss(kmax, 0.1 / ell, wave, 16);
    let (theta, wt) = composite_gauss(0.0, 0.5 * PI, 32, 16);
    let sinc = |u: f64| {
        if u.abs() < 1e-8 {
            1.0 - u * u / 6.0
        } else {
            u.sin() / u
        }
    };
    let mut sum = 0.0;
    for (t, w_t) in theta.iter().zip(&wt) {
        let (c, s) = (t.cos(), t.sin());
        for (kk, w_k) in kappa.iter().zip(&wk) {
            let transform = sinc(0.5 * kk * c * sx) * sinc(0.5 * kk * s * sy);
            sum += w_t * w_k * kk * transform / (d * kk.powi(4) + k);
        }
    }
    // Four quadrants over 4π².
    4.0 * p * sum / (4.0 * PI * PI)
}
