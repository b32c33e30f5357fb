//! The rules of a plate configuration: the plate's fields, its 3-D
//! water's grid, an aircraft placed across its deck; and, for a beam, the
//! fields that only a plate can hold.

use crate::config::problems::Problems;
use crate::config::*;

/// Most panels of a grid the dense reference operator factors: its
/// N × N matrices take 8 N² bytes each (a few hundred MB at 4096).
pub const MAX_DENSE_PANELS: usize = 4096;

/// Relative tolerance of "a whole number of panels".
const WHOLE: f64 = 1e-9;

/// Whether `len` is a whole number of panels of side `h`.
pub(crate) fn whole_panels(len: f64, h: f64) -> Option<usize> {
    let n = len / h;
    let r = n.round();
    ((n - r).abs() <= WHOLE * n.max(1.0) && r >= 1.0).then_some(r as usize)
}

/// The default panel side: the largest h at most a tenth of the plate's
/// shorter side that makes both sides whole numbers of panels (at most
/// 400 across the shorter side); None where no such h exists.
pub fn default_panel_size(length: f64, breadth: f64) -> Option<f64> {
    let short = length.min(breadth);
    let long = length.max(breadth);
    (10..=400)
        .map(|n| short / n as f64)
        .find(|&h| whole_panels(long, h).is_some())
}

/// The plate's own fields and its water's.
pub(crate) fn plate_problems(c: &Config, fp: &FloatingPlate, p: &mut Problems) {
    if !c.floating_beam.is_absent() {
        p.push(
            "floating_plate",
            "",
            "cannot stand beside floating_beam: the platform is one or the other (a beam on 2-D water, a plate on 3-D water)".into(),
        );
    }
    p.positive("floating_plate.length", fp.length);
    p.positive("floating_plate.breadth", fp.breadth);
    p.positive("floating_plate.thickness", fp.thickness);
    p.positive("floating_plate.draft", fp.draft);
    p.positive("floating_plate.bending_stiffness", fp.bending_stiffness);
    p.positive("floating_plate.mass_per_area", fp.mass_per_area);
    if !(fp.poisson_ratio.is_finite() && (0.0..0.5).contains(&fp.poisson_ratio)) {
        p.push(
            "floating_plate.poisson_ratio",
            fp.poisson_ratio,
            "must lie in [0, 0.5) (an isotropic plate's; 0.3 for steel, 0.2 for concrete)".into(),
        );
    }
    if fp.draft.is_finite() && fp.thickness.is_finite() && fp.draft > fp.thickness {
        p.push(
            "floating_plate.draft",
            fp.draft,
            format!(
                "must not exceed floating_plate.thickness = {} (the plate would sink)",
                fp.thickness
            ),
        );
    }
    let (path, counts) = match fp.modes {
        PlateModeCount::Count(n) => ("floating_plate.modes", vec![("", n)]),
        PlateModeCount::PerDirection(FunctionCounts { x, y }) => {
            ("floating_plate.modes", vec![(".x", x), (".y", y)])
        }
    };
    for (suffix, n) in counts {
        if !(2..=MAX_FUNCTIONS).contains(&n) {
            p.push(
                &format!("{path}{suffix}"),
                n,
                format!(
                    "must be between 2 and {MAX_FUNCTIONS} (beam functions along a side, heave and pitch first)"
                ),
            );
        }
    }
    grid_problems(c, fp, p);
    if let Some(h) = c.water.depth {
        p.positive("water.depth", h);
        let d = fp.draft;
        if h.is_finite() && d.is_finite() && h > 0.0 && h <= d {
            p.push(
                "water.depth",
                h,
                format!("must exceed floating_plate.draft = {d} m (the bed lies below the plate's bottom)"),
            );
        }
    }
    if c.waves.is_some() {
        p.push(
            "waves",
            "",
            "on a floating_plate are not in this build yet (the 3-D incident field is still to come)".into(),
        );
    }
    let md = c.water.density * fp.draft;
    if p.0.is_empty() && ((fp.mass_per_area - md) / md).abs() > BUOYANCY_TOLERANCE {
        p.push(
            "floating_plate.mass_per_area",
            fp.mass_per_area,
            format!(
                "must equal water.density × floating_plate.draft = {md} (floating equilibrium, relative tolerance {BUOYANCY_TOLERANCE:e}); change floating_plate.mass_per_area to {md}, or floating_plate.draft to mass_per_area / water.density = {}",
                fp.mass_per_area / c.water.density
            ),
        );
    }
}

