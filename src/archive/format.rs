//! The archive's format versions: what each added, what every reader
//! accepts, and the names of the metadata record and the attachment.

/// Version of the archive's message schemas this build writes.
///
/// What changed, version by version (the one place that says so):
/// - 1: the first published archives: the paper's single gear unit.
/// - 2: design quantities: `/floating_beam` gains the bending moment,
///   shear force and acceleration at the output points and element centres
///   and the mid-point moment; `/landing_beam` its moment, shear force and
///   accelerations; `/summary` gains `design_envelope` and
///   `design_extremes`, and two more `peaks` series (the history's new
///   columns). Gear units: `/gear` adds per-unit arrays (`unit_*`) and its
///   scalars become the aircraft's totals (`compression`: the largest of
///   the units'); `/mesh` adds `gear_units` and `gear_contact`; `/summary`
///   adds `gear_units` (peak force, first touchdown); `/energy` adds
///   `gear_switching` and `lift_work`; a new topic `/events` (unilateral
///   gear only) holds contact changes. Every version-1 field is kept with
///   its meaning.
/// - 3: `/energy` adds `numerical_dissipated` (the time scheme's own
///   energy change; 0 under Newmark); the metadata names generalized-α's
///   parameters (`rho_infinity`, `alpha_m`, `alpha_f`, `beta`, `gamma`)
///   where a run uses it, Newmark's (`newmark_alpha`, `newmark_delta`)
///   otherwise, as before. `/energy` adds `zone_absorbed` (the energy the
///   absorbing zone took, D12) where the run has a zone, and only there.
///   Design quantities under each gear unit: `/gear` gains
///   `unit_deck_w`, `unit_deck_w_ddot`, `unit_deck_moment`,
///   `unit_deck_shear_left`, `unit_deck_shear_right` (the floating beam at
///   the unit's moving contact point) and `unit_landing_moment`;
///   `/summary` gains `gear_unit_envelopes`. Every version-2 field is kept
///   with its meaning.
/// - 4: incident waves (`waves`), and only where a run has them:
///   `/free_surface` adds `eta_incident` and `eta_total` (its `phi`,
///   `phi_dot` and `eta` are then the disturbance's), `/energy` adds
///   `incident_work`; `/pressure` and `/loads` include the incident
///   (Froude–Krylov) pressure. A calm run's archive is version 3's field
///   for field.
///
/// [`ADDED_FIELDS`] lists the same changes field by field (for `diff`).
pub const FORMAT_VERSION: u32 = 4;

/// Every format version this build reads (older archives lack only the
/// fields added since, so readers treat those as optional). The one
/// place the Rust readers know about versions: `verify` checks messages
/// against the schemas each file carries.
pub const READABLE_FORMAT_VERSIONS: [u32; 4] = [1, 2, 3, 4];

/// Every field a format version added, as (version, topic, top-level key
/// of the topic's messages): what an archive of an older version lacks.
/// The field-by-field form of [`FORMAT_VERSION`]'s list, for readers that
/// compare archives of different versions (`diff`).
pub const ADDED_FIELDS: &[(u32, &str, &str)] = &[
    (2, "/floating_beam", "w_ddot_points"),
    (2, "/floating_beam", "moment_points"),
    (2, "/floating_beam", "shear_points"),
    (2, "/floating_beam", "w_ddot_centres"),
    (2, "/floating_beam", "moment_centres"),
    (2, "/floating_beam", "shear_centres"),
    (2, "/floating_beam", "moment_mid"),
    (2, "/floating_beam", "moment_mid_over_f0d"),
    (2, "/landing_beam", "w_ddot"),
    (2, "/landing_beam", "moment"),
    (2, "/landing_beam", "shear"),
    (2, "/landing_beam", "w_ddot_centre"),
    (2, "/landing_beam", "w_ddot_centre_over_g"),
    (2, "/gear", "unit_x_contact"),
    (2, "/gear", "unit_compression"),
    (2, "/gear", "unit_compression_rate"),
    (2, "/gear", "unit_spring"),
    (2, "/gear", "unit_damper"),
    (2, "/gear", "unit_force"),
    (2, "/gear", "unit_in_contact"),
    (2, "/energy", "gear_switching"),
    (2, "/energy", "lift_work"),
    (2, "/mesh", "gear_units"),
    (2, "/mesh", "gear_contact"),
    (2, "/summary", "design_envelope"),
    (2, "/summary", "design_extremes"),
    (2, "/summary", "gear_units"),
    (3, "/energy", "numerical_dissipated"),
    (3, "/energy", "zone_absorbed"),
    (3, "/gear", "unit_deck_w"),
    (3, "/gear", "unit_deck_w_ddot"),
    (3, "/gear", "unit_deck_moment"),
    (3, "/gear", "unit_deck_shear_left"),
    (3, "/gear", "unit_deck_shear_right"),
    (4, "/free_surface", "eta_incident"),
    (4, "/free_surface", "eta_total"),
    (4, "/energy", "incident_work"),
    (3, "/gear", "unit_landing_moment"),
    (3, "/summary", "gear_unit_envelopes"),
];

