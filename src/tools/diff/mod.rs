//! Comparing two run archives: where, when and by how much two runs differ.
//!
//! [`diff`] first checks that both files are finished landing-fsi archives
//! ([`ArchiveReader::open`], which reads only the summary section), compares
//! what the files say about the runs (build, every configuration key, the
//! other metadata), then streams both files' messages side by side in time
//! order ([`ArchiveStream`]) and compares the messages of each topic that
//! share a log time. Memory is bounded by a chunk of each file and one
//! step's messages, not by the length of the files.
//!
//! Numbers compare under a [`Tolerance`]: values `a` (first file) and `b`
//! (second) differ when |a − b| > atol + rtol·|b|. Messages are matched by
//! log time (runs with different Δt are compared at their common times);
//! the once-per-run `/summary` messages are matched with each other
//! whatever their times. The fields `t` and `step` of the per-step topics
//! restate the log time and are not compared. Arrays whose lengths differ
//! are reported as a shape change and not compared element by element;
//! strings, booleans, nulls and mismatched types are reported as value
//! changes. The [`Outcome`] is about what the runs computed: a number
//! beyond the tolerance, a shape, value or field change, or a message only
//! in one file makes the runs [`Outcome::Different`]. Build, configuration
//! and other metadata differences are reported (and named in the verdict)
//! but do not decide it: they say why results moved, and comparing builds
//! or configurations is what the tool is for.
//!
//! Where the runs differ most ([`DiffReport::worst`], each topic's
//! [`TopicDiff::worst`]): with a tolerance, the largest excess over it,
//! |a − b| / (atol + rtol·|b|) — above 1 means beyond the tolerance, and
//! when anything is beyond it a value within it is never named the worst.
//! Under exact comparison every difference is beyond the tolerance, and a
//! relative difference against a value passing near zero would name noise:
//! differences are ranked by |a − b| over the field's peak max(|a|, |b|)
//! (the peak over the messages compared value by value, i.e. those whose
//! text differs). The largest |a − b| of each topic is reported too. Values
//! of beam and free-surface arrays carry their position (X, or x on the
//! landing beam, in metres) from `/mesh`.

mod compare;
mod options;
mod positions;
mod report;
#[cfg(test)]
mod tests;
mod text;
mod walk;

pub use options::{
    parse_tolerance_value, parse_topic, parse_topic_tolerance, DiffOptions, Tolerance,
};
pub use report::{
    ConfigChange, DiffKind, DiffReport, Extreme, FormatChange, FormatKind, Location, Measure,
    MetadataChange, Outcome, Position, RunSide, ShapeChange, Span, Times, TopicDiff, ValueChange,
};

use crate::archive::{ArchiveError, ArchiveReader, ArchiveStream, ArchivedMessage, Topic};
use crate::tools::diff::compare::compare_pairs;
use crate::tools::diff::compare::state_of;
use crate::tools::diff::compare::worst_of;
use crate::tools::diff::compare::TopicState;
use crate::tools::diff::positions::summary_entry;
use crate::tools::diff::positions::Positions;
use crate::tools::diff::text::verdict;
use crate::tools::diff::walk::secs;
use crate::tools::diff::walk::Source;
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::io::Read;
use std::path::Path;

/// Compare the archives `a` and `b`.
///
/// Refuses (with [`ArchiveError`]'s message naming the file) a file that is
/// missing, not MCAP, truncated, not a landing-fsi archive or damaged.
pub fn diff(a: &Path, b: &Path, options: &DiffOptions) -> Result<DiffReport, ArchiveError> {
    let side_a = Side::open(a)?;
    let side_b = Side::open(b)?;
    let sa = ArchiveStream::open(a)?;
    let sb = ArchiveStream::open(b)?;
    compare(side_a, side_b, sa, sb, options)
}

