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

use crate::archive::{ArchiveError, ArchiveReader, ArchiveStream, ArchivedMessage, Topic};
use serde::{Serialize, Serializer};
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::{self, Write as _};
use std::io::Read;
use std::path::{Path, PathBuf};

/// How far apart two numbers may be: `a` and `b` differ when
/// |a − b| > atol + rtol·|b|. The default (both zero) is exact equality.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Tolerance {
    /// Relative tolerance, on |b|.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
}

impl Tolerance {
    /// Whether `a` and `b` differ beyond this tolerance.
    pub fn exceeded(&self, a: f64, b: f64) -> bool {
        (a - b).abs() > self.atol + self.rtol * b.abs()
    }

    /// Whether this is exact equality.
    pub fn is_exact(&self) -> bool {
        self.rtol == 0.0 && self.atol == 0.0
    }
}

impl fmt::Display for Tolerance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_exact() {
            write!(f, "exact")
        } else {
            write!(f, "rtol {:e}, atol {:e}", self.rtol, self.atol)
        }
    }
}

/// What to compare, and how closely.
#[derive(Debug, Clone, Default)]
pub struct DiffOptions {
    /// The tolerance of every topic without an override.
    pub tolerance: Tolerance,
    /// Per-topic overrides.
    pub per_topic: BTreeMap<Topic, Tolerance>,
    /// Compare only these topics (default: every topic in either file).
    pub topics: Option<BTreeSet<Topic>>,
}

impl DiffOptions {
    /// The tolerance on `topic` (an MCAP topic, e.g. `/gear`).
    pub fn tolerance_for(&self, topic: &str) -> Tolerance {
        Topic::from_name(topic)
            .and_then(|t| self.per_topic.get(&t).copied())
            .unwrap_or(self.tolerance)
    }

    fn wants(&self, topic: &str) -> bool {
        match &self.topics {
            None => true,
            Some(set) => Topic::from_name(topic).is_some_and(|t| set.contains(&t)),
        }
    }
}

/// A tolerance value as given on the command line: finite and ≥ 0.
pub fn parse_tolerance_value(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a number"))?;
    if !v.is_finite() || v < 0.0 {
        return Err(format!("{s} must be finite and ≥ 0"));
    }
    Ok(v)
}

/// A per-topic override `TOPIC=RTOL` or `TOPIC=RTOL:ATOL` (e.g.
/// `/free_surface=1e-9` or `free_surface=1e-9:1e-12`); without an ATOL the
/// topic keeps `default_atol`.
pub fn parse_topic_tolerance(spec: &str, default_atol: f64) -> Result<(Topic, Tolerance), String> {
    let (name, value) = spec
        .split_once('=')
        .ok_or_else(|| format!("{spec:?}: expected TOPIC=RTOL or TOPIC=RTOL:ATOL"))?;
    let topic = Topic::from_name(name.trim()).ok_or_else(|| {
        format!(
            "{spec:?}: unknown topic {:?} (known: {})",
            name.trim(),
            known_topics()
        )
    })?;
    let (rtol, atol) = match value.split_once(':') {
        Some((r, a)) => (r, Some(a)),
        None => (value, None),
    };
    let rtol = parse_tolerance_value(rtol).map_err(|e| format!("{spec:?}: rtol {e}"))?;
    let atol = match atol {
        Some(a) => parse_tolerance_value(a).map_err(|e| format!("{spec:?}: atol {e}"))?,
        None => default_atol,
    };
    Ok((topic, Tolerance { rtol, atol }))
}

/// The topic of a `--topics` entry (with or without the leading `/`).
pub fn parse_topic(name: &str) -> Result<Topic, String> {
    Topic::from_name(name.trim()).ok_or_else(|| {
        format!(
            "unknown topic {:?} (known: {})",
            name.trim(),
            known_topics()
        )
    })
}

fn known_topics() -> String {
    Topic::ALL.map(Topic::name).join(", ")
}

/// How two runs, or one topic of them, compare.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Every compared value equal, nothing only on one side.
    Identical,
    /// Every difference within the tolerance.
    Equal,
    /// Something differs beyond the tolerance (see the report).
    Different,
    /// A selected topic in neither file: nothing to compare.
    Absent,
}

/// One file of the comparison.
#[derive(Debug, Clone, Serialize)]
pub struct RunSide {
    /// The file.
    pub path: PathBuf,
    /// Its size (bytes).
    pub bytes: u64,
    /// Crate version of the build that wrote it.
    pub version: String,
    /// The archive's format version (metadata `format_version`).
    pub format_version: u32,
    /// Git commit of that build.
    pub commit: String,
    /// Whether that build's tree was dirty.
    pub dirty: bool,
    /// Δt (s).
    pub dt: f64,
    /// How the run ended (`completed`, `interrupted`, `diverged`), from /summary.
    pub end: Option<String>,
    /// Steps done, from /summary.
    pub steps_done: Option<u64>,
    /// Steps planned, from /summary.
    pub steps_planned: Option<u64>,
    /// Whether the attached configuration hashes to the metadata's `config_sha256`.
    pub config_hash_matches: bool,
    /// Its topics (MCAP channels).
    pub topics: Vec<String>,
}

/// A metadata entry (build or run) that differs.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct MetadataChange {
    /// Metadata key, e.g. `git_commit`.
    pub key: String,
    /// Value in the first file (absent: `None`).
    pub a: Option<String>,
    /// Value in the second file.
    pub b: Option<String>,
}

/// A configuration key whose value differs.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ConfigChange {
    /// JSON path, e.g. `floating_beam.bending_stiffness`.
    pub key: String,
    /// Value in the first file (absent: `None`).
    pub a: Option<Value>,
    /// Value in the second file.
    pub b: Option<Value>,
}

/// Messages of a topic present in only one file.
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct Span {
    /// How many.
    pub messages: u64,
    /// First log time (s).
    pub first: Option<f64>,
    /// Last log time (s).
    pub last: Option<f64>,
}

impl Span {
    fn add(&mut self, t: f64) {
        self.messages += 1;
        self.first.get_or_insert(t);
        self.last = Some(t);
    }
}

/// How an [`Extreme`] ranks differences.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Measure {
    /// |a − b|, in the field's unit.
    Absolute,
    /// The excess over the tolerance, |a − b| / (atol + rtol·|b|): above 1
    /// the values differ beyond the tolerance, at or below 1 they do not.
    Excess,
    /// Exact comparison: |a − b| divided by the field's peak max(|a|, |b|)
    /// over the messages compared value by value, so that a difference on a
    /// near-zero value does not outrank one on a large value.
    PeakScaled,
}

/// Where a value of a beam or free-surface field sits, from `/mesh`.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Position {
    /// `X` (floating beam and free surface, global, m) or `x` (landing
    /// beam, from its centre, m).
    pub axis: &'static str,
    /// The coordinate (m).
    pub m: f64,
}

impl fmt::Display for Position {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {} m", self.axis, fmt_metres(self.m))
    }
}

/// Metres to the millimetre, without trailing zeros.
fn fmt_metres(m: f64) -> String {
    let s = format!("{m:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

/// The largest difference on a topic under a [`Measure`].
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Extreme {
    /// What `value` measures.
    pub measure: Measure,
    /// The difference under `measure` (infinite, written `"inf"`, for an
    /// excess where atol = 0 and b = 0).
    #[serde(serialize_with = "finite_or_inf")]
    pub value: f64,
    /// Field path, e.g. `/free_surface.eta[1734]`.
    pub field: String,
    /// Where the value sits on a beam or the free surface, if it does.
    pub position: Option<Position>,
    /// The gear unit the value belongs to (per-unit arrays and lists), by
    /// its /mesh name.
    pub unit: Option<String>,
    /// For a value in one of /summary's lists, what that entry is: the
    /// headline series of a peak (`p_mid_over_p0`), or the beam, quantity
    /// and kind of a design extreme (`floating moment max`).
    pub entry: Option<String>,
    /// Log time (s).
    pub t: f64,
    /// Value in the first file.
    pub a: f64,
    /// Value in the second file.
    pub b: f64,
    /// For [`Measure::PeakScaled`]: the field's peak max(|a|, |b|).
    pub peak: Option<f64>,
}

impl Extreme {
    /// The field with its position, e.g. `/pressure.total[3] (X = -2.5 m)`.
    pub fn place(&self) -> String {
        place(
            &self.field,
            self.position,
            self.unit.as_deref(),
            self.entry.as_deref(),
        )
    }
}

/// A field with its position, gear unit and /summary entry, e.g.
/// `/gear.unit_force[1] (unit nose)`, `/summary.peaks[1].value (p_mid_over_p0)`.
fn place(
    field: &str,
    position: Option<Position>,
    unit: Option<&str>,
    entry: Option<&str>,
) -> String {
    let parts: Vec<String> = [
        position.map(|p| p.to_string()),
        unit.map(|u| format!("unit {u}")),
        entry.map(str::to_string),
    ]
    .into_iter()
    .flatten()
    .collect();
    if parts.is_empty() {
        field.to_string()
    } else {
        format!("{field} ({})", parts.join("; "))
    }
}

fn finite_or_inf<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_f64(*v)
    } else {
        s.serialize_str("inf")
    }
}