/// Array fields whose length a format version changed, as (version, topic,
/// key): version 2 added two `peaks` series (the history's new columns).
pub const GROWN_FIELDS: &[(u32, &str, &str)] = &[(2, "/summary", "peaks")];

/// Topics a format version added (an archive of an older one never has
/// them): /events (unilateral gear) since 2.
pub const ADDED_TOPICS: &[(u32, &str)] = &[(2, "/events")];

/// The format version that added `field` (a top-level key of `topic`'s
/// messages), if one did ([`ADDED_FIELDS`]; /mesh's own `format_version`
/// counts as added by every version, since it names it).
pub fn field_added_in(topic: &str, field: &str) -> Option<u32> {
    ADDED_FIELDS
        .iter()
        .find(|&&(_, t, f)| t == topic && f == field)
        .map(|&(v, _, _)| v)
}

/// The format version that changed the length of the array `field` of
/// `topic`, if one did ([`GROWN_FIELDS`]).
pub fn field_grown_in(topic: &str, field: &str) -> Option<u32> {
    GROWN_FIELDS
        .iter()
        .find(|&&(_, t, f)| t == topic && f == field)
        .map(|&(v, _, _)| v)
}

/// The format version that added `topic`, if one did ([`ADDED_TOPICS`]).
pub fn topic_added_in(topic: &str) -> Option<u32> {
    ADDED_TOPICS
        .iter()
        .find(|&&(_, t)| t == topic)
        .map(|&(v, _)| v)
}

/// Whether a change made by version `since` lies between versions `a` and
/// `b`: an archive of one has it, one of the other cannot.
pub fn between_versions(since: u32, a: u32, b: u32) -> bool {
    a.min(b) < since && since <= a.max(b)
}

/// Why a metadata `format_version` is not one this build reads.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum VersionProblem {
    /// The metadata has no `format_version`.
    Missing,
    /// Not one of [`READABLE_FORMAT_VERSIONS`]: the message says which.
    Unknown(String),
}

/// The format version a metadata `format_version` entry names, if this
/// build reads it.
pub fn check_format_version(v: Option<&str>) -> Result<u32, VersionProblem> {
    let v = v.ok_or(VersionProblem::Missing)?;
    match v.trim().parse::<u32>() {
        Ok(n) if READABLE_FORMAT_VERSIONS.contains(&n) => Ok(n),
        _ => Err(VersionProblem::Unknown(format!(
            "format version {v}; this build reads {}",
            {
                let names: Vec<String> = READABLE_FORMAT_VERSIONS
                    .iter()
                    .map(u32::to_string)
                    .collect();
                match names.split_last() {
                    Some((last, [])) => last.clone(),
                    Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
                    None => String::new(),
                }
            }
        ))),
    }
}

/// Name of the metadata record holding the build and run facts.
pub const METADATA_NAME: &str = "landing-fsi";

/// Name of the attachment holding the resolved configuration.
pub const CONFIG_ATTACHMENT: &str = "config.json";
