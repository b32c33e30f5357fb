//! The run archive: every archived step of a run in one MCAP file, JSON
//! messages under the JSON Schemas of `schemas/`, with the resolved
//! configuration and the build that produced it inside.
//!
//! [`ArchiveWriter`] is an [`Observer`](crate::Observer): the solver thread
//! copies each step into a recycled buffer; worker threads encode and
//! compress chunks of steps, and a writer thread puts them in the file in
//! order, so archiving runs beside the solver.

mod mcap_file;
mod mcap_read;
mod read;
mod recover;
mod stream;
mod verify;
mod write;

pub use mcap_file::Compressor;
pub use mcap_read::McapDamage;
pub use read::{ArchiveError, ArchiveInfo, ArchiveReader, ArchivedMessage, Summary, TopicInfo};
pub use recover::{recover, Recovered, RECOVER_CHECKED};
pub use stream::ArchiveStream;
pub use verify::{verify, Problem, Verdict, VerifyReport};
pub use write::{ArchiveOptions, ArchiveWriter};

use crate::config::TimeSchemeKind;
use serde::Serialize;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;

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
///
/// [`ADDED_FIELDS`] lists the same changes field by field (for `diff`).
pub const FORMAT_VERSION: u32 = 3;

/// Every format version this build reads (older archives lack only the
/// fields added since, so readers treat those as optional). The one
/// place the Rust readers know about versions: `verify` checks messages
/// against the schemas each file carries.
pub const READABLE_FORMAT_VERSIONS: [u32; 3] = [1, 2, 3];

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

/// A topic of the archive: its stable name and its schema (embedded from
/// `schemas/`, so the file on disk is the one in the binary).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Topic {
    /// W and Ẇ at output points and interface centres.
    FloatingBeam,
    /// w, ẇ along the landing beam; its position.
    LandingBeam,
    /// Pressure on every interface element.
    Pressure,
    /// φ, φ̇, η on every free-surface element.
    FreeSurface,
    /// Contact and gear force.
    Gear,
    /// F_d, T_d and their parts.
    Loads,
    /// q, Q and their rates.
    Modal,
    /// Energy components and balance.
    Energy,
    /// Elements and output points, once at t = 0.
    Mesh,
    /// A gear unit touching down or lifting off, at the step it happens.
    Events,
    /// How the run ended, once.
    Summary,
}

impl Topic {
    /// Every topic, in channel order.
    pub const ALL: [Topic; 11] = [
        Topic::Mesh,
        Topic::FloatingBeam,
        Topic::LandingBeam,
        Topic::Pressure,
        Topic::FreeSurface,
        Topic::Gear,
        Topic::Loads,
        Topic::Modal,
        Topic::Energy,
        Topic::Events,
        Topic::Summary,
    ];

    /// The per-step topics: one message every archived step (all but
    /// /mesh, /events and /summary).
    pub fn per_step() -> impl Iterator<Item = Topic> {
        Topic::ALL
            .into_iter()
            .filter(|t| !matches!(t, Topic::Mesh | Topic::Events | Topic::Summary))
    }

    /// The topics a run may select (`--topics`): the per-step ones and
    /// /events; /mesh and /summary are always written.
    pub fn selectable() -> impl Iterator<Item = Topic> {
        Topic::ALL
            .into_iter()
            .filter(|t| !matches!(t, Topic::Mesh | Topic::Summary))
    }

    /// Short name, e.g. `free_surface`.
    pub fn name(self) -> &'static str {
        match self {
            Topic::FloatingBeam => "floating_beam",
            Topic::LandingBeam => "landing_beam",
            Topic::Pressure => "pressure",
            Topic::FreeSurface => "free_surface",
            Topic::Gear => "gear",
            Topic::Loads => "loads",
            Topic::Modal => "modal",
            Topic::Energy => "energy",
            Topic::Mesh => "mesh",
            Topic::Events => "events",
            Topic::Summary => "summary",
        }
    }

    /// MCAP topic, e.g. `/free_surface`.
    pub fn path(self) -> String {
        format!("/{}", self.name())
    }

    /// The topic with this short name or path.
    pub fn from_name(s: &str) -> Option<Topic> {
        let s = s.strip_prefix('/').unwrap_or(s);
        Topic::ALL.into_iter().find(|t| t.name() == s)
    }

    /// The JSON Schema text (draft 2020-12).
    pub fn schema(self) -> &'static str {
        match self {
            Topic::FloatingBeam => include_str!("../../schemas/floating_beam.schema.json"),
            Topic::LandingBeam => include_str!("../../schemas/landing_beam.schema.json"),
            Topic::Pressure => include_str!("../../schemas/pressure.schema.json"),
            Topic::FreeSurface => include_str!("../../schemas/free_surface.schema.json"),
            Topic::Gear => include_str!("../../schemas/gear.schema.json"),
            Topic::Loads => include_str!("../../schemas/loads.schema.json"),
            Topic::Modal => include_str!("../../schemas/modal.schema.json"),
            Topic::Energy => include_str!("../../schemas/energy.schema.json"),
            Topic::Mesh => include_str!("../../schemas/mesh.schema.json"),
            Topic::Events => include_str!("../../schemas/events.schema.json"),
            Topic::Summary => include_str!("../../schemas/summary.schema.json"),
        }
    }

    /// Schema name registered in the MCAP file, e.g. `landing_fsi.FreeSurface`.
    pub fn schema_name(self) -> String {
        let camel: String = self
            .name()
            .split('_')
            .map(|w| {
                let mut c = w.chars();
                c.next()
                    .map(|f| f.to_uppercase().chain(c).collect::<String>())
                    .unwrap_or_default()
            })
            .collect();
        format!("landing_fsi.{camel}")
    }
}

