//! Structured matrices of a straight line of equal elements: the FFT,
//! products by symmetric Toeplitz and Hankel matrices, and the exact fast
//! inverse of a symmetric Toeplitz matrix (Gohberg–Semencul), used by the
//! fast water operator ([`crate::water::fast`]).
//!
//! Between equal collinear elements every kernel depends only on the
//! distance between them: the matrix among the elements of one side is a
//! symmetric Toeplitz matrix `T_ij = t_|i−j|`, the matrix between one side
//! and the mirror image of the other is a Hankel matrix `H_ij = h_{i+j}`
//! (indices counted from the beam end outwards). Products by both cost
//! O(n log n) by the FFT; `T⁻¹` costs the same once `x = T⁻¹ e₁` is known:
//! `x₀ T⁻¹ = L(x) L(x)ᵀ − L(u) L(u)ᵀ`, `u = (0, x_{n−1}, …, x_1)`, with
//! L(a) the lower-triangular Toeplitz matrix of first column a.
//!
//! Everything here is sequential and in a fixed order: same bits whatever
//! the number of threads.

use std::sync::Arc;

/// A complex number (re, im).
pub type Complex = rustfft::num_complex::Complex<f64>;

/// A complex FFT of one size (any size; 5-smooth sizes are the fast ones),
/// by `rustfft`: planned once, run in place with caller-held scratch so
/// that a step allocates nothing.
#[derive(Clone)]
pub struct Fft {
    n: usize,
    forward: Arc<dyn rustfft::Fft<f64>>,
    inverse: Arc<dyn rustfft::Fft<f64>>,
}

impl std::fmt::Debug for Fft {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fft").field("n", &self.n).finish()
    }
}

impl Fft {
    /// The transform of size `n` (≥ 1).
    pub fn new(n: usize) -> Fft {
        assert!(n >= 1, "FFT size must be at least 1");
        let mut planner = rustfft::FftPlanner::new();
        Fft {
            n,
            forward: planner.plan_fft_forward(n),
            inverse: planner.plan_fft_inverse(n),
        }
    }

    /// Size of the transform.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether the size is zero (never: the size is at least one).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Scratch length [`Fft::forward`] and [`Fft::inverse`] need.
    pub fn scratch_len(&self) -> usize {
        self.forward
            .get_inplace_scratch_len()
            .max(self.inverse.get_inplace_scratch_len())
    }

    /// In place: `X_k = Σ_j x_j e^{−2πijk/n}`.
    pub fn forward(&self, x: &mut [Complex], scratch: &mut [Complex]) {
        debug_assert_eq!(x.len(), self.n);
        let k = self.forward.get_inplace_scratch_len();
        self.forward.process_with_scratch(x, &mut scratch[..k]);
    }

    /// In place: the inverse transform, `x_j = (1/n) Σ_k X_k e^{2πijk/n}`.
    pub fn inverse(&self, x: &mut [Complex], scratch: &mut [Complex]) {
        debug_assert_eq!(x.len(), self.n);
        let k = self.inverse.get_inplace_scratch_len();
        self.inverse.process_with_scratch(x, &mut scratch[..k]);
        let s = 1.0 / self.n as f64;
        for v in x.iter_mut() {
            *v *= s;
        }
    }

    /// In place, every consecutive transform of length n in `x` (whose
    /// length is a multiple of n): [`Fft::forward`] on each, in one call.
    pub fn forward_many(&self, x: &mut [Complex], scratch: &mut [Complex]) {
        debug_assert_eq!(x.len() % self.n, 0);
        let k = self.forward.get_inplace_scratch_len();
        self.forward.process_with_scratch(x, &mut scratch[..k]);
    }

    /// In place, [`Fft::inverse`] on every consecutive length-n piece of `x`.
    pub fn inverse_many(&self, x: &mut [Complex], scratch: &mut [Complex]) {
        debug_assert_eq!(x.len() % self.n, 0);
        let k = self.inverse.get_inplace_scratch_len();
        self.inverse.process_with_scratch(x, &mut scratch[..k]);
        let s = 1.0 / self.n as f64;
        for v in x.iter_mut() {
            *v *= s;
        }
    }

    /// The spectrum of a real sequence placed at the start of the buffer.
    pub fn spectrum(&self, a: &[f64]) -> Vec<Complex> {
        let mut x = vec![Complex::default(); self.n];
        for (x, &a) in x.iter_mut().zip(a) {
            x.re = a;
        }
        let mut scratch = vec![Complex::default(); self.scratch_len()];
        self.forward(&mut x, &mut scratch);
        x
    }
}

