//! What a configuration implies, before any work (`landing-fsi check`).

use crate::config::{Config, TimeSchemeKind, WettedSurface, BUOYANCY_TOLERANCE};
use crate::structure::modal::Structure;
use crate::tools::plausibility::{depth_report, depth_warnings, plausibility_warnings};
pub use crate::tools::plausibility::{
    DepthReport, CRITICAL_SPEED_MARGIN, GRAVITY_RANGE, SINK_RATE_LIMIT, STROKE_WARNING,
};
pub use crate::tools::warning::Warning;
use crate::tools::warning::{fmt_len, growth_factor, sig};
use crate::water::dispersion;
use crate::water::mesh::Mesh;
use serde::Serialize;
use std::f64::consts::PI;
use std::fmt;

/// The facts a run will rest on, derived from a valid configuration.
#[derive(Debug, Clone, Serialize)]
pub struct CheckReport {
    /// Whether there is an aircraft (a platform in waves alone has none).
    pub aircraft: bool,
    /// Total boundary elements N.
    pub elements: usize,
    /// Free-surface elements per side N_f.
    pub free_surface_per_side: usize,
    /// Wetted interface elements N_S.
    pub interface_elements: usize,
    /// Vertical end elements (both ends together; `closed` only).
    pub side_elements: usize,
    /// Interface element length L/N_S (m).
    pub interface_element_length: f64,
    /// Free-surface element length (m).
    pub free_surface_element_length: f64,
    /// Extent of the truncated free surface beyond each beam end (m).
    pub free_surface_extent: f64,
    /// Log-kernel length R0 (m).
    pub log_kernel_length: f64,
    /// Time step (s).
    pub dt: f64,
    /// The time scheme and its parameters, in words.
    pub scheme: String,
    /// Steps in the run.
    pub steps: usize,
    /// Time of the last step (s).
    pub end_time: f64,
    /// When the aircraft stops (s), if it does before the end.
    pub stop_time: Option<f64>,
    /// Where it stops or is at the end (m).
    pub final_x: f64,
    /// Smallest and largest contact position (m).
    pub contact_range: (f64, f64),
    /// The gear's contact law (`attached` or `unilateral`).
    pub gear_contact: crate::config::GearContact,
    /// Every gear unit: where it sits and the deck it rolls over.
    pub gear_units: Vec<UnitReport>,
    /// Wing lift at touchdown as a fraction of the weight, if any.
    pub lift_fraction: Option<f64>,
    /// The speed at which the wings carry that fraction (m/s): the lift's
    /// reference speed, or the touchdown speed.
    pub lift_reference_speed: Option<f64>,
    /// The motion's phases, a take-off's rotation and lift-off speed, and
    /// the water's critical speeds it crosses.
    pub motion: crate::tools::critical_speeds::MotionReport,
    /// m_f (kg/m).
    pub floating_mass: f64,
    /// ρ d (kg/m).
    pub displaced_mass: f64,
    /// |m_f − ρd|/ρd.
    pub buoyancy_mismatch: f64,
    /// Whether buoyancy balances within the tolerance.
    pub buoyancy_balanced: bool,
    /// First non-zero frequency of the landing beam on its grounded spring (Hz).
    pub landing_system_frequency: f64,
    /// Floating beam's hydrostatic heave frequency √(ρg/m_f)/2π (Hz),
    /// without added mass.
    pub hydrostatic_heave_frequency: f64,
    /// Fastest wave of period ≤ the run time: deep-water group speed g T/(4π) (m/s).
    pub fastest_wave_speed: f64,
    /// Time for it to reach the truncated ends (s).
    pub wave_arrival_time: f64,
    /// Whether that is after the end of the run.
    pub ends_unreached: bool,
    /// The default log-kernel length (the span of the free surface, D11), m.
    pub default_log_kernel_length: f64,
    /// When R0 is not the default: growth rate σ (1/s) of the fastest
    /// spurious free-surface mode with the beam held fixed (0 = none grows).
    pub kernel_growth_rate: Option<f64>,
    /// e^{σT} over the run, when σ is reported.
    pub kernel_growth_factor: Option<f64>,
    /// The water operator that runs (`water.operator`).
    pub water_operator: crate::config::WaterOperator,
    /// Why that operator, and what a step costs.
    pub water_operator_reason: String,
    /// The absorbing zone against the waves the run excites (D12), if any.
    pub absorbing_zone: Option<ZoneReport>,
    /// The water's depth and its critical speeds (D13), if it is finite.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub depth: Option<DepthReport>,
    /// The incident waves, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub waves: Option<crate::tools::wave_report::WaveReport>,
    /// What looks implausible (the run is not refused), see [`warnings`].
    pub warnings: Vec<Warning>,
}

