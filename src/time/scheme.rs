//! The time scheme as a value (docs/model.md §7): Newmark's rule of the
//! paper (Appendix A) and the generalized-α method of Chung & Hulbert
//! (1993), which differ only in the weights below.
//!
//! Both advance displacement d, velocity v and acceleration a with
//! Newmark's updates for parameters (β, γ):
//!
//! `d₁ = d₀ + Δt v₀ + Δt²((½ − β) a₀ + β a₁)`, `v₁ = v₀ + Δt((1 − γ) a₀ + γ a₁)`,
//!
//! so with a₁…a₁₁ of Appendix A (α → β, δ → γ) `d₁ = a1 v₁ + (d₀ + a2 v₀ +
//! a3 a₀)`, `a₁ = a6 Δd − a7 v₀ − a8 a₀`, `v₁ = a9 Δd − a10 v₀ − a11 a₀`.
//! Generalized-α asks the equation of motion `M a + C v + K d = f` to hold
//! not at t₁ but at the weighted points
//!
//! `M a_{1−α_m} + C v_{1−α_f} + K d_{1−α_f} = f_{1−α_f}`, `x_{1−α} = (1 − α) x₁ + α x₀`.
//!
//! Divided by (1 − α_f), every term not carrying the mass becomes its value
//! at t₁ plus r = α_f/(1 − α_f) times its value at t₀, and the mass term
//! `κ a₁ + μ a₀` with κ = (1 − α_m)/(1 − α_f), μ = α_m/(1 − α_f). Newmark's
//! rule is α_m = α_f = 0: κ = 1, μ = r = 0, and every weight below is then
//! Newmark's own constant, bit for bit.

use crate::config::{Time, TimeSchemeKind};

/// The weights of one time scheme for step Δt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scheme {
    /// Which scheme and, for generalized-α, its ρ∞.
    pub kind: TimeSchemeKind,
    /// Δt (s).
    pub dt: f64,
    /// Newmark's β (the paper's α).
    pub beta: f64,
    /// Newmark's γ (the paper's δ).
    pub gamma: f64,
    /// α_m, the weight of the old acceleration in the inertia term.
    pub alpha_m: f64,
    /// α_f, the weight of the old state in every other term.
    pub alpha_f: f64,
    /// βΔt/γ.
    pub a1: f64,
    /// (1 − β/γ)Δt.
    pub a2: f64,
    /// (½ − β/γ)Δt².
    pub a3: f64,
    /// 1/(γΔt).
    pub a4: f64,
    /// 1 − 1/γ.
    pub a5: f64,
    /// 1/(βΔt²).
    pub a6: f64,
    /// 1/(βΔt).
    pub a7: f64,
    /// 1/(2β) − 1.
    pub a8: f64,
    /// γ/(βΔt).
    pub a9: f64,
    /// γ/β − 1.
    pub a10: f64,
    /// (Δt/2)(γ/β − 2).
    pub a11: f64,
    /// r = α_f/(1 − α_f): the old value's weight beside the new one's 1.
    pub r: f64,
    /// κ a6: the inertia term `(κ a₁ + μ a₀)` is `m6 Δd − m7 v₀ − m8 a₀`.
    pub m6: f64,
    /// κ a7.
    pub m7: f64,
    /// κ a8 − μ.
    pub m8: f64,
    /// κ a4: the water's G Φ̈ term is `w4 Φ̇₁ − w4 Φ̇₀ + w5 Φ̈₀`.
    pub w4: f64,
    /// κ a5 + μ.
    pub w5: f64,
}

impl Scheme {
    /// Newmark's rule with (β, γ) = the paper's (α, δ).
    pub fn newmark(dt: f64, beta: f64, gamma: f64) -> Scheme {
        Scheme::with_alphas(TimeSchemeKind::Newmark, dt, beta, gamma, 0.0, 0.0)
    }