/// The FFT size for products of order n: a linear convolution of two
/// sequences of length n needs at least 2n − 1 points; the smallest
/// 5-smooth number (2^a 3^b 5^c) from there, where rustfft is fastest.
pub fn fft_size(n: usize) -> usize {
    smooth_size((2 * n).saturating_sub(1))
}

/// The smallest 5-smooth number (2^a 3^b 5^c) at least `n` (and at least 2).
pub fn smooth_size(n: usize) -> usize {
    let mut m = n.max(2);
    loop {
        let mut r = m;
        for p in [2, 3, 5] {
            while r % p == 0 {
                r /= p;
            }
        }
        if r == 1 {
            return m;
        }
        m += 1;
    }
}

/// Scratch for the products below (three buffers of the FFT size and the
/// FFT's own).
#[derive(Debug, Clone)]
pub struct Scratch {
    a: Vec<Complex>,
    b: Vec<Complex>,
    c: Vec<Complex>,
    fft: Vec<Complex>,
}

impl Scratch {
    /// Buffers for the transform `fft`.
    pub fn new(fft: &Fft) -> Scratch {
        let z = vec![Complex::default(); fft.len()];
        Scratch {
            a: z.clone(),
            b: z.clone(),
            c: z,
            fft: vec![Complex::default(); fft.scratch_len()],
        }
    }
}

/// `out = T b` for the symmetric Toeplitz matrix of first column `t`, and
/// `out = H b` for the Hankel matrix `H_ij = h_{i+j}`, by the FFT. Two real
/// vectors are carried at once as the real and imaginary parts of `b`.
#[derive(Debug, Clone)]
pub struct Products {
    n: usize,
    fft: Fft,
    toeplitz: Vec<Complex>,
    hankel: Vec<Complex>,
}

impl Products {
    /// Products of order n = `t.len()`, `h.len() = 2n − 1`.
    pub fn new(t: &[f64], h: &[f64]) -> Products {
        let n = t.len();
        assert_eq!(h.len(), 2 * n - 1, "Hankel sequence of length 2n − 1");
        let fft = Fft::new(fft_size(n));
        let m = fft.len();
        // Circulant embedding: c_k = t_k, c_{m−k} = t_k.
        let mut c = vec![0.0; m];
        for k in 0..n {
            c[k] = t[k];
            if k > 0 {
                c[m - k] = t[k];
            }
        }
        let toeplitz = fft.spectrum(&c);
        let hankel = fft.spectrum(h);
        Products {
            n,
            fft,
            toeplitz,
            hankel,
        }
    }

    /// Scratch for these products.
    pub fn scratch(&self) -> Scratch {
        Scratch::new(&self.fft)
    }

    /// `out = T b`.
    pub fn toeplitz(&self, b: &[Complex], out: &mut [Complex], s: &mut Scratch) {
        let n = self.n;
        let (x, f) = (&mut s.a, &mut s.fft);
        x.fill(Complex::default());
        x[..n].copy_from_slice(b);
        self.fft.forward(x, f);
        for (x, k) in x.iter_mut().zip(&self.toeplitz) {
            *x *= *k;
        }
        self.fft.inverse(x, f);
        out.copy_from_slice(&x[..n]);
    }

    /// `out = H b`, `(H b)_i = Σ_j h_{i+j} b_j`: entries n−1 … 2n−2 of the
    /// convolution of h with b reversed.
    pub fn hankel(&self, b: &[Complex], out: &mut [Complex], s: &mut Scratch) {
        let n = self.n;
        let (x, f) = (&mut s.a, &mut s.fft);
        x.fill(Complex::default());
        for (j, &v) in b.iter().enumerate() {
            x[n - 1 - j] = v;
        }
        self.fft.forward(x, f);
        for (x, k) in x.iter_mut().zip(&self.hankel) {
            *x *= *k;
        }
        self.fft.inverse(x, f);
        out.copy_from_slice(&x[n - 1..2 * n - 1]);
    }
}

/// Why a Toeplitz inverse could not be built.
#[derive(Debug, Clone, thiserror::Error)]
pub enum ToeplitzError {
    /// A leading principal minor is singular: Levinson's recursion breaks down.
    #[error("Levinson's recursion breaks down at order {0} (a singular leading minor)")]
    Breakdown(usize),
    /// The inverse does not reach round-off on its own defining equation.
    #[error("the fast inverse misses T x = e₁ by {0:.1e} (relative)")]
    Inaccurate(f64),
}

/// The exact inverse of a symmetric Toeplitz matrix by the Gohberg–Semencul
/// formula: six FFTs per product, O(n) storage.
#[derive(Debug, Clone)]
pub struct ToeplitzInverse {
    n: usize,
    fft: Fft,
    x0: f64,
    /// Spectra of x and u = (0, x_{n−1}, …, x_1).
    xs: Vec<Complex>,
    us: Vec<Complex>,
}

