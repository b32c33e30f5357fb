//! The water: free-surface and interface potentials stepped with the run's
//! time scheme (paper eq. 38, Appendix A eq. A.3–A.8, docs/model.md §5–7).
//!
//! The boundary integral equation `G Φ̈ + H Φ = G̃ Q̇` is solved for Φ̇(t).
//! With M = a4 G + a1 H and E = M⁻¹ the paper writes
//! `Φ̇(t) = C Q̇(t) + h(t)`, `C = E G̃`,
//! `h = E[−H Φ + (a4 G − a2 H) Φ̇ − (a5 G + a3 H) Φ̈]` (previous step).
//! Putting H = (M − a4 G)/a1 turns h into one product with the fixed matrix
//! EG: with v = Φ + a2 Φ̇ + a3 Φ̈,
//! `h = EG [a4 Φ̇ − a5 Φ̈ + (a4/a1) v] − v/a1` — the same algebra, one dense
//! pass per step instead of a solve and two products. Generalized-α
//! (src/time/scheme.rs) asks the equation to hold at its α-points; divided by
//! 1 − α_f that is the same step with a4 → w4 = κ a4 in M and in the G
//! terms, a5 → w5, v → g_d = v + r Φ in the H term, and G̃ Q̇ → G̃(Q̇ + r Q̇₀):
//! `h = EG [w4 Φ̇ − w5 Φ̈ + (w4/a1) g_d] − g_d/a1 + r C Q̇₀`. EG is stored by
//! mirror-symmetry block, and only its free-surface columns (G is zero on
//! the structure's columns), so a step reads N·N_f/2 numbers.
//!
//! This is the one interface the stepper sees: `Φ̇ = C Q̇ + h` with h from
//! [`LineWater::history`], the state update [`LineWater::advance`], C_d and the
//! consistent start's added mass. Two operators compute y = M⁻¹ G w inside
//! `history`: the dense EG above (the reference) and the fast operator of
//! [`crate::water::fast`] (FFT Toeplitz kernels, structure eliminated); which one
//! is `water.operator`.

use crate::config::{Config, InitialState, WaterOperator};
use crate::numerics::linalg::{matvec, matvec_add, Compressed, Lu};
use crate::structure::beam_modes::BeamModes;
use crate::time::scheme::Scheme;
use crate::water::bem::{Mirror, MirrorLayers};
use crate::water::fast::{FastError, FastHistory, FastWork};
use crate::water::green::Kernel;
use crate::water::gtilde::{gtilde_by_products_with, gtilde_with};
use crate::water::incident::IncidentWaves;
use crate::water::line_waves::{forcing, structure_normal_velocity, LineWaves};
use crate::water::mesh::Mesh;
use crate::water::zone::ZoneRates;
use crate::water::{Hydrodynamics, WaterState, WaterWork};
use faer::Mat;
use nalgebra::DMatrix;

/// Scratch for one step of the line water (allocated once).
#[derive(Debug, Clone)]
pub struct LineWork {
    /// v = Φ + a2 Φ̇ + a3 Φ̈ of the previous step.
    pub v: Vec<f64>,
    /// g_d = v + r Φ: what multiplies H (v itself under Newmark).
    g_d: Vec<f64>,
    /// h(t), the history part of Φ̇(t).
    pub h: Vec<f64>,
    /// h on the interface elements.
    h_interface: Vec<f64>,
    /// The time of the step `history` prepared (s).
    t: f64,
    w_full: Vec<f64>,
    w_sym: Vec<f64>,
    w_anti: Vec<f64>,
    y_sym: Vec<f64>,
    y_anti: Vec<f64>,
    c: CWork,
    fast: Option<FastWork>,
}

/// Scratch of [`CSplit::times`].
#[derive(Debug, Clone)]
struct CWork {
    /// Q̇ of the even and of the odd modes.
    q_even: Vec<f64>,
    q_odd: Vec<f64>,
    /// C Q̇'s symmetric and antisymmetric halves.
    sym: Vec<f64>,
    anti: Vec<f64>,
    /// The factored free-surface rows' inner product.
    tmp: Vec<f64>,
}

/// Singular values of C's free-surface rows below this fraction of the
/// largest are dropped (C is computed to round-off of its largest entries;
/// far from the structure its rows are smooth in the element index, rank
/// ≈ 10–30 over thousands of elements).
const C_RANK_TOL: f64 = 1e-13;

/// One parity half of C: its free-surface rows (factored where their rank
/// pays) and the structure's rows.
struct CHalf {
    free: Compressed,
    structure: Mat<f64>,
}

