//! The absorbing zone on the truncated free surface (D12, docs/model.md
//! §5): a numerical beach over the outer `length` of each side.
//!
//! On a zone element the free-surface condition φ̈ + g φ_n = 0 becomes
//! `φ̈ + N₁ φ̇ + N₀ φ + g φ_n = 0` with the rates of [`ZoneForm`]:
//! `kinematic` N₁ = ν, N₀ = 0 (η_t = φ_n − ν η); `both` N₁ = 2ν, N₀ = ν²
//! ((∂_t + ν)² φ + g φ_n = 0). With G = L/g on the free-surface columns
//! the boundary equation reads `G (Φ̈ + N₁ Φ̇ + N₀ Φ) + H Φ = G̃ Q̇`; with
//! Newmark's Φ = a1 Φ̇ + v the step matrix becomes `G D + a1 H`, column j of
//! G scaled by `D_j = a4 + N₁_j + a1 N₀_j`, and the history's
//! `w = a4 Φ̇ − a5 Φ̈ + (a4 + N₁) v / a1` (the N₀ terms cancel there):
//! still one product with E G a step (src/water/line.rs, src/water/fast.rs).
//!
//! ν(X) = ν_max s(ξ), ξ ∈ [0, 1] from the zone's inner edge to the far
//! end, taken at each element's centre; the two sides are mirror images,
//! so the zone keeps the operators' mirror blocks.

use crate::config::{AbsorbingZone, ZoneForm, ZoneRamp};
use crate::water::mesh::Mesh;
use std::f64::consts::PI;

/// ν_max / ω_a of the default strength, ω_a = √(2πg/L_a) the frequency of
/// the deep-water wave as long as the zone (measured, docs/validation.md).
pub const DEFAULT_STRENGTH_RATIO: f64 = 0.65;

/// The default ν_max (1/s) for a zone of length `length` (m) under
/// gravity `g`: [`DEFAULT_STRENGTH_RATIO`] × √(2πg/L_a).
pub fn default_strength(length: f64, g: f64) -> f64 {
    DEFAULT_STRENGTH_RATIO * (2.0 * PI * g / length).sqrt()
}

/// The ramp s(ξ).
pub fn ramp(r: ZoneRamp, xi: f64) -> f64 {
    let x = xi.clamp(0.0, 1.0);
    match r {
        ZoneRamp::Quadratic => x * x,
        ZoneRamp::Cubic => x * x * (3.0 - 2.0 * x),
    }
}

/// The zone's rates on every element of a mesh (zero off the zone).
#[derive(Debug, Clone, PartialEq)]
pub struct ZoneRates {
    /// ν on every element (1/s).
    pub nu: Vec<f64>,
    /// N₁ on every element (1/s): the damping of φ̇.
    pub n1: Vec<f64>,
    /// N₀ on every element (1/s²): the spring on φ.
    pub n0: Vec<f64>,
    /// The left side's zone elements (indices from the far end, all with
    /// ν > 0); their mirror images N − 1 − i carry the same rates.
    pub left: Vec<usize>,
}

impl ZoneRates {
    /// The rates of a resolved zone on `mesh`.
    pub fn new(mesh: &Mesh, z: &AbsorbingZone) -> ZoneRates {
        let n = mesh.len();
        let nf = mesh.free_per_side;
        let nu_max = z.strength.expect("a resolved configuration");
        let form = z.form.unwrap_or(ZoneForm::Both);
        let shape = z.ramp.unwrap_or(ZoneRamp::Quadratic);
        let far = mesh.elements[0].start[0];
        let mut r = ZoneRates {
            nu: vec![0.0; n],
            n1: vec![0.0; n],
            n0: vec![0.0; n],
            left: Vec::new(),
        };
        for i in 0..nf {
            let s = mesh.elements[i].centre[0] - far;
            if s >= z.length {
                continue;
            }
            let nu = nu_max * ramp(shape, (z.length - s) / z.length);
            if nu <= 0.0 {
                continue;
            }
            let (n1, n0) = match form {
                ZoneForm::Kinematic => (nu, 0.0),
                ZoneForm::Both => (2.0 * nu, nu * nu),
            };
            for k in [i, n - 1 - i] {
                r.nu[k] = nu;
                r.n1[k] = n1;
                r.n0[k] = n0;
            }
            r.left.push(i);
        }
        r
    }

    /// The extra column scale e_j = N₁_j + a1 N₀_j of the zone's left
    /// elements ([`ZoneRates::left`] order): column j of G in the step
    /// matrix is scaled by a4 + e_j.
    pub fn column_extra(&self, a1: f64) -> Vec<f64> {
        self.left
            .iter()
            .map(|&i| self.n1[i] + a1 * self.n0[i])
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::WettedSurface;

    #[test]
    fn rates_rise_to_the_far_end_and_mirror() {
        let mesh = Mesh::landing(10.0, 0.1, 20, 40, 0.5, WettedSurface::Closed);
        let z = AbsorbingZone {
            length: 5.0,
            strength: Some(2.0),
            form: Some(ZoneForm::Both),
            ramp: Some(ZoneRamp::Cubic),
        };
        let r = ZoneRates::new(&mesh, &z);
        let n = mesh.len();
        assert_eq!(r.left, (0..10).collect::<Vec<_>>());
        for i in 0..n {
            assert_eq!(r.nu[i], r.nu[n - 1 - i]);
        }
        for w in r.left.windows(2) {
            assert!(r.nu[w[0]] > r.nu[w[1]]);
        }
        // Element 0's centre is 0.25 m from the far end: ξ = 0.95.
        let s = 0.95f64 * 0.95 * (3.0 - 1.9);
        assert!((r.nu[0] - 2.0 * s).abs() < 1e-14);
        assert_eq!(r.n1[0], 2.0 * r.nu[0]);
        assert_eq!(r.n0[0], r.nu[0] * r.nu[0]);
        assert!(r.nu[10..n - 10].iter().all(|&v| v == 0.0));
    }
}
