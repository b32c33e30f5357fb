//! What `check` finds implausible in a valid configuration (issue 29): sink
//! rates, a climbing touchdown, g, the parked deck's deflection and the
//! gear's static stroke; and over finite depth (D13), the water's critical
//! speeds against the aircraft's.

use crate::config::Config;
use crate::tools::warning::{sig, Warning};
use crate::water::dispersion;
use serde::Serialize;

/// The largest sink rate `check` takes for a landing without a warning
/// (m/s): above CS 25.473's design limit of 3.05 m/s, with margin.
pub const SINK_RATE_LIMIT: f64 = 4.0;

/// The range of g (m/s²) `check` takes without a warning: Earth's, pole to
/// equator and a little beyond.
pub const GRAVITY_RANGE: (f64, f64) = (9.7, 9.9);

/// The fraction of a unit's free length its parked static stroke may take
/// before `check` warns.
pub const STROKE_WARNING: f64 = 0.8;

/// Inputs a valid configuration accepts that are probably slips: a sink
/// rate beyond [`SINK_RATE_LIMIT`], a climbing touchdown, g outside
/// [`GRAVITY_RANGE`], a parked deck deflection beyond the deck's
/// thickness, a static stroke beyond [`STROKE_WARNING`] of the free length.
pub(crate) fn plausibility_warnings(c: &Config, out: &mut Vec<Warning>) {
    if !c.has_aircraft() {
        return gravity_warning(c, out);
    }
    let t = &c.touchdown;
    if t.vz <= -SINK_RATE_LIMIT {
        out.push(Warning {
            kind: "sink_rate",
            fields: vec!["touchdown.vz"],
            message: format!(
                "touchdown.vz = {} m/s: a sink rate of {} m/s, beyond {SINK_RATE_LIMIT} m/s (CS 25.473's design limit landing is 3.05 m/s; 10 m/s is a crash); check the sign and the units",
                t.vz,
                -t.vz
            ),
        });
    }
    if t.vz > 0.0 {
        out.push(Warning {
            kind: "climbing_touchdown",
            fields: vec!["touchdown.vz"],
            message: format!(
                "touchdown.vz = {} m/s > 0: the aircraft climbs at touchdown (Z is up; a landing sinks with vz < 0)",
                t.vz
            ),
        });
    }
    gravity_warning(c, out);
    // The deck under the parked aircraft: the infinite beam's Winkler peak
    // P β/(2ρg), or the whole beam's sinkage P/(ρ g L) if that is more.
    let fb = &c.floating_beam;
    let weight = crate::structure::parked::parked_weight(c);
    let rg = c.water.density * c.gravity;
    let beta = (rg / (4.0 * fb.bending_stiffness)).powf(0.25);
    let deflection = (weight * beta / (2.0 * rg)).max(weight / (rg * fb.length));
    if deflection > fb.thickness {
        out.push(Warning {
            kind: "deck_deflection",
            fields: vec![
                "floating_beam.bending_stiffness",
                "floating_beam.thickness",
                "landing_beam.mass_per_length",
            ],
            message: format!(
                "the parked aircraft ({} N/m) bends the deck about {} m (P β/2ρg, β = (ρg/4EI)^¼), more than its thickness {} m: check floating_beam.bending_stiffness (N m² per metre of width) and the aircraft's mass per length",
                sig(weight, 4),
                sig(deflection, 4),
                fb.thickness
            ),
        });
    }
    let units = c.gear.units();
    for (i, (u, pk)) in units
        .iter()
        .zip(crate::structure::parked::parked_units(c))
        .enumerate()
    {
        if let Some(stroke) = pk.stroke {
            if stroke > STROKE_WARNING * u.free_length && stroke <= u.free_length {
                out.push(Warning {
                    kind: "static_stroke",
                    fields: vec![
                        match c.gear {
                            crate::config::GearSpec::Single(_) => "gear.stiffness",
                            crate::config::GearSpec::Units(_) => "gear[].stiffness",
                        },
                        "landing_beam.mass_per_length",
                    ],
                    message: format!(
                        "gear unit {:?} ({}) is compressed {} m parked, {:.0} % of its free length {} m: a landing's dynamic stroke will bottom it; K is in N/m per metre of width",
                        u.name,
                        c.gear.path(i, "stiffness"),
                        sig(stroke, 4),
                        100.0 * stroke / u.free_length,
                        u.free_length
                    ),
                });
            }
        }
    }
}

