//! The incident wave field, apart from the solver: linear (Airy) waves
//! along ±X over infinitely deep water or a flat bed, one regular wave or
//! the components of a sea spectrum, ramped in from rest
//! (docs/model.md §5, "Incident waves").
//!
//! Component j is η_j = a_j cos(s k_j X − ω_j t + φ_j), s = ±1 the
//! direction, ω_j² = g k_j tanh(k_j h), with the potential
//! φ_j = (a_j g/ω_j) Z_j(z) sin(s k_j X − ω_j t + φ_j),
//! Z_j = cosh(k_j(z + h))/cosh(k_j h) (e^{k_j z} on deep water). The field
//! the water sees is r(t) Σ_j φ_j with the ramp r rising from 0 to 1 over
//! t_r. Every linear functional of it (its values on elements, their
//! normal derivatives, a matrix times those) is a sum of cos ω_j t and
//! sin ω_j t with fixed coefficients: a [`Harmonics`], evaluated per step
//! without allocating.

use crate::config::{SeaSpectrum, Waves, DEFAULT_COMPONENTS, DEFAULT_GAMMA, DEFAULT_SEED};
use crate::water::dispersion::{period_of_wavelength, wavenumber_of_frequency};
use faer::Mat;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use std::f64::consts::PI;

/// An irregular sea's components span [LOW, HIGH] × ω_p: 98.5 % of a
/// Pierson–Moskowitz spectrum's variance (99.0 % of JONSWAP's at γ = 3.3);
/// the truncated spectrum is scaled to hold all of H_s²/16.
pub const SEA_BAND: (f64, f64) = (0.6, 3.0);

/// The wave's period (s): a regular wave's (from its wavelength by the
/// dispersion relation if that is what was given), a sea's peak period.
pub fn period(w: &Waves, gravity: f64, depth: Option<f64>) -> f64 {
    match w {
        Waves::Regular {
            period: Some(t), ..
        } => *t,
        Waves::Regular {
            wavelength: Some(l),
            ..
        } => period_of_wavelength(*l, gravity, depth),
        Waves::Regular { .. } => f64::NAN,
        Waves::Irregular { peak_period, .. } => *peak_period,
    }
}

/// The ramp r(t) = ½(1 − cos πt/t_r) for t < t_r, then 1: zero with its
/// slope at t = 0, so that the field starts from rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ramp {
    /// t_r (s).
    pub time: f64,
}

impl Ramp {
    /// r(t) and ṙ(t).
    #[inline]
    pub fn at(&self, t: f64) -> (f64, f64) {
        if t >= self.time {
            return (1.0, 0.0);
        }
        if t <= 0.0 {
            return (0.0, 0.0);
        }
        let a = PI * t / self.time;
        (0.5 * (1.0 - a.cos()), 0.5 * PI / self.time * a.sin())
    }
}

/// One Airy component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Component {
    /// Amplitude a (m).
    pub amplitude: f64,
    /// Angular frequency ω (rad/s).
    pub omega: f64,
    /// Wavenumber k (1/m).
    pub wavenumber: f64,
    /// Phase φ (rad).
    pub phase: f64,
}

/// The incident field of a configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct IncidentWaves {
    /// The components.
    pub components: Vec<Component>,
    /// +1 towards +X, −1 towards −X.
    pub sign: f64,
    /// Water depth h (m); None: infinitely deep.
    pub depth: Option<f64>,
    /// g (m/s²).
    pub gravity: f64,
    /// The ramp.
    pub ramp: Ramp,
}

/// A spectrum's shape at ω (unnormalised): ω⁻⁵ e^{−5/4 (ω_p/ω)⁴} γ^β,
/// β = exp(−(ω − ω_p)²/(2σ²ω_p²)), σ = 0.07 below the peak, 0.09 above.
pub fn spectrum_shape(omega: f64, omega_p: f64, gamma: f64) -> f64 {
    let sigma = if omega <= omega_p { 0.07 } else { 0.09 };
    let beta = (-(omega - omega_p).powi(2) / (2.0 * sigma * sigma * omega_p * omega_p)).exp();
    omega.powi(-5) * (-1.25 * (omega_p / omega).powi(4)).exp() * gamma.powf(beta)
}

