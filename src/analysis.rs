//! Measuring histories: spectral peaks and extremes, as the validation
//! and the parameter sweeps report them.

use std::f64::consts::PI;

/// Hann-windowed power spectrum of `x(t)` over t ∈ [a, b] (mean removed)
/// on a grid of step `df` Hz over [lo, hi]: (frequencies, power).
pub fn spectrum(
    t: &[f64],
    x: &[f64],
    (a, b): (f64, f64),
    (lo, hi): (f64, f64),
    df: f64,
) -> (Vec<f64>, Vec<f64>) {
    let idx: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= a && t[i] <= b).collect();
    let n = idx.len();
    if n < 3 {
        return (Vec::new(), Vec::new());
    }
    let mean = idx.iter().map(|&i| x[i]).sum::<f64>() / n as f64;
    let t0 = t[idx[0]];
    let samples: Vec<(f64, f64)> = idx
        .iter()
        .enumerate()
        .map(|(k, &i)| {
            let w = 0.5 - 0.5 * (2.0 * PI * k as f64 / (n - 1) as f64).cos();
            (t[i] - t0, w * (x[i] - mean))
        })
        .collect();
    let count = ((hi - lo) / df).floor() as usize + 1;
    let mut freqs = Vec::with_capacity(count);
    let mut power = Vec::with_capacity(count);
    for k in 0..count {
        let f = lo + k as f64 * df;
        let w = 2.0 * PI * f;
        let (mut re, mut im) = (0.0, 0.0);
        for &(tt, y) in &samples {
            let (s, c) = (w * tt).sin_cos();
            re += y * c;
            im -= y * s;
        }
        freqs.push(f);
        power.push(re * re + im * im);
    }
    (freqs, power)
}

/// Frequency (Hz) of the strongest spectral peak of `x(t)` over t ∈ [a, b]
/// within [lo, hi] Hz: Hann window, the windowed DFT scanned on a 0.001 Hz
/// grid (far finer than the 1/(b − a) resolution), the peak refined by a
/// parabola. `None` when the window holds fewer than three samples.
pub fn dominant_frequency(
    t: &[f64],
    x: &[f64],
    window: (f64, f64),
    band: (f64, f64),
) -> Option<f64> {
    let (f, p) = spectrum(t, x, window, band, 0.001);
    let k = (0..p.len()).max_by(|&i, &j| p[i].total_cmp(&p[j]))?;
    if k == 0 || k + 1 == p.len() {
        return Some(f[k]);
    }
    let (y0, y1, y2) = (p[k - 1], p[k], p[k + 1]);
    let d = 0.5 * (y0 - y2) / (y0 - 2.0 * y1 + y2);
    Some(f[k] + d * (f[1] - f[0]))
}
