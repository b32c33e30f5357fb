//! The run configuration: one JSON document, SI units throughout
//! (docs/model.md §1). `schemas/config.schema.json` describes the same fields
//! for editors; this module is the authority and refuses anything it does
//! not understand before any work is done.

use parse::{array_for_object, json_rule, number_token};
use serde::{Deserialize, Serialize};
use std::fmt;

mod motion;
mod parse;
mod plate;
pub(crate) mod plate_rules;
pub(crate) mod problems;
pub(crate) mod rules;
mod waves;

pub use motion::{Phase, Rotation, Start, Until};
pub use plate::{FloatingPlate, FunctionCounts, Margin, MarginXY, PlateModeCount, MAX_FUNCTIONS};
pub use waves::{
    Heading, SeaSpectrum, Waves, DEFAULT_COMPONENTS, DEFAULT_GAMMA, DEFAULT_RAMP_PERIODS,
    DEFAULT_SEED,
};

/// The paper's §7.2 landing case, the default run (shipped as
/// `examples/paper-7.2.json`; embedded so it cannot drift from the file).
pub const PAPER_7_2: &str = include_str!("../../examples/paper-7.2.json");

/// Relative tolerance on floating equilibrium m_f = ρ d (docs/model.md §5).
pub const BUOYANCY_TOLERANCE: f64 = 1e-6;

/// What a 2-D water count left out of the document holds: a plate's water
/// has none, a beam's must give them (the rules say so).
pub const ABSENT_COUNT: usize = usize::MAX;

fn absent_count() -> usize {
    ABSENT_COUNT
}

fn is_absent_count(n: &usize) -> bool {
    *n == ABSENT_COUNT
}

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
    /// The aircraft, idealised as an elastic beam. A platform in waves
    /// alone leaves it out, with `gear` and `touchdown`
    /// ([`Config::has_aircraft`]).
    #[serde(
        default = "LandingBeam::absent",
        skip_serializing_if = "LandingBeam::is_absent"
    )]
    pub landing_beam: LandingBeam,
    /// The floating platform as a beam on 2-D water (the paper); left out
    /// for a plate ([`Config::floating_plate`]).
    #[serde(
        default = "FloatingBeam::absent",
        skip_serializing_if = "FloatingBeam::is_absent"
    )]
    pub floating_beam: FloatingBeam,
    /// The floating platform as a plate on 3-D water, in place of
    /// `floating_beam`; absent = the beam.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floating_plate: Option<FloatingPlate>,
    /// The landing gear: one spring–damper at the landing beam's centre (the
    /// paper), or several named units along it; left out (no units) with
    /// the aircraft.
    #[serde(
        default = "GearSpec::absent",
        skip_serializing_if = "GearSpec::is_absent"
    )]
    pub gear: GearSpec,
    /// Whether a gear unit may pull the deck (`attached`, the paper) or acts
    /// only in compression (`unilateral`); default `attached`.
    #[serde(default)]
    pub gear_contact: GearContact,
    /// Wing lift during the roll-out; absent = none (the paper).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lift: Option<Lift>,
    /// Where and how the aircraft touches down (a landing). A take-off
    /// gives `start` instead, from which this is derived (and not written
    /// out).
    #[serde(
        default = "Touchdown::absent",
        skip_serializing_if = "Touchdown::is_derived"
    )]
    pub touchdown: Touchdown,
    /// A take-off's parked start, in place of `touchdown`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<Start>,
    /// The horizontal motion in phases of constant acceleration; absent: a
    /// landing's `touchdown.ax` until the aircraft is at rest.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motion: Option<Vec<Phase>>,
    /// The take-off rotation; absent = none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<Rotation>,
    /// The water and its boundary-element discretisation.
    pub water: Water,
    /// Incident waves; absent = calm water (the paper).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waves: Option<Waves>,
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
    /// Roll inertia about the fuselage axis I_x (kg m²): on a plate, roll
    /// becomes a rigid degree of freedom of the aircraft; absent, the
    /// aircraft does not roll. Only with a `floating_plate`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_inertia: Option<f64>,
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
    /// Y offset from the fuselage axis (m, + toward +Y): on a plate, the
    /// unit rests on the deck at Y = touchdown.y + lateral; default 0.
    /// Only with a `floating_plate`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub lateral: f64,
    /// The tyres' contact rectangle: the unit's load spread uniformly over
    /// it, centred on the contact point; absent, a point load. Only with a
    /// `floating_plate`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub footprint: Option<Footprint>,
}