impl ToeplitzInverse {
    /// From the first column `t` of T: x = T⁻¹e₁ by Levinson's recursion
    /// (O(n²)), then two steps of iterative refinement with the formula
    /// itself; refused unless T x = e₁ holds to `tol` relative.
    pub fn new(t: &[f64]) -> Result<ToeplitzInverse, ToeplitzError> {
        let n = t.len();
        let mut x = levinson_first_column(t)?;
        let prod = Products::new(t, &vec![0.0; 2 * n - 1]);
        let mut s = prod.scratch();
        let mut buf = vec![Complex::default(); n];
        let mut r = vec![Complex::default(); n];
        let norm_t: f64 = t[0].abs() + 2.0 * t[1..].iter().map(|v| v.abs()).sum::<f64>();
        let mut residual = f64::INFINITY;
        for _ in 0..3 {
            let inv = ToeplitzInverse::from_column(&x);
            for (b, &v) in buf.iter_mut().zip(&x) {
                *b = Complex { re: v, im: 0.0 };
            }
            prod.toeplitz(&buf, &mut r, &mut s);
            // r = e₁ − T x
            for v in r.iter_mut() {
                v.re = -v.re;
                v.im = 0.0;
            }
            r[0].re += 1.0;
            let norm_x: f64 = x.iter().map(|v| v.abs()).sum();
            residual =
                r.iter().map(|v| v.re.abs()).fold(0.0, f64::max) / (norm_t * norm_x).max(1e-300);
            inv.apply(&r, &mut buf, &mut s);
            for (x, d) in x.iter_mut().zip(&buf) {
                *x += d.re;
            }
        }
        // Written so that a NaN residual is refused too.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(residual <= 1e-13) {
            return Err(ToeplitzError::Inaccurate(residual));
        }
        Ok(ToeplitzInverse::from_column(&x))
    }

    fn from_column(x: &[f64]) -> ToeplitzInverse {
        let n = x.len();
        let fft = Fft::new(fft_size(n));
        let mut u = vec![0.0; n];
        for k in 1..n {
            u[k] = x[n - k];
        }
        ToeplitzInverse {
            n,
            x0: x[0],
            xs: fft.spectrum(x),
            us: fft.spectrum(&u),
            fft,
        }
    }

    /// Order n.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether the order is zero.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Scratch for [`ToeplitzInverse::apply`].
    pub fn scratch(&self) -> Scratch {
        Scratch::new(&self.fft)
    }

    /// `out = T⁻¹ b` (two real right-hand sides as re and im):
    /// `x₀ T⁻¹ b = L(x) J L(x) J b − L(u) J L(u) J b` (J reverses).
    pub fn apply(&self, b: &[Complex], out: &mut [Complex], s: &mut Scratch) {
        let n = self.n;
        let (a, p, q, f) = (&mut s.a, &mut s.b, &mut s.c, &mut s.fft);
        a.fill(Complex::default());
        for (j, &v) in b.iter().enumerate() {
            a[n - 1 - j] = v;
        }
        self.fft.forward(a, f);
        for k in 0..a.len() {
            p[k] = a[k] * self.xs[k];
            q[k] = a[k] * self.us[k];
        }
        self.fft.inverse(p, f);
        self.fft.inverse(q, f);
        // Reverse the first n entries of each, clear the rest.
        p[..n].reverse();
        q[..n].reverse();
        p[n..].fill(Complex::default());
        q[n..].fill(Complex::default());
        self.fft.forward(p, f);
        self.fft.forward(q, f);
        for k in 0..a.len() {
            a[k] = p[k] * self.xs[k] - q[k] * self.us[k];
        }
        self.fft.inverse(a, f);
        let s = 1.0 / self.x0;
        for (o, v) in out.iter_mut().zip(&a[..n]) {
            *o = Complex {
                re: v.re * s,
                im: v.im * s,
            };
        }
    }
}