/// What kind of difference a [`Location`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DiffKind {
    /// Two numbers beyond the tolerance.
    Value,
    /// Array lengths differ.
    Shape,
    /// Non-numeric values (or types) differ.
    Change,
    /// A field only in the first file.
    OnlyInA,
    /// A field only in the second file.
    OnlyInB,
}

/// Where a difference occurs.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Location {
    /// Log time (s).
    pub t: f64,
    /// Field path.
    pub field: String,
    /// Where the value sits on a beam or the free surface, if it does.
    pub position: Option<Position>,
    /// The gear unit the value belongs to, by name.
    pub unit: Option<String>,
    /// What the /summary list entry holding the value is (see
    /// [`Extreme::entry`]).
    pub entry: Option<String>,
    /// What differs.
    pub kind: DiffKind,
    /// The first file's value (for a shape change, its length).
    pub a: Value,
    /// The second file's value.
    pub b: Value,
}

/// What a [`FormatChange`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FormatKind {
    /// A field only the first file's format version has.
    OnlyInA,
    /// A field only the second file's format version has.
    OnlyInB,
    /// An array whose length the format changed: compared as far as both go.
    Length,
    /// The format version the message itself states (/mesh.format_version).
    Version,
    /// A topic only the first file's format version can have.
    TopicOnlyInA,
    /// A topic only the second file's format version can have.
    TopicOnlyInB,
}

/// A difference the two archives' format versions explain, not their runs
/// (`landing_fsi::archive::ADDED_FIELDS` and its neighbours say which):
/// reported apart, never a difference of the results.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FormatChange {
    /// Field path (a top-level key, e.g. `/gear.unit_force`) or topic.
    pub field: String,
    /// What kind of change.
    pub kind: FormatKind,
    /// The format version that made it.
    pub since: u32,
}

/// An array field whose length differs.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ShapeChange {
    /// Field path, e.g. `/pressure.total`.
    pub field: String,
    /// Length in the first file.
    pub a: usize,
    /// Length in the second file.
    pub b: usize,
    /// Compared messages with this change.
    pub messages: u64,
    /// First log time (s).
    pub first: f64,
}

/// A non-numeric field (string, boolean, null, or a type mismatch) whose
/// values differ.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ValueChange {
    /// Field path, e.g. `/summary.end`.
    pub field: String,
    /// Compared messages with a change here.
    pub messages: u64,
    /// First log time (s).
    pub first: f64,
    /// The first file's value at that time.
    pub a: Value,
    /// The second file's value.
    pub b: Value,
}

/// How one topic compares.
#[derive(Debug, Clone, Serialize)]
pub struct TopicDiff {
    /// MCAP topic, e.g. `/gear`.
    pub topic: String,
    /// Whether the first file has it.
    pub in_a: bool,
    /// Whether the second file has it.
    pub in_b: bool,
    /// The tolerance applied.
    pub tolerance: Tolerance,
    /// Message pairs compared (same log time; /summary: the one of each).
    pub compared: u64,
    /// Messages only in the first file (no message at that log time in the second).
    pub only_in_a: Span,
    /// Messages only in the second file.
    pub only_in_b: Span,
    /// Compared pairs with at least one difference beyond the tolerance.
    pub messages_over: u64,
    /// Numbers compared one by one (a pair of messages with the same text
    /// is equal as a whole and not counted here).
    pub values_compared: u64,
    /// Numbers beyond the tolerance.
    pub values_over: u64,
    /// The largest |a − b|, if any number differs.
    pub max_abs: Option<Extreme>,
    /// The largest difference by the topic's ranking, if any number
    /// differs: the largest excess over the tolerance ([`Measure::Excess`]),
    /// or under exact comparison the largest |a − b| scaled by its field's
    /// peak ([`Measure::PeakScaled`]).
    pub worst: Option<Extreme>,
    /// The first difference beyond the tolerance in time (then field order).
    pub first_over: Option<Location>,
    /// Array fields whose length differs (not compared element by element).
    pub shape_changes: Vec<ShapeChange>,
    /// Non-numeric fields that differ.
    pub value_changes: Vec<ValueChange>,
    /// Fields only in the first file's messages.
    pub fields_only_in_a: Vec<String>,
    /// Fields only in the second file's messages.
    pub fields_only_in_b: Vec<String>,
    /// Differences the files' format versions explain (not counted as
    /// differences; also listed in [`DiffReport::format_changes`]).
    pub format_changes: Vec<FormatChange>,
    /// How the topic compares.
    pub outcome: Outcome,
}

impl TopicDiff {
    /// Whether the topic is in one file only because of its format version.
    pub fn format_topic(&self) -> bool {
        self.format_changes
            .iter()
            .any(|c| matches!(c.kind, FormatKind::TopicOnlyInA | FormatKind::TopicOnlyInB))
    }
}

/// Log times of the two files.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Times {
    /// Distinct log times with messages in both files (compared).
    pub common: u64,
    /// Distinct log times with messages only in the first file.
    pub only_in_a: u64,
    /// Distinct log times with messages only in the second file.
    pub only_in_b: u64,
    /// First common log time (s).
    pub first_common: Option<f64>,
    /// Last common log time (s).
    pub last_common: Option<f64>,
    /// Whether the runs' Δt differ.
    pub dt_differs: bool,
}

/// The whole comparison (`landing-fsi diff`; `--json` writes this).
#[derive(Debug, Clone, Serialize)]
pub struct DiffReport {
    /// The first file.
    pub a: RunSide,
    /// The second file.
    pub b: RunSide,
    /// Build entries that differ (version, commit, dirty, rustc, target).
    pub build: Vec<MetadataChange>,
    /// Configuration keys whose values differ.
    pub config: Vec<ConfigChange>,
    /// Other metadata entries that differ (archive options, sizes).
    pub metadata: Vec<MetadataChange>,
    /// The default tolerance.
    pub tolerance: Tolerance,
    /// Per-topic overrides.
    pub topic_tolerances: BTreeMap<String, Tolerance>,
    /// Log times compared.
    pub times: Times,
    /// Per topic, in channel order.
    pub topics: Vec<TopicDiff>,
    /// Every difference the two format versions explain (fields and topics
    /// one version has and the other cannot, the stated version, arrays the
    /// format lengthened), over all topics; empty for files of one version.
    /// They do not decide the outcome.
    pub format_changes: Vec<FormatChange>,
    /// The first difference beyond the tolerance over all topics.
    pub first_over: Option<Location>,
    /// The worst difference over all topics: among the topics compared
    /// exactly (where any difference is beyond the tolerance) the largest
    /// peak-scaled difference, else the largest excess over the tolerance.
    /// Never a value within its tolerance when the runs differ.
    pub worst: Option<Extreme>,
    /// How the runs compare.
    pub outcome: Outcome,
    /// One line: the outcome and why.
    pub verdict: String,
}

impl DiffReport {
    /// Whether the runs differ beyond the tolerance.
    pub fn differs(&self) -> bool {
        self.outcome == Outcome::Different
    }
}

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
struct Side {
    info: RunSide,
    metadata: BTreeMap<String, String>,
    config: Value,
    dt_ns: Option<u64>,
}

