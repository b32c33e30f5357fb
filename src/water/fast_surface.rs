//! The fast operator's free-surface block: A = T ± c U Vᵀ (symmetric
//! Toeplitz plus a low-rank Hankel part) inverted by Gohberg–Semencul and
//! Woodbury for both mirror blocks at once, and the absorbing zone's
//! correction of that inverse on its columns (D12). [`super::fast`] builds
//! them and steps with them.

use crate::numerics::linalg::{matvec_add, product, Lu};
use crate::numerics::toeplitz::{Complex, Scratch, ToeplitzInverse};
use faer::Mat;
use std::f64::consts::PI;

/// Why the fast operator could not be built.
#[derive(Debug, Clone, thiserror::Error)]
pub enum FastError {
    /// The mesh is not a uniform collinear free surface.
    #[error("the fast water operator does not apply: {0}")]
    Inapplicable(String),
    /// A structured or small matrix is singular or the inverse inaccurate.
    #[error("the fast water operator cannot invert {what}: {why}")]
    Singular {
        /// Which matrix.
        what: &'static str,
        /// Why.
        why: String,
    },
}

/// (T + s c U Vᵀ)⁻¹ for both signs s, T symmetric Toeplitz (Woodbury).
pub(super) struct SurfaceInverse {
    pub(super) nf: usize,
    pub(super) tinv: ToeplitzInverse,
    /// V (N_f × r).
    pub(super) v: Mat<f64>,
    /// T⁻¹ U.
    pub(super) y: Mat<f64>,
    /// (I + s c Vᵀ T⁻¹ U)⁻¹ s c for s = +1, −1.
    pub(super) r: [Mat<f64>; 2],
}

impl SurfaceInverse {
    pub(super) fn new(
        t: &[f64],
        u: &Mat<f64>,
        v: &Mat<f64>,
        scale: f64,
        what: &'static str,
    ) -> Result<SurfaceInverse, FastError> {
        let nf = t.len();
        let tinv = ToeplitzInverse::new(t).map_err(|e| FastError::Singular {
            what,
            why: e.to_string(),
        })?;
        let rank = u.ncols();
        let mut s = tinv.scratch();
        let y = toeplitz_solve_columns(&tinv, u, &mut s);
        let vty = product(v.transpose(), y.as_ref());
        let mut r = [Mat::zeros(rank, rank), Mat::zeros(rank, rank)];
        for (k, sign) in [1.0, -1.0].into_iter().enumerate() {
            let sc = sign * scale;
            let cap = Mat::from_fn(rank, rank, |i, j| {
                (if i == j { 1.0 } else { 0.0 }) + sc * vty[(i, j)]
            });
            let rhs = Mat::from_fn(rank, rank, |i, j| if i == j { sc } else { 0.0 });
            let lu = Lu::new(cap).ok_or(FastError::Singular {
                what,
                why: "the Woodbury capacitance matrix is singular".into(),
            })?;
            r[k] = lu.solve(rhs.as_ref());
        }
        Ok(SurfaceInverse {
            nf,
            tinv,
            v: v.clone(),
            y,
            r,
        })
    }

    /// A_s⁻¹ B for the symmetric (k = 0) and antisymmetric (k = 1) blocks.
    pub(super) fn solve_columns(&self, b: [&Mat<f64>; 2]) -> [Mat<f64>; 2] {
        let nf = self.nf;
        let mut s = self.tinv.scratch();
        let k = b[0].ncols().max(b[1].ncols());
        let mut z = [Mat::zeros(nf, b[0].ncols()), Mat::zeros(nf, b[1].ncols())];
        let mut packed = vec![Complex::default(); nf];
        let mut out = vec![Complex::default(); nf];
        for j in 0..k {
            for (i, p) in packed.iter_mut().enumerate() {
                p.re = if j < b[0].ncols() { b[0][(i, j)] } else { 0.0 };
                p.im = if j < b[1].ncols() { b[1][(i, j)] } else { 0.0 };
            }
            self.tinv.apply(&packed, &mut out, &mut s);
            for (i, o) in out.iter().enumerate() {
                if j < b[0].ncols() {
                    z[0][(i, j)] = o.re;
                }
                if j < b[1].ncols() {
                    z[1][(i, j)] = o.im;
                }
            }
        }
        let mut res = [Mat::zeros(0, 0), Mat::zeros(0, 0)];
        for k in 0..2 {
            let qz = product(self.v.transpose(), z[k].as_ref());
            let c = product(self.r[k].as_ref(), qz.as_ref());
            let yc = product(self.y.as_ref(), c.as_ref());
            res[k] = Mat::from_fn(nf, z[k].ncols(), |i, j| z[k][(i, j)] - yc[(i, j)]);
        }
        res
    }
}

pub(super) fn toeplitz_solve_columns(
    tinv: &ToeplitzInverse,
    b: &Mat<f64>,
    s: &mut Scratch,
) -> Mat<f64> {
    let n = b.nrows();
    let mut z = Mat::zeros(n, b.ncols());
    let mut packed = vec![Complex::default(); n];
    let mut out = vec![Complex::default(); n];
    let mut j = 0;
    while j < b.ncols() {
        let two = j + 1 < b.ncols();
        for (i, p) in packed.iter_mut().enumerate() {
            p.re = b[(i, j)];
            p.im = if two { b[(i, j + 1)] } else { 0.0 };
        }
        tinv.apply(&packed, &mut out, s);
        for (i, o) in out.iter().enumerate() {
            z[(i, j)] = o.re;
            if two {
                z[(i, j + 1)] = o.im;
            }
        }
        j += 2;
    }
    z
}

