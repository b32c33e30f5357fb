//! The single layer of deep water on a plane grid: `φ = S φ_n`, with
//! `S_ij = (1/2π) ∫∫_{panel j} dS / |c_i − q|` at panel i's centre c_i.
//!
//! The panel integral is exact: over a rectangle [u₁, u₂] × [v₁, v₂] of
//! offsets from the field point, ∫∫ du dv / √(u² + v²) is the four-corner
//! sum of `F(u, v) = u asinh(v/|u|) + v asinh(u/|v|)` (∂²F/∂u∂v = 1/r; the
//! asinh form has no cancellation, and u asinh(v/|u|) → 0 as u → 0). At a
//! panel's own centre it is 4h asinh 1 = 4h ln(1 + √2).

use crate::numerics::toeplitz::{smooth_size, Complex, Fft};
use crate::water::plane::bed::image_table;
use crate::water::plane::grid::PlaneGrid;
use std::f64::consts::PI;

/// `∫∫ du dv / √(u² + v²)` over `[u1, u2] × [v1, v2]` (m), exact.
pub fn rectangle_inverse_distance(u1: f64, u2: f64, v1: f64, v2: f64) -> f64 {
    fn f(u: f64, v: f64) -> f64 {
        let a = if u == 0.0 {
            0.0
        } else {
            u * (v / u.abs()).asinh()
        };
        let b = if v == 0.0 {
            0.0
        } else {
            v * (u / v.abs()).asinh()
        };
        a + b
    }
    f(u2, v2) - f(u1, v2) - f(u2, v1) + f(u1, v1)
}

/// The kernel by offset: `t[di · ny + dj]` = S between panels `di`, `dj`
/// apart (in panels, both ≥ 0; S is even in each), m.
fn offset_table(grid: &PlaneGrid) -> Vec<f64> {
    let h = grid.panel;
    let mut t = Vec::with_capacity(grid.len());
    for di in 0..grid.nx {
        for dj in 0..grid.ny {
            let (u, v) = (di as f64 * h, dj as f64 * h);
            t.push(
                rectangle_inverse_distance(u - 0.5 * h, u + 0.5 * h, v - 0.5 * h, v + 0.5 * h)
                    / (2.0 * PI),
            );
        }
    }
    t
}

/// S + the bed's images and constant by offset (m), a bed `depth` m down
/// ([`crate::water::plane::bed`]).
fn bed_table(grid: &PlaneGrid, depth: f64) -> Vec<f64> {
    offset_table(grid)
        .iter()
        .zip(image_table(grid, depth))
        .map(|(s, b)| s + b)
        .collect()
}

/// The dense single-layer matrix (the reference), row-major, `N × N`.
#[derive(Debug, Clone)]
pub struct DenseSingleLayer {
    n: usize,
    entries: Vec<f64>,
}

impl DenseSingleLayer {
    /// S on `grid`.
    pub fn new(grid: &PlaneGrid) -> DenseSingleLayer {
        DenseSingleLayer::of_table(grid, &offset_table(grid))
    }

    /// The map over a flat bed `depth` m below Z = 0: the layer's Neumann
    /// function in place of 1/(2πr) ([`crate::water::plane::bed`]).
    pub fn over_bed(grid: &PlaneGrid, depth: f64) -> DenseSingleLayer {
        DenseSingleLayer::of_table(grid, &bed_table(grid, depth))
    }

    /// The block-Toeplitz matrix of an offset table.
    fn of_table(grid: &PlaneGrid, t: &[f64]) -> DenseSingleLayer {
        let n = grid.len();
        let mut entries = vec![0.0; n * n];
        for i in 0..grid.nx {
            for j in 0..grid.ny {
                let row = grid.index(i, j) * n;
                for k in 0..grid.nx {
                    for l in 0..grid.ny {
                        entries[row + grid.index(k, l)] =
                            t[i.abs_diff(k) * grid.ny + j.abs_diff(l)];
                    }
                }
            }
        }
        DenseSingleLayer { n, entries }
    }

    /// Number of panels.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// S_ij (m).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.entries[i * self.n + j]
    }

    /// `out = S x`.
    pub fn apply(&self, x: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            let row = &self.entries[i * self.n..(i + 1) * self.n];
            *o = row.iter().zip(x).map(|(a, b)| a * b).sum();
        }
    }
}

