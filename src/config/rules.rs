//! The configuration's rules: every field's range, the combinations that
//! make no sense, and floating equilibrium, each broken rule named with its
//! field, its value and the rule. Rules that need the physics (where the
//! aircraft rolls) are [`crate::plan`]'s.

use crate::config::problems::Problems;
use crate::config::*;

impl Config {
    /// Every broken rule (empty when the configuration is sound).
    pub fn problems(&self) -> Vec<ConfigError> {
        let mut p = Problems::default();
        let c = self;
        p.positive("gravity", c.gravity);
        if let Some(fp) = &c.floating_plate {
            p.positive("water.density", c.water.density);
            super::plate_rules::plate_problems(c, fp, &mut p);
            if c.has_aircraft() {
                aircraft_problems(c, &mut p);
                super::plate_rules::plate_aircraft_problems(c, fp, &mut p);
            } else {
                stray_aircraft_parts(c, &mut p, "");
            }
            wave_problems(c, &mut p);
            time_problems(c, &mut p);
            return p.0;
        }
        let fb = &c.floating_beam;
        if fb.is_absent() {
            p.push(
                "floating_beam",
                "",
                "is required: the floating platform (or floating_plate, for a plate on 3-D water)"
                    .into(),
            );
            return p.0;
        }
        let w = &c.water;
        let mut counts_missing = false;
        for (name, given) in [
            ("interface_elements", w.interface_elements),
            (
                "free_surface_elements_per_side",
                w.free_surface_elements_per_side,
            ),
        ] {
            if given == ABSENT_COUNT {
                counts_missing = true;
                p.push(
                    &format!("water.{name}"),
                    "",
                    "is required with a floating_beam (its 2-D water's elements)".into(),
                );
            }
        }
        // The rules below read the counts.
        if counts_missing {
            return p.0;
        }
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
        if c.has_aircraft() {
            aircraft_problems(c, &mut p);
        } else {
            platform_alone_problems(c, &mut p);
        }
        super::plate_rules::plate_only_fields(c, &mut p);
        wave_problems(c, &mut p);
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
        if let Some(h) = w.depth {
            p.positive("water.depth", h);
            let d = fb.draft;
            if h.is_finite() && h > 0.0 && d.is_finite() && h <= d {
                p.push(
                    "water.depth",
                    h,
                    format!("must exceed floating_beam.draft = {d} m (the bed lies below the beam's bottom)"),
                );
            }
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
        time_problems(c, &mut p);
        // Physical consistency: only once the pieces are individually sound.
        if p.0.is_empty() {
            let md = w.density * fb.draft;
            if ((fb.mass_per_length - md) / md).abs() > BUOYANCY_TOLERANCE {
                p.push(
                    "floating_beam.mass_per_length",
                    fb.mass_per_length,
                    format!(
                        "must equal water.density × floating_beam.draft = {md} (floating equilibrium, relative tolerance {BUOYANCY_TOLERANCE:e}); {}",
                        if !(990.0..=1050.0).contains(&w.density) {
                            format!(
                                "water.density = {} kg/m³ is not water's (fresh 1000, sea 1025): if that is the slip, change water.density; else set floating_beam.mass_per_length = {md}",
                                w.density
                            )
                        } else {
                            format!(
                                "change floating_beam.mass_per_length to {md}, or floating_beam.draft to mass_per_length / water.density = {}",
                                fb.mass_per_length / w.density
                            )
                        }
                    ),
                );
            }
            if c.has_aircraft() {
                let gap = c.touchdown.z - 0.5 * fb.thickness;
                if gap <= 0.0 {
                    p.push(
                        "touchdown.z",
                        c.touchdown.z,
                        format!(
                            "must be above the deck, floating_beam.thickness/2 = {} (the gear spans z − h/2)",
                            0.5 * fb.thickness
                        ),
                    );
                } else {
                    for (i, u) in c.gear.units().iter().enumerate() {
                        let height = gap + c.touchdown.pitch * u.position;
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
            }
            let half = 0.5 * fb.length;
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
            match (c.output.landing_points, c.has_aircraft()) {
                (Some(n), true) if n < 2 => {
                    p.push("output.landing_points", n, "must be at least 2".into())
                }
                (Some(n), false) if n != 0 => p.push(
                    "output.landing_points",
                    n,
                    "must be 0 or left out: there is no aircraft (no landing_beam) to sample"
                        .into(),
                ),
                _ => {}
            }
        }
        p.0
    }
}

/// The aircraft's rules: the landing beam, the gear units, the touchdown
/// or start, the motion and the lift.
pub(super) fn aircraft_problems(c: &Config, p: &mut Problems) {
    let lb = &c.landing_beam;
    p.positive("landing_beam.length", lb.length);
    p.positive("landing_beam.bending_stiffness", lb.bending_stiffness);
    p.positive("landing_beam.mass_per_length", lb.mass_per_length);
    p.modes("landing_beam.modes", lb.modes, 2);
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
    match (t.origin, &c.start) {
        (TouchdownOrigin::Absent, None) => p.push(
            "touchdown",
            "",
            "is required: where the aircraft touches down (or `start` for a take-off)".into(),
        ),
        (TouchdownOrigin::Given, Some(_)) => p.push(
            "start",
            "",
            "stands in place of touchdown: give touchdown (a landing) or start (a take-off), not both".into(),
        ),
        _ => {}
    }
    for (name, v) in [
        ("x", t.x),
        ("z", t.z),
        ("vx", t.vx),
        ("vz", t.vz),
        ("ax", t.ax.unwrap_or(0.0)),
        ("pitch", t.pitch),
        ("pitch_rate", t.pitch_rate),
    ] {
        p.finite(&format!("touchdown.{name}"), v);
    }
    if t.origin == TouchdownOrigin::Given {
        match (t.ax, &c.motion) {
            (None, None) => p.push(
                "touchdown.ax",
                "",
                "is required: the roll-out's acceleration (negative brakes), unless `motion` gives the phases".into(),
            ),
            (Some(ax), Some(_)) => p.push(
                "touchdown.ax",
                ax,
                "and motion both give the roll-out: keep one (motion's phases, or touchdown.ax until at rest)".into(),
            ),
            _ => {}
        }
    }
    motion_problems(c, p);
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
                "must lie in [0, 1] (the share of the weight the wings carry at touchdown)".into(),
            );
        }
        match l.reference_speed {
            Some(v) => p.positive("lift.reference_speed", v),
            None if l.law == LiftLaw::SpeedSquared && t.vx == 0.0 => p.push(
                "lift.reference_speed",
                "",
                "is needed when the aircraft starts at rest (the lift scales with (V_X/V_ref)²; V_ref defaults to touchdown.vx): a take-off's lift-off speed V_LOF".into(),
            ),
            None => {}
        }
    }
}

