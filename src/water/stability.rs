//! Whether a truncated free surface is stable with a given kernel length
//! (D11) and absorbing zone (D12): the growth rate of its fastest mode with
//! the beam held fixed.

use crate::numerics::linalg::Lu;
use crate::water::bem::MirrorLayers;
use crate::water::green::Kernel;
use crate::water::mesh::Mesh;
use crate::water::zone::ZoneRates;
use faer::Mat;

/// Growth rate σ (1/s) of the fastest-growing free-surface mode with the
/// beam held fixed (D11): the largest Re s over the eigenvalues λ of
/// `Φ̈_F = −K_F Φ_F` (from `G Φ̈ + H Φ = 0` with Φ on the structure
/// eliminated), s = √(−λ). Physical modes have λ ≈ g k > 0 and σ = 0; a
/// truncated surface with an unsuitable kernel length has λ < 0.
pub fn free_surface_growth_rate(mesh: &Mesh, gravity: f64, r0: f64) -> f64 {
    free_surface_growth_rate_with(mesh, gravity, r0, None)
}

/// [`free_surface_growth_rate`] with the absorbing zone's rates (D12):
/// `Φ̈ + N₁ Φ̇ + (K_F + N₀) Φ = 0`, the largest Re s of the companion
/// matrix [[0, I], [−(K_F + N₀), −N₁]] (2N_f square per block); 0 when
/// every mode decays or oscillates (values within 1e-9 of the largest |s|
/// of zero count as zero: round-off of the eigen-solver).
pub fn free_surface_growth_rate_with(
    mesh: &Mesh,
    gravity: f64,
    r0: f64,
    zone: Option<&ZoneRates>,
) -> f64 {
    free_surface_growth_rate_in(mesh, gravity, &Kernel::deep(r0), zone)
}

/// [`free_surface_growth_rate_with`] for any kernel (over a bed: with its
/// image).
pub fn free_surface_growth_rate_in(
    mesh: &Mesh,
    gravity: f64,
    kernel: &Kernel,
    zone: Option<&ZoneRates>,
) -> f64 {
    let nf = mesh.free_per_side;
    let layers = MirrorLayers::with_kernel(mesh, kernel);
    let block = |single: &Mat<f64>, double: &Mat<f64>| -> f64 {
        let m = single.nrows();
        let a = Mat::from_fn(m, m, |i, j| {
            if j < nf {
                single[(i, j)] / gravity
            } else {
                double[(i, j)]
            }
        });
        let h_free = Mat::from_fn(m, nf, |i, j| double[(i, j)]);
        let Some(lu) = Lu::new(a) else {
            return f64::INFINITY;
        };
        let x = lu.solve(h_free.as_ref());
        let Some(z) = zone else {
            let k = Mat::from_fn(nf, nf, |i, j| x[(i, j)]);
            let Ok(lambda) = k.eigenvalues() else {
                return f64::INFINITY;
            };
            return lambda
                .iter()
                .map(|l| {
                    // Re √(−λ), principal branch.
                    let (re, im) = (-l.re, -l.im);
                    let r = re.hypot(im);
                    (0.5 * (r + re)).max(0.0).sqrt()
                })
                .fold(0.0, f64::max);
        };
        let companion = Mat::from_fn(2 * nf, 2 * nf, |i, j| match (i < nf, j < nf) {
            (true, true) => 0.0,
            (true, false) => f64::from(u8::from(j - nf == i)),
            (false, true) => {
                let (r, c) = (i - nf, j);
                -x[(r, c)] - if r == c { z.n0[r] } else { 0.0 }
            }
            (false, false) => {
                let (r, c) = (i - nf, j - nf);
                if r == c {
                    -z.n1[r]
                } else {
                    0.0
                }
            }
        });
        let Ok(s) = companion.eigenvalues() else {
            return f64::INFINITY;
        };
        let scale = s.iter().map(|v| v.re.hypot(v.im)).fold(0.0, f64::max);
        let top = s.iter().map(|v| v.re).fold(f64::NEG_INFINITY, f64::max);
        if top <= 1e-9 * scale {
            0.0
        } else {
            top
        }
    };
    let (s, a) = rayon::join(
        || block(&layers.single_sym, &layers.double_sym),
        || block(&layers.single_anti, &layers.double_anti),
    );
    s.max(a)
}
