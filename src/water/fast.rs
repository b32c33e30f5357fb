//! The fast water operator: the history response `y = M⁻¹ G w` of the
//! boundary-element step (M = a4 G + a1 H, [`crate::water::line`]) without ever
//! forming M⁻¹ G, in O(N_f log N_f + N_f (N_st + r)) a step and
//! O(N_f (N_st + r + M_f)) memory (N_st structure elements, r ≈ 20–40 the
//! numerical rank of the far-side coupling).
//!
//! Per mirror-symmetry block (sign s = +1 symmetric, −1 antisymmetric), with
//! F the free surface of one side and S the structure's elements,
//!
//! ```text
//! M = [A   a1 D_FS]     A = (a4/g)(T ± K) − π a1 I   (H = −πI between
//!     [M_SF a1 D_SS],                                 collinear elements)
//! ```
//!
//! T (the log kernel among the equal elements of one side) is symmetric
//! Toeplitz, K (one side against the mirror image of the other) Hankel and
//! smooth. A⁻¹ is the exact Gohberg–Semencul inverse of the Toeplitz part,
//! corrected by Woodbury for K ≈ U Vᵀ (a cross approximation from K's exact
//! entries, kept to 1e-15 of its norm). The structure is eliminated
//! by its Schur complement. Since G's free-surface block is (A + πa1 I)/a4,
//! the step needs one fast solve u = A⁻¹ w:
//!
//! ```text
//! y_S = S⁻¹ K_S w,   y_F = (w + π a1 u)/a4 − P y_S,
//! P = A⁻¹ a1 D_FS,   S = a1 D_SS − M_SF P,   K_S = −(a1/a4)(D_SF + π M_SF A⁻¹)
//! ```
//!
//! (K_S and P precomputed). The same elimination gives C = M⁻¹ G̃ and the
//! consistent start's added-mass map once at setup.
//!
//! With the absorbing zone (D12, src/water/zone.rs) the zone's columns of G are
//! scaled by a4 + e_j: A becomes A_z = A + B Sᵀ over the zone's n_z
//! columns, inverted by Woodbury on top of the exact A⁻¹
//! (`ZoneCorrection`), and the step works on w' = D⁻¹ w (docs/model.md,
//! the fast operator with the absorbing zone).

use crate::numerics::linalg::{matvec, matvec_add, product, Compressed, Lu};
use crate::numerics::toeplitz::{hankel_cross, Complex, Scratch, ToeplitzInverse};
use crate::time::scheme::Scheme;
use crate::water::bem::Mirror;
use crate::water::green::{element_double_layer, element_integrals};
use crate::water::mesh::{ElementKind, Mesh};
use faer::Mat;
use rayon::prelude::*;
use std::f64::consts::PI;

/// Whether the fast operator applies to `mesh`: `Ok` with what makes it
/// apply, or the reason it does not.
pub fn applicability(mesh: &Mesh) -> Result<String, String> {
    let nf = mesh.free_per_side;
    let n = mesh.len();
    if nf < 2 {
        return Err(format!(
            "it needs at least 2 free-surface elements per side, not {nf}"
        ));
    }
    let e0 = &mesh.elements[0];
    let len = e0.length;
    let tol = 1e-9 * len;
    for i in 0..n {
        if !mesh.is_free(i) {
            continue;
        }
        let e = &mesh.elements[i];
        if e.kind != ElementKind::FreeSurface
            || e.start[1].abs() > tol
            || e.end[1].abs() > tol
            || e.normal != [0.0, 1.0]
        {
            return Err(format!(
                "free-surface element {i} is not on the calm waterline Z = 0"
            ));
        }
        if (e.length - len).abs() > tol {
            return Err(format!(
                "free-surface element {i} is {} m long, element 0 {len} m: the elements must be equal",
                e.length
            ));
        }
        let next = i + 1;
        if next < nf && (mesh.elements[next].start[0] - e.end[0]).abs() > tol {
            return Err(format!("free-surface elements {i} and {next} do not meet"));
        }
        // Mirror symmetry: element i ↔ n − 1 − i.
        let m = &mesh.elements[n - 1 - i];
        if (m.centre[0] + e.centre[0]).abs() > tol {
            return Err(format!(
                "free-surface elements {i} and {} are not mirror images",
                n - 1 - i
            ));
        }
    }
    Ok(format!(
        "the free surface is {nf} equal collinear elements of {len} m on each side (Toeplitz kernels)"
    ))
}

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