/// The time stepping's rules.
fn time_problems(c: &Config, p: &mut Problems) {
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
                "must be a whole number of nanoseconds (archive time stamps are k·Δt in ns)".into(),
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
}

/// A platform in waves alone: no aircraft, so nothing of one either.
fn platform_alone_problems(c: &Config, p: &mut Problems) {
    if c.waves.is_none() {
        p.push(
            "landing_beam",
            "",
            "is required: the aircraft (only a platform in incident waves may leave landing_beam, gear and touchdown out)".into(),
        );
        return;
    }
    stray_aircraft_parts(
        c,
        p,
        ": give the aircraft's landing_beam too, or leave it out for the platform in waves alone",
    );
}

/// Without a landing_beam, each part of an aircraft the document still
/// gives is refused, the rule followed by `advice`.
fn stray_aircraft_parts(c: &Config, p: &mut Problems, advice: &str) {
    let given = [
        ("gear", !c.gear.is_absent()),
        ("touchdown", c.touchdown.origin == TouchdownOrigin::Given),
        ("start", c.start.is_some()),
        ("motion", c.motion.is_some()),
        ("rotation", c.rotation.is_some()),
        ("lift", c.lift.is_some()),
    ];
    for (name, there) in given {
        if there {
            p.push(
                name,
                "",
                format!("belongs to an aircraft, and there is no landing_beam{advice}"),
            );
        }
    }
}

