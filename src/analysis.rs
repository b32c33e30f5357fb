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
    // Σ y e^{−iωt} for every ω of the grid: per sample, the phasor steps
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

    /// The stepped phasors give the direct transform's power to round-off
    /// (4000 frequencies, 1001 samples: several re-seeds).
    #[test]
    fn spectrum_matches_the_direct_transform() {
        let t: Vec<f64> = (0..1001).map(|i| i as f64 * 0.005).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|&t| (2.0 * PI * 2.18 * t).sin() + 0.3 * (2.0 * PI * 7.1 * t + 0.4).cos())
            .collect();
        let (f, p) = spectrum(&t, &x, (0.0, 5.0), (1.0, 5.0), 0.001);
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