/// The absorbing zone as `check` reports it (D12).
#[derive(Debug, Clone, Serialize)]
pub struct ZoneReport {
    /// Its length on each side (m).
    pub length: f64,
    /// ν_max (1/s).
    pub strength: f64,
    /// Where the damping enters.
    pub form: crate::config::ZoneForm,
    /// The ramp.
    pub ramp: crate::config::ZoneRamp,
    /// Distance from the beam's end to the zone's inner edge (m).
    pub distance: f64,
    /// The longest wave it absorbs to 2 % (m): [`ZONE_BAND`] × its length.
    pub longest_absorbed: f64,
    /// That wave's period (s).
    pub longest_absorbed_period: f64,
    /// The shortest wave that reaches the zone within the run (m): group
    /// speed g T/(4π) × run time = distance; every longer wave reaches it,
    /// up to the wave of period = run time.
    pub shortest_reaching: f64,
    /// The waves the run excites, by name, with their lengths (m): the
    /// aircraft's moving-load wave (phase speed V_X0), and the waves at the
    /// landing system's and the floating beam's hydrostatic heave
    /// frequencies (dry: the water's added mass lowers the latter, so its
    /// wave is at least this long).
    pub excited: Vec<(String, f64)>,
}

/// The longest wave an absorbing zone absorbs, as a multiple of its
/// length: with the default form, ramp and strength the reflection is below
/// 2 % from 8 elements per wavelength to 1.1 L_a (docs/validation.md);
/// `check` claims L_a.
pub const ZONE_BAND: f64 = 1.0;

/// One gear unit as `check` reports it.
#[derive(Debug, Clone, Serialize)]
pub struct UnitReport {
    /// Its name.
    pub name: String,
    /// x̄ along the landing beam (m).
    pub position: f64,
    /// Smallest and largest X of its contact point over the run (m).
    pub contact_range: (f64, f64),
    /// Height of its lower end above the deck at t = 0 (m; ≤ 0: in
    /// contact from touchdown).
    pub initial_gap: f64,
    /// Share of the parked weight it carries on a rigid deck, where that
    /// is statically determinate (one unit, or two at different places).
    pub static_share: Option<f64>,
    /// Its parked static stroke on a rigid deck (m), where the share is known.
    pub static_stroke: Option<f64>,
    /// Its free length (m).
    pub free_length: f64,
}

/// Interface and free-surface elements may differ in length by this
/// factor at most before [`warnings`] notes it: a jump larger than this at
/// the beam's ends is no deliberate grading (the paper's case has 1).
pub const ELEMENT_RATIO: f64 = 4.0;

/// Interface elements up to this fraction of the aircraft's length l (the
/// paper's case: 0.375 l) resolve the load it puts on the deck.
pub const ELEMENTS_PER_AIRCRAFT: f64 = 2.0;

/// Elements per wavelength of the wave the aircraft excites, below which
/// [`warnings`] notes the mesh is too coarse for it (constant elements
/// usually want 10; the paper's case has 6.8).
pub const ELEMENTS_PER_WAVE: f64 = 4.0;

/// `output.floating_points` spanning less than this fraction of the
/// floating beam's length are noted by [`warnings`] (the default points
/// span all of it).
pub const POINTS_COVER: f64 = 0.5;

