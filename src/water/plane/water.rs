//! The plate's water stepped in time: the paper's scheme (docs/model.md
//! §5, §7) on the plane grid, behind the stepper's [`Hydrodynamics`] seam.
//!
//! Green's identity on Z = 0 is `Φ = S φ_n` (see [`super`]). On the free
//! surface the linear condition φ_tt + g φ_n = 0 gives φ_n = −Φ̈/g; on the
//! footprint φ_n is the plate's velocity Σ Φ_m(c) Q̇_m. So
//! `G Φ̈ + H Φ = G̃ Q̇` with `H = I`, `G = (1/g) S` on the free surface's
//! columns (zero on the footprint's) and `G̃ = S_{·P} Φ_P`: the 2-D water's
//! equation (src/water/line.rs) with other matrices, stepped with the same
//! algebra: `M = w4 G + a1 H`, `C = M⁻¹ G̃`, and with v = Φ + a2 Φ̇ + a3 Φ̈,
//! g_d = v + r Φ (v under Newmark),
//! `h = M⁻¹ G [w4 Φ̇ − w5 Φ̈ + (w4/a1) g_d] − g_d/a1 + r C Q̇₀`.
//!
//! `M y = b` splits: on the free surface `(a1 I + (w4/g) S_FF) y_F = b_F`,
//! symmetric positive definite, and then `y_P = (b_P − (w4/g) S_PF y_F)/a1`.
//! The dense operator factors M (the reference, for small grids); the fast
//! one solves the free-surface block by conjugate gradients over the FFT
//! product of S, preconditioned by the inverse of the circulant that embeds
//! the whole grid's a1 I + (w4/g) S, from zero each time so that a step
//! depends only on its inputs. The load on mode m is `−C_d Φ̇_S`, `C_d = ρ h² Φ_Pᵀ` (pressure
//! −ρ φ_t on each footprint panel of area h²); hydrostatics are the
//! structure's.
//!
//! With the absorbing zone ([`PlaneZone`]) the free-surface condition on a
//! zone panel is φ̈ + N₁ φ̇ + N₀ φ + g φ_n = 0, so column j of G in M is
//! scaled by `D_j = w4 + N₁_j + a1 N₀_j` and the history's w gains
//! `N₁ (g_d/a1 − r Φ̇)` there, as in 2-D (src/water/zone.rs). The
//! free-surface block `a1 I + (1/g) S_FF D` is no longer symmetric; with
//! `s = (D/w4)^½` and `z = s y_F` it is `(a1 I + (w4/g) s S_FF s) z = s b_F`,
//! symmetric positive definite again, preconditioned by `s⁻¹ P s⁻¹` with P
//! the circulant inverse above (s = 1 without a zone, and the step is then
//! exactly the zone-less one).

use crate::numerics::cg::{preconditioned_cg_in, CgWork};
use crate::time::scheme::Scheme;
use crate::water::plane::grid::PlaneGrid;
use crate::water::plane::impulsive::footprint_potential;
use crate::water::plane::single_layer::{DenseSingleLayer, FastScratch, FastSingleLayer};
use crate::water::plane::zone::PlaneZone;
use crate::water::{Hydrodynamics, WaterState, WaterWork};
use nalgebra::DMatrix;
use rayon::prelude::*;

/// Relative residual of every free-surface solve of the fast operator.
pub const SOLVE_TOLERANCE: f64 = 1e-13;

/// Most CG iterations of one solve; a1 I + (w4/g) S_FF is well conditioned
/// (its eigenvalues lie in [a1, a1 + w4 ‖S‖/g]), so far fewer are used.
const MAX_ITERATIONS: usize = 5_000;

/// Which way `M y = b` is solved.
pub enum PlaneOperator {
    /// M factored (N × N), for small grids and as the reference.
    Dense,
    /// The free-surface block by CG over the FFT product of S.
    Fast,
}

enum Solver {
    Dense {
        /// M⁻¹ G's free-surface columns (N × N_F).
        eg: DMatrix<f64>,
    },
    Fast,
}

/// The water's own constants: density, gravity, the absorbing zone and
/// the bed.
pub struct PlaneSea {
    /// ρ (kg/m³).
    pub density: f64,
    /// g (m/s²).
    pub gravity: f64,
    /// The absorbing zone's rates on the grid, if there is one.
    pub zone: Option<PlaneZone>,
    /// Depth h of a flat bed below Z = 0 (m); None: infinitely deep.
    pub depth: Option<f64>,
}

