//! The dense linear-algebra engine for the boundary-element matrices (faer).
//!
//! Every kernel here runs with an explicit `Par::Seq`: the solver gets its
//! parallelism from independent work (the two mirror-symmetry blocks, the
//! matrix rows) rather than from splitting one kernel, so results are the
//! same bits whatever the number of threads.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::linalg::matmul::matmul;
use faer::perm::PermRef;
use faer::{Accum, ColMut, ColRef, Conj, Mat, MatMut, MatRef, Par};

/// Clear the upper halves of the vector registers after a faer kernel.
///
/// faer's matrix products (its AVX-512 kernels, also inside the SVD) can
/// return with the upper register state dirty. The scalar code after them
/// is compiled for baseline x86-64 (SSE encodings) and calls glibc's VEX
/// libm, so every call then pays a state transition: measured here, a loop
/// of logarithms ran 36× slower after one 300 × 200 product (4 ns → 145 ns
/// a call), which made the setup after the first model of a process 4×
/// slower (the boundary integrals are mostly logarithms). `vzeroupper`
/// costs a cycle.
#[inline]
pub fn clean_vector_state() {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX (checked just above).
        unsafe { zero_upper() }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn zero_upper() {
    std::arch::x86_64::_mm256_zeroupper();
}

/// LU factorisation with partial pivoting of a square matrix, kept for
/// repeated solves.
pub struct Lu {
    lu: Mat<f64>,
    fwd: Vec<usize>,
    bwd: Vec<usize>,
}

impl Lu {
    /// Factorise `a` (consumed). Returns `None` when a pivot is zero or not
    /// finite (a singular or broken matrix).
    pub fn new(mut a: Mat<f64>) -> Option<Lu> {
        let n = a.nrows();
        assert_eq!(n, a.ncols(), "LU needs a square matrix");
        let mut fwd = vec![0usize; n];
        let mut bwd = vec![0usize; n];
        let req = factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default());
        let mut mem = MemBuffer::new(req);
        factor::lu_in_place(
            a.as_mut(),
            &mut fwd,
            &mut bwd,
            Par::Seq,
            MemStack::new(&mut mem),
            Default::default(),
        );
        clean_vector_state();
        let singular = (0..n).any(|i| {
            let d = a[(i, i)];
            d == 0.0 || !d.is_finite()
        });
        if singular {
            return None;
        }
        Some(Lu { lu: a, fwd, bwd })
    }

    /// Order of the matrix.
    pub fn dim(&self) -> usize {
        self.lu.nrows()
    }

    /// Overwrite `rhs` (n × k) with `A⁻¹ rhs`.
    pub fn solve_in_place(&self, rhs: MatMut<'_, f64>) {
        let n = self.dim();
        let perm = PermRef::new_checked(&self.fwd, &self.bwd, n);
        let req = solve::solve_in_place_scratch::<usize, f64>(n, rhs.ncols(), Par::Seq);
        let mut mem = MemBuffer::new(req);
        solve::solve_in_place_with_conj(
            self.lu.as_ref(),
            self.lu.as_ref(),
            perm,
            Conj::No,
            rhs,
            Par::Seq,
            MemStack::new(&mut mem),
        );
        clean_vector_state();
    }

    /// `A⁻¹ b` for a matrix of right-hand sides.
    pub fn solve(&self, b: MatRef<'_, f64>) -> Mat<f64> {
        let mut x = b.to_owned();
        self.solve_in_place(x.as_mut());
        x
    }
}

/// `y = A x` (overwrite), sequential.
pub fn matvec(y: &mut [f64], a: MatRef<'_, f64>, x: &[f64]) {
    matmul(
        ColMut::from_slice_mut(y).as_mat_mut(),
        Accum::Replace,
        a,
        ColRef::from_slice(x).as_mat(),
        1.0,
        Par::Seq,
    );
    clean_vector_state();
}

/// `y += alpha A x`, sequential.
pub fn matvec_add(y: &mut [f64], a: MatRef<'_, f64>, x: &[f64], alpha: f64) {
    matmul(
        ColMut::from_slice_mut(y).as_mat_mut(),
        Accum::Add,
        a,
        ColRef::from_slice(x).as_mat(),
        alpha,
        Par::Seq,
    );
    clean_vector_state();
}

/// `A B`, sequential (a new matrix).
pub fn product(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let mut c = Mat::zeros(a.nrows(), b.ncols());
    matmul(c.as_mut(), Accum::Replace, a, b, 1.0, Par::Seq);
    clean_vector_state();
    c
}

/// A fixed matrix applied as `L (R x)` when its numerical rank k (singular
/// values above `tol` of the largest) makes that cheaper than `M x`:
/// k (rows + columns) below three quarters of rows × columns.
pub enum Compressed {
    /// Kept whole.
    Dense(Mat<f64>),
    /// `L = U_k Σ_k` (rows × k), `R = V_kᵀ` (k × columns).
    Factored {
        /// U_k Σ_k.
        left: Mat<f64>,
        /// V_kᵀ.
        right: Mat<f64>,
    },
}

impl Compressed {
    /// `m`, factored where its rank at relative tolerance `tol` pays.
    pub fn new(m: Mat<f64>, tol: f64) -> Compressed {
        let (r, c) = m.shape();
        if r == 0 || c == 0 {
            return Compressed::Dense(m);
        }
        let Some((u, s, v)) = thin_svd(m.as_ref()) else {
            return Compressed::Dense(m);
        };
        let top = s.first().copied().unwrap_or(0.0);
        let k = s.iter().take_while(|&&x| x > tol * top).count();
        if k * (r + c) >= r * c * 3 / 4 {
            return Compressed::Dense(m);
        }
        Compressed::Factored {
            left: Mat::from_fn(r, k, |i, j| u[(i, j)] * s[j]),
            right: Mat::from_fn(k, c, |i, j| v[(j, i)]),
        }
    }

