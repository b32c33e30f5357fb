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
use crate::numerics::toeplitz::{hankel_cross, Complex, Scratch};
use crate::time::scheme::Scheme;
use crate::water::bem::Mirror;
use crate::water::fast_bed::{ImageDoubleLayer, ImageKernels, ImageWork};
pub use crate::water::fast_surface::FastError;
use crate::water::fast_surface::{SurfaceInverse, ZoneCorrection};
use crate::water::green::Kernel;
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
    kernel: &Kernel,
    rows: std::ops::Range<usize>,
    cols: std::ops::Range<usize>,
    single: bool,
) -> [(Mat<f64>, Mat<f64>); 2] {
    let n = mesh.len();
    let els = &mesh.elements;
    let entry = |i: usize, j: usize| {
        let diag = if i == j { PI } else { 0.0 };
        if single {
            let (il, id) = kernel.integrals(els[i].centre, &els[j]);
            (il, id - diag)
        } else {
            (0.0, kernel.double_layer(els[i].centre, &els[j]) - diag)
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

/// Singular values of S⁻¹K_S and P below this fraction of the largest are
/// dropped. Their entries are computed to about 1e-13 of it: the spectra
/// of their bands far from the structure fall to a flat floor there (the
/// FFT solves' round-off), below a few singular values of real content;
/// 1e-12 keeps those and drops the floor, which makes both couplings rank
/// ≈ 16 on the moving-load case (250 × 1600 per block) instead of full.
const COUPLING_RANK_TOL: f64 = 1e-12;

/// One mirror block's structure coupling.
struct Block {
    /// S⁻¹ K_S (N_st,b × N_f); over a bed, where the step does not fold
    /// A⁻¹ into it, None (`Bed` holds its two parts).
    ks: Option<Compressed>,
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
    bed: Option<Bed>,
}

/// What a bed adds (fast_bed.rs): Ĥ by the FFT, and per block S⁻¹D_SF and
/// S⁻¹M_SF in place of their deep-water combination S⁻¹K_S.
struct Bed {
    double: ImageDoubleLayer,
    blocks: [[Compressed; 2]; 2],
}

impl FastHistory {
    /// Per block (symmetric, antisymmetric): structure elements, and the
    /// inner dimensions of the two couplings as applied.
    pub fn coupling_ranks(&self) -> [(usize, usize, usize); 2] {
        [0, 1].map(|k| {
            let b = &self.blocks[k];
            let ks = match (&b.ks, &self.bed) {
                (Some(ks), _) => ks.inner(),
                (None, Some(bed)) => bed.blocks[k][0].inner(),
                (None, None) => 0,
            };
            (b.p.ncols(), ks, b.p.inner())
        })
    }
}

/// What the fast operator computes once besides its own matrices.
pub struct FastSetup {
    /// The operator.
    pub history: FastHistory,
    /// C = M⁻¹ G̃, joined (N × M_f).
    pub c: Mat<f64>,
    /// M⁻¹ B of the `forcing` columns B (N × any), if given.
    pub forced: Option<Mat<f64>>,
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
    /// Over a bed: Ĥ's scratch, w̃ per block, and room for the couplings.
    bed: Option<(ImageWork, [Vec<f64>; 2], Vec<f64>)>,
}

impl FastHistory {
    /// Build for `mesh` with `kernel` (its length R0 and any bed), gravity (m/s²), the
    /// time scheme, G̃ (N × M_f), whether the consistent start's
    /// added-mass map is wanted, the absorbing zone's columns with their
    /// extra scale e_j (column j of G scaled by w4 + e_j, D12) and any
    /// further right sides to solve M x = b for (the incident waves').
    #[allow(clippy::too_many_arguments)] // each is one of the operator's distinct inputs
    pub fn build(
        mesh: &Mesh,
        kernel: &Kernel,
        gravity: f64,
        scheme: &Scheme,
        gtilde: &Mat<f64>,
        consistent_start: bool,
        zone: Option<(&[usize], Vec<f64>)>,
        forcing: Option<&Mat<f64>>,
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
        let ln_r0 = kernel.ln_length();
        let els = &mesh.elements;
        let len = els[0].length;
        let mut t_l: Vec<f64> = (0..nf)
            .map(|k| collinear_single(k as f64 * len, len, ln_r0))
            .collect();
        let mut h_l: Vec<f64> = (0..2 * nf - 1)
            .map(|m| {
                let i = m.min(nf - 1);
                let d = els[n - 1 - (m - i)].centre[0] - els[i].centre[0];
                collinear_single(d, len, ln_r0)
            })
            .collect();
        // Over a bed: the image terms, both layers (fast_bed.rs).
        let image = ImageKernels::new(mesh, kernel);
        if let Some(im) = &image {
            t_l.iter_mut().zip(&im.t_single).for_each(|(t, x)| *t += x);
            h_l.iter_mut().zip(&im.h_single).for_each(|(h, x)| *h += x);
        }
        let cross = |h: &[f64]| {
            let (us, vs) = hankel_cross(h, nf, 1e-15, nf.min(200));
            let rank = us.len();
            (
                Mat::from_fn(nf, rank, |i, j| us[j][i]),
                Mat::from_fn(nf, rank, |i, j| vs[j][i]),
            )
        };
        // K of the single layer (G's free-surface block), and of A.
        let (u, v) = cross(&h_l);
        let (u_a, v_a) = match &image {
            None => (u.clone(), v.clone()),
            Some(im) => {
                let h_a: Vec<f64> = (h_l.iter().zip(&im.h_double))
                    .map(|(l, d)| l + g * a1 / a4 * d)
                    .collect();
                cross(&h_a)
            }
        };
        let rank = u_a.ncols();

        // A = (a4/g)(T ± K) − π a1 I; over a bed + a1 (T_H ± K_H).
        let t_m: Vec<f64> = t_l
            .iter()
            .enumerate()
            .map(|(k, &t)| {
                let bed = image.as_ref().map_or(0.0, |im| a1 * im.t_double[k]);
                match &image {
                    None => a4 / g * t - if k == 0 { PI * a1 } else { 0.0 },
                    Some(_) => a4 / g * t + bed - if k == 0 { PI * a1 } else { 0.0 },
                }
            })
            .collect();
        let surface =
            SurfaceInverse::new(&t_m, &u_a, &v_a, a4 / g, "a4 G + a1 H on the free surface")?;
        let image_double = image.as_ref().map(ImageDoubleLayer::new);
        let zone = match zone {
            Some((idx, extra)) if !idx.is_empty() => {
                // Over a bed the zone's columns of H_FF carry Ĥ too.
                let hhat = image.as_ref().map(|im| {
                    let col = |sign: f64| {
                        Mat::from_fn(nf, idx.len(), |i, j| {
                            let c = idx[j];
                            im.t_double[i.abs_diff(c)] + sign * im.h_double[i + c]
                        })
                    };
                    [col(1.0), col(-1.0)]
                });
                Some(ZoneCorrection::new(&surface, idx, &extra, a1, a4, hhat)?)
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
        let (l_sf, d_sf): (Vec<_>, Vec<_>) = split_layers(mesh, kernel, nf..nb, 0..nf, true)
            .into_iter()
            .unzip();
        let d_fs: Vec<_> = split_layers(mesh, kernel, 0..nf, nf..nb, false)
            .into_iter()
            .map(|(_, d)| d)
            .collect();
        let d_ss: Vec<_> = split_layers(mesh, kernel, nf..nb, nf..nb, false)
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
        // M_SF A⁻¹ for S⁻¹K_S: deep water only (over a bed the step applies
        // S⁻¹D_SF and S⁻¹M_SF instead).
        let w_t = image
            .is_none()
            .then(|| surface.solve_columns([&m_sf_t[0], &m_sf_t[1]]));
        let mut schur = Vec::new();
        let mut blocks = Vec::new();
        let mut bed_blocks = Vec::new();
        for k in 0..2 {
            let ns = d_ss[k].nrows();
            let mp = product(m_sf[k].as_ref(), p[k].as_ref());
            let sc = Mat::from_fn(ns, ns, |i, j| a1 * d_ss[k][(i, j)] - mp[(i, j)]);
            let lu = Lu::new(sc).ok_or(FastError::Singular {
                what: "the structure's Schur complement",
                why: "a zero pivot".into(),
            })?;
            let ks = w_t.as_ref().map(|w_t| {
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
                lu.solve(kmat.as_ref())
            });
            if image.is_some() {
                // Over a bed: y_S = −a1 (S⁻¹D_SF w̃ − S⁻¹M_SF u), u = A⁻¹ H_FF w̃.
                bed_blocks.push([
                    Compressed::new(lu.solve(d_sf[k].as_ref()), COUPLING_RANK_TOL),
                    Compressed::new(lu.solve(m_sf[k].as_ref()), COUPLING_RANK_TOL),
                ]);
            }
            schur.push(lu);
            blocks.push((ks, p[k].clone()));
        }

        // M⁻¹ B by the same elimination, block by block: C = M⁻¹ G̃, and
        // the incident waves' forcing where there are waves.
        let solve_m = |rhs: &Mat<f64>| -> Mat<f64> {
            let (b_sym, b_anti) = mirror.split_columns(rhs);
            let b = [&b_sym, &b_anti];
            let ncol = rhs.ncols();
            let b_f: Vec<Mat<f64>> = (0..2)
                .map(|k| Mat::from_fn(nf, ncol, |i, j| b[k][(i, j)]))
                .collect();
            let tf = solve_a([&b_f[0], &b_f[1]]);
            let mut out = Vec::new();
            for k in 0..2 {
                let nb = sizes[k];
                let ns = nb - nf;
                let mt = product(m_sf[k].as_ref(), tf[k].as_ref());
                let rhs = Mat::from_fn(ns, ncol, |i, j| b[k][(nf + i, j)] - mt[(i, j)]);
                let ys = schur[k].solve(rhs.as_ref());
                let py = product(blocks[k].1.as_ref(), ys.as_ref());
                out.push(Mat::from_fn(nb, ncol, |i, j| {
                    if i < nf {
                        tf[k][(i, j)] - py[(i, j)]
                    } else {
                        ys[(i - nf, j)]
                    }
                }));
            }
            mirror.join_columns(&out[0], &out[1])
        };
        let c = solve_m(gtilde);
        let forced = forcing.map(solve_m);
        let (gt_sym, gt_anti) = mirror.split_columns(gtilde);
        let gt = [&gt_sym, &gt_anti];
        let nmodes = gtilde.ncols();
        let gt_f: Vec<Mat<f64>> = (0..2)
            .map(|k| Mat::from_fn(nf, nmodes, |i, j| gt[k][(i, j)]))
            .collect();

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
            ks: ks.map(|ks| Compressed::new(ks, COUPLING_RANK_TOL)),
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
                bed: image_double.map(|double| {
                    let mut b = bed_blocks.into_iter();
                    Bed {
                        double,
                        blocks: [b.next().expect("sym"), b.next().expect("anti")],
                    }
                }),
            },
            c,
            forced,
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
                        .map(|b| b.ks.as_ref().map_or(0, Compressed::inner).max(b.p.inner()))
                        .max()
                        .unwrap_or(0)
                )
            ],
            wz: match &self.zone {
                Some(_) => [vec![0.0; nf], vec![0.0; nf]],
                None => [Vec::new(), Vec::new()],
            },
            cz: vec![0.0; self.zone.as_ref().map_or(0, |z| z.idx.len())],
            bed: self.bed.as_ref().map(|b| {
                (
                    b.double.work(),
                    [vec![0.0; nf], vec![0.0; nf]],
                    vec![
                        0.0;
                        b.blocks
                            .iter()
                            .flatten()
                            .map(|c| c.inner())
                            .max()
                            .unwrap_or(0)
                            .max(nf)
                    ],
                )
            }),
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
        if let Some(bed) = &self.bed {
            return self.respond_bed(bed, w_sym, w_anti, y_sym, y_anti, work);
        }
        if let Some(zc) = &self.zone {
            return self.respond_zone(zc, w_sym, w_anti, y_sym, y_anti, work);
        }
        let nf = self.nf;
        pack(&mut work.packed, w_sym, w_anti);
        self.surface_solve(work);
        let ws = [w_sym, w_anti];
        let ys = [y_sym, y_anti];
        for (k, y) in ys.into_iter().enumerate() {
            let u = &mut work.u[k];
            let b = &self.blocks[k];
            let (yf, yst) = y.split_at_mut(nf);
            let ks = b.ks.as_ref().expect("deep water's S⁻¹K_S");
            ks.apply(yst, ws[k], &mut work.tmp, 1.0, false);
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

    /// [`FastHistory::respond`] over a bed, with or without the zone. With
    /// w̃ = D⁻¹ w (D = a4, or a4 + e_j on the zone's columns) the step is
    /// y = w̃ − a1 M⁻¹ H[:, F] w̃, and by the Schur complement
    /// u = A_z⁻¹ H_FF w̃ (H_FF = −πI + Ĥ), y_S = −a1 (S⁻¹D_SF w̃ − S⁻¹M_SF u),
    /// y_F = w̃ − a1 u − P y_S. On deep water Ĥ = 0 and this is
    /// [`FastHistory::respond`]'s algebra with A⁻¹ folded into K_S.
    fn respond_bed(
        &self,
        bed: &Bed,
        w_sym: &[f64],
        w_anti: &[f64],
        y_sym: &mut [f64],
        y_anti: &mut [f64],
        work: &mut FastWork,
    ) {
        let nf = self.nf;
        {
            let (image_work, wt, _) = work.bed.as_mut().expect("a bed's scratch");
            for i in 0..nf {
                let d = self.zone.as_ref().map_or(1.0 / self.a4, |z| z.dinv[i]);
                wt[0][i] = w_sym[i] * d;
                wt[1][i] = w_anti[i] * d;
            }
            pack(&mut work.packed, &wt[0], &wt[1]);
            bed.double.apply(&mut work.packed, image_work);
        }
        self.surface_solve(work);
        let (_, wt, tmp) = work.bed.as_mut().expect("a bed's scratch");
        let ys = [y_sym, y_anti];
        for (k, y) in ys.into_iter().enumerate() {
            let u = &mut work.u[k];
            if let Some(zc) = &self.zone {
                zc.correct(k, u, &mut work.cz);
            }
            let [kd, km] = &bed.blocks[k];
            let (yf, yst) = y.split_at_mut(nf);
            kd.apply(yst, &wt[k], tmp, -self.a1, false);
            km.apply(yst, u, tmp, self.a1, true);
            for i in 0..nf {
                yf[i] = wt[k][i] - self.a1 * u[i];
            }
            self.blocks[k].p.apply(yf, yst, tmp, -1.0, true);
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
        pack(&mut work.packed, &work.wz[0], &work.wz[1]);
        self.surface_solve(work);
        let ys = [y_sym, y_anti];
        for (k, y) in ys.into_iter().enumerate() {
            let u = &mut work.u[k];
            zc.correct(k, u, &mut work.cz);
            let b = &self.blocks[k];
            let wz = &work.wz[k];
            let (yf, yst) = y.split_at_mut(nf);
            let ks = b.ks.as_ref().expect("deep water's S⁻¹K_S");
            ks.apply(yst, wz, &mut work.tmp, 1.0, false);
            let k_pi = PI * self.a1;
            for i in 0..nf {
                yf[i] = wz[i] + k_pi * u[i];
            }
            b.p.apply(yf, yst, &mut work.tmp, -1.0, true);
        }
    }
}

/// Two real vectors as one complex one, `s + i a`, for the FFT solves.
fn pack(packed: &mut [Complex], s: &[f64], a: &[f64]) {
    for ((p, &re), &im) in packed.iter_mut().zip(s).zip(a) {
        *p = Complex { re, im };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::WettedSurface;
    use crate::water::green::element_integrals;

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
