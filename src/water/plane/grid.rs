//! A uniform grid of square panels on Z = 0.

/// `nx` × `ny` square panels of side `panel` (m), the first panel's lower
/// corner at (`x0`, `y0`). Panel `(i, j)` (i along X, j along Y) is number
/// `i · ny + j`; its centre is `(x0 + (i + ½) h, y0 + (j + ½) h)`.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneGrid {
    pub nx: usize,
    pub ny: usize,
    /// Side h of every panel (m).
    pub panel: f64,
    /// Lower corner of the grid (m).
    pub x0: f64,
    pub y0: f64,
}

impl PlaneGrid {
    /// The grid of `nx` × `ny` panels of side `panel` centred on the origin.
    pub fn centred(nx: usize, ny: usize, panel: f64) -> PlaneGrid {
        assert!(nx >= 1 && ny >= 1, "a grid has at least one panel");
        assert!(panel > 0.0 && panel.is_finite(), "panel side must be > 0");
        PlaneGrid {
            nx,
            ny,
            panel,
            x0: -0.5 * nx as f64 * panel,
            y0: -0.5 * ny as f64 * panel,
        }
    }

    /// Number of panels.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// Whether the grid is empty (never).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The number of panel `(i, j)`.
    pub fn index(&self, i: usize, j: usize) -> usize {
        i * self.ny + j
    }

    /// The centre (X, Y) of panel `(i, j)` (m).
    pub fn centre(&self, i: usize, j: usize) -> (f64, f64) {
        (
            self.x0 + (i as f64 + 0.5) * self.panel,
            self.y0 + (j as f64 + 0.5) * self.panel,
        )
    }

    /// Every panel's centre, in panel order.
    pub fn centres(&self) -> Vec<(f64, f64)> {
        (0..self.nx)
            .flat_map(|i| (0..self.ny).map(move |j| (i, j)))
            .map(|(i, j)| self.centre(i, j))
            .collect()
    }
}
