//! The steady deflection of an infinite floating beam on deep water (or over
//! a flat bed, `depth`) under
//! a point load moving uniformly (the reference of the moving-load case,
//! docs/validation.md), from its Fourier integral.
//!
//! In the frame ξ = X − U t moving with the load P (N per unit width,
//! downward), a component e^{ik(X − Ut)} has frequency ω = U k; deep water
//! under it answers with the added mass ρ/|k| per unit area, the hydrostatic
//! restoring force is ρ g, so the beam equation
//! `m W_tt + EI W'''' + ρ g W = −ρ φ_t − P δ(ξ)` becomes
//!
//! `W(ξ) = −(P/2π) ∫ e^{ikξ} / D(k) dk`,
//! `D(k) = EI k⁴ + ρ g − U² (m k² + ρ |k|)`.
//!
//! Below the least phase speed of flexural-gravity waves c_min (`D > 0` for
//! every real k) the integral is regular and its solution is the steady
//! one; above it waves radiate and this module refuses. At U = 0 it is the
//! static beam on a Winkler foundation of stiffness ρg:
//! `W = −(P β/2ρg) e^{−β|ξ|}(cos βξ + sin β|ξ|)`, β = (ρg/4EI)^{1/4}.

use crate::water::green::Rule;

/// An infinite Euler–Bernoulli beam floating on deep water.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloatingBeam {
    /// EI (N m² per unit width).
    pub bending_stiffness: f64,
    /// m (kg/m²: mass per length per unit width).
    pub mass: f64,
    /// ρ (kg/m³).
    pub density: f64,
    /// g (m/s²).
    pub gravity: f64,
    /// Water depth h (m); None for infinitely deep water. Over a bed the
    /// added mass ρ/|k| becomes ρ coth(|k|h)/|k| (D13).
    pub depth: Option<f64>,
}

impl FloatingBeam {
    /// β = (ρg/4EI)^{1/4} (1/m), the Winkler decay rate.
    pub fn beta(&self) -> f64 {
        (self.density * self.gravity / (4.0 * self.bending_stiffness)).powf(0.25)
    }

    /// D(k) for load speed `u` (m/s).
    pub fn dispersion(&self, k: f64, u: f64) -> f64 {
        let k = k.abs();
        self.bending_stiffness * k.powi(4) + self.density * self.gravity
            - u * u * (self.mass * k * k + self.density * self.k_coth(k))
    }

    /// |k| coth(|k|h), |k| on deep water; 1/h at k = 0 over a bed.
    fn k_coth(&self, k: f64) -> f64 {
        match self.depth {
            None => k,
            Some(h) if k * h < 1e-8 => 1.0 / h,
            Some(h) => k / (k * h).tanh(),
        }
    }

    /// The least phase speed of flexural-gravity waves c_min (m/s):
    /// min over k > 0 of √((EI k⁴ + ρg)/(m k² + ρk)), by a scan and golden
    /// section on ln k.
    pub fn least_phase_speed(&self) -> f64 {
        let c2 = |lk: f64| {
            let k = lk.exp();
            (self.bending_stiffness * k.powi(4) + self.density * self.gravity)
                / (self.mass * k * k + self.density * self.k_coth(k))
        };
        let b = self.beta().ln();
        let (mut best, mut at) = (f64::INFINITY, b);
        for i in 0..=2000 {
            let lk = b - 10.0 + 20.0 * i as f64 / 2000.0;
            let v = c2(lk);
            if v < best {
                best = v;
                at = lk;
            }
        }
        let (mut lo, mut hi) = (at - 0.01, at + 0.01);
        for _ in 0..100 {
            let m1 = lo + 0.381_966 * (hi - lo);
            let m2 = hi - 0.381_966 * (hi - lo);
            if c2(m1) < c2(m2) {
                hi = m2;
            } else {
                lo = m1;
            }
        }
        c2(0.5 * (lo + hi)).sqrt()
    }

