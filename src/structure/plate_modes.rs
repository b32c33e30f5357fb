//! Dry modes of a uniform rectangular Kirchhoff plate with four free edges,
//! by Rayleigh–Ritz over products of free–free beam functions
//! (docs/model.md §3b).
//!
//! Coordinates are the plate's own: `x ∈ [−a, a]` along its length,
//! `y ∈ [−b, b]` across its breadth. The trial functions are
//! `f_i(x) g_j(y)` with `f_i`, `g_j` the free–free beam modes of
//! [`BeamModes`] (heave and pitch included, so the plate's heave `f₀g₀`,
//! pitch `f₁g₀` and roll `f₀g₁` are exact). A free edge has no geometric
//! condition, so any complete set converges in Ritz's method; these are
//! chosen because they are already exact in the beam limit (ν = 0: every
//! `f_i g₀` is an eigenmode with the beam's frequency), orthogonal in the
//! mass (`∫∫ f_i g_j f_k g_l = (ab/4) δ_ik δ_jl`, so the generalized
//! eigenproblem is an ordinary symmetric one), and their integrals over a
//! gear's footprint are closed forms.
//!
//! Each plate mode is a combination of products of one symmetry class
//! (`f_i` even or odd in x, `g_j` even or odd in y): the four classes
//! decouple exactly and are solved apart. Mode shapes keep the products'
//! normalisation: `∫∫ Φ_m Φ_n dA = (ab/4) δ_mn`.

use crate::config::MAX_FUNCTIONS;
use crate::numerics::quadrature::composite_gauss;
use crate::structure::beam_modes::BeamModes;
use nalgebra::{DMatrix, SymmetricEigen};

/// Gauss points per panel of the stiffness integrals.
const POINTS_PER_PANEL: usize = 10;

/// The dry modes of one free rectangular plate.
#[derive(Debug, Clone)]
pub struct PlateModes {
    /// Trial functions along x (half length a).
    fx: BeamModes,
    /// Trial functions along y (half breadth b).
    fy: BeamModes,
    /// Each mode's products `(i, j)` and their coefficients.
    shapes: Vec<Shape>,
    /// Circular natural frequencies ω_n (rad/s), ascending; 0 for the
    /// three rigid modes, which come first.
    omega: Vec<f64>,
}

#[derive(Debug, Clone)]
struct Shape {
    terms: Vec<(usize, usize)>,
    coefficients: Vec<f64>,
}

/// The three rigid modes: heave, pitch (about y), roll (about x).
pub const RIGID_MODES: usize = 3;

/// The value and the derivatives of one mode shape at a point: Φ, ∂Φ/∂x,
/// ∂Φ/∂y (1/m), ∂²Φ/∂x², ∂²Φ/∂y², ∂²Φ/∂x∂y (1/m²).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ShapeDerivatives {
    pub value: f64,
    pub dx: f64,
    pub dy: f64,
    pub dxx: f64,
    pub dyy: f64,
    pub dxy: f64,
}