/// What looks implausible in a valid configuration: each [`Warning`] says
/// what, why it matters and which fields to change. Cheap (no solve).
///
/// - element lengths on the interface and the free surface differing by
///   more than [`ELEMENT_RATIO`];
/// - interface elements longer than l / [`ELEMENTS_PER_AIRCRAFT`];
/// - elements longer than 1/[`ELEMENTS_PER_WAVE`] of the wave the moving
///   aircraft excites: the deep-water wave whose phase speed is the
///   touchdown speed V_X0, λ = 2π V_X0² / g (the 2-D moving-load wave);
/// - free-surface elements longer than 1/[`ELEMENTS_PER_WAVE`] of the
///   shortest of the [`radiated_waves`] (the structure's own frequencies
///   below 1/(2Δt), deep water λ = g/(2π f²));
/// - beam modes whose (dry) frequencies exceed the Nyquist frequency
///   1/(2Δt): how many, which, and what Newmark's rule does to them;
/// - `output.floating_points` spanning less than [`POINTS_COVER`] of the
///   floating beam;
/// - an accelerating roll-out (a_X > 0).
pub fn warnings(c: &Config) -> Vec<Warning> {
    let mut out = Vec::new();
    let w = &c.water;
    let fb = &c.floating_beam;
    let lb = &c.landing_beam;
    let interface = fb.length / w.interface_elements as f64;
    let free = w.free_surface_element_length.unwrap_or(interface);
    let ratio = interface.max(free) / interface.min(free);
    if ratio > ELEMENT_RATIO {
        out.push(Warning {
            kind: "element_ratio",
            fields: vec!["floating_beam.length", "water.interface_elements", "water.free_surface_element_length"],
            message: format!(
                "interface elements ({} m = L/N_S) are {} × {} the free-surface elements ({} m): a jump of more than {ELEMENT_RATIO} at the beam's ends (a length in millimetres typed as metres?)",
                fmt_len(interface),
                sig(ratio, 3),
                if interface > free { "longer than" } else { "shorter than" },
                fmt_len(free)
            ),
        });
    }
    if c.has_aircraft() && interface > lb.length / ELEMENTS_PER_AIRCRAFT {
        out.push(Warning {
            kind: "elements_per_aircraft",
            fields: vec!["water.interface_elements", "floating_beam.length", "landing_beam.length"],
            message: format!(
                "interface elements ({} m) are longer than 1/{ELEMENTS_PER_AIRCRAFT} of the aircraft (l = {} m): the deck under it is resolved by {:.2} elements; raise water.interface_elements to at least {}",
                fmt_len(interface),
                lb.length,
                lb.length / interface,
                (ELEMENTS_PER_AIRCRAFT * fb.length / lb.length).ceil()
            ),
        });
    }
    let v0 = c.touchdown.vx.abs();
    let depth = c.water.depth;
    // Over a bed a load faster than √(gh) excites no steady gravity wave.
    if let Some(wave) = dispersion::wavelength_of_phase_speed(v0, c.gravity, depth) {
        let longest = interface.max(free);
        if longest > wave / ELEMENTS_PER_WAVE {
            out.push(Warning {
                kind: "elements_per_wave",
                fields: vec!["water.interface_elements", "water.free_surface_element_length"],
                message: format!(
                    "elements up to {} m against the {} m wave the aircraft excites (phase speed = touchdown speed {v0} m/s, {}): {:.2} elements per wavelength, fewer than {ELEMENTS_PER_WAVE}; its waves are not resolved",
                    fmt_len(longest),
                    fmt_len(wave),
                    match depth {
                        None => "λ = 2π V²/g".to_string(),
                        Some(h) => format!("V² = (g/k) tanh kh over water.depth = {h} m"),
                    },
                    wave / longest
                ),
            });
        }
    }
    let nyquist = 0.5 / c.time.step;
    let waves = radiated_waves(c);
    if let Some(shortest) = waves
        .iter()
        .min_by(|a, b| a.wavelength.total_cmp(&b.wavelength))
    {
        let limit = shortest.wavelength / ELEMENTS_PER_WAVE;
        if free > limit {
            let extent = w.free_surface_elements_per_side as f64 * free;
            let named: Vec<String> = waves
                .iter()
                .filter(|r| free > r.wavelength / ELEMENTS_PER_WAVE)
                .map(|r| {
                    format!(
                        "{} m at the {} ({} Hz)",
                        sig(r.wavelength, 4),
                        r.source,
                        sig(r.frequency, 4)
                    )
                })
                .collect();
            out.push(Warning {
                kind: "radiated_wave",
                fields: vec!["water.free_surface_element_length", "water.free_surface_elements_per_side"],
                message: format!(
                    "free-surface elements ({} m) are longer than 1/{ELEMENTS_PER_WAVE} of the {} the structure radiates at its own frequencies: {}; waves radiated at such a frequency are not carried by the discrete free surface, so their energy is misrepresented (held near the beam or lost instead of travelling away); to resolve the shortest take water.free_surface_element_length ≤ {} m, and water.free_surface_elements_per_side ≥ {} to keep the free surface's extent of {} m",
                    fmt_len(free),
                    match c.water.depth {
                        None => "deep-water waves λ = g/(2π f²)".to_string(),
                        Some(h) => format!("waves (ω² = g k tanh kh over water.depth = {h} m)"),
                    },
                    named.join(", "),
                    sig(limit, 4),
                    (extent / limit).ceil(),
                    sig(extent, 4)
                ),
            });
        }
    }
    let two_pi = 2.0 * PI;
    let structure = Structure::new(c);
    for (beam, modes, field, dry) in [
        ("landing", &structure.landing, "landing_beam.modes", ""),
        (
            "floating",
            structure.floating_beam(),
            "floating_beam.modes",
            " (dry: the water's added mass lowers them)",
        ),
    ] {
        let f: Vec<f64> = modes.omega().iter().map(|w| w / two_pi).collect();
        let above: Vec<usize> = (0..f.len()).filter(|&k| f[k] > nyquist).collect();
        let (Some(&first), Some(&last)) = (above.first(), above.last()) else {
            continue;
        };
        let keep = f.len() - above.len();
        let (effect, scheme_field) = match c.time.scheme_kind() {
            TimeSchemeKind::GeneralizedAlpha { rho_infinity } if rho_infinity < 1.0 => (
                format!(
                    "generalized-α with ρ∞ = {rho_infinity} damps them: far above the Nyquist frequency each keeps only a factor {rho_infinity} of its amplitude a step, so the histories are smooth, but what they carry (short-wave bending, the gear force's fast part) is lost from them"
                ),
                "time.rho_infinity",
            ),
            TimeSchemeKind::GeneralizedAlpha { .. } => (
                "generalized-α with ρ∞ = 1 is Newmark's average-acceleration rule: it keeps them bounded but cannot follow them; each rings at nearly 1/(2Δt), so accelerations, F_i and what depends on them alternate in sign from step to step (a ρ∞ below 1 damps them)".to_string(),
                "time.rho_infinity",
            ),
            TimeSchemeKind::Newmark => {
                let delta = c.time.newmark_delta.unwrap_or(0.5);
                if delta > 0.5 {
                    (
                        format!(
                            "Newmark's rule with δ = {delta} damps them numerically (and every resolved mode with them, at first order in Δt); what they carry (short-wave bending, the gear force's fast part) is lost from the histories"
                        ),
                        "time.newmark_delta",
                    )
                } else {
                    (
                        "Newmark's average-acceleration rule keeps them bounded but cannot follow them: each rings at nearly 1/(2Δt), so accelerations, F_i and what depends on them alternate in sign from step to step (time.scheme = \"generalized-alpha\" damps them and keeps second order)".to_string(),
                        "time.newmark_delta",
                    )
                }
            }
        };
        out.push(Warning {
            kind: if beam == "landing" { "nyquist_landing" } else { "nyquist_floating" },
            fields: vec![field, "time.step", scheme_field],
            message: format!(
                "{} of {} {beam}-beam modes (modes {}–{}, {} … {} Hz{dry}) lie above the Nyquist frequency 1/(2Δt) = {} Hz: {effect}; to resolve them take time.step ≤ {:.3e} s, or keep {field} ≤ {keep}",
                above.len(),
                f.len(),
                first + 1,
                last + 1,
                sig(f[first], 4),
                sig(f[last], 4),
                fmt_len(nyquist),
                0.5 / f[last]
            ),
        });
    }
    if c.water.absorbing_zone.is_some() {
        let extent = w.free_surface_elements_per_side as f64 * free;
        let end_time = c.steps() as f64 * c.time.step;
        if let Some(z) = zone_report(c, extent, end_time) {
            let long: Vec<String> = z
                .excited
                .iter()
                .filter(|(_, l)| *l > z.longest_absorbed && *l >= z.shortest_reaching)
                .map(|(name, l)| format!("the {name}, {} m", fmt_len(*l)))
                .collect();
            if !long.is_empty() {
                out.push(Warning {
                    kind: "zone_too_short",
                    fields: vec!["water.absorbing_zone.length", "water.free_surface_elements_per_side"],
                    message: format!(
                        "the absorbing zone ({} m) absorbs waves up to about its own length; {} reach{} it within the run and {} reflected in part; make the zone at least as long as the longest of them",
                        fmt_len(z.length),
                        long.join(" and "),
                        if long.len() == 1 { "es" } else { "" },
                        if long.len() == 1 { "is" } else { "are" },
                    ),
                });
            }
        }
    }
    if let Some(pts) = c
        .output
        .floating_points
        .as_deref()
        .filter(|p| !p.is_empty())
    {
        let lo = pts.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = pts.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let cover = (hi - lo) / fb.length;
        if cover < POINTS_COVER {
            out.push(Warning {
                kind: "output_points_cover",
                fields: vec!["output.floating_points", "floating_beam.length"],
                message: format!(
                    "output.floating_points span X = {} … {} m, {:.1} % of the {} m floating beam (less than {:.0} %; points written for a shorter beam?): the W histories at points and the section envelopes at points (/floating_beam *_points, /summary floating_points) sample only that part of it; the element-centre series and envelopes still cover the whole beam; spread the points along the beam, or delete output.floating_points for its ends, quarter points and middle",
                    fmt_len(lo),
                    fmt_len(hi),
                    100.0 * cover,
                    fb.length,
                    100.0 * POINTS_COVER
                ),
            });
        }
    }
    depth_warnings(c, &mut out);
    crate::tools::wave_report::wave_warnings(c, ZONE_BAND, &mut out);
    plausibility_warnings(c, &mut out);
    if let Some(ax) = c.touchdown.ax.filter(|&a| a > 0.0) {
        out.push(Warning {
            kind: "accelerating_rollout",
            fields: vec!["touchdown.ax"],
            message: format!(
                "touchdown.ax = {ax} m/s² > 0: the aircraft accelerates along the deck for the whole run; a landing brakes with ax < 0 (a take-off is a `start` with a `motion`)"
            ),
        });
    }
    out
}