    /// Rows of the matrix.
    pub fn nrows(&self) -> usize {
        match self {
            Compressed::Dense(m) => m.nrows(),
            Compressed::Factored { left, .. } => left.nrows(),
        }
    }

    /// Columns of the matrix.
    pub fn ncols(&self) -> usize {
        match self {
            Compressed::Dense(m) => m.ncols(),
            Compressed::Factored { right, .. } => right.ncols(),
        }
    }

    /// The inner dimension as applied: the rank when factored, else the
    /// number of columns.
    pub fn inner(&self) -> usize {
        match self {
            Compressed::Dense(m) => m.ncols(),
            Compressed::Factored { left, .. } => left.ncols(),
        }
    }

    /// `y = alpha M x + (y if add)`; `tmp` holds at least [`Self::inner`]
    /// values when factored.
    pub fn apply(&self, y: &mut [f64], x: &[f64], tmp: &mut [f64], alpha: f64, add: bool) {
        if !add {
            y.fill(0.0);
        }
        match self {
            Compressed::Dense(m) => matvec_add(y, m.as_ref(), x, alpha),
            Compressed::Factored { left, right } => {
                let t = &mut tmp[..right.nrows()];
                matvec(t, right.as_ref(), x);
                matvec_add(y, left.as_ref(), t, alpha);
            }
        }
    }
}

/// Thin SVD `A = U diag(s) Vᵀ`, sequential; `None` if it does not converge.
pub fn thin_svd(a: MatRef<'_, f64>) -> Option<(Mat<f64>, Vec<f64>, Mat<f64>)> {
    use faer::linalg::svd::{self, ComputeSvdVectors};
    let (m, n) = a.shape();
    let k = m.min(n);
    let mut s = faer::diag::Diag::<f64>::zeros(k);
    let mut u = Mat::zeros(m, k);
    let mut v = Mat::zeros(n, k);
    let req = svd::svd_scratch::<f64>(
        m,
        n,
        ComputeSvdVectors::Thin,
        ComputeSvdVectors::Thin,
        Par::Seq,
        Default::default(),
    );
    let mut mem = MemBuffer::new(req);
    svd::svd(
        a,
        s.as_mut(),
        Some(u.as_mut()),
        Some(v.as_mut()),
        Par::Seq,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .ok()?;
    clean_vector_state();
    let sv = (0..k).map(|i| s.column_vector()[i]).collect();
    Some((u, sv, v))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dense_apply(m: &Mat<f64>, x: &[f64]) -> Vec<f64> {
        (0..m.nrows())
            .map(|i| (0..m.ncols()).map(|j| m[(i, j)] * x[j]).sum())
            .collect()
    }

    #[test]
    fn compressed_factors_a_low_rank_matrix_and_applies_it_exactly() {
        // Rank 5 by construction (smooth outer products), 200 × 300.
        let (r, c) = (200, 300);
        let m = Mat::from_fn(r, c, |i, j| {
            (0..5)
                .map(|k| {
                    let kf = k as f64 + 1.0;
                    (kf * i as f64 / r as f64).cos() * (kf * j as f64 / c as f64 + 0.3).sin()
                })
                .sum()
        });
        let x: Vec<f64> = (0..c).map(|j| (0.37 * j as f64).sin()).collect();
        let want = dense_apply(&m, &x);
        let peak = want.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let cm = Compressed::new(m.clone(), 1e-12);
        assert!(matches!(cm, Compressed::Factored { .. }));
        assert_eq!((cm.nrows(), cm.ncols(), cm.inner()), (r, c, 5));
        let mut y = vec![1.0; r];
        let mut tmp = vec![0.0; cm.inner()];
        cm.apply(&mut y, &x, &mut tmp, -2.0, true);
        for i in 0..r {
            let e = (y[i] - (1.0 - 2.0 * want[i])).abs();
            assert!(e <= 1e-13 * peak, "row {i}: {e:e}");
        }
        cm.apply(&mut y, &x, &mut tmp, 1.0, false);
        for i in 0..r {
            assert!((y[i] - want[i]).abs() <= 1e-13 * peak);
        }
    }

    #[test]
    fn compressed_takes_an_empty_matrix() {
        for (r, c) in [(0, 5), (5, 0), (0, 0)] {
            let cm = Compressed::new(Mat::zeros(r, c), 1e-12);
            let mut y = vec![1.0; r];
            cm.apply(&mut y, &vec![1.0; c], &mut [], 1.0, false);
            assert!(y.iter().all(|&v| v == 0.0));
        }
    }

    #[test]
    fn compressed_keeps_a_full_rank_matrix_whole() {
        let n = 40;
        let m = Mat::from_fn(n, n, |i, j| {
            if i == j {
                2.0
            } else {
                1.0 / (1.0 + (i + j) as f64)
            }
        });
        let cm = Compressed::new(m.clone(), 1e-12);
        assert!(matches!(cm, Compressed::Dense(_)));
        assert_eq!(cm.inner(), n);
        let x: Vec<f64> = (0..n).map(|j| j as f64 - 3.0).collect();
        let mut y = vec![0.0; n];
        cm.apply(&mut y, &x, &mut [], 1.0, false);
        // The same product (faer's), exactly.
        let mut z = vec![0.0; n];
        matvec(&mut z, m.as_ref(), &x);
        assert_eq!(y, z);
    }
}