/// x = T⁻¹ e₁ for the symmetric Toeplitz matrix of first column t, by
/// Levinson's recursion on the forward vectors: with T_k f_k = e₁ and
/// ε_k = Σ_j t_{k−j} f_k[j], `f_{k+1} = ([f_k; 0] − ε_k [0; J f_k])/(1 − ε_k²)`
/// (the backward vector is J f_k by persymmetry).
pub fn levinson_first_column(t: &[f64]) -> Result<Vec<f64>, ToeplitzError> {
    let n = t.len();
    if t[0] == 0.0 || !t[0].is_finite() {
        return Err(ToeplitzError::Breakdown(1));
    }
    let mut f = vec![0.0; n];
    let mut g = vec![0.0; n];
    f[0] = 1.0 / t[0];
    for k in 1..n {
        let eps: f64 = (0..k).map(|j| t[k - j] * f[j]).sum();
        let d = 1.0 - eps * eps;
        if d.abs() < 1e-14 || !d.is_finite() {
            return Err(ToeplitzError::Breakdown(k + 1));
        }
        for j in 0..=k {
            let a = if j < k { f[j] } else { 0.0 };
            let b = if j > 0 { f[k - j] } else { 0.0 };
            g[j] = (a - eps * b) / d;
        }
        f[..=k].copy_from_slice(&g[..=k]);
    }
    Ok(f)
}

/// Deterministic pseudo-random numbers in (−1, 1) (xorshift64*), for the
/// range finder: the same sequence on every machine.
#[derive(Debug, Clone)]
pub struct Probe(u64);

impl Probe {
    /// A fixed seed.
    pub fn new(seed: u64) -> Probe {
        Probe(seed | 1)
    }

    /// The next number.
    pub fn next_value(&mut self) -> f64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        let v = x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        2.0 * (v as f64 / (1u64 << 53) as f64) - 1.0
    }
}

