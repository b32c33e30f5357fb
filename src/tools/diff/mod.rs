//! Comparing two run archives: where, when and by how much two runs differ.
//!
//! [`diff`] first checks that both files are finished landing-fsi archives
//! ([`crate::archive::ArchiveReader::open`], which reads only the summary
//! section), compares what the files say about the runs (build, every
//! configuration key, the other metadata), then streams both files'
//! messages side by side in time order ([`ArchiveStream`]) and compares
//! the messages of each topic that share a log time. Memory is bounded
//! by a chunk of each file and one step's messages, not by the length of
//! the files.
//!
//! Numbers compare under a [`Tolerance`]: values `a` (first file) and `b`
//! (second) differ when |a − b| > atol + rtol·|b| + peak_rtol·peak, the
//! peak being the field's largest |b| over the messages compared (see
//! [`DiffOptions`]); with a tolerance on the peak a first pass over both
//! files finds the peaks (`peaks.rs`). Messages are matched by
//! log time (runs with different Δt are compared at their common times);
//! the once-per-run `/summary` messages are matched with each other
//! whatever their times. The fields `t` and `step` of the per-step topics
//! restate the log time and are not compared. Arrays whose lengths differ
//! are reported as a shape change and not compared element by element;
//! strings, booleans, nulls and mismatched types are reported as value
//! changes. The [`Outcome`] is about what the runs computed: a number
//! beyond the tolerance, a shape, value or field change, or a message only
//! in one file makes the runs [`Outcome::Different`]. Build, configuration
//! (compared resolved by this build, `runs.rs`) and other metadata
//! differences are reported (and named in the verdict) but do not decide
//! it: they say why results moved, and comparing builds or configurations
//! is what the tool is for. Neither do the topics and steps one file's
//! archive options left out (its metadata's `topics` and `every`): they
//! are reported as not compared ([`Outcome::NotCompared`],
//! [`TopicDiff::left_out_by_a`]).
//!
//! Where the runs differ most ([`DiffReport::worst`], each topic's
//! [`TopicDiff::worst`]): with a tolerance, the largest excess over it,
//! |a − b| / (atol + rtol·|b| + peak_rtol·peak) — above 1 means beyond
//! the tolerance, and when anything is beyond it a value within it is
//! never named the worst.
//! Under exact comparison every difference is beyond the tolerance, and a
//! relative difference against a value passing near zero would name noise:
//! differences are ranked by |a − b| over the field's peak max(|a|, |b|)
//! (the peak over the messages compared value by value, i.e. those whose
//! text differs). The largest |a − b| of each topic is reported too. Values
//! of beam and free-surface arrays carry their position (X, or x on the
//! landing beam, in metres) from `/mesh`.

mod compare;
mod options;
mod peaks;
mod positions;
mod report;
mod runs;
#[cfg(test)]
mod tests;
mod text;
mod walk;

pub use options::{
    parse_tolerance_value, parse_topic, parse_topic_peak_tolerance, parse_topic_tolerance,
    DiffOptions, Tolerance, ROUNDOFF_PEAK_RTOL,
};
pub use report::{
    ConfigChange, DiffKind, DiffReport, Extreme, FormatChange, FormatKind, LeftOut, Location,
    Measure, MetadataChange, Outcome, Position, RunSide, ShapeChange, Span, Times, TopicDiff,
    ValueChange,
};

use crate::archive::{ArchiveError, ArchiveStream, Topic};
use crate::tools::diff::compare::compare_pairs;
use crate::tools::diff::compare::state_of;
use crate::tools::diff::compare::worst_of;
use crate::tools::diff::compare::TopicState;
use crate::tools::diff::peaks::reference_peaks;
use crate::tools::diff::peaks::topic_of;
use crate::tools::diff::peaks::Peaks;
use crate::tools::diff::positions::summary_entry;
use crate::tools::diff::positions::Positions;
use crate::tools::diff::runs::compare_configs;
use crate::tools::diff::runs::metadata_changes;
use crate::tools::diff::runs::Archived;
use crate::tools::diff::runs::Side;
use crate::tools::diff::runs::BUILD_KEYS;
use crate::tools::diff::runs::NOT_RUN_METADATA;
use crate::tools::diff::text::verdict;
use crate::tools::diff::walk::secs;
use crate::tools::diff::walk::Merge;
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::io::Read;
use std::path::Path;

