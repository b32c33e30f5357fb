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
//! (src/scheme.rs) asks the equation to hold at its α-points; divided by
//! 1 − α_f that is the same step with a4 → w4 = κ a4 in M and in the G
//! terms, a5 → w5, v → g_d = v + r Φ in the H term, and G̃ Q̇ → G̃(Q̇ + r Q̇₀):
//! `h = EG [w4 Φ̇ − w5 Φ̈ + (w4/a1) g_d] − g_d/a1 + r C Q̇₀`. EG is stored by
//! mirror-symmetry block, and only its free-surface columns (G is zero on
//! the structure's columns), so a step reads N·N_f/2 numbers.
//!
//! This is the one interface the stepper sees: `Φ̇ = C Q̇ + h` with h from
//! [`Water::history`], the state update [`Water::advance`], C_d and the
//! consistent start's added mass. Two operators compute y = M⁻¹ G w inside
//! `history`: the dense EG above (the reference) and the fast operator of
//! [`crate::fast`] (FFT Toeplitz kernels, structure eliminated); which one
//! is `water.operator`.

use crate::bem::{Mirror, MirrorLayers};
use crate::config::{Config, GtildeRule, InitialState, WaterOperator};
use crate::fast::{FastError, FastHistory, FastWork};
use crate::green::{element_integrals, log_weighted_points, Rule};
use crate::linalg::{matvec, matvec_add, Compressed, Lu};
use crate::mesh::Mesh;
use crate::modes::BeamModes;
use crate::scheme::Scheme;
use crate::zone::ZoneRates;
use faer::Mat;

/// Potentials on every element at one time (m²/s, m²/s², m²/s³).
#[derive(Debug, Clone, PartialEq)]
pub struct WaterState {
    /// φ on each element.
    pub phi: Vec<f64>,
    /// φ̇.
    pub phi_dot: Vec<f64>,
    /// φ̈.
    pub phi_ddot: Vec<f64>,
}

impl WaterState {
    /// Water at rest on `n` elements.
    pub fn rest(n: usize) -> WaterState {
        WaterState {
            phi: vec![0.0; n],
            phi_dot: vec![0.0; n],
            phi_ddot: vec![0.0; n],
        }
    }
}

/// Scratch for one fluid step (allocated once).
#[derive(Debug, Clone)]
pub struct WaterWork {
    /// v = Φ + a2 Φ̇ + a3 Φ̈ of the previous step.
    pub v: Vec<f64>,
    /// g_d = v + r Φ: what multiplies H (v itself under Newmark).
    g_d: Vec<f64>,
    /// h(t), the history part of Φ̇(t).
    pub h: Vec<f64>,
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

/// C by parity (see [`Water`]'s `c_split`).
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
    /// Structured (src/fast.rs).
    Fast(Box<FastHistory>),
}

/// The fast operator's far-side rank and, per mirror block, its structure
/// elements and the inner dimensions of S⁻¹K_S and P as applied.
pub type FastRanks = (usize, [(usize, usize, usize); 2]);

/// Everything about the water that does not change during a run.
pub struct Water {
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

impl Water {
    /// Integrate, factorise and precompute for the given mesh, floating-beam
    /// modes and (resolved) configuration.
    pub fn new(
        mesh: Mesh,
        modes: &BeamModes,
        c: &Config,
        scheme: Scheme,
    ) -> Result<Water, WaterError> {
        let (gravity, density) = (c.gravity, c.water.density);
        let kernel_length = c.water.log_kernel_length.expect("a resolved configuration");
        let rule = c.water.gtilde_rule;
        let consistent_start = c.time.initial_state == InitialState::Consistent;
        let nf = mesh.free_per_side;
        let fast = c.water.operator == Some(WaterOperator::Fast);
        // The same quadrature; the fast operator sums it as matrix products
        // where the interface and the modes are many (the 100 m platform:
        // 17 s → 7.6 s); below that the row-by-row sum is quicker (§7.2).
        let many = mesh.interface.len() * modes.len() >= 4096;
        let gtilde = if fast && many {
            gtilde_by_products(&mesh, modes, rule, kernel_length)
        } else {
            gtilde(&mesh, modes, rule, kernel_length)
        };
        let cd = Mat::from_fn(modes.len(), mesh.interface.len(), |m, j| {
            let e = &mesh.elements[mesh.interface.start + j];
            density * modes.integral(m, e.start[0], e.end[0])
        });
        let mirror = Mirror { n: mesh.len() };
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
                kernel_length,
                gravity,
                &scheme,
                &gtilde,
                consistent_start,
                zone.as_ref()
                    .map(|z| (z.left.as_slice(), z.column_extra(scheme.a1))),
            )?;
            return Ok(Water {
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
            });
        }
        let layers = MirrorLayers::new(&mesh, kernel_length);
        let (gt_sym, gt_anti) = mirror.split_columns(&gtilde);

