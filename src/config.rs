//! The run configuration: one JSON document, SI units throughout
//! (docs/model.md §1). `schemas/config.schema.json` describes the same fields
//! for editors; this module is the authority and refuses anything it does
//! not understand before any work is done.

use crate::kinematics::Rollout;
use serde::{Deserialize, Serialize};
use std::fmt;

/// The paper's §7.2 landing case, the default run (shipped as
/// `examples/paper-7.2.json`; embedded so it cannot drift from the file).
pub const PAPER_7_2: &str = include_str!("../examples/paper-7.2.json");

/// Relative tolerance on floating equilibrium m_f = ρ d (docs/model.md §5).
pub const BUOYANCY_TOLERANCE: f64 = 1e-6;

/// A complete landing configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// JSON Schema reference for editors (ignored).
    #[serde(rename = "$schema", default, skip_serializing_if = "Option::is_none")]
    pub schema: Option<String>,
    /// Free text describing the case (ignored by the solver).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Gravitational acceleration g (m/s²).
    pub gravity: f64,
    /// The aircraft, idealised as an elastic beam.
    pub landing_beam: LandingBeam,
    /// The floating platform.
    pub floating_beam: FloatingBeam,
    /// The landing gear: one spring–damper at the landing beam's centre (the
    /// paper), or several named units along it.
    pub gear: GearSpec,
    /// Whether a gear unit may pull the deck (`attached`, the paper) or acts
    /// only in compression (`unilateral`); default `attached`.
    #[serde(default)]
    pub gear_contact: GearContact,
    /// Wing lift during the roll-out; absent = none (the paper).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lift: Option<Lift>,
    /// Where and how the aircraft touches down.
    pub touchdown: Touchdown,
    /// The water and its boundary-element discretisation.
    pub water: Water,
    /// Time stepping.
    pub time: Time,
    /// Where profiles are sampled for output.
    #[serde(default)]
    pub output: Output,
}

/// The landing beam (aircraft).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LandingBeam {
    /// Length l (m).
    pub length: f64,
    /// Bending stiffness E_l I_l (N m²).
    pub bending_stiffness: f64,
    /// Mass per length m_l (kg/m).
    pub mass_per_length: f64,
    /// Number of dry modes M_l (including heave and pitch).
    pub modes: usize,
}

/// The floating beam (platform).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FloatingBeam {
    /// Length L (m).
    pub length: f64,
    /// Thickness h (m).
    pub thickness: f64,
    /// Draft d (m).
    pub draft: f64,
    /// Bending stiffness E_f I_f (N m²).
    pub bending_stiffness: f64,
    /// Mass per length m_f (kg/m); must equal ρ d.
    pub mass_per_length: f64,
    /// Number of dry modes M_f (including heave and pitch).
    pub modes: usize,
}

/// The landing gear.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gear {
    /// Spring stiffness K (N/m); 0 means no spring.
    pub stiffness: f64,
    /// Damping coefficient C (N s/m); 0 means no damper.
    pub damping: f64,
    /// Free length of the spring l_K (m).
    pub free_length: f64,
}

/// One gear unit: a vertical spring–damper at `position` along the landing
/// beam, its lower end on the deck at X_C(t) + position.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a gear unit object")]
pub struct GearUnit {
    /// Unique name (e.g. `nose`, `main`).
    pub name: String,
    /// x̄ along the landing beam from its centre (m, + toward +X, the
    /// direction of travel).
    pub position: f64,
    /// Spring stiffness K (N/m); 0 means no spring.
    pub stiffness: f64,
    /// Damping coefficient C (N s/m); 0 means no damper.
    pub damping: f64,
    /// Free length of the spring l_K (m).
    pub free_length: f64,
}

/// The gear as configured: the paper's single unit at the centre, or a list.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum GearSpec {
    /// One unit at x̄ = 0 (the paper's object form).
    Single(Gear),
    /// Several named units.
    Units(Vec<GearUnit>),
}

impl GearSpec {
    /// Name of the unit of the object form.
    pub const SINGLE_NAME: &'static str = "gear";

    /// The units, the object form as the one unit `gear` at x̄ = 0.
    pub fn units(&self) -> Vec<GearUnit> {
        match self {
            GearSpec::Single(g) => vec![GearUnit {
                name: Self::SINGLE_NAME.into(),
                position: 0.0,
                stiffness: g.stiffness,
                damping: g.damping,
                free_length: g.free_length,
            }],
            GearSpec::Units(u) => u.clone(),
        }
    }

    /// The object form's gear, if that is the form.
    pub fn single(&self) -> Option<&Gear> {
        match self {
            GearSpec::Single(g) => Some(g),
            GearSpec::Units(_) => None,
        }
    }