/// Compare the archives `a` and `b`.
///
/// Refuses (with [`ArchiveError`]'s message naming the file) a file that is
/// missing, not MCAP, truncated, not a landing-fsi archive or damaged.
pub fn diff(a: &Path, b: &Path, options: &DiffOptions) -> Result<DiffReport, ArchiveError> {
    let side_a = Side::open(a)?;
    let side_b = Side::open(b)?;
    // A tolerance on the fields' peaks needs them before any value is
    // compared: a first pass over both files finds them.
    let peaks = if options.uses_peaks() {
        let merge = Merge::new(ArchiveStream::open(a)?, ArchiveStream::open(b)?);
        reference_peaks(merge, options)?
    } else {
        Peaks::new()
    };
    let sa = ArchiveStream::open(a)?;
    let sb = ArchiveStream::open(b)?;
    compare(side_a, side_b, sa, sb, &peaks, options)
}

/// Compare two opened files: their run facts, then their message streams.
fn compare<R: Read, S: Read>(
    a: Side,
    b: Side,
    stream_a: ArchiveStream<R>,
    stream_b: ArchiveStream<S>,
    peaks: &Peaks,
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
    let (config, config_resolved, config_note) = compare_configs(&a, &b);
    let (arch_a, arch_b) = (Archived::of(&a, "A"), Archived::of(&b, "B"));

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
            let (ia, ib) = (in_a.contains(n.as_str()), in_b.contains(n.as_str()));
            let mut s = TopicState::new(n, ia, ib, options.tolerance_for(n), versions);
            s.not_compared = match (ia, ib) {
                (false, true) => arch_a.left_out_topic(n),
                (true, false) => arch_b.left_out_topic(n),
                _ => None,
            };
            (n.clone(), s)
        })
        .collect();
    for (field, &peak) in peaks {
        if let Some(s) = states.get_mut(topic_of(field)) {
            s.ref_peaks.insert(field.clone(), peak);
        }
    }
    let per_step: BTreeSet<String> = Topic::per_step().map(Topic::path).collect();

    let paths = (a.info.path.as_path(), b.info.path.as_path());
    let mut times = Times {
        dt_differs: a.dt_ns != b.dt_ns,
        ..Times::default()
    };
    let mut merge = Merge::new(stream_a, stream_b);
    while let Some(t) = merge.next(options)? {
        let ts = secs(t);
        // A message without a partner: left out by the other file's
        // options (its topic, or its --every on a per-step topic), else
        // only in this file.
        let mut counted = false;
        for &i in &merge.only_a {
            let topic = &merge.ga[i].topic;
            let s = state_of(&mut states, topic, &in_a, &in_b, options);
            if s.not_compared.is_some() || (per_step.contains(topic) && arch_b.skipped(t)) {
                s.left_out_by_b.add(ts);
            } else {
                s.only_in_a.add(ts);
                counted = true;
            }
        }
        for &j in &merge.only_b {
            let topic = &merge.gb[j].topic;
            let s = state_of(&mut states, topic, &in_a, &in_b, options);
            if s.not_compared.is_some() || (per_step.contains(topic) && arch_a.skipped(t)) {
                s.left_out_by_a.add(ts);
            } else {
                s.only_in_b.add(ts);
                counted = true;
            }
        }
        match (merge.ga.is_empty(), merge.gb.is_empty()) {
            (false, false) => {
                times.common += 1;
                times.first_common.get_or_insert(ts);
                times.last_common = Some(ts);
            }
            (false, true) if !counted => times.left_out_by_b += 1,
            (false, true) => times.only_in_a += 1,
            _ if !counted => times.left_out_by_a += 1,
            _ => times.only_in_b += 1,
        }
        compare_pairs(
            t,
            &merge.ga,
            &merge.gb,
            &merge.pairs,
            &mut states,
            paths,
            (&in_a, &in_b),
            options,
        )?;
    }
    let (sa, sb) = (&mut merge.a, &mut merge.b);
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
        config_resolved,
        config_note,
        metadata,
        tolerance: options.tolerance,
        topic_tolerances: options
            .per_topic
            .iter()
            .map(|(t, tol)| (t.path(), *tol))
            .collect(),
        roundoff: options.roundoff,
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