/// The floating beam's hydrostatic heave frequency √(ρg/m_f)/2π (Hz), dry
/// (without the water's added mass, which lowers it): its rigid heave on
/// the hydrostatic spring ρg per unit length, and also its rigid pitch
/// frequency (a uniform beam's pitch stiffness ρgL³/12 and inertia
/// m_f L³/12 have the same ratio). §7.2: 2.228 Hz (the deck's wet ring
/// 2.18 Hz).
pub fn hydrostatic_heave_frequency(c: &Config) -> f64 {
    (c.water.density * c.gravity / c.floating_beam.mass_per_length).sqrt() / (2.0 * PI)
}

/// A grounded landing frequency below this fraction of the highest is a
/// rigid mode the gear does not hold (a single unit off the centre leaves
/// the pitch about it free): its eigenvalue is round-off (§7.2 with its
/// unit 0.5 m off the centre: 3.7e-6 Hz), not a frequency.
pub const RIGID_FRACTION: f64 = 1e-6;

/// The landing system's frequency on its gear: the lowest of the landing
/// beam's frequencies on its grounded gear (Hz, ascending, as
/// `Structure::grounded_landing_frequencies` gives them) that is not a
/// rigid mode ([`RIGID_FRACTION`]); `None` without one.
pub fn landing_system_frequency(grounded: &[f64]) -> Option<f64> {
    let highest = grounded.iter().copied().fold(0.0, f64::max);
    grounded
        .iter()
        .copied()
        .find(|&f| f > RIGID_FRACTION * highest)
}

