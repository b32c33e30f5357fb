//! The water's boundary as straight constant elements (docs/model.md §5, D1, D9).
//!
//! Elements are ordered along the boundary from the far left: left free
//! surface, (left beam end), wetted interface under the beam, (right beam
//! end), right free surface — the paper's ordering of eq. (41). The mesh is
//! built mirror-symmetric about X = 0, so element `i` mirrors element
//! `N − 1 − i`; the fluid solver uses that to split every operator into a
//! symmetric and an antisymmetric half.
//!
//! Frame: X horizontal, Z up, calm waterline at Z = 0, beam bottom at
//! Z = −d (docs/model.md §1). The normal of each element is the outward normal of
//! the water.

use crate::config::WettedSurface;
use std::ops::Range;

/// A point or vector (X, Z) in metres.
pub type Point = [f64; 2];

/// What part of the boundary an element belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ElementKind {
    /// Linear free surface: φ_tt + g φ_Z = 0.
    FreeSurface,
    /// Wetted bottom of the floating beam: φ_n = Ẇ.
    Interface,
    /// Vertical end of the beam (`closed` surface only): φ_n = 0.
    Side,
}

/// One straight boundary element.
#[derive(Debug, Clone, Copy)]
pub struct Element {
    /// First end point (m).
    pub start: Point,
    /// Second end point (m).
    pub end: Point,
    /// Centre, the collocation point (m).
    pub centre: Point,
    /// Unit tangent from `start` to `end`.
    pub tangent: Point,
    /// Unit outward normal of the water.
    pub normal: Point,
    /// Length (m).
    pub length: f64,
    /// Boundary part.
    pub kind: ElementKind,
}

impl Element {
    /// The element from `start` to `end` with the given water normal.
    pub fn new(start: Point, end: Point, normal: Point, kind: ElementKind) -> Element {
        let d = [end[0] - start[0], end[1] - start[1]];
        let length = d[0].hypot(d[1]);
        Element {
            start,
            end,
            centre: [0.5 * (start[0] + end[0]), 0.5 * (start[1] + end[1])],
            tangent: [d[0] / length, d[1] / length],
            normal,
            length,
            kind,
        }
    }

    /// Point at arc parameter `s ∈ [−ℓ/2, ℓ/2]` from the centre.
    #[inline]
    pub fn at(&self, s: f64) -> Point {
        [
            self.centre[0] + s * self.tangent[0],
            self.centre[1] + s * self.tangent[1],
        ]
    }
}

/// The discretised water boundary of the landing problem.
#[derive(Debug, Clone)]
pub struct Mesh {
    /// All elements in boundary order.
    pub elements: Vec<Element>,
    /// Free-surface elements per side (N_f).
    pub free_per_side: usize,
    /// Indices of the wetted interface (beam bottom) elements (N_S of them).
    pub interface: Range<usize>,
    /// Which wetted-surface variant built this mesh.
    pub wetted_surface: WettedSurface,
}

impl Mesh {
    /// Build the mesh of D1 for a beam of length `length` and draft `draft`
    /// (m) with `n_interface` interface elements, `free_per_side` free-surface
    /// elements of length `free_length` on each side.
    pub fn landing(
        length: f64,
        draft: f64,
        n_interface: usize,
        free_per_side: usize,
        free_length: f64,
        surface: WettedSurface,
    ) -> Mesh {
        let half = 0.5 * length;
        let ls = length / n_interface as f64;
        let z_bottom = match surface {
            WettedSurface::Waterline => 0.0,
            _ => -draft,
        };
        let up = [0.0, 1.0];
        let mut left: Vec<Element> = Vec::new();
        // Left free surface, far end first; positions from the beam end so
        // that the two sides are exact mirror images.
        for k in 0..free_per_side {
            let x0 = -half - (free_per_side - k) as f64 * free_length;
            let x1 = -half - (free_per_side - k - 1) as f64 * free_length;
            left.push(Element::new(
                [x0, 0.0],
                [x1, 0.0],
                up,
                ElementKind::FreeSurface,
            ));
        }
        if surface == WettedSurface::Closed {
            let n_side = ((draft / ls).round() as usize).max(1);
            for k in 0..n_side {
                let z0 = -draft * k as f64 / n_side as f64;
                let z1 = -draft * (k + 1) as f64 / n_side as f64;
                left.push(Element::new(
                    [-half, z0],
                    [-half, z1],
                    [1.0, 0.0],
                    ElementKind::Side,
                ));
            }
        }
        let first_interface = left.len();
        let n_left_interface = n_interface / 2;
        for k in 0..n_left_interface {
            let x0 = -half + k as f64 * ls;
            let x1 = -half + (k + 1) as f64 * ls;
            left.push(Element::new(
                [x0, z_bottom],
                [x1, z_bottom],
                up,
                ElementKind::Interface,
            ));
        }
        // Mirror: X → −X, traversal reversed, horizontal normals flipped.
        let mirror = |e: &Element| {
            Element::new(
                [-e.end[0], e.end[1]],
                [-e.start[0], e.start[1]],
                [-e.normal[0], e.normal[1]],
                e.kind,
            )
        };
        let mut elements = left.clone();
        if n_interface % 2 == 1 {
            let x = ls * 0.5;
            elements.push(Element::new(
                [-x, z_bottom],
                [x, z_bottom],
                up,
                ElementKind::Interface,
            ));
        }
        elements.extend(left.iter().rev().map(mirror));
        Mesh {
            elements,
            free_per_side,
            interface: first_interface..first_interface + n_interface,
            wetted_surface: surface,
        }
    }

    /// The mesh a resolved configuration describes.
    pub fn from_config(c: &crate::config::Config) -> Mesh {
        let w = &c.water;
        let fb = &c.floating_beam;
        Mesh::landing(
            fb.length,
            fb.draft,
            w.interface_elements,
            w.free_surface_elements_per_side,
            w.free_surface_element_length
                .expect("a resolved configuration"),
            w.wetted_surface,
        )
    }

    /// Total number of elements N.
    pub fn len(&self) -> usize {
        self.elements.len()
    }

    /// Whether the mesh has no elements.
    pub fn is_empty(&self) -> bool {
        self.elements.is_empty()
    }

    /// Indices of the elements that are not on the free surface
    /// (interface and sides), a contiguous block in the middle.
    pub fn structure_range(&self) -> Range<usize> {
        self.free_per_side..self.len() - self.free_per_side
    }

    /// Whether element `i` lies on the free surface.
    #[inline]
    pub fn is_free(&self, i: usize) -> bool {
        i < self.free_per_side || i >= self.len() - self.free_per_side
    }

    /// Far-left to far-right extent of the free surface (m): the default
    /// length scale of the log kernel (D11).
    pub fn span(&self) -> f64 {
        self.elements.last().expect("mesh").end[0] - self.elements[0].start[0]
    }
}
