//! The absorbing zone on a plane grid's four sides: the 2-D water's
//! numerical beach (src/water/zone.rs, docs/model.md §5) along every edge
//! of the truncated free surface.
//!
//! On a zone panel the free-surface condition φ̈ + g φ_n = 0 becomes
//! `φ̈ + N₁ φ̇ + N₀ φ + g φ_n = 0`, with the rates of the 2-D zone's
//! [`ZoneForm`]. ν rises from the zone's inner edge to the grid's edge by
//! the configured ramp of ξ = max(ξ_X, ξ_Y), each ξ the depth into the
//! zone across that pair of sides over its length, at the panel's centre:
//! the same ramp along every side, the larger of the two in a corner, so
//! that ν is continuous and the zone is the grid's symmetry's (mirror in X
//! and in Y). A wave running out along a side meets the 2-D zone's ramp;
//! one running into a corner meets it no later.

use crate::config::{AbsorbingZone, ZoneForm, ZoneRamp};
use crate::water::plane::grid::PlaneGrid;
use crate::water::zone::ramp;

/// The zone's rates on every panel of a grid (zero off the zone).
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneZone {
    /// ν on every panel (1/s).
    pub nu: Vec<f64>,
    /// N₁ on every panel (1/s): the damping of φ̇.
    pub n1: Vec<f64>,
    /// N₀ on every panel (1/s²): the spring on φ.
    pub n0: Vec<f64>,
    /// The panels with ν > 0, in panel order.
    pub panels: Vec<usize>,
}

impl PlaneZone {
    /// The rates of a resolved zone on `grid` (its `length` reaches in
    /// from each of the grid's four edges).
    pub fn new(grid: &PlaneGrid, z: &AbsorbingZone) -> PlaneZone {
        let n = grid.len();
        let nu_max = z.strength.expect("a resolved configuration");
        let form = z.form.unwrap_or(ZoneForm::Both);
        let shape = z.ramp.unwrap_or(ZoneRamp::Quadratic);
        let (lx, ly) = (grid.nx as f64 * grid.panel, grid.ny as f64 * grid.panel);
        // Depth into the zone across one pair of sides, 0 inside it.
        let depth = |from_low: f64, extent: f64| {
            let s = from_low.min(extent - from_low);
            ((z.length - s) / z.length).max(0.0)
        };
        let mut r = PlaneZone {
            nu: vec![0.0; n],
            n1: vec![0.0; n],
            n0: vec![0.0; n],
            panels: Vec::new(),
        };
        for i in 0..grid.nx {
            for j in 0..grid.ny {
                let (x, y) = grid.centre(i, j);
                let xi = depth(x - grid.x0, lx).max(depth(y - grid.y0, ly));
                if xi <= 0.0 {
                    continue;
                }
                let nu = nu_max * ramp(shape, xi);
                if nu <= 0.0 {
                    continue;
                }
                let k = grid.index(i, j);
                let (n1, n0) = match form {
                    ZoneForm::Kinematic => (nu, 0.0),
                    ZoneForm::Both => (2.0 * nu, nu * nu),
                };
                r.nu[k] = nu;
                r.n1[k] = n1;
                r.n0[k] = n0;
                r.panels.push(k);
            }
        }
        r
    }

    /// The step matrix's scale of free-surface column j,
    /// `D_j = w4 + N₁_j + a1 N₀_j` (w4 exactly off the zone).
    pub fn column_scale(&self, w4: f64, a1: f64) -> Vec<f64> {
        self.n1
            .iter()
            .zip(&self.n0)
            .map(|(n1, n0)| w4 + (n1 + a1 * n0))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_rise_to_every_edge_mirror_and_take_the_larger_in_corners() {
        // 20 × 12 panels of 1 m; a zone of 4 m.
        let grid = PlaneGrid::centred(20, 12, 1.0);
        let z = AbsorbingZone {
            length: 4.0,
            strength: Some(2.0),
            form: Some(ZoneForm::Both),
            ramp: Some(ZoneRamp::Quadratic),
        };
        let r = PlaneZone::new(&grid, &z);
        let at = |i: usize, j: usize| r.nu[grid.index(i, j)];
        for i in 0..20 {
            for j in 0..12 {
                assert_eq!(at(i, j), at(19 - i, j));
                assert_eq!(at(i, j), at(i, 11 - j));
            }
        }
        // The edge panel's centre is 0.5 m from the edge: ξ = 3.5/4.
        let edge = 2.0 * (3.5f64 / 4.0).powi(2);
        assert!((at(0, 6) - edge).abs() < 1e-15);
        assert!((at(10, 0) - edge).abs() < 1e-15);
        // (1, 0): ξ_X = 2.5/4, ξ_Y = 3.5/4, the larger.
        assert_eq!(at(1, 0), at(0, 6));
        // The inside (4 ≤ i ≤ 15, 4 ≤ j ≤ 7) is undamped, and only it.
        for i in 0..20 {
            for j in 0..12 {
                let inside = (4..16).contains(&i) && (4..8).contains(&j);
                assert_eq!(at(i, j) == 0.0, inside, "panel ({i}, {j})");
            }
        }
        assert_eq!(r.panels.len(), 20 * 12 - 12 * 4);
        let k = grid.index(0, 6);
        assert_eq!(r.n1[k], 2.0 * r.nu[k]);
        assert_eq!(r.n0[k], r.nu[k] * r.nu[k]);
        let d = r.column_scale(3.0, 0.5);
        assert_eq!(d[grid.index(10, 6)], 3.0);
        assert!((d[k] - (3.0 + 2.0 * edge + 0.5 * edge * edge)).abs() < 1e-14);
    }
}
