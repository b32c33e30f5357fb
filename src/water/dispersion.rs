//! Linear wave dispersion over infinitely deep water or a flat bed at
//! depth h: free-surface gravity waves, ω² = g k tanh(kh), and
//! flexural–gravity waves under a floating beam,
//! ω² (m + ρ coth(kh)/k) = D k⁴ + ρ g (docs/model.md, D13). Used by
//! `check` for its wavelengths and critical speeds.

use std::f64::consts::PI;

/// tanh(kh), 1 on infinitely deep water.
fn tanh_kh(k: f64, depth: Option<f64>) -> f64 {
    depth.map_or(1.0, |h| (k * h).tanh())
}

/// The wavenumber k (1/m) of a free-surface wave of frequency `f` (Hz):
/// the root of ω² = g k tanh(kh) (Newton from the deep or shallow guess,
/// whichever is nearer; quadratic convergence, a few steps).
pub fn wavenumber_of_frequency(f: f64, gravity: f64, depth: Option<f64>) -> f64 {
    let w2 = (2.0 * PI * f).powi(2);
    let deep = w2 / gravity;
    let Some(h) = depth else {
        return deep;
    };
    let shallow = (w2 / (gravity * h)).sqrt();
    let mut k = deep.max(shallow);
    for _ in 0..100 {
        let t = (k * h).tanh();
        let r = gravity * k * t - w2;
        let dr = gravity * (t + k * h * (1.0 - t * t));
        let dk = r / dr;
        k -= dk;
        if dk.abs() <= 1e-15 * k {
            break;
        }
    }
    k
}

/// The wavelength (m) of a free-surface wave of frequency `f` (Hz).
pub fn wavelength_of_frequency(f: f64, gravity: f64, depth: Option<f64>) -> f64 {
    match depth {
        // The deep-water closed form, as `check` always printed it.
        None => gravity / (2.0 * PI * f * f),
        Some(_) => 2.0 * PI / wavenumber_of_frequency(f, gravity, depth),
    }
}

/// The period (s) of a free-surface wave of `wavelength` (m).
pub fn period_of_wavelength(wavelength: f64, gravity: f64, depth: Option<f64>) -> f64 {
    if depth.is_none() {
        return (2.0 * PI * wavelength / gravity).sqrt();
    }
    let k = 2.0 * PI / wavelength;
    2.0 * PI / (gravity * k * tanh_kh(k, depth)).sqrt()
}

/// The shallow-water speed √(gh) (m/s), the fastest a free-surface wave
/// travels over depth h; None on infinitely deep water.
pub fn shallow_water_speed(gravity: f64, depth: Option<f64>) -> Option<f64> {
    depth.map(|h| (gravity * h).sqrt())
}