/// A wave the structure radiates at one of its own frequencies.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RadiatedWave {
    /// Which frequency, in words.
    pub source: &'static str,
    /// The frequency f (Hz).
    pub frequency: f64,
    /// Its deep-water wavelength g/(2π f²) (m).
    pub wavelength: f64,
}

/// The waves the run radiates at the structure's own frequencies that
/// `check` computes without a solve, those below the Nyquist frequency
/// 1/(2Δt) only (a frequency above it is not followed by the time step):
///
/// - the floating beam's dry hydrostatic heave frequency √(ρg/m_f)/2π,
///   which is also its rigid pitch frequency (a uniform beam's pitch
///   stiffness ρgL³/12 and inertia m_f L³/12 have the same ratio); the
///   water's added mass lowers it (§7.2: 2.23 Hz dry, 2.18 Hz wet), so its
///   wave is at least this long; balanced (m_f = ρd), λ = 2πd;
/// - the landing system's first non-zero frequency on its gear over a
///   rigid deck (§7.2: 4.31 Hz), the frequency of the gear force's
///   oscillation about its weight.
///
/// The landing system's higher modes and the floating beam's bending modes
/// radiate shorter waves still, but are driven weakly (they are not listed:
/// the shortest wave here is an upper bound on the shortest the run
/// radiates).
pub fn radiated_waves(c: &Config) -> Vec<RadiatedWave> {
    let g = c.gravity;
    let nyquist = 0.5 / c.time.step;
    let heave = hydrostatic_heave_frequency(c);
    let landing = landing_system_frequency(&Structure::new(c).grounded_landing_frequencies());
    [
        Some((
            "floating beam's hydrostatic heave and pitch frequency (dry)",
            heave,
        )),
        landing.map(|f| ("landing system's frequency on its gear", f)),
    ]
    .into_iter()
    .flatten()
    .filter(|&(_, f)| f < nyquist)
    .map(|(source, f)| RadiatedWave {
        source,
        frequency: f,
        wavelength: dispersion::wavelength_of_frequency(f, g, c.water.depth),
    })
    .collect()
}

/// The zone's report for a resolved configuration (None without a zone).
fn zone_report(c: &Config, extent: f64, end_time: f64) -> Option<ZoneReport> {
    let z = c.water.absorbing_zone.as_ref()?;
    let g = c.gravity;
    let distance = extent - z.length;
    let longest = ZONE_BAND * z.length;
    // Group speed g T/(4π) over the run time reaches the zone: T = 4π d/(g t).
    let t_reach = 4.0 * PI * distance / (g * end_time);
    let depth = c.water.depth;
    let wave_of = |f: f64| dispersion::wavelength_of_frequency(f, g, depth);
    let mut excited = Vec::new();
    let v0 = c.touchdown.vx.abs();
    if let Some(wave) = dispersion::wavelength_of_phase_speed(v0, g, depth) {
        excited.push((
            "aircraft's moving-load wave (phase speed V_X0)".to_string(),
            wave,
        ));
    }
    let structure = Structure::new(c);
    if let Some(f) = structure
        .grounded_landing_frequencies()
        .into_iter()
        .find(|&f| f > 0.0)
    {
        excited.push(("landing system's frequency".to_string(), wave_of(f)));
    }
    let fh = hydrostatic_heave_frequency(c);
    excited.push((
        "floating beam's hydrostatic heave frequency (dry)".to_string(),
        wave_of(fh),
    ));
    Some(ZoneReport {
        length: z.length,
        strength: z.strength.expect("resolved"),
        form: z.form.expect("resolved"),
        ramp: z.ramp.expect("resolved"),
        distance,
        longest_absorbed: longest,
        longest_absorbed_period: dispersion::period_of_wavelength(longest, g, depth),
        shortest_reaching: g * t_reach * t_reach / (2.0 * PI),
        excited,
    })
}