    /// The object form's gear, mutably, if that is the form.
    pub fn single_mut(&mut self) -> Option<&mut Gear> {
        match self {
            GearSpec::Single(g) => Some(g),
            GearSpec::Units(_) => None,
        }
    }

    /// JSON path of unit `i`'s field `f` as a user wrote it.
    fn path(&self, i: usize, f: &str) -> String {
        match self {
            GearSpec::Single(_) => format!("gear.{f}"),
            GearSpec::Units(_) => format!("gear[{i}].{f}"),
        }
    }
}

// An object is the single unit, an array the list; dispatching on the JSON
// type (not `untagged`) keeps serde's field paths and messages.
impl<'de> Deserialize<'de> for GearSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = GearSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a gear object or an array of gear units")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, m: A) -> Result<GearSpec, A::Error> {
                Gear::deserialize(serde::de::value::MapAccessDeserializer::new(m))
                    .map(GearSpec::Single)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, s: A) -> Result<GearSpec, A::Error> {
                Vec::<GearUnit>::deserialize(serde::de::value::SeqAccessDeserializer::new(s))
                    .map(GearSpec::Units)
            }
        }
        d.deserialize_any(V)
    }
}

/// Contact law of the gear units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GearContact {
    /// Every unit always acts and may pull (the paper).
    #[default]
    Attached,
    /// A unit acts only while compressed and pushing: K e + C ė < 0 with
    /// e ≤ 0 (D7 signs); it lifts off and lands again as the motion says.
    Unilateral,
}

/// How wing lift varies with the roll-out speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LiftLaw {
    /// L(t) = f · m_l l g · (V_X(t)/V_X0)².
    SpeedSquared,
}

/// Wing lift: an upward load distributed along the landing beam like its
/// weight.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lift {
    /// Fraction f of the weight carried by the wings at touchdown, in [0, 1].
    pub fraction: f64,
    /// How the lift falls with speed.
    pub law: LiftLaw,
}

/// Touchdown state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Touchdown {
    /// Contact position X_0 along the floating beam (m, 0 = its middle).
    pub x: f64,
    /// Height Z_0 of the landing beam's centre above the floating beam's
    /// mass centre (m); the gear spans Z_0 − h/2.
    pub z: f64,
    /// Horizontal speed V_X0 (m/s).
    pub vx: f64,
    /// Vertical speed V_Z0 (m/s, negative down).
    pub vz: f64,
    /// Horizontal acceleration a_X (m/s², negative brakes).
    pub ax: f64,
    /// Pitch attitude θ (rad, nose up positive): the landing beam starts
    /// rotated about its centre, w(x̄, 0) = θ x̄; default 0.
    #[serde(default)]
    pub pitch: f64,
    /// Pitch rate θ̇ (rad/s); default 0.
    #[serde(default)]
    pub pitch_rate: f64,
    /// Start settled: both beams at rest in their static equilibrium under
    /// gravity with the aircraft parked on its gear at X_0 (the modal static
    /// solution, every unit acting), the water at rest; then the roll-out
    /// begins. A moving-load start without the shock of a sudden weight.
    /// Default false (the paper's touchdown).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub settled: bool,
}

/// Where the wetted interface sits (D1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WettedSurface {
    /// At Z = −d under the beam, the ends open (the paper's 2N_f + N_S).
    Draft,
    /// At the waterline Z = 0: a thin plate, every element collinear.
    Waterline,
    /// `draft` plus vertical elements on the beam's ends: a closed boundary.
    Closed,
}

/// How G̃ = ∫_S ln r f dl is integrated (D3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GtildeRule {
    /// The mode shape varies along the element: quadrature to ≲1e-10.
    Exact,
    /// The mode shape taken at the element centre.
    Centre,
}

/// Initial accelerations (D2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialState {
    /// The incompressible water answers the first acceleration at once.
    Consistent,
    /// Φ̇ = 0 everywhere at t = 0, as eq. (14) reads literally.
    Paper,
}

/// Water and its boundary elements.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Water {
    /// Density ρ (kg/m³).
    pub density: f64,
    /// Elements on the wetted interface N_S.
    pub interface_elements: usize,
    /// Free-surface elements on each side N_f.
    pub free_surface_elements_per_side: usize,
    /// Wetted-surface geometry (D1); default `closed`.
    #[serde(default = "default_surface")]
    pub wetted_surface: WettedSurface,
    /// Rule for G̃ (D3); default `exact`.
    #[serde(default = "default_gtilde")]
    pub gtilde_rule: GtildeRule,
    /// Free-surface element length (m); default L/N_S (D9).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free_surface_element_length: Option<f64>,
    /// Length scale R0 of the log kernel ln(r/R0) (m); default: the span of
    /// the truncated free surface (D11).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log_kernel_length: Option<f64>,
    /// The water operator (src/fluid.rs, src/fast.rs); default `fast`
    /// wherever it applies (a uniform collinear free surface), else `dense`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub operator: Option<WaterOperator>,
    /// A numerical beach on the outer part of each free surface (D12,
    /// src/zone.rs); absent = none (the truncated surface reflects).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub absorbing_zone: Option<AbsorbingZone>,
}

