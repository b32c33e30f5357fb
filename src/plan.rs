//! From a configuration to what the model runs: every default that follows
//! from other fields or from the physics, resolved one layer above the
//! configuration (which is data and rules only). The free-surface element
//! length (D9) and the log kernel's length (D11, the span), the absorbing
//! zone's strength (from its length, [`crate::water::zone::default_strength`]),
//! the time scheme's parameters, the water operator (`fast` wherever its
//! structure holds, [`crate::water::fast::applicability`]) and the output
//! points. [`written`] is the inverse: a resolved configuration with those
//! defaults left out again, so that they follow an edit of the fields they
//! come from.

use crate::config::problems::Problems;
use crate::config::{
    Config, ConfigError, ConfigErrors, SchemeName, SeaSpectrum, WaterOperator, Waves, ZoneForm,
    ZoneRamp, DEFAULT_COMPONENTS, DEFAULT_GAMMA, DEFAULT_RAMP_PERIODS, DEFAULT_RHO_INFINITY,
    DEFAULT_SEED,
};
use crate::structure::motion::Motion;
use crate::water::mesh::Mesh;

/// Check every rule, then fill every default that depends on other fields
/// (the model's resolved inputs: what [`crate::time::model::Model`] runs).
pub fn resolve(config: Config) -> Result<Config, ConfigErrors> {
    let mut config = config;
    config.derive_touchdown();
    let mut errors = config.problems();
    if errors.is_empty() {
        errors = motion_problems(&config);
        errors.extend(gear_problems(&config));
    }
    if !errors.is_empty() {
        return Err(ConfigErrors(errors));
    }
    if !config.is_plate() {
        resolve_beam_water(&mut config);
    }
    let tm = &mut config.time;
    match tm.scheme {
        SchemeName::Newmark => {
            tm.newmark_alpha.get_or_insert(0.25);
            tm.newmark_delta.get_or_insert(0.5);
        }
        SchemeName::GeneralizedAlpha => {
            tm.rho_infinity.get_or_insert(DEFAULT_RHO_INFINITY);
        }
    }
    if config.is_plate() {
        let (g, depth) = (config.gravity, config.water.depth);
        if let Some(waves) = &mut config.waves {
            resolve_waves(waves, g, depth);
        }
        resolve_plate_water(&mut config);
        return Ok(config);
    }
    // The operator: `fast` wherever it applies; asked for where it
    // cannot, refused with the reason.
    let applies = crate::water::fast::applicability(&Mesh::from_config(&config));
    let w = &mut config.water;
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
    let (g, depth) = (config.gravity, config.water.depth);
    if let Some(waves) = &mut config.waves {
        resolve_waves(waves, g, depth);
    }
    let half = 0.5 * config.floating_beam.length;
    config
        .output
        .floating_points
        .get_or_insert_with(|| vec![-half, -0.5 * half, 0.0, 0.5 * half, half]);
    // No aircraft, no landing-beam output points.
    let landing_points = if config.has_aircraft() { 21 } else { 0 };
    config.output.landing_points.get_or_insert(landing_points);
    Ok(config)
}

/// The 3-D water's defaults: the panel side (the largest at most a tenth
/// of the plate's shorter side that divides both sides), a margin of the
/// plate's breadth all round, and the fast operator.
fn resolve_plate_water(config: &mut Config) {
    let fp = config.floating_plate.as_ref().expect("a plate");
    let (length, breadth) = (fp.length, fp.breadth);
    let w = &mut config.water;
    w.panel_size.get_or_insert_with(|| {
        crate::config::plate_rules::default_panel_size(length, breadth)
            .expect("the rules require a panel_size where none divides")
    });
    w.margin
        .get_or_insert(crate::config::Margin::Uniform(breadth));
    w.operator.get_or_insert(WaterOperator::Fast);
    resolve_zone(w, config.gravity);
}

/// The 2-D water's defaults: the free-surface element length L/N_S, the
/// log kernel's length (the span), the absorbing zone's strength, form
/// and ramp.
fn resolve_beam_water(config: &mut Config) {
    let fb = &config.floating_beam;
    let w = &mut config.water;
    let free_len = *w
        .free_surface_element_length
        .get_or_insert(fb.length / w.interface_elements as f64);
    let span = fb.length + 2.0 * w.free_surface_elements_per_side as f64 * free_len;
    w.log_kernel_length.get_or_insert(span);
    resolve_zone(w, config.gravity);
}

