//! The structure's modes sampled where the observers look: their values
//! and second and third derivatives at fixed output positions along both
//! beams and under the gear units, from which the observation layer derives
//! bending moments, shear forces and accelerations
//! ([`crate::observe::design`]). Built once with the model.

use crate::structure::beam_modes::BeamModes;
use nalgebra::DMatrix;

/// Mode values and their second and third derivatives at fixed positions.
#[derive(Debug, Clone)]
pub(crate) struct Sampling {
    /// The positions (m, beam frame).
    pub(crate) x: Vec<f64>,
    /// f_m(x_i), rows = positions.
    pub(crate) value: DMatrix<f64>,
    /// f_m″(x_i) (1/m²).
    pub(crate) second: DMatrix<f64>,
    /// f_m‴(x_i) (1/m³).
    pub(crate) third: DMatrix<f64>,
}

impl Sampling {
    fn new(modes: &BeamModes, x: &[f64]) -> Sampling {
        let n = modes.len();
        let d: Vec<[f64; 4]> = (0..n)
            .flat_map(|m| x.iter().map(move |&x| modes.derivatives(m, x)))
            .collect();
        let at = |order: usize| DMatrix::from_fn(x.len(), n, |i, m| d[m * x.len() + i][order]);
        Sampling {
            x: x.to_vec(),
            value: at(0),
            second: at(2),
            third: at(3),
        }
    }
}

/// What turns a modal state into design quantities: the modes' values and
/// derivatives at the output positions, and the stiffnesses. Built once
/// with the model.
#[derive(Debug, Clone)]
pub struct DesignBasis {
    pub(crate) floating_ei: f64,
    pub(crate) landing_ei: f64,
    pub(crate) gravity: f64,
    pub(crate) floating_points: Sampling,
    pub(crate) floating_centres: Sampling,
    pub(crate) landing_points: Sampling,
    /// f_m″(0) of the floating modes (1/m²).
    pub(crate) curvature_mid: Vec<f64>,
    /// ψ_m(0) of the landing modes.
    pub(crate) landing_centre: Vec<f64>,
    /// The floating modes, evaluated at the units' moving contact points
    /// (present once [`DesignBasis::with_gear_units`] gave units).
    pub(crate) floating_modes: Option<BeamModes>,
    /// x̄_u of each gear unit (m).
    pub(crate) unit_positions: Vec<f64>,
    /// ψ_m″(x̄_u), one row per unit (1/m²).
    pub(crate) unit_landing_curvature: Vec<Vec<f64>>,
}

impl DesignBasis {
    /// The basis for the floating modes at `floating_points` and
    /// `centres` and the landing modes at `landing_points` (all m, each
    /// beam's own frame); stiffnesses E_fI_f, E_lI_l (N m²) and g (m/s²).
    pub fn new(
        floating: (&BeamModes, f64),
        landing: (&BeamModes, f64),
        floating_points: &[f64],
        centres: &[f64],
        landing_points: &[f64],
        gravity: f64,
    ) -> DesignBasis {
        let (fl, floating_ei) = floating;
        let (ll, landing_ei) = landing;
        DesignBasis {
            floating_ei,
            landing_ei,
            gravity,
            floating_points: Sampling::new(fl, floating_points),
            floating_centres: Sampling::new(fl, centres),
            landing_points: Sampling::new(ll, landing_points),
            curvature_mid: (0..fl.len()).map(|m| fl.derivative(m, 0.0, 2)).collect(),
            landing_centre: (0..ll.len()).map(|m| ll.value(m, 0.0)).collect(),
            floating_modes: None,
            unit_positions: Vec::new(),
            unit_landing_curvature: Vec::new(),
        }
    }

    /// The same basis that also derives the design quantities under gear
    /// units at `positions` x̄_u (m, along the landing beam): the floating
    /// modes `floating` are evaluated at each unit's contact point as it
    /// moves, the landing modes' curvature at x̄_u once here.
    pub fn with_gear_units(
        mut self,
        floating: &BeamModes,
        landing: &BeamModes,
        positions: &[f64],
    ) -> DesignBasis {
        self.floating_modes = Some(floating.clone());
        self.unit_positions = positions.to_vec();
        self.unit_landing_curvature = positions
            .iter()
            .map(|&x| {
                (0..landing.len())
                    .map(|m| landing.derivative(m, x, 2))
                    .collect()
            })
            .collect();
        self
    }

    /// x̄_u of the gear units the basis derives quantities under (m).
    pub fn unit_positions(&self) -> &[f64] {
        &self.unit_positions
    }

    /// g (m/s²): the acceleration scale of the history.
    pub fn gravity(&self) -> f64 {
        self.gravity
    }

    /// Floating-beam output points (m).
    pub fn floating_points(&self) -> &[f64] {
        &self.floating_points.x
    }

    /// Interface element centres (m).
    pub fn floating_centres(&self) -> &[f64] {
        &self.floating_centres.x
    }

    /// Landing-beam output points (m, x̄ from its centre).
    pub fn landing_points(&self) -> &[f64] {
        &self.landing_points.x
    }
}