/// S's product by the FFT: the block-Toeplitz matrix embedded in a
/// doubly circulant one of `mx × my ≥ (2nx − 1) × (2ny − 1)`, whose
/// eigenvalues are the 2-D FFT of its first column. O(N log N) a product;
/// the scratch is the caller's, so a product allocates nothing.
#[derive(Debug, Clone)]
pub struct FastSingleLayer {
    nx: usize,
    ny: usize,
    mx: usize,
    my: usize,
    fft_x: Fft,
    fft_y: Fft,
    /// The circulant's eigenvalues, `mx × my` row-major (x the slow index).
    spectrum: Vec<Complex>,
    /// Over a bed, what [`FastSingleLayer::approximate_inverse`] takes for
    /// the map's eigenvalues instead (see [`FastSingleLayer::over_bed`]).
    preconditioner: Option<Vec<Complex>>,
}

/// Work space of [`FastSingleLayer::apply`].
#[derive(Debug, Clone)]
pub struct FastScratch {
    field: Vec<Complex>,
    /// The field transposed, for the transforms along x.
    transposed: Vec<Complex>,
    fft: Vec<Complex>,
}

impl FastSingleLayer {
    /// S on `grid`.
    pub fn new(grid: &PlaneGrid) -> FastSingleLayer {
        FastSingleLayer::of_table(grid, &offset_table(grid))
    }

    /// The map over a flat bed `depth` m below Z = 0, as
    /// [`DenseSingleLayer::over_bed`]: one kernel, so the same FFT product.
    ///
    /// The embedding's own eigenvalues make a poor preconditioner here: the
    /// layer's kernel is logarithmic far out and does not decay, so the
    /// wrapped circulant is far from the grid's matrix at low frequencies
    /// (the free-surface solves took 220–300 CG iterations on Endo and
    /// Yago's tank, against about 20 on deep water). The preconditioner
    /// takes instead deep water's eigenvalues times coth(|k|h), the bed's
    /// symbol over the deep one at each of the embedding's frequencies k
    /// (its own eigenvalue at k = 0).
    pub fn over_bed(grid: &PlaneGrid, depth: f64) -> FastSingleLayer {
        let mut fast = FastSingleLayer::of_table(grid, &bed_table(grid, depth));
        let deep = FastSingleLayer::of_table(grid, &offset_table(grid));
        let (mx, my) = (fast.mx, fast.my);
        let frequency = |i: usize, m: usize| {
            let j = if i <= m / 2 {
                i as f64
            } else {
                i as f64 - m as f64
            };
            2.0 * PI * j / (m as f64 * grid.panel)
        };
        let mut pre = deep.spectrum;
        for p in 0..mx {
            for q in 0..my {
                let k = frequency(p, mx).hypot(frequency(q, my));
                pre[p * my + q] = if k == 0.0 {
                    fast.spectrum[0]
                } else {
                    pre[p * my + q] / (k * depth).tanh()
                };
            }
        }
        fast.preconditioner = Some(pre);
        fast
    }

    /// The circulant embedding of an offset table's block-Toeplitz matrix.
    fn of_table(grid: &PlaneGrid, t: &[f64]) -> FastSingleLayer {
        let (nx, ny) = (grid.nx, grid.ny);
        // Every offset −(n − 1)…n − 1 once: 2n − 1 points a direction.
        let (mx, my) = (smooth_size(2 * nx - 1), smooth_size(2 * ny - 1));
        let mut c = vec![Complex::new(0.0, 0.0); mx * my];
        for p in 0..mx {
            // Offsets 0..nx−1 ahead, and −(nx−1)..−1 wrapped to the end.
            let di = if p < nx {
                Some(p)
            } else if p > mx - nx {
                Some(mx - p)
            } else {
                None
            };
            for q in 0..my {
                let dj = if q < ny {
                    Some(q)
                } else if q > my - ny {
                    Some(my - q)
                } else {
                    None
                };
                if let (Some(di), Some(dj)) = (di, dj) {
                    c[p * my + q] = Complex::new(t[di * ny + dj], 0.0);
                }
            }
        }
        let (fft_x, fft_y) = (Fft::new(mx), Fft::new(my));
        let mut s = FastScratch::sized(mx, my, &fft_x, &fft_y);
        transform(&mut c, mx, my, &fft_x, &fft_y, &mut s, false);
        FastSingleLayer {
            nx,
            ny,
            mx,
            my,
            fft_x,
            fft_y,
            spectrum: c,
            preconditioner: None,
        }
    }