/// The absorbing zone (D12): over the outer `length` of each free surface
/// the free-surface condition is damped, with a rate that rises smoothly
/// from 0 at the zone's inner edge to `strength` at the far end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AbsorbingZone {
    /// Length L_a of the zone on each side, from the far end inward (m).
    pub length: f64,
    /// Largest damping rate ν_max (1/s); default: the measured optimum
    /// for the zone's length (src/zone.rs, [`crate::zone::default_strength`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub strength: Option<f64>,
    /// Where the damping enters (D12); default `both`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub form: Option<ZoneForm>,
    /// How ν rises across the zone; default `quadratic`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ramp: Option<ZoneRamp>,
}

/// Where the absorbing zone's damping enters the free-surface conditions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ZoneForm {
    /// Newtonian damping of the kinematic condition, η_t = φ_n − ν η:
    /// φ̈ + ν φ̇ + g φ_n = 0.
    Kinematic,
    /// Both conditions damped at the same rate (Cointe, Clément):
    /// η_t = φ_n − ν η, φ_t = −g η − ν φ: (∂_t + ν)² φ + g φ_n = 0.
    Both,
}

/// The shape s(ξ) of ν = ν_max s(ξ), ξ ∈ [0, 1] from the zone's inner
/// edge to the far end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ZoneRamp {
    /// s = ξ² (Cointe's ramp).
    Quadratic,
    /// s = 3ξ² − 2ξ³ (smooth at both ends, flat at the far end).
    Cubic,
}

/// Which linear algebra steps the water (both give the same results to
/// round-off).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WaterOperator {
    /// The reference: the dense matrix E G of the step, N·N_f a step.
    Dense,
    /// Toeplitz free-surface kernels by the FFT, the structure eliminated:
    /// O(N_f log N_f + N_f N_S) a step.
    Fast,
}

/// Time stepping.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Time {
    /// Time step Δt (s).
    pub step: f64,
    /// End time (s).
    pub end: f64,
    /// The time scheme (src/scheme.rs); default `newmark`, the paper's.
    #[serde(default)]
    pub scheme: SchemeName,
    /// Newmark α (`newmark` only); resolved to 1/4.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub newmark_alpha: Option<f64>,
    /// Newmark δ (`newmark` only); resolved to 1/2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub newmark_delta: Option<f64>,
    /// Generalized-α's spectral radius at ωΔt → ∞ (`generalized-alpha`
    /// only), in [0, 1]; resolved to [`DEFAULT_RHO_INFINITY`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rho_infinity: Option<f64>,
    /// Initial accelerations (D2); default `consistent`.
    #[serde(default = "default_initial")]
    pub initial_state: InitialState,
}

/// ρ∞ when `time.scheme` is `generalized-alpha` and `time.rho_infinity`
/// is absent (chosen by measurement on §7.2: docs/validation.md).
pub const DEFAULT_RHO_INFINITY: f64 = 0.8;

/// `time.scheme`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SchemeName {
    /// Newmark's rule with (α, δ) (the paper, Appendix A).
    #[default]
    Newmark,
    /// Chung & Hulbert's generalized-α with ρ∞.
    GeneralizedAlpha,
}

/// A time scheme with its parameter (what [`crate::scheme::Scheme`] is
/// built from).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeSchemeKind {
    /// Newmark's rule (its α, δ are the scheme's β, γ).
    Newmark,
    /// Generalized-α with spectral radius ρ∞ at ωΔt → ∞.
    GeneralizedAlpha {
        /// ρ∞ ∈ [0, 1].
        rho_infinity: f64,
    },
}

impl Time {
    /// The scheme of a resolved configuration.
    pub fn scheme_kind(&self) -> TimeSchemeKind {
        match self.scheme {
            SchemeName::Newmark => TimeSchemeKind::Newmark,
            SchemeName::GeneralizedAlpha => TimeSchemeKind::GeneralizedAlpha {
                rho_infinity: self.rho_infinity.unwrap_or(DEFAULT_RHO_INFINITY),
            },
        }
    }
}