/// A spurious free-surface mode that grows by more than e over the run
/// (D11; over a bed it can grow with the default kernel length too): the
/// results blow up from about 1/σ on, so the run should not be trusted.
fn growth_warning(rate: Option<f64>, end_time: f64, c: &Config) -> Option<Warning> {
    let sigma = rate.filter(|&s| s * end_time > 1.0)?;
    let fix = if c.water.depth.is_some() {
        "over a bed this depends on the free surface's length: try another water.free_surface_elements_per_side (check reports the rate for each)"
    } else {
        "delete water.log_kernel_length for the default, the span, which has no growing mode"
    };
    Some(Warning {
        kind: "growing_free_surface_mode",
        fields: vec![
            "water.log_kernel_length",
            "water.depth",
            "water.free_surface_elements_per_side",
        ],
        message: format!(
            "a spurious free-surface mode grows at σ = {} 1/s, by e^{{σT}} = {} over the run: anything that excites it (waves, a landing) blows up after a few 1/σ = {} s; {fix}",
            sig(sigma, 3),
            growth_factor(sigma * end_time),
            sig(1.0 / sigma, 3)
        ),
    })
}

impl CheckReport {
    /// Derive the report from a validated configuration.
    pub fn new(c: &Config) -> CheckReport {
        let w = &c.water;
        let fb = &c.floating_beam;
        let free_len = w.free_surface_element_length.expect("resolved");
        let mesh = Mesh::from_config(c);
        let side_elements =
            mesh.len() - 2 * w.free_surface_elements_per_side - w.interface_elements;
        let steps = c.steps();
        let end_time = steps as f64 * c.time.step;
        let motion = crate::structure::motion::Motion::of(c);
        let stop_time = motion.stop_time().filter(|&t| t <= end_time);
        let displaced = w.density * fb.draft;
        let mismatch = ((fb.mass_per_length - displaced) / displaced).abs();
        let structure = Structure::new(c);
        let landing_system_frequency =
            landing_system_frequency(&structure.grounded_landing_frequencies()).unwrap_or(0.0);
        let extent = w.free_surface_elements_per_side as f64 * free_len;
        let speed = c.gravity * end_time / (4.0 * PI);
        let arrival = extent / speed;
        debug_assert!(w.wetted_surface != WettedSurface::Closed || side_elements >= 2);
        let r0 = w.log_kernel_length.expect("resolved");
        let span = mesh.span();
        // The eigen-analysis costs about a second at N = 2040: only when
        // the kernel length departs from the default that has no growth.
        let zone = w
            .absorbing_zone
            .as_ref()
            .map(|z| crate::water::zone::ZoneRates::new(&mesh, z));
        let kernel_growth_rate = ((r0 / span - 1.0).abs() > 1e-9 || w.depth.is_some()).then(|| {
            crate::water::stability::free_surface_growth_rate_in(
                &mesh,
                c.gravity,
                &crate::water::green::Kernel::new(r0, w.depth),
                zone.as_ref(),
            )
        });
        let absorbing_zone = zone_report(c, extent, end_time);
        let units = c.gear.units();
        // A take-off rolls on the deck until its lift-off speed, then flies.
        let (on_deck, _) = crate::plan::on_deck_until(c, &motion);
        let (lo, hi) = motion.range(on_deck.min(end_time));
        let gear_units = units
            .iter()
            .zip(crate::structure::parked::parked_units(c))
            .map(|(u, pk)| UnitReport {
                name: u.name.clone(),
                position: u.position,
                contact_range: (lo + u.position, hi + u.position),
                initial_gap: pk.initial_gap,
                static_share: pk.share,
                static_stroke: pk.stroke,
                free_length: pk.free_length,
            })
            .collect();
        let (water_operator, water_operator_reason) = crate::plan::operator_plan(c, &mesh);
        CheckReport {
            aircraft: c.has_aircraft(),
            gear_contact: c.gear_contact,
            gear_units,
            lift_fraction: c.lift.as_ref().map(|l| l.fraction),
            lift_reference_speed: c
                .lift
                .as_ref()
                .map(|l| l.reference_speed.unwrap_or(c.touchdown.vx)),
            motion: crate::tools::critical_speeds::MotionReport::new(c, &motion),
            water_operator,
            water_operator_reason,
            elements: mesh.len(),
            free_surface_per_side: w.free_surface_elements_per_side,
            interface_elements: w.interface_elements,
            side_elements,
            interface_element_length: fb.length / w.interface_elements as f64,
            free_surface_element_length: free_len,
            free_surface_extent: extent,
            log_kernel_length: w.log_kernel_length.expect("resolved"),
            dt: c.time.step,
            scheme: crate::time::scheme::Scheme::from_config(&c.time).describe(),
            steps,
            end_time,
            stop_time,
            final_x: motion.position(end_time),
            contact_range: (lo, hi),
            floating_mass: fb.mass_per_length,
            displaced_mass: displaced,
            buoyancy_mismatch: mismatch,
            buoyancy_balanced: mismatch <= BUOYANCY_TOLERANCE,
            landing_system_frequency,
            hydrostatic_heave_frequency: hydrostatic_heave_frequency(c),
            fastest_wave_speed: speed,
            wave_arrival_time: arrival,
            ends_unreached: arrival > end_time,
            default_log_kernel_length: span,
            kernel_growth_factor: kernel_growth_rate.map(|g| (g * end_time).exp()),
            kernel_growth_rate,
            absorbing_zone,
            depth: depth_report(c),
            waves: crate::tools::wave_report::wave_report(c),
            warnings: {
                let mut all = warnings(c);
                all.extend(growth_warning(kernel_growth_rate, end_time, c));
                all
            },
        }
    }
}