/// `∫ ln(r/R0) ds` (m) over an element of length ℓ on the line of its
/// collocation point, at distance d between their centres (d = 0: itself):
/// with a = d − ℓ/2 and b = d + ℓ/2, `b ln b − a ln a − ℓ` written as
/// `ℓ ln b + a ln(1 + ℓ/a) − ℓ`, which keeps full relative precision
/// however far the element (the textbook form loses ~d/ℓ·ε).
pub fn collinear_single(d: f64, len: f64, ln_r0: f64) -> f64 {
    let h = 0.5 * len;
    let raw = if d == 0.0 {
        len * (h.ln() - 1.0)
    } else {
        let a = d.abs() - h;
        let b = a + len;
        len * b.ln() + a * (len / a).ln_1p() - len
    };
    raw - len * ln_r0
}

/// Single (m, zero unless `single`) and double layers of both mirror blocks (symmetric,
/// antisymmetric) between half-index rows and columns: column j stands for
/// elements j and N − 1 − j. Each pair of element integrals is computed
/// once for both blocks; the middle element (N odd) belongs to the
/// symmetric block only, which is one row and column larger there.
fn split_layers(
    mesh: &Mesh,
    r0: f64,
    rows: std::ops::Range<usize>,
    cols: std::ops::Range<usize>,
    single: bool,
) -> [(Mat<f64>, Mat<f64>); 2] {
    let n = mesh.len();
    let ln_r0 = r0.ln();
    let els = &mesh.elements;
    let entry = |i: usize, j: usize| {
        let diag = if i == j { PI } else { 0.0 };
        if single {
            let (il, id) = element_integrals(els[i].centre, &els[j]);
            (il - els[j].length * ln_r0, id - diag)
        } else {
            (0.0, element_double_layer(els[i].centre, &els[j]) - diag)
        }
    };
    let middle = |k: usize| 2 * k + 1 == n;
    // (symmetric, antisymmetric) single and double entries.
    let data: Vec<Vec<[f64; 4]>> = rows
        .clone()
        .into_par_iter()
        .map(|i| {
            cols.clone()
                .map(|j| {
                    let a = entry(i, j);
                    if middle(j) {
                        [a.0, a.1, 0.0, 0.0]
                    } else {
                        let b = entry(i, n - 1 - j);
                        [a.0 + b.0, a.1 + b.1, a.0 - b.0, a.1 - b.1]
                    }
                })
                .collect()
        })
        .collect();
    let (nr, nc) = (rows.len(), cols.len());
    let last = |r: &std::ops::Range<usize>| r.end > r.start && middle(r.end - 1);
    let (nr_a, nc_a) = (nr - usize::from(last(&rows)), nc - usize::from(last(&cols)));
    [
        (
            Mat::from_fn(nr, nc, |i, j| data[i][j][0]),
            Mat::from_fn(nr, nc, |i, j| data[i][j][1]),
        ),
        (
            Mat::from_fn(nr_a, nc_a, |i, j| data[i][j][2]),
            Mat::from_fn(nr_a, nc_a, |i, j| data[i][j][3]),
        ),
    ]
}

/// (T + s c U Vᵀ)⁻¹ for both signs s, T symmetric Toeplitz (Woodbury).
struct SurfaceInverse {
    nf: usize,
    tinv: ToeplitzInverse,
    /// V (N_f × r).
    v: Mat<f64>,
    /// T⁻¹ U.
    y: Mat<f64>,
    /// (I + s c Vᵀ T⁻¹ U)⁻¹ s c for s = +1, −1.
    r: [Mat<f64>; 2],
}

