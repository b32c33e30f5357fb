//! The water's instantaneous answer to the plate's acceleration while the
//! free surface is at rest (φ = 0 there, the consistent start of D2 in
//! 3-D): the potential on the footprint, and the impulsive added mass.
//!
//! With P the footprint's panels and F the free surface's, φ = S φ_n
//! splits into `φ_P = S_PP v + S_PF σ`, `0 = φ_F = S_FP v + S_FF σ`: the
//! free surface's normal velocity σ answers the plate's v so that φ stays 0
//! there. S_FF is a principal block of a positive definite matrix, so it
//! is positive definite too, and conjugate gradients over the FFT product
//! solve for σ without forming it.

use crate::numerics::cg::conjugate_gradient;
use crate::water::plane::single_layer::FastSingleLayer;
use nalgebra::DMatrix;

/// Relative residual the free surface's σ is solved to.
pub const TOLERANCE: f64 = 1e-12;

/// φ on every panel (0 on the free surface, m²/s) for the normal velocity
/// `v` (m/s) on the footprint's panels (`wetted[i]`; entries of `v` off it
/// are ignored), the free surface held at φ = 0. `Err` carries the
/// residual CG reached if it did not converge in 10 000 iterations.
pub fn footprint_potential(
    s: &FastSingleLayer,
    wetted: &[bool],
    v: &[f64],
) -> Result<Vec<f64>, f64> {
    let n = wetted.len();
    let free: Vec<usize> = (0..n).filter(|&i| !wetted[i]).collect();
    let mut scratch = s.scratch();
    let mut full = vec![0.0; n];
    let mut out = vec![0.0; n];
    // −S_FP v.
    for i in 0..n {
        full[i] = if wetted[i] { v[i] } else { 0.0 };
    }
    s.apply(&full, &mut out, &mut scratch);
    let rhs: Vec<f64> = free.iter().map(|&i| -out[i]).collect();
    let mut sigma = vec![0.0; free.len()];
    conjugate_gradient(
        |x, y| {
            full.iter_mut().for_each(|f| *f = 0.0);
            for (k, &i) in free.iter().enumerate() {
                full[i] = x[k];
            }
            s.apply(&full, &mut out, &mut scratch);
            for (k, &i) in free.iter().enumerate() {
                y[k] = out[i];
            }
        },
        &rhs,
        &mut sigma,
        TOLERANCE,
        10_000,
    )?;
    // φ = S (v on P, σ on F), exactly 0 on F up to the solve's residual:
    // set there to 0.
    for i in 0..n {
        full[i] = if wetted[i] { v[i] } else { 0.0 };
    }
    for (k, &i) in free.iter().enumerate() {
        full[i] = sigma[k];
    }
    s.apply(&full, &mut out, &mut scratch);
    for i in 0..n {
        if !wetted[i] {
            out[i] = 0.0;
        }
    }
    Ok(out)
}

/// The impulsive added mass `A_mn = ρ h² Σ_i Φ_m(c_i) φ⁽ⁿ⁾_i` (kg) of the
/// modes whose values at the panel centres are `shapes[m][i]`, φ⁽ⁿ⁾ the
/// footprint potential of v = Φ_n, over panels of side `panel` (m) in water
/// of `density` (kg/m³). Symmetric up to the solve's tolerance.
pub fn impulsive_added_mass(
    s: &FastSingleLayer,
    wetted: &[bool],
    shapes: &[Vec<f64>],
    panel: f64,
    density: f64,
) -> Result<DMatrix<f64>, f64> {
    let m = shapes.len();
    let mut a = DMatrix::zeros(m, m);
    for (col, shape) in shapes.iter().enumerate() {
        let phi = footprint_potential(s, wetted, shape)?;
        for (row, other) in shapes.iter().enumerate() {
            let sum: f64 = (0..wetted.len())
                .filter(|&i| wetted[i])
                .map(|i| other[i] * phi[i])
                .sum();
            a[(row, col)] = density * panel * panel * sum;
        }
    }
    Ok(a)
}
