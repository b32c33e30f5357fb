//! The water: how it responds to the structure's motion.
//!
//! [`mesh`] lays out the boundary, [`green`] integrates the ln r kernel over
//! its elements, [`bem`] assembles the single and double layers; [`line`]
//! is the water on a line of boundary elements as the time stepper sees it
//! (the dense reference operator), [`fast`] its structured operator;
//! [`zone`] the absorbing zone; [`plane`] the plate's water on a plane grid
//! of panels (its single layer, dense and by FFT, so far); [`steady`] the steady moving-load solutions
//! that runs are checked against. What the stepper asks of any water is the
//! [`Hydrodynamics`] trait.

pub mod bem;
pub mod dispersion;
pub mod fast;
pub mod fast_bed;
pub mod fast_surface;
pub mod green;
pub mod gtilde;
pub mod incident;
pub mod line;
pub mod line_waves;
pub mod mesh;
pub mod plane;
pub mod stability;
pub mod steady;
pub mod zone;

use nalgebra::DMatrix;
use std::any::Any;

/// Potentials on every unknown of a water (element or panel) at one time
/// (m²/s, m²/s², m²/s³).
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

/// A water's scratch for one step, owned by the run that steps it (so that
/// one water serves any number of runs at once) and allocated once.
pub struct WaterWork(Box<dyn Any + Send>);

impl WaterWork {
    /// Wrap a water's own scratch.
    pub fn new<T: Any + Send>(work: T) -> WaterWork {
        WaterWork(Box::new(work))
    }

    /// The scratch as the water that made it knows it.
    ///
    /// # Panics
    /// If it was made by another kind of water (a programming error).
    pub fn get_mut<T: Any>(&mut self) -> &mut T {
        self.0
            .downcast_mut()
            .expect("scratch of the water that steps it")
    }
}

/// What the time stepper asks of a water, whatever its geometry: the one
/// seam between the structure's modal equations and the fluid
/// (docs/architecture.md).
///
/// The water is linear in the structure's modal velocity: after a step the
/// potential rate on the wetted surface is Φ̇_S = C_S Q̇ + h_S, h from the
/// state before the step, so the load the water puts on the floating modes
/// is −C_d Φ̇_S = −(C_d C_S) Q̇ − C_d h_S: a constant damping matrix and a
/// load from the history. Every method leaves its numbers in buffers the
/// caller owns; none allocates.
pub trait Hydrodynamics: Send + Sync {
    /// Number of unknowns (elements or panels).
    fn len(&self) -> usize;

    /// Whether there are none.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of floating modes it couples to (M_f).
    fn modes(&self) -> usize;

    /// Scratch for [`Hydrodynamics::history`] and [`Hydrodynamics::advance`].
    fn work(&self) -> WaterWork;

    /// h(t) for the step to time `t` from the state of the previous step
    /// into `work`; `q_dot_old` is that step's Q̇ (it enters only where the
    /// scheme weighs old values). Known forcing (incident waves) is part
    /// of h.
    fn history(&self, s: &WaterState, q_dot_old: &[f64], t: f64, work: &mut WaterWork);

    /// C_d h_S of the history in `work`, with the Froude–Krylov load of
    /// any incident waves at its time (N/m per unit width and mode).
    fn history_load(&self, work: &mut WaterWork, out: &mut [f64]);

    /// Complete the step with the new modal velocity `q_dot`: Φ̇ = C Q̇ + h,
    /// then Φ and Φ̈ by the scheme's rules.
    fn advance(&self, s: &mut WaterState, q_dot: &[f64], work: &mut WaterWork);

    /// C_d Φ̇_S of a state at time `t` (with any incident waves'
    /// Froude–Krylov part): the (negated) water load on the modes.
    fn load(&self, s: &WaterState, t: f64, out: &mut [f64]);

    /// C_d C_S (M_f × M_f, kg/s per unit width): what the new Q̇ adds to
    /// the water's load.
    fn damping(&self) -> DMatrix<f64>;

    /// The instantaneous added mass C_d S_S (M_f × M_f, kg per unit width)
    /// of the consistent start (D2): incompressible water answers Q̈ at once.
    fn added_mass(&self) -> DMatrix<f64>;

    /// Set Φ̇ on the structure's unknowns to S Q̈(0) (the consistent start).
    fn start(&self, s: &mut WaterState, q_ddot: &[f64]);

    /// Unknown `i` in words, for a diverged run's message
    /// (`element 12 (FreeSurface)`).
    fn describe(&self, i: usize) -> String;
}