/// The rules of the motion's fields on their own.
fn motion_problems(c: &Config, p: &mut Problems) {
    if let Some(phases) = &c.motion {
        if phases.is_empty() {
            p.push(
                "motion",
                "[]",
                "must hold at least one phase (or leave motion out)".into(),
            );
        }
        for (i, ph) in phases.iter().enumerate() {
            p.finite(&format!("motion[{i}].ax"), ph.ax);
            let (name, v) = match ph.until {
                Until::Time(v) => ("time", v),
                Until::Speed(v) => ("speed", v),
                Until::X(v) => ("x", v),
            };
            p.finite(&format!("motion[{i}].until.{name}"), v);
        }
    }
    if let Some(s) = &c.start {
        p.finite("start.x", s.x);
        p.finite("start.vx", s.vx);
        if let Some(h) = s.climb_out_height {
            p.positive("start.climb_out_height", h);
        }
        if c.motion.is_none() {
            p.push(
                "start",
                "",
                "needs a motion (the take-off roll's phases, e.g. [{\"ax\": 2.0, \"until\": {\"speed\": 80}}])".into(),
            );
        }
    }
    if let Some(r) = &c.rotation {
        p.positive("rotation.speed", r.speed);
        p.finite("rotation.moment", r.moment);
        if let Some(d) = r.duration {
            p.positive("rotation.duration", d);
        }
    }
}

/// The rules of the incident waves' fields on their own.
fn wave_problems(c: &Config, p: &mut Problems) {
    let Some(w) = &c.waves else {
        return;
    };
    if let Some(r) = w.ramp() {
        p.positive("waves.ramp", r);
    }
    match w {
        Waves::Regular {
            amplitude,
            period,
            wavelength,
            phase,
            ..
        } => {
            p.positive("waves.amplitude", *amplitude);
            p.finite("waves.phase", *phase);
            match (period, wavelength) {
                (Some(t), None) => p.positive("waves.period", *t),
                (None, Some(l)) => p.positive("waves.wavelength", *l),
                (None, None) => p.push(
                    "waves.period",
                    "",
                    "is required: the wave's period T (s), or its wavelength λ (m) as waves.wavelength".into(),
                ),
                (Some(t), Some(_)) => p.push(
                    "waves.period",
                    t,
                    "and waves.wavelength both set the wave: give one (the other follows from the dispersion relation)".into(),
                ),
            }
        }
        Waves::Irregular {
            spectrum,
            significant_height,
            peak_period,
            gamma,
            components,
            ..
        } => {
            p.positive("waves.significant_height", *significant_height);
            p.positive("waves.peak_period", *peak_period);
            if let Some(g) = gamma {
                match spectrum {
                    SeaSpectrum::PiersonMoskowitz => p.push(
                        "waves.gamma",
                        g,
                        "is JONSWAP's peak enhancement; waves.spectrum is \"pierson-moskowitz\" (γ = 1 by definition)".into(),
                    ),
                    SeaSpectrum::Jonswap => {
                        if !(g.is_finite() && (1.0..=20.0).contains(g)) {
                            p.push(
                                "waves.gamma",
                                g,
                                "must be between 1 (Pierson–Moskowitz) and 20 (JONSWAP's mean is 3.3)".into(),
                            );
                        }
                    }
                }
            }
            if let Some(n) = components {
                if !(1..=10_000).contains(n) {
                    p.push("waves.components", n, "must be between 1 and 10000".into());
                }
            }
        }
    }
}
