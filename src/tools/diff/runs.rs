//! What the two files say about their runs, apart from the messages: the
//! build, the configurations (resolved by this build before they are
//! compared), the other metadata, and what each file's archive options
//! left out.

use crate::archive::{ArchiveError, ArchiveReader, Topic};
use crate::config::Config;
use crate::tools::diff::report::{ConfigChange, LeftOut, MetadataChange, RunSide};
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::Path;

/// What a file says about its run, from its summary section.
pub(super) struct Side {
    pub(super) info: RunSide,
    pub(super) metadata: BTreeMap<String, String>,
    pub(super) config: Value,
    /// The configuration resolved by this build, or why it cannot be.
    pub(super) resolved: Result<Value, String>,
    pub(super) dt_ns: Option<u64>,
}

impl Side {
    pub(super) fn open(path: &Path) -> Result<Side, ArchiveError> {
        let r = ArchiveReader::open(path)?;
        let json = r.config_json()?;
        let config_hash_matches = r.metadata().get("config_sha256").map(String::as_str)
            == Some(crate::archive::sha256_hex(&json).as_str());
        let config: Value = serde_json::from_slice(&json)
            .map_err(|e| ArchiveError::Corrupt(path.to_path_buf(), format!("config.json: {e}")))?;
        let resolved = resolve(&json);
        let summary = r.run_summary()?;
        let metadata = r.metadata().clone();
        let get = |k: &str| metadata.get(k).cloned().unwrap_or_default();
        let dt_ns = metadata.get("dt_ns").and_then(|v| v.parse().ok());
        let dt = metadata
            .get("dt")
            .and_then(|v| v.parse().ok())
            .or_else(|| config["time"]["step"].as_f64())
            .unwrap_or(f64::NAN);
        let mut topics: Vec<(u16, String)> = r
            .summary()
            .channels
            .iter()
            .map(|(id, c)| (*id, c.topic.clone()))
            .collect();
        topics.sort();
        let field = |k: &str| summary.as_ref().and_then(|s| s.get(k).cloned());
        let info = RunSide {
            path: path.to_path_buf(),
            bytes: r.bytes().len() as u64,
            version: get("crate_version"),
            format_version: r.format_version(),
            commit: get("git_commit"),
            dirty: get("git_dirty") == "true",
            dt,
            end: field("end").and_then(|v| v.as_str().map(str::to_string)),
            steps_done: field("steps_done").and_then(|v| v.as_u64()),
            steps_planned: field("steps_planned").and_then(|v| v.as_u64()),
            config_hash_matches,
            every: metadata
                .get("every")
                .and_then(|v| v.parse().ok())
                .unwrap_or(1),
            topics: topics.into_iter().map(|(_, t)| t).collect(),
        };
        Ok(Side {
            info,
            metadata,
            config,
            resolved,
            dt_ns,
        })
    }
}

/// Build entries of the metadata record.
pub(super) const BUILD_KEYS: [&str; 5] = [
    "crate_version",
    "git_commit",
    "git_dirty",
    "rustc",
    "target",
];

/// Metadata entries not compared as run metadata: the build (compared on
/// its own) and what the config comparison already covers.
pub(super) const NOT_RUN_METADATA: [&str; 2] = ["config_sha256", "format_version"];

pub(super) fn metadata_changes<'k>(
    a: &BTreeMap<String, String>,
    b: &BTreeMap<String, String>,
    keys: impl Iterator<Item = &'k String>,
) -> Vec<MetadataChange> {
    keys.filter_map(|k| {
        let (x, y) = (a.get(k), b.get(k));
        (x != y).then(|| MetadataChange {
            key: k.clone(),
            a: x.cloned(),
            b: y.cloned(),
        })
    })
    .collect()
}

/// Every leaf of the configurations whose value differs, by JSON path.
pub(super) fn config_changes(a: &Value, b: &Value, path: &mut String, out: &mut Vec<ConfigChange>) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let keys: BTreeSet<&String> = x.keys().chain(y.keys()).collect();
            for k in keys {
                let len = path.len();
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
                match (x.get(k), y.get(k)) {
                    (Some(p), Some(q)) => config_changes(p, q, path, out),
                    (p, q) => out.push(ConfigChange {
                        key: path.clone(),
                        a: p.cloned(),
                        b: q.cloned(),
                    }),
                }
                path.truncate(len);
            }
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                let len = path.len();
                let _ = write!(path, "[{i}]");
                config_changes(p, q, path, out);
                path.truncate(len);
            }
        }
        _ if a == b => {}
        _ => out.push(ConfigChange {
            key: path.clone(),
            a: Some(a.clone()),
            b: Some(b.clone()),
        }),
    }
}

