//! The sea bed under the plane grid: a flat, impermeable bed at Z = −h
//! (docs/model.md, "The plate's water over a bed").
//!
//! Deep water's single layer S is the Neumann-to-Dirichlet map of the
//! half-space for a normal velocity that vanishes off the grid: φ(p) =
//! ∫∫ φ_n(q)/(2π|p − q|) dS. Over a bed the same map of the layer
//! −h < Z < 0 takes the layer's Neumann function in place of 1/(2πr): the
//! source on Z = 0 mirrored in the bed and again in the surface, images at
//! Z = ±2nh,
//! `G(R) = (1/2π) [1/R + Σ_{n≥1} 2 (1/√(R² + (2nh)²) − 1/(2nh))] + C`.
//! Its symbol over the plane is coth(|k|h)/|k|, the finite-depth map
//! exactly (each image pair adds 2e^{−2nh|k|}/|k|); the subtracted 1/(2nh)
//! only make the sum converge, which shifts G by a constant. So G is again
//! symmetric, translation-invariant and a single kernel: the grid's matrix
//! is block-Toeplitz, its product one FFT product as on deep water.
//!
//! The constant is the price of the depth. Far from a source (R ≫ h) the
//! water of a layer spreads in two dimensions and G is logarithmic,
//! G ≈ (1/2πh) ln(4h e^{−γ}/R), γ Euler's constant: a net normal velocity
//! over the grid raises φ by an amount fixed only up to a constant, as the
//! 2-D water's ln r kernel is (its length R₀, D11). C is chosen as there:
//! `C = (1/2πh) ln(R₀/(4h e^{−γ}))` with R₀ the grid's diagonal, so that
//! far from a source G ≈ (1/2πh) ln(R₀/R) ≥ 0 over the whole grid. As
//! h → ∞, C → 0 and G → 1/(2πR): deep water.
//!
//! The panel integrals are exact term by term, over a rectangle
//! [u₁, u₂] × [v₁, v₂] of offsets at height c = 2nh (ρ = √(u² + v² + c²)):
//! `∫∫ du dv/ρ` is the four-corner sum of
//! `u asinh(v/√(u²+c²)) + v asinh(u/√(v²+c²)) − c atan(uv/(cρ))`. The
//! images are summed to n = N (the terms fall as R²/(2nh)³) and the rest
//! by its integral: with the midpoint value a h² (1/√(R² + (2nh)²) −
//! 1/(2nh)), Σ_{n>N} ≈ ∫_{N+½}^∞, in closed form.

use crate::water::plane::grid::PlaneGrid;
use std::f64::consts::PI;

/// Euler's constant γ.
const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

/// `∫∫ du dv / √(u² + v² + c²)` over `[u1, u2] × [v1, v2]` (m), exact.
pub fn rectangle_image_distance(u1: f64, u2: f64, v1: f64, v2: f64, c: f64) -> f64 {
    let f = |u: f64, v: f64| {
        let rho = (u * u + v * v + c * c).sqrt();
        u * (v / (u * u + c * c).sqrt()).asinh() + v * (u / (v * v + c * c).sqrt()).asinh()
            - c * (u * v / (c * rho)).atan()
    };
    f(u2, v2) - f(u1, v2) - f(u2, v1) + f(u1, v1)
}

/// `Σ_{n>N} f(n)`, f(n) = 1/√(R² + 4h²n²) − 1/(2hn), for R > 0 (m⁻¹), by
/// the midpoint rule's Euler–Maclaurin form `∫_a^∞ f dn + f'(a)/24`,
/// a = N + ½ (the next term, 7f'''/5760, is below 1e-12 of the sum for
/// N ≥ 10R/h). The integral is `(1/2h) [ln(2x) − asinh x]`, x = 2ha/R, in
/// a form without cancellation (ln(2x) − asinh x = −ln(½ + ½√(1 + 1/x²))).
fn tail_sum(r: f64, h: f64, last: usize) -> f64 {
    let a = last as f64 + 0.5;
    let y = (r / (2.0 * h * a)).powi(2);
    let half_excess = 0.5 * y / ((1.0 + y).sqrt() + 1.0);
    let integral = -half_excess.ln_1p() / (2.0 * h);
    let rho = (r * r + 4.0 * h * h * a * a).sqrt();
    let slope = 1.0 / (2.0 * h * a * a) - 4.0 * h * h * a / rho.powi(3);
    integral + slope / 24.0
}

/// The images' constant C (m⁻¹) on a grid of diagonal `r0` over a bed
/// `depth` m down (see the module).
pub fn image_constant(depth: f64, r0: f64) -> f64 {
    (r0 / (4.0 * depth * (-EULER_GAMMA).exp())).ln() / (2.0 * PI * depth)
}

