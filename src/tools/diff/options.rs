//! What to compare and how closely: tolerances, per topic, from the
//! command line.

use crate::archive::Topic;
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;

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

pub(super) fn known_topics() -> String {
    Topic::ALL.map(Topic::name).join(", ")
}