impl PlateModes {
    /// The modes of a plate `length` × `breadth` (m) with bending
    /// stiffness `d` (N m), Poisson's ratio `nu` and mass per area
    /// `mass_per_area` (kg/m²), from `count_x` × `count_y` trial functions
    /// (each ≥ 2): all `count_x · count_y` Ritz modes, rigid first, then
    /// ascending in frequency. The lowest are converged, the highest are
    /// upper bounds that the next count would lower.
    pub fn new(
        length: f64,
        breadth: f64,
        d: f64,
        nu: f64,
        mass_per_area: f64,
        count_x: usize,
        count_y: usize,
    ) -> Self {
        assert!(
            count_x >= 2 && count_y >= 2,
            "a plate needs at least heave, pitch and roll"
        );
        assert!(
            count_x <= MAX_FUNCTIONS && count_y <= MAX_FUNCTIONS,
            "at most {MAX_FUNCTIONS} functions a side"
        );
        // The trial functions' own frequencies are not used: unit EI and mass.
        let fx = BeamModes::new(length, 1.0, 1.0, count_x);
        let fy = BeamModes::new(breadth, 1.0, 1.0, count_y);
        let (a, b) = (fx.half_length(), fy.half_length());
        let ix = Integrals::of(&fx).with_exact_diagonals(&fx);
        let iy = Integrals::of(&fy).with_exact_diagonals(&fy);
        let modal_mass = mass_per_area * a * b / 4.0;

        let mut modes: Vec<(f64, Shape)> = vec![
            (0.0, Shape::single(0, 0)),
            (0.0, Shape::single(1, 0)),
            (0.0, Shape::single(0, 1)),
        ];
        for (px, py) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            // The class's elastic products: the rigid ones have zero rows
            // and columns in K exactly (f₀″ = f₁″ = f₀′ = 0), so leaving
            // them out decouples nothing that was coupled.
            let terms: Vec<(usize, usize)> = (0..count_x)
                .filter(|i| i % 2 == px)
                .flat_map(|i| {
                    (0..count_y)
                        .filter(move |j| j % 2 == py)
                        .map(move |j| (i, j))
                })
                .filter(|&(i, j)| !matches!((i, j), (0, 0) | (1, 0) | (0, 1)))
                .collect();
            if terms.is_empty() {
                continue;
            }
            let n = terms.len();
            let k = DMatrix::from_fn(n, n, |r, c| {
                let ((i, j), (k, l)) = (terms[r], terms[c]);
                // Strain energy D/2 ∫∫ w_xx² + w_yy² + 2ν w_xx w_yy + 2(1−ν) w_xy².
                d * (ix.d2d2[(i, k)] * iy.d0d0[(j, l)]
                    + ix.d0d0[(i, k)] * iy.d2d2[(j, l)]
                    + nu * (ix.d2d0[(i, k)] * iy.d2d0[(l, j)] + ix.d2d0[(k, i)] * iy.d2d0[(j, l)])
                    + 2.0 * (1.0 - nu) * ix.d1d1[(i, k)] * iy.d1d1[(j, l)])
            });
            // Symmetrise the quadrature's last-bit asymmetry.
            let k = (&k + k.transpose()) * 0.5;
            let eig = SymmetricEigen::new(k);
            for (m, &lambda) in eig.eigenvalues.iter().enumerate() {
                let mut coefficients: Vec<f64> =
                    eig.eigenvectors.column(m).iter().copied().collect();
                // A fixed sign: the largest coefficient positive.
                let big = coefficients.iter().copied().fold(0.0f64, |acc, c| {
                    if c.abs() > acc.abs() {
                        c
                    } else {
                        acc
                    }
                });
                if big < 0.0 {
                    coefficients.iter_mut().for_each(|c| *c = -*c);
                }
                let omega = (lambda.max(0.0) / modal_mass).sqrt();
                modes.push((
                    omega,
                    Shape {
                        terms: terms.clone(),
                        coefficients,
                    },
                ));
            }
        }
        // Rigid first (stable sort keeps heave, pitch, roll), then ascending.
        modes[RIGID_MODES..].sort_by(|p, q| p.0.total_cmp(&q.0));
        let (omega, shapes) = modes.into_iter().unzip();
        PlateModes {
            fx,
            fy,
            shapes,
            omega,
        }
    }

    /// The modes of a configured plate, with its counts of functions.
    pub fn of(fp: &crate::config::FloatingPlate) -> Self {
        let (nx, ny) = fp.counts();
        PlateModes::new(
            fp.length,
            fp.breadth,
            fp.bending_stiffness,
            fp.poisson_ratio,
            fp.mass_per_area,
            nx,
            ny,
        )
    }

    /// Number of modes.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// Whether there are no modes (never: heave, pitch and roll are always there).
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// Half length a and half breadth b (m).
    pub fn half_sizes(&self) -> (f64, f64) {
        (self.fx.half_length(), self.fy.half_length())
    }

    /// Circular natural frequencies ω_n (rad/s), rigid (0) first.
    pub fn omega(&self) -> &[f64] {
        &self.omega
    }

    /// `∫∫ Φ_n² dA` (m²), the same for every mode: ab/4.
    pub fn norm(&self) -> f64 {
        let (a, b) = self.half_sizes();
        a * b / 4.0
    }

    /// The trial product `(i, j)` that carries most of mode `n` (its
    /// largest coefficient): a name for the shape, `(2, 0)` the first
    /// lengthwise bending, `(1, 1)` twist.
    pub fn dominant(&self, n: usize) -> (usize, usize) {
        let s = &self.shapes[n];
        let (mut best, mut at) = (0.0, 0);
        for (p, c) in s.coefficients.iter().enumerate() {
            if c.abs() > best {
                best = c.abs();
                at = p;
            }
        }
        s.terms[at]
    }

    /// Φ_n at (x, y) (dimensionless: the products' scale).
    pub fn value(&self, n: usize, x: f64, y: f64) -> f64 {
        let s = &self.shapes[n];
        s.terms
            .iter()
            .zip(&s.coefficients)
            .map(|(&(i, j), c)| c * self.fx.value(i, x) * self.fy.value(j, y))
            .sum()
    }

    /// Φ_n and its derivatives up to second order at (x, y).
    pub fn derivatives(&self, n: usize, x: f64, y: f64) -> ShapeDerivatives {
        let s = &self.shapes[n];
        let mut d = ShapeDerivatives::default();
        for (&(i, j), c) in s.terms.iter().zip(&s.coefficients) {
            let f = self.fx.derivatives(i, x);
            let g = self.fy.derivatives(j, y);
            d.value += c * f[0] * g[0];
            d.dx += c * f[1] * g[0];
            d.dy += c * f[0] * g[1];
            d.dxx += c * f[2] * g[0];
            d.dyy += c * f[0] * g[2];
            d.dxy += c * f[1] * g[1];
        }
        d
    }

    /// `∫_{x0}^{x1} ∫_{y0}^{y1} Φ_n dy dx` (m²), exact: a gear footprint's
    /// share of mode n under a uniform pressure.
    pub fn integral(&self, n: usize, x0: f64, x1: f64, y0: f64, y1: f64) -> f64 {
        let s = &self.shapes[n];
        s.terms
            .iter()
            .zip(&s.coefficients)
            .map(|(&(i, j), c)| c * self.fx.integral(i, x0, x1) * self.fy.integral(j, y0, y1))
            .sum()
    }

    /// Every mode's value at (x, y) into `out` (one entry a mode): the
    /// beam functions are evaluated once for all modes, and nothing is
    /// allocated (a gear row each step).
    pub fn values_into(&self, x: f64, y: f64, out: &mut [f64]) {
        let (mut f, mut g) = ([0.0; MAX_FUNCTIONS], [0.0; MAX_FUNCTIONS]);
        self.fx.values_into(x, &mut f[..self.fx.len()]);
        self.fy.values_into(y, &mut g[..self.fy.len()]);
        self.combine(&f, &g, out);
    }

    /// Every mode's mean over the rectangle [x0, x1] × [y0, y1] into `out`
    /// (the exact integral over the area; dimensionless): a footprint's
    /// share of each mode under its uniform pressure.
    pub fn means_into(&self, x0: f64, x1: f64, y0: f64, y1: f64, out: &mut [f64]) {
        let (mut f, mut g) = ([0.0; MAX_FUNCTIONS], [0.0; MAX_FUNCTIONS]);
        for (i, v) in f[..self.fx.len()].iter_mut().enumerate() {
            *v = self.fx.integral(i, x0, x1) / (x1 - x0);
        }
        for (j, v) in g[..self.fy.len()].iter_mut().enumerate() {
            *v = self.fy.integral(j, y0, y1) / (y1 - y0);
        }
        self.combine(&f, &g, out);
    }

    fn combine(&self, f: &[f64], g: &[f64], out: &mut [f64]) {
        for (o, s) in out.iter_mut().zip(&self.shapes) {
            *o = s
                .terms
                .iter()
                .zip(&s.coefficients)
                .map(|(&(i, j), c)| c * f[i] * g[j])
                .sum();
        }
    }

    /// The settled modal amplitudes q_n (m) under modal loads `load`
    /// (`F_n = ∫∫ p Φ_n dA`, N) of a plate of mass per area
    /// `mass_per_area` (kg/m²) on a foundation of stiffness `foundation`
    /// (N/m³; ρg for hydrostatics) under its whole area: mass, stiffness
    /// and foundation are all diagonal in these modes, so
    /// `q_n = F_n / (ab/4 · (m ω_n² + k))`.
    pub fn settled(&self, load: &[f64], mass_per_area: f64, foundation: f64) -> Vec<f64> {
        let norm = self.norm();
        load.iter()
            .zip(&self.omega)
            .map(|(f, w)| f / (norm * (mass_per_area * w * w + foundation)))
            .collect()
    }

    /// The bending moments per length (N m/m) of a deflection
    /// `W = Σ q_n Φ_n` at (x, y): `M_x = −D(W_xx + ν W_yy)`,
    /// `M_y = −D(W_yy + ν W_xx)`, `M_xy = −D(1 − ν) W_xy`.
    /// The beam functions' derivatives at x and y are evaluated once for
    /// all modes (each step's deck under every unit), nothing allocated.
    pub fn moments(&self, q: &[f64], x: f64, y: f64, d: f64, nu: f64) -> [f64; 3] {
        let (mut f, mut g) = ([[0.0; 4]; MAX_FUNCTIONS], [[0.0; 4]; MAX_FUNCTIONS]);
        for (i, fi) in f[..self.fx.len()].iter_mut().enumerate() {
            *fi = self.fx.derivatives(i, x);
        }
        for (j, gj) in g[..self.fy.len()].iter_mut().enumerate() {
            *gj = self.fy.derivatives(j, y);
        }
        let (mut wxx, mut wyy, mut wxy) = (0.0, 0.0, 0.0);
        for (shape, qn) in self.shapes.iter().zip(q) {
            let (mut dxx, mut dyy, mut dxy) = (0.0, 0.0, 0.0);
            for (&(i, j), c) in shape.terms.iter().zip(&shape.coefficients) {
                dxx += c * f[i][2] * g[j][0];
                dyy += c * f[i][0] * g[j][2];
                dxy += c * f[i][1] * g[j][1];
            }
            wxx += qn * dxx;
            wyy += qn * dyy;
            wxy += qn * dxy;
        }
        [
            -d * (wxx + nu * wyy),
            -d * (wyy + nu * wxx),
            -d * (1.0 - nu) * wxy,
        ]
    }
}