/// Finite depth as `check` reports it (D13).
#[derive(Debug, Clone, Serialize)]
pub struct DepthReport {
    /// h (m).
    pub depth: f64,
    /// √(gh) (m/s): the speed of the longest waves, the fastest there are.
    pub shallow_water_speed: f64,
    /// The minimum phase speed of the floating beam's flexural–gravity
    /// waves over this depth (m/s); a load slower than it excites no
    /// steady wave.
    pub minimum_phase_speed: f64,
    /// The wavelength at that minimum (m).
    pub minimum_phase_speed_wavelength: f64,
    /// The touchdown speed |V_X0| (m/s).
    pub touchdown_speed: f64,
}

/// How close (relative) the aircraft's speed may come to a critical speed
/// of the water before `check` warns: the steady response grows without
/// bound as the speed nears either.
pub const CRITICAL_SPEED_MARGIN: f64 = 0.1;

/// The depth's report for a configuration (None on deep water).
pub(crate) fn depth_report(c: &Config) -> Option<DepthReport> {
    let h = c.water.depth?;
    let (cmin, lambda) = dispersion::FlexuralGravity::of_deck(c).minimum_phase_speed();
    Some(DepthReport {
        depth: h,
        shallow_water_speed: (c.gravity * h).sqrt(),
        minimum_phase_speed: cmin,
        minimum_phase_speed_wavelength: lambda,
        touchdown_speed: c.touchdown.vx.abs(),
    })
}

/// Warnings when the touchdown speed comes within
/// [`CRITICAL_SPEED_MARGIN`] of a critical speed of a finite depth: √(gh)
/// and the deck's least flexural–gravity phase speed.
pub(crate) fn depth_warnings(c: &Config, out: &mut Vec<Warning>) {
    if let Some(d) = depth_report(c) {
        let v = d.touchdown_speed;
        for (kind, name, speed) in [
            (
                "near_shallow_water_speed",
                "the shallow-water speed √(gh)",
                d.shallow_water_speed,
            ),
            (
                "near_minimum_phase_speed",
                "the minimum phase speed of the deck's flexural–gravity waves",
                d.minimum_phase_speed,
            ),
        ] {
            if ((v - speed) / speed).abs() < CRITICAL_SPEED_MARGIN {
                out.push(Warning {
                    kind,
                    fields: vec!["touchdown.vx", "water.depth"],
                    message: format!(
                        "the touchdown speed {} m/s is within {:.0} % of {name}, {} m/s over water.depth = {} m: a load moving near it drives a steady response that grows without bound (resonance), so the run's deflections are large and slow to settle; if that is not the question asked, change touchdown.vx or water.depth",
                        sig(v, 4),
                        100.0 * CRITICAL_SPEED_MARGIN,
                        sig(speed, 4),
                        d.depth
                    ),
                });
            }
        }
    }
}

/// g outside [`GRAVITY_RANGE`].
fn gravity_warning(c: &Config, out: &mut Vec<Warning>) {
    let (g_lo, g_hi) = GRAVITY_RANGE;
    if !(g_lo..=g_hi).contains(&c.gravity) {
        out.push(Warning {
            kind: "gravity",
            fields: vec!["gravity"],
            message: format!(
                "gravity = {} m/s² is not Earth's ({g_lo}–{g_hi} m/s²); g is in m/s², 9.81",
                c.gravity
            ),
        });
    }
}