/// The plate's water on a plane grid.
pub struct PlaneWater {
    grid: PlaneGrid,
    /// Whether each panel is under the plate.
    wetted: Vec<bool>,
    /// The free surface's panels and the footprint's, in panel order.
    free: Vec<usize>,
    footprint: Vec<usize>,
    fast: FastSingleLayer,
    solver: Solver,
    scheme: Scheme,
    gravity: f64,
    zone: Option<PlaneZone>,
    /// s = (D/w4)^½ on the free surface's panels (free order): 1 off the
    /// zone.
    scale: Vec<f64>,
    /// C = M⁻¹ G̃ (N × M_f).
    c: DMatrix<f64>,
    density: f64,
    /// C_d = ρ h² Φ_Pᵀ (M_f × N_P).
    cd: DMatrix<f64>,
    /// Φ̇_S = A Q̈ at the consistent start (N_P × M_f).
    added_mass_map: DMatrix<f64>,
    modes: usize,
}

/// Scratch of one step of the plane water.
pub struct PlaneWork {
    v: Vec<f64>,
    g_d: Vec<f64>,
    h: Vec<f64>,
    w: Vec<f64>,
    b: Vec<f64>,
    rhs: Vec<f64>,
    y_free: Vec<f64>,
    cq: Vec<f64>,
    h_footprint: Vec<f64>,
    fft: FastScratch,
    cg: CgWork,
    full: Vec<f64>,
    out: Vec<f64>,
    /// The preconditioner's own buffers.
    pre_in: Vec<f64>,
    pre_out: Vec<f64>,
    pre_fft: FastScratch,
}

