//! What the coupled step asks of a model, whatever its platform: the
//! structure's modal matrices and gear, the water behind the
//! [`Hydrodynamics`] seam, the scheme, the prescribed motion and the
//! aircraft's own loads. The 2-D [`crate::time::model::Model`] (a beam on
//! a line of elements) and the 3-D [`crate::time::plate_model::PlateModel`]
//! (a plate on a plane grid) both give it, and
//! [`crate::time::stepper::Stepper`] steps either.

use crate::config::Config;
use crate::structure::modal::Structure;
use crate::structure::motion::Motion;
use crate::time::scheme::Scheme;
use crate::water::Hydrodynamics;
use nalgebra::DMatrix;

/// A model the stepper can step.
pub trait Coupled: Sync {
    /// The resolved configuration.
    fn config(&self) -> &Config;
    /// Modes, masses, stiffnesses, gear.
    fn structure(&self) -> &Structure;
    /// The time scheme's weights.
    fn scheme(&self) -> &Scheme;
    /// Prescribed horizontal motion.
    fn motion(&self) -> &Motion;
    /// The water, as the stepper sees any water.
    fn hydrodynamics(&self) -> &dyn Hydrodynamics;
    /// C̃0 = C_d C_S, the fluid's constant damping block (M_f × M_f).
    fn fluid_damping(&self) -> &DMatrix<f64>;
    /// (K0 + m6 M̃ + a9 C̃0)⁻¹: the gear enters each step as a rank-one term.
    fn system_inverse(&self) -> &DMatrix<f64>;
    /// Wing lift and the take-off rotation.
    fn aircraft_loads(&self) -> &AircraftLoads;

    /// Whether there is wing lift.
    fn has_lift(&self) -> bool {
        self.aircraft_loads().lift_at_reference.is_some()
    }

    /// Whether there is a rotation.
    fn has_rotation(&self) -> bool {
        self.aircraft_loads().rotation.is_some()
    }

    /// Wing lift's modal load on the landing beam's heave coordinate at
    /// time `t` (N, per unit width in 2-D): ½ f m_l l g (V_X(t)/V_ref)²,
    /// 0 without lift.
    fn lift_load(&self, t: f64) -> f64 {
        let l = self.aircraft_loads();
        match l.lift_at_reference {
            Some(l0) => {
                let r = self.motion().velocity(t) / l.lift_reference_speed;
                l0 * r * r
            }
            None => 0.0,
        }
    }

    /// The rotation's modal load on the landing beam's pitch coordinate at
    /// time `t` (N, per unit width in 2-D): M ψ₂′ over [t_R, t_R + duration), else 0.
    fn rotation_load(&self, t: f64) -> f64 {
        match self.aircraft_loads().rotation {
            Some(RotationLoad { load, from, to }) if t >= from && t < to => load,
            _ => 0.0,
        }
    }
}

/// The take-off rotation as the step applies it.
#[derive(Debug, Clone, Copy)]
pub struct RotationLoad {
    /// M ψ₂′ on the pitch coordinate q₂ (N per unit width).
    pub load: f64,
    /// t_R, when |V_X| first reaches V_R (s).
    pub from: f64,
    /// t_R + duration (s).
    pub to: f64,
}

/// The aircraft's own prescribed loads: wing lift and the rotation.
#[derive(Debug, Clone)]
pub struct AircraftLoads {
    /// Wing lift's modal load on the heave coordinate at the reference
    /// speed, ½ f m_l l g (N, per unit width in 2-D); scaled by
    /// (V_X/V_ref)² each step.
    pub lift_at_reference: Option<f64>,
    /// The lift's reference speed V_ref (m/s): `lift.reference_speed`, or
    /// the touchdown speed.
    pub lift_reference_speed: f64,
    /// The rotation's modal load on the pitch coordinate and when it acts.
    pub rotation: Option<RotationLoad>,
}

impl AircraftLoads {
    /// The loads of configuration `c` on the landing beam of `structure`
    /// moving by `motion`.
    pub fn new(c: &Config, structure: &Structure, motion: &Motion) -> AircraftLoads {
        // A uniform load p along the landing beam loads only heave:
        // p ∫ψ dx̄ = (p l/2) e_1, the weight's own distribution.
        let lift_at_reference = c.lift.as_ref().map(|l| {
            0.5 * l.fraction * c.landing_beam.mass_per_length * c.landing_beam.length * c.gravity
        });
        let lift_reference_speed = c
            .lift
            .as_ref()
            .and_then(|l| l.reference_speed)
            .unwrap_or(c.touchdown.vx);
        let half_l = 0.5 * c.landing_beam.length;
        // The couple 12 M x̄/l³ along the beam does the work M θ, θ = ψ₂′ q₂
        // (ψ₂ ∝ x̄ the pitch mode): its modal load is M ψ₂′ on q₂ alone.
        let rotation = c.rotation.as_ref().and_then(|r| {
            let t_r = motion.first_reaching(r.speed, c.time.end)?;
            let slope = structure.landing.value(1, half_l) / half_l;
            Some(RotationLoad {
                load: r.moment * slope,
                from: t_r,
                to: t_r + r.duration.unwrap_or(f64::INFINITY),
            })
        });
        AircraftLoads {
            lift_at_reference,
            lift_reference_speed,
            rotation,
        }
    }
}

/// (K0 + m6 M̃ + a9 C̃0)⁻¹ of a structure, its water's damping
/// `fluid_damping` on the floating block; None when singular.
pub fn system_inverse(
    structure: &Structure,
    scheme: &Scheme,
    fluid_damping: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    let (nl, n) = (structure.n_landing(), structure.dim());
    let nf = n - nl;
    let mut s0 = DMatrix::zeros(n, n);
    for i in 0..n {
        s0[(i, i)] = structure.stiffness[i] + scheme.m6 * structure.mass[i];
    }
    for i in 0..nf {
        for j in 0..nf {
            s0[(nl + i, nl + j)] += scheme.a9 * fluid_damping[(i, j)];
        }
    }
    s0.try_inverse()
}
