//! The report of a comparison, as data: what differs, where, when and by
//! how much; `--json` serialises it as it stands.

use crate::tools::diff::options::Tolerance;
use serde::{Serialize, Serializer};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt;
use std::path::PathBuf;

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
    /// A topic in one file only because the other's archive options left
    /// it out (`--topics`, `--no-free-surface`): not compared, and not a
    /// difference (see [`TopicDiff::not_compared`]).
    NotCompared,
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
    /// Every how many steps it archived (metadata `every`; 1 if unstated).
    pub every: u64,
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
    pub(super) fn add(&mut self, t: f64) {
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
    /// The excess over the tolerance, |a − b| / (atol + rtol·|b| +
    /// peak_rtol·peak): above 1 the values differ beyond the tolerance, at
    /// or below 1 they do not.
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
pub(super) fn fmt_metres(m: f64) -> String {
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
    /// For [`Measure::PeakScaled`]: the field's peak max(|a|, |b|) over
    /// the messages compared value by value. For [`Measure::Excess`] under
    /// a tolerance on the peak (`peak_rtol` > 0): the field's peak, the
    /// largest |b| over the messages compared.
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
pub(super) fn place(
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

pub(super) fn finite_or_inf<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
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

/// Why a topic in one file only is not compared: the other file's archive
/// options (its metadata's `topics`) left it out.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct LeftOut {
    /// The file whose options left it out: `A` or `B`.
    pub side: String,
    /// Those options, as `run` takes them: `--no-free-surface`, or
    /// `--topics LIST` with the topics that file archived.
    pub options: String,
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
    /// The second file's messages the first file's archive options left
    /// out (a whole topic, [`TopicDiff::not_compared`], or the steps its
    /// `--every` skips): not compared, not differences, not in `only_in_b`.
    pub left_out_by_a: Span,
    /// The first file's messages the second file's options left out.
    pub left_out_by_b: Span,
    /// The topic is in one file only because the other's options left it
    /// out: not compared (outcome [`Outcome::NotCompared`]).
    pub not_compared: Option<LeftOut>,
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
    /// Distinct log times with messages only in the second file (not
    /// counting those in `left_out_by_a`).
    pub only_in_b: u64,
    /// Distinct log times with messages only in the second file that the
    /// first file's `--every` skips (its run reached them): not compared.
    pub left_out_by_a: u64,
    /// The same for the second file's `--every`.
    pub left_out_by_b: u64,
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
    /// Configuration keys whose values differ, between the configurations
    /// resolved by this build ([`crate::plan::resolve`]: a default written
    /// out by one build and left out by another is no difference), or as
    /// written when one does not parse with this build (`config_resolved`
    /// false, `config_note` says why).
    pub config: Vec<ConfigChange>,
    /// Whether `config` compares the resolved configurations.
    pub config_resolved: bool,
    /// Why the configurations are compared as written, if they are.
    pub config_note: Option<String>,
    /// Other metadata entries that differ (archive options, sizes).
    pub metadata: Vec<MetadataChange>,
    /// The default tolerance.
    pub tolerance: Tolerance,
    /// Per-topic overrides.
    pub topic_tolerances: BTreeMap<String, Tolerance>,
    /// Whether the `--roundoff` preset was asked for (peak_rtol 1e-9 on
    /// every topic, under what the explicit flags set).
    pub roundoff: bool,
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
