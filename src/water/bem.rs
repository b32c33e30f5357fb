//! Boundary-element matrices of the water (paper eq. 37–39, docs/model.md §5).
//!
//! With the kernel ln(r/R0) (D11), the single layer L_ij = ∫_{l_j} ln(r_i/R0)
//! and the double layer D_ij = ∫_{l_j} ∂ln r_i/∂n − π δ_ij give the paper's
//! G = L[:, free]/g (zero columns on the structure) and H = D.
//!
//! The landing mesh is mirror-symmetric (element i ↔ N − 1 − i), so every
//! operator A commutes with the reflection and splits into a symmetric block
//! A₊ (pairs and the self-mirrored middle element) and an antisymmetric
//! block A₋ (pairs only): with s = (x_i + x_{N−1−i})/2, a = (x_i − x_{N−1−i})/2,
//! (A x) has symmetric part A₊ s and antisymmetric part A₋ a. The solver
//! works on the halves: a quarter of the storage and work of each factor.

use crate::water::green::Kernel;
use crate::water::mesh::{Element, Mesh};
use faer::Mat;
use rayon::prelude::*;
use std::f64::consts::PI;

/// Full single- and double-layer matrices `(L, D)` for any list of
/// elements: `L_ij = ∫_{l_j} ln(r_i/R0) dl`, `D_ij = ∫_{l_j} ∂ln r_i/∂n_q dl − π δ_ij`,
/// collocated at element centres. Used for checks on small boundaries; the
/// landing solver uses [`MirrorLayers`].
pub fn layers(elements: &[Element], r0: f64) -> (Mat<f64>, Mat<f64>) {
    layers_with(elements, &Kernel::deep(r0))
}

/// [`layers`] with any kernel (over a bed: with its image).
pub fn layers_with(elements: &[Element], kernel: &Kernel) -> (Mat<f64>, Mat<f64>) {
    let n = elements.len();
    let mut l = Mat::zeros(n, n);
    let mut d = Mat::zeros(n, n);
    for (j, e) in elements.iter().enumerate() {
        for (i, p) in elements.iter().enumerate() {
            let (il, id) = kernel.integrals(p.centre, e);
            l[(i, j)] = il;
            d[(i, j)] = id - if i == j { PI } else { 0.0 };
        }
    }
    (l, d)
}

/// The mirror map of a symmetric mesh: element `i` ↔ `n − 1 − i`.
#[derive(Debug, Clone, Copy)]
pub struct Mirror {
    /// Number of elements N.
    pub n: usize,
}

impl Mirror {
    /// Size of the symmetric block: ⌈N/2⌉ (pairs + the middle element).
    pub fn n_sym(&self) -> usize {
        self.n.div_ceil(2)
    }

    /// Size of the antisymmetric block: ⌊N/2⌋ (pairs).
    pub fn n_anti(&self) -> usize {
        self.n / 2
    }

    /// Split a full vector into its symmetric and antisymmetric parts.
    pub fn split(&self, x: &[f64], s: &mut [f64], a: &mut [f64]) {
        let n = self.n;
        for i in 0..n / 2 {
            let (p, q) = (x[i], x[n - 1 - i]);
            s[i] = 0.5 * (p + q);
            a[i] = 0.5 * (p - q);
        }
        if n % 2 == 1 {
            s[n / 2] = x[n / 2];
        }
    }

    /// Join symmetric and antisymmetric parts into a full vector.
    pub fn join(&self, s: &[f64], a: &[f64], x: &mut [f64]) {
        let n = self.n;
        for i in 0..n / 2 {
            x[i] = s[i] + a[i];
            x[n - 1 - i] = s[i] - a[i];
        }
        if n % 2 == 1 {
            x[n / 2] = s[n / 2];
        }
    }