/// `config.json` parsed and resolved by this build ([`Config::from_json`],
/// [`crate::plan::resolve`]), as JSON; or why not (its first problem).
pub(super) fn resolve(json: &[u8]) -> Result<Value, String> {
    let text = std::str::from_utf8(json).map_err(|e| format!("not UTF-8 ({e})"))?;
    let first = |e: crate::config::ConfigErrors| {
        e.to_string()
            .lines()
            .next()
            .unwrap_or("refused")
            .to_string()
    };
    let config = Config::from_json(text).map_err(first)?;
    let config = crate::plan::resolve(config).map_err(first)?;
    serde_json::to_value(&config).map_err(|e| e.to_string())
}

/// The configuration keys that differ: between the resolved configurations
/// when both resolve with this build, else as written, with why.
pub(super) fn compare_configs(a: &Side, b: &Side) -> (Vec<ConfigChange>, bool, Option<String>) {
    let mut out = Vec::new();
    match (&a.resolved, &b.resolved) {
        (Ok(x), Ok(y)) => {
            config_changes(x, y, &mut String::new(), &mut out);
            (out, true, None)
        }
        (x, y) => {
            config_changes(&a.config, &b.config, &mut String::new(), &mut out);
            let why: Vec<String> = [("A", x), ("B", y)]
                .into_iter()
                .filter_map(|(n, r)| r.as_ref().err().map(|e| format!("{n}'s ({e})")))
                .collect();
            let note = format!(
                "compared as written: {} config.json does not parse with this build",
                why.join(" and ")
            );
            (out, false, Some(note))
        }
    }
}

/// What one file's archive options (its metadata) left out: topics
/// (`--topics`, `--no-free-surface`) and steps (`--every`).
pub(super) struct Archived {
    name: &'static str,
    /// The per-step topics archived (metadata `topics`), if stated.
    topics: Option<BTreeSet<Topic>>,
    every: u64,
    dt_ns: Option<u64>,
    /// The last step the run reached.
    last_step: Option<u64>,
    /// The gear is attached (then /events is never written: the model
    /// left it out, not the options).
    attached: bool,
}

impl Archived {
    pub(super) fn of(side: &Side, name: &'static str) -> Archived {
        let m = &side.metadata;
        Archived {
            name,
            topics: m
                .get("topics")
                .map(|t| t.split(',').filter_map(Topic::from_name).collect()),
            every: side.info.every,
            dt_ns: side.dt_ns,
            last_step: side
                .info
                .steps_done
                .or_else(|| m.get("steps_planned").and_then(|v| v.parse().ok())),
            attached: m.get("gear_contact").map(String::as_str) == Some("attached"),
        }
    }

    /// Why this file has no `topic` (an MCAP topic) though the other has it,
    /// if its archive options left it out: `--no-free-surface`, or
    /// `--topics` and the topics it archived.
    pub(super) fn left_out_topic(&self, topic: &str) -> Option<LeftOut> {
        let t = Topic::from_name(topic)?;
        let listed = self.topics.as_ref()?;
        if listed.contains(&t) || !Topic::selectable().any(|s| s == t) {
            return None;
        }
        if t == Topic::Events && self.attached {
            return None;
        }
        let missing: Vec<Topic> = Topic::selectable()
            .filter(|s| !(listed.contains(s) || (*s == Topic::Events && self.attached)))
            .collect();
        let options = if missing == [Topic::FreeSurface] {
            "--no-free-surface".to_string()
        } else {
            let names: Vec<&str> = listed.iter().map(|t| t.name()).collect();
            format!("--topics {}", names.join(","))
        };
        Some(LeftOut {
            side: self.name.to_string(),
            options,
        })
    }

    /// Whether this file's `--every` skipped the step at log time `t_ns` of a
    /// per-step topic: a step of its Δt that its run reached, not a
    /// multiple of `every`.
    pub(super) fn skipped(&self, t_ns: u64) -> bool {
        let Some(dt) = self.dt_ns.filter(|&d| d > 0) else {
            return false;
        };
        self.every > 1
            && t_ns % dt == 0
            && (t_ns / dt) % self.every != 0
            && self.last_step.is_some_and(|last| t_ns / dt <= last)
    }
}
