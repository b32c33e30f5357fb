//! What a flat bed adds to the fast operator (D13): the image of the
//! kernel between the free surface's own elements. Both layers' image
//! terms depend on X only through X_p − X_q (same side: Toeplitz) and
//! X_p + X_q (one side against the other's mirror: Hankel), like the
//! direct single layer, so the free-surface block keeps its structure. What
//! changes is that the double layer no longer vanishes between collinear
//! elements: H_FF = −πI + Ĥ with Ĥ = T_H ± K_H smooth, applied by the FFT
//! ([`crate::water::fast`] has the algebra).

use crate::numerics::toeplitz::{Complex, Products, Scratch};
use crate::water::green::{element_integrals, Kernel};
use crate::water::mesh::Mesh;

/// The image terms among the free surface's elements of one side and
/// against the other side's mirror images.
pub struct ImageKernels {
    /// Single layer, Toeplitz first column (m).
    pub t_single: Vec<f64>,
    /// Single layer, Hankel sequence h_{i+j} (m).
    pub h_single: Vec<f64>,
    /// Double layer, Toeplitz first column.
    pub t_double: Vec<f64>,
    /// Double layer, Hankel sequence.
    pub h_double: Vec<f64>,
}

impl ImageKernels {
    /// The image terms of `kernel` on `mesh`'s free surface; None on deep
    /// water.
    pub fn new(mesh: &Mesh, kernel: &Kernel) -> Option<ImageKernels> {
        kernel.depth?;
        let (n, nf) = (mesh.len(), mesh.free_per_side);
        let els = &mesh.elements;
        let image = |i: usize, j: usize| {
            let (q, ln_len) = kernel.image(els[i].centre).expect("a bed");
            let (l, d) = element_integrals(q, &els[j]);
            (l - els[j].length * ln_len, d)
        };
        let (t_single, t_double) = (0..nf).map(|k| image(0, k)).unzip();
        let (h_single, h_double) = (0..2 * nf - 1)
            .map(|m| {
                let i = m.min(nf - 1);
                image(i, n - 1 - (m - i))
            })
            .unzip();
        Some(ImageKernels {
            t_single,
            h_single,
            t_double,
            h_double,
        })
    }
}

/// Ĥ w for both mirror blocks at once by the FFT.
pub struct ImageDoubleLayer {
    n: usize,
    products: Products,
}

/// Scratch of [`ImageDoubleLayer::apply`].
#[derive(Debug, Clone)]
pub struct ImageWork {
    t: Vec<Complex>,
    h: Vec<Complex>,
    scratch: Scratch,
}

impl ImageDoubleLayer {
    /// From the image kernels' double layer.
    pub fn new(k: &ImageKernels) -> ImageDoubleLayer {
        ImageDoubleLayer {
            n: k.t_double.len(),
            products: Products::new(&k.t_double, &k.h_double),
        }
    }

    /// Scratch for [`ImageDoubleLayer::apply`].
    pub fn work(&self) -> ImageWork {
        let n = self.n;
        ImageWork {
            t: vec![Complex::default(); n],
            h: vec![Complex::default(); n],
            scratch: self.products.scratch(),
        }
    }

    /// `packed ← (H_FF w_s) + i (H_FF w_a)` from `packed = w_s + i w_a`:
    /// H_FF = −πI + T_H + s K_H, s = +1 on the symmetric block, −1 on the
    /// antisymmetric one.
    pub fn apply(&self, packed: &mut [Complex], work: &mut ImageWork) {
        self.products
            .toeplitz(packed, &mut work.t, &mut work.scratch);
        self.products.hankel(packed, &mut work.h, &mut work.scratch);
        let pi = std::f64::consts::PI;
        for ((p, t), h) in packed.iter_mut().zip(&work.t).zip(&work.h) {
            p.re = -pi * p.re + t.re + h.re;
            p.im = -pi * p.im + t.im - h.im;
        }
    }
}
