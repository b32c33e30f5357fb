//! Gauss–Legendre quadrature: the rule on [−1, 1] and its composite form
//! on an interval, for the smooth integrals of mode shapes and kernels.

/// Nodes and weights of n-point Gauss–Legendre quadrature on [−1, 1],
/// by Newton's iteration on P_n from Tricomi's initial guesses (converges
/// to round-off in a few steps for every n used here).
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    let nf = n as f64;
    for i in 0..n.div_ceil(2) {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            // P_n(z) and P_n'(z) by the three-term recurrence.
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * z * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 1 { z } else { p1 };
            let pm = if n == 1 { 1.0 } else { p0 };
            dp = nf * (z * pn - pm) / (z * z - 1.0);
            let dz = pn / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = -z;
        x[n - 1 - i] = z;
        let wi = 2.0 / ((1.0 - z * z) * dp * dp);
        w[i] = wi;
        w[n - 1 - i] = wi;
    }
    (x, w)
}

/// Nodes and weights of the composite `points`-point Gauss–Legendre rule
/// on `[x0, x1]` split into `panels` equal panels (weights sum to x1 − x0).
pub fn composite_gauss(x0: f64, x1: f64, panels: usize, points: usize) -> (Vec<f64>, Vec<f64>) {
    let (t, w) = gauss_legendre(points);
    let h = (x1 - x0) / panels as f64;
    let mut nodes = Vec::with_capacity(panels * points);
    let mut weights = Vec::with_capacity(panels * points);
    for p in 0..panels {
        let mid = x0 + (p as f64 + 0.5) * h;
        for (ti, wi) in t.iter().zip(&w) {
            nodes.push(mid + 0.5 * h * ti);
            weights.push(0.5 * h * wi);
        }
    }
    (nodes, weights)
}

/// A Gauss rule of `points` a panel on [0, `end`] for integrands whose
/// scale grows with the distance from 0 (Fourier integrals over a
/// wavenumber): each panel is a quarter of its start's distance from 0,
/// but at least `min_step` and at most `max_step` (the integrand's fastest
/// wave), the last cut at `end`.
pub fn graded_gauss(end: f64, min_step: f64, max_step: f64, points: usize) -> (Vec<f64>, Vec<f64>) {
    let (t, w) = gauss_legendre(points);
    let (mut nodes, mut weights) = (Vec::new(), Vec::new());
    let mut at = 0.0f64;
    while at < end {
        let next = (at + (0.25 * at).max(min_step).min(max_step)).min(end);
        let (mid, half) = (0.5 * (at + next), 0.5 * (next - at));
        for (ti, wi) in t.iter().zip(&w) {
            nodes.push(mid + half * ti);
            weights.push(half * wi);
        }
        at = next;
    }
    (nodes, weights)
}
