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
    let freqs: Vec<f64> = (0..count).map(|k| lo + k as f64 * df).collect();
    if let Some(h) = uniform_step(&samples) {
        let y: Vec<f64> = samples.iter().map(|s| s.1).collect();
        let power = chirp_z(&y, h, lo, df, count)
            .iter()
            .map(|z| z.norm_sqr())
            .collect();
        return (freqs, power);
    }
    // Unevenly sampled: Σ y e^{−iωt} for every ω of the grid: per sample, the phasor steps
    // from one frequency to the next by e^{−i 2π df t} (a complex product
    // instead of a sine and a cosine), re-seeded exactly every RESEED
    // frequencies so that the products' round-off stays ~1e-13.
    const RESEED: usize = 256;
    let (mut re, mut im) = (vec![0.0; count], vec![0.0; count]);
    for &(tt, y) in &samples {
        let (sd, cd) = (2.0 * PI * df * tt).sin_cos();
        let (mut c, mut s) = (0.0, 0.0);
        for k in 0..count {
            if k % RESEED == 0 {
                (s, c) = (2.0 * PI * freqs[k] * tt).sin_cos();
            }
            re[k] += y * c;
            im[k] -= y * s;
            // e^{i(θ + δ)} from e^{iθ} and e^{iδ}.
            (c, s) = (c * cd - s * sd, s * cd + c * sd);
        }
    }
    let power = re.iter().zip(&im).map(|(r, i)| r * r + i * i).collect();
    (freqs, power)
}

/// The samples' step h (s) when they are evenly spaced, t_j = j h to 1e-6
/// of h (the archive's times are steps × Δt rounded to the nanosecond:
/// 2e-7 of a 5 ms step), else `None`.
fn uniform_step(samples: &[(f64, f64)]) -> Option<f64> {
    let n = samples.len();
    let h = samples[n - 1].0 / (n - 1) as f64;
    (h > 0.0
        && samples
            .iter()
            .enumerate()
            .all(|(j, s)| (s.0 - j as f64 * h).abs() <= 1e-6 * h))
    .then_some(h)
}

/// `Σ_j y_j e^{−i2π f_k j h}` on the grid f_k = lo + k df, k < count, by
/// Bluestein's chirp-z transform: with jk = (j² + k² − (k − j)²)/2 the sum
/// is `w_k Σ_j (a_j w_j) conj(w_{k−j})`, w_m = e^{−iπ df h m²} and a_j =
/// y_j e^{−i2π lo j h}, a convolution done by three FFTs of the smallest
/// 5-smooth size ≥ n + count − 1. The same sum as the stepped phasors
/// (`spectrum_matches_the_direct_transform`) in O((n + count) log) instead
/// of O(n · count): the index's read-back of a 60 s §7.2 case spent 85 %
/// of its 3 s on the direct sums.
fn chirp_z(
    y: &[f64],
    h: f64,
    lo: f64,
    df: f64,
    count: usize,
) -> Vec<crate::numerics::toeplitz::Complex> {
    use crate::numerics::toeplitz::{fft_size, Complex, Fft};
    let n = y.len();
    let fft = Fft::new(fft_size(n + count - 1));
    let len = fft.len();
    let mut scratch = vec![Complex::default(); fft.scratch_len()];
    let alpha = df * h;
    // m² is exact in f64 for every m here (< 2⁵³).
    let w = |m: usize| Complex::from_polar(1.0, -PI * alpha * (m as f64) * (m as f64));
    let mut b = vec![Complex::default(); len];
    for (j, (bj, &yj)) in b.iter_mut().zip(y).enumerate() {
        *bj = Complex::from_polar(yj, -2.0 * PI * lo * j as f64 * h) * w(j);
    }
    let mut v = vec![Complex::default(); len];
    for (m, vm) in v.iter_mut().enumerate().take(count) {
        *vm = w(m).conj();
    }
    for m in 1..n {
        v[len - m] = w(m).conj();
    }
    fft.forward(&mut b, &mut scratch);
    fft.forward(&mut v, &mut scratch);
    for (bk, vk) in b.iter_mut().zip(&v) {
        *bk *= vk;
    }
    fft.inverse(&mut b, &mut scratch);
    (0..count).map(|k| w(k) * b[k]).collect()
}