impl IncidentWaves {
    /// The field of `waves` (resolved: its ramp set) on water of `depth`.
    pub fn new(waves: &Waves, gravity: f64, depth: Option<f64>) -> IncidentWaves {
        let components = match waves {
            Waves::Regular {
                amplitude, phase, ..
            } => {
                let t = period(waves, gravity, depth);
                vec![Component {
                    amplitude: *amplitude,
                    omega: 2.0 * PI / t,
                    wavenumber: wavenumber_of_frequency(1.0 / t, gravity, depth),
                    phase: *phase,
                }]
            }
            Waves::Irregular {
                spectrum,
                significant_height,
                peak_period,
                gamma,
                components,
                seed,
                ..
            } => {
                let gamma = match spectrum {
                    SeaSpectrum::Jonswap => gamma.unwrap_or(DEFAULT_GAMMA),
                    SeaSpectrum::PiersonMoskowitz => 1.0,
                };
                sea(
                    *significant_height,
                    *peak_period,
                    gamma,
                    components.unwrap_or(DEFAULT_COMPONENTS),
                    seed.unwrap_or(DEFAULT_SEED),
                    gravity,
                    depth,
                )
            }
        };
        IncidentWaves {
            components,
            sign: waves.heading().sign(),
            depth,
            gravity,
            ramp: Ramp {
                time: waves.ramp().expect("a resolved configuration"),
            },
        }
    }

    /// Z(z) and Z'(z) of a component (1 and k at z = 0).
    fn depth_factor(&self, k: f64, z: f64) -> (f64, f64) {
        match self.depth {
            None => {
                let e = (k * z).exp();
                (e, k * e)
            }
            Some(h) => {
                // cosh(k(z+h))/cosh(kh) and sinh(k(z+h))/cosh(kh) in a form
                // that does not overflow for large kh.
                let (a, b) = (k * (z + h), k * h);
                let (p, m, d) = ((a - b).exp(), (-a - b).exp(), 1.0 + (-2.0 * b).exp());
                ((p + m) / d, k * (p - m) / d)
            }
        }
    }

    /// The ramped potential r(t) Σ φ_j at (x, z) (m²/s).
    pub fn potential(&self, x: f64, z: f64, t: f64) -> f64 {
        let (r, _) = self.ramp.at(t);
        r * self
            .components
            .iter()
            .map(|c| {
                let (zf, _) = self.depth_factor(c.wavenumber, z);
                c.amplitude * self.gravity / c.omega
                    * zf
                    * (self.sign * c.wavenumber * x - c.omega * t + c.phase).sin()
            })
            .sum::<f64>()
    }

    /// The elevation −(1/g) ∂_t(r Σ φ_j) at Z = 0 (m): r(t) Σ η_j once the
    /// ramp is over.
    pub fn elevation(&self, x: f64, t: f64) -> f64 {
        let (r, rd) = self.ramp.at(t);
        self.components
            .iter()
            .map(|c| {
                let th = self.sign * c.wavenumber * x - c.omega * t + c.phase;
                r * c.amplitude * th.cos() - rd * c.amplitude / c.omega * th.sin()
            })
            .sum()
    }

    /// The unramped potential's harmonics at `points` (x, z).
    pub fn potential_harmonics(&self, points: &[[f64; 2]]) -> Harmonics {
        self.harmonics(points.len(), |c, i| {
            let [x, z] = points[i];
            let (zf, _) = self.depth_factor(c.wavenumber, z);
            let a = c.amplitude * self.gravity / c.omega * zf;
            let psi = self.sign * c.wavenumber * x + c.phase;
            // a sin(ψ − ωt) = a sin ψ cos ωt − a cos ψ sin ωt.
            (a * psi.sin(), -a * psi.cos())
        })
    }

    /// The harmonics of n·∇φ at `points` with unit `normals` (m/s).
    pub fn normal_velocity_harmonics(
        &self,
        points: &[[f64; 2]],
        normals: &[[f64; 2]],
    ) -> Harmonics {
        self.harmonics(points.len(), |c, i| {
            let ([x, z], [nx, nz]) = (points[i], normals[i]);
            let (zf, zd) = self.depth_factor(c.wavenumber, z);
            let a = c.amplitude * self.gravity / c.omega;
            let psi = self.sign * c.wavenumber * x + c.phase;
            // ∂x: a Z s k cos(ψ − ωt); ∂z: a Z' sin(ψ − ωt).
            let bx = a * zf * self.sign * c.wavenumber * nx;
            let bz = a * zd * nz;
            (
                bx * psi.cos() + bz * psi.sin(),
                bx * psi.sin() - bz * psi.cos(),
            )
        })
    }

    fn harmonics(&self, len: usize, f: impl Fn(&Component, usize) -> (f64, f64)) -> Harmonics {
        let k = self.components.len();
        let mut columns = Mat::zeros(len, 2 * k);
        for (j, c) in self.components.iter().enumerate() {
            for i in 0..len {
                let (a, b) = f(c, i);
                columns[(i, 2 * j)] = a;
                columns[(i, 2 * j + 1)] = b;
            }
        }
        Harmonics {
            omega: self.components.iter().map(|c| c.omega).collect(),
            ramp: self.ramp,
            columns,
        }
    }
}

