//! What to compare and how closely: tolerances, per topic, from the
//! command line.

use crate::archive::Topic;
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;

/// How far apart two numbers may be: `a` and `b` differ when
/// |a − b| > atol + rtol·|b| + peak_rtol·peak, where `peak` is the field's
/// peak, the largest |b| of that field over the messages compared (see
/// [`DiffOptions`]). The default (all zero) is exact equality.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Tolerance {
    /// Relative tolerance, on |b|.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Relative tolerance on the field's peak over the run.
    pub peak_rtol: f64,
}

/// `--roundoff`'s tolerance on every topic: 1e-9 of each field's peak.
/// The fast and the dense water operator, the same equations solved in
/// another order, agree to 1e-9 of each topic's peak (docs/model.md,
/// "Agreement with dense"); two builds of the same solver differ by less.
pub const ROUNDOFF_PEAK_RTOL: f64 = 1e-9;

impl Tolerance {
    /// The largest |a − b| allowed for a value `b` of a field whose peak
    /// is `peak`.
    pub fn allowed(&self, b: f64, peak: f64) -> f64 {
        self.atol + self.rtol * b.abs() + self.peak_rtol * peak
    }

    /// Whether `a` and `b`, of a field whose peak is `peak`, differ beyond
    /// this tolerance.
    pub fn exceeded(&self, a: f64, b: f64, peak: f64) -> bool {
        (a - b).abs() > self.allowed(b, peak)
    }

    /// Whether this is exact equality.
    pub fn is_exact(&self) -> bool {
        self.rtol == 0.0 && self.atol == 0.0 && self.peak_rtol == 0.0
    }
}

impl fmt::Display for Tolerance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_exact() {
            write!(f, "exact")
        } else if self.peak_rtol == 0.0 {
            write!(f, "rtol {:e}, atol {:e}", self.rtol, self.atol)
        } else if self.rtol == 0.0 && self.atol == 0.0 {
            write!(f, "peak_rtol {:e}", self.peak_rtol)
        } else {
            write!(
                f,
                "rtol {:e}, atol {:e}, peak_rtol {:e}",
                self.rtol, self.atol, self.peak_rtol
            )
        }
    }
}

/// What to compare, and how closely.
///
/// A field, for the peak of [`Tolerance::peak_rtol`], is a field path
/// without its trailing array indices: `/pressure.total` (every element of
/// the array, in every message), `/gear.unit_force` (every unit), `/gear.spring`,
/// `/summary.design_envelope.floating_centres.moment.max`; an index inside
/// the path stays, so `/summary.peaks[1].value` is a field of its own.
/// Its peak is the largest |b| of that field over the messages compared
/// (the pairs at a common log time, and the two /summary messages), found
/// by a first pass over both files before the comparison.
#[derive(Debug, Clone, Default)]
pub struct DiffOptions {
    /// The tolerance of every topic without an override.
    pub tolerance: Tolerance,
    /// Per-topic overrides.
    pub per_topic: BTreeMap<Topic, Tolerance>,
    /// Compare only these topics (default: every topic in either file).
    pub topics: Option<BTreeSet<Topic>>,
    /// The `--roundoff` preset was asked for (the tolerances already hold
    /// it: this names it in the report).
    pub roundoff: bool,
}

impl DiffOptions {
    /// The tolerance on `topic` (an MCAP topic, e.g. `/gear`).
    pub fn tolerance_for(&self, topic: &str) -> Tolerance {
        Topic::from_name(topic)
            .and_then(|t| self.per_topic.get(&t).copied())
            .unwrap_or(self.tolerance)
    }

    /// Whether any topic's tolerance is on the field's peak (then a first
    /// pass finds the peaks).
    pub fn uses_peaks(&self) -> bool {
        self.tolerance.peak_rtol > 0.0 || self.per_topic.values().any(|t| t.peak_rtol > 0.0)
    }

    /// Apply a `--tol TOPIC=RTOL[:ATOL]` override (see
    /// [`parse_topic_tolerance`]): the topic's rtol and atol (without ATOL,
    /// the default's), its peak tolerance kept.
    pub fn set_topic_tolerance(&mut self, spec: &str) -> Result<(), String> {
        let (topic, tol) = parse_topic_tolerance(spec, self.tolerance.atol)?;
        let t = self.per_topic.entry(topic).or_insert(self.tolerance);
        t.rtol = tol.rtol;
        t.atol = tol.atol;
        Ok(())
    }

    /// Apply a `--peak-tol TOPIC=PEAK_RTOL` override (see
    /// [`parse_topic_peak_tolerance`]): the topic's peak tolerance, its
    /// rtol and atol kept.
    pub fn set_topic_peak_tolerance(&mut self, spec: &str) -> Result<(), String> {
        let (topic, peak_rtol) = parse_topic_peak_tolerance(spec)?;
        self.per_topic
            .entry(topic)
            .or_insert(self.tolerance)
            .peak_rtol = peak_rtol;
        Ok(())
    }

    pub(super) fn wants(&self, topic: &str) -> bool {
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
    Ok((
        topic,
        Tolerance {
            rtol,
            atol,
            peak_rtol: 0.0,
        },
    ))
}

/// A per-topic peak tolerance `TOPIC=PEAK_RTOL` (e.g. `/gear=1e-9`).
pub fn parse_topic_peak_tolerance(spec: &str) -> Result<(Topic, f64), String> {
    let (name, value) = spec
        .split_once('=')
        .ok_or_else(|| format!("{spec:?}: expected TOPIC=PEAK_RTOL"))?;
    let topic = parse_topic(name).map_err(|e| format!("{spec:?}: {e}"))?;
    let v = parse_tolerance_value(value).map_err(|e| format!("{spec:?}: peak rtol {e}"))?;
    Ok((topic, v))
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

pub(super) fn known_topics() -> String {
    Topic::ALL.map(Topic::name).join(", ")
}