/// A gear unit's contact rectangle on the deck.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Footprint {
    /// Along X (m).
    pub length: f64,
    /// Along Y (m).
    pub width: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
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

impl LandingBeam {
    /// No aircraft: what a document without `landing_beam` holds (no
    /// modes, which a given one cannot have).
    pub fn absent() -> LandingBeam {
        LandingBeam {
            length: 0.0,
            bending_stiffness: 0.0,
            mass_per_length: 0.0,
            modes: 0,
            roll_inertia: None,
        }
    }

    /// Whether this stands for no aircraft.
    pub fn is_absent(&self) -> bool {
        *self == LandingBeam::absent()
    }
}

impl FloatingBeam {
    /// No beam: what a document without `floating_beam` holds (a plate's;
    /// no modes, which a given one cannot have).
    pub fn absent() -> FloatingBeam {
        FloatingBeam {
            length: 0.0,
            thickness: 0.0,
            draft: 0.0,
            bending_stiffness: 0.0,
            mass_per_length: 0.0,
            modes: 0,
        }
    }

    /// Whether this stands for no beam.
    pub fn is_absent(&self) -> bool {
        *self == FloatingBeam::absent()
    }
}

impl GearSpec {
    /// No gear: a document without `gear`.
    pub fn absent() -> GearSpec {
        GearSpec::Units(Vec::new())
    }

    /// Whether there is no unit at all.
    pub fn is_absent(&self) -> bool {
        matches!(self, GearSpec::Units(u) if u.is_empty())
    }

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
                lateral: 0.0,
                footprint: None,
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
    pub fn path(&self, i: usize, f: &str) -> String {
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
    /// L(t) = f · m_l l g · (V_X(t)/V_ref)², V_ref the reference speed
    /// (default: the touchdown speed V_X0).
    SpeedSquared,
}

/// Wing lift: an upward load distributed along the landing beam like its
/// weight.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lift {
    /// Fraction f of the weight carried by the wings at the reference
    /// speed, in [0, 1]; default 1.
    #[serde(default = "one")]
    pub fraction: f64,
    /// How the lift varies with speed.
    pub law: LiftLaw,
    /// Reference speed V_ref (m/s, > 0) at which the wings carry f times
    /// the weight: a take-off's lift-off speed V_LOF; default the
    /// touchdown speed V_X0 (a landing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference_speed: Option<f64>,
}

fn one() -> f64 {
    1.0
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
    /// Lateral position Y of the fuselage axis on a plate's deck (m, 0 =
    /// its centreline); default 0. Only with a `floating_plate`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub y: f64,
    /// Horizontal speed V_X0 (m/s).
    pub vx: f64,
    /// Vertical speed V_Z0 (m/s, negative down).
    pub vz: f64,
    /// Horizontal acceleration a_X (m/s², negative brakes) until the
    /// aircraft is at rest; absent when `motion` gives the phases.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ax: Option<f64>,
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
    /// Whether the document gave it, or it stands for a take-off's `start`.
    #[serde(skip)]
    pub origin: TouchdownOrigin,
}

/// Where a configuration's [`Touchdown`] came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TouchdownOrigin {
    /// Written in the document: a landing.
    #[default]
    Given,
    /// Neither `touchdown` nor `start` was given (refused by the rules).
    Absent,
    /// Derived from `start`: a take-off, parked and settled.
    Start,
}

impl Touchdown {
    fn absent() -> Touchdown {
        Touchdown {
            x: 0.0,
            z: 0.0,
            y: 0.0,
            vx: 0.0,
            vz: 0.0,
            ax: None,
            pitch: 0.0,
            pitch_rate: 0.0,
            settled: false,
            origin: TouchdownOrigin::Absent,
        }
    }

    fn is_derived(&self) -> bool {
        self.origin != TouchdownOrigin::Given
    }

