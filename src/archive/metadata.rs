//! The `landing-fsi` metadata record: the build that wrote the archive and
//! the run's options ([`ArchiveOptions`]: what is archived).

use crate::archive::format::FORMAT_VERSION;
use crate::archive::topics::Topic;
use crate::config::TimeSchemeKind;
use crate::time::model::Model;
use serde::Serialize;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::collections::BTreeSet;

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
    model: &crate::time::model::Model,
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

/// What to archive.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ArchiveOptions {
    /// Archive every N-th step (t = 0 always); 1 = every step.
    pub every: usize,
    /// The per-step topics to write (/mesh and /summary always are).
    pub topics: BTreeSet<Topic>,
}

impl Default for ArchiveOptions {
    fn default() -> Self {
        ArchiveOptions {
            every: 1,
            topics: Topic::selectable().collect(),
        }
    }
}

impl ArchiveOptions {
    /// The options as they apply to `model`: /events only where contacts
    /// can change (unilateral gear), so an attached run's archive has the
    /// topics of format version 1; no /landing_beam, /gear or /events
    /// without an aircraft.
    pub(super) fn for_model(&self, model: &Model) -> ArchiveOptions {
        let mut o = self.clone();
        if model.config.gear_contact == crate::config::GearContact::Attached {
            o.topics.remove(&Topic::Events);
        }
        // A platform in waves alone: no aircraft, so none of its topics.
        if !model.config.has_aircraft() {
            for t in [Topic::LandingBeam, Topic::Gear, Topic::Events] {
                o.topics.remove(&t);
            }
        }
        o
    }
}