impl Side {
    fn open(path: &Path) -> Result<Side, ArchiveError> {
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
const BUILD_KEYS: [&str; 5] = [
    "crate_version",
    "git_commit",
    "git_dirty",
    "rustc",
    "target",
];

/// Metadata entries not compared as run metadata: the build (compared on
/// its own) and what the config comparison already covers.
const NOT_RUN_METADATA: [&str; 2] = ["config_sha256", "format_version"];

fn metadata_changes<'k>(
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
fn config_changes(a: &Value, b: &Value, path: &mut String, out: &mut Vec<ConfigChange>) {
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

/// Seconds of a log time.
fn secs(ns: u64) -> f64 {
    ns as f64 / 1e9
}

/// One file's messages in time order: the selected topics only, /summary
/// set aside, one message of look-ahead.
struct Source<R: Read> {
    stream: ArchiveStream<R>,
    peeked: Option<ArchivedMessage>,
    last: u64,
    summary: Option<ArchivedMessage>,
    /// The /mesh message, whether or not /mesh is compared: positions.
    mesh: Option<Vec<u8>>,
}

impl<R: Read> Source<R> {
    fn new(stream: ArchiveStream<R>) -> Self {
        Source {
            stream,
            peeked: None,
            last: 0,
            summary: None,
            mesh: None,
        }
    }

    /// Log time of the next message, reading on as needed.
    fn peek_time(&mut self, options: &DiffOptions) -> Result<Option<u64>, ArchiveError> {
        while self.peeked.is_none() {
            let Some(m) = self.stream.next() else {
                return Ok(None);
            };
            let m = m?;
            if m.log_time < self.last {
                return Err(ArchiveError::Corrupt(
                    self.stream.path().to_path_buf(),
                    format!(
                        "{} at t = {} s after a message at t = {} s: messages out of time order",
                        m.topic,
                        secs(m.log_time),
                        secs(self.last)
                    ),
                ));
            }
            self.last = m.log_time;
            if m.topic == "/mesh" && self.mesh.is_none() {
                self.mesh = Some(m.data.clone());
            }
            if !options.wants(&m.topic) {
                continue;
            }
            if m.topic == "/summary" {
                self.summary = Some(m);
                continue;
            }
            self.peeked = Some(m);
        }
        Ok(self.peeked.as_ref().map(|m| m.log_time))
    }

    /// Move every message at log time `t` into `out`.
    fn take_group(
        &mut self,
        t: u64,
        out: &mut Vec<ArchivedMessage>,
        options: &DiffOptions,
    ) -> Result<(), ArchiveError> {
        while self.peek_time(options)? == Some(t) {
            out.extend(self.peeked.take());
        }
        Ok(())
    }
}

/// Distinct entries kept per topic for shape and value changes and fields
/// only on one side (a bound on the report, not on what is counted).
const KEEP: usize = 100;

/// A field path as segments, formatted only when a difference is kept.
#[derive(Clone, Copy)]
enum Seg<'v> {
    Key(&'v str),
    Index(usize),
}

fn format_path(topic: &str, segs: &[Seg<'_>]) -> String {
    let mut s = String::from(topic);
    for seg in segs {
        match seg {
            Seg::Key(k) => {
                s.push('.');
                s.push_str(k);
            }
            Seg::Index(i) => {
                let _ = write!(s, "[{i}]");
            }
        }
    }
    s
}

/// Running comparison of one topic.
struct TopicState {
    topic: String,
    in_a: bool,
    in_b: bool,
    tolerance: Tolerance,
    compared: u64,
    only_in_a: Span,
    only_in_b: Span,
    messages_over: u64,
    values_compared: u64,
    values_over: u64,
    max_abs: Option<Extreme>,
    /// Per field (a path without its trailing array indices, e.g.
    /// `/pressure.total`): peak and largest differences.
    fields: Vec<FieldStats>,
    field_ids: BTreeMap<String, usize>,
    first_over: Option<Location>,
    shapes: BTreeMap<(String, usize, usize), (u64, f64)>,
    changes: BTreeMap<String, ValueChange>,
    only_fields_a: BTreeSet<String>,
    only_fields_b: BTreeSet<String>,
    /// The files' format versions (A, B).
    versions: (u32, u32),
    format: BTreeMap<String, FormatChange>,
}

impl TopicState {
    fn new(
        topic: &str,
        in_a: bool,
        in_b: bool,
        tolerance: Tolerance,
        versions: (u32, u32),
    ) -> Self {
        TopicState {
            versions,
            format: BTreeMap::new(),
            topic: topic.to_string(),
            in_a,
            in_b,
            tolerance,
            compared: 0,
            only_in_a: Span::default(),
            only_in_b: Span::default(),
            messages_over: 0,
            values_compared: 0,
            values_over: 0,
            max_abs: None,
            fields: Vec::new(),
            field_ids: BTreeMap::new(),
            first_over: None,
            shapes: BTreeMap::new(),
            changes: BTreeMap::new(),
            only_fields_a: BTreeSet::new(),
            only_fields_b: BTreeSet::new(),
        }
    }

    /// Compare one pair of messages, parsed, at log time `t_ns`.
    fn compare(&mut self, t_ns: u64, va: &Value, vb: &Value) {
        self.compared += 1;
        let mut w = Walker {
            state: self,
            t: secs(t_ns),
            segs: Vec::with_capacity(8),
            field: None,
            over: false,
        };
        let per_step = w.state.topic != "/summary";
        match (va, vb) {
            (Value::Object(x), Value::Object(y)) if per_step => {
                let skip = |k: &str| k == "t" || k == "step";
                w.object(
                    x.iter().filter(|(k, _)| !skip(k)),
                    y.iter().filter(|(k, _)| !skip(k)),
                    x,
                    y,
                );
            }
            _ => w.walk(va, vb),
        }
        if w.over {
            self.messages_over += 1;
        }
    }

    fn finish(self) -> TopicDiff {
        let shape_changes: Vec<ShapeChange> = self
            .shapes
            .into_iter()
            .map(|((field, a, b), (messages, first))| ShapeChange {
                field,
                a,
                b,
                messages,
                first,
            })
            .collect();
        let value_changes: Vec<ValueChange> = self.changes.into_values().collect();
        let mut format_changes: Vec<FormatChange> = self.format.into_values().collect();
        // A topic one file's version has and the other's cannot.
        let (va, vb) = self.versions;
        let newer_has_it = if self.in_a { va > vb } else { vb > va };
        let format_topic = self.in_a != self.in_b
            && newer_has_it
            && crate::archive::topic_added_in(&self.topic)
                .is_some_and(|v| crate::archive::between_versions(v, va, vb));
        if format_topic {
            format_changes.push(FormatChange {
                field: self.topic.clone(),
                kind: if self.in_a {
                    FormatKind::TopicOnlyInA
                } else {
                    FormatKind::TopicOnlyInB
                },
                since: crate::archive::topic_added_in(&self.topic).unwrap_or(0),
            });
        }
        let outcome = if !self.in_a && !self.in_b {
            Outcome::Absent
        } else if self.messages_over > 0
            || (!format_topic
                && (self.only_in_a.messages > 0
                    || self.only_in_b.messages > 0
                    || self.in_a != self.in_b))
        {
            Outcome::Different
        } else if self.max_abs.is_some() {
            Outcome::Equal
        } else {
            Outcome::Identical
        };
        let worst = if self.tolerance.is_exact() {
            self.fields
                .iter()
                .filter_map(|f| {
                    let m = f.max_abs.as_ref()?;
                    Some(Extreme {
                        measure: Measure::PeakScaled,
                        value: m.value / f.peak,
                        peak: Some(f.peak),
                        ..m.clone()
                    })
                })
                .fold(None, larger)
        } else {
            self.fields
                .iter()
                .filter_map(|f| f.max_excess.clone())
                .fold(None, larger)
        };
        TopicDiff {
            topic: self.topic,
            in_a: self.in_a,
            in_b: self.in_b,
            tolerance: self.tolerance,
            compared: self.compared,
            only_in_a: self.only_in_a,
            only_in_b: self.only_in_b,
            messages_over: self.messages_over,
            values_compared: self.values_compared,
            values_over: self.values_over,
            max_abs: self.max_abs,
            worst,
            first_over: self.first_over,
            shape_changes,
            value_changes,
            fields_only_in_a: self.only_fields_a.into_iter().collect(),
            fields_only_in_b: self.only_fields_b.into_iter().collect(),
            format_changes,
            outcome,
        }
    }
}

/// One field of a topic over the run.
struct FieldStats {
    /// max(|a|, |b|) over every value compared one by one.
    peak: f64,
    max_abs: Option<Extreme>,
    max_excess: Option<Extreme>,
}

/// The larger of two extremes (the earlier on a tie).
fn larger(best: Option<Extreme>, e: Extreme) -> Option<Extreme> {
    match best {
        Some(b) if b.value >= e.value => Some(b),
        _ => Some(e),
    }
}

/// Walks two JSON values of one message pair side by side.
struct Walker<'s, 'v> {
    state: &'s mut TopicState,
    t: f64,
    segs: Vec<Seg<'v>>,
    /// The current field's id in `state.fields` (reset at every key).
    field: Option<usize>,
    /// Something in this message differs beyond the tolerance.
    over: bool,
}

impl<'v> Walker<'_, 'v> {
    fn path(&self) -> String {
        format_path(&self.state.topic, &self.segs)
    }

    fn mark(&mut self, kind: DiffKind, a: impl FnOnce() -> Value, b: impl FnOnce() -> Value) {
        self.over = true;
        if self.state.first_over.is_none() {
            self.state.first_over = Some(Location {
                t: self.t,
                field: self.path(),
                position: None,
                unit: None,
                entry: None,
                kind,
                a: a(),
                b: b(),
            });
        }
    }

    fn walk(&mut self, a: &'v Value, b: &'v Value) {
        match (a, b) {
            (Value::Number(x), Value::Number(y)) => {
                // Every JSON number of these archives is an f64 (integers
                // are small counts and indices).
                let (x, y) = (
                    x.as_f64().unwrap_or(f64::NAN),
                    y.as_f64().unwrap_or(f64::NAN),
                );
                self.number(x, y);
            }
            (Value::Array(x), Value::Array(y)) => {
                if x.len() != y.len() {
                    let grown = match self.segs.as_slice() {
                        [Seg::Key(k)] => self.format_field(k, FormatKind::Length),
                        _ => false,
                    };
                    if !grown {
                        self.shape(x.len(), y.len());
                        return;
                    }
                    // Compared as far as both go.
                }
                for (i, (p, q)) in x.iter().zip(y).enumerate() {
                    self.segs.push(Seg::Index(i));
                    self.walk(p, q);
                    self.segs.pop();
                }
            }
            (Value::Object(x), Value::Object(y)) => self.object(x.iter(), y.iter(), x, y),
            _ if a == b => {}
            _ => self.change(a, b),
        }
    }

    /// Compare the entries `xs` of object `x` with `ys` of `y`.
    fn object(
        &mut self,
        xs: impl Iterator<Item = (&'v String, &'v Value)>,
        ys: impl Iterator<Item = (&'v String, &'v Value)>,
        x: &'v serde_json::Map<String, Value>,
        y: &'v serde_json::Map<String, Value>,
    ) {
        let top = self.segs.is_empty();
        for (k, p) in xs {
            self.segs.push(Seg::Key(k));
            self.field = None;
            match y.get(k) {
                Some(_) if top && self.stated_version(k) => {}
                Some(q) => self.walk(p, q),
                None if top && self.format_field(k, FormatKind::OnlyInA) => {}
                None => self.only_field(true, p),
            }
            self.segs.pop();
            self.field = None;
        }
        for (k, q) in ys {
            if !x.contains_key(k) {
                self.segs.push(Seg::Key(k));
                self.field = None;
                if !(top && self.format_field(k, FormatKind::OnlyInB)) {
                    self.only_field(false, q);
                }
                self.segs.pop();
            }
        }
    }

    /// Record a top-level field one file has and the other does not as a
    /// format change, if the versions between the files explain it.
    fn format_field(&mut self, key: &str, kind: FormatKind) -> bool {
        let (va, vb) = self.state.versions;
        let since = match kind {
            FormatKind::Length => crate::archive::field_grown_in(&self.state.topic, key),
            _ => crate::archive::field_added_in(&self.state.topic, key),
        };
        let Some(since) = since.filter(|&v| crate::archive::between_versions(v, va, vb)) else {
            return false;
        };
        // The field must be missing from the older file, not the newer.
        let in_older = match kind {
            FormatKind::OnlyInA => va > vb,
            FormatKind::OnlyInB => vb > va,
            _ => true,
        };
        if !in_older {
            return false;
        }
        self.record_format(kind, since);
        true
    }

    fn record_format(&mut self, kind: FormatKind, since: u32) {
        let field = self.path();
        if self.state.format.len() < KEEP {
            self.state
                .format
                .entry(field.clone())
                .or_insert(FormatChange { field, kind, since });
        }
    }

    /// /mesh's own `format_version`, which differs with the files' versions.
    fn stated_version(&mut self, key: &str) -> bool {
        let (va, vb) = self.state.versions;
        if self.state.topic == "/mesh" && key == "format_version" && va != vb {
            self.record_format(FormatKind::Version, va.max(vb));
            true
        } else {
            false
        }
    }

    /// The id of the field being walked: the path without its trailing
    /// array indices (one lookup per key, not per array element).
    fn field_id(&mut self) -> usize {
        if let Some(id) = self.field {
            return id;
        }
        let keep = self.segs.len()
            - self
                .segs
                .iter()
                .rev()
                .take_while(|s| matches!(s, Seg::Index(_)))
                .count();
        let key = format_path(&self.state.topic, &self.segs[..keep]);
        let s = &mut *self.state;
        let id = *s.field_ids.entry(key).or_insert_with(|| {
            s.fields.push(FieldStats {
                peak: 0.0,
                max_abs: None,
                max_excess: None,
            });
            s.fields.len() - 1
        });
        self.field = Some(id);
        id
    }

    fn number(&mut self, a: f64, b: f64) {
        let id = self.field_id();
        let s = &mut *self.state;
        s.values_compared += 1;
        let f = &mut s.fields[id];
        f.peak = f.peak.max(a.abs()).max(b.abs());
        if a == b {
            return;
        }
        let d = (a - b).abs();
        let tol = s.tolerance;
        let (segs, t) = (&self.segs, self.t);
        let extreme = |topic: &str, measure, value| Extreme {
            measure,
            value,
            field: format_path(topic, segs),
            position: None,
            unit: None,
            entry: None,
            t,
            a,
            b,
            peak: None,
        };
        if s.max_abs.as_ref().is_none_or(|m| d > m.value) {
            s.max_abs = Some(extreme(&s.topic, Measure::Absolute, d));
        }
        let f = &mut s.fields[id];
        if f.max_abs.as_ref().is_none_or(|m| d > m.value) {
            f.max_abs = Some(extreme(&s.topic, Measure::Absolute, d));
        }
        if !tol.is_exact() {
            let allowed = tol.atol + tol.rtol * b.abs();
            let excess = if allowed > 0.0 {
                d / allowed
            } else {
                f64::INFINITY
            };
            if f.max_excess.as_ref().is_none_or(|m| excess > m.value) {
                f.max_excess = Some(extreme(&s.topic, Measure::Excess, excess));
            }
        }
        if tol.exceeded(a, b) {
            s.values_over += 1;
            self.mark(DiffKind::Value, || num(a), || num(b));
        }
    }

    fn shape(&mut self, a: usize, b: usize) {
        let field = self.path();
        let t = self.t;
        let shapes = &mut self.state.shapes;
        let key = (field, a, b);
        if let Some(e) = shapes.get_mut(&key) {
            e.0 += 1;
        } else if shapes.len() < KEEP {
            shapes.insert(key, (1, t));
        }
        self.mark(DiffKind::Shape, || a.into(), || b.into());
    }

    fn change(&mut self, a: &Value, b: &Value) {
        let field = self.path();
        let t = self.t;
        let changes = &mut self.state.changes;
        if let Some(e) = changes.get_mut(&field) {
            e.messages += 1;
        } else if changes.len() < KEEP {
            changes.insert(
                field.clone(),
                ValueChange {
                    field,
                    messages: 1,
                    first: t,
                    a: a.clone(),
                    b: b.clone(),
                },
            );
        }
        self.mark(DiffKind::Change, || a.clone(), || b.clone());
    }

    fn only_field(&mut self, in_a: bool, v: &Value) {
        let field = self.path();
        let set = if in_a {
            &mut self.state.only_fields_a
        } else {
            &mut self.state.only_fields_b
        };
        if set.len() < KEEP {
            set.insert(field);
        }
        let (a, b) = if in_a {
            (v.clone(), Value::Null)
        } else {
            (Value::Null, v.clone())
        };
        let kind = if in_a {
            DiffKind::OnlyInA
        } else {
            DiffKind::OnlyInB
        };
        self.mark(kind, || a, || b);
    }
}

fn num(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

/// Compare two opened files: their run facts, then their message streams.
fn compare<R: Read, S: Read>(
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

/// The worst difference over all topics (see [`DiffReport::worst`]): a
/// topic compared exactly ranks above one with a tolerance, since any
/// difference on it is beyond its tolerance; when some topic is over its
/// tolerance, only values over it are candidates.
fn worst_of(topics: &[TopicDiff]) -> Option<Extreme> {
    let any_over = topics.iter().any(|t| t.values_over > 0);
    topics
        .iter()
        .filter_map(|t| t.worst.as_ref())
        .filter(|e| !any_over || e.measure == Measure::PeakScaled || e.value > 1.0)
        .fold(None::<&Extreme>, |best, e| {
            let exact = |e: &Extreme| e.measure == Measure::PeakScaled;
            match best {
                Some(b) if (exact(b), b.value) >= (exact(e), e.value) => Some(b),
                _ => Some(e),
            }
        })
        .cloned()
}

/// What the entry of a /summary list holding `field` is: the headline
/// series of `/summary.peaks[i]` (HISTORY_COLUMNS after `t` and
/// `x_contact`, the order every format version writes, later versions
/// appending), or the beam, quantity and kind of `/summary.design_extremes[i]`
/// (floating then landing, each quantity's max then min).
fn summary_entry(field: &str) -> Option<String> {
    let index = |rest: &str| -> Option<usize> { rest[..rest.find(']')?].parse().ok() };
    if let Some(rest) = field.strip_prefix("/summary.peaks[") {
        let i = index(rest)?;
        return crate::observe::HISTORY_COLUMNS
            .get(2 + i)
            .map(|s| s.to_string());
    }
    // Every archived step fills all of them (both beams have positions).
    use crate::design::{EXTREME_BEAMS, EXTREME_KINDS, QUANTITIES};
    let i = index(field.strip_prefix("/summary.design_extremes[")?)?;
    let per_beam = QUANTITIES.len() * EXTREME_KINDS.len();
    let beam = EXTREME_BEAMS.get(i / per_beam)?;
    let quantity = QUANTITIES[(i % per_beam) / EXTREME_KINDS.len()].0;
    let kind = EXTREME_KINDS[i % EXTREME_KINDS.len()];
    Some(format!("{beam} {quantity} {kind}"))
}

/// Coordinates of the values of the beam and free-surface arrays, from
/// `/mesh`: element centres of the interface (the order of `/pressure`
/// and the floating beam's centre arrays) and of the free surface (the
/// order of `/free_surface`), and the output points of both beams.
struct Positions {
    interface: Vec<f64>,
    free_surface: Vec<f64>,
    floating_points: Vec<f64>,
    landing_points: Vec<f64>,
    /// Gear unit names, /mesh `gear_units` order (format 2 on).
    units: Vec<String>,
}

impl Positions {
    fn from_mesh(mesh: &Value) -> Positions {
        let numbers = |k: &str| -> Vec<f64> {
            mesh[k]
                .as_array()
                .map(|a| a.iter().map(|v| v.as_f64().unwrap_or(f64::NAN)).collect())
                .unwrap_or_default()
        };
        let (sx, ex) = (numbers("start_x"), numbers("end_x"));
        let centres = |k: &str| -> Vec<f64> {
            mesh[k]
                .as_array()
                .map(|a| {
                    a.iter()
                        .map(|i| {
                            let i = i.as_u64().unwrap_or(u64::MAX) as usize;
                            match (sx.get(i), ex.get(i)) {
                                (Some(a), Some(b)) => 0.5 * (a + b),
                                _ => f64::NAN,
                            }
                        })
                        .collect()
                })
                .unwrap_or_default()
        };
        Positions {
            interface: centres("interface"),
            free_surface: centres("free_surface"),
            floating_points: numbers("floating_points"),
            landing_points: numbers("landing_points"),
            units: mesh["gear_units"]
                .as_array()
                .map(|a| {
                    a.iter()
                        .map(|u| u["name"].as_str().unwrap_or("?").to_string())
                        .collect()
                })
                .unwrap_or_default(),
        }
    }

    /// The gear unit the value at `field` belongs to, by name: the `i`-th
    /// of a per-unit array of /gear (`/gear.unit_force[1]`) or of a list
    /// of units (`/summary.gear_units[1].peak_force`,
    /// `/summary.gear_unit_envelopes[1].moment.max`, `/mesh.gear_units[1]…`).
    fn unit_of(&self, field: &str) -> Option<String> {
        let index = |rest: &str| -> Option<usize> {
            let rest = rest.strip_prefix('[')?;
            rest[..rest.find(']')?].parse().ok()
        };
        let i = if let Some(rest) = field.strip_prefix("/gear.unit_") {
            let (_, idx) = rest.split_once('[')?;
            index(&format!("[{idx}"))?
        } else {
            [
                "/summary.gear_units",
                "/summary.gear_unit_envelopes",
                "/mesh.gear_units",
            ]
            .iter()
            .find_map(|p| index(field.strip_prefix(p)?))?
        };
        self.units.get(i).cloned()
    }

    /// The position of the value at `field`, e.g. `/pressure.total[12]`.
    fn of(&self, field: &str) -> Option<Position> {
        let (name, index) = field.strip_suffix(']')?.rsplit_once('[')?;
        let i: usize = index.parse().ok()?;
        let (axis, along) = match name {
            "/floating_beam.w_points" | "/floating_beam.w_dot_points" => {
                ("X", &self.floating_points)
            }
            "/floating_beam.w_ddot_points"
            | "/floating_beam.moment_points"
            | "/floating_beam.shear_points" => ("X", &self.floating_points),
            "/floating_beam.w_centres"
            | "/floating_beam.w_dot_centres"
            | "/floating_beam.w_ddot_centres"
            | "/floating_beam.moment_centres"
            | "/floating_beam.shear_centres"
            | "/pressure.hydrodynamic"
            | "/pressure.hydrostatic"
            | "/pressure.total" => ("X", &self.interface),
            "/free_surface.phi" | "/free_surface.phi_dot" | "/free_surface.eta" => {
                ("X", &self.free_surface)
            }
            "/landing_beam.w"
            | "/landing_beam.w_dot"
            | "/landing_beam.w_ddot"
            | "/landing_beam.moment"
            | "/landing_beam.shear" => ("x", &self.landing_points),
            // /summary's design envelopes (format 2 on): per output position,
            // e.g. `/summary.design_envelope.floating_centres.moment.max[3]`.
            _ => match name
                .strip_prefix("/summary.design_envelope.")
                .and_then(|r| r.split_once('.'))
            {
                Some(("floating_points", _)) => ("X", &self.floating_points),
                Some(("floating_centres", _)) => ("X", &self.interface),
                Some(("landing_points", _)) => ("x", &self.landing_points),
                _ => return None,
            },
        };
        let m = *along.get(i)?;
        m.is_finite().then_some(Position { axis, m })
    }
}

/// Above this many bytes of differing messages at one time, the two sides
/// are parsed in parallel (below it, handing work to another thread costs
/// more than it saves).
const PARALLEL_PARSE: usize = 64 << 10;

/// Compare the message pairs `(i, j)` of `ga[i]` and `gb[j]` at log time
/// `t`: pairs with the same text are equal as a whole; the others are
/// parsed (each side on its own thread when large) and walked.
#[allow(clippy::too_many_arguments)]
fn compare_pairs(
    t: u64,
    ga: &[ArchivedMessage],
    gb: &[ArchivedMessage],
    pairs: &[(usize, usize)],
    states: &mut BTreeMap<String, TopicState>,
    paths: (&Path, &Path),
    topics: (&BTreeSet<&str>, &BTreeSet<&str>),
    options: &DiffOptions,
) -> Result<(), ArchiveError> {
    let mut differing: Vec<(usize, usize)> = Vec::with_capacity(pairs.len());
    let mut bytes = 0;
    for &(i, j) in pairs {
        if ga[i].data == gb[j].data {
            state_of(states, &ga[i].topic, topics.0, topics.1, options).compared += 1;
        } else {
            bytes += ga[i].data.len() + gb[j].data.len();
            differing.push((i, j));
        }
    }
    if differing.is_empty() {
        return Ok(());
    }
    let parse = |g: &[ArchivedMessage], pick: fn(&(usize, usize)) -> usize, path: &Path| {
        differing
            .iter()
            .map(|k| {
                let m = &g[pick(k)];
                serde_json::from_slice::<Value>(&m.data).map_err(|e| {
                    ArchiveError::Corrupt(
                        path.to_path_buf(),
                        format!("{} at t = {} s: not JSON ({e})", m.topic, secs(m.log_time)),
                    )
                })
            })
            .collect::<Result<Vec<Value>, ArchiveError>>()
    };
    let side_a = || parse(ga, |k| k.0, paths.0);
    let side_b = || parse(gb, |k| k.1, paths.1);
    let (va, vb) = if bytes > PARALLEL_PARSE {
        rayon::join(side_a, side_b)
    } else {
        (side_a(), side_b())
    };
    let (va, vb) = (va?, vb?);
    for (k, &(i, _)) in differing.iter().enumerate() {
        state_of(states, &ga[i].topic, topics.0, topics.1, options).compare(t, &va[k], &vb[k]);
    }
    Ok(())
}

/// The state of `topic`, created for a topic the channel list did not name.
fn state_of<'m>(
    states: &'m mut BTreeMap<String, TopicState>,
    topic: &str,
    in_a: &BTreeSet<&str>,
    in_b: &BTreeSet<&str>,
    options: &DiffOptions,
) -> &'m mut TopicState {
    if !states.contains_key(topic) {
        // Every state holds the files' versions.
        let versions = states.values().next().map_or((0, 0), |s| s.versions);
        states.insert(
            topic.to_string(),
            TopicState::new(
                topic,
                in_a.contains(topic),
                in_b.contains(topic),
                options.tolerance_for(topic),
                versions,
            ),
        );
    }
    states.get_mut(topic).expect("just inserted")
}

/// Times as the report prints them: to the decimals of the finer Δt of
/// the two files (`0.250`, as `info` and the CSV print them), from the
/// integer nanoseconds of the log times; shortest form where no Δt is
/// known.
#[derive(Clone, Copy)]
struct TimeFormat(Option<usize>);

impl TimeFormat {
    fn of(r: &DiffReport) -> TimeFormat {
        let d = |dt: f64| (dt.is_finite() && dt > 0.0).then(|| crate::observe::step_decimals(dt));
        TimeFormat(match (d(r.a.dt), d(r.b.dt)) {
            (Some(x), Some(y)) => Some(x.max(y)),
            (x, y) => x.or(y),
        })
    }

    fn t(self, t: f64) -> String {
        match self.0 {
            Some(d) if t.is_finite() => format!("{t:.d$}"),
            _ => t.to_string(),
        }
    }
}

fn plural(n: u64, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

fn verdict(r: &DiffReport) -> String {
    let tf = TimeFormat::of(r);
    let compared: u64 = r.topics.iter().map(|t| t.compared).sum();
    let topics = r
        .topics
        .iter()
        .filter(|t| t.outcome != Outcome::Absent)
        .count() as u64;
    let mut context: Vec<String> = Vec::new();
    if !r.config.is_empty() {
        context.push(format!(
            "the configs differ in {}",
            plural(r.config.len() as u64, "key", "keys")
        ));
    }
    if !r.build.is_empty() {
        context.push("the builds differ".into());
    }
    if r.a.format_version != r.b.format_version {
        context.push(format!(
            "format versions {} and {}: {} not compared",
            r.a.format_version,
            r.b.format_version,
            plural(
                r.format_changes.len() as u64,
                "format change",
                "format changes"
            )
        ));
    }
    let builds = if context.is_empty() {
        String::new()
    } else {
        format!(" ({})", context.join("; "))
    };
    match r.outcome {
        Outcome::Identical | Outcome::Absent if compared == 0 => {
            let absent: Vec<&str> = r
                .topics
                .iter()
                .filter(|t| t.outcome == Outcome::Absent)
                .map(|t| t.topic.as_str())
                .collect();
            let mut s = String::from("nothing compared: no message on a selected topic");
            if !absent.is_empty() {
                let _ = write!(s, " ({} in neither file)", absent.join(", "));
            }
            s + &builds
        }
        Outcome::Identical | Outcome::Absent => format!(
            "identical: {} on {} compared, every value equal{builds}",
            plural(compared, "message", "messages"),
            plural(topics, "topic", "topics"),
        ),
        Outcome::Equal => {
            let mut s = format!(
                "equal within tolerance: {} on {} compared",
                plural(compared, "message", "messages"),
                plural(topics, "topic", "topics"),
            );
            if let Some(w) = &r.worst {
                let _ = write!(s, "; largest {}", describe(w, tf));
            }
            s + &builds
        }
        Outcome::Different => {
            let mut why: Vec<String> = Vec::new();
            let over: Vec<&TopicDiff> = r.topics.iter().filter(|t| t.messages_over > 0).collect();
            if !over.is_empty() {
                let mut s = format!(
                    "{} over tolerance",
                    plural(over.len() as u64, "topic", "topics")
                );
                if let Some(l) = &r.first_over {
                    let _ = write!(
                        s,
                        ", first at t = {} s: {}",
                        tf.t(l.t),
                        place(&l.field, l.position, l.unit.as_deref(), l.entry.as_deref())
                    );
                }
                why.push(s);
            }
            if let Some(w) = r.worst.as_ref().filter(|_| !over.is_empty()) {
                why.push(format!("worst {}", describe(w, tf)));
            }
            let shapes: Vec<&str> = r
                .topics
                .iter()
                .filter(|t| !t.shape_changes.is_empty())
                .map(|t| t.topic.as_str())
                .collect();
            if !shapes.is_empty() {
                why.push(format!("shapes differ on {}", shapes.join(", ")));
            }
            let one_sided: Vec<String> = r
                .topics
                .iter()
                .filter(|t| t.in_a != t.in_b && !t.format_topic())
                .map(|t| format!("{} only in {}", t.topic, if t.in_a { "A" } else { "B" }))
                .collect();
            why.extend(one_sided);
            let only_a: u64 = r
                .topics
                .iter()
                .filter(|t| t.in_a == t.in_b)
                .map(|t| t.only_in_a.messages)
                .sum();
            let only_b: u64 = r
                .topics
                .iter()
                .filter(|t| t.in_a == t.in_b)
                .map(|t| t.only_in_b.messages)
                .sum();
            if only_a + only_b > 0 {
                why.push(format!(
                    "{} only in A, {} only in B",
                    plural(only_a, "message", "messages"),
                    only_b
                ));
            }
            for (side, name) in [(&r.a, "A"), (&r.b, "B")] {
                if let Some(end) = side.end.as_deref().filter(|e| *e != "completed") {
                    why.push(format!("{name} {end}"));
                }
            }
            format!("different: {}{builds}", why.join("; "))
        }
    }
}

fn fmt_rel(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.3e}")
    } else {
        "inf".into()
    }
}

/// An extreme in words: where, by how much and under which measure.
fn describe(e: &Extreme, tf: TimeFormat) -> String {
    let d = (e.a - e.b).abs();
    let how = match e.measure {
        Measure::Absolute => String::new(),
        Measure::Excess => format!(", {} × its tolerance", fmt_rel(e.value)),
        Measure::PeakScaled => format!(
            ", {} of the field's peak {:.4e} (exact comparison: ranked by |a − b| / peak)",
            fmt_rel(e.value),
            e.peak.unwrap_or(f64::NAN)
        ),
    };
    format!(
        "{} at t = {} s: |a − b| = {d:.3e}{how} (A {:?}, B {:?})",
        e.place(),
        tf.t(e.t),
        e.a,
        e.b
    )
}

fn short(commit: &str) -> &str {
    commit.get(..12).unwrap_or(commit)
}

fn show(v: &Option<Value>) -> String {
    match v {
        None => "(absent)".into(),
        Some(v) => v.to_string(),
    }
}

fn show_str(v: &Option<String>) -> &str {
    v.as_deref().unwrap_or("(absent)")
}

impl fmt::Display for DiffReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (name, s) in [("A", &self.a), ("B", &self.b)] {
            write!(
                f,
                "{name}         {}: landing-fsi {} at {}{}, Δt = {} s",
                s.path.display(),
                s.version,
                short(&s.commit),
                if s.dirty { " (dirty)" } else { "" },
                s.dt
            )?;
            match (&s.end, s.steps_done, s.steps_planned) {
                (Some(end), Some(done), Some(planned)) => {
                    write!(f, ", {end} after {done} of {planned} steps")?
                }
                _ => write!(f, ", no /summary")?,
            }
            if !s.config_hash_matches {
                write!(f, "; its config.json DOES NOT match its config_sha256")?;
            }
            writeln!(f)?;
        }
        if self.build.is_empty() {
            writeln!(f, "build     same")?;
        } else {
            writeln!(
                f,
                "build     {}",
                plural(self.build.len() as u64, "entry differs", "entries differ")
            )?;
            for c in &self.build {
                writeln!(
                    f,
                    "          {}: A {}, B {}",
                    c.key,
                    show_str(&c.a),
                    show_str(&c.b)
                )?;
            }
        }
        if self.config.is_empty() {
            writeln!(f, "config    same")?;
        } else {
            writeln!(
                f,
                "config    {}",
                plural(self.config.len() as u64, "key differs", "keys differ")
            )?;
            for c in &self.config {
                writeln!(f, "          {}: A {}, B {}", c.key, show(&c.a), show(&c.b))?;
            }
        }
        for c in &self.metadata {
            writeln!(
                f,
                "metadata  {}: A {}, B {}",
                c.key,
                show_str(&c.a),
                show_str(&c.b)
            )?;
        }
        if self.a.format_version != self.b.format_version {
            writeln!(
                f,
                "format    A version {}, B version {}: {} (not compared, not differences)",
                self.a.format_version,
                self.b.format_version,
                plural(
                    self.format_changes.len() as u64,
                    "change of the format",
                    "changes of the format"
                )
            )?;
            for c in &self.format_changes {
                let what = match c.kind {
                    FormatKind::OnlyInA => "field only in A",
                    FormatKind::OnlyInB => "field only in B",
                    FormatKind::Length => "length changed (compared as far as both go)",
                    FormatKind::Version => "the stated format version",
                    FormatKind::TopicOnlyInA => "topic only in A",
                    FormatKind::TopicOnlyInB => "topic only in B",
                };
                writeln!(f, "          {}: {what}, version {}", c.field, c.since)?;
            }
        }
        write!(f, "tolerance {}", self.tolerance)?;
        if self.tolerance.is_exact() {
            write!(f, " (rtol 0, atol 0)")?;
        }
        for (t, tol) in &self.topic_tolerances {
            write!(f, "; {t}: {tol}")?;
        }
        writeln!(f)?;
        let t = &self.times;
        write!(f, "times     ")?;
        if t.dt_differs {
            write!(
                f,
                "Δt differs (A {} s, B {} s): compared at the common log times; ",
                self.a.dt, self.b.dt
            )?;
        }
        write!(f, "{} common log times compared", t.common)?;
        let tf = TimeFormat::of(self);
        if let (Some(x), Some(y)) = (t.first_common, t.last_common) {
            write!(f, " (t = {} … {} s)", tf.t(x), tf.t(y))?;
        }
        writeln!(f, "; {} only in A, {} only in B", t.only_in_a, t.only_in_b)?;
        for td in &self.topics {
            write_topic(f, td, tf)?;
        }
        writeln!(f, "verdict   {}", self.verdict)
    }
}

