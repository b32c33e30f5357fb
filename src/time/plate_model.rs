//! Everything fixed for a run of the plate (docs/model.md §3b, "The
//! plate's water"): the landing beam over a free Kirchhoff plate on 3-D
//! water, the water on one grid of square panels (the plate's footprint
//! and the free surface around it), stepped by the same
//! [`crate::time::stepper::Stepper`] as the 2-D model through
//! [`Coupled`].

use crate::config::plate_rules::grid_counts;
use crate::config::{Config, WaterOperator};
use crate::structure::modal::Structure;
use crate::structure::motion::Motion;
use crate::structure::plate_modes::PlateModes;
use crate::time::coupled::{system_inverse, AircraftLoads, Coupled};
use crate::time::model::ModelError;
use crate::time::scheme::Scheme;
use crate::water::plane::grid::PlaneGrid;
use crate::water::plane::water::{PlaneOperator, PlaneSea, PlaneWater};
use crate::water::plane::zone::PlaneZone;
use crate::water::Hydrodynamics;
use nalgebra::{DMatrix, DVector};

/// Everything fixed during a run of the plate.
pub struct PlateModel {
    /// The resolved configuration.
    pub config: Config,
    /// The aircraft's and the plate's modes, masses, stiffnesses, gear.
    pub structure: Structure,
    /// The water on the plane grid.
    pub water: PlaneWater,
    /// The time scheme's weights.
    pub scheme: Scheme,
    /// Prescribed horizontal motion.
    pub motion: Motion,
    fluid_damping: DMatrix<f64>,
    system_inverse: DMatrix<f64>,
    loads: AircraftLoads,
    /// The plate's modes at its centre (X = Y = 0).
    pub(crate) modes_at_centre: DVector<f64>,
    /// The footprint panels whose centres are nearest the plate's centre
    /// (one, two or four, by the counts' parity): the centre's pressure is
    /// their mean.
    pub(crate) centre_panels: Vec<usize>,
    /// The landing beam's modes at its centre, ψ(0).
    pub(crate) landing_at_centre: DVector<f64>,
    /// The plate's modes at the footprint panels' centres (N_P × M_f, the
    /// water's footprint order) and those centres (m).
    pub(crate) modes_at_footprint: DMatrix<f64>,
    pub(crate) footprint_centres: Vec<(f64, f64)>,
}

impl PlateModel {
    /// Validate the configuration and build the model: the plate's dry
    /// modes, the water's operator and the step's constant matrices.
    pub fn new(config: &Config) -> Result<PlateModel, ModelError> {
        let config = crate::plan::resolve(config.clone())?;
        let c = &config;
        if !c.is_plate() {
            return Err(ModelError::Config(crate::config::ConfigErrors(vec![
                crate::config::ConfigError {
                    path: "floating_beam".into(),
                    value: String::new(),
                    rule: "is the 2-D model's (time::model::Model); a PlateModel holds a floating_plate".into(),
                },
            ])));
        }
        let structure = Structure::new(c);
        let nm = Scheme::from_config(&c.time);
        let plate = structure.floating.plate().expect("a plate");
        let grid = grid_of(c);
        let (a, b) = plate.half_sizes();
        let centres = grid.centres();
        let wetted: Vec<bool> = centres
            .iter()
            .map(|&(x, y)| x.abs() < a && y.abs() < b)
            .collect();
        let shapes = panel_shapes(plate, &centres, &wetted);
        let operator = match c.water.operator {
            Some(WaterOperator::Dense) => PlaneOperator::Dense,
            _ => PlaneOperator::Fast,
        };
        let sea = PlaneSea {
            density: c.water.density,
            gravity: c.gravity,
            zone: c
                .water
                .absorbing_zone
                .as_ref()
                .map(|z| PlaneZone::new(&grid, z)),
            depth: c.water.depth,
        };
        let water = PlaneWater::new(grid, wetted.clone(), &shapes, sea, nm, operator)
            .map_err(ModelError::PlaneWater)?;
        let fp = water.footprint();
        let modes_at_footprint = DMatrix::from_fn(fp.len(), plate.len(), |k, m| shapes[m][fp[k]]);
        let footprint_centres = fp.iter().map(|&i| centres[i]).collect();
        let fluid_damping = water.damping();
        let system_inverse =
            system_inverse(&structure, &nm, &fluid_damping).ok_or(ModelError::SingularStructure)?;
        let mut modes_at_centre = DVector::zeros(plate.len());
        plate.values_into(0.0, 0.0, modes_at_centre.as_mut_slice());
        let nearest = centres
            .iter()
            .map(|&(x, y)| x.hypot(y))
            .fold(f64::INFINITY, f64::min);
        let centre_panels = (0..centres.len())
            .filter(|&i| wetted[i] && centres[i].0.hypot(centres[i].1) <= nearest * (1.0 + 1e-9))
            .collect();
        let landing_at_centre = DVector::from_fn(structure.landing.len(), |m, _| {
            structure.landing.value(m, 0.0)
        });
        let motion = Motion::of(c);
        let loads = AircraftLoads::new(c, &structure, &motion);
        Ok(PlateModel {
            structure,
            water,
            scheme: nm,
            motion,
            fluid_damping,
            system_inverse,
            loads,
            modes_at_centre,
            centre_panels,
            landing_at_centre,
            modes_at_footprint,
            footprint_centres,
            config,
        })
    }

    /// Number of time steps of the configured run.
    pub fn steps(&self) -> usize {
        self.config.steps()
    }

    /// The plate's dry modes.
    pub fn plate(&self) -> &PlateModes {
        self.structure.floating.plate().expect("a plate")
    }

    /// The plate's deflection W(X, Y) = Σ Φ_m(X, Y) Q_m (m) for the
    /// floating part `q` of the modal state.
    pub fn deflection(&self, q: &[f64], x: f64, y: f64) -> f64 {
        let p = self.plate();
        q.iter()
            .enumerate()
            .map(|(m, qm)| p.value(m, x, y) * qm)
            .sum()
    }
}

/// The grid of a resolved plate configuration: the plate's panels and the
/// margins', centred on the plate's centre.
pub fn grid_of(c: &Config) -> PlaneGrid {
    let (nx, ny) = grid_counts(c).expect("a resolved plate's grid");
    PlaneGrid::centred(nx, ny, c.water.panel_size.expect("resolved"))
}

/// Every mode's value at every panel centre under the plate (0 elsewhere,
/// where the water does not read it), one vector a mode.
fn panel_shapes(plate: &PlateModes, centres: &[(f64, f64)], wetted: &[bool]) -> Vec<Vec<f64>> {
    let nf = plate.len();
    let mut shapes = vec![vec![0.0; centres.len()]; nf];
    let mut values = vec![0.0; nf];
    for (i, &(x, y)) in centres.iter().enumerate() {
        if wetted[i] {
            plate.values_into(x, y, &mut values);
            for (s, v) in shapes.iter_mut().zip(&values) {
                s[i] = *v;
            }
        }
    }
    shapes
}

impl Coupled for PlateModel {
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
