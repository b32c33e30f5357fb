//! The first pass of a comparison on the fields' peaks: the largest |b| of
//! every field of the second file (the reference) over the messages that
//! will be compared, before any value is compared against
//! `peak_rtol · peak` (see [`crate::tools::diff::DiffOptions`] for what a
//! field is).

use crate::archive::{ArchiveError, ArchivedMessage};
use crate::tools::diff::options::DiffOptions;
use crate::tools::diff::walk::secs;
use crate::tools::diff::walk::Merge;
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Read;

/// Per field (`/pressure.total`, `/summary.peaks[1].value`): the largest
/// |b| over the messages compared.
pub(super) type Peaks = BTreeMap<String, f64>;

/// The topic of a field key: up to its first `.` or `[`.
pub(super) fn topic_of(field: &str) -> &str {
    let end = field.find(['.', '[']).unwrap_or(field.len());
    &field[..end]
}

/// Read both files through (`merge`, fresh streams) and collect the peak of
/// every field of B's messages that have a partner in A, on the topics
/// whose tolerance is on the peak. Holds one step's messages at a time.
pub(super) fn reference_peaks<R: Read, S: Read>(
    mut merge: Merge<R, S>,
    options: &DiffOptions,
) -> Result<Peaks, ArchiveError> {
    let mut peaks = Peaks::new();
    let mut path = String::new();
    let wanted = |topic: &str| options.tolerance_for(topic).peak_rtol > 0.0;
    let path_b = merge.b.stream.path().to_path_buf();
    let mut add = |m: &ArchivedMessage, peaks: &mut Peaks| -> Result<(), ArchiveError> {
        if !wanted(&m.topic) {
            return Ok(());
        }
        let v: Value = serde_json::from_slice(&m.data).map_err(|e| {
            ArchiveError::Corrupt(
                path_b.clone(),
                format!("{} at t = {} s: not JSON ({e})", m.topic, secs(m.log_time)),
            )
        })?;
        message_peaks(&m.topic, &v, &mut path, peaks);
        Ok(())
    };
    while merge.next(options)?.is_some() {
        for &(_, j) in &merge.pairs {
            add(&merge.gb[j], &mut peaks)?;
        }
    }
    if let (Some(_), Some(y)) = (&merge.a.summary, &merge.b.summary) {
        add(y, &mut peaks)?;
    }
    Ok(peaks)
}

/// Fold the numbers of one message `v` on `topic` into `peaks`, as the
/// comparison walks it: the `t` and `step` of the per-step topics left out.
/// `path` is scratch.
pub(super) fn message_peaks(topic: &str, v: &Value, path: &mut String, peaks: &mut Peaks) {
    path.clear();
    path.push_str(topic);
    match v {
        Value::Object(o) if topic != "/summary" => {
            for (k, x) in o.iter().filter(|(k, _)| *k != "t" && *k != "step") {
                let len = path.len();
                path.push('.');
                path.push_str(k);
                let field = path.len();
                walk(x, path, field, peaks);
                path.truncate(len);
            }
        }
        _ => walk(v, path, topic.len(), peaks),
    }
}

/// Fold the numbers of `v` into `peaks`: `path` is where `v` sits, and its
/// first `field` bytes the field (the path without trailing indices).
fn walk(v: &Value, path: &mut String, field: usize, peaks: &mut Peaks) {
    match v {
        Value::Number(n) => raise(peaks, &path[..field], n.as_f64().unwrap_or(f64::NAN)),
        Value::Array(xs) if xs.iter().all(Value::is_number) => {
            // One look-up for the whole array (every element is this field).
            let m = xs
                .iter()
                .filter_map(Value::as_f64)
                .fold(0.0_f64, |m, x| m.max(x.abs()));
            if !xs.is_empty() {
                raise(peaks, &path[..field], m);
            }
        }
        Value::Array(xs) => {
            for (i, x) in xs.iter().enumerate() {
                let len = path.len();
                let _ = write!(path, "[{i}]");
                walk(x, path, field, peaks);
                path.truncate(len);
            }
        }
        Value::Object(o) => {
            for (k, x) in o {
                let len = path.len();
                path.push('.');
                path.push_str(k);
                let field = path.len();
                walk(x, path, field, peaks);
                path.truncate(len);
            }
        }
        _ => {}
    }
}

fn raise(peaks: &mut Peaks, field: &str, x: f64) {
    let x = x.abs();
    match peaks.get_mut(field) {
        Some(p) => *p = p.max(x),
        None => {
            peaks.insert(field.to_string(), x);
        }
    }
}
