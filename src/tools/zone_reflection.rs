//! The absorbing zone's reflection, measured (D12, docs/validation.md §18):
//! the platform forced in rigid heave with the water alone stepped, and the
//! free surface's waves on one side split into the outgoing and the
//! reflected one.

use crate::water::line::{LineWater, WaterError};
use crate::water::mesh::Mesh;
use crate::water::WaterState;
use std::f64::consts::PI;

/// What [`forced_heave`] measured: the free surface's complex amplitude
/// η̂(s) at the forcing frequency on the left side, s the distance out from
/// the beam's end, split into the outgoing (incident on the zone) and the
/// incoming (reflected) deep-water wave.
#[derive(Debug, Clone, PartialEq)]
pub struct Reflection {
    /// ω (rad/s).
    pub omega: f64,
    /// Wavenumber of the best fit (1/m; the discrete dispersion's, near ω²/g).
    pub k: f64,
    /// |outgoing amplitude| (m).
    pub incident: f64,
    /// |incoming amplitude| (m).
    pub reflected: f64,
    /// RMS misfit of the two-wave fit over the window, relative to |incident|.
    pub misfit: f64,
    /// The fit window (m from the beam end).
    pub window: (f64, f64),
}

impl Reflection {
    /// The reflection coefficient |reflected| / |incident|.
    pub fn coefficient(&self) -> f64 {
        self.reflected / self.incident
    }
}

