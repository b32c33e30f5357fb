//! What incident waves add to the water on a line of boundary elements:
//! the linear diffraction split (docs/model.md §5, "Incident waves").
//!
//! The potential is φ = φ_I + φ_D. The incident part φ_I
//! ([`crate::water::incident`]) satisfies Laplace's equation, the linear
//! free-surface condition and the bed's by itself, so the boundary
//! elements solve for the disturbance φ_D alone: on the free surface (and
//! in the absorbing zone, which damps it and nothing else) exactly as in
//! calm water, and on the structure with ∂φ_D/∂n = V_n − ∂φ_I/∂n. The
//! boundary equation gains the known right side −S_S u_I(t), S_S the single
//! layer's structure columns and u_I = n·∇φ_I at their centres. Being
//! linear in u_I, its share of Φ̇ is M⁻¹(−S_S u_I(t)): the harmonics of
//! u_I through one solve per component at setup, summed each step. The
//! pressure on the wetted surface is −ρ(φ̇_I + φ̇_D) − ρgW, so the modes
//! carry the Froude–Krylov load C_d φ̇_I besides the disturbance's.

use crate::water::green::Kernel;
use crate::water::incident::{Harmonics, IncidentWaves};
use crate::water::mesh::{ElementKind, Mesh};
use faer::Mat;

/// The incident field as the line water uses it, every functional
/// precomputed as [`Harmonics`].
#[derive(Debug, Clone)]
pub struct LineWaves {
    /// The field.
    pub field: IncidentWaves,
    /// u_I = n·∇φ_I at the centres of the structure's elements (the
    /// interface and, for a `closed` surface, the beam's ends), in mesh
    /// order from `mesh.structure_range().start` (m/s).
    pub normal_velocity: Harmonics,
    /// The disturbance u_I forces: M⁻¹(−S_S u_I) on every element (its
    /// value is the share of Φ̇, m²/s²).
    pub response: Harmonics,
    /// C_d φ_I on the floating modes: its rate is the Froude–Krylov load
    /// (N/m per unit width and mode, negated as the water's load is).
    pub froude_krylov: Harmonics,
    /// φ_I at the interface centres (m²/s): the incident pressure is −ρ
    /// times its rate.
    pub interface_potential: Harmonics,
    /// φ_I at the free-surface centres (Z = 0), in mesh order: the
    /// incident elevation is −1/g times its rate.
    pub free_surface_potential: Harmonics,
}

/// u_I's harmonics on the structure's elements of `mesh`.
pub fn structure_normal_velocity(field: &IncidentWaves, mesh: &Mesh) -> Harmonics {
    let els = &mesh.elements[mesh.structure_range()];
    let points: Vec<[f64; 2]> = els.iter().map(|e| e.centre).collect();
    let normals: Vec<[f64; 2]> = els.iter().map(|e| e.normal).collect();
    field.normal_velocity_harmonics(&points, &normals)
}

/// The boundary equation's incident right side −S_S U for the columns of
/// `u` (N × 2n): u_I constant over each element at its centre's value, the
/// single layer with the run's kernel (its bed image too).
pub fn forcing(mesh: &Mesh, kernel: &Kernel, u: &Harmonics) -> Mat<f64> {
    use rayon::prelude::*;
    let st = mesh.structure_range();
    let n = mesh.len();
    let ncol = u.columns.ncols();
    let rows: Vec<Vec<f64>> = (0..n)
        .into_par_iter()
        .map(|i| {
            let p = mesh.elements[i].centre;
            let mut row = vec![0.0; ncol];
            for (k, e) in mesh.elements[st.clone()].iter().enumerate() {
                let (single, _) = kernel.integrals(p, e);
                for (j, r) in row.iter_mut().enumerate() {
                    *r -= single * u.columns[(k, j)];
                }
            }
            row
        })
        .collect();
    Mat::from_fn(n, ncol, |i, j| rows[i][j])
}

impl LineWaves {
    /// Everything the line water needs of `field`: `normal_velocity` from
    /// [`structure_normal_velocity`], `response` = M⁻¹ [`forcing`], and
    /// C_d (M_f × N_S).
    pub fn new(
        field: IncidentWaves,
        normal_velocity: Harmonics,
        response: Mat<f64>,
        cd: &Mat<f64>,
        mesh: &Mesh,
    ) -> LineWaves {
        // Free-surface centres lie on Z = 0, the interface's at the draft.
        let centres = |kind: ElementKind| -> Vec<[f64; 2]> {
            mesh.elements
                .iter()
                .filter(|e| e.kind == kind)
                .map(|e| e.centre)
                .collect()
        };
        let interface_potential = field.potential_harmonics(&centres(ElementKind::Interface));
        let free_surface_potential = field.potential_harmonics(&centres(ElementKind::FreeSurface));
        let fk =
            crate::numerics::linalg::product(cd.as_ref(), interface_potential.columns.as_ref());
        LineWaves {
            response: normal_velocity.with_columns(response),
            froude_krylov: normal_velocity.with_columns(fk),
            interface_potential,
            free_surface_potential,
            normal_velocity,
            field,
        }
    }
}