impl CHalf {
    fn new(c: Mat<f64>, free_rows: usize) -> CHalf {
        let free = Mat::from_fn(free_rows, c.ncols(), |i, j| c[(i, j)]);
        CHalf {
            free: Compressed::new(free, C_RANK_TOL),
            structure: Mat::from_fn(c.nrows() - free_rows, c.ncols(), |i, j| {
                c[(free_rows + i, j)]
            }),
        }
    }

    fn times(&self, x: &[f64], out: &mut [f64], tmp: &mut [f64]) {
        let (f, s) = out.split_at_mut(self.free.nrows());
        self.free.apply(f, x, tmp, 1.0, false);
        matvec(s, self.structure.as_ref(), x);
    }
}

/// C by parity (see [`LineWater`]'s `c_split`).
struct CSplit {
    /// Even (symmetric) modes, in mode order.
    even: Vec<usize>,
    /// Odd (antisymmetric) modes, in mode order.
    odd: Vec<usize>,
    /// The symmetric half of C's even columns (⌈N/2⌉ × even).
    c_even: CHalf,
    /// The antisymmetric half of C's odd columns (⌊N/2⌋ × odd).
    c_odd: CHalf,
}

impl CSplit {
    /// C's halves for a mesh of `free_rows` free-surface elements per side
    /// (the first rows of each half).
    fn new(c: &Mat<f64>, modes: &BeamModes, mirror: &Mirror, free_rows: usize) -> CSplit {
        let (even, odd): (Vec<usize>, Vec<usize>) =
            (0..modes.len()).partition(|&m| modes.is_symmetric(m));
        let n = mirror.n;
        let c_even = Mat::from_fn(mirror.n_sym(), even.len(), |i, k| {
            let m = even[k];
            if 2 * i + 1 == n {
                c[(i, m)]
            } else {
                0.5 * (c[(i, m)] + c[(n - 1 - i, m)])
            }
        });
        let c_odd = Mat::from_fn(mirror.n_anti(), odd.len(), |i, k| {
            let m = odd[k];
            0.5 * (c[(i, m)] - c[(n - 1 - i, m)])
        });
        CSplit {
            even,
            odd,
            c_even: CHalf::new(c_even, free_rows),
            c_odd: CHalf::new(c_odd, free_rows),
        }
    }

    fn work(&self, mirror: &Mirror) -> CWork {
        CWork {
            q_even: vec![0.0; self.even.len()],
            q_odd: vec![0.0; self.odd.len()],
            sym: vec![0.0; mirror.n_sym()],
            anti: vec![0.0; mirror.n_anti()],
            tmp: vec![0.0; self.c_even.free.inner().max(self.c_odd.free.inner())],
        }
    }

    /// Inner dimensions of the free-surface rows as applied (even, odd).
    fn free_ranks(&self) -> (usize, usize) {
        (self.c_even.free.inner(), self.c_odd.free.inner())
    }

    /// `out = C Q̇`: the even modes' symmetric half and the odd modes'
    /// antisymmetric half, joined.
    fn times(&self, mirror: &Mirror, q_dot: &[f64], w: &mut CWork, out: &mut [f64]) {
        for (q, &m) in w.q_even.iter_mut().zip(&self.even) {
            *q = q_dot[m];
        }
        for (q, &m) in w.q_odd.iter_mut().zip(&self.odd) {
            *q = q_dot[m];
        }
        self.c_even.times(&w.q_even, &mut w.sym, &mut w.tmp);
        self.c_odd.times(&w.q_odd, &mut w.anti, &mut w.tmp);
        mirror.join(&w.sym, &w.anti, out);
    }
}

/// How y = M⁻¹ G w is computed.
enum Operator {
    /// EG₊ and EG₋ restricted to the free-surface columns of the left half.
    Dense { eg_sym: Mat<f64>, eg_anti: Mat<f64> },
    /// Structured (src/water/fast.rs).
    Fast(Box<FastHistory>),
}

/// The fast operator's far-side rank and, per mirror block, its structure
/// elements and the inner dimensions of S⁻¹K_S and P as applied.
pub type FastRanks = (usize, [(usize, usize, usize); 2]);