/// Force the platform of `c` in rigid heave W = a sin ωt (ramped in over
/// two periods) with the water alone stepped (the structure prescribed),
/// run for `t_end` s, and separate the waves over `window` (m out from the
/// beam end) from η = −φ̇/g over the last `periods` whole periods.
pub fn forced_heave(
    c: &crate::config::Config,
    omega: f64,
    window: (f64, f64),
    t_end: f64,
    periods: usize,
) -> Result<Reflection, WaterError> {
    let c = crate::plan::resolve(c.clone()).expect("a valid configuration");
    let structure = crate::structure::modal::Structure::new(&c);
    let nm = crate::time::scheme::Scheme::from_config(&c.time);
    let mesh = Mesh::from_config(&c);
    let water = LineWater::new(mesh, structure.floating_beam(), &c, nm)?;
    let mesh = &water.mesh;
    let nf = mesh.free_per_side;
    let beam_end = mesh.elements[nf - 1].end[0];
    let period = 2.0 * PI / omega;
    let dt = c.time.step;
    let steps = (t_end / dt).round() as usize;
    let sample_from = steps.saturating_sub((periods as f64 * period / dt).round() as usize);
    // Window elements (left side, s = beam_end − X).
    let win: Vec<(usize, f64)> = (0..nf)
        .map(|i| (i, beam_end - mesh.elements[i].centre[0]))
        .filter(|&(_, s)| s >= window.0 && s <= window.1)
        .collect();
    let mut state = WaterState::rest(water.len());
    let mut work = water.line_work();
    let mut q_dot = vec![0.0; structure.floating.len()];
    let mut q_dot_old = q_dot.clone();
    let (mut re, mut im) = (vec![0.0; win.len()], vec![0.0; win.len()]);
    let amp = 0.01;
    let ramp_time = 2.0 * period;
    for step in 1..=steps {
        let t = step as f64 * dt;
        // W = ½ Q₁ (heave mode f₁ = ½): Ẇ = a ω cos ωt, smoothly ramped.
        let (r, rd) = if t < ramp_time {
            let x = t / ramp_time;
            (x * x * (3.0 - 2.0 * x), 6.0 * x * (1.0 - x) / ramp_time)
        } else {
            (1.0, 0.0)
        };
        let w_dot = amp * (r * omega * (omega * t).cos() + rd * (omega * t).sin());
        q_dot_old.copy_from_slice(&q_dot);
        q_dot[0] = 2.0 * w_dot;
        water.history(&state, &q_dot_old, t, &mut work);
        water.advance(&mut state, &q_dot, &mut work);
        if step > sample_from {
            let (cs, sn) = ((omega * t).cos(), (omega * t).sin());
            for (k, &(i, _)) in win.iter().enumerate() {
                let eta = -state.phi_dot[i] / c.gravity;
                re[k] += eta * cs;
                im[k] += eta * sn;
            }
        }
    }
    let norm = 2.0 / (steps - sample_from) as f64;
    // η = Re[Â e^{−iωt}], Â = (2/T)∫η e^{iωt} dt.
    let a: Vec<(f64, f64)> = re
        .iter()
        .zip(&im)
        .map(|(&r, &i)| (r * norm, i * norm))
        .collect();
    let s: Vec<f64> = win.iter().map(|&(_, s)| s).collect();
    let k0 = omega * omega / c.gravity;
    // Scan k around ω²/g for the best two-wave least-squares fit.
    let fit = |k: f64| two_wave_fit(&s, &a, k);
    let mut best = (k0, fit(k0));
    let n_scan = 400;
    for j in 0..=n_scan {
        let k = k0 * (0.8 + 0.4 * j as f64 / n_scan as f64);
        let f = fit(k);
        if f.2 < best.1 .2 {
            best = (k, f);
        }
    }
    // Refine by golden section around the best scan point.
    let (mut lo, mut hi) = (best.0 - 0.001 * k0, best.0 + 0.001 * k0);
    for _ in 0..60 {
        let m1 = lo + 0.382 * (hi - lo);
        let m2 = lo + 0.618 * (hi - lo);
        if fit(m1).2 < fit(m2).2 {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    let k = 0.5 * (lo + hi);
    let (inc, refl, res) = fit(k);
    Ok(Reflection {
        omega,
        k,
        incident: inc,
        reflected: refl,
        misfit: res / inc,
        window,
    })
}

/// Least squares of Â(s) = I e^{iks} + R e^{−iks}: (|I|, |R|, RMS misfit).
fn two_wave_fit(s: &[f64], a: &[(f64, f64)], k: f64) -> (f64, f64, f64) {
    // Complex normal equations of the 2-column system.
    type C = (f64, f64);
    let mul = |x: C, y: C| (x.0 * y.0 - x.1 * y.1, x.0 * y.1 + x.1 * y.0);
    let conj = |x: C| (x.0, -x.1);
    let add = |x: C, y: C| (x.0 + y.0, x.1 + y.1);
    let (mut g11, mut g12, mut g22): (f64, C, f64) = (0.0, (0.0, 0.0), 0.0);
    let (mut b1, mut b2): (C, C) = ((0.0, 0.0), (0.0, 0.0));
    for (&x, &y) in s.iter().zip(a) {
        let e1 = ((k * x).cos(), (k * x).sin());
        let e2 = conj(e1);
        g11 += 1.0;
        g22 += 1.0;
        g12 = add(g12, mul(conj(e1), e2));
        b1 = add(b1, mul(conj(e1), y));
        b2 = add(b2, mul(conj(e2), y));
    }
    // [g11 g12; conj(g12) g22] [I; R] = [b1; b2].
    let det = g11 * g22 - (g12.0 * g12.0 + g12.1 * g12.1);
    let i_ = {
        let t = add((g22 * b1.0, g22 * b1.1), mul((-g12.0, -g12.1), b2));
        (t.0 / det, t.1 / det)
    };
    let r_ = {
        let t = add((g11 * b2.0, g11 * b2.1), mul((-g12.0, g12.1), b1));
        (t.0 / det, t.1 / det)
    };
    let mut res = 0.0;
    for (&x, &y) in s.iter().zip(a) {
        let e1 = ((k * x).cos(), (k * x).sin());
        let m = add(mul(i_, e1), mul(r_, conj(e1)));
        res += (y.0 - m.0).powi(2) + (y.1 - m.1).powi(2);
    }
    (
        i_.0.hypot(i_.1),
        r_.0.hypot(r_.1),
        (res / s.len() as f64).sqrt(),
    )
}