    /// W(ξ) (m, positive up) under a load `p` (N per unit width, downward)
    /// moving at `u` (m/s), ξ from the load (positive ahead): the real
    /// and imaginary parts of −(P/2π)∫ e^{ikξ}/D dk over k < 0 and k > 0
    /// summed separately (so that symmetry is a check, not an assumption).
    /// None at or above c_min. Quadrature: 16-point Gauss on panels of
    /// β/8 up to 400 β, the tail beyond by its leading term
    /// ∫ cos(kξ)/(EI k⁴) (bounded by 1/(3EI K³), below 1e-12 of W here).
    pub fn steady_deflection(&self, p: f64, u: f64, xi: f64) -> Option<(f64, f64)> {
        if u.abs() >= self.least_phase_speed() {
            return None;
        }
        let rule = Rule::gauss(16);
        let beta = self.beta();
        let panel = beta / 8.0;
        let panels = 3200;
        let (mut re, mut im) = (0.0, 0.0);
        for side in [-1.0, 1.0] {
            for j in 0..panels {
                let (a, b) = (j as f64 * panel, (j + 1) as f64 * panel);
                let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
                for (&x, &w) in rule.nodes.iter().zip(&rule.weights) {
                    let k = side * (c + h * x);
                    let d = self.dispersion(k, u);
                    re += w * h * (k * xi).cos() / d;
                    im += w * h * (k * xi).sin() / d;
                }
            }
        }
        let k_max = panels as f64 * panel;
        // Tail: 2∫_K^∞ dk/(EI k⁴) bounds |∫ cos| there.
        let tail = 2.0 / (3.0 * self.bending_stiffness * k_max.powi(3));
        if xi == 0.0 {
            re += tail;
        }
        let s = -p / (2.0 * std::f64::consts::PI);
        Some((s * re, s * im))
    }

    /// The static Winkler deflection (U = 0) in closed form (m, up).
    pub fn winkler(&self, p: f64, xi: f64) -> f64 {
        let b = self.beta();
        let x = xi.abs();
        -p * b / (2.0 * self.density * self.gravity)
            * (-b * x).exp()
            * ((b * x).cos() + (b * x).sin())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn beam() -> FloatingBeam {
        FloatingBeam {
            bending_stiffness: 5e8,
            mass: 500.0,
            density: 1000.0,
            gravity: 9.81,
            depth: None,
        }
    }

    /// U = 0: the Fourier integral is the Winkler closed form to 1e-9 of
    /// the peak at the load and out to 5/β.
    #[test]
    fn static_limit_is_winkler() {
        let b = beam();
        let w0 = b.winkler(196.0, 0.0);
        for xi in [0.0, 3.0, -7.5, 20.0, 60.0, -100.0] {
            let (w, im) = b.steady_deflection(196.0, 0.0, xi).expect("subcritical");
            let exact = b.winkler(196.0, xi);
            assert!((w - exact).abs() < 1e-9 * w0.abs(), "{xi}: {w} vs {exact}");
            assert!(im.abs() < 1e-12 * w0.abs());
        }
    }

    /// Below c_min the steady deflection is symmetric about the load (the
    /// k < 0 and k > 0 halves cancel in the odd part), deeper than the
    /// static one (the speed softens D), and above c_min it is refused.
    #[test]
    fn subcritical_is_symmetric_and_deeper() {
        let b = beam();
        let c = b.least_phase_speed();
        assert!(c > 10.0 && c < 30.0, "c_min {c}");
        for u in [1.0, 0.5 * c] {
            let (w0, _) = b.steady_deflection(196.0, u, 0.0).expect("subcritical");
            assert!(w0 < b.winkler(196.0, 0.0));
            for xi in [5.0, 21.0, 50.0] {
                let (a, ia) = b.steady_deflection(196.0, u, xi).expect("subcritical");
                let (z, iz) = b.steady_deflection(196.0, u, -xi).expect("subcritical");
                assert!((a - z).abs() < 1e-12 * w0.abs(), "{u} {xi}: {a} vs {z}");
                assert!(ia.abs() < 1e-12 * w0.abs() && iz.abs() < 1e-12 * w0.abs());
            }
        }
        assert!(b.steady_deflection(196.0, 1.01 * c, 0.0).is_none());
    }
}