/// Output sampling.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Points X̄ on the floating beam where W is reported (m); default:
    /// the ends, quarter points and middle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floating_points: Option<Vec<f64>>,
    /// Number of evenly spaced points on the landing beam where w is
    /// reported (ends included); default 21.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub landing_points: Option<usize>,
}

fn default_surface() -> WettedSurface {
    WettedSurface::Closed
}
fn default_gtilde() -> GtildeRule {
    GtildeRule::Exact
}
fn default_initial() -> InitialState {
    InitialState::Consistent
}

/// One thing wrong with a configuration: where, what, and the rule broken.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError {
    /// Field path, e.g. `floating_beam.draft`.
    pub path: String,
    /// The offending value as written (or `-` when there is none).
    pub value: String,
    /// The rule it breaks.
    pub rule: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.value.is_empty() {
            write!(f, "{}: {}", self.path, self.rule)
        } else {
            write!(f, "{} = {}: {}", self.path, self.value, self.rule)
        }
    }
}

/// Every problem found in a configuration (never empty).
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigErrors(pub Vec<ConfigError>);

impl fmt::Display for ConfigErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for ConfigErrors {}

impl Config {
    /// The paper's §7.2 case.
    pub fn paper() -> Config {
        Config::from_json(PAPER_7_2).expect("the embedded paper case is valid")
    }