impl PlaneWater {
    /// The water on `grid` under a plate whose footprint is the panels
    /// with `wetted` set, coupled to modes whose values at every panel
    /// centre are `shapes[m]` (only the footprint's are used), for the
    /// water of `sea`, stepped by `scheme`.
    pub fn new(
        grid: PlaneGrid,
        wetted: Vec<bool>,
        shapes: &[Vec<f64>],
        sea: PlaneSea,
        scheme: Scheme,
        operator: PlaneOperator,
    ) -> Result<PlaneWater, String> {
        let PlaneSea {
            density,
            gravity,
            zone,
            depth,
        } = sea;
        let n = grid.len();
        assert_eq!(wetted.len(), n, "one flag a panel");
        let free: Vec<usize> = (0..n).filter(|&i| !wetted[i]).collect();
        let footprint: Vec<usize> = (0..n).filter(|&i| wetted[i]).collect();
        if let Some(z) = &zone {
            assert_eq!(z.nu.len(), n, "the zone's rates on the grid");
            assert!(
                z.panels.iter().all(|&i| !wetted[i]),
                "the absorbing zone lies on the free surface"
            );
        }
        // D_j (w4 off the zone, exactly) on every panel.
        let column = match &zone {
            Some(z) => z.column_scale(scheme.w4, scheme.a1),
            None => vec![scheme.w4; n],
        };
        let scale: Vec<f64> = match &zone {
            Some(_) => free
                .iter()
                .map(|&i| (column[i] / scheme.w4).sqrt())
                .collect(),
            None => vec![1.0; free.len()],
        };
        let fast = match depth {
            Some(h) => FastSingleLayer::over_bed(&grid, h),
            None => FastSingleLayer::new(&grid),
        };
        let area = grid.panel * grid.panel;
        let modes = shapes.len();
        let cd = DMatrix::from_fn(modes, footprint.len(), |m, k| {
            density * area * shapes[m][footprint[k]]
        });
        let added_mass_map = DMatrix::zeros(footprint.len(), modes);
        // The dense operator computes everything from the dense S (an
        // independent reference); the fast one by CG over FFT products.
        let mut dense_parts = None;
        let solver = match operator {
            PlaneOperator::Dense => {
                let s = match depth {
                    Some(h) => DenseSingleLayer::over_bed(&grid, h),
                    None => DenseSingleLayer::new(&grid),
                };
                let mut m = DMatrix::from_fn(n, n, |i, j| {
                    if wetted[j] {
                        0.0
                    } else {
                        column[j] / gravity * s.get(i, j)
                    }
                });
                for i in 0..n {
                    m[(i, i)] += scheme.a1;
                }
                let lu = m.lu();
                let singular = "the plane water's M is singular";
                let g = DMatrix::from_fn(n, free.len(), |i, j| s.get(i, free[j]) / gravity);
                let eg = lu.solve(&g).ok_or(singular)?;
                // C = M⁻¹ S_{·P} Φ_P.
                let gt = DMatrix::from_fn(n, modes, |i, m| {
                    footprint.iter().map(|&j| s.get(i, j) * shapes[m][j]).sum()
                });
                let c = lu.solve(&gt).ok_or(singular)?;
                // The impulsive map: (S_PP − S_PF S_FF⁻¹ S_FP) Φ_P.
                let block = |r: &[usize], cl: &[usize]| {
                    DMatrix::from_fn(r.len(), cl.len(), |i, j| s.get(r[i], cl[j]))
                };
                let phi_p =
                    DMatrix::from_fn(footprint.len(), modes, |k, m| shapes[m][footprint[k]]);
                let sigma = block(&free, &free)
                    .cholesky()
                    .ok_or("the free surface's single layer is not positive definite")?
                    .solve(&(-(block(&free, &footprint) * &phi_p)));
                let added =
                    block(&footprint, &footprint) * &phi_p + block(&footprint, &free) * sigma;
                dense_parts = Some((c, added));
                Solver::Dense { eg }
            }
            PlaneOperator::Fast => Solver::Fast,
        };
        let mut water = PlaneWater {
            grid,
            wetted,
            free,
            footprint,
            fast,
            solver,
            scheme,
            gravity,
            zone,
            scale,
            c: DMatrix::zeros(n, modes),
            density,
            cd,
            added_mass_map,
            modes,
        };
        if let Some((c, added)) = dense_parts {
            water.c = c;
            water.added_mass_map = added;
            return Ok(water);
        }
        // One impulsive solve and one solve of M a mode, each independent
        // of the others: in parallel over the modes (each solve's numbers
        // do not depend on the thread that does it).
        let columns: Vec<(Vec<f64>, Vec<f64>)> = shapes
            .par_iter()
            .map(|shape| -> Result<(Vec<f64>, Vec<f64>), String> {
                let phi = footprint_potential(&water.fast, &water.wetted, shape).map_err(|r| {
                    format!("the impulsive solve did not converge (residual {r:e})")
                })?;
                // C = M⁻¹ G̃, G̃ = S (Φ on the footprint).
                let mut work = water.plane_work();
                let mut col = vec![0.0; n];
                for ((f, &w), v) in work.full.iter_mut().zip(&water.wetted).zip(shape) {
                    *f = if w { *v } else { 0.0 };
                }
                water.fast.apply(&work.full, &mut work.b, &mut work.fft);
                let b = std::mem::take(&mut work.b);
                water.solve_m(&b, &mut col, &mut work)?;
                Ok((phi, col))
            })
            .collect::<Result<_, _>>()?;
        for (m, (phi, col)) in columns.iter().enumerate() {
            for (k, &i) in water.footprint.iter().enumerate() {
                water.added_mass_map[(k, m)] = phi[i];
            }
            for (i, v) in col.iter().enumerate() {
                water.c[(i, m)] = *v;
            }
        }
        Ok(water)
    }

    /// The grid.
    pub fn grid(&self) -> &PlaneGrid {
        &self.grid
    }

    /// Whether each panel lies under the plate (in panel order).
    pub fn wetted(&self) -> &[bool] {
        &self.wetted
    }

    /// The panels under the plate, in panel order.
    pub fn footprint(&self) -> &[usize] {
        &self.footprint
    }

    /// The absorbing zone's rates on the grid, if there is one.
    pub fn zone(&self) -> Option<&PlaneZone> {
        self.zone.as_ref()
    }

    /// Water density ρ (kg/m³).
    pub fn density(&self) -> f64 {
        self.density
    }

    fn plane_work(&self) -> PlaneWork {
        let n = self.grid.len();
        PlaneWork {
            v: vec![0.0; n],
            g_d: vec![0.0; n],
            h: vec![0.0; n],
            w: vec![0.0; n],
            b: vec![0.0; n],
            rhs: vec![0.0; self.free.len()],
            y_free: vec![0.0; self.free.len()],
            cq: vec![0.0; n],
            h_footprint: vec![0.0; self.footprint.len()],
            fft: self.fast.scratch(),
            cg: CgWork::new(self.free.len()),
            full: vec![0.0; n],
            out: vec![0.0; n],
            pre_in: vec![0.0; n],
            pre_out: vec![0.0; n],
            pre_fft: self.fast.scratch(),
        }
    }