/// Everything about the water that does not change during a run.
pub struct LineWater {
    /// The boundary.
    pub mesh: Mesh,
    /// g (m/s²).
    pub gravity: f64,
    /// ρ (kg/m³).
    pub density: f64,
    /// Log-kernel length R0 (m).
    pub kernel_length: f64,
    mirror: Mirror,
    scheme: Scheme,
    operator: Operator,
    /// C = E G̃ (N × M_f).
    pub c: Mat<f64>,
    /// C Q̇ by mirror symmetry: each mode is even or odd about X = 0, so
    /// row N−1−i of C is row i times the mode's parity. The step reads only
    /// the even modes' symmetric half and the odd modes' antisymmetric half
    /// (half of C's memory traffic, which bounds the step at scale).
    c_split: CSplit,
    /// G̃ (N × M_f), m².
    pub gtilde: Mat<f64>,
    /// C_d (M_f × N_S): ρ ∫_{l_j} f_i dX, kg/m².
    pub cd: Mat<f64>,
    /// The instantaneous map Q̈(0) → Φ̇ on the structure's elements (D2);
    /// zero unless built for the consistent start.
    pub added_mass_map: Mat<f64>,
    /// The absorbing zone's rates (D12), if there is one.
    pub zone: Option<ZoneRates>,
    /// The incident waves, if any: the disturbance's forcing and the
    /// Froude–Krylov load (src/water/line_waves.rs).
    pub waves: Option<LineWaves>,
}