/// The 3-D water's fields: the 2-D water's are refused, the grid's
/// checked.
fn grid_problems(c: &Config, fp: &FloatingPlate, p: &mut Problems) {
    let w = &c.water;
    for (name, given) in [
        ("interface_elements", w.interface_elements),
        (
            "free_surface_elements_per_side",
            w.free_surface_elements_per_side,
        ),
    ] {
        if given != ABSENT_COUNT {
            p.push(
                &format!("water.{name}"),
                given,
                "belongs to a floating_beam's 2-D water; a floating_plate's water is a grid of square panels (water.panel_size, water.margin)".into(),
            );
        }
    }
    for (name, given) in [
        (
            "water.free_surface_element_length",
            w.free_surface_element_length.is_some(),
        ),
        ("water.log_kernel_length", w.log_kernel_length.is_some()),
        ("output.floating_points", c.output.floating_points.is_some()),
    ] {
        if given {
            p.push(
                name,
                "",
                "belongs to a floating_beam's 2-D water and outputs; a floating_plate's water is a grid of square panels (water.panel_size, water.margin)".into(),
            );
        }
    }
    let sides_sound = [fp.length, fp.breadth]
        .iter()
        .all(|v| v.is_finite() && *v > 0.0);
    match w.panel_size {
        Some(h) if !(h.is_finite() && h > 0.0) => p.positive("water.panel_size", h),
        Some(h)
            if sides_sound
                && (whole_panels(fp.length, h).is_none()
                    || whole_panels(fp.breadth, h).is_none()) =>
        {
            let hint = match default_panel_size(fp.length, fp.breadth) {
                Some(d) => format!("; for example {d} m (leave it out for that default)"),
                None => String::new(),
            };
            p.push(
                "water.panel_size",
                h,
                format!(
                    "must divide floating_plate.length = {} m and floating_plate.breadth = {} m into whole numbers of panels (the plate's footprint is whole panels){hint}",
                    fp.length, fp.breadth
                ),
            );
        }
        None if sides_sound && default_panel_size(fp.length, fp.breadth).is_none() => p.push(
            "water.panel_size",
            "",
            format!(
                "is required: no panel side up to a tenth of the plate's shorter side divides both {} m and {} m into whole panels",
                fp.length, fp.breadth
            ),
        ),
        _ => {}
    }
    if let Some(m) = w.margin {
        let (mx, my) = m.xy();
        let path = match m {
            Margin::Uniform(_) => ["water.margin", "water.margin"],
            Margin::PerDirection(_) => ["water.margin.x", "water.margin.y"],
        };
        p.non_negative(path[0], mx);
        if path[0] != path[1] {
            p.non_negative(path[1], my);
        }
    }
    if let Some(z) = &w.absorbing_zone {
        zone_problems(c, fp, z, p);
    }
    if w.operator == Some(WaterOperator::Dense) {
        if let Some((nx, ny)) = grid_counts(c) {
            if nx * ny > MAX_DENSE_PANELS {
                p.push(
                    "water.operator",
                    "\"dense\"",
                    format!(
                        "factors the grid's {nx} × {ny} = {} panels as dense matrices, more than {MAX_DENSE_PANELS} (memory 8 N² bytes each): use \"fast\", or a larger water.panel_size",
                        nx * ny
                    ),
                );
            }
        }
    }
}