    /// `y = M⁻¹ b` for any b, by the free surface's block (fast or dense
    /// operator alike: the dense one keeps only M⁻¹ G, which
    /// [`PlaneWater::respond`] uses).
    fn solve_m(&self, b: &[f64], y: &mut [f64], w: &mut PlaneWork) -> Result<(), String> {
        let (a1, k) = (self.scheme.a1, self.scheme.w4 / self.gravity);
        for ((r, &i), s) in w.rhs.iter_mut().zip(&self.free).zip(&self.scale) {
            *r = s * b[i];
        }
        let (fast, free, scale) = (&self.fast, &self.free, &self.scale);
        let (full, out, fft) = (&mut w.full, &mut w.out, &mut w.fft);
        let (pre_in, pre_out, pre_fft) = (&mut w.pre_in, &mut w.pre_out, &mut w.pre_fft);
        preconditioned_cg_in(
            &mut w.cg,
            |x, ax| {
                full.iter_mut().for_each(|f| *f = 0.0);
                for ((v, &i), s) in x.iter().zip(free).zip(scale) {
                    full[i] = s * v;
                }
                fast.apply(full, out, fft);
                for (((a, v), &i), s) in ax.iter_mut().zip(x).zip(free).zip(scale) {
                    *a = a1 * v + k * s * out[i];
                }
            },
            // The whole grid's circulant inverse, restricted to the free
            // surface: symmetric positive definite, near the block's inverse
            // away from the footprint's edge.
            |r, z| {
                pre_in.iter_mut().for_each(|f| *f = 0.0);
                for ((v, &i), s) in r.iter().zip(free).zip(scale) {
                    pre_in[i] = v / s;
                }
                fast.approximate_inverse(a1, k, pre_in, pre_out, pre_fft);
                for ((zi, &i), s) in z.iter_mut().zip(free).zip(scale) {
                    *zi = pre_out[i] / s;
                }
            },
            &w.rhs,
            &mut w.y_free,
            SOLVE_TOLERANCE,
            MAX_ITERATIONS,
        )
        .map_err(|r| format!("the free-surface solve did not converge (residual {r:e})"))?;
        // y_F = z/s, and y_P = (b_P − k S_PF s² y_F)/a1 = (b_P − k S_PF s z)/a1.
        w.full.iter_mut().for_each(|f| *f = 0.0);
        for ((v, &i), s) in w.y_free.iter().zip(&self.free).zip(&self.scale) {
            w.full[i] = s * v;
        }
        self.fast.apply(&w.full, &mut w.out, &mut w.fft);
        for ((v, &i), s) in w.y_free.iter().zip(&self.free).zip(&self.scale) {
            y[i] = v / s;
        }
        for &i in &self.footprint {
            y[i] = (b[i] - k * w.out[i]) / a1;
        }
        Ok(())
    }

    /// `h ← M⁻¹ G x` (x read on the free surface only).
    fn respond(&self, w: &mut PlaneWork) {
        match &self.solver {
            Solver::Dense { eg } => {
                for (k, h) in w.h.iter_mut().enumerate() {
                    *h = self
                        .free
                        .iter()
                        .enumerate()
                        .map(|(j, &i)| eg[(k, j)] * w.w[i])
                        .sum();
                }
            }
            Solver::Fast => {
                for i in 0..self.grid.len() {
                    w.full[i] = if self.wetted[i] {
                        0.0
                    } else {
                        w.w[i] / self.gravity
                    };
                }
                self.fast.apply(&w.full, &mut w.b, &mut w.fft);
                let (b, mut h) = (std::mem::take(&mut w.b), std::mem::take(&mut w.h));
                // The solve converges for every right-hand side (M is
                // positive definite on the free surface); a failure is a
                // broken invariant, reported through the state (NaN), which
                // the stepper names with the step.
                if self.solve_m(&b, &mut h, w).is_err() {
                    h.iter_mut().for_each(|v| *v = f64::NAN);
                }
                w.b = b;
                w.h = h;
            }
        }
    }
}