        // One symmetry block: M = w4 G + a1 H, EG and C = E G̃; and the
        // consistent-start matrix A = [G_free | H_structure].
        let block = |single: &Mat<f64>, double: &Mat<f64>, gt: &Mat<f64>, name: &'static str| {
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
            Ok::<_, WaterError>((eg, c, s))
        };
        let (sym, anti) = rayon::join(
            || {
                block(
                    &layers.single_sym,
                    &layers.double_sym,
                    &gt_sym,
                    "a4 G + a1 H (symmetric)",
                )
            },
            || {
                block(
                    &layers.single_anti,
                    &layers.double_anti,
                    &gt_anti,
                    "a4 G + a1 H (antisymmetric)",
                )
            },
        );
        let (eg_sym, c_sym, s_sym) = sym?;
        let (eg_anti, c_anti, s_anti) = anti?;
        drop(layers);
        let c = mirror.join_columns(&c_sym, &c_anti);
        let s_full = mirror.join_columns(&s_sym, &s_anti);
        let st = mesh.structure_range();
        let added_mass_map = Mat::from_fn(st.len(), modes.len(), |i, j| s_full[(st.start + i, j)]);
        Ok(Water {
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

    /// Scratch buffers for [`Water::history`].
    pub fn work(&self) -> WaterWork {
        let n = self.len();
        let nf = self.mesh.free_per_side;
        WaterWork {
            v: vec![0.0; n],
            g_d: if self.scheme.weighs_old() {
                vec![0.0; n]
            } else {
                Vec::new()
            },
            h: vec![0.0; n],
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

    /// h(t) and v from the previous state (A.5 without the C Q̇ term);
    /// `q_dot` is the previous step's Q̇ (it enters only where the scheme
    /// weighs old values, r ≠ 0).
    pub fn history(&self, s: &WaterState, q_dot: &[f64], w: &mut WaterWork) {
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
    }

    /// Complete the step: Φ̇ = C Q̇ + h, then Φ (A.3) and Φ̈ (A.4).
    pub fn advance(&self, s: &mut WaterState, q_dot: &[f64], w: &mut WaterWork) {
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

/// G̃_im = ∫_S ln(r_i/R0) f_m(X) dl over the interface elements (m), for
/// every collocation point i and floating-beam mode m (D3).
pub fn gtilde(mesh: &Mesh, modes: &BeamModes, rule: GtildeRule, r0: f64) -> Mat<f64> {
    use rayon::prelude::*;
    let n = mesh.len();
    let nm = modes.len();
    let ln_r0 = r0.ln();
    let gauss = Rule::gauss(16);
    let singular = Rule::gauss(24);
    let interface: Vec<_> = mesh.elements[mesh.interface.clone()].to_vec();
    // Per element: mode values at the centre and (f − f_c) at the Gauss
    // points of the whole element (reused by every far row).
    let centre: Vec<Vec<f64>> = interface
        .iter()
        .map(|e| (0..nm).map(|m| modes.value(m, e.centre[0])).collect())
        .collect();
    let table: Vec<Vec<f64>> = interface
        .iter()
        .zip(&centre)
        .map(|(e, fc)| {
            let h = 0.5 * e.length;
            let mut t = Vec::with_capacity(gauss.nodes.len() * nm);
            for &x in &gauss.nodes {
                let xq = e.at(h * x)[0];
                t.extend((0..nm).map(|m| modes.value(m, xq) - fc[m]));
            }
            t
        })
        .collect();
    let integral: Vec<Vec<f64>> = interface
        .iter()
        .map(|e| {
            (0..nm)
                .map(|m| modes.integral(m, e.start[0], e.end[0]))
                .collect()
        })
        .collect();
    let rows: Vec<Vec<f64>> = (0..n)
        .into_par_iter()
        .map(|i| {
            let p = mesh.elements[i].centre;
            let mut row = vec![0.0; nm];
            for (j, e) in interface.iter().enumerate() {
                let (il, _) = element_integrals(p, e);
                for m in 0..nm {
                    row[m] += centre[j][m] * il - ln_r0 * integral[j][m];
                }
                if rule == GtildeRule::Centre {
                    // D3 "centre": f taken at the centre, ∫ f dX replaced to match.
                    for m in 0..nm {
                        row[m] += ln_r0 * (integral[j][m] - centre[j][m] * e.length);
                    }
                    continue;
                }
                // ∫ ln r (f − f_c): the whole-element rule when p is at least
                // one element length away, else graded pieces.
                let dx = [p[0] - e.centre[0], p[1] - e.centre[1]];
                let u = dx[0] * e.tangent[0] + dx[1] * e.tangent[1];
                let v = dx[0] * e.normal[0] + dx[1] * e.normal[1];
                let h = 0.5 * e.length;
                let dist = (u.clamp(-h, h) - u).hypot(v);
                if dist >= e.length {
                    let hh = h;
                    for (q, (&x, &w)) in gauss.nodes.iter().zip(&gauss.weights).enumerate() {
                        let s = hh * x;
                        let lnr = 0.5 * ((s - u) * (s - u) + v * v).ln();
                        let wq = w * hh * lnr;
                        let t = &table[j][q * nm..(q + 1) * nm];
                        for m in 0..nm {
                            row[m] += wq * t[m];
                        }
                    }
                } else {
                    let r = if dist == 0.0 { &singular } else { &gauss };
                    log_weighted_points(p, e, r, &mut |s, wq| {
                        let xq = e.at(s)[0];
                        for m in 0..nm {
                            row[m] += wq * (modes.value(m, xq) - centre[j][m]);
                        }
                    });
                }
            }
            row
        })
        .collect();
    Mat::from_fn(n, nm, |i, m| rows[i][m])
}

/// Which operator a resolved configuration runs and why, in one line
/// (what `landing-fsi check` reports).
pub fn operator_plan(c: &Config, mesh: &Mesh) -> (WaterOperator, String) {
    let op = c.water.operator.unwrap_or(WaterOperator::Fast);
    let applies = crate::fast::applicability(mesh);
    let (nf, ns) = (mesh.free_per_side, mesh.len() - 2 * mesh.free_per_side);
    let why = match (op, applies) {
        (WaterOperator::Fast, Ok(why)) => format!(
            "fast: {why}; FFT products, the structure's {ns} elements eliminated, O(N_f log N_f + N_f·{ns}) a step"
        ),
        (WaterOperator::Fast, Err(why)) => format!("fast, which does not apply: {why}"),
        (WaterOperator::Dense, Ok(_)) => format!(
            "dense: as water.operator asks (the reference E G, N·N_f = {} products a step; \"fast\" would apply)",
            mesh.len() * nf
        ),
        (WaterOperator::Dense, Err(why)) => format!(
            "dense: the fast operator does not apply ({why}); E G, N·N_f = {} products a step",
            mesh.len() * nf
        ),
    };
    (op, why)
}

/// [`gtilde`] with the far-field quadrature as a matrix product: for the
/// rows in a block, W (rows × 16 N_S, the weights w·ln r of every Gauss
/// point of every interface element at least one element length away)
/// times the table of (f − f_c) at those points (16 N_S × M_f), and the
/// centre part as (∫ ln r) times f_c; near pairs by the same log-weighted
/// points, with f − f_c interpolated through each element's Gauss nodes
/// where the modes are smooth on it; the rows of the mirror half from their
/// mirror images. Equal to [`gtilde`] to round-off (tested).
pub fn gtilde_by_products(mesh: &Mesh, modes: &BeamModes, rule: GtildeRule, r0: f64) -> Mat<f64> {
    use crate::linalg::product;
    use rayon::prelude::*;
    let n = mesh.len();
    let nm = modes.len();
    let ln_r0 = r0.ln();
    let gauss = Rule::gauss(16);
    let singular = Rule::gauss(24);
    let nq = gauss.nodes.len();
    let interface: Vec<_> = mesh.elements[mesh.interface.clone()].to_vec();
    let ns = interface.len();
    let centre = Mat::from_fn(ns, nm, |j, m| modes.value(m, interface[j].centre[0]));
    let tabulate = |rule: &Rule| {
        let nq = rule.nodes.len();
        Mat::from_fn(ns * nq, nm, |jq, m| {
            let (j, q) = (jq / nq, jq % nq);
            let e = &interface[j];
            let xq = e.at(0.5 * e.length * rule.nodes[q])[0];
            modes.value(m, xq) - centre[(j, m)]
        })
    };
    let table = tabulate(&gauss);
    // Per mode: Σ_j ln R0 ∫ f_m (and the centre rule's correction).
    let constant: Vec<f64> = (0..nm)
        .map(|m| {
            interface
                .iter()
                .enumerate()
                .map(|(j, e)| {
                    let int = modes.integral(m, e.start[0], e.end[0]);
                    if rule == GtildeRule::Centre {
                        -ln_r0 * centre[(j, m)] * e.length
                    } else {
                        -ln_r0 * int
                    }
                })
                .sum()
        })
        .collect();
    // Near pairs by interpolation where the modes are smooth on every
    // element: the highest wavenumber k (≤ μ_max/a) times the half length h
    // at most 0.8 bounds the degree-15 interpolation error by
    // (kh)¹⁶/16! < 2e-15 of the mode's size; else the modes themselves.
    let k_max = modes.roots().iter().fold(0.0f64, |m, &r| m.max(r)) / modes.half_length();
    let h_max = interface.iter().fold(0.0f64, |m, e| m.max(0.5 * e.length));
    let smooth = k_max * h_max <= 0.8;
    let lagrange = (nq == 16 && smooth).then(|| Lagrange::new(&gauss.nodes));
    // Pairs at least 3 element lengths apart take 8 Gauss points where the
    // modes are smooth: ln r is analytic in the Bernstein ellipse of
    // parameter ρ ≥ 7 + √48 ≈ 13.9 around the element, so the rule's error
    // is O(ρ⁻¹⁶) ≈ 5e-19, and f − f_c's degree-16 Taylor term is
    // (kh)¹⁶/16! < 2e-15. Half the logarithms and half the product of the
    // far field, which is most of the pairs. Closer pairs keep 16 points.
    let far_rule = if smooth {
        Rule::gauss(8)
    } else {
        gauss.clone()
    };
    let nq_far = far_rule.nodes.len();
    let far_table = if smooth {
        tabulate(&far_rule)
    } else {
        table.clone()
    };
    const ROWS: usize = 128;
    // The boundary and the interface are mirror-symmetric about X = 0 and
    // each mode is even or odd: G̃ of row n−1−i is G̃ of row i times the
    // mode's parity. Only the first half of the rows is integrated.
    let half = n.div_ceil(2);
    let parity: Vec<f64> = (0..nm)
        .map(|m| if modes.is_symmetric(m) { 1.0 } else { -1.0 })
        .collect();
    let blocks: Vec<Mat<f64>> = (0..half.div_ceil(ROWS))
        .into_par_iter()
        .map(|b| {
            let rows = b * ROWS..((b + 1) * ROWS).min(half);
            let nr = rows.len();
            let mut il = Mat::<f64>::zeros(nr, ns);
            let mut w = Mat::<f64>::zeros(
                nr,
                if rule == GtildeRule::Exact {
                    ns * nq_far
                } else {
                    0
                },
            );
            // Closer pairs, with the point's distance to the element, or
            // its element coordinates (u, v) (from the classification).
            let mut near: Vec<(usize, usize, f64)> = Vec::new();
            let mut middle: Vec<(usize, usize, f64, f64)> = Vec::new();
            for (r, i) in rows.clone().enumerate() {
                let p = mesh.elements[i].centre;
                for (j, e) in interface.iter().enumerate() {
                    if rule != GtildeRule::Exact {
                        il[(r, j)] = element_integrals(p, e).0;
                        continue;
                    }
                    let dx = [p[0] - e.centre[0], p[1] - e.centre[1]];
                    let u = dx[0] * e.tangent[0] + dx[1] * e.tangent[1];
                    let v = dx[0] * e.normal[0] + dx[1] * e.normal[1];
                    let h = 0.5 * e.length;
                    let dist = (u.clamp(-h, h) - u).hypot(v);
                    if dist >= 3.0 * e.length || (!smooth && dist >= e.length) {
                        // ∫ ln r over the element is the same rule's sum.
                        let mut int = 0.0;
                        for (q, (&x, &wt)) in
                            far_rule.nodes.iter().zip(&far_rule.weights).enumerate()
                        {
                            let s = h * x;
                            let wq = wt * h * 0.5 * ((s - u) * (s - u) + v * v).ln();
                            w[(r, j * nq_far + q)] = wq;
                            int += wq;
                        }
                        il[(r, j)] = int;
                        continue;
                    }
                    il[(r, j)] = element_integrals(p, e).0;
                    if dist >= e.length {
                        middle.push((r, j, u, v));
                    } else {
                        near.push((r, j, dist));
                    }
                }
            }
            let mut out = product(il.as_ref(), centre.as_ref());
            if rule == GtildeRule::Exact {
                let far = product(w.as_ref(), far_table.as_ref());
                for m in 0..nm {
                    for r in 0..nr {
                        out[(r, m)] += far[(r, m)];
                    }
                }
                // Between one and three lengths: 16 points on the table's
                // own nodes.
                for &(r, j, u, v) in &middle {
                    let h = 0.5 * interface[j].length;
                    for (q, (&x, &wt)) in gauss.nodes.iter().zip(&gauss.weights).enumerate() {
                        let s = h * x;
                        let wq = wt * h * 0.5 * ((s - u) * (s - u) + v * v).ln();
                        for m in 0..nm {
                            out[(r, m)] += wq * table[(j * nq + q, m)];
                        }
                    }
                }
                for &(r, j, dist) in &near {
                    let e = &interface[j];
                    let p = mesh.elements[rows.start + r].centre;
                    let rl = if dist == 0.0 { &singular } else { &gauss };
                    if let Some(lagrange) = &lagrange {
                        // f − f_c as its interpolant through the element's
                        // Gauss nodes (the `table`): the log-weighted points
                        // fold into one weight per node, and the modes are
                        // never evaluated here.
                        let h = 0.5 * e.length;
                        let mut wl = [0.0; 16];
                        let mut basis = [0.0; 16];
                        log_weighted_points(p, e, rl, &mut |s, wq| {
                            lagrange.basis(s / h, &mut basis);
                            for (w, b) in wl.iter_mut().zip(&basis) {
                                *w += wq * b;
                            }
                        });
                        for (q, &w) in wl.iter().enumerate() {
                            for m in 0..nm {
                                out[(r, m)] += w * table[(j * nq + q, m)];
                            }
                        }
                    } else {
                        log_weighted_points(p, e, rl, &mut |s, wq| {
                            let xq = e.at(s)[0];
                            for m in 0..nm {
                                out[(r, m)] += wq * (modes.value(m, xq) - centre[(j, m)]);
                            }
                        });
                    }
                }
            }
            for m in 0..nm {
                for r in 0..nr {
                    out[(r, m)] += constant[m];
                }
            }
            out
        })
        .collect();
    Mat::from_fn(n, nm, |i, m| {
        if i < half {
            blocks[i / ROWS][(i % ROWS, m)]
        } else {
            let k = n - 1 - i;
            parity[m] * blocks[k / ROWS][(k % ROWS, m)]
        }
    })
}

/// The Lagrange basis through fixed nodes on [−1, 1], evaluated in the
/// barycentric form (stable for Gauss–Legendre nodes).
struct Lagrange {
    nodes: Vec<f64>,
    weights: Vec<f64>,
}

impl Lagrange {
    fn new(nodes: &[f64]) -> Lagrange {
        let weights = (0..nodes.len())
            .map(|q| {
                1.0 / (0..nodes.len())
                    .filter(|&k| k != q)
                    .map(|k| nodes[q] - nodes[k])
                    .product::<f64>()
            })
            .collect();
        Lagrange {
            nodes: nodes.to_vec(),
            weights,
        }
    }

    /// L_q(x) for every node q into `out`.
    fn basis(&self, x: f64, out: &mut [f64]) {
        if let Some(q) = self.nodes.iter().position(|&n| n == x) {
            out.iter_mut().for_each(|o| *o = 0.0);
            out[q] = 1.0;
            return;
        }
        let mut sum = 0.0;
        for ((o, &n), &w) in out.iter_mut().zip(&self.nodes).zip(&self.weights) {
            *o = w / (x - n);
            sum += *o;
        }
        out.iter_mut().for_each(|o| *o /= sum);
    }
}

/// Growth rate σ (1/s) of the fastest-growing free-surface mode with the
/// beam held fixed (D11): the largest Re s over the eigenvalues λ of
/// `Φ̈_F = −K_F Φ_F` (from `G Φ̈ + H Φ = 0` with Φ on the structure
/// eliminated), s = √(−λ). Physical modes have λ ≈ g k > 0 and σ = 0; a
/// truncated surface with an unsuitable kernel length has λ < 0.
pub fn free_surface_growth_rate(mesh: &Mesh, gravity: f64, r0: f64) -> f64 {
    free_surface_growth_rate_with(mesh, gravity, r0, None)
}

/// [`free_surface_growth_rate`] with the absorbing zone's rates (D12):
/// `Φ̈ + N₁ Φ̇ + (K_F + N₀) Φ = 0`, the largest Re s of the companion
/// matrix [[0, I], [−(K_F + N₀), −N₁]] (2N_f square per block); 0 when
/// every mode decays or oscillates (values within 1e-9 of the largest |s|
/// of zero count as zero: round-off of the eigen-solver).
pub fn free_surface_growth_rate_with(
    mesh: &Mesh,
    gravity: f64,
    r0: f64,
    zone: Option<&ZoneRates>,
) -> f64 {
    let nf = mesh.free_per_side;
    let layers = MirrorLayers::new(mesh, r0);
    let block = |single: &Mat<f64>, double: &Mat<f64>| -> f64 {
        let m = single.nrows();
        let a = Mat::from_fn(m, m, |i, j| {
            if j < nf {
                single[(i, j)] / gravity
            } else {
                double[(i, j)]
            }
        });
        let h_free = Mat::from_fn(m, nf, |i, j| double[(i, j)]);
        let Some(lu) = Lu::new(a) else {
            return f64::INFINITY;
        };
        let x = lu.solve(h_free.as_ref());
        let Some(z) = zone else {
            let k = Mat::from_fn(nf, nf, |i, j| x[(i, j)]);
            let Ok(lambda) = k.eigenvalues() else {
                return f64::INFINITY;
            };
            return lambda
                .iter()
                .map(|l| {
                    // Re √(−λ), principal branch.
                    let (re, im) = (-l.re, -l.im);
                    let r = re.hypot(im);
                    (0.5 * (r + re)).max(0.0).sqrt()
                })
                .fold(0.0, f64::max);
        };
        let companion = Mat::from_fn(2 * nf, 2 * nf, |i, j| match (i < nf, j < nf) {
            (true, true) => 0.0,
            (true, false) => f64::from(u8::from(j - nf == i)),
            (false, true) => {
                let (r, c) = (i - nf, j);
                -x[(r, c)] - if r == c { z.n0[r] } else { 0.0 }
            }
            (false, false) => {
                let (r, c) = (i - nf, j - nf);
                if r == c {
                    -z.n1[r]
                } else {
                    0.0
                }
            }
        });
        let Ok(s) = companion.eigenvalues() else {
            return f64::INFINITY;
        };
        let scale = s.iter().map(|v| v.re.hypot(v.im)).fold(0.0, f64::max);
        let top = s.iter().map(|v| v.re).fold(f64::NEG_INFINITY, f64::max);
        if top <= 1e-9 * scale {
            0.0
        } else {
            top
        }
    };
    let (s, a) = rayon::join(
        || block(&layers.single_sym, &layers.double_sym),
        || block(&layers.single_anti, &layers.double_anti),
    );
    s.max(a)
}