/// The components of a sea: n frequencies at the centres of equal bins
/// over [`SEA_BAND`] × ω_p, a_j = √(2 S(ω_j) Δω) with S scaled so that
/// Σ a_j²/2 = H_s²/16, phases uniform on [0, 2π) from a ChaCha8 stream of
/// `seed` (the same on every platform and version of the crate). The sea
/// repeats after 2π/Δω.
fn sea(
    hs: f64,
    tp: f64,
    gamma: f64,
    n: usize,
    seed: u64,
    gravity: f64,
    depth: Option<f64>,
) -> Vec<Component> {
    let wp = 2.0 * PI / tp;
    let (lo, hi) = (SEA_BAND.0 * wp, SEA_BAND.1 * wp);
    let dw = (hi - lo) / n as f64;
    let omegas: Vec<f64> = (0..n).map(|j| lo + (j as f64 + 0.5) * dw).collect();
    let shape: Vec<f64> = omegas
        .iter()
        .map(|&w| spectrum_shape(w, wp, gamma))
        .collect();
    let m0: f64 = shape.iter().sum::<f64>() * dw;
    let scale = hs * hs / 16.0 / m0;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    omegas
        .iter()
        .zip(&shape)
        .map(|(&w, &s)| {
            let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
            Component {
                amplitude: (2.0 * scale * s * dw).sqrt(),
                omega: w,
                wavenumber: wavenumber_of_frequency(w / (2.0 * PI), gravity, depth),
                phase: 2.0 * PI * u,
            }
        })
        .collect()
}

/// A linear functional of the unramped field, component by component:
/// F(t) = Σ_j (c_j cos ω_j t + s_j sin ω_j t), c_j and s_j vectors (columns
/// 2j and 2j + 1). The ramped field is r(t) F(t), its rate ṙF + rḞ.
#[derive(Debug, Clone)]
pub struct Harmonics {
    /// ω_j (rad/s).
    pub omega: Vec<f64>,
    /// The ramp.
    pub ramp: Ramp,
    /// [c_0 s_0 c_1 s_1 …] (len × 2n).
    pub columns: Mat<f64>,
}