/// The absorbing zone's correction of A⁻¹ (D12): with the zone, column j
/// of the free-surface block is scaled by a4 + e_j instead of a4, so
/// `A_z = A + B Sᵀ`, S the zone's unit columns and B = G_FF[:, Z] diag(e)
/// (n_z = |Z| columns; the Toeplitz structure is broken only there). With
/// G_FF = (A + πa1 I)/a4, `A⁻¹B = (S + πa1 A⁻¹S) diag(e)/a4` needs only A⁻¹
/// on the zone's unit vectors, and Woodbury gives
/// `A_z⁻¹ x = A⁻¹x − W (A⁻¹x)[Z]`, W = A⁻¹B (I + (A⁻¹B)[Z, :])⁻¹:
/// one N_f × n_z product per block a step on top of the fast solve.
pub(super) struct ZoneCorrection {
    /// The zone's columns (left half, from the far end).
    pub(super) idx: Vec<usize>,
    /// 1/(a4 + e_j) on every free-surface column.
    pub(super) dinv: Vec<f64>,
    /// A⁻¹ S per block (N_f × n_z).
    pub(super) q: [Mat<f64>; 2],
    /// W per block (N_f × n_z).
    pub(super) w: [Mat<f64>; 2],
}

impl ZoneCorrection {
    pub(super) fn new(
        surface: &SurfaceInverse,
        idx: &[usize],
        extra: &[f64],
        a1: f64,
        a4: f64,
        hhat: Option<[Mat<f64>; 2]>,
    ) -> Result<ZoneCorrection, FastError> {
        let nf = surface.nf;
        let nz = idx.len();
        let unit = Mat::from_fn(nf, nz, |i, j| if i == idx[j] { 1.0 } else { 0.0 });
        let q = surface.solve_columns([&unit, &unit]);
        // Over a bed G_FF = (A + πa1 I − a1 Ĥ)/a4: A⁻¹ Ĥ on the zone too.
        let qh = hhat.map(|h| surface.solve_columns([&h[0], &h[1]]));
        let mut w = [Mat::zeros(0, 0), Mat::zeros(0, 0)];
        for k in 0..2 {
            let y = Mat::from_fn(nf, nz, |i, j| match &qh {
                None => (unit[(i, j)] + PI * a1 * q[k][(i, j)]) * extra[j] / a4,
                Some(qh) => {
                    (unit[(i, j)] + PI * a1 * q[k][(i, j)] - a1 * qh[k][(i, j)]) * extra[j] / a4
                }
            });
            // W = Y (I + Y[Z, :])⁻¹, i.e. (I + Y[Z, :])ᵀ Wᵀ = Yᵀ.
            let cap_t = Mat::from_fn(nz, nz, |i, j| {
                (if i == j { 1.0 } else { 0.0 }) + y[(idx[j], i)]
            });
            let lu = Lu::new(cap_t).ok_or(FastError::Singular {
                what: "the absorbing zone's Woodbury capacitance matrix",
                why: "a zero pivot".into(),
            })?;
            let wt = lu.solve(y.transpose().to_owned().as_ref());
            w[k] = wt.transpose().to_owned();
        }
        let mut dinv = vec![1.0 / a4; nf];
        for (&i, &e) in idx.iter().zip(extra) {
            dinv[i] = 1.0 / (a4 + e);
        }
        Ok(ZoneCorrection {
            idx: idx.to_vec(),
            dinv,
            q,
            w,
        })
    }

    /// The zone's correction of one solve, block k: `u ← u − W u[Z]`
    /// (A_z⁻¹x from u = A⁻¹x); `cz` is scratch of the zone's size.
    pub(super) fn correct(&self, k: usize, u: &mut [f64], cz: &mut [f64]) {
        for (c, &i) in cz.iter_mut().zip(&self.idx) {
            *c = u[i];
        }
        matvec_add(u, self.w[k].as_ref(), cz, -1.0);
    }

    /// `z ← A_z⁻¹ B` from z = A⁻¹ B, per block.
    pub(super) fn correct_columns(&self, z: &mut [Mat<f64>; 2]) {
        for (zk, wk) in z.iter_mut().zip(&self.w) {
            let zz = Mat::from_fn(self.idx.len(), zk.ncols(), |i, j| zk[(self.idx[i], j)]);
            let corr = product(wk.as_ref(), zz.as_ref());
            for j in 0..zk.ncols() {
                for i in 0..zk.nrows() {
                    zk[(i, j)] -= corr[(i, j)];
                }
            }
        }
    }

    /// `x ← x A_z⁻¹` from x = X A⁻¹ (rows), block k: X A_z⁻¹ = X A⁻¹ −
    /// (X W)(A⁻¹S)ᵀ, A symmetric.
    pub(super) fn correct_rows(&self, k: usize, m: &Mat<f64>, xa: &mut Mat<f64>) {
        let mw = product(m.as_ref(), self.w[k].as_ref());
        let corr = product(mw.as_ref(), self.q[k].transpose());
        for j in 0..xa.ncols() {
            for i in 0..xa.nrows() {
                xa[(i, j)] -= corr[(i, j)];
            }
        }
    }
}
