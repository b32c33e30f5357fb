//! Shared helpers of the integration tests: running a configuration and
//! measuring what the histories show.
#![allow(dead_code)]

use landing_fsi::observe::{Frame, History, Observer};
use landing_fsi::{Config, Model, RunEnd, Simulation};
use std::sync::atomic::AtomicBool;

/// Run `config` to its end, keeping the headline histories.
pub fn run(config: &Config) -> (Model, History) {
    let model = Model::new(config).expect("valid model");
    let mut history = History::default();
    let end = Simulation::new(&model)
        .run(&mut history, &AtomicBool::new(false))
        .expect("observer never fails");
    assert!(matches!(end, RunEnd::Completed { .. }), "run ended {end}");
    (model, history)
}

/// Run `config` and hand every frame to `f`.
pub fn run_with(config: &Config, f: impl FnMut(&Frame<'_>) + Send) -> Model {
    struct Call<F>(F);
    impl<F: FnMut(&Frame<'_>) + Send> Observer for Call<F> {
        fn observe(&mut self, frame: &Frame<'_>) -> anyhow::Result<()> {
            (self.0)(frame);
            Ok(())
        }
    }
    let model = Model::new(config).expect("valid model");
    let end = Simulation::new(&model)
        .run(&mut Call(f), &AtomicBool::new(false))
        .expect("observer never fails");
    assert!(matches!(end, RunEnd::Completed { .. }), "run ended {end}");
    model
}

/// The aircraft parked at `x` from touchdown: no roll, no sink rate.
pub fn parked(mut c: Config, x: f64) -> Config {
    c.touchdown.x = x;
    c.touchdown.vx = 0.0;
    c.touchdown.ax = 0.0;
    c.touchdown.vz = 0.0;
    c
}

/// Index and time of the extreme (max if `largest`) of `x` over t ∈ [a, b].
pub fn extreme_in(t: &[f64], x: &[f64], a: f64, b: f64, largest: bool) -> (usize, f64) {
    let mut best: Option<usize> = None;
    for i in 0..t.len() {
        if t[i] < a || t[i] > b {
            continue;
        }
        match best {
            None => best = Some(i),
            Some(j) if (largest && x[i] > x[j]) || (!largest && x[i] < x[j]) => best = Some(i),
            _ => {}
        }
    }
    let i = best.expect("window holds samples");
    (i, t[i])
}

/// Frequency (Hz) of the strongest spectral peak of `x` sampled at `dt`
/// over t ∈ [a, b] within the band [lo, hi] Hz: the mean is removed, a
/// Hann window applied, the windowed DFT scanned on a 0.001 Hz grid (the
/// zero-padded spectrum), the peak refined by a parabola. The grid is far
/// finer than the 1/(b − a) resolution, so the result is the spectral peak
/// itself, not a bin.
pub fn dominant_frequency(t: &[f64], x: &[f64], a: f64, b: f64, lo: f64, hi: f64) -> f64 {
    let (f, p) = spectrum(t, x, a, b, lo, hi, 0.001);
    let k = (0..p.len())
        .max_by(|&i, &j| p[i].total_cmp(&p[j]))
        .expect("band");
    if k == 0 || k + 1 == p.len() {
        return f[k];
    }
    let (y0, y1, y2) = (p[k - 1], p[k], p[k + 1]);
    let d = 0.5 * (y0 - y2) / (y0 - 2.0 * y1 + y2);
    f[k] + d * (f[1] - f[0])
}

/// Hann-windowed power spectrum of x over t ∈ [a, b] on a grid of step
/// `df` Hz in [lo, hi]: (frequencies, power).
pub fn spectrum(
    t: &[f64],
    x: &[f64],
    a: f64,
    b: f64,
    lo: f64,
    hi: f64,
    df: f64,
) -> (Vec<f64>, Vec<f64>) {
    let idx: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= a && t[i] <= b).collect();
    let n = idx.len();
    let mean = idx.iter().map(|&i| x[i]).sum::<f64>() / n as f64;
    let t0 = t[idx[0]];
    let samples: Vec<(f64, f64)> = idx
        .iter()
        .enumerate()
        .map(|(k, &i)| {
            let w = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / (n - 1) as f64).cos();
            (t[i] - t0, w * (x[i] - mean))
        })
        .collect();
    let mut freqs = Vec::new();
    let mut power = Vec::new();
    let mut f = lo;
    while f <= hi + 1e-12 {
        let w = 2.0 * std::f64::consts::PI * f;
        let (mut re, mut im) = (0.0, 0.0);
        for &(tt, y) in &samples {
            re += y * (w * tt).cos();
            im -= y * (w * tt).sin();
        }
        freqs.push(f);
        power.push(re * re + im * im);
        f += df;
    }
    (freqs, power)
}

/// Mean of `x` over t ∈ [a, b].
pub fn mean_in(t: &[f64], x: &[f64], a: f64, b: f64) -> f64 {
    let v: Vec<f64> = (0..t.len())
        .filter(|&i| t[i] >= a && t[i] <= b)
        .map(|i| x[i])
        .collect();
    v.iter().sum::<f64>() / v.len() as f64
}

/// Value of a history series at time `t` (nearest sample).
pub fn at(t: &[f64], x: &[f64], time: f64) -> f64 {
    let i = (0..t.len())
        .min_by(|&i, &j| (t[i] - time).abs().total_cmp(&(t[j] - time).abs()))
        .expect("samples");
    x[i]
}