/// A dominant peak must stand this many times above the spectrum's floor
/// (the median power from 0 to the Nyquist frequency outside the peak's
/// main lobe) to be reported. Why 20 (13 dB): for
/// noise alone the periodogram's ordinates are about exponentially
/// distributed, the median is 0.69 of the mean, and an ordinate exceeds
/// 20 × median = 13.9 × mean with probability e^−13.9 ≈ 1e−6, so even over
/// the ~100 independent bins of a band no noise peak passes; a line a few
/// times the noise's amplitude passes by orders of magnitude.
pub const PEAK_TO_FLOOR: f64 = 20.0;

/// The taper every estimate applies.
pub const WINDOW_FUNCTION: &str = "hann";

/// A dominant-frequency estimate with the conditions it was made under:
/// either a frequency, or none and the reason.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpectralPeak {
    /// The dominant frequency (Hz); `None` when there is no clear peak in
    /// the band (see `reason`).
    pub frequency: Option<f64>,
    /// Why there is no frequency.
    pub reason: Option<String>,
    /// The band searched, [lo, hi] (Hz).
    pub band_hz: [f64; 2],
    /// The time window analysed, [from, to] (s).
    pub window_s: [f64; 2],
    /// The taper applied over the window ([`WINDOW_FUNCTION`]).
    pub window_function: String,
    /// Power of the strongest in-band ordinate over the spectrum's median
    /// power (0 to Nyquist, outside the peak's main lobe), when computed.
    pub peak_to_floor: Option<f64>,
}

/// The strongest spectral peak of `x(t)` over t ∈ [a, b] within [lo, hi]
/// Hz: Hann window, the windowed DFT scanned on a 0.001 Hz grid (far finer
/// than the 1/(b − a) resolution), the peak refined by a parabola.
///
/// No frequency (and the reason) when the window holds fewer than three
/// samples, when the strongest ordinate lies on the band's edge (the
/// spectrum rises beyond the band: the dominant peak is outside it, and
/// the edge value is no frequency of the signal), or when the peak is not
/// [`PEAK_TO_FLOOR`] times above the spectrum's median power (0 to the
/// Nyquist frequency, outside the peak's main lobe): noise.
pub fn spectral_peak(t: &[f64], x: &[f64], window: (f64, f64), band: (f64, f64)) -> SpectralPeak {
    let mut out = SpectralPeak {
        frequency: None,
        reason: None,
        band_hz: [band.0, band.1],
        window_s: [window.0, window.1],
        window_function: WINDOW_FUNCTION.to_string(),
        peak_to_floor: None,
    };
    let (f, p) = spectrum(t, x, window, band, 0.001);
    let Some(k) = (0..p.len()).max_by(|&i, &j| p[i].total_cmp(&p[j])) else {
        out.reason = Some("fewer than 3 samples in the window".into());
        return out;
    };
    if k == 0 || k + 1 == p.len() {
        let (edge, side) = if k == 0 {
            (band.0, "lower")
        } else {
            (band.1, "upper")
        };
        out.reason = Some(format!(
            "strongest at the band's {side} edge ({edge} Hz): the spectrum rises beyond the band, the dominant peak is outside it"
        ));
        return out;
    }
    // The floor: the median power over the whole spectrum, 0 to the
    // Nyquist frequency, outside the peak's main lobe (±2/T for a Hann
    // window over T). Over the whole spectrum, not the band: other lines of
    // a deterministic signal leak across a narrow band and would pass for
    // a floor; the spectrum at large is the noise's level.
    let span = window_span(t, window);
    let lobe = 2.0 / span;
    let sampling = span / (count_in(t, window) - 1) as f64;
    let (fa, pa) = spectrum(t, x, window, (0.0, 0.5 / sampling), 0.25 / span);
    let mut floor: Vec<f64> = (0..pa.len())
        .filter(|&i| (fa[i] - f[k]).abs() > lobe)
        .map(|i| pa[i])
        .collect();
    if floor.is_empty() {
        out.reason = Some(format!(
            "the spectrum lies within the peak's main lobe (±{lobe:.3} Hz for a {span:.3} s Hann window): no floor to stand above"
        ));
        return out;
    }
    floor.sort_by(f64::total_cmp);
    let floor = floor[floor.len() / 2];
    let ratio = if floor > 0.0 {
        p[k] / floor
    } else {
        f64::INFINITY
    };
    out.peak_to_floor = ratio.is_finite().then_some(ratio);
    if ratio < PEAK_TO_FLOOR {
        out.reason = Some(format!(
            "no clear peak: the strongest is {ratio:.1} × the spectrum's median power (needs {PEAK_TO_FLOOR})"
        ));
        return out;
    }
    let (y0, y1, y2) = (p[k - 1], p[k], p[k + 1]);
    let d = 0.5 * (y0 - y2) / (y0 - 2.0 * y1 + y2);
    out.frequency = Some(f[k] + d * (f[1] - f[0]));
    out
}