impl SurfaceInverse {
    fn new(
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
    fn solve_columns(&self, b: [&Mat<f64>; 2]) -> [Mat<f64>; 2] {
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

fn toeplitz_solve_columns(tinv: &ToeplitzInverse, b: &Mat<f64>, s: &mut Scratch) -> Mat<f64> {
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
struct ZoneCorrection {
    /// The zone's columns (left half, from the far end).
    idx: Vec<usize>,
    /// 1/(a4 + e_j) on every free-surface column.
    dinv: Vec<f64>,
    /// A⁻¹ S per block (N_f × n_z).
    q: [Mat<f64>; 2],
    /// W per block (N_f × n_z).
    w: [Mat<f64>; 2],
}

impl ZoneCorrection {
    fn new(
        surface: &SurfaceInverse,
        idx: &[usize],
        extra: &[f64],
        a1: f64,
        a4: f64,
    ) -> Result<ZoneCorrection, FastError> {
        let nf = surface.nf;
        let nz = idx.len();
        let unit = Mat::from_fn(nf, nz, |i, j| if i == idx[j] { 1.0 } else { 0.0 });
        let q = surface.solve_columns([&unit, &unit]);
        let mut w = [Mat::zeros(0, 0), Mat::zeros(0, 0)];
        for k in 0..2 {
            let y = Mat::from_fn(nf, nz, |i, j| {
                (unit[(i, j)] + PI * a1 * q[k][(i, j)]) * extra[j] / a4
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

    /// `z ← A_z⁻¹ B` from z = A⁻¹ B, per block.
    fn correct_columns(&self, z: &mut [Mat<f64>; 2]) {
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
    fn correct_rows(&self, k: usize, m: &Mat<f64>, xa: &mut Mat<f64>) {
        let mw = product(m.as_ref(), self.w[k].as_ref());
        let corr = product(mw.as_ref(), self.q[k].transpose());
        for j in 0..xa.ncols() {
            for i in 0..xa.nrows() {
                xa[(i, j)] -= corr[(i, j)];
            }
        }
    }
}

/// Singular values of S⁻¹K_S and P below this fraction of the largest are
/// dropped. Their entries are computed to about 1e-13 of it: the spectra
/// of their bands far from the structure fall to a flat floor there (the
/// FFT solves' round-off), below a few singular values of real content;
/// 1e-12 keeps those and drops the floor, which makes both couplings rank
/// ≈ 16 on the moving-load case (250 × 1600 per block) instead of full.
const COUPLING_RANK_TOL: f64 = 1e-12;

/// One mirror block's structure coupling.
struct Block {
    /// S⁻¹ K_S (N_st,b × N_f).
    ks: Compressed,
    /// P = A⁻¹ a1 D_FS (N_f × N_st,b).
    p: Compressed,
}

/// The fast operator's fixed matrices.
pub struct FastHistory {
    nf: usize,
    a1: f64,
    a4: f64,
    surface: SurfaceInverse,
    blocks: [Block; 2],
    /// Numerical rank r of the far-side (Hankel) coupling.
    pub hankel_rank: usize,
    zone: Option<ZoneCorrection>,
}

impl FastHistory {
    /// Per block (symmetric, antisymmetric): structure elements, and the
    /// inner dimensions of the two couplings as applied.
    pub fn coupling_ranks(&self) -> [(usize, usize, usize); 2] {
        [0, 1].map(|k| {
            let b = &self.blocks[k];
            (b.p.ncols(), b.ks.inner(), b.p.inner())
        })
    }
}

/// What the fast operator computes once besides its own matrices.
pub struct FastSetup {
    /// The operator.
    pub history: FastHistory,
    /// C = M⁻¹ G̃, joined (N × M_f).
    pub c: Mat<f64>,
    /// The consistent start's map Q̈(0) → Φ̇ on the structure's elements.
    pub added_mass_map: Mat<f64>,
}

/// Per-step scratch of the fast operator (allocated once).
#[derive(Debug, Clone)]
pub struct FastWork {
    packed: Vec<Complex>,
    solved: Vec<Complex>,
    scratch: Scratch,
    u: [Vec<f64>; 2],
    qz: [Vec<f64>; 2],
    c: [Vec<f64>; 2],
    tmp: Vec<f64>,
    /// w' = D⁻¹ w per block and u[Z] (zone only).
    wz: [Vec<f64>; 2],
    cz: Vec<f64>,
}

impl FastHistory {
    /// Build for `mesh` with kernel length `r0` (m), gravity (m/s²), the
    /// time scheme, G̃ (N × M_f), whether the consistent start's
    /// added-mass map is wanted and the absorbing zone's columns with their
    /// extra scale e_j (column j of G scaled by w4 + e_j, D12).
    pub fn build(
        mesh: &Mesh,
        r0: f64,
        gravity: f64,
        scheme: &Scheme,
        gtilde: &Mat<f64>,
        consistent_start: bool,
        zone: Option<(&[usize], Vec<f64>)>,
    ) -> Result<FastSetup, FastError> {
        applicability(mesh).map_err(FastError::Inapplicable)?;
        let n = mesh.len();
        let nf = mesh.free_per_side;
        let mirror = Mirror { n };
        let sizes = [mirror.n_sym(), mirror.n_anti()];
        // a4 is the weight of G in the step's matrix: Newmark's a4, or
        // generalized-α's κ a4 (src/time/scheme.rs).
        let (a1, a4) = (scheme.a1, scheme.w4);
        let g = gravity;

        // The free-surface kernels of one side: T (Toeplitz), K (Hankel),
        // from the collinear closed form in a form free of cancellation.
        let ln_r0 = r0.ln();
        let els = &mesh.elements;
        let len = els[0].length;
        let t_l: Vec<f64> = (0..nf)
            .map(|k| collinear_single(k as f64 * len, len, ln_r0))
            .collect();
        let h_l: Vec<f64> = (0..2 * nf - 1)
            .map(|m| {
                let i = m.min(nf - 1);
                let d = els[n - 1 - (m - i)].centre[0] - els[i].centre[0];
                collinear_single(d, len, ln_r0)
            })
            .collect();
        let (us, vs) = hankel_cross(&h_l, nf, 1e-15, nf.min(200));
        let rank = us.len();
        let u = Mat::from_fn(nf, rank, |i, j| us[j][i]);
        let v = Mat::from_fn(nf, rank, |i, j| vs[j][i]);

        // A = (a4/g)(T ± K) − π a1 I.
        let t_m: Vec<f64> = t_l
            .iter()
            .enumerate()
            .map(|(k, &t)| a4 / g * t - if k == 0 { PI * a1 } else { 0.0 })
            .collect();
        let surface = SurfaceInverse::new(&t_m, &u, &v, a4 / g, "a4 G + a1 H on the free surface")?;
        let zone = match zone {
            Some((idx, extra)) if !idx.is_empty() => {
                Some(ZoneCorrection::new(&surface, idx, &extra, a1, a4)?)
            }
            _ => None,
        };
        // A_z⁻¹ B per block (A⁻¹ without a zone).
        let solve_a = |b: [&Mat<f64>; 2]| {
            let mut z = surface.solve_columns(b);
            if let Some(zc) = &zone {
                zc.correct_columns(&mut z);
            }
            z
        };
        let col_scale = |j: usize| match &zone {
            Some(zc) => 1.0 / zc.dinv[j],
            None => a4,
        };

        // Structure blocks of the layers (rows and columns up to the
        // symmetric block's size; the antisymmetric block drops the middle
        // element where there is one).
        let nb = sizes[0];
        let (l_sf, d_sf): (Vec<_>, Vec<_>) = split_layers(mesh, r0, nf..nb, 0..nf, true)
            .into_iter()
            .unzip();
        let d_fs: Vec<_> = split_layers(mesh, r0, 0..nf, nf..nb, false)
            .into_iter()
            .map(|(_, d)| d)
            .collect();
        let d_ss: Vec<_> = split_layers(mesh, r0, nf..nb, nf..nb, false)
            .into_iter()
            .map(|(_, d)| d)
            .collect();
        let m_sf: Vec<Mat<f64>> = (0..2)
            .map(|k| {
                Mat::from_fn(l_sf[k].nrows(), nf, |i, j| {
                    if zone.is_some() {
                        col_scale(j) / g * l_sf[k][(i, j)] + a1 * d_sf[k][(i, j)]
                    } else {
                        a4 / g * l_sf[k][(i, j)] + a1 * d_sf[k][(i, j)]
                    }
                })
            })
            .collect();
        let m_fs: Vec<Mat<f64>> = (0..2)
            .map(|k| Mat::from_fn(nf, d_fs[k].ncols(), |i, j| a1 * d_fs[k][(i, j)]))
            .collect();
        let p = solve_a([&m_fs[0], &m_fs[1]]);
        let m_sf_t = [
            m_sf[0].transpose().to_owned(),
            m_sf[1].transpose().to_owned(),
        ];
        let w_t = surface.solve_columns([&m_sf_t[0], &m_sf_t[1]]);
        let mut schur = Vec::new();
        let mut blocks = Vec::new();
        for k in 0..2 {
            let ns = d_ss[k].nrows();
            let mp = product(m_sf[k].as_ref(), p[k].as_ref());
            let sc = Mat::from_fn(ns, ns, |i, j| a1 * d_ss[k][(i, j)] - mp[(i, j)]);
            let lu = Lu::new(sc).ok_or(FastError::Singular {
                what: "the structure's Schur complement",
                why: "a zero pivot".into(),
            })?;
            let kmat = match &zone {
                // M_SF A_z⁻¹ from M_SF A⁻¹; applied to w' = D⁻¹ w.
                Some(zc) => {
                    let mut xa = w_t[k].transpose().to_owned();
                    zc.correct_rows(k, &m_sf[k], &mut xa);
                    Mat::from_fn(ns, nf, |i, j| -a1 * (d_sf[k][(i, j)] + PI * xa[(i, j)]))
                }
                None => Mat::from_fn(ns, nf, |i, j| {
                    -(a1 / a4) * (d_sf[k][(i, j)] + PI * w_t[k][(j, i)])
                }),
            };
            let ks = lu.solve(kmat.as_ref());
            schur.push(lu);
            blocks.push((ks, p[k].clone()));
        }

        // C = M⁻¹ G̃ by the same elimination, block by block.
        let (gt_sym, gt_anti) = mirror.split_columns(gtilde);
        let gt = [&gt_sym, &gt_anti];
        let nmodes = gtilde.ncols();
        let gt_f: Vec<Mat<f64>> = (0..2)
            .map(|k| Mat::from_fn(nf, nmodes, |i, j| gt[k][(i, j)]))
            .collect();
        let tf = solve_a([&gt_f[0], &gt_f[1]]);
        let mut c_blocks = Vec::new();
        for k in 0..2 {
            let nb = sizes[k];
            let ns = nb - nf;
            let mt = product(m_sf[k].as_ref(), tf[k].as_ref());
            let rhs = Mat::from_fn(ns, nmodes, |i, j| gt[k][(nf + i, j)] - mt[(i, j)]);
            let ys = schur[k].solve(rhs.as_ref());
            let py = product(blocks[k].1.as_ref(), ys.as_ref());
            c_blocks.push(Mat::from_fn(nb, nmodes, |i, j| {
                if i < nf {
                    tf[k][(i, j)] - py[(i, j)]
                } else {
                    ys[(i - nf, j)]
                }
            }));
        }
        let c = mirror.join_columns(&c_blocks[0], &c_blocks[1]);

        // Consistent start: A_c = [G_free | H_structure], FF block (T ± K)/g.
        let st = mesh.structure_range();
        let added_mass_map = if consistent_start {
            // (L/g)⁻¹ = g L⁻¹: factorise L itself, whatever the size of g.
            let surf_c = SurfaceInverse::new(
                &t_l,
                &u,
                &v,
                1.0,
                "G on the free surface (consistent start)",
            )?;
            let scaled = |m: [Mat<f64>; 2]| {
                m.map(|m| Mat::from_fn(m.nrows(), m.ncols(), |i, j| g * m[(i, j)]))
            };
            let pc = scaled(surf_c.solve_columns([&d_fs[0], &d_fs[1]]));
            let tc = scaled(surf_c.solve_columns([&gt_f[0], &gt_f[1]]));
            let mut s_blocks = Vec::new();
            for k in 0..2 {
                let nb = sizes[k];
                let ns = nb - nf;
                let lg = Mat::from_fn(ns, nf, |i, j| l_sf[k][(i, j)] / g);
                let lp = product(lg.as_ref(), pc[k].as_ref());
                let sc = Mat::from_fn(ns, ns, |i, j| d_ss[k][(i, j)] - lp[(i, j)]);
                let lu = Lu::new(sc).ok_or(FastError::Singular {
                    what: "A (consistent start)",
                    why: "the structure's Schur complement has a zero pivot".into(),
                })?;
                let lt = product(lg.as_ref(), tc[k].as_ref());
                let rhs = Mat::from_fn(ns, nmodes, |i, j| gt[k][(nf + i, j)] - lt[(i, j)]);
                let ys = lu.solve(rhs.as_ref());
                s_blocks.push(Mat::from_fn(nb, nmodes, |i, j| {
                    if i < nf {
                        0.0
                    } else {
                        ys[(i - nf, j)]
                    }
                }));
            }
            let s_full = mirror.join_columns(&s_blocks[0], &s_blocks[1]);
            Mat::from_fn(st.len(), nmodes, |i, j| s_full[(st.start + i, j)])
        } else {
            Mat::zeros(st.len(), nmodes)
        };
        let mut blocks = blocks.into_iter().map(|(ks, p)| Block {
            ks: Compressed::new(ks, COUPLING_RANK_TOL),
            p: Compressed::new(p, COUPLING_RANK_TOL),
        });
        let (b0, b1) = (blocks.next().expect("sym"), blocks.next().expect("anti"));
        Ok(FastSetup {
            history: FastHistory {
                nf,
                a1,
                a4,
                surface,
                blocks: [b0, b1],
                hankel_rank: rank,
                zone,
            },
            c,
            added_mass_map,
        })
    }

    /// Scratch for [`FastHistory::respond`].
    pub fn work(&self) -> FastWork {
        let nf = self.nf;
        let r = self.surface.v.ncols();
        FastWork {
            packed: vec![Complex::default(); nf],
            solved: vec![Complex::default(); nf],
            scratch: self.surface.tinv.scratch(),
            u: [vec![0.0; nf], vec![0.0; nf]],
            qz: [vec![0.0; r], vec![0.0; r]],
            c: [vec![0.0; r], vec![0.0; r]],
            tmp: vec![
                0.0;
                self.nf.max(
                    self.blocks
                        .iter()
                        .map(|b| b.ks.inner().max(b.p.inner()))
                        .max()
                        .unwrap_or(0)
                )
            ],
            wz: match &self.zone {
                Some(_) => [vec![0.0; nf], vec![0.0; nf]],
                None => [Vec::new(), Vec::new()],
            },
            cz: vec![0.0; self.zone.as_ref().map_or(0, |z| z.idx.len())],
        }
    }

    /// `y = M⁻¹ G w` per mirror block: `w` on the block's free surface
    /// (N_f each), `y` on the whole block.
    pub fn respond(
        &self,
        w_sym: &[f64],
        w_anti: &[f64],
        y_sym: &mut [f64],
        y_anti: &mut [f64],
        work: &mut FastWork,
    ) {
        if let Some(zc) = &self.zone {
            return self.respond_zone(zc, w_sym, w_anti, y_sym, y_anti, work);
        }
        let nf = self.nf;
        for (i, p) in work.packed.iter_mut().enumerate() {
            *p = Complex {
                re: w_sym[i],
                im: w_anti[i],
            };
        }
        self.surface_solve(work);
        let ws = [w_sym, w_anti];
        let ys = [y_sym, y_anti];
        for (k, y) in ys.into_iter().enumerate() {
            let u = &mut work.u[k];
            let b = &self.blocks[k];
            let (yf, yst) = y.split_at_mut(nf);
            b.ks.apply(yst, ws[k], &mut work.tmp, 1.0, false);
            let k_pi = PI * self.a1;
            let inv_a4 = 1.0 / self.a4;
            for i in 0..nf {
                yf[i] = (ws[k][i] + k_pi * u[i]) * inv_a4;
            }
            b.p.apply(yf, yst, &mut work.tmp, -1.0, true);
        }
    }
}

impl FastHistory {
    /// u = A⁻¹ w for both blocks, w packed as sym + i·anti in
    /// `work.packed`: one complex T⁻¹ application, then Woodbury's
    /// correction by the Hankel part, u = T⁻¹w − Y R Vᵀ T⁻¹w, into `work.u`.
    fn surface_solve(&self, work: &mut FastWork) {
        let sf = &self.surface;
        sf.tinv
            .apply(&work.packed, &mut work.solved, &mut work.scratch);
        let [u0, u1] = &mut work.u;
        for (i, z) in work.solved.iter().enumerate() {
            u0[i] = z.re;
            u1[i] = z.im;
        }
        for k in 0..2 {
            let u = &mut work.u[k];
            matvec(&mut work.qz[k], sf.v.transpose(), u);
            matvec(&mut work.c[k], sf.r[k].as_ref(), &work.qz[k]);
            matvec_add(u, sf.y.as_ref(), &work.c[k], -1.0);
        }
    }

    /// [`FastHistory::respond`] with the absorbing zone: w' = D⁻¹ w,
    /// u = A_z⁻¹ w', y_S = S⁻¹K_S w', y_F = w' + πa1 u − P y_S.
    fn respond_zone(
        &self,
        zc: &ZoneCorrection,
        w_sym: &[f64],
        w_anti: &[f64],
        y_sym: &mut [f64],
        y_anti: &mut [f64],
        work: &mut FastWork,
    ) {
        let nf = self.nf;
        for i in 0..nf {
            work.wz[0][i] = w_sym[i] * zc.dinv[i];
            work.wz[1][i] = w_anti[i] * zc.dinv[i];
        }
        for (i, p) in work.packed.iter_mut().enumerate() {
            *p = Complex {
                re: work.wz[0][i],
                im: work.wz[1][i],
            };
        }
        self.surface_solve(work);
        let ys = [y_sym, y_anti];
        for (k, y) in ys.into_iter().enumerate() {
            let u = &mut work.u[k];
            // The zone: u ← u − W u[Z].
            for (c, &i) in work.cz.iter_mut().zip(&zc.idx) {
                *c = u[i];
            }
            matvec_add(u, zc.w[k].as_ref(), &work.cz, -1.0);
            let b = &self.blocks[k];
            let wz = &work.wz[k];
            let (yf, yst) = y.split_at_mut(nf);
            b.ks.apply(yst, wz, &mut work.tmp, 1.0, false);
            let k_pi = PI * self.a1;
            for i in 0..nf {
                yf[i] = wz[i] + k_pi * u[i];
            }
            b.p.apply(yf, yst, &mut work.tmp, -1.0, true);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::WettedSurface;

    #[test]
    fn applies_to_the_landing_mesh_and_names_what_breaks_it() {
        let mut mesh = Mesh::landing(15.0, 0.05, 40, 50, 0.375, WettedSurface::Draft);
        assert!(applicability(&mesh).is_ok());
        // A free-surface element of another length.
        let e = mesh.elements[3];
        mesh.elements[3] =
            crate::water::mesh::Element::new(e.start, [e.end[0] + 0.1, e.end[1]], e.normal, e.kind);
        let why = applicability(&mesh).unwrap_err();
        assert!(why.contains("element 3") && why.contains("equal"), "{why}");
        // Off the waterline.
        let mut mesh = Mesh::landing(15.0, 0.05, 40, 50, 0.375, WettedSurface::Draft);
        let e = mesh.elements[0];
        mesh.elements[0] =
            crate::water::mesh::Element::new([e.start[0], -0.1], e.end, e.normal, e.kind);
        assert!(applicability(&mesh).unwrap_err().contains("Z = 0"));
    }

    #[test]
    fn collinear_single_layer_matches_the_closed_form() {
        let (len, ln_r0) = (0.375, 1.7f64.ln());
        for d in [0.0, 0.375, 0.75, 3.0, 40.0] {
            let p = [d, 0.0];
            let e = crate::water::mesh::Element::new(
                [-0.5 * len, 0.0],
                [0.5 * len, 0.0],
                [0.0, 1.0],
                ElementKind::FreeSurface,
            );
            let reference = element_integrals(p, &e).0 - len * ln_r0;
            let fast = collinear_single(d, len, ln_r0);
            assert!(
                (fast - reference).abs() < 1e-14 * (1.0 + reference.abs()),
                "{d}: {fast} vs {reference}"
            );
        }
    }
}