    /// The settled state a take-off's `start` stands for: at rest on the
    /// gear (at `start.vx`), the landing beam's centre a longest free
    /// length above the deck's top, so that no unit starts inside it
    /// (the static solution then compresses them all).
    fn of_start(s: &Start, c: &Config) -> Touchdown {
        let longest = c
            .gear
            .units()
            .iter()
            .map(|u| u.free_length)
            .fold(0.0, f64::max);
        Touchdown {
            x: s.x,
            z: 0.5 * c.deck_thickness() + longest,
            y: 0.0,
            vx: s.vx,
            vz: 0.0,
            ax: None,
            pitch: 0.0,
            pitch_rate: 0.0,
            settled: true,
            origin: TouchdownOrigin::Start,
        }
    }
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
    /// Elements on the wetted interface N_S; required with a floating beam
    /// ([`ABSENT_COUNT`] where left out).
    #[serde(default = "absent_count", skip_serializing_if = "is_absent_count")]
    pub interface_elements: usize,
    /// Free-surface elements on each side N_f; required with a floating
    /// beam ([`ABSENT_COUNT`] where left out).
    #[serde(default = "absent_count", skip_serializing_if = "is_absent_count")]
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
    /// The water operator (src/water/line.rs, src/water/fast.rs); default `fast`
    /// wherever it applies (a uniform collinear free surface), else `dense`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub operator: Option<WaterOperator>,
    /// A numerical beach on the outer part of each free surface (D12,
    /// src/water/zone.rs); absent = none (the truncated surface reflects).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub absorbing_zone: Option<AbsorbingZone>,
    /// Water depth h (m): a flat, impermeable sea bed at Z = −h under the
    /// whole water (D13); absent = infinitely deep, the paper's water.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth: Option<f64>,
    /// A plate's water: the side h of the grid's square panels (m); the
    /// plate's length and breadth must be whole numbers of panels. Default
    /// (resolved): the largest such h at most a tenth of the shorter side.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub panel_size: Option<f64>,
    /// A plate's water: how far the free surface reaches beyond each edge
    /// of the plate (m), rounded to whole panels. Default (resolved): the
    /// plate's breadth each way.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin: Option<Margin>,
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
    /// for the zone's length (src/water/zone.rs, [`crate::water::zone::default_strength`]).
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
    /// The time scheme (src/time/scheme.rs); default `newmark`, the paper's.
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

/// A time scheme with its parameter (what [`crate::time::scheme::Scheme`] is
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

    /// Parse a JSON document and check every rule. Defaults that follow from
    /// other fields are left unresolved: [`crate::plan::resolve`] fills them.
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
        let mut config = config;
        config.derive_touchdown();
        let errors = config.problems();
        if errors.is_empty() {
            Ok(config)
        } else {
            Err(ConfigErrors(errors))
        }
    }

    /// A take-off's touchdown from its `start` (idempotent; nothing for a
    /// landing, or where the document gave both, which the rules refuse).
    pub fn derive_touchdown(&mut self) {
        if let Some(s) = &self.start {
            if self.touchdown.origin != TouchdownOrigin::Given {
                self.touchdown = Touchdown::of_start(s, self);
            }
        }
    }

    /// Whether the configuration has an aircraft: `landing_beam` given.
    /// Without one, the platform floats in waves alone: no gear units, no
    /// motion, no aircraft in the outputs.
    pub fn has_aircraft(&self) -> bool {
        !self.landing_beam.is_absent()
    }

    /// Whether the platform is a plate (on 3-D water), not a beam.
    pub fn is_plate(&self) -> bool {
        self.floating_plate.is_some()
    }

    /// The deck's thickness h (m): the beam's or the plate's (the gear
    /// spans Z_0 − h/2).
    pub fn deck_thickness(&self) -> f64 {
        match &self.floating_plate {
            Some(p) => p.thickness,
            None => self.floating_beam.thickness,
        }
    }

    /// The deck's length along X (m): the beam's or the plate's.
    pub fn deck_length(&self) -> f64 {
        match &self.floating_plate {
            Some(p) => p.length,
            None => self.floating_beam.length,
        }
    }

    /// Whether this is a take-off (a `start`), not a landing.
    pub fn is_take_off(&self) -> bool {
        self.start.is_some()
    }

    /// Number of time steps (the run ends at the last step ≤ `time.end`).
    pub fn steps(&self) -> usize {
        (self.time.end / self.time.step * (1.0 + 1e-12)).floor() as usize
    }
}