/// The bed's kernel by offset, panel-integrated: `t[di · ny + dj]` =
/// ∫∫_{panel} (G − 1/(2πr)) dS for panels `di`, `dj` apart (m): what the
/// images and C add to deep water's S.
pub fn image_table(grid: &PlaneGrid, depth: f64) -> Vec<f64> {
    let p = grid.panel;
    let area = p * p;
    let (lx, ly) = (grid.nx as f64 * p, grid.ny as f64 * p);
    let r0 = lx.hypot(ly);
    let constant = image_constant(depth, r0) * area;
    // Enough images that the rest is smooth in n: ten times the grid's
    // reach in depths.
    let images = (10.0 * r0 / depth).ceil() as usize + 10;
    let mut t = Vec::with_capacity(grid.len());
    for di in 0..grid.nx {
        for dj in 0..grid.ny {
            let (u, v) = (di as f64 * p, dj as f64 * p);
            let (u1, u2, v1, v2) = (u - 0.5 * p, u + 0.5 * p, v - 0.5 * p, v + 0.5 * p);
            let mut sum = 0.0;
            for n in 1..=images {
                let c = 2.0 * n as f64 * depth;
                sum += rectangle_image_distance(u1, u2, v1, v2, c) - area / c;
            }
            let r = u.hypot(v);
            if r > 0.0 {
                sum += area * tail_sum(r, depth, images);
            }
            t.push(2.0 * sum / (2.0 * PI) + constant);
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::quadrature::composite_gauss;

    #[test]
    fn the_image_panel_integral_is_the_quadrature() {
        let (us, wu) = composite_gauss(0.0, 1.0, 40, 16);
        for &(u1, v1, c) in &[(-0.5, -0.5, 0.3), (2.0, -1.5, 4.0), (10.0, 20.0, 2.0)] {
            let d = rectangle_image_distance(u1, u1 + 1.0, v1, v1 + 1.0, c);
            let mut dq = 0.0;
            for (a, wa) in us.iter().zip(&wu) {
                for (b, wb) in us.iter().zip(&wu) {
                    let (u, v) = (u1 + a, v1 + b);
                    dq += wa * wb / (u * u + v * v + c * c).sqrt();
                }
            }
            // The far panel's four-corner sum cancels to about 1e-13.
            assert!((d - dq).abs() < 1e-12 * dq, "{d} vs {dq}");
        }
    }

    #[test]
    fn the_tail_is_the_sum_it_stands_for() {
        // Σ_{n≥1} (1/√(R² + 4h²n²) − 1/(2hn)) summed far out (to 4e6: what
        // is left is 1e-12 of it) against the terms to N = 10R/h + 10 and
        // the rest in closed form (without its f'/24 term: 3e-9 off).
        let (r, h) = (30.0, 2.0);
        let n0 = (10.0 * r / h) as usize + 10;
        let f = |n: f64| 1.0 / (r * r + 4.0 * h * h * n * n).sqrt() - 1.0 / (2.0 * h * n);
        let direct: f64 = (1..4_000_000).rev().map(|n| f(n as f64)).sum();
        let split: f64 = (1..=n0).rev().map(|n| f(n as f64)).sum::<f64>() + tail_sum(r, h, n0);
        assert!(
            (direct - split).abs() < 1e-9 * direct.abs(),
            "{direct} vs {split}"
        );
        // And the whole is the layer's logarithm, (1/2h)(ln(4h/R) − γ) −
        // 1/(2R), to e^{−πR/h}.
        let log = ((4.0 * h / r).ln() - EULER_GAMMA) / (2.0 * h) - 0.5 / r;
        assert!((direct - log).abs() < 1e-9 * log.abs(), "{direct} vs {log}");
    }

    #[test]
    fn far_from_a_source_the_kernel_is_the_layers_logarithm() {
        // G(R) + 1/(2πR)·(panel) → (1/2πh) ln(R₀/R) for R ≫ h: the image
        // sum alone is (1/2πh)(ln(4h e^{−γ}/R)) − 1/(2πR).
        let grid = PlaneGrid::centred(200, 1, 0.5);
        let h = 1.0;
        let t = image_table(&grid, h);
        let r0 = (100.0f64).hypot(0.5);
        for di in [40usize, 80, 160] {
            let r = di as f64 * 0.5;
            let point = t[di] / 0.25;
            let want = (r0 / r).ln() / (2.0 * PI * h) - 1.0 / (2.0 * PI * r);
            assert!(
                (point - want).abs() < 2e-4 * want.abs(),
                "R = {r}: {point} vs {want}"
            );
        }
    }
}