    /// Parse and validate a JSON document; every default is filled in.
    pub fn from_json(text: &str) -> Result<Config, ConfigErrors> {
        if let Some(path) = array_for_object(text) {
            return Err(ConfigErrors(vec![ConfigError {
                path,
                value: String::new(),
                rule: "invalid type: array, expected a JSON object".into(),
            }]));
        }
        let de = &mut serde_json::Deserializer::from_str(text);
        let config: Config = serde_path_to_error::deserialize(&mut *de).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            ConfigErrors(vec![ConfigError {
                path: if path == "." || path == "?" {
                    "(document)".into()
                } else {
                    path
                },
                value: number_token(text, &inner),
                rule: json_rule(&inner),
            }])
        })?;
        // Anything but whitespace after the document is malformed JSON.
        de.end().map_err(|e| {
            ConfigErrors(vec![ConfigError {
                path: "(document)".into(),
                value: String::new(),
                rule: json_rule(&e),
            }])
        })?;
        config.validated()
    }

    /// Validate, then fill every default that depends on other fields.
    pub fn validated(mut self) -> Result<Config, ConfigErrors> {
        let errors = self.problems();
        if !errors.is_empty() {
            return Err(ConfigErrors(errors));
        }
        let fb = &self.floating_beam;
        let w = &mut self.water;
        let free_len = *w
            .free_surface_element_length
            .get_or_insert(fb.length / w.interface_elements as f64);
        let span = fb.length + 2.0 * w.free_surface_elements_per_side as f64 * free_len;
        w.log_kernel_length.get_or_insert(span);
        if let Some(z) = &mut w.absorbing_zone {
            let g = self.gravity;
            z.strength
                .get_or_insert_with(|| crate::zone::default_strength(z.length, g));
            z.form.get_or_insert(ZoneForm::Both);
            z.ramp.get_or_insert(ZoneRamp::Quadratic);
        }
        let tm = &mut self.time;
        match tm.scheme {
            SchemeName::Newmark => {
                tm.newmark_alpha.get_or_insert(0.25);
                tm.newmark_delta.get_or_insert(0.5);
            }
            SchemeName::GeneralizedAlpha => {
                tm.rho_infinity.get_or_insert(DEFAULT_RHO_INFINITY);
            }
        }
        // The operator: `fast` wherever it applies; asked for where it
        // cannot, refused with the reason.
        let applies = crate::fast::applicability(&crate::mesh::Mesh::from_config(&self));
        let w = &mut self.water;
        match (w.operator, applies) {
            (None, Ok(_)) => w.operator = Some(WaterOperator::Fast),
            (None, Err(_)) => w.operator = Some(WaterOperator::Dense),
            (Some(WaterOperator::Fast), Err(why)) => {
                return Err(ConfigErrors(vec![ConfigError {
                    path: "water.operator".into(),
                    value: "\"fast\"".into(),
                    rule: format!("the fast operator does not apply: {why}; use \"dense\""),
                }]))
            }
            _ => {}
        }
        let half = 0.5 * fb.length;
        self.output
            .floating_points
            .get_or_insert_with(|| vec![-half, -0.5 * half, 0.0, 0.5 * half, half]);
        self.output.landing_points.get_or_insert(21);
        Ok(self)
    }

    /// A resolved configuration as `landing-fsi config` writes it: every
    /// value, except those equal to a default that follows from other
    /// fields or from the time scheme, which are left out so that they
    /// follow an edit of those fields instead of going stale:
    /// `output.floating_points` (the ends, quarter points and middle of
    /// `floating_beam.length`), `water.free_surface_element_length` (L/N_S),
    /// `water.log_kernel_length` (the span), `water.operator` (`fast` where
    /// it applies, else `dense`), `water.absorbing_zone.strength` (from its
    /// length) and the scheme's parameters at their defaults
    /// (`newmark_alpha` 1/4, `newmark_delta` 1/2, `rho_infinity`
    /// [`DEFAULT_RHO_INFINITY`]), so that `time.scheme` alone switches the
    /// scheme. Reading it back resolves to `self`.
    pub fn written(&self) -> Config {
        let mut c = self.clone();
        let fb = &c.floating_beam;
        let half = 0.5 * fb.length;
        if c.output.floating_points.as_deref()
            == Some(&[-half, -0.5 * half, 0.0, 0.5 * half, half][..])
        {
            c.output.floating_points = None;
        }
        let w = &mut c.water;
        let free_len = w.free_surface_element_length;
        if free_len == Some(fb.length / w.interface_elements as f64) {
            w.free_surface_element_length = None;
        }
        if let Some(free_len) = free_len {
            let span = fb.length + 2.0 * w.free_surface_elements_per_side as f64 * free_len;
            if w.log_kernel_length == Some(span) {
                w.log_kernel_length = None;
            }
        }
        if let Some(z) = &mut w.absorbing_zone {
            if z.strength == Some(crate::zone::default_strength(z.length, c.gravity)) {
                z.strength = None;
            }
        }
        let fast_applies =
            crate::fast::applicability(&crate::mesh::Mesh::from_config(self)).is_ok();
        let default_operator = if fast_applies {
            WaterOperator::Fast
        } else {
            WaterOperator::Dense
        };
        if c.water.operator == Some(default_operator) {
            c.water.operator = None;
        }
        let tm = &mut c.time;
        if tm.newmark_alpha == Some(0.25) {
            tm.newmark_alpha = None;
        }
        if tm.newmark_delta == Some(0.5) {
            tm.newmark_delta = None;
        }
        if tm.rho_infinity == Some(DEFAULT_RHO_INFINITY) {
            tm.rho_infinity = None;
        }
        c
    }

    /// Number of time steps (the run ends at the last step ≤ `time.end`).
    pub fn steps(&self) -> usize {
        (self.time.end / self.time.step * (1.0 + 1e-12)).floor() as usize
    }

    /// The aircraft's prescribed horizontal motion.
    pub fn rollout(&self) -> Rollout {
        Rollout {
            x0: self.touchdown.x,
            v0: self.touchdown.vx,
            a: self.touchdown.ax,
        }
    }

    /// Every broken rule (empty when the configuration is sound).
    pub fn problems(&self) -> Vec<ConfigError> {
        let mut p = Problems::default();
        let c = self;
        p.positive("gravity", c.gravity);
        let lb = &c.landing_beam;
        p.positive("landing_beam.length", lb.length);
        p.positive("landing_beam.bending_stiffness", lb.bending_stiffness);
        p.positive("landing_beam.mass_per_length", lb.mass_per_length);
        p.modes("landing_beam.modes", lb.modes, 2);
        let fb = &c.floating_beam;
        p.positive("floating_beam.length", fb.length);
        p.positive("floating_beam.thickness", fb.thickness);
        p.positive("floating_beam.draft", fb.draft);
        p.positive("floating_beam.bending_stiffness", fb.bending_stiffness);
        p.positive("floating_beam.mass_per_length", fb.mass_per_length);
        p.modes("floating_beam.modes", fb.modes, 3);
        if fb.draft.is_finite() && fb.thickness.is_finite() && fb.draft > fb.thickness {
            p.push(
                "floating_beam.draft",
                fb.draft,
                format!(
                    "must not exceed floating_beam.thickness = {} (the beam would sink)",
                    fb.thickness
                ),
            );
        }
        let units = c.gear.units();
        if units.is_empty() {
            p.push("gear", "[]", "must hold at least one gear unit".into());
        }
        for (i, u) in units.iter().enumerate() {
            p.non_negative(&c.gear.path(i, "stiffness"), u.stiffness);
            p.non_negative(&c.gear.path(i, "damping"), u.damping);
            p.positive(&c.gear.path(i, "free_length"), u.free_length);
            p.finite(&c.gear.path(i, "position"), u.position);
            if u.name.trim().is_empty() {
                p.push(&c.gear.path(i, "name"), "\"\"", "must not be empty".into());
            }
            if let Some(j) = units[..i].iter().position(|v| v.name == u.name) {
                p.push(
                    &c.gear.path(i, "name"),
                    &u.name,
                    format!("must be unique (gear[{j}] has the same name)"),
                );
            }
            let half_l = 0.5 * lb.length;
            if u.position.is_finite() && lb.length.is_finite() && u.position.abs() > half_l {
                p.push(
                    &c.gear.path(i, "position"),
                    u.position,
                    format!(
                        "must lie on the landing beam, within [{}, {}] m of its centre",
                        -half_l, half_l
                    ),
                );
            }
        }
        let t = &c.touchdown;
        for (name, v) in [
            ("x", t.x),
            ("z", t.z),
            ("vx", t.vx),
            ("vz", t.vz),
            ("ax", t.ax),
            ("pitch", t.pitch),
            ("pitch_rate", t.pitch_rate),
        ] {
            p.finite(&format!("touchdown.{name}"), v);
        }
        if t.pitch.is_finite() && t.pitch.abs() > 0.35 {
            p.push(
                "touchdown.pitch",
                t.pitch,
                "must be at most 0.35 rad (20°) in magnitude: the beams' vertical motions are linear in the attitude".into(),
            );
        }
        if t.settled {
            for (name, v) in [
                ("vz", t.vz),
                ("pitch", t.pitch),
                ("pitch_rate", t.pitch_rate),
            ] {
                if v != 0.0 {
                    p.push(
                        &format!("touchdown.{name}"),
                        v,
                        "must be 0 with touchdown.settled = true (the aircraft starts at rest on its gear)".into(),
                    );
                }
            }
            if c.gear_contact == GearContact::Unilateral {
                p.push(
                    "touchdown.settled",
                    true,
                    "needs gear_contact = \"attached\": the settled state has every unit acting, which a unilateral unit may not be".into(),
                );
            }
        }
        if t.pitch != 0.0 && c.gear_contact == GearContact::Attached {
            p.push(
                "touchdown.pitch",
                t.pitch,
                "must be 0 with gear_contact = \"attached\" (attached units at different heights would pull the deck from t = 0); use \"unilateral\"".into(),
            );
        }
        if let Some(l) = &c.lift {
            if !(l.fraction.is_finite() && (0.0..=1.0).contains(&l.fraction)) {
                p.push(
                    "lift.fraction",
                    l.fraction,
                    "must lie in [0, 1] (the share of the weight the wings carry at touchdown)"
                        .into(),
                );
            }
            if l.law == LiftLaw::SpeedSquared && t.vx == 0.0 {
                p.push(
                    "lift.law",
                    "speed-squared",
                    "needs touchdown.vx ≠ 0 (the lift scales with (V_X/V_X0)²)".into(),
                );
            }
        }
        let w = &c.water;
        p.positive("water.density", w.density);
        if w.interface_elements < 4 || w.interface_elements < fb.modes {
            p.push(
                "water.interface_elements",
                w.interface_elements,
                format!(
                    "must be at least 4 and at least floating_beam.modes = {} (each mode needs elements to be seen by the water)",
                    fb.modes
                ),
            );
        }
        if w.free_surface_elements_per_side < 10 {
            p.push(
                "water.free_surface_elements_per_side",
                w.free_surface_elements_per_side,
                "must be at least 10".to_string(),
            );
        }
        if let Some(l) = w.free_surface_element_length {
            p.positive("water.free_surface_element_length", l);
        }
        if let Some(r0) = w.log_kernel_length {
            p.positive("water.log_kernel_length", r0);
        }
        if let Some(z) = &w.absorbing_zone {
            p.positive("water.absorbing_zone.length", z.length);
            if let Some(s) = z.strength {
                p.positive("water.absorbing_zone.strength", s);
            }
            let free_len = w
                .free_surface_element_length
                .unwrap_or(fb.length / w.interface_elements.max(1) as f64);
            let extent = w.free_surface_elements_per_side as f64 * free_len;
            if z.length.is_finite() && z.length > 0.0 && free_len.is_finite() && free_len > 0.0 {
                if z.length > extent {
                    p.push(
                        "water.absorbing_zone.length",
                        z.length,
                        format!(
                            "must not exceed the free surface beyond each beam end, N_f × element length = {} m",
                            extent
                        ),
                    );
                } else if z.length > extent - free_len {
                    p.push(
                        "water.absorbing_zone.length",
                        z.length,
                        format!(
                            "leaves no undamped free surface between the beam end and the zone (the free surface reaches {extent} m beyond each end; keep at least one element of {free_len} m)"
                        ),
                    );
                } else if z.length < 2.0 * free_len {
                    p.push(
                        "water.absorbing_zone.length",
                        z.length,
                        format!(
                            "must span at least 2 free-surface elements (2 × {free_len} m): a shorter zone has no damped element to ramp over"
                        ),
                    );
                }
            }
        }
        let tm = &c.time;
        p.positive("time.step", tm.step);
        p.positive("time.end", tm.end);
        if tm.step.is_finite() && tm.end.is_finite() && tm.step > 0.0 && tm.end > 0.0 {
            if tm.end < tm.step {
                p.push(
                    "time.end",
                    tm.end,
                    format!("must be at least one time.step = {}", tm.step),
                );
            } else if tm.end / tm.step > 1e8 {
                p.push("time.end", tm.end, "must be at most 1e8 steps".to_string());
            }
        }
        if tm.step.is_finite() && tm.step > 0.0 {
            // The archive stamps step k at k·Δt in integer nanoseconds.
            let ns = tm.step * 1e9;
            if (ns - ns.round()).abs() > 1e-3 || ns.round() < 1.0 {
                p.push(
                    "time.step",
                    tm.step,
                    "must be a whole number of nanoseconds (archive time stamps are k·Δt in ns)"
                        .into(),
                );
            }
        }
        match tm.scheme {
            SchemeName::Newmark => {
                if let Some(r) = tm.rho_infinity {
                    p.push(
                        "time.rho_infinity",
                        r,
                        "is a parameter of time.scheme = \"generalized-alpha\"; time.scheme is \"newmark\" (whose parameters are newmark_alpha, newmark_delta)".into(),
                    );
                }
                let al = tm.newmark_alpha.unwrap_or(0.25);
                let de = tm.newmark_delta.unwrap_or(0.5);
                p.finite("time.newmark_alpha", al);
                p.finite("time.newmark_delta", de);
                if al.is_finite() && de.is_finite() {
                    if de < 0.5 {
                        p.push(
                            "time.newmark_delta",
                            de,
                            "must be at least 1/2 (Newmark is unconditionally stable only for δ ≥ 1/2)"
                                .into(),
                        );
                    } else if al < 0.25 * (de + 0.5) * (de + 0.5) * (1.0 - 1e-12) {
                        p.push(
                            "time.newmark_alpha",
                            al,
                            format!(
                                "must be at least (δ + 1/2)²/4 = {} for δ = {de} (unconditional stability)",
                                0.25 * (de + 0.5) * (de + 0.5)
                            ),
                        );
                    }
                }
            }
            SchemeName::GeneralizedAlpha => {
                for (name, v) in [
                    ("newmark_alpha", tm.newmark_alpha),
                    ("newmark_delta", tm.newmark_delta),
                ] {
                    if let Some(v) = v {
                        p.push(
                            &format!("time.{name}"),
                            v,
                            "is a parameter of time.scheme = \"newmark\"; time.scheme is \"generalized-alpha\" (whose parameter rho_infinity sets α_m, α_f, β and γ)".into(),
                        );
                    }
                }
                if let Some(r) = tm.rho_infinity {
                    if !(r.is_finite() && (0.0..=1.0).contains(&r)) {
                        p.push(
                            "time.rho_infinity",
                            r,
                            "must lie in [0, 1] (the spectral radius at ωΔt → ∞: 1 damps nothing, 0 annihilates the unresolved modes in one step)".into(),
                        );
                    }
                }
            }
        }
        // Physical consistency: only once the pieces are individually sound.
        if p.0.is_empty() {
            let md = w.density * fb.draft;
            if ((fb.mass_per_length - md) / md).abs() > BUOYANCY_TOLERANCE {
                p.push(
                    "floating_beam.mass_per_length",
                    fb.mass_per_length,
                    format!(
                        "must equal water.density × floating_beam.draft = {md} (floating equilibrium, relative tolerance {BUOYANCY_TOLERANCE:e})"
                    ),
                );
            }
            let gap = t.z - 0.5 * fb.thickness;
            if gap <= 0.0 {
                p.push(
                    "touchdown.z",
                    t.z,
                    format!(
                        "must be above the deck, floating_beam.thickness/2 = {} (the gear spans z − h/2)",
                        0.5 * fb.thickness
                    ),
                );
            } else {
                for (i, u) in units.iter().enumerate() {
                    let height = gap + t.pitch * u.position;
                    if height <= 0.0 {
                        p.push(
                            &c.gear.path(i, "position"),
                            u.position,
                            format!(
                                "starts below the deck: touchdown.z − h/2 + touchdown.pitch × position = {height} m must be > 0"
                            ),
                        );
                    }
                }
            }
            let half = 0.5 * fb.length;
            let (lo, hi) = c.rollout().range(tm.end);
            if lo >= -half && hi <= half {
                for (i, u) in units.iter().enumerate() {
                    let (a, b) = (lo + u.position, hi + u.position);
                    if a < -half || b > half {
                        let x = if a < -half { a } else { b };
                        p.push(
                            &c.gear.path(i, "position"),
                            u.position,
                            format!(
                                "the unit's contact point X_C + position leaves the deck (reaches X = {x:.6} m; deck is [{}, {}] m) before time.end = {}",
                                -half, half, tm.end
                            ),
                        );
                    }
                }
            }
            if lo < -half || hi > half {
                let (where_, x) = if lo < -half {
                    ("leaves", lo)
                } else {
                    ("leaves", hi)
                };
                p.push(
                    "touchdown",
                    format!("x {} vx {} ax {}", t.x, t.vx, t.ax),
                    format!(
                        "the contact point {where_} the deck (reaches X = {x:.6} m; deck is [{}, {}] m) before time.end = {}",
                        -half, half, tm.end
                    ),
                );
            }
            if let Some(pts) = &c.output.floating_points {
                for (i, &x) in pts.iter().enumerate() {
                    if !x.is_finite() || x.abs() > half {
                        p.push(
                            &format!("output.floating_points[{i}]"),
                            x,
                            format!(
                                "must lie on the floating beam, within [{}, {}] m",
                                -half, half
                            ),
                        );
                    }
                }
            }
            if let Some(n) = c.output.landing_points {
                if n < 2 {
                    p.push("output.landing_points", n, "must be at least 2".into());
                }
            }
        }
        p.0
    }
}