/// The wavelength (m) of the free-surface wave whose phase speed is `c`
/// (m/s): c² = (g/k) tanh(kh). None when there is none: c ≤ 0, or c at
/// or above √(gh) (every wave over depth h is slower).
pub fn wavelength_of_phase_speed(c: f64, gravity: f64, depth: Option<f64>) -> Option<f64> {
    if c <= 0.0 || !c.is_finite() {
        return None;
    }
    let deep = gravity / (c * c);
    let Some(h) = depth else {
        return Some(2.0 * PI * c * c / gravity);
    };
    if c * c >= gravity * h {
        return None;
    }
    // g tanh(kh) − c² k = 0 has one root k > 0 when c² < gh; it is above
    // the deep root g/c² · tanh(…) and below g/c²: bisection in between.
    let (mut lo, mut hi) = (0.0, deep);
    let f = |k: f64| gravity * (k * h).tanh() - c * c * k;
    if f(hi) > 0.0 {
        return Some(2.0 * PI / hi);
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(2.0 * PI / (0.5 * (lo + hi)))
}

/// The floating beam's flexural–gravity waves: bending stiffness D
/// (N m²/m), mass m (kg/m²), water density ρ (kg/m³), g, depth.
#[derive(Debug, Clone, Copy)]
pub struct FlexuralGravity {
    /// D (N m²/m).
    pub bending_stiffness: f64,
    /// m (kg/m²).
    pub mass: f64,
    /// ρ (kg/m³).
    pub density: f64,
    /// g (m/s²).
    pub gravity: f64,
    /// h (m), None for infinitely deep water.
    pub depth: Option<f64>,
}

impl FlexuralGravity {
    /// The waves of a configuration's floating beam over its water.
    pub fn of_deck(c: &crate::config::Config) -> FlexuralGravity {
        // Along X a plate's waves are the beam's with EI = D, m = m_p.
        let (bending_stiffness, mass) = match &c.floating_plate {
            Some(p) => (p.bending_stiffness, p.mass_per_area),
            None => (
                c.floating_beam.bending_stiffness,
                c.floating_beam.mass_per_length,
            ),
        };
        FlexuralGravity {
            bending_stiffness,
            mass,
            density: c.water.density,
            gravity: c.gravity,
            depth: c.water.depth,
        }
    }

    /// The phase speed ω/k (m/s) at wavenumber k (1/m):
    /// c² = (D k⁴ + ρ g) / (m k² + ρ k coth(kh)).
    pub fn phase_speed(&self, k: f64) -> f64 {
        let k_coth = match self.depth {
            Some(h) => k / (k * h).tanh(),
            None => k,
        };
        let num = self.bending_stiffness * k.powi(4) + self.density * self.gravity;
        (num / (self.mass * k * k + self.density * k_coth)).sqrt()
    }

    /// The minimum phase speed (m/s) over all wavenumbers, and the
    /// wavelength (m) where it is reached (infinite when the minimum is
    /// the long-wave limit √(gh)). A load moving slower than it excites no
    /// steady wave. Golden-section search on ln k over 12 decades around
    /// the flexural wavenumber (ρg/D)^¼, refined to 1e-12.
    pub fn minimum_phase_speed(&self) -> (f64, f64) {
        let k0 = (self.density * self.gravity / self.bending_stiffness).powf(0.25);
        let f = |x: f64| self.phase_speed(x.exp());
        // Coarse scan, then golden section in the best bracket.
        let (lo, hi) = (k0.ln() - 14.0, k0.ln() + 14.0);
        let n = 400;
        let xs: Vec<f64> = (0..=n)
            .map(|i| lo + (hi - lo) * i as f64 / n as f64)
            .collect();
        let best = (0..=n)
            .min_by(|&a, &b| f(xs[a]).total_cmp(&f(xs[b])))
            .expect("points");
        if let (0, Some(h)) = (best, self.depth) {
            // Lowest at the longest waves scanned: the infimum is k → 0.
            let c = (self.gravity * h).sqrt();
            return (c.min(f(xs[0])), f64::INFINITY);
        }
        let (mut a, mut b) = (xs[best.saturating_sub(1)], xs[(best + 1).min(n)]);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
        while (b - a).abs() > 1e-12 {
            if f(c) < f(d) {
                b = d;
            } else {
                a = c;
            }
            c = b - g * (b - a);
            d = a + g * (b - a);
        }
        let x = 0.5 * (a + b);
        (f(x), 2.0 * PI / x.exp())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gravity_waves_satisfy_their_dispersion_relation() {
        for h in [None, Some(0.5), Some(20.0)] {
            for f in [0.05, 0.3, 1.0, 4.0] {
                let k = wavenumber_of_frequency(f, 9.81, h);
                let w2 = (2.0 * PI * f).powi(2);
                let got = 9.81 * k * h.map_or(1.0, |h| (k * h).tanh());
                assert!((got / w2 - 1.0).abs() < 1e-12, "{h:?} {f}: {got} vs {w2}");
                let lambda = 2.0 * PI / k;
                let t = period_of_wavelength(lambda, 9.81, h);
                assert!((t * f - 1.0).abs() < 1e-12);
                let c = lambda * f;
                let back = wavelength_of_phase_speed(c, 9.81, h).expect("slower than √(gh)");
                assert!((back / lambda - 1.0).abs() < 1e-9, "{back} vs {lambda}");
            }
        }
        assert_eq!(wavelength_of_phase_speed(5.0, 9.81, Some(2.0)), None);
    }

    #[test]
    fn the_minimum_phase_speed_has_its_limits() {
        // Deep water: against a dense scan of k from 1e-4 to 20 1/m.
        let beam = FlexuralGravity {
            bending_stiffness: 2000.0,
            mass: 20.0,
            density: 1000.0,
            gravity: 9.8,
            depth: None,
        };
        let (c, lambda) = beam.minimum_phase_speed();
        let scan = (1..200_000)
            .map(|i| beam.phase_speed(i as f64 * 1e-4))
            .fold(f64::INFINITY, f64::min);
        assert!((c / scan - 1.0).abs() < 1e-7, "{c} vs {scan}");
        assert!(lambda.is_finite() && lambda > 0.0);
        // Finite depth: dispersion slows the long waves below √(gh) before
        // bending speeds the short ones up, so the minimum lies between.
        for h in [0.5, 5.0] {
            let shallow = FlexuralGravity {
                depth: Some(h),
                ..beam
            };
            let (c, lambda) = shallow.minimum_phase_speed();
            let scan = (1..200_000)
                .map(|i| shallow.phase_speed(i as f64 * 1e-4))
                .fold(f64::INFINITY, f64::min);
            assert!((c / scan - 1.0).abs() < 1e-7, "h = {h}: {c} vs {scan}");
            assert!(c < (9.8 * h).sqrt() && lambda.is_finite(), "h = {h}: {c}");
        }
    }
}