/// A cross approximation `H ≈ U Vᵀ` (columns of U and V, n × r) of the
/// Hankel matrix `H_ij = h_{i+j}` by adaptive cross approximation with
/// partial pivoting: each step takes the residual's row at the pivot row,
/// its largest entry as pivot column, and that column; exact entries
/// throughout, so the approximation reaches round-off of the entries.
/// Stops when two successive crosses are below `tol` of the approximant's
/// Frobenius norm, or at `max_rank`.
pub fn hankel_cross(
    h: &[f64],
    n: usize,
    tol: f64,
    max_rank: usize,
) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let mut us: Vec<Vec<f64>> = Vec::new();
    let mut vs: Vec<Vec<f64>> = Vec::new();
    let mut used = vec![false; n];
    let mut norm2 = 0.0f64;
    let mut small = 0;
    let mut i = 0;
    while us.len() < max_rank.min(n) {
        used[i] = true;
        let mut row: Vec<f64> = (0..n).map(|j| h[i + j]).collect();
        for (u, v) in us.iter().zip(&vs) {
            let ui = u[i];
            row.iter_mut().zip(v).for_each(|(r, v)| *r -= ui * v);
        }
        let (j, pivot) =
            row.iter().enumerate().fold(
                (0, 0.0f64),
                |b, (j, &r)| if r.abs() > b.1.abs() { (j, r) } else { b },
            );
        if pivot == 0.0 {
            // This row is already exact: try the next unused one.
            match (0..n).find(|&k| !used[k]) {
                Some(k) => {
                    i = k;
                    continue;
                }
                None => break,
            }
        }
        let v: Vec<f64> = row.iter().map(|r| r / pivot).collect();
        let mut u: Vec<f64> = (0..n).map(|k| h[k + j]).collect();
        for (uu, vv) in us.iter().zip(&vs) {
            let vj = vv[j];
            u.iter_mut().zip(uu).for_each(|(c, a)| *c -= vj * a);
        }
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let (nu, nv) = (dot(&u, &u), dot(&v, &v));
        let mut cross = 0.0;
        for (uu, vv) in us.iter().zip(&vs) {
            cross += dot(uu, &u) * dot(vv, &v);
        }
        norm2 += nu * nv + 2.0 * cross;
        let term = (nu * nv).sqrt();
        // The next pivot row: the largest entry of the new column not used.
        let next = (0..n)
            .filter(|&k| !used[k])
            .fold(None, |b: Option<usize>, k| match b {
                Some(m) if u[m].abs() >= u[k].abs() => Some(m),
                _ => Some(k),
            });
        us.push(u);
        vs.push(v);
        if term <= tol * norm2.max(0.0).sqrt() {
            small += 1;
            if small == 2 {
                break;
            }
        } else {
            small = 0;
        }
        match next {
            Some(k) => i = k,
            None => break,
        }
    }
    (us, vs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn dense_toeplitz(t: &[f64]) -> Vec<Vec<f64>> {
        let n = t.len();
        (0..n)
            .map(|i| (0..n).map(|j| t[i.abs_diff(j)]).collect())
            .collect()
    }

    fn kernel(n: usize) -> Vec<f64> {
        // The log kernel between unit elements plus a shift: indefinite.
        (0..n)
            .map(|k| {
                let prim = |x: f64| {
                    if x == 0.0 {
                        0.0
                    } else {
                        x * (x.abs().ln() - 1.0)
                    }
                };
                let u = k as f64;
                prim(u + 0.5) - prim(u - 0.5) - 0.3 * if k == 0 { 1.0 } else { 0.0 }
            })
            .collect()
    }

    #[test]
    fn fft_matches_the_definition() {
        for n in [16, 15, 7] {
            let fft = Fft::new(n);
            let mut f = vec![Complex::default(); fft.scratch_len()];
            let mut p = Probe::new(7);
            let x: Vec<Complex> = (0..n)
                .map(|_| Complex {
                    re: p.next_value(),
                    im: p.next_value(),
                })
                .collect();
            let mut y = x.clone();
            fft.forward(&mut y, &mut f);
            for (k, yk) in y.iter().enumerate() {
                let (mut re, mut im) = (0.0, 0.0);
                for (j, v) in x.iter().enumerate() {
                    let a = -2.0 * PI * (j * k) as f64 / n as f64;
                    re += v.re * a.cos() - v.im * a.sin();
                    im += v.re * a.sin() + v.im * a.cos();
                }
                assert!((yk.re - re).abs() < 1e-13 && (yk.im - im).abs() < 1e-13);
            }
            fft.inverse(&mut y, &mut f);
            for (a, b) in x.iter().zip(&y) {
                assert!((a.re - b.re).abs() < 1e-15 && (a.im - b.im).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn fft_sizes_are_5_smooth_and_long_enough() {
        assert_eq!(fft_size(1), 2);
        assert_eq!(fft_size(1000), 2000);
        assert_eq!(fft_size(1600), 3200);
        assert_eq!(fft_size(37), 75);
        for n in 1..300 {
            assert!(fft_size(n) + 1 >= 2 * n);
        }
    }

    #[test]
    fn products_and_inverse_match_dense_algebra() {
        let n = 37;
        let t = kernel(n);
        let h: Vec<f64> = (0..2 * n - 1).map(|k| (k as f64 + 9.0).ln()).collect();
        let prod = Products::new(&t, &h);
        let mut s = prod.scratch();
        let mut p = Probe::new(3);
        let b: Vec<Complex> = (0..n)
            .map(|_| Complex {
                re: p.next_value(),
                im: p.next_value(),
            })
            .collect();
        let tm = dense_toeplitz(&t);
        let mut out = vec![Complex::default(); n];
        prod.toeplitz(&b, &mut out, &mut s);
        for i in 0..n {
            let re: f64 = (0..n).map(|j| tm[i][j] * b[j].re).sum();
            let im: f64 = (0..n).map(|j| tm[i][j] * b[j].im).sum();
            assert!((out[i].re - re).abs() < 1e-12 && (out[i].im - im).abs() < 1e-12);
        }
        prod.hankel(&b, &mut out, &mut s);
        for i in 0..n {
            let re: f64 = (0..n).map(|j| h[i + j] * b[j].re).sum();
            assert!((out[i].re - re).abs() < 1e-12, "{} {}", out[i].re, re);
        }
        // T (T⁻¹ b) = b.
        let inv = ToeplitzInverse::new(&t).expect("regular");
        let mut x = vec![Complex::default(); n];
        inv.apply(&b, &mut x, &mut s);
        for i in 0..n {
            let re: f64 = (0..n).map(|j| tm[i][j] * x[j].re).sum();
            let im: f64 = (0..n).map(|j| tm[i][j] * x[j].im).sum();
            assert!((re - b[i].re).abs() < 1e-12 && (im - b[i].im).abs() < 1e-12);
        }
    }

    #[test]
    fn a_singular_leading_minor_is_refused() {
        // t = (0, 1): the first minor is zero.
        assert!(ToeplitzInverse::new(&[0.0, 1.0, 0.5]).is_err());
    }

    #[test]
    fn hankel_cross_reproduces_a_smooth_hankel_matrix() {
        // ln(gap + i + j): the far-side coupling's form.
        let n = 300;
        let h: Vec<f64> = (0..2 * n - 1).map(|k| (k as f64 + 40.0).ln()).collect();
        let (u, v) = hankel_cross(&h, n, 1e-15, n);
        assert!(u.len() < 40, "rank {}", u.len());
        let mut worst: f64 = 0.0;
        for i in 0..n {
            for j in 0..n {
                let a: f64 = u.iter().zip(&v).map(|(u, v)| u[i] * v[j]).sum();
                worst = worst.max((a - h[i + j]).abs());
            }
        }
        let peak = h.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(worst < 1e-14 * peak, "{worst:e} of {peak:e}");
    }
}