/// The absorbing zone's defaults (2-D and 3-D alike): the strength from
/// its length, the `both` form, the quadratic ramp.
fn resolve_zone(w: &mut crate::config::Water, g: f64) {
    if let Some(z) = &mut w.absorbing_zone {
        z.strength
            .get_or_insert_with(|| crate::water::zone::default_strength(z.length, g));
        z.form.get_or_insert(ZoneForm::Both);
        z.ramp.get_or_insert(ZoneRamp::Quadratic);
    }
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
pub fn written(config: &Config) -> Config {
    let mut c = config.clone();
    if c.is_plate() {
        written_plate_water(&mut c);
    } else {
        written_beam_water(config, &mut c);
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
    if !c.has_aircraft() && c.output.landing_points == Some(0) {
        c.output.landing_points = None;
    }
    let (g, depth) = (c.gravity, c.water.depth);
    if let Some(w) = &mut c.waves {
        let default_ramp = DEFAULT_RAMP_PERIODS * crate::water::incident::period(w, g, depth);
        match w {
            Waves::Regular { ramp, .. } | Waves::Irregular { ramp, .. } => {
                if *ramp == Some(default_ramp) {
                    *ramp = None;
                }
            }
        }
    }
    c
}

/// The 2-D water's derived defaults left out ([`written`]).
fn written_beam_water(config: &Config, c: &mut Config) {
    let fb = &c.floating_beam;
    let half = 0.5 * fb.length;
    if c.output.floating_points.as_deref() == Some(&[-half, -0.5 * half, 0.0, 0.5 * half, half][..])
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
    written_zone(w, c.gravity);
    let fast_applies = crate::water::fast::applicability(&Mesh::from_config(config)).is_ok();
    let default_operator = if fast_applies {
        WaterOperator::Fast
    } else {
        WaterOperator::Dense
    };
    if c.water.operator == Some(default_operator) {
        c.water.operator = None;
    }
}

/// The 3-D water's derived defaults left out ([`written`]): the panel
/// side, the margin (the breadth all round) and the fast operator.
fn written_plate_water(c: &mut Config) {
    let fp = c.floating_plate.as_ref().expect("a plate");
    let (length, breadth) = (fp.length, fp.breadth);
    let w = &mut c.water;
    if w.panel_size == crate::config::plate_rules::default_panel_size(length, breadth) {
        w.panel_size = None;
    }
    if w.margin == Some(crate::config::Margin::Uniform(breadth)) {
        w.margin = None;
    }
    if w.operator == Some(WaterOperator::Fast) {
        w.operator = None;
    }
    written_zone(w, c.gravity);
}

/// The zone's strength left out where it is its length's default.
fn written_zone(w: &mut crate::config::Water, g: f64) {
    if let Some(z) = &mut w.absorbing_zone {
        if z.strength == Some(crate::water::zone::default_strength(z.length, g)) {
            z.strength = None;
        }
    }
}

/// The incident waves' defaults: the ramp (two periods, the peak period of
/// a sea), JONSWAP's γ, the number of components and the seed.
fn resolve_waves(w: &mut Waves, g: f64, depth: Option<f64>) {
    let default_ramp = DEFAULT_RAMP_PERIODS * crate::water::incident::period(w, g, depth);
    match w {
        Waves::Regular { ramp, .. } => {
            ramp.get_or_insert(default_ramp);
        }
        Waves::Irregular {
            spectrum,
            gamma,
            components,
            seed,
            ramp,
            ..
        } => {
            if *spectrum == SeaSpectrum::Jonswap {
                gamma.get_or_insert(DEFAULT_GAMMA);
            }
            components.get_or_insert(DEFAULT_COMPONENTS);
            seed.get_or_insert(DEFAULT_SEED);
            ramp.get_or_insert(default_ramp);
        }
    }
}

/// Which operator a resolved configuration runs and why, in one line
/// (what `landing-fsi check` reports).
pub fn operator_plan(c: &Config, mesh: &Mesh) -> (WaterOperator, String) {
    let op = c.water.operator.unwrap_or(WaterOperator::Fast);
    let applies = crate::water::fast::applicability(mesh);
    let (nf, ns) = (mesh.free_per_side, mesh.len() - 2 * mesh.free_per_side);
    let why = match (op, applies) {
        (WaterOperator::Fast, Ok(why)) => format!(
            "fast: {why}; FFT products, the structure's {ns} elements eliminated, O(N_f log N_f + N_f·{ns}) a step"
        ),
        (WaterOperator::Fast, Err(why)) => format!("fast, which does not apply: {why}"),
        (WaterOperator::Dense, Ok(_)) => format!(
            "dense: as water.operator asks (the reference E G, N·N_f = {} products a step; \"fast\" would apply)",
            mesh.len() * nf
        ),
        (WaterOperator::Dense, Err(why)) => format!(
            "dense: the fast operator does not apply ({why}); E G, N·N_f = {} products a step",
            mesh.len() * nf
        ),
    };
    (op, why)
}

/// How far inside the deck a unit may start, as a fraction of its free
/// length: touching (to round-off in hand-written heights and pitches), not
/// compressed. A settled start computes its own positions and is exempt.
pub const GEAR_START_TOLERANCE: f64 = 0.01;

/// The gear's plausibility rules on the parked aircraft
/// ([`crate::structure::parked`]): no unit starts inside the deck beyond
/// [`GEAR_START_TOLERANCE`] of its free length, and no unit's parked static
/// stroke exceeds its free length (the landing beam would rest on the deck);
/// units with neither spring nor damper are exempt.
fn gear_problems(c: &Config) -> Vec<ConfigError> {
    let mut p = Problems::default();
    let units = c.gear.units();
    for (i, (u, pk)) in units
        .iter()
        .zip(crate::structure::parked::parked_units(c))
        .enumerate()
    {
        // A unit with neither spring nor damper carries nothing: exempt.
        let carries = u.stiffness != 0.0 || u.damping != 0.0;
        if carries && !c.touchdown.settled && pk.initial_gap < -GEAR_START_TOLERANCE * u.free_length
        {
            p.push(
                "touchdown.z",
                c.touchdown.z,
                format!(
                    "puts gear unit {:?} {:.6} m inside the deck at t = 0 (touchdown.pitch = {} rad, the unit at x̄ = {} m, free length {} m); a unit may start touching the deck, at most {} % of its free length inside it: raise touchdown.z or change touchdown.pitch",
                    u.name,
                    -pk.initial_gap,
                    c.touchdown.pitch,
                    u.position,
                    u.free_length,
                    100.0 * GEAR_START_TOLERANCE
                ),
            );
        }
        if let (Some(stroke), Some(share)) = (pk.stroke, pk.share) {
            if stroke > u.free_length {
                p.push(
                    &c.gear.path(i, "stiffness"),
                    u.stiffness,
                    format!(
                        "gives gear unit {:?} a parked static stroke of {:.6} m ({:.1} % of the weight {:.6} N/m over K), more than its free length {} m: the landing beam would rest on the deck. K is in N/m per metre of width (not kN/m)",
                        u.name,
                        stroke,
                        100.0 * share,
                        crate::structure::parked::parked_weight(c),
                        u.free_length
                    ),
                );
            }
        }
    }
    p.0
}

/// The rules that need the physics, checked once every field is sound on
/// its own: every phase of the motion can end, and the prescribed motion
/// keeps the contact point, and every unit's, on the deck while the
/// aircraft is on it: a landing's whole run, a take-off's until lift-off.
fn motion_problems(c: &Config) -> Vec<ConfigError> {
    let mut p = Problems::default();
    let t = &c.touchdown;
    let motion = match Motion::phases(c) {
        Ok(m) => m,
        Err(e) => {
            let phase = &c.motion.as_ref().expect("only phases can fail")[e.phase];
            p.push(
                &format!("motion[{}].until", e.phase),
                serde_json::to_string(&phase.until).unwrap_or_default(),
                e.rule,
            );
            return p.0;
        }
    };
    let (horizon, until) = on_deck_until(c, &motion);
    let units = c.gear.units();
    let half = 0.5 * c.deck_length();
    let (lo, hi) = motion.range(horizon);
    if lo >= -half && hi <= half {
        for (i, u) in units.iter().enumerate() {
            let (a, b) = (lo + u.position, hi + u.position);
            if a < -half || b > half {
                let x = if a < -half { a } else { b };
                p.push(
                    &c.gear.path(i, "position"),
                    u.position,
                    format!(
                        "the unit's contact point X_C + position leaves the deck (reaches X = {x:.6} m; deck is [{}, {}] m) before {until}",
                        -half, half
                    ),
                );
            }
        }
    }
    if lo < -half || hi > half {
        let x = if lo < -half { lo } else { hi };
        let (path, value) = match (&c.start, &c.motion) {
            (Some(s), _) => ("start".to_string(), format!("x {} vx {}", s.x, s.vx)),
            (None, Some(_)) => (
                "motion".to_string(),
                format!("touchdown x {} vx {}", t.x, t.vx),
            ),
            (None, None) => (
                "touchdown".to_string(),
                format!("x {} vx {} ax {}", t.x, t.vx, t.ax.unwrap_or(0.0)),
            ),
        };
        p.push(
            &path,
            value,
            format!(
                "the contact point leaves the deck (reaches X = {x:.6} m; deck is [{}, {}] m) before {until}",
                -half, half
            ),
        );
    }
    if t.settled && c.gear_contact == crate::config::GearContact::Unilateral {
        p.0.extend(settled_problems(c, &motion));
    }
    p.0
}

/// Until when the aircraft must roll on the deck (s), and those words for
/// a refusal: a landing, and a take-off that cannot lift off (no lift, or
/// attached gear), the whole run; a take-off until its lift-off speed,
/// where the lift f (V/V_ref)² W equals the weight (stiff gear then leaves
/// the deck at once: docs/model.md §2).
pub fn on_deck_until(c: &Config, motion: &Motion) -> (f64, String) {
    let whole = (c.time.end, format!("time.end = {}", c.time.end));
    if !c.is_take_off() || c.gear_contact != crate::config::GearContact::Unilateral {
        return whole;
    }
    let Some(lift) = &c.lift else { return whole };
    let Some(v_ref) = lift.reference_speed else {
        return whole;
    };
    if lift.fraction <= 0.0 {
        return whole;
    }
    let v_lof = v_ref / lift.fraction.sqrt();
    match motion.first_reaching(v_lof, c.time.end) {
        Some(t) => (
            t,
            format!("lift-off (V = {} m/s at t = {} s)", short(v_lof), short(t)),
        ),
        None => whole,
    }
}

/// A number to six decimals, its trailing zeros trimmed: 3, 1.2, 24.333333.
fn short(x: f64) -> String {
    let s = format!("{:.6}", x);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// A settled start with unilateral units: every unit must carry a share
/// of the parked aircraft (push on the deck), or the settled state, which
/// has them all acting, is not one a unilateral gear can be in.
fn settled_problems(c: &Config, motion: &Motion) -> Vec<ConfigError> {
    let mut p = Problems::default();
    let st = crate::structure::modal::Structure::new(c);
    let x = st.static_solution(motion.position(0.0));
    let mut g = nalgebra::DVector::zeros(st.dim());
    for (u, unit) in st.gear.units.iter().enumerate() {
        st.gear_row(u, motion.position(0.0), &mut g);
        let force = unit.spring * (g.dot(&x) - unit.precompression);
        // NaN too: a force that is not a push.
        if force.is_nan() || force >= 0.0 {
            p.push(
                &c.gear.path(u, "position"),
                unit.position,
                format!(
                    "leaves gear unit {:?} carrying nothing in the settled start (its force {force:.6} N/m): a unilateral unit at rest must push on the deck; move it, or use gear_contact = \"attached\"",
                    unit.name
                ),
            );
        }
    }
    p.0
}

/// The paper's §7.2 case resolved: what a run of `landing-fsi run` with no
/// configuration computes.
pub fn paper() -> Config {
    resolve(Config::paper()).expect("the embedded paper case is valid")
}
