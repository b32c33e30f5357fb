//! Comparing the messages of one topic value by value under its tolerance,
//! and keeping the worst.

use crate::archive::{ArchiveError, ArchivedMessage};
use crate::tools::diff::options::DiffOptions;
use crate::tools::diff::options::Tolerance;
use crate::tools::diff::report::DiffKind;
use crate::tools::diff::report::Extreme;
use crate::tools::diff::report::FormatChange;
use crate::tools::diff::report::FormatKind;
use crate::tools::diff::report::LeftOut;
use crate::tools::diff::report::Location;
use crate::tools::diff::report::Measure;
use crate::tools::diff::report::Outcome;
use crate::tools::diff::report::ShapeChange;
use crate::tools::diff::report::Span;
use crate::tools::diff::report::TopicDiff;
use crate::tools::diff::report::ValueChange;
use crate::tools::diff::walk::secs;
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::Path;

/// Distinct entries kept per topic for shape and value changes and fields
/// only on one side (a bound on the report, not on what is counted).
pub(super) const KEEP: usize = 100;

/// A field path as segments, formatted only when a difference is kept.
#[derive(Clone, Copy)]
pub(super) enum Seg<'v> {
    Key(&'v str),
    Index(usize),
}

pub(super) fn format_path(topic: &str, segs: &[Seg<'_>]) -> String {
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
pub(super) struct TopicState {
    pub(super) topic: String,
    pub(super) in_a: bool,
    pub(super) in_b: bool,
    pub(super) tolerance: Tolerance,
    pub(super) compared: u64,
    pub(super) only_in_a: Span,
    pub(super) only_in_b: Span,
    pub(super) left_out_by_a: Span,
    pub(super) left_out_by_b: Span,
    pub(super) not_compared: Option<LeftOut>,
    pub(super) messages_over: u64,
    pub(super) values_compared: u64,
    pub(super) values_over: u64,
    pub(super) max_abs: Option<Extreme>,
    /// Per field (a path without its trailing array indices, e.g.
    /// `/pressure.total`): peak and largest differences.
    pub(super) fields: Vec<FieldStats>,
    pub(super) field_ids: BTreeMap<String, usize>,
    /// The fields' peaks (largest |b| over the messages compared), from
    /// the first pass; empty without a tolerance on the peak.
    pub(super) ref_peaks: BTreeMap<String, f64>,
    pub(super) first_over: Option<Location>,
    pub(super) shapes: BTreeMap<(String, usize, usize), (u64, f64)>,
    pub(super) changes: BTreeMap<String, ValueChange>,
    pub(super) only_fields_a: BTreeSet<String>,
    pub(super) only_fields_b: BTreeSet<String>,
    /// The files' format versions (A, B).
    pub(super) versions: (u32, u32),
    pub(super) format: BTreeMap<String, FormatChange>,
}

impl TopicState {
    pub(super) fn new(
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
            left_out_by_a: Span::default(),
            left_out_by_b: Span::default(),
            not_compared: None,
            messages_over: 0,
            values_compared: 0,
            values_over: 0,
            max_abs: None,
            fields: Vec::new(),
            field_ids: BTreeMap::new(),
            ref_peaks: BTreeMap::new(),
            first_over: None,
            shapes: BTreeMap::new(),
            changes: BTreeMap::new(),
            only_fields_a: BTreeSet::new(),
            only_fields_b: BTreeSet::new(),
        }
    }

    /// Compare one pair of messages, parsed, at log time `t_ns`.
    pub(super) fn compare(&mut self, t_ns: u64, va: &Value, vb: &Value) {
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

    pub(super) fn finish(self) -> TopicDiff {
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
        } else if self.not_compared.is_some() && !format_topic {
            Outcome::NotCompared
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
            left_out_by_a: self.left_out_by_a,
            left_out_by_b: self.left_out_by_b,
            not_compared: self.not_compared,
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
pub(super) struct FieldStats {
    /// max(|a|, |b|) over every value compared one by one.
    pub(super) peak: f64,
    /// The largest |b| over the messages compared (the first pass's peak,
    /// 0 without a tolerance on it): what `peak_rtol` multiplies.
    pub(super) ref_peak: f64,
    pub(super) max_abs: Option<Extreme>,
    pub(super) max_excess: Option<Extreme>,
}

/// The larger of two extremes (the earlier on a tie).
pub(super) fn larger(best: Option<Extreme>, e: Extreme) -> Option<Extreme> {
    match best {
        Some(b) if b.value >= e.value => Some(b),
        _ => Some(e),
    }
}

/// Walks two JSON values of one message pair side by side.
pub(super) struct Walker<'s, 'v> {
    pub(super) state: &'s mut TopicState,
    pub(super) t: f64,
    pub(super) segs: Vec<Seg<'v>>,
    /// The current field's id in `state.fields` (reset at every key).
    pub(super) field: Option<usize>,
    /// Something in this message differs beyond the tolerance.
    pub(super) over: bool,
}

impl<'v> Walker<'_, 'v> {
    pub(super) fn path(&self) -> String {
        format_path(&self.state.topic, &self.segs)
    }

    pub(super) fn mark(
        &mut self,
        kind: DiffKind,
        a: impl FnOnce() -> Value,
        b: impl FnOnce() -> Value,
    ) {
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

    pub(super) fn walk(&mut self, a: &'v Value, b: &'v Value) {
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
    pub(super) fn object(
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
    pub(super) fn format_field(&mut self, key: &str, kind: FormatKind) -> bool {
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

    pub(super) fn record_format(&mut self, kind: FormatKind, since: u32) {
        let field = self.path();
        if self.state.format.len() < KEEP {
            self.state
                .format
                .entry(field.clone())
                .or_insert(FormatChange { field, kind, since });
        }
    }

    /// /mesh's own `format_version`, which differs with the files' versions.
    pub(super) fn stated_version(&mut self, key: &str) -> bool {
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
    pub(super) fn field_id(&mut self) -> usize {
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
        let ref_peak = s.ref_peaks.get(&key).copied().unwrap_or(0.0);
        let id = *s.field_ids.entry(key).or_insert_with(|| {
            s.fields.push(FieldStats {
                peak: 0.0,
                ref_peak,
                max_abs: None,
                max_excess: None,
            });
            s.fields.len() - 1
        });
        self.field = Some(id);
        id
    }

    pub(super) fn number(&mut self, a: f64, b: f64) {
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
        let allowed = tol.allowed(b, f.ref_peak);
        if !tol.is_exact() {
            let excess = if allowed > 0.0 {
                d / allowed
            } else {
                f64::INFINITY
            };
            if f.max_excess.as_ref().is_none_or(|m| excess > m.value) {
                f.max_excess = Some(Extreme {
                    peak: (tol.peak_rtol > 0.0).then_some(f.ref_peak),
                    ..extreme(&s.topic, Measure::Excess, excess)
                });
            }
        }
        if d > allowed {
            s.values_over += 1;
            self.mark(DiffKind::Value, || num(a), || num(b));
        }
    }

    pub(super) fn shape(&mut self, a: usize, b: usize) {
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

    pub(super) fn change(&mut self, a: &Value, b: &Value) {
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

    pub(super) fn only_field(&mut self, in_a: bool, v: &Value) {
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

pub(super) fn num(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

/// The worst difference over all topics (see [`DiffReport::worst`]): a
/// topic compared exactly ranks above one with a tolerance, since any
/// difference on it is beyond its tolerance; when some topic is over its
/// tolerance, only values over it are candidates.
pub(super) fn worst_of(topics: &[TopicDiff]) -> Option<Extreme> {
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

/// Above this many bytes of differing messages at one time, the two sides
/// are parsed in parallel (below it, handing work to another thread costs
/// more than it saves).
pub(super) const PARALLEL_PARSE: usize = 64 << 10;

/// Compare the message pairs `(i, j)` of `ga[i]` and `gb[j]` at log time
/// `t`: pairs with the same text are equal as a whole; the others are
/// parsed (each side on its own thread when large) and walked.
#[allow(clippy::too_many_arguments)]
pub(super) fn compare_pairs(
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
pub(super) fn state_of<'m>(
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