/// Samples within `window`.
fn count_in(t: &[f64], (a, b): (f64, f64)) -> usize {
    t.iter().filter(|&&x| x >= a && x <= b).count()
}

/// The time spanned by the samples within `window` (s).
fn window_span(t: &[f64], (a, b): (f64, f64)) -> f64 {
    let inside = || t.iter().copied().filter(|&x| x >= a && x <= b);
    let lo = inside().fold(f64::INFINITY, f64::min);
    let hi = inside().fold(f64::NEG_INFINITY, f64::max);
    hi - lo
}

/// The frequency of [`spectral_peak`], `None` when it reports none.
pub fn dominant_frequency(
    t: &[f64],
    x: &[f64],
    window: (f64, f64),
    band: (f64, f64),
) -> Option<f64> {
    spectral_peak(t, x, window, band).frequency
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both ways of summing (the chirp-z transform for evenly spaced
    /// samples, the stepped phasors otherwise) give the direct transform's
    /// power to round-off (4000 frequencies, 1001 samples: several
    /// re-seeds of the phasors).
    #[test]
    fn spectrum_matches_the_direct_transform() {
        let even: Vec<f64> = (0..1001).map(|i| i as f64 * 0.005).collect();
        // Uneven: every sample between the ends moved by up to 1e-4 of a
        // step (the ends stay, so that the window keeps every sample).
        let uneven: Vec<f64> = even
            .iter()
            .enumerate()
            .map(|(i, &t)| {
                if i == 0 || i == 1000 {
                    t
                } else {
                    t + 5e-7 * (0.7 * i as f64).sin()
                }
            })
            .collect();
        assert!(uniform_step(&even.iter().map(|&t| (t, 0.0)).collect::<Vec<_>>()).is_some());
        assert!(uniform_step(&uneven.iter().map(|&t| (t, 0.0)).collect::<Vec<_>>()).is_none());
        for t in [even, uneven] {
            matches_the_direct_transform(&t);
        }
    }

    fn matches_the_direct_transform(t: &[f64]) {
        let x: Vec<f64> = t
            .iter()
            .map(|&t| (2.0 * PI * 2.18 * t).sin() + 0.3 * (2.0 * PI * 7.1 * t + 0.4).cos())
            .collect();
        let (f, p) = spectrum(t, &x, (0.0, 5.0), (1.0, 5.0), 0.001);
        let n = t.len();
        let mean = x.iter().sum::<f64>() / n as f64;
        let peak = p.iter().fold(0.0f64, |m, &v| m.max(v));
        for (k, (&fk, &pk)) in f.iter().zip(&p).enumerate().step_by(37) {
            let (mut re, mut im) = (0.0, 0.0);
            for i in 0..n {
                let w = 0.5 - 0.5 * (2.0 * PI * i as f64 / (n - 1) as f64).cos();
                let (s, c) = (2.0 * PI * fk * t[i]).sin_cos();
                re += w * (x[i] - mean) * c;
                im -= w * (x[i] - mean) * s;
            }
            let direct = re * re + im * im;
            assert!((pk - direct).abs() <= 1e-11 * peak, "{k}: {pk} vs {direct}");
        }
    }
}