/// The absorbing zone along the grid's four sides: it lies in the margins,
/// at least two panels deep, with at least one undamped panel between it
/// and the plate on every side.
fn zone_problems(c: &Config, fp: &FloatingPlate, z: &AbsorbingZone, p: &mut Problems) {
    p.positive("water.absorbing_zone.length", z.length);
    if let Some(s) = z.strength {
        p.positive("water.absorbing_zone.strength", s);
    }
    let Some((nx, ny)) = grid_counts(c) else {
        return;
    };
    let h = c
        .water
        .panel_size
        .or_else(|| default_panel_size(fp.length, fp.breadth));
    let (Some(h), true) = (h, z.length.is_finite() && z.length > 0.0) else {
        return;
    };
    let (px, py) = (
        whole_panels(fp.length, h).unwrap_or(0),
        whole_panels(fp.breadth, h).unwrap_or(0),
    );
    // The margins as the grid has them: whole panels beyond each edge.
    let margin = ((nx - px) / 2).min((ny - py) / 2) as f64 * h;
    if z.length > margin - h {
        p.push(
            "water.absorbing_zone.length",
            z.length,
            format!(
                "must leave at least one undamped panel ({h} m) between the plate and the zone: the grid's narrower margin is {margin} m, so at most {} m (or widen water.margin)",
                margin - h
            ),
        );
    } else if z.length < 2.0 * h {
        p.push(
            "water.absorbing_zone.length",
            z.length,
            format!(
                "must span at least 2 panels (2 × {h} m): a shorter zone has no damped panel to ramp over"
            ),
        );
    }
}

/// The grid's panels along X and Y (the plate's and the margins'), once
/// the plate, the panel side and the margin are sound.
pub fn grid_counts(c: &Config) -> Option<(usize, usize)> {
    let fp = c.floating_plate.as_ref()?;
    let h = c
        .water
        .panel_size
        .or_else(|| default_panel_size(fp.length, fp.breadth))?;
    let (px, py) = (whole_panels(fp.length, h)?, whole_panels(fp.breadth, h)?);
    let (mx, my) = c
        .water
        .margin
        .map(|m| m.xy())
        .unwrap_or((fp.breadth, fp.breadth));
    if !(mx.is_finite() && my.is_finite() && mx >= 0.0 && my >= 0.0) {
        return None;
    }
    let (ex, ey) = ((mx / h).round() as usize, (my / h).round() as usize);
    Some((px + 2 * ex, py + 2 * ey))
}

/// An aircraft on the plate: roll, each unit's place across the deck and
/// its footprint (a take-off starts on the centreline, Y = 0).
pub(crate) fn plate_aircraft_problems(c: &Config, fp: &FloatingPlate, p: &mut Problems) {
    if let Some(i) = c.landing_beam.roll_inertia {
        p.positive("landing_beam.roll_inertia", i);
    }
    p.finite("touchdown.y", c.touchdown.y);
    let half_b = 0.5 * fp.breadth;
    for (i, u) in c.gear.units().iter().enumerate() {
        p.finite(&c.gear.path(i, "lateral"), u.lateral);
        let mut width = 0.0;
        if let Some(f) = u.footprint {
            p.positive(&c.gear.path(i, "footprint.length"), f.length);
            p.positive(&c.gear.path(i, "footprint.width"), f.width);
            width = f.width;
        }
        let y = c.touchdown.y + u.lateral;
        if y.is_finite() && half_b.is_finite() && y.abs() + 0.5 * width > half_b {
            p.push(
                &c.gear.path(i, "lateral"),
                u.lateral,
                format!(
                    "puts the unit's contact (Y = touchdown.y + lateral = {y} m, footprint width {width} m) off the deck, which spans Y within ±{half_b} m"
                ),
            );
        }
    }
}

/// A beam's configuration must not hold what only a plate can: the
/// aircraft's roll, units across the deck, their footprints, the 3-D grid.
pub(crate) fn plate_only_fields(c: &Config, p: &mut Problems) {
    let why =
        "belongs to a floating_plate (3-D water); a floating_beam's model is per metre of breadth";
    if let Some(i) = c.landing_beam.roll_inertia {
        p.push("landing_beam.roll_inertia", i, why.into());
    }
    if c.touchdown.y != 0.0 {
        p.push("touchdown.y", c.touchdown.y, why.into());
    }
    for (i, u) in c.gear.units().iter().enumerate() {
        if u.lateral != 0.0 {
            p.push(&c.gear.path(i, "lateral"), u.lateral, why.into());
        }
        if u.footprint.is_some() {
            p.push(&c.gear.path(i, "footprint"), "", why.into());
        }
    }
    if let Some(h) = c.water.panel_size {
        p.push("water.panel_size", h, why.into());
    }
    if c.water.margin.is_some() {
        p.push("water.margin", "", why.into());
    }
}