/// serde_json's message. A data error loses its " at line L column C"
/// (the path says where); malformed JSON keeps it (the path cannot).
fn json_rule(e: &serde_json::Error) -> String {
    let msg = e.to_string();
    if e.is_data() {
        if let Some(i) = msg.rfind(" at line ") {
            return msg[..i].to_string();
        }
    }
    msg
}

/// Where an array stands for one of the configuration's objects (serde
/// would read it positionally); `None` for malformed JSON, which the
/// deserializer reports itself.
fn array_for_object(text: &str) -> Option<String> {
    let doc: serde_json::Value = serde_json::from_str(text).ok()?;
    if doc.is_array() {
        return Some("(document)".into());
    }
    [
        "landing_beam",
        "floating_beam",
        "touchdown",
        "water",
        "time",
        "output",
    ]
    .into_iter()
    .find(|k| doc.get(k).is_some_and(serde_json::Value::is_array))
    .map(str::to_string)
}

/// The number serde_json could not hold (e.g. `1e999`), as written; empty
/// for every other error.
fn number_token(text: &str, e: &serde_json::Error) -> String {
    if !e.to_string().starts_with("number out of range") {
        return String::new();
    }
    let Some(line) = text.lines().nth(e.line().saturating_sub(1)) else {
        return String::new();
    };
    let is_num = |b: u8| b.is_ascii_digit() || matches!(b, b'.' | b'e' | b'E' | b'+' | b'-');
    let bytes = line.as_bytes();
    let mut end = e.column().min(bytes.len());
    while end < bytes.len() && is_num(bytes[end]) {
        end += 1;
    }
    let mut start = end;
    while start > 0 && is_num(bytes[start - 1]) {
        start -= 1;
    }
    line[start..end].to_string()
}

#[derive(Default)]
struct Problems(Vec<ConfigError>);

impl Problems {
    fn push(&mut self, path: &str, value: impl fmt::Display, rule: String) {
        self.0.push(ConfigError {
            path: path.to_string(),
            value: value.to_string(),
            rule,
        });
    }
    fn finite(&mut self, path: &str, v: f64) {
        if !v.is_finite() {
            self.push(path, v, "must be a finite number".into());
        }
    }
    fn positive(&mut self, path: &str, v: f64) {
        if !(v.is_finite() && v > 0.0) {
            self.push(path, v, "must be a finite number > 0".into());
        }
    }
    fn non_negative(&mut self, path: &str, v: f64) {
        if !(v.is_finite() && v >= 0.0) {
            self.push(path, v, "must be a finite number ≥ 0".into());
        }
    }
    fn modes(&mut self, path: &str, n: usize, least: usize) {
        if !(least..=200).contains(&n) {
            let why = if least == 2 {
                "heave and pitch: 2 is a rigid aircraft"
            } else {
                "heave, pitch and at least one elastic mode"
            };
            self.push(path, n, format!("must be between {least} and 200 ({why})"));
        }
    }
}