/// Why the water operator could not be built.
#[derive(Debug, Clone, thiserror::Error)]
pub enum WaterError {
    /// A factorisation met a zero pivot.
    #[error("the boundary-element matrix {0} is singular")]
    Singular(&'static str),
    /// The fast operator could not be built.
    #[error(transparent)]
    Fast(#[from] FastError),
}

impl LineWater {
    /// Integrate, factorise and precompute for the given mesh, floating-beam
    /// modes and (resolved) configuration.
    pub fn new(
        mesh: Mesh,
        modes: &BeamModes,
        c: &Config,
        scheme: Scheme,
    ) -> Result<LineWater, WaterError> {
        let (gravity, density) = (c.gravity, c.water.density);
        let kernel_length = c.water.log_kernel_length.expect("a resolved configuration");
        let kernel = Kernel::new(kernel_length, c.water.depth);
        let rule = c.water.gtilde_rule;
        let consistent_start = c.time.initial_state == InitialState::Consistent;
        let nf = mesh.free_per_side;
        let fast = c.water.operator == Some(WaterOperator::Fast);
        // The same quadrature; the fast operator sums it as matrix products
        // where the interface and the modes are many (the 100 m platform:
        // 17 s → 7.6 s); below that the row-by-row sum is quicker (§7.2).
        let many = mesh.interface.len() * modes.len() >= 4096;
        let gtilde = if fast && many {
            gtilde_by_products_with(&mesh, modes, rule, &kernel)
        } else {
            gtilde_with(&mesh, modes, rule, &kernel)
        };
        let cd = Mat::from_fn(modes.len(), mesh.interface.len(), |m, j| {
            let e = &mesh.elements[mesh.interface.start + j];
            density * modes.integral(m, e.start[0], e.end[0])
        });
        let mirror = Mirror { n: mesh.len() };
        // Incident waves: u_I on the structure and the boundary equation's
        // right side −S_S u_I, solved with G̃ below.
        let incident = c.waves.as_ref().map(|w| {
            let field = IncidentWaves::new(w, gravity, c.water.depth);
            let u = structure_normal_velocity(&field, &mesh);
            (field, u)
        });
        let forcing_rhs = incident.as_ref().map(|(_, u)| forcing(&mesh, &kernel, u));
        let waves_of = |solved: Option<Mat<f64>>, mesh: &Mesh| {
            incident
                .zip(solved)
                .map(|((field, u), x)| LineWaves::new(field, u, x, &cd, mesh))
        };
        let zone = c
            .water
            .absorbing_zone
            .as_ref()
            .map(|z| ZoneRates::new(&mesh, z));
        // Column j of G in the step matrix is scaled by w4 + extra[j].
        let extra: Option<Vec<f64>> = zone.as_ref().map(|z| {
            let mut e = vec![0.0; nf];
            for (&i, x) in z.left.iter().zip(z.column_extra(scheme.a1)) {
                e[i] = x;
            }
            e
        });
        if fast {
            let fast = FastHistory::build(
                &mesh,
                &kernel,
                gravity,
                &scheme,
                &gtilde,
                consistent_start,
                zone.as_ref()
                    .map(|z| (z.left.as_slice(), z.column_extra(scheme.a1))),
                forcing_rhs.as_ref(),
            )?;
            let waves = waves_of(fast.forced, &mesh);
            return Ok(LineWater {
                c_split: CSplit::new(&fast.c, modes, &mirror, mesh.free_per_side),
                mesh,
                gravity,
                density,
                kernel_length,
                mirror,
                scheme,
                operator: Operator::Fast(Box::new(fast.history)),
                c: fast.c,
                gtilde,
                cd,
                added_mass_map: fast.added_mass_map,
                zone,
                waves,
            });
        }
        let layers = MirrorLayers::with_kernel(&mesh, &kernel);
        let (gt_sym, gt_anti) = mirror.split_columns(&gtilde);
        let (b_sym, b_anti) = match &forcing_rhs {
            Some(b) => {
                let (s, a) = mirror.split_columns(b);
                (Some(s), Some(a))
            }
            None => (None, None),
        };

        // One symmetry block: M = w4 G + a1 H, EG and C = E G̃; and the
        // consistent-start matrix A = [G_free | H_structure].
        let block = |single: &Mat<f64>,
                     double: &Mat<f64>,
                     gt: &Mat<f64>,
                     b: Option<&Mat<f64>>,
                     name: &'static str| {
            let m = single.nrows();
            let g_free = Mat::from_fn(m, nf, |i, j| single[(i, j)] / gravity);
            let mm = Mat::from_fn(m, m, |i, j| {
                let g = if j < nf { g_free[(i, j)] } else { 0.0 };
                let scale = match &extra {
                    Some(e) if j < nf => scheme.w4 + e[j],
                    _ => scheme.w4,
                };
                scale * g + scheme.a1 * double[(i, j)]
            });
            let lu = Lu::new(mm).ok_or(WaterError::Singular(name))?;
            let eg = lu.solve(g_free.as_ref());
            let c = lu.solve(gt.as_ref());
            let forced = b.map(|b| lu.solve(b.as_ref()));
            // Only the consistent start (D2) needs the added-mass map.
            let s = if consistent_start {
                let a = Mat::from_fn(m, m, |i, j| {
                    if j < nf {
                        g_free[(i, j)]
                    } else {
                        double[(i, j)]
                    }
                });
                Lu::new(a)
                    .ok_or(WaterError::Singular("A (consistent start)"))?
                    .solve(gt.as_ref())
            } else {
                Mat::zeros(m, gt.ncols())
            };
            Ok::<_, WaterError>((eg, c, s, forced))
        };
        let (sym, anti) = rayon::join(
            || {
                block(
                    &layers.single_sym,
                    &layers.double_sym,
                    &gt_sym,
                    b_sym.as_ref(),
                    "a4 G + a1 H (symmetric)",
                )
            },
            || {
                block(
                    &layers.single_anti,
                    &layers.double_anti,
                    &gt_anti,
                    b_anti.as_ref(),
                    "a4 G + a1 H (antisymmetric)",
                )
            },
        );
        let (eg_sym, c_sym, s_sym, f_sym) = sym?;
        let (eg_anti, c_anti, s_anti, f_anti) = anti?;
        drop(layers);
        let forced = f_sym.zip(f_anti).map(|(s, a)| mirror.join_columns(&s, &a));
        let waves = waves_of(forced, &mesh);
        let c = mirror.join_columns(&c_sym, &c_anti);
        let s_full = mirror.join_columns(&s_sym, &s_anti);
        let st = mesh.structure_range();
        let added_mass_map = Mat::from_fn(st.len(), modes.len(), |i, j| s_full[(st.start + i, j)]);
        Ok(LineWater {
            c_split: CSplit::new(&c, modes, &mirror, mesh.free_per_side),
            mesh,
            gravity,
            density,
            kernel_length,
            mirror,
            scheme,
            operator: Operator::Dense { eg_sym, eg_anti },
            c,
            gtilde,
            cd,
            added_mass_map,
            zone,
            waves,
        })
    }

    /// Number of elements N.
    pub fn len(&self) -> usize {
        self.mesh.len()
    }

    /// Whether there are no elements.
    pub fn is_empty(&self) -> bool {
        self.mesh.is_empty()
    }

    /// The fast operator's numerical rank of the far-side coupling (None
    /// for dense).
    pub fn hankel_rank(&self) -> Option<usize> {
        match &self.operator {
            Operator::Fast(f) => Some(f.hankel_rank),
            Operator::Dense { .. } => None,
        }
    }

    /// The fast operator's ranks ([`FastHistory::coupling_ranks`]).
    pub fn fast_ranks(&self) -> Option<FastRanks> {
        match &self.operator {
            Operator::Fast(f) => Some((f.hankel_rank, f.coupling_ranks())),
            Operator::Dense { .. } => None,
        }
    }

    /// The inner dimensions of C's free-surface rows as applied per step
    /// (even modes' symmetric half, odd modes' antisymmetric half): their
    /// rank where factoring pays, else the number of modes of that parity.
    pub fn c_free_ranks(&self) -> (usize, usize) {
        self.c_split.free_ranks()
    }

    /// Which operator computes the history.
    pub fn operator(&self) -> WaterOperator {
        match self.operator {
            Operator::Dense { .. } => WaterOperator::Dense,
            Operator::Fast(_) => WaterOperator::Fast,
        }
    }

    /// Scratch buffers for [`LineWater::history`].
    pub fn line_work(&self) -> LineWork {
        let n = self.len();
        let nf = self.mesh.free_per_side;
        LineWork {
            v: vec![0.0; n],
            g_d: if self.scheme.weighs_old() {
                vec![0.0; n]
            } else {
                Vec::new()
            },
            h: vec![0.0; n],
            h_interface: vec![0.0; self.mesh.interface.len()],
            t: 0.0,
            w_full: vec![0.0; n],
            w_sym: vec![0.0; nf],
            w_anti: vec![0.0; nf],
            y_sym: vec![0.0; self.mirror.n_sym()],
            y_anti: vec![0.0; self.mirror.n_anti()],
            c: self.c_split.work(&self.mirror),
            fast: match &self.operator {
                Operator::Fast(f) => Some(f.work()),
                Operator::Dense { .. } => None,
            },
        }
    }

    /// h(t) and v from the previous state (A.5 without the C Q̇ term) for
    /// the step to time `t`; `q_dot` is the previous step's Q̇ (it enters
    /// only where the scheme weighs old values, r ≠ 0). Incident waves add
    /// the disturbance they force, at t (and r times it at t − Δt).
    pub fn history(&self, s: &WaterState, q_dot: &[f64], t: f64, w: &mut LineWork) {
        w.t = t;
        let sc = &self.scheme;
        let n = self.len();
        let nf = self.mesh.free_per_side;
        let k = sc.w4 / sc.a1;
        let old = sc.weighs_old();
        for i in 0..n {
            w.v[i] = s.phi[i] + sc.a2 * s.phi_dot[i] + sc.a3 * s.phi_ddot[i];
            let g_d = if old {
                w.g_d[i] = w.v[i] + sc.r * s.phi[i];
                w.g_d[i]
            } else {
                w.v[i]
            };
            w.w_full[i] = sc.w4 * s.phi_dot[i] - sc.w5 * s.phi_ddot[i] + k * g_d;
        }
        // The zone (D12): w gains N₁ (g_d/a1 − r Φ̇) on its elements.
        if let Some(z) = &self.zone {
            let inv_a1 = 1.0 / sc.a1;
            for &i in &z.left {
                for j in [i, n - 1 - i] {
                    let g_d = if old { w.g_d[j] } else { w.v[j] };
                    w.w_full[j] += z.n1[j] * (g_d * inv_a1 - sc.r * s.phi_dot[j]);
                }
            }
        }
        // Only the free-surface entries meet nonzero columns of G; the left
        // free surface holds the first N_f pair representatives.
        for i in 0..nf {
            let (p, q) = (w.w_full[i], w.w_full[n - 1 - i]);
            w.w_sym[i] = 0.5 * (p + q);
            w.w_anti[i] = 0.5 * (p - q);
        }
        let (ws, wa, ys, ya) = (&w.w_sym, &w.w_anti, &mut w.y_sym, &mut w.y_anti);
        match &self.operator {
            Operator::Dense { eg_sym, eg_anti } => {
                rayon::join(
                    || matvec(ys, eg_sym.as_ref(), ws),
                    || matvec(ya, eg_anti.as_ref(), wa),
                );
            }
            Operator::Fast(f) => {
                let fw = w.fast.as_mut().expect("fast scratch");
                f.respond(ws, wa, ys, ya, fw);
            }
        }
        self.mirror.join(&w.y_sym, &w.y_anti, &mut w.h);
        let inv_a1 = 1.0 / sc.a1;
        let g_d = if old { &w.g_d } else { &w.v };
        for (h, v) in w.h.iter_mut().zip(g_d) {
            *h -= v * inv_a1;
        }
        if old {
            // r C Q̇₀: the old structural velocity's share of G̃ Q̇ at the
            // α-point.
            // (into w_full, free again)
            self.c_split
                .times(&self.mirror, q_dot, &mut w.c, &mut w.w_full);
            for (h, a) in w.h.iter_mut().zip(&w.w_full) {
                *h += sc.r * a;
            }
        }
        if let Some(waves) = &self.waves {
            waves.response.add_value(t, 1.0, &mut w.h);
            if old {
                waves.response.add_value(t - sc.dt, sc.r, &mut w.h);
            }
        }
    }

    /// Complete the step: Φ̇ = C Q̇ + h, then Φ (A.3) and Φ̈ (A.4).
    pub fn advance(&self, s: &mut WaterState, q_dot: &[f64], w: &mut LineWork) {
        let nm = &self.scheme;
        // Φ̇ = h + C Q̇ built in the φ slot (φ is rewritten from it below).
        self.c_split
            .times(&self.mirror, q_dot, &mut w.c, &mut s.phi);
        for (p, h) in s.phi.iter_mut().zip(&w.h) {
            *p += h;
        }
        // Φ̇ into the φ̇ slot, keeping the old value for A.4.
        for i in 0..self.len() {
            let old = s.phi_dot[i];
            let new = s.phi[i];
            s.phi_dot[i] = new;
            s.phi[i] = nm.a1 * new + w.v[i];
            s.phi_ddot[i] = nm.a4 * (new - old) + nm.a5 * s.phi_ddot[i];
        }
    }

    /// `out = C_d x` (x on the interface, out per mode), N/m per unit.
    pub fn cd_times(&self, x: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        matvec_add(out, self.cd.as_ref(), x, 1.0);
    }
}

/// The line water as the stepper sees it: its interface rows are the
/// wetted surface S.
impl Hydrodynamics for LineWater {
    fn len(&self) -> usize {
        self.mesh.len()
    }