    /// Generalized-α with spectral radius ρ∞ ∈ [0, 1] at ωΔt → ∞ (Chung &
    /// Hulbert 1993, eq. 25): α_m = (2ρ∞ − 1)/(ρ∞ + 1), α_f = ρ∞/(ρ∞ + 1),
    /// γ = ½ − α_m + α_f, β = ¼(1 − α_m + α_f)².
    ///
    /// At ρ∞ = 1, α_m = α_f = ½ and (β, γ) = (¼, ½): the equation then
    /// holds at the step's midpoint, the mean of its two ends. Since the
    /// start satisfies the equation (both initial states of D2 do), the
    /// midpoint equation of each step is the end-point equation, and the
    /// scheme is Newmark's average-acceleration rule exactly; this takes
    /// that member (α_m = α_f = 0) so that ρ∞ = 1 gives Newmark's bits.
    /// [`Scheme::with_alphas`] builds the literal weights.
    pub fn generalized_alpha(dt: f64, rho_infinity: f64) -> Scheme {
        let kind = TimeSchemeKind::GeneralizedAlpha { rho_infinity };
        if rho_infinity == 1.0 {
            return Scheme::with_alphas(kind, dt, 0.25, 0.5, 0.0, 0.0);
        }
        let (am, af) = Scheme::chung_hulbert(rho_infinity);
        let gamma = 0.5 - am + af;
        let beta = 0.25 * (1.0 - am + af) * (1.0 - am + af);
        Scheme::with_alphas(kind, dt, beta, gamma, am, af)
    }

    /// (α_m, α_f) of Chung & Hulbert for ρ∞.
    pub fn chung_hulbert(rho_infinity: f64) -> (f64, f64) {
        let p = rho_infinity;
        ((2.0 * p - 1.0) / (p + 1.0), p / (p + 1.0))
    }

    /// The scheme a (validated) configuration's `time` asks for.
    pub fn from_config(t: &Time) -> Scheme {
        match t.scheme_kind() {
            TimeSchemeKind::Newmark => Scheme::newmark(
                t.step,
                t.newmark_alpha.expect("resolved"),
                t.newmark_delta.expect("resolved"),
            ),
            TimeSchemeKind::GeneralizedAlpha { rho_infinity } => {
                Scheme::generalized_alpha(t.step, rho_infinity)
            }
        }
    }

    /// The weights for any (β, γ, α_m, α_f).
    pub fn with_alphas(
        kind: TimeSchemeKind,
        dt: f64,
        beta: f64,
        gamma: f64,
        alpha_m: f64,
        alpha_f: f64,
    ) -> Scheme {
        let (b, g) = (beta, gamma);
        let kappa = (1.0 - alpha_m) / (1.0 - alpha_f);
        let mu = alpha_m / (1.0 - alpha_f);
        let (a4, a5) = (1.0 / (g * dt), 1.0 - 1.0 / g);
        let (a6, a7, a8) = (1.0 / (b * dt * dt), 1.0 / (b * dt), 1.0 / (2.0 * b) - 1.0);
        Scheme {
            kind,
            dt,
            beta,
            gamma,
            alpha_m,
            alpha_f,
            a1: b * dt / g,
            a2: (1.0 - b / g) * dt,
            a3: (0.5 - b / g) * dt * dt,
            a4,
            a5,
            a6,
            a7,
            a8,
            a9: g / (b * dt),
            a10: g / b - 1.0,
            a11: 0.5 * dt * (g / b - 2.0),
            r: alpha_f / (1.0 - alpha_f),
            m6: kappa * a6,
            m7: kappa * a7,
            m8: kappa * a8 - mu,
            w4: kappa * a4,
            w5: kappa * a5 + mu,
        }
    }

    /// Whether old values enter beside new ones (α_f ≠ 0): the terms that
    /// carry r are skipped otherwise, so Newmark's arithmetic is untouched.
    pub fn weighs_old(&self) -> bool {
        self.r != 0.0
    }

    /// One line for the archive's metadata and `check`.
    pub fn describe(&self) -> String {
        match self.kind {
            TimeSchemeKind::Newmark => format!(
                "newmark (Appendix A, on the structure and on the water; α = {}, δ = {})",
                self.beta, self.gamma
            ),
            TimeSchemeKind::GeneralizedAlpha { rho_infinity } => format!(
                "generalized-alpha (Chung & Hulbert 1993, on the structure and on the water; ρ∞ = {rho_infinity}: α_m = {:.6}, α_f = {:.6}, β = {:.6}, γ = {:.6})",
                self.alpha_m, self.alpha_f, self.beta, self.gamma
            ),
        }
    }