    /// Work space for [`FastSingleLayer::apply`].
    pub fn scratch(&self) -> FastScratch {
        FastScratch::sized(self.mx, self.my, &self.fft_x, &self.fft_y)
    }

    /// `out ≈ (a I + k S)⁻¹ x` by the circulant that embeds S: its
    /// eigenvalues λ are S's symbol on the embedding's frequencies, so the
    /// inverse is the FFT, a division by a + k max(λ, 0), and the inverse
    /// FFT (the embedding's few negative λ are clipped: the result stays
    /// symmetric positive definite). A preconditioner for systems in
    /// `a I + k S` on part of the grid (`a > 0`, `k ≥ 0`).
    pub fn approximate_inverse(
        &self,
        a: f64,
        k: f64,
        x: &[f64],
        out: &mut [f64],
        s: &mut FastScratch,
    ) {
        let symbol = self.preconditioner.as_ref().unwrap_or(&self.spectrum);
        self.through(symbol, x, out, s, |z, e| *z /= a + k * e.re.max(0.0));
    }

    /// `out = S x` (panel order of the grid).
    pub fn apply(&self, x: &[f64], out: &mut [f64], s: &mut FastScratch) {
        self.through(&self.spectrum, x, out, s, |z, e| *z *= e);
    }

    /// x embedded in the circulant's field, transformed, each frequency
    /// changed by `op` with `spectrum`'s eigenvalue there, transformed
    /// back (Fft::inverse scales by 1/n in each direction) and read out.
    fn through(
        &self,
        spectrum: &[Complex],
        x: &[f64],
        out: &mut [f64],
        s: &mut FastScratch,
        op: impl Fn(&mut Complex, &Complex),
    ) {
        let (nx, ny, mx, my) = (self.nx, self.ny, self.mx, self.my);
        let mut field = std::mem::take(&mut s.field);
        field.iter_mut().for_each(|z| *z = Complex::new(0.0, 0.0));
        for i in 0..nx {
            for j in 0..ny {
                field[i * my + j] = Complex::new(x[i * ny + j], 0.0);
            }
        }
        transform(&mut field, mx, my, &self.fft_x, &self.fft_y, s, false);
        for (z, e) in field.iter_mut().zip(spectrum) {
            op(z, e);
        }
        transform(&mut field, mx, my, &self.fft_x, &self.fft_y, s, true);
        for i in 0..nx {
            for j in 0..ny {
                out[i * ny + j] = field[i * my + j].re;
            }
        }
        s.field = field;
    }
}

impl FastScratch {
    fn sized(mx: usize, my: usize, fx: &Fft, fy: &Fft) -> FastScratch {
        FastScratch {
            field: vec![Complex::new(0.0, 0.0); mx * my],
            transposed: vec![Complex::new(0.0, 0.0); mx * my],
            fft: vec![Complex::new(0.0, 0.0); fx.scratch_len().max(fy.scratch_len())],
        }
    }
}

/// The 2-D FFT (forward, or inverse with its 1/(mx my)) of `a`, `mx × my`
/// row-major: every row (along y) in one call, then the field transposed
/// so that the transforms along x run on contiguous rows too, and back.
fn transform(
    a: &mut [Complex],
    mx: usize,
    my: usize,
    fx: &Fft,
    fy: &Fft,
    s: &mut FastScratch,
    inverse: bool,
) {
    let run = |f: &Fft, x: &mut [Complex], scratch: &mut [Complex]| {
        if inverse {
            f.inverse_many(x, scratch)
        } else {
            f.forward_many(x, scratch)
        }
    };
    run(fy, a, &mut s.fft);
    transpose(a, &mut s.transposed, mx, my);
    run(fx, &mut s.transposed, &mut s.fft);
    transpose(&s.transposed, a, my, mx);
}

/// `to = fromᵀ` for `from` of `rows × cols` row-major, in 32 × 32 tiles.
fn transpose(from: &[Complex], to: &mut [Complex], rows: usize, cols: usize) {
    const TILE: usize = 32;
    for r0 in (0..rows).step_by(TILE) {
        for c0 in (0..cols).step_by(TILE) {
            for r in r0..(r0 + TILE).min(rows) {
                for c in c0..(c0 + TILE).min(cols) {
                    to[c * rows + r] = from[r * cols + c];
                }
            }
        }
    }
}