impl fmt::Display for CheckReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "elements        N = {} ({} free surface per side, {} interface, {} side)",
            self.elements, self.free_surface_per_side, self.interface_elements, self.side_elements
        )?;
        writeln!(
            f,
            "element length  interface {:.6} m, free surface {:.6} m; free surface reaches {:.3} m beyond each end",
            self.interface_element_length, self.free_surface_element_length, self.free_surface_extent
        )?;
        match (self.kernel_growth_rate, self.kernel_growth_factor) {
            (Some(g), Some(x)) if g > 0.0 => writeln!(
                f,
                "log kernel      ln(r/R0), R0 = {} m (default {:.3} m): a spurious free-surface mode grows at {g:.4} 1/s, ×{} over the run{}",
                self.log_kernel_length,
                self.default_log_kernel_length,
                if x < 1e6 {
                    format!("{x:.3}")
                } else {
                    format!("{x:.3e}")
                },
                if x > std::f64::consts::E {
                    ": more than one e-folding, long enough to matter (D11)"
                } else {
                    ": less than one e-folding, negligible (D11)"
                }
            )?,
            (Some(_), _) => writeln!(
                f,
                "log kernel      ln(r/R0), R0 = {} m (default {:.3} m): no growing free-surface mode",
                self.log_kernel_length, self.default_log_kernel_length
            )?,
            _ => writeln!(
                f,
                "log kernel      ln(r/R0), R0 = {:.3} m (the span; no growing mode, D11)",
                self.log_kernel_length
            )?,
        }
        writeln!(f, "water operator  {}", self.water_operator_reason)?;
        if let Some(d) = &self.depth {
            writeln!(
                f,
                "water depth     h = {} m (a flat bed, D13): shallow-water speed √(gh) = {} m/s; flexural–gravity waves' minimum phase speed {} m/s (wavelength {} m); {}",
                d.depth,
                sig(d.shallow_water_speed, 4),
                sig(d.minimum_phase_speed, 4),
                sig(d.minimum_phase_speed_wavelength, 4),
                if self.motion.take_off {
                    "the roll's crossings below".to_string()
                } else {
                    format!("touchdown speed {} m/s", sig(d.touchdown_speed, 4))
                }
            )?;
        }
        if let Some(w) = &self.waves {
            writeln!(f, "{}", w.line())?;
        }
        if let Some(z) = &self.absorbing_zone {
            writeln!(
                f,
                "absorbing zone  {} m on each side from {} m beyond the beam ends, ν up to {} 1/s ({:?}, {:?}): absorbs waves up to {} m (period {:.2} s); waves from {} m up reach it within the run; excited: {}",
                fmt_len(z.length),
                fmt_len(z.distance),
                sig(z.strength, 4),
                z.form,
                z.ramp,
                fmt_len(z.longest_absorbed),
                z.longest_absorbed_period,
                sig(z.shortest_reaching, 4),
                z.excited
                    .iter()
                    .map(|(n, l)| format!("{n} {} m", sig(*l, 4)))
                    .collect::<Vec<_>>()
                    .join(", ")
            )?;
        }
        writeln!(
            f,
            "time            {} steps of {} s to t = {} s; {}",
            self.steps,
            self.dt,
            crate::observe::time_text(self.steps as u64, self.dt),
            self.scheme
        )?;
        if !self.aircraft {
            writeln!(
                f,
                "aircraft        none: the platform in waves alone (no landing_beam, gear or touchdown)"
            )?;
        } else {
            match self.stop_time {
                Some(t) => writeln!(
                    f,
                    "aircraft        stops at t = {t:.6} s at X = {:.6} m",
                    self.final_x
                )?,
                None if self.motion.lift_off_speed.is_some() => writeln!(
                    f,
                    "aircraft        in the air from lift-off on; at the end over X = {:.6} m",
                    self.final_x
                )?,
                None => writeln!(
                    f,
                    "aircraft        still rolling at the end, at X = {:.6} m",
                    self.final_x
                )?,
            }
            writeln!(
                f,
                "contact         X_C within [{:.6}, {:.6}] m{}: on the deck",
                self.contact_range.0,
                self.contact_range.1,
                if self.motion.lift_off_speed.is_some() {
                    " until lift-off"
                } else {
                    ""
                }
            )?;
            let contact = match self.gear_contact {
                crate::config::GearContact::Attached => "attached (may pull the deck)",
                crate::config::GearContact::Unilateral => {
                    "unilateral (push only; lift-off and re-contact)"
                }
            };
            writeln!(
                f,
                "gear            {} unit(s), {contact}",
                self.gear_units.len()
            )?;
            for u in &self.gear_units {
                writeln!(
                    f,
                    "  {:<13} x̄ = {} m, on the deck over X within [{:.6}, {:.6}] m, {}{}",
                    u.name,
                    u.position,
                    u.contact_range.0,
                    u.contact_range.1,
                    if self.motion.take_off {
                        "settled on the deck at t = 0".to_string()
                    } else if u.initial_gap <= 0.0 {
                        "touching at t = 0".to_string()
                    } else {
                        format!("{:.6} m above the deck at t = 0", u.initial_gap)
                    },
                    u.static_share
                        .map(|s| format!(", carries {:.1} % of the parked weight", 100.0 * s))
                        .unwrap_or_default()
                )?;
                writeln!(
                    f,
                    "  {:<13} free length {} m{}",
                    "",
                    u.free_length,
                    u.static_stroke
                        .map(|x| format!(
                            ", parked static stroke {} m ({:.1} % of it)",
                            sig(x, 4),
                            100.0 * x / u.free_length
                        ))
                        .unwrap_or_else(|| {
                            ", parked static stroke not determinate (more than two units)".into()
                        })
                )?;
            }
            if let (Some(fr), Some(v)) = (self.lift_fraction, self.lift_reference_speed) {
                writeln!(
                    f,
                    "lift            wings carry {:.1} % of the weight at {} m/s{}, as (V/{v} m/s)²",
                    100.0 * fr,
                    v,
                    if self.motion.take_off {
                        ""
                    } else {
                        " (the touchdown speed)"
                    }
                )?;
            }
            write!(f, "{}", self.motion)?;
        }
        writeln!(
            f,
            "buoyancy        m_f = {} kg/m, ρd = {} kg/m: {} (mismatch {:.2e})",
            self.floating_mass,
            self.displaced_mass,
            if self.buoyancy_balanced {
                "balanced"
            } else {
                "NOT balanced"
            },
            self.buoyancy_mismatch
        )?;
        if self.aircraft {
            writeln!(
                f,
                "frequencies     landing beam on grounded gear {:.4} Hz; floating beam hydrostatic heave {:.4} Hz",
                self.landing_system_frequency, self.hydrostatic_heave_frequency
            )?;
        } else {
            writeln!(
                f,
                "frequencies     floating beam hydrostatic heave {:.4} Hz",
                self.hydrostatic_heave_frequency
            )?;
        }
        write!(
            f,
            "truncation      fastest wave of period ≤ run time moves at {:.3} m/s and reaches the ends after {:.1} s: {}",
            self.fastest_wave_speed,
            self.wave_arrival_time,
            match (self.ends_unreached, &self.absorbing_zone) {
                (true, _) => "after the run ends".to_string(),
                (false, None) => "BEFORE the run ends (results past then see the truncation)".to_string(),
                (false, Some(z)) => format!("before the run ends, into the absorbing zone (waves up to {} m absorbed)", fmt_len(z.longest_absorbed)),
            }
        )?;
        for w in &self.warnings {
            write!(f, "\nwarning         {w}")?;
        }
        Ok(())
    }
}