    /// The amplification matrix of one step for the undamped oscillator
    /// ẍ + ω²x = 0, acting on (d, Δt v, Δt² a), for Ω = ωΔt.
    pub fn amplification(&self, omega_dt: f64) -> [[f64; 3]; 3] {
        // Unknowns at t₁ in units of Δt: d₁, V₁ = Δt v₁, A₁ = Δt² a₁.
        // (1 − α_m) A₁ + α_m A₀ + Ω²((1 − α_f) d₁ + α_f d₀) = 0
        // d₁ = d₀ + V₀ + (½ − β) A₀ + β A₁,  V₁ = V₀ + (1 − γ) A₀ + γ A₁.
        let w2 = omega_dt * omega_dt;
        let (am, af, b, g) = (self.alpha_m, self.alpha_f, self.beta, self.gamma);
        // A₁ from the equation with d₁ substituted.
        let den = (1.0 - am) + w2 * (1.0 - af) * b;
        let a_row = [
            -w2 / den,
            -w2 * (1.0 - af) / den,
            -(am + w2 * (1.0 - af) * (0.5 - b)) / den,
        ];
        let d_row = [
            1.0 + b * a_row[0],
            1.0 + b * a_row[1],
            (0.5 - b) + b * a_row[2],
        ];
        let v_row = [g * a_row[0], 1.0 + g * a_row[1], (1.0 - g) + g * a_row[2]];
        [d_row, v_row, a_row]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Spectral radius of a real 3×3 matrix: the largest modulus of its
    /// eigenvalues.
    fn spectral_radius(a: [[f64; 3]; 3]) -> f64 {
        let m = nalgebra::Matrix3::from_fn(|i, j| a[i][j]);
        m.complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
    }

    #[test]
    fn newmark_constants_are_appendix_a() {
        let s = Scheme::newmark(1e-3, 0.25, 0.5);
        assert_eq!(s.a1, 0.25e-3 / 0.5);
        assert_eq!(s.a6, 1.0 / (0.25e-6));
        assert_eq!((s.m6, s.m7, s.m8), (s.a6, s.a7, s.a8));
        assert_eq!((s.w4, s.w5, s.r), (s.a4, s.a5, 0.0));
        assert!(!s.weighs_old());
    }

    #[test]
    fn rho_one_is_newmark_bit_for_bit() {
        let g = Scheme::generalized_alpha(1e-3, 1.0);
        let n = Scheme::newmark(1e-3, 0.25, 0.5);
        assert_eq!(Scheme { kind: n.kind, ..g }, n);
    }

    /// Chung & Hulbert's parameters: second order (γ = ½ − α_m + α_f),
    /// ρ∞ reached at ωΔt → ∞, and ρ ≤ 1 for every ωΔt (unconditional
    /// stability), for ρ∞ from 0 to 1 (ρ∞ = 1: the trapezoid, radius 1).
    /// The literal ρ∞ = 1 weights (α_m = α_f = ½) are left out: their
    /// spurious root −α_f/(1 − α_f) = −1 meets the principal pair at high
    /// ωΔt, a defective triple whose computed radius exceeds 1 by
    /// round-off's cube root.
    #[test]
    fn spectral_radius_is_bounded_and_reaches_rho_infinity() {
        for &p in &[0.0, 0.25, 0.5, 0.8, 0.9, 1.0] {
            let s = Scheme::generalized_alpha(1.0, p);
            assert!((s.gamma - (0.5 - s.alpha_m + s.alpha_f)).abs() < 1e-15);
            let mut worst: f64 = 0.0;
            for k in 0..=400 {
                let w = 10f64.powf(-3.0 + 9.0 * k as f64 / 400.0);
                worst = worst.max(spectral_radius(s.amplification(w)));
            }
            assert!(worst <= 1.0 + 1e-9, "ρ∞ = {p}: max ρ = {worst}");
            let far = spectral_radius(s.amplification(1e6));
            assert!((far - p).abs() < 1e-3, "ρ∞ = {p}: ρ(1e6) = {far}");
        }
    }

    /// One step of the oscillator ẍ + ω²x = 0 (m = 1) from (d, v, a).
    fn step(s: &Scheme, w2: f64, (d, v, a): (f64, f64, f64)) -> (f64, f64, f64) {
        let dt = s.dt;
        let (am, af, b, g) = (s.alpha_m, s.alpha_f, s.beta, s.gamma);
        let pred = d + dt * v + dt * dt * (0.5 - b) * a;
        let a1 = -(am * a + w2 * ((1.0 - af) * pred + af * d))
            / ((1.0 - am) + w2 * (1.0 - af) * b * dt * dt);
        let d1 = pred + dt * dt * b * a1;
        let v1 = v + dt * ((1.0 - g) * a + g * a1);
        (d1, v1, a1)
    }

    /// The energy identity the stepper's `numerical_dissipated` rests on:
    /// with R = a + ω²d the equation's residual at the step's ends,
    /// ΔE = (α_f − ½) Δd ΔR − Δt²(β − γ/2) Δa ((1 − γ) a₀ + γ a₁)
    /// for E = ½v² + ½ω²d² (no forces: their trapezoidal work is 0), to
    /// round-off, step after step; the scheme removes energy (ΔE < 0 on
    /// average) at an unresolved ωΔt.
    #[test]
    fn energy_identity_holds_step_by_step() {
        for &p in &[0.0, 0.5, 0.8] {
            let s = Scheme::generalized_alpha(0.1, p);
            let w2 = 900.0; // ωΔt = 3
            let mut x = (1.0, 0.3, -w2);
            let e = |x: (f64, f64, f64)| 0.5 * x.1 * x.1 + 0.5 * w2 * x.0 * x.0;
            let e0 = e(x);
            for _ in 0..20 {
                let y = step(&s, w2, x);
                let (r0, r1) = (x.2 + w2 * x.0, y.2 + w2 * y.0);
                let abar = (1.0 - s.gamma) * x.2 + s.gamma * y.2;
                let n = (s.alpha_f - 0.5) * (y.0 - x.0) * (r1 - r0)
                    - s.dt * s.dt * (s.beta - 0.5 * s.gamma) * (y.2 - x.2) * abar;
                let de = e(y) - e(x);
                assert!((de - n).abs() <= 1e-11 * e0, "ρ∞ = {p}: ΔE {de} vs {n}");
                x = y;
            }
            assert!(
                e(x) < 0.9 * e0,
                "ρ∞ = {p}: the unresolved mode keeps {}",
                e(x) / e0
            );
        }
    }

    /// The literal ρ∞ = 1 weights (α_m = α_f = ½) and Newmark's rule give
    /// the same oscillation from a start that satisfies the equation, to
    /// round-off: why `generalized_alpha(dt, 1.0)` may take Newmark's.
    #[test]
    fn literal_rho_one_is_newmark_to_round_off() {
        let n = Scheme::newmark(0.01, 0.25, 0.5);
        let h = Scheme::with_alphas(TimeSchemeKind::Newmark, 0.01, 0.25, 0.5, 0.5, 0.5);
        let w2 = 4e4; // ωΔt = 2
        let (mut x, mut y) = ((1.0, 0.5, -w2), (1.0, 0.5, -w2));
        for _ in 0..1000 {
            x = step(&n, w2, x);
            y = step(&h, w2, y);
        }
        assert!(
            (x.0 - y.0).abs() < 1e-11 && (x.1 - y.1).abs() < 1e-9,
            "{x:?} vs {y:?}"
        );
    }

    /// Second order: the oscillator's one-step error against cos/sin falls
    /// 4× (plus the O(Δt³) local error's share) when Δt halves, and the
    /// period error is O(Ω²).
    #[test]
    fn oscillator_converges_at_second_order() {
        let error = |p: f64, n: usize| {
            let s = Scheme::generalized_alpha(1.0, p);
            let omega_dt = 2.0 * std::f64::consts::PI / n as f64; // one period in n steps
            let a = s.amplification(omega_dt);
            let mut x = [1.0, 0.0, -omega_dt * omega_dt];
            for _ in 0..n {
                let y = [0, 1, 2].map(|i| a[i][0] * x[0] + a[i][1] * x[1] + a[i][2] * x[2]);
                x = y;
            }
            (x[0] - 1.0).abs().max((x[1] / omega_dt).abs())
        };
        for &p in &[0.0, 0.5, 0.8] {
            let (e1, e2) = (error(p, 200), error(p, 400));
            let order = (e1 / e2).log2();
            assert!((order - 2.0).abs() < 0.1, "ρ∞ = {p}: order {order}");
        }
    }
}