impl Shape {
    fn single(i: usize, j: usize) -> Shape {
        Shape {
            terms: vec![(i, j)],
            coefficients: vec![1.0],
        }
    }
}

/// The one-dimensional integrals of products of trial functions and their
/// derivatives over the beam's length: `d0d0 = ∫ f_i f_k`, `d1d1 = ∫ f_i′ f_k′`,
/// `d2d2 = ∫ f_i″ f_k″`, `d2d0[(i, k)] = ∫ f_i″ f_k`.
pub struct Integrals {
    pub d0d0: DMatrix<f64>,
    pub d1d1: DMatrix<f64>,
    pub d2d2: DMatrix<f64>,
    pub d2d0: DMatrix<f64>,
}

impl Integrals {
    /// By composite Gauss–Legendre quadrature: 10 points on each of
    /// 16 + 2·count panels, which resolves the highest product's waves
    /// (about `count` over the length) and the hyperbolic end layers (of
    /// width a/μ) to round-off (tests/plate_modes.rs checks ∫ f_i f_k and
    /// ∫ f_i″ f_k″ against their closed forms).
    pub fn of(f: &BeamModes) -> Integrals {
        let n = f.len();
        let a = f.half_length();
        let (nodes, weights) = composite_gauss(-a, a, 16 + 2 * n, POINTS_PER_PANEL);
        let mut m = [
            DMatrix::zeros(n, n),
            DMatrix::zeros(n, n),
            DMatrix::zeros(n, n),
            DMatrix::zeros(n, n),
        ];
        let mut d = vec![[0.0; 4]; n];
        for (x, w) in nodes.iter().zip(&weights) {
            for (k, dk) in d.iter_mut().enumerate() {
                *dk = f.derivatives(k, *x);
            }
            for i in 0..n {
                for k in 0..n {
                    m[0][(i, k)] += w * d[i][0] * d[k][0];
                    m[1][(i, k)] += w * d[i][1] * d[k][1];
                    m[2][(i, k)] += w * d[i][2] * d[k][2];
                    m[3][(i, k)] += w * d[i][2] * d[k][0];
                }
            }
        }
        let [d0d0, d1d1, d2d2, d2d0] = m;
        Integrals {
            d0d0,
            d1d1,
            d2d2,
            d2d0,
        }
    }

    /// `∫ f_i f_k` and `∫ f_i″ f_k″` replaced by their closed forms,
    /// `(a/2) δ_ik` and `(a/2)(μ_i/a)⁴ δ_ik` (f⁗ = (μ/a)⁴ f and the free
    /// ends' f″ = f‴ = 0): the beam limit is then exact to round-off.
    pub fn with_exact_diagonals(mut self, f: &BeamModes) -> Integrals {
        let a = f.half_length();
        let n = f.len();
        self.d0d0 = DMatrix::from_diagonal_element(n, n, 0.5 * a);
        self.d2d2 = DMatrix::from_fn(n, n, |i, k| {
            if i == k {
                0.5 * a * (f.roots()[i] / a).powi(4)
            } else {
                0.0
            }
        });
        self
    }
}
