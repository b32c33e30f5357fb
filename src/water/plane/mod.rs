//! The water of a plate (issue 26): one uniform grid of square zero-draft
//! panels on Z = 0, the plate's footprint and the free surface around it
//! alike, over infinitely deep water or a flat bed.
//!
//! On a flat boundary the double layer vanishes (∂G/∂n = 0 between points
//! of one plane), so Green's identity on Z = 0 is a single layer alone:
//! `φ(p) = (1/2π) ∫∫ φ_n(q) / |p − q| dS_q`, with φ_n = ∂φ/∂Z the normal
//! velocity out of the water. With φ and φ_n constant on each panel and
//! the identity collocated at the panels' centres, `φ = S φ_n`
//! ([`single_layer`]): S is the Neumann-to-Dirichlet map of deep water,
//! the 3-D counterpart of the 2-D water's `ln r` system. On a uniform grid
//! S depends only on the offset between panels, a symmetric block-Toeplitz
//! matrix with Toeplitz blocks, whose product costs O(N log N) by the FFT
//! of its circulant embedding ([`single_layer::FastSingleLayer`]); the
//! dense matrix is the reference.
//!
//! What is here: the grid ([`grid`]), S dense and fast, and the water's
//! instantaneous answer with the free surface at rest ([`impulsive`]: the
//! footprint's potential and the impulsive added mass), and the water
//! stepped in time behind the stepper's seam ([`water`]), checked against
//! closed forms; and the infinite plate's steady response to a moving
//! footprint ([`steady`]), the reference a settled moving-load run will be
//! checked against; the absorbing zone along the grid's four sides
//! ([`zone`]); and a flat bed, by the layer's Neumann function in place of
//! 1/(2πr) ([`bed`]). Incident waves are the next part of issue 26.

pub mod bed;
pub mod grid;
pub mod impulsive;
pub mod single_layer;
pub mod steady;
pub mod water;
pub mod zone;