impl Harmonics {
    /// Number of values.
    pub fn len(&self) -> usize {
        self.columns.nrows()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The same frequencies and ramp with new columns (a linear map of
    /// these: `columns` = A × self.columns).
    pub fn with_columns(&self, columns: Mat<f64>) -> Harmonics {
        assert_eq!(columns.ncols(), self.columns.ncols());
        Harmonics {
            omega: self.omega.clone(),
            ramp: self.ramp,
            columns,
        }
    }

    /// out += scale · r(t) F(t) (the ramped value).
    pub fn add_value(&self, t: f64, scale: f64, out: &mut [f64]) {
        let (r, _) = self.ramp.at(t);
        if r == 0.0 {
            return;
        }
        self.combine(t, scale * r, 0.0, out);
    }

    /// out = r(t) F(t).
    pub fn value(&self, t: f64, out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        self.add_value(t, 1.0, out);
    }

    /// out += scale · d/dt[r(t) F(t)] = scale (ṙ F + r Ḟ).
    pub fn add_rate(&self, t: f64, scale: f64, out: &mut [f64]) {
        let (r, rd) = self.ramp.at(t);
        if r == 0.0 && rd == 0.0 {
            return;
        }
        self.combine(t, scale * rd, scale * r, out);
    }

    /// out = d/dt[r(t) F(t)].
    pub fn rate(&self, t: f64, out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        self.add_rate(t, 1.0, out);
    }

    /// out += a F(t) + b Ḟ(t).
    fn combine(&self, t: f64, a: f64, b: f64, out: &mut [f64]) {
        debug_assert_eq!(out.len(), self.len());
        for (j, &w) in self.omega.iter().enumerate() {
            let (s, c) = (w * t).sin_cos();
            // c_j (a cos − b ω sin) + s_j (a sin + b ω cos).
            let fc = a * c - b * w * s;
            let fs = a * s + b * w * c;
            let (cc, cs) = (self.columns.col(2 * j), self.columns.col(2 * j + 1));
            for (i, o) in out.iter_mut().enumerate() {
                *o += fc * cc[i] + fs * cs[i];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn regular(depth: Option<f64>) -> IncidentWaves {
        let w: Waves = serde_json::from_str(
            r#"{"kind": "regular", "amplitude": 0.5, "period": 6.0, "phase": 0.3, "ramp": 12.0}"#,
        )
        .unwrap();
        IncidentWaves::new(&w, 9.81, depth)
    }

    /// The field satisfies Laplace's equation, the bed condition and,
    /// after the ramp, the free-surface condition φ_tt + g φ_z = 0 (finite
    /// differences, to their truncation error).
    #[test]
    fn airy_field_satisfies_its_equations() {
        for depth in [None, Some(20.0)] {
            let f = regular(depth);
            let (x, z, t, d) = (3.0, -4.0, 40.0, 1e-3);
            let p = |x: f64, z: f64, t: f64| f.potential(x, z, t);
            let lap = (p(x + d, z, t) - 2.0 * p(x, z, t) + p(x - d, z, t) + p(x, z + d, t)
                - 2.0 * p(x, z, t)
                + p(x, z - d, t))
                / (d * d);
            let scale = p(x, z, t).abs().max(1.0);
            assert!(lap.abs() < 1e-4 * scale, "Laplace {lap} at depth {depth:?}");
            let ptt = (p(x, 0.0, t + d) - 2.0 * p(x, 0.0, t) + p(x, 0.0, t - d)) / (d * d);
            let pz = (p(x, d, t) - p(x, -d, t)) / (2.0 * d);
            assert!(
                (ptt + 9.81 * pz).abs() < 1e-4,
                "free surface at depth {depth:?}"
            );
            if let Some(h) = depth {
                let pzb = (p(x, -h + d, t) - p(x, -h - d, t)) / (2.0 * d);
                assert!(pzb.abs() < 1e-8, "bed {pzb}");
            }
            // η = −φ_t/g at Z = 0 after the ramp: a cos(kx − ωt + φ₀).
            let eta = -(p(x, 0.0, t + d) - p(x, 0.0, t - d)) / (2.0 * d) / 9.81;
            assert!((eta - f.elevation(x, t)).abs() < 1e-6);
            let c = f.components[0];
            let exact = 0.5 * (c.wavenumber * x - c.omega * t + 0.3).cos();
            assert!((f.elevation(x, t) - exact).abs() < 1e-12);
        }
    }

    /// Harmonics reproduce the field and its rate at any time, ramp
    /// included.
    #[test]
    fn harmonics_match_the_field() {
        let f = regular(Some(15.0));
        let pts = [[-10.0, 0.0], [2.0, -1.0], [7.5, -3.0]];
        let h = f.potential_harmonics(&pts);
        let mut v = vec![0.0; 3];
        let mut r = vec![0.0; 3];
        for t in [0.0, 1.0, 7.3, 12.0, 30.0] {
            h.value(t, &mut v);
            h.rate(t, &mut r);
            for (i, p) in pts.iter().enumerate() {
                assert!((v[i] - f.potential(p[0], p[1], t)).abs() < 1e-12);
                let d = 1e-5;
                let fd =
                    (f.potential(p[0], p[1], t + d) - f.potential(p[0], p[1], t - d)) / (2.0 * d);
                assert!((r[i] - fd).abs() < 1e-6, "rate {} vs {fd} at t = {t}", r[i]);
            }
        }
        // n·∇φ against the gradient by differences.
        let normals = [[0.0, 1.0], [1.0, 0.0], [0.6, -0.8]];
        let u = f.normal_velocity_harmonics(&pts, &normals);
        u.value(20.0, &mut v);
        for (i, (p, n)) in pts.iter().zip(&normals).enumerate() {
            let d = 1e-5;
            let gx =
                (f.potential(p[0] + d, p[1], 20.0) - f.potential(p[0] - d, p[1], 20.0)) / (2.0 * d);
            let gz =
                (f.potential(p[0], p[1] + d, 20.0) - f.potential(p[0], p[1] - d, 20.0)) / (2.0 * d);
            assert!((v[i] - (n[0] * gx + n[1] * gz)).abs() < 1e-7);
        }
    }

    /// A sea holds H_s²/16 exactly in its components, the same seed gives
    /// the same phases, and another seed others.
    #[test]
    fn sea_components() {
        let c = sea(1.0, 8.0, 3.3, 100, 7, 9.81, Some(20.0));
        let m0: f64 = c.iter().map(|c| 0.5 * c.amplitude * c.amplitude).sum();
        assert!((4.0 * m0.sqrt() - 1.0).abs() < 1e-12);
        assert_eq!(c, sea(1.0, 8.0, 3.3, 100, 7, 9.81, Some(20.0)));
        let other = sea(1.0, 8.0, 3.3, 100, 8, 9.81, Some(20.0));
        assert!(c.iter().zip(&other).all(|(a, b)| a.phase != b.phase));
        // The largest amplitude sits at the peak frequency's bin.
        let top = c
            .iter()
            .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
            .unwrap();
        let wp = 2.0 * PI / 8.0;
        let dw = (SEA_BAND.1 - SEA_BAND.0) * wp / 100.0;
        assert!((top.omega - wp).abs() <= dw);
    }
}