/// What a file says about its run, from its summary section.
pub(super) struct Side {
    pub(super) info: RunSide,
    pub(super) metadata: BTreeMap<String, String>,
    pub(super) config: Value,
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
            topics: topics.into_iter().map(|(_, t)| t).collect(),
        };
        Ok(Side {
            info,
            metadata,
            config,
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

/// Compare two opened files: their run facts, then their message streams.
pub(super) fn compare<R: Read, S: Read>(
    a: Side,
    b: Side,
    stream_a: ArchiveStream<R>,
    stream_b: ArchiveStream<S>,
    options: &DiffOptions,
) -> Result<DiffReport, ArchiveError> {
    let build_keys: Vec<String> = BUILD_KEYS.iter().map(|k| k.to_string()).collect();
    let build = metadata_changes(&a.metadata, &b.metadata, build_keys.iter());
    let other: BTreeSet<&String> = a
        .metadata
        .keys()
        .chain(b.metadata.keys())
        .filter(|k| !BUILD_KEYS.contains(&k.as_str()) && !NOT_RUN_METADATA.contains(&k.as_str()))
        .collect();
    let metadata = metadata_changes(&a.metadata, &b.metadata, other.into_iter());
    let mut config = Vec::new();
    config_changes(&a.config, &b.config, &mut String::new(), &mut config);

    // Topics: every one in either file (or the selection), channel order.
    let in_a: BTreeSet<&str> = a.info.topics.iter().map(String::as_str).collect();
    let in_b: BTreeSet<&str> = b.info.topics.iter().map(String::as_str).collect();
    let mut names: Vec<String> = Vec::new();
    for t in Topic::ALL {
        let p = t.path();
        let selected = options.topics.as_ref().is_some_and(|s| s.contains(&t));
        if selected
            || (options.wants(&p) && (in_a.contains(p.as_str()) || in_b.contains(p.as_str())))
        {
            names.push(p);
        }
    }
    for t in in_a.union(&in_b) {
        if Topic::from_name(t).is_none() && options.topics.is_none() {
            names.push(t.to_string());
        }
    }
    let versions = (a.info.format_version, b.info.format_version);
    let mut states: BTreeMap<String, TopicState> = names
        .iter()
        .map(|n| {
            (
                n.clone(),
                TopicState::new(
                    n,
                    in_a.contains(n.as_str()),
                    in_b.contains(n.as_str()),
                    options.tolerance_for(n),
                    versions,
                ),
            )
        })
        .collect();

    let paths = (a.info.path.as_path(), b.info.path.as_path());
    let mut times = Times {
        dt_differs: a.dt_ns != b.dt_ns,
        ..Times::default()
    };
    let mut sa = Source::new(stream_a);
    let mut sb = Source::new(stream_b);
    let (mut ga, mut gb): (Vec<ArchivedMessage>, Vec<ArchivedMessage>) = (Vec::new(), Vec::new());
    let mut used: Vec<bool> = Vec::new();
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    loop {
        let ta = sa.peek_time(options)?;
        let tb = sb.peek_time(options)?;
        let t = match (ta, tb) {
            (None, None) => break,
            (Some(x), None) => x,
            (None, Some(y)) => y,
            (Some(x), Some(y)) => x.min(y),
        };
        ga.clear();
        gb.clear();
        if ta == Some(t) {
            sa.take_group(t, &mut ga, options)?;
        }
        if tb == Some(t) {
            sb.take_group(t, &mut gb, options)?;
        }
        let ts = secs(t);
        match (ga.is_empty(), gb.is_empty()) {
            (false, false) => {
                times.common += 1;
                times.first_common.get_or_insert(ts);
                times.last_common = Some(ts);
            }
            (false, true) => times.only_in_a += 1,
            _ => times.only_in_b += 1,
        }
        used.clear();
        used.resize(gb.len(), false);
        pairs.clear();
        for (i, ma) in ga.iter().enumerate() {
            let partner = gb
                .iter()
                .enumerate()
                .position(|(j, mb)| !used[j] && mb.topic == ma.topic);
            match partner {
                Some(j) => {
                    used[j] = true;
                    pairs.push((i, j));
                }
                None => state_of(&mut states, &ma.topic, &in_a, &in_b, options)
                    .only_in_a
                    .add(ts),
            }
        }
        for (j, mb) in gb.iter().enumerate() {
            if !used[j] {
                state_of(&mut states, &mb.topic, &in_a, &in_b, options)
                    .only_in_b
                    .add(ts);
            }
        }
        compare_pairs(
            t,
            &ga,
            &gb,
            &pairs,
            &mut states,
            paths,
            (&in_a, &in_b),
            options,
        )?;
    }
    // The once-per-run /summary: matched whatever its time.
    match (sa.summary.take(), sb.summary.take()) {
        (Some(x), Some(y)) => compare_pairs(
            x.log_time,
            std::slice::from_ref(&x),
            std::slice::from_ref(&y),
            &[(0, 0)],
            &mut states,
            paths,
            (&in_a, &in_b),
            options,
        )?,
        (Some(x), None) => state_of(&mut states, &x.topic, &in_a, &in_b, options)
            .only_in_a
            .add(secs(x.log_time)),
        (None, Some(y)) => state_of(&mut states, &y.topic, &in_a, &in_b, options)
            .only_in_b
            .add(secs(y.log_time)),
        (None, None) => {}
    }

    let mut topics: Vec<TopicDiff> = Vec::new();
    for n in &names {
        if let Some(s) = states.remove(n) {
            topics.push(s.finish());
        }
    }
    topics.extend(states.into_values().map(TopicState::finish));
    // Positions from B's /mesh (the reference), else A's.
    if let Some(mesh) = sb.mesh.as_ref().or(sa.mesh.as_ref()) {
        if let Ok(mesh) = serde_json::from_slice::<Value>(mesh) {
            let positions = Positions::from_mesh(&mesh);
            for t in &mut topics {
                for e in [&mut t.max_abs, &mut t.worst].into_iter().flatten() {
                    e.position = positions.of(&e.field);
                    e.unit = positions.unit_of(&e.field);
                }
                if let Some(l) = &mut t.first_over {
                    l.position = positions.of(&l.field);
                    l.unit = positions.unit_of(&l.field);
                }
            }
        }
    }
    for t in &mut topics {
        for e in [&mut t.max_abs, &mut t.worst].into_iter().flatten() {
            e.entry = summary_entry(&e.field);
        }
        if let Some(l) = &mut t.first_over {
            l.entry = summary_entry(&l.field);
        }
    }

    let format_changes: Vec<FormatChange> = topics
        .iter()
        .flat_map(|t| t.format_changes.iter().cloned())
        .collect();
    let first_over = topics
        .iter()
        .filter_map(|t| t.first_over.as_ref())
        .fold(None::<&Location>, |best, l| match best {
            Some(b) if b.t <= l.t => Some(b),
            _ => Some(l),
        })
        .cloned();
    let worst = worst_of(&topics);
    let outcome = if topics.iter().any(|t| t.outcome == Outcome::Different) {
        Outcome::Different
    } else if topics.iter().any(|t| t.outcome == Outcome::Equal) {
        Outcome::Equal
    } else {
        Outcome::Identical
    };
    let mut report = DiffReport {
        a: a.info,
        b: b.info,
        build,
        config,
        metadata,
        tolerance: options.tolerance,
        topic_tolerances: options
            .per_topic
            .iter()
            .map(|(t, tol)| (t.path(), *tol))
            .collect(),
        times,
        topics,
        format_changes,
        first_over,
        worst,
        outcome,
        verdict: String::new(),
    };
    report.verdict = verdict(&report);
    Ok(report)
}