fn write_topic(f: &mut fmt::Formatter<'_>, t: &TopicDiff, tf: TimeFormat) -> fmt::Result {
    write!(f, "{:<16}", t.topic)?;
    if t.format_topic() && t.messages_over == 0 {
        return writeln!(
            f,
            " only in {}: a topic of its format version (not compared)",
            if t.in_a { "A" } else { "B" }
        );
    }
    match (t.in_a, t.in_b) {
        (false, false) => return writeln!(f, " in neither file"),
        (true, false) => write!(f, " only in A;")?,
        (false, true) => write!(f, " only in B;")?,
        _ => {}
    }
    write!(f, " {} compared", t.compared)?;
    for (name, s) in [("A", &t.only_in_a), ("B", &t.only_in_b)] {
        if s.messages > 0 {
            write!(f, ", {} only in {name}", s.messages)?;
            if let (Some(x), Some(y)) = (s.first, s.last) {
                write!(f, " (t = {} … {} s)", tf.t(x), tf.t(y))?;
            }
        }
    }
    match t.outcome {
        Outcome::Identical => return writeln!(f, ": identical"),
        Outcome::Equal => writeln!(f, ": equal within tolerance ({})", t.tolerance)?,
        _ if t.messages_over > 0 => writeln!(
            f,
            ": {} of {} over tolerance ({}; {})",
            t.messages_over,
            t.compared,
            t.tolerance,
            plural(t.values_over, "value", "values")
        )?,
        _ => writeln!(f)?,
    }
    if let Some(e) = &t.max_abs {
        writeln!(f, "    max abs  {}", describe(e, tf))?;
    }
    if let Some(e) = &t.worst {
        let name = if e.value > 1.0 || e.measure == Measure::PeakScaled {
            "worst  "
        } else {
            "largest"
        };
        writeln!(f, "    {name}  {}", describe(e, tf))?;
    }
    if let Some(l) = &t.first_over {
        let what = match l.kind {
            DiffKind::Value => "",
            DiffKind::Shape => "shape, ",
            DiffKind::Change => "value change, ",
            DiffKind::OnlyInA => "field only in A, ",
            DiffKind::OnlyInB => "field only in B, ",
        };
        writeln!(
            f,
            "    first over tolerance at t = {} s: {} ({what}A {}, B {})",
            tf.t(l.t),
            place(&l.field, l.position, l.unit.as_deref(), l.entry.as_deref()),
            l.a,
            l.b
        )?;
    }
    for s in &t.shape_changes {
        writeln!(
            f,
            "    shape    {}: {} values in A, {} in B ({} from t = {} s); not compared element by element",
            s.field,
            s.a,
            s.b,
            plural(s.messages, "message", "messages"),
            tf.t(s.first)
        )?;
    }
    for c in &t.value_changes {
        writeln!(
            f,
            "    changed  {}: A {}, B {} (t = {} s; {})",
            c.field,
            c.a,
            c.b,
            tf.t(c.first),
            plural(c.messages, "message", "messages")
        )?;
    }
    if !t.fields_only_in_a.is_empty() {
        writeln!(f, "    fields only in A: {}", t.fields_only_in_a.join(", "))?;
    }
    if !t.fields_only_in_b.is_empty() {
        writeln!(f, "    fields only in B: {}", t.fields_only_in_b.join(", "))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// One /gear message pair per (spring, damper) values.
    fn gear(state: &mut TopicState, step: u64, a: (f64, f64), b: (f64, f64)) {
        let m = |(spring, damper): (f64, f64)| json!({"t": 0.0, "step": step, "spring": spring, "damper": damper});
        state.compare(step * 5_000_000, &m(a), &m(b));
    }

    /// Exact comparison. The damper's force passes near zero at step 1,
    /// where A and B differ by 0.09 N (relative difference 1.5e4); the
    /// spring force differs by 100 N on 1e5 N (relative 1e-3). Over the run
    /// the damper peaks at 5 kN, so scaled by the peak the spring's
    /// difference is the larger (1e-3 against 1.8e-5): it is the worst.
    #[test]
    fn exact_ranking_scales_by_the_fields_peak() {
        let mut s = TopicState::new("/gear", true, true, Tolerance::default(), (3, 3));
        gear(&mut s, 1, (1.0e5 + 100.0, -0.0897), (1.0e5, -5.9e-6));
        gear(&mut s, 2, (2.0e4, 5000.0), (2.0e4, 5000.0));
        let d = s.finish();
        let w = d.worst.expect("a worst");
        assert_eq!(w.measure, Measure::PeakScaled);
        assert_eq!(w.field, "/gear.spring");
        assert_eq!(w.peak, Some(1.0e5 + 100.0));
        assert!(
            (w.value - 100.0 / (1.0e5 + 100.0)).abs() < 1e-15,
            "{}",
            w.value
        );
        assert_eq!(d.max_abs.expect("max abs").field, "/gear.spring");
    }

    /// A planted difference on a large field only: it is the worst, and a
    /// near-zero field compared equal does not appear.
    #[test]
    fn a_difference_on_a_large_field_alone_is_the_worst() {
        let mut s = TopicState::new("/gear", true, true, Tolerance::default(), (3, 3));
        gear(&mut s, 1, (1.0e5 + 1.0, 1e-9), (1.0e5, 1e-9));
        let w = s.finish().worst.expect("a worst");
        assert_eq!(w.field, "/gear.spring");
    }

    /// With a tolerance (rtol 0.05, atol 10 N): 4.08 N against 0.084 N is
    /// within it (excess 0.40) and is never the worst; 6000 N on 1e5 N is
    /// over it (excess 6000 / 5010 = 1.198) and is.
    #[test]
    fn a_value_within_the_tolerance_is_never_the_worst() {
        let tol = Tolerance {
            rtol: 0.05,
            atol: 10.0,
        };
        let mut s = TopicState::new("/gear", true, true, tol, (3, 3));
        gear(&mut s, 1, (1.0e5, 4.08), (1.0e5, 0.084));
        gear(&mut s, 2, (1.06e5, 3.0), (1.0e5, 3.0));
        let d = s.finish();
        assert_eq!(d.values_over, 1);
        let w = d.worst.clone().expect("a worst");
        assert_eq!(w.measure, Measure::Excess);
        assert_eq!(w.field, "/gear.spring");
        assert!((w.value - 6000.0 / (10.0 + 0.05 * 1.0e5)).abs() < 1e-12);
        let report_worst = worst_of(&[d]).expect("over tolerance");
        assert_eq!(report_worst.field, "/gear.spring");

        // Only the near-zero value differs: within tolerance, named as the
        // largest (excess ≤ 1), and the topic is not over.
        let mut s = TopicState::new("/gear", true, true, tol, (3, 3));
        gear(&mut s, 1, (1.0e5, 4.08), (1.0e5, 0.084));
        let d = s.finish();
        assert_eq!(d.values_over, 0);
        let w = d.worst.clone().expect("largest");
        assert!(
            (w.value - 3.996 / (10.0 + 0.05 * 0.084)).abs() < 1e-12,
            "{}",
            w.value
        );
        assert!(w.value <= 1.0);
        assert!(describe(&w, TimeFormat(Some(3))).contains("× its tolerance"));
    }

    /// Two topics: one exact with a difference (beyond its tolerance
    /// whatever its size), one with a tolerance where a value is within it:
    /// the worst is on the exact topic.
    #[test]
    fn the_report_worst_is_over_its_tolerance() {
        let mut loose = TopicState::new(
            "/gear",
            true,
            true,
            Tolerance {
                rtol: 0.0,
                atol: 10.0,
            },
            (3, 3),
        );
        gear(&mut loose, 1, (1.0e5 + 9.0, 0.0), (1.0e5, 0.0));
        let mut exact = TopicState::new("/loads", true, true, Tolerance::default(), (3, 3));
        exact.compare(5_000_000, &json!({"fd": 1.0 + 1e-12}), &json!({"fd": 1.0}));
        let w = worst_of(&[loose.finish(), exact.finish()]).expect("worst");
        assert_eq!(w.field, "/loads.fd");
    }

    /// Positions from /mesh: interface and free-surface element centres,
    /// the beams' output points.
    #[test]
    fn positions_come_from_the_mesh() {
        let mesh = json!({
            "start_x": [-2.0, -1.0, 0.0, 1.0],
            "end_x": [-1.0, 0.0, 1.0, 2.0],
            "interface": [1, 2],
            "free_surface": [0, 3],
            "floating_points": [0.0, 0.25],
            "landing_points": [-0.5, 0.5],
        });
        let p = Positions::from_mesh(&mesh);
        let at = |f: &str| p.of(f).map(|p| (p.axis, p.m));
        assert_eq!(at("/pressure.total[1]"), Some(("X", 0.5)));
        assert_eq!(at("/floating_beam.w_centres[0]"), Some(("X", -0.5)));
        assert_eq!(at("/free_surface.eta[1]"), Some(("X", 1.5)));
        assert_eq!(at("/free_surface.phi[0]"), Some(("X", -1.5)));
        assert_eq!(at("/floating_beam.w_points[1]"), Some(("X", 0.25)));
        assert_eq!(at("/landing_beam.w_dot[0]"), Some(("x", -0.5)));
        assert_eq!(at("/modal.q[0]"), None);
        assert_eq!(at("/pressure.total[2]"), None);
        assert_eq!(
            place("/pressure.total[1]", p.of("/pressure.total[1]"), None, None),
            "/pressure.total[1] (X = 0.5 m)"
        );
        assert_eq!(at("/floating_beam.moment_points[1]"), Some(("X", 0.25)));
        assert_eq!(at("/floating_beam.shear_centres[1]"), Some(("X", 0.5)));
        assert_eq!(at("/landing_beam.moment[1]"), Some(("x", 0.5)));
        // /summary's design envelopes lie on the same positions.
        let env = |f: &str| at(&format!("/summary.design_envelope.{f}"));
        assert_eq!(env("floating_centres.moment.max[1]"), Some(("X", 0.5)));
        assert_eq!(
            env("floating_centres.acceleration.t_min[0]"),
            Some(("X", -0.5))
        );
        assert_eq!(env("floating_points.w.min[1]"), Some(("X", 0.25)));
        assert_eq!(env("floating_points.x[0]"), Some(("X", 0.0)));
        assert_eq!(env("landing_points.shear.t_max[0]"), Some(("x", -0.5)));
        assert_eq!(env("landing_points.moment.max[2]"), None);
        assert_eq!(at("/summary.peaks[1].value"), None);
    }

    /// Per-unit values are named by their unit, from /mesh's `gear_units`.
    #[test]
    fn unit_values_are_named_by_their_unit() {
        let p = Positions::from_mesh(&json!({
            "gear_units": [{"name": "main"}, {"name": "nose"}],
        }));
        let unit = |f: &str| p.unit_of(f);
        assert_eq!(unit("/gear.unit_force[1]").as_deref(), Some("nose"));
        assert_eq!(unit("/gear.unit_deck_moment[0]").as_deref(), Some("main"));
        assert_eq!(
            unit("/summary.gear_units[1].peak_force").as_deref(),
            Some("nose")
        );
        assert_eq!(
            unit("/summary.gear_unit_envelopes[0].moment.max").as_deref(),
            Some("main")
        );
        assert_eq!(
            unit("/mesh.gear_units[1].stiffness").as_deref(),
            Some("nose")
        );
        assert_eq!(unit("/gear.unit_force[2]"), None, "no third unit");
        assert_eq!(unit("/gear.force"), None);
        assert_eq!(unit("/pressure.total[1]"), None);
        assert_eq!(
            place("/gear.unit_force[1]", None, Some("nose"), None),
            "/gear.unit_force[1] (unit nose)"
        );
    }

    /// The entries of /summary's lists are named: a peak by its headline
    /// series, a design extreme by its beam, quantity and kind (against
    /// archived lists: `tests/diff.rs`).
    #[test]
    fn summary_list_entries_are_named() {
        assert_eq!(
            summary_entry("/summary.peaks[0].value").as_deref(),
            Some("floating_w_mid_over_d")
        );
        assert_eq!(
            summary_entry("/summary.peaks[1].t").as_deref(),
            Some("p_mid_over_p0")
        );
        assert_eq!(
            summary_entry("/summary.peaks[7].value").as_deref(),
            Some("landing_a_mid_over_g")
        );
        assert_eq!(summary_entry("/summary.peaks[8].value"), None);
        assert_eq!(summary_entry("/summary.gear_units[0].peak_force"), None);
        assert_eq!(summary_entry("/pressure.total[1]"), None);
        let names = [
            "floating w max",
            "floating w min",
            "floating moment max",
            "floating moment min",
            "floating shear max",
            "floating shear min",
            "floating acceleration max",
            "floating acceleration min",
            "landing w max",
            "landing w min",
            "landing moment max",
            "landing moment min",
            "landing shear max",
            "landing shear min",
            "landing acceleration max",
            "landing acceleration min",
        ];
        for (i, name) in names.iter().enumerate() {
            let field = format!("/summary.design_extremes[{i}].value");
            assert_eq!(summary_entry(&field).as_deref(), Some(*name));
        }
        assert_eq!(summary_entry("/summary.design_extremes[16].x"), None);
        assert_eq!(
            place(
                "/summary.peaks[1].value",
                None,
                None,
                summary_entry("/summary.peaks[1].value").as_deref()
            ),
            "/summary.peaks[1].value (p_mid_over_p0)"
        );
    }

    /// Archives of format versions 1 and 3: the fields version 2 and 3
    /// added, only in the newer file, are format changes, not differences;
    /// a field no version added, or one the older file has and the newer
    /// lacks, is a difference; /mesh's stated version is a format change;
    /// /summary's peaks, lengthened by version 2, are compared as far as
    /// both go.
    #[test]
    fn fields_a_format_version_added_are_format_changes() {
        let mut s = TopicState::new("/gear", true, true, Tolerance::default(), (1, 3));
        let old = json!({"t": 0.0, "step": 0, "force": -1.0});
        let new = json!({"t": 0.0, "step": 0, "force": -1.0, "unit_force": [-1.0],
                         "unit_deck_moment": [2.0]});
        s.compare(0, &old, &new);
        let d = s.finish();
        assert_eq!(d.outcome, Outcome::Identical, "{d:?}");
        assert!(d.fields_only_in_b.is_empty());
        let kinds: Vec<(&str, FormatKind, u32)> = d
            .format_changes
            .iter()
            .map(|c| (c.field.as_str(), c.kind, c.since))
            .collect();
        assert_eq!(
            kinds,
            [
                ("/gear.unit_deck_moment", FormatKind::OnlyInB, 3),
                ("/gear.unit_force", FormatKind::OnlyInB, 2)
            ]
        );
        // The same with the files the other way round.
        let mut s = TopicState::new("/gear", true, true, Tolerance::default(), (3, 1));
        s.compare(0, &new, &old);
        assert_eq!(s.finish().outcome, Outcome::Identical);
        // Between versions 2 and 3 only version 3's field is the format's.
        let mut s = TopicState::new("/gear", true, true, Tolerance::default(), (2, 3));
        s.compare(0, &old, &new);
        let d = s.finish();
        assert_eq!(d.outcome, Outcome::Different);
        assert_eq!(d.fields_only_in_b, ["/gear.unit_force"]);
        assert_eq!(d.format_changes.len(), 1);
        // A field the newer file lacks, or one no version added: differences.
        for (a, b) in [
            (new.clone(), old.clone()),
            (
                old.clone(),
                json!({"t": 0.0, "step": 0, "force": -1.0, "bogus": 1.0}),
            ),
        ] {
            let mut s = TopicState::new("/gear", true, true, Tolerance::default(), (1, 3));
            s.compare(0, &a, &b);
            assert_eq!(s.finish().outcome, Outcome::Different);
        }
        // The same files' version: every one-sided field is a difference.
        let mut s = TopicState::new("/gear", true, true, Tolerance::default(), (3, 3));
        s.compare(0, &old, &new);
        assert_eq!(s.finish().outcome, Outcome::Different);
        // /mesh's own format_version.
        let mut s = TopicState::new("/mesh", true, true, Tolerance::default(), (1, 3));
        s.compare(
            0,
            &json!({"format_version": 1}),
            &json!({"format_version": 3}),
        );
        let d = s.finish();
        assert_eq!(d.outcome, Outcome::Identical);
        assert_eq!(d.format_changes[0].kind, FormatKind::Version);
        // /summary's peaks: the common ones compared.
        let peaks = |v: f64, n: usize| json!({"peaks": (0..n).map(|i| json!({"series": i.to_string(), "value": v})).collect::<Vec<_>>()});
        for (va, outcome) in [(1.0, Outcome::Identical), (2.0, Outcome::Different)] {
            let mut s = TopicState::new("/summary", true, true, Tolerance::default(), (1, 2));
            s.compare(0, &peaks(va, 6), &peaks(1.0, 8));
            let d = s.finish();
            assert_eq!(d.outcome, outcome);
            assert_eq!(d.format_changes[0].kind, FormatKind::Length);
            assert!(d.shape_changes.is_empty());
        }
    }

    /// A topic a version added, only in the newer file: a format change.
    #[test]
    fn a_topic_a_version_added_is_a_format_change() {
        let events = |versions| {
            let mut s = TopicState::new("/events", false, true, Tolerance::default(), versions);
            s.only_in_b.add(0.5);
            s.finish()
        };
        let d = events((1, 2));
        assert_eq!(d.outcome, Outcome::Identical);
        assert!(d.format_topic());
        let d = events((2, 3));
        assert_eq!(d.outcome, Outcome::Different, "version 2 can have /events");
        assert!(!d.format_topic());
        assert_eq!(
            events((2, 1)).outcome,
            Outcome::Different,
            "only in the older file"
        );
    }
}
