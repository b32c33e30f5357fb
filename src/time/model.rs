//! Everything fixed for a run: the resolved configuration, the structure's
//! modal model, the water operator, the time scheme, the prescribed motion
//! and the constant matrices of the step (paper eq. 44, Appendix A); and
//! the structure sampled where the observers look.

use crate::config::Config;
use crate::structure::modal::Structure;
use crate::structure::motion::Motion;
use crate::structure::sampling::DesignBasis;
use crate::time::coupled::{system_inverse, AircraftLoads, Coupled};
use crate::time::scheme::Scheme;
use crate::water::line::{LineWater, WaterError};
use crate::water::mesh::Mesh;
use crate::water::Hydrodynamics;
use nalgebra::{DMatrix, DVector};

/// Why a model could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The configuration breaks a rule.
    #[error("{0}")]
    Config(#[from] crate::config::ConfigErrors),
    /// The water operator is singular.
    #[error(transparent)]
    Water(#[from] WaterError),
    /// The plate's water could not be set up.
    #[error("the plate's water: {0}")]
    PlaneWater(String),
    /// The structural system matrix cannot be inverted.
    #[error("the structural step matrix K̃ + m6 M̃ + a9 C̃ is singular")]
    SingularStructure,
}

/// Everything fixed during a run.
pub struct Model {
    /// The resolved configuration.
    pub config: Config,
    /// Modes, masses, stiffnesses, gear.
    pub structure: Structure,
    /// The water operator.
    pub water: LineWater,
    /// The time scheme's weights.
    pub scheme: Scheme,
    /// Prescribed horizontal motion.
    pub motion: Motion,
    /// Mode values and derivatives at the output positions, for the
    /// design quantities observers derive (M, V, accelerations).
    pub design: DesignBasis,
    /// C̃0 = C_d C_2, the fluid's constant damping block (M_f × M_f).
    pub(crate) fluid_damping: DMatrix<f64>,
    /// (K0 + m6 M̃ + a9 C̃0)⁻¹: the gear enters each step as a rank-one term.
    pub(crate) system_inverse: DMatrix<f64>,
    /// Floating modes at interface centres (N_S × M_f).
    pub(crate) modes_at_centres: DMatrix<f64>,
    /// Floating modes at the output points.
    pub(crate) modes_at_points: DMatrix<f64>,
    /// Floating modes at X = 0.
    pub(crate) modes_at_mid: DVector<f64>,
    /// Landing modes at the landing output points.
    pub(crate) landing_at_points: DMatrix<f64>,
    /// x̄ of the landing output points (m).
    pub landing_points: Vec<f64>,
    /// Landing modes at the landing beam's centre, ψ(0) (for w(0), D7).
    pub(crate) landing_at_centre: DVector<f64>,
    /// Wing lift and the take-off rotation.
    pub(crate) loads: AircraftLoads,
    /// ∫ f_m dX and ∫ X f_m dX over the beam (exact).
    pub(crate) mode_integrals: Vec<(f64, f64)>,
    /// Interface elements bracketing X = 0 and the weight of the first (D5).
    pub(crate) mid_pressure: (usize, usize, f64),
}

impl Model {
    /// Validate the configuration and build the model (the expensive setup).
    pub fn new(config: &Config) -> Result<Model, ModelError> {
        let config = crate::plan::resolve(config.clone())?;
        if config.is_plate() {
            return Err(ModelError::Config(crate::config::ConfigErrors(vec![
                crate::config::ConfigError {
                    path: "floating_plate".into(),
                    value: String::new(),
                    rule: "is not the 2-D model's (a floating_beam on a line of elements): a plate on 3-D water is built by time::plate_model::PlateModel, which `landing-fsi run` chooses for it".into(),
                },
            ])));
        }
        let c = &config;
        let structure = Structure::new(c);
        let nm = Scheme::from_config(&c.time);
        let fb = &c.floating_beam;
        let mesh = Mesh::from_config(c);
        let water = LineWater::new(mesh, structure.floating_beam(), c, nm)?;
        let (nl, nf) = (structure.n_landing(), structure.n_floating());
        let mesh = &water.mesh;
        let ns = mesh.interface.len();
        let fluid_damping = water.damping();
        let system_inverse =
            system_inverse(&structure, &nm, &fluid_damping).ok_or(ModelError::SingularStructure)?;
        let fl = structure.floating_beam();
        let centres: Vec<f64> = mesh.elements[mesh.interface.clone()]
            .iter()
            .map(|e| e.centre[0])
            .collect();
        let modes_at_centres = DMatrix::from_fn(ns, nf, |i, m| fl.value(m, centres[i]));
        let pts = c.output.floating_points.clone().expect("resolved");
        let modes_at_points = DMatrix::from_fn(pts.len(), nf, |i, m| fl.value(m, pts[i]));
        let modes_at_mid = DVector::from_fn(nf, |m, _| fl.value(m, 0.0));
        let nlp = c.output.landing_points.expect("resolved");
        let half_l = 0.5 * c.landing_beam.length;
        let landing_points: Vec<f64> = (0..nlp)
            .map(|i| -half_l + c.landing_beam.length * i as f64 / (nlp - 1) as f64)
            .collect();
        let landing_at_points = DMatrix::from_fn(nlp, nl, |i, m| {
            structure.landing.value(m, landing_points[i])
        });
        let landing_at_centre = DVector::from_fn(nl, |m, _| structure.landing.value(m, 0.0));
        let motion = Motion::of(&config);
        let loads = AircraftLoads::new(c, &structure, &motion);
        let half = 0.5 * fb.length;
        let mode_integrals = (0..nf)
            .map(|m| (fl.integral(m, -half, half), fl.first_moment(m, -half, half)))
            .collect();
        let mid_pressure = interpolation(&centres, 0.0);
        let design = DesignBasis::new(
            (fl, fb.bending_stiffness),
            (&structure.landing, c.landing_beam.bending_stiffness),
            &pts,
            &centres,
            &landing_points,
            c.gravity,
        )
        .with_gear_units(
            fl,
            &structure.landing,
            &structure
                .gear
                .units
                .iter()
                .map(|u| u.position)
                .collect::<Vec<_>>(),
        );
        Ok(Model {
            motion,
            structure,
            water,
            scheme: nm,
            design,
            fluid_damping,
            system_inverse,
            modes_at_centres,
            modes_at_points,
            modes_at_mid,
            landing_at_points,
            landing_points,
            landing_at_centre,
            loads,
            mode_integrals,
            mid_pressure,
            config,
        })
    }

    /// Number of time steps of the configured run.
    pub fn steps(&self) -> usize {
        self.config.steps()
    }

    /// The boundary mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.water.mesh
    }

    /// Static modal solution of the whole structure under gravity and the
    /// gear preloads with the aircraft parked at `x_contact`, every unit
    /// acting: K̃ x = R ([`Structure::static_solution`]).
    pub fn static_solution(&self, x_contact: f64) -> DVector<f64> {
        self.structure.static_solution(x_contact)
    }

    /// Floating-beam deflection W(X) = Φ(X) Q for modal coordinates `q`.
    pub fn floating_deflection(&self, q: &[f64], x: f64) -> f64 {
        q.iter()
            .enumerate()
            .map(|(m, qm)| self.structure.floating_beam().value(m, x) * qm)
            .sum()
    }
}

impl Coupled for Model {
    fn config(&self) -> &Config {
        &self.config
    }
    fn structure(&self) -> &Structure {
        &self.structure
    }
    fn scheme(&self) -> &Scheme {
        &self.scheme
    }
    fn motion(&self) -> &Motion {
        &self.motion
    }
    fn hydrodynamics(&self) -> &dyn Hydrodynamics {
        &self.water
    }
    fn fluid_damping(&self) -> &DMatrix<f64> {
        &self.fluid_damping
    }
    fn system_inverse(&self) -> &DMatrix<f64> {
        &self.system_inverse
    }
    fn aircraft_loads(&self) -> &AircraftLoads {
        &self.loads
    }
}

/// Linear interpolation between ascending sample positions: (i, i+1, w_i).
fn interpolation(xs: &[f64], x: f64) -> (usize, usize, f64) {
    if xs.len() == 1 || x <= xs[0] {
        return (0, 0, 1.0);
    }
    for i in 0..xs.len() - 1 {
        if x <= xs[i + 1] {
            let w = (xs[i + 1] - x) / (xs[i + 1] - xs[i]);
            return (i, i + 1, w);
        }
    }
    let k = xs.len() - 1;
    (k, k, 1.0)
}