impl Hydrodynamics for PlaneWater {
    fn len(&self) -> usize {
        self.grid.len()
    }

    fn modes(&self) -> usize {
        self.modes
    }

    fn work(&self) -> WaterWork {
        WaterWork::new(self.plane_work())
    }

    fn history(&self, s: &WaterState, q_dot_old: &[f64], _t: f64, work: &mut WaterWork) {
        let w: &mut PlaneWork = work.get_mut();
        let sc = &self.scheme;
        let old = sc.weighs_old();
        let k = sc.w4 / sc.a1;
        for i in 0..self.grid.len() {
            w.v[i] = s.phi[i] + sc.a2 * s.phi_dot[i] + sc.a3 * s.phi_ddot[i];
            w.g_d[i] = if old {
                w.v[i] + sc.r * s.phi[i]
            } else {
                w.v[i]
            };
            w.w[i] = sc.w4 * s.phi_dot[i] - sc.w5 * s.phi_ddot[i] + k * w.g_d[i];
        }
        let inv_a1 = 1.0 / sc.a1;
        if let Some(z) = &self.zone {
            for &i in &z.panels {
                w.w[i] += z.n1[i] * (w.g_d[i] * inv_a1 - sc.r * s.phi_dot[i]);
            }
        }
        self.respond(w);
        for (h, g) in w.h.iter_mut().zip(&w.g_d) {
            *h -= g * inv_a1;
        }
        if old {
            w.cq.iter_mut().for_each(|v| *v = 0.0);
            for (m, q) in q_dot_old.iter().enumerate() {
                for (i, cq) in w.cq.iter_mut().enumerate() {
                    *cq += self.c[(i, m)] * q;
                }
            }
            for (h, cq) in w.h.iter_mut().zip(&w.cq) {
                *h += sc.r * cq;
            }
        }
    }

    fn history_load(&self, work: &mut WaterWork, out: &mut [f64]) {
        let w: &mut PlaneWork = work.get_mut();
        for (hf, &i) in w.h_footprint.iter_mut().zip(&self.footprint) {
            *hf = w.h[i];
        }
        for (m, o) in out.iter_mut().enumerate() {
            *o = (0..self.footprint.len())
                .map(|k| self.cd[(m, k)] * w.h_footprint[k])
                .sum();
        }
    }

    fn advance(&self, s: &mut WaterState, q_dot: &[f64], work: &mut WaterWork) {
        let w: &mut PlaneWork = work.get_mut();
        let sc = &self.scheme;
        for i in 0..self.grid.len() {
            let mut new = w.h[i];
            for (m, q) in q_dot.iter().enumerate() {
                new += self.c[(i, m)] * q;
            }
            let old = s.phi_dot[i];
            s.phi_dot[i] = new;
            s.phi[i] = sc.a1 * new + w.v[i];
            s.phi_ddot[i] = sc.a4 * (new - old) + sc.a5 * s.phi_ddot[i];
        }
    }

    fn load(&self, s: &WaterState, _t: f64, out: &mut [f64]) {
        for (m, o) in out.iter_mut().enumerate() {
            *o = self
                .footprint
                .iter()
                .enumerate()
                .map(|(k, &i)| self.cd[(m, k)] * s.phi_dot[i])
                .sum();
        }
    }

    fn damping(&self) -> DMatrix<f64> {
        let c_s = DMatrix::from_fn(self.footprint.len(), self.modes, |k, m| {
            self.c[(self.footprint[k], m)]
        });
        &self.cd * c_s
    }

    fn added_mass(&self) -> DMatrix<f64> {
        &self.cd * &self.added_mass_map
    }

    fn start(&self, s: &mut WaterState, q_ddot: &[f64]) {
        for (k, &i) in self.footprint.iter().enumerate() {
            s.phi_dot[i] = (0..self.modes)
                .map(|m| self.added_mass_map[(k, m)] * q_ddot[m])
                .sum();
        }
    }

    fn describe(&self, i: usize) -> String {
        let (ix, iy) = (i / self.grid.ny, i % self.grid.ny);
        let (x, y) = self.grid.centre(ix, iy);
        let kind = if self.wetted[i] {
            "footprint"
        } else {
            "free surface"
        };
        format!("panel {i} ({ix}, {iy}) at ({x:.3}, {y:.3}) m ({kind})")
    }
}