/// The build that produced an archive (captured at compile time).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Build {
    /// Crate version.
    pub version: &'static str,
    /// Git commit of the source tree.
    pub git_commit: &'static str,
    /// Whether tracked files differed from that commit.
    pub git_dirty: &'static str,
    /// `rustc --version`.
    pub rustc: &'static str,
    /// Target triple.
    pub target: &'static str,
}

/// This binary's build.
pub fn build() -> Build {
    Build {
        version: env!("CARGO_PKG_VERSION"),
        git_commit: env!("LANDING_FSI_GIT_COMMIT"),
        git_dirty: env!("LANDING_FSI_GIT_DIRTY"),
        rustc: env!("LANDING_FSI_RUSTC"),
        target: env!("LANDING_FSI_TARGET"),
    }
}

/// Lower-case hex SHA-256 of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The metadata record of a run: build, scheme, sizes, config hash.
pub fn metadata(
    model: &crate::Model,
    config_json: &[u8],
    options: &ArchiveOptions,
) -> BTreeMap<String, String> {
    let b = build();
    let c = &model.config;
    let mesh = model.mesh();
    let mut m = BTreeMap::new();
    let mut put = |k: &str, v: String| {
        m.insert(k.to_string(), v);
    };
    put("format_version", FORMAT_VERSION.to_string());
    put("crate_version", b.version.into());
    put("git_commit", b.git_commit.into());
    put("git_dirty", b.git_dirty.into());
    put("rustc", b.rustc.into());
    put("target", b.target.into());
    let scheme = &model.scheme;
    match c.time.scheme_kind() {
        TimeSchemeKind::Newmark => {
            put(
                "scheme",
                "paper (Appendix A, Newmark on the structure and on the water)".into(),
            );
            put("newmark_alpha", scheme.beta.to_string());
            put("newmark_delta", scheme.gamma.to_string());
        }
        TimeSchemeKind::GeneralizedAlpha { rho_infinity } => {
            put(
                "scheme",
                "generalized-alpha (Chung & Hulbert 1993, on the structure and on the water)"
                    .into(),
            );
            put("rho_infinity", rho_infinity.to_string());
            put("alpha_m", scheme.alpha_m.to_string());
            put("alpha_f", scheme.alpha_f.to_string());
            put("beta", scheme.beta.to_string());
            put("gamma", scheme.gamma.to_string());
        }
    }
    put("initial_state", enum_name(&c.time.initial_state));
    put("gear_units", model.structure.gear.len().to_string());
    put("gear_contact", enum_name(&c.gear_contact));
    put("wetted_surface", enum_name(&c.water.wetted_surface));
    put("gtilde_rule", enum_name(&c.water.gtilde_rule));
    put("elements", mesh.len().to_string());
    put("interface_elements", mesh.interface.len().to_string());
    put(
        "free_surface_elements",
        (2 * mesh.free_per_side).to_string(),
    );
    put(
        "side_elements",
        (mesh.len() - 2 * mesh.free_per_side - mesh.interface.len()).to_string(),
    );
    put("landing_modes", c.landing_beam.modes.to_string());
    put("floating_modes", c.floating_beam.modes.to_string());
    put("dt", c.time.step.to_string());
    put("dt_ns", options_dt_ns(c.time.step).to_string());
    put("steps_planned", model.steps().to_string());
    put("config_sha256", sha256_hex(config_json));
    put("every", options.every.to_string());
    put(
        "topics",
        options
            .topics
            .iter()
            .map(|t| t.name())
            .collect::<Vec<_>>()
            .join(","),
    );
    m
}

fn enum_name<T: Serialize>(v: &T) -> String {
    serde_json::to_value(v)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// Δt in whole nanoseconds (the configuration guarantees it is whole).
pub fn options_dt_ns(dt: f64) -> u64 {
    (dt * 1e9).round() as u64
}
