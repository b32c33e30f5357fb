//! The steady deflection of an infinite floating plate on deep water, or
//! over a flat bed, under a uniform rectangular footprint moving at U along
//! X: the reference a settled moving-load run on the plate is checked
//! against (issue 26 (d)).
//!
//! In the frame moving with the load, a component e^{i(k_x ξ + k_y y)} has
//! frequency U k_x; deep water under it answers with the added mass ρ/|k|
//! per area (ρ coth(|k|h)/|k| over a bed h down), hydrostatics with ρg, so
//! `W(ξ, y) = −(P/4π²) ∫∫ F̂(k) e^{i(k_x ξ + k_y y)} / 𝒟(k) dk`,
//! `𝒟 = D|k|⁴ + ρg − U² k_x² (m + ρ/|k|)`, with F̂ = sinc(k_x s_x/2)
//! sinc(k_y s_y/2) the footprint's transform. Below the least phase speed
//! of flexural–gravity waves (the beam's c_min: along k_x the plate's
//! dispersion is the beam's with EI = D) 𝒟 > 0 everywhere and the integral
//! is regular; at or above it waves radiate and this module refuses. At
//! U = 0 it is [`crate::structure::plate_static`]'s patch integral.

use crate::numerics::quadrature::{composite_gauss, graded_gauss};
use crate::water::steady::FloatingBeam;
use std::f64::consts::PI;

/// An infinite Kirchhoff plate floating on deep water, or over a bed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloatingPlate {
    /// D (N m).
    pub bending_stiffness: f64,
    /// m_p (kg/m²).
    pub mass: f64,
    /// ρ (kg/m³).
    pub density: f64,
    /// g (m/s²).
    pub gravity: f64,
    /// Depth h of a flat bed (m); None: deep water.
    pub depth: Option<f64>,
}

impl FloatingPlate {
    /// c_min (m/s): the least phase speed of flexural–gravity waves, that
    /// of waves along the load's path.
    pub fn least_phase_speed(&self) -> f64 {
        FloatingBeam {
            bending_stiffness: self.bending_stiffness,
            mass: self.mass,
            density: self.density,
            gravity: self.gravity,
            depth: self.depth,
        }
        .least_phase_speed()
    }

    /// ℓ = (D/ρg)^¼ (m).
    pub fn characteristic_length(&self) -> f64 {
        (self.bending_stiffness / (self.density * self.gravity)).powf(0.25)
    }

    /// W (m, positive up) at (ξ, y) from the centre of an `sx` × `sy` (m)
    /// footprint carrying `p` (N, downward) and moving at `u` (m/s) along
    /// X; None at or above c_min.
    ///
    /// Polar coordinates over the first quadrant (𝒟 and F̂ are even in k_x
    /// and k_y, so the integrand is cos(k_x ξ) cos(k_y y) F̂/𝒟): 16-point
    /// Gauss on panels of at most a quarter of κ, at least 0.1/ℓ, and at
    /// most one wave of the sincs and of the cosines, to κ = 400/ℓ +
    /// 40/min(s_x, s_y) (beyond, the integrand falls as κ⁻³ and the sincs':
    /// what is left is of order (ℓκ)⁻² ≈ 6e-6 of W for a point-like
    /// footprint, far less for one of ℓ); 64 panels of 16 points in θ.
    pub fn steady_footprint_deflection(
        &self,
        p: f64,
        sx: f64,
        sy: f64,
        u: f64,
        xi: f64,
        y: f64,
    ) -> Option<f64> {
        if u.abs() >= self.least_phase_speed() {
            return None;
        }
        let (d, m, rho, g) = (
            self.bending_stiffness,
            self.mass,
            self.density,
            self.gravity,
        );
        let ell = self.characteristic_length();
        let kmax = 400.0 / ell + 40.0 / sx.min(sy);
        let wave = 2.0 * PI / sx.max(sy).max(xi.abs()).max(y.abs());
        let (kappa, wk) = graded_gauss(kmax, 0.1 / ell, wave, 16);
        let (theta, wt) = composite_gauss(0.0, 0.5 * PI, 64, 16);
        let sinc = |v: f64| {
            if v.abs() < 1e-8 {
                1.0 - v * v / 6.0
            } else {
                v.sin() / v
            }
        };
        let mut sum = 0.0;
        for (t, w_t) in theta.iter().zip(&wt) {
            let (c, s) = (t.cos(), t.sin());
            for (k, w_k) in kappa.iter().zip(&wk) {
                let (kx, ky) = (k * c, k * s);
                let added = match self.depth {
                    Some(h) => rho / (k * h).tanh() / k,
                    None => rho / k,
                };
                let den = d * k.powi(4) + rho * g - u * u * kx * kx * (m + added);
                let f = sinc(0.5 * kx * sx) * sinc(0.5 * ky * sy);
                sum += w_t * w_k * k * f * (kx * xi).cos() * (ky * y).cos() / den;
            }
        }
        // Four quadrants over 4π², downward load: W < 0.
        Some(-4.0 * p * sum / (4.0 * PI * PI))
    }
}