    fn modes(&self) -> usize {
        self.cd.nrows()
    }

    fn work(&self) -> WaterWork {
        WaterWork::new(self.line_work())
    }

    fn history(&self, s: &WaterState, q_dot_old: &[f64], t: f64, work: &mut WaterWork) {
        LineWater::history(self, s, q_dot_old, t, work.get_mut());
    }

    fn history_load(&self, work: &mut WaterWork, out: &mut [f64]) {
        let w: &mut LineWork = work.get_mut();
        w.h_interface
            .copy_from_slice(&w.h[self.mesh.interface.clone()]);
        self.cd_times(&w.h_interface, out);
        if let Some(waves) = &self.waves {
            waves.froude_krylov.add_rate(w.t, 1.0, out);
        }
    }

    fn advance(&self, s: &mut WaterState, q_dot: &[f64], work: &mut WaterWork) {
        LineWater::advance(self, s, q_dot, work.get_mut());
    }

    fn load(&self, s: &WaterState, t: f64, out: &mut [f64]) {
        self.cd_times(&s.phi_dot[self.mesh.interface.clone()], out);
        if let Some(waves) = &self.waves {
            waves.froude_krylov.add_rate(t, 1.0, out);
        }
    }

    fn damping(&self) -> DMatrix<f64> {
        let (nf, ns) = (self.cd.nrows(), self.mesh.interface.len());
        let start = self.mesh.interface.start;
        // C_d C_2 with C_2 the interface rows of C.
        DMatrix::from_fn(nf, nf, |i, j| {
            (0..ns)
                .map(|k| self.cd[(i, k)] * self.c[(start + k, j)])
                .sum()
        })
    }

    fn added_mass(&self) -> DMatrix<f64> {
        let nf = self.cd.nrows();
        let offset = self.mesh.interface.start - self.mesh.structure_range().start;
        DMatrix::from_fn(nf, nf, |i, j| {
            let mut acc = 0.0;
            for k in 0..self.mesh.interface.len() {
                acc += self.cd[(i, k)] * self.added_mass_map[(offset + k, j)];
            }
            acc
        })
    }

    fn start(&self, s: &mut WaterState, q_ddot: &[f64]) {
        for (k, i) in self.mesh.structure_range().enumerate() {
            let mut acc = 0.0;
            for (j, a) in q_ddot.iter().enumerate() {
                acc += self.added_mass_map[(k, j)] * a;
            }
            s.phi_dot[i] = acc;
        }
    }

    fn describe(&self, i: usize) -> String {
        format!("element {i} ({:?})", self.mesh.elements[i].kind)
    }
}