    /// Split each column of a full N × k matrix: `(sym, anti)`.
    pub fn split_columns(&self, x: &Mat<f64>) -> (Mat<f64>, Mat<f64>) {
        let k = x.ncols();
        let mut s = Mat::zeros(self.n_sym(), k);
        let mut a = Mat::zeros(self.n_anti(), k);
        let mut col = vec![0.0; self.n];
        let (mut cs, mut ca) = (vec![0.0; self.n_sym()], vec![0.0; self.n_anti()]);
        for c in 0..k {
            for (i, v) in col.iter_mut().enumerate() {
                *v = x[(i, c)];
            }
            self.split(&col, &mut cs, &mut ca);
            for (i, &v) in cs.iter().enumerate() {
                s[(i, c)] = v;
            }
            for (i, &v) in ca.iter().enumerate() {
                a[(i, c)] = v;
            }
        }
        (s, a)
    }

    /// Join columns of `(sym, anti)` into a full N × k matrix.
    pub fn join_columns(&self, s: &Mat<f64>, a: &Mat<f64>) -> Mat<f64> {
        let k = s.ncols();
        let mut x = Mat::zeros(self.n, k);
        let mut col = vec![0.0; self.n];
        let (mut cs, mut ca) = (vec![0.0; self.n_sym()], vec![0.0; self.n_anti()]);
        for c in 0..k {
            for (i, v) in cs.iter_mut().enumerate() {
                *v = s[(i, c)];
            }
            for (i, v) in ca.iter_mut().enumerate() {
                *v = a[(i, c)];
            }
            self.join(&cs, &ca, &mut col);
            for (i, &v) in col.iter().enumerate() {
                x[(i, c)] = v;
            }
        }
        x
    }
}

/// Single and double layers of a mirror-symmetric mesh, reduced to their
/// symmetric (`*_sym`, ⌈N/2⌉ square) and antisymmetric (`*_anti`, ⌊N/2⌋
/// square) blocks. Only the rows of one half are ever integrated.
pub struct MirrorLayers {
    /// The mirror map.
    pub mirror: Mirror,
    /// L₊ (m).
    pub single_sym: Mat<f64>,
    /// D₊.
    pub double_sym: Mat<f64>,
    /// L₋ (m).
    pub single_anti: Mat<f64>,
    /// D₋.
    pub double_anti: Mat<f64>,
}

impl MirrorLayers {
    /// Integrate the reduced layers of `mesh` with kernel length `r0` (m)
    /// on infinitely deep water.
    pub fn new(mesh: &Mesh, r0: f64) -> MirrorLayers {
        MirrorLayers::with_kernel(mesh, &Kernel::deep(r0))
    }

    /// Integrate the reduced layers of `mesh` with `kernel`.
    pub fn with_kernel(mesh: &Mesh, kernel: &Kernel) -> MirrorLayers {
        let n = mesh.len();
        let mirror = Mirror { n };
        let (ns, na) = (mirror.n_sym(), mirror.n_anti());
        let els = &mesh.elements;
        // One row of the half: (L₊, D₊, L₋, D₋) entries for every column.
        let rows: Vec<[Vec<f64>; 4]> = (0..ns)
            .into_par_iter()
            .map(|i| {
                let p = els[i].centre;
                let entry = |j: usize| {
                    let (il, id) = kernel.integrals(p, &els[j]);
                    let diag = if i == j { PI } else { 0.0 };
                    (il, id - diag)
                };
                let mut ls = vec![0.0; ns];
                let mut ds = vec![0.0; ns];
                let mut la = vec![0.0; na];
                let mut da = vec![0.0; na];
                for j in 0..na {
                    let (l1, d1) = entry(j);
                    let (l2, d2) = entry(n - 1 - j);
                    ls[j] = l1 + l2;
                    ds[j] = d1 + d2;
                    la[j] = l1 - l2;
                    da[j] = d1 - d2;
                }
                if n % 2 == 1 {
                    let (l1, d1) = entry(n / 2);
                    ls[n / 2] = l1;
                    ds[n / 2] = d1;
                }
                [ls, ds, la, da]
            })
            .collect();
        let sym = |k: usize| Mat::from_fn(ns, ns, |i, j| rows[i][k][j]);
        let anti = |k: usize| Mat::from_fn(na, na, |i, j| rows[i][k][j]);
        MirrorLayers {
            mirror,
            single_sym: sym(0),
            double_sym: sym(1),
            single_anti: anti(2),
            double_anti: anti(3),
        }
    }
}
