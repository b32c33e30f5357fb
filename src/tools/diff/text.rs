//! The report in words: per topic, then the verdict line.

use crate::tools::diff::report::place;
use crate::tools::diff::report::DiffKind;
use crate::tools::diff::report::DiffReport;
use crate::tools::diff::report::Extreme;
use crate::tools::diff::report::FormatKind;
use crate::tools::diff::report::Measure;
use crate::tools::diff::report::Outcome;
use crate::tools::diff::report::TopicDiff;
use serde_json::Value;
use std::fmt::{self, Write as _};

/// Times as the report prints them: to the decimals of the finer Δt of
/// the two files (`0.250`, as `info` and the CSV print them), from the
/// integer nanoseconds of the log times; shortest form where no Δt is
/// known.
#[derive(Clone, Copy)]
pub(super) struct TimeFormat(pub(super) Option<usize>);

impl TimeFormat {
    pub(super) fn of(r: &DiffReport) -> TimeFormat {
        let d = |dt: f64| (dt.is_finite() && dt > 0.0).then(|| crate::observe::step_decimals(dt));
        TimeFormat(match (d(r.a.dt), d(r.b.dt)) {
            (Some(x), Some(y)) => Some(x.max(y)),
            (x, y) => x.or(y),
        })
    }

    pub(super) fn t(self, t: f64) -> String {
        match self.0 {
            Some(d) if t.is_finite() => format!("{t:.d$}"),
            _ => t.to_string(),
        }
    }
}

pub(super) fn plural(n: u64, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

pub(super) fn verdict(r: &DiffReport) -> String {
    let tf = TimeFormat::of(r);
    let compared: u64 = r.topics.iter().map(|t| t.compared).sum();
    let topics = r
        .topics
        .iter()
        .filter(|t| !matches!(t.outcome, Outcome::Absent | Outcome::NotCompared))
        .count() as u64;
    let mut context: Vec<String> = Vec::new();
    if r.roundoff {
        context.push(format!(
            "--roundoff: {} of each field's peak",
            fmt_tol(r.tolerance.peak_rtol)
        ));
    }
    for t in &r.topics {
        if let (Some(l), Outcome::NotCompared) = (&t.not_compared, t.outcome) {
            context.push(format!(
                "{} not compared: left out by {}'s options ({})",
                t.topic, l.side, l.options
            ));
        }
    }
    for (n, by, name, other) in [
        (r.times.left_out_by_a, &r.a, "A", "B"),
        (r.times.left_out_by_b, &r.b, "B", "A"),
    ] {
        if n > 0 {
            context.push(format!(
                "{} of {other}'s not compared: left out by {name}'s options (--every {})",
                plural(n, "log time", "log times"),
                by.every
            ));
        }
    }
    let summary_differs = r
        .topics
        .iter()
        .any(|t| t.topic == "/summary" && t.outcome == Outcome::Different);
    if r.a.every != r.b.every && summary_differs {
        context.push(
            "/summary's peaks and envelopes are over each file's archived steps, and --every differs"
                .into(),
        );
    }
    if !r.config.is_empty() {
        context.push(format!(
            "the configs differ in {}{}",
            plural(r.config.len() as u64, "key", "keys"),
            if r.config_resolved { "" } else { " as written" }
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
        Outcome::Identical | Outcome::Absent | Outcome::NotCompared if compared == 0 => {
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
        Outcome::Identical | Outcome::Absent | Outcome::NotCompared => format!(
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
                .filter(|t| t.in_a != t.in_b && !t.format_topic() && t.not_compared.is_none())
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

/// A tolerance as given: `1e-9`.
pub(super) fn fmt_tol(v: f64) -> String {
    format!("{v:e}")
}

pub(super) fn fmt_rel(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.3e}")
    } else {
        "inf".into()
    }
}

/// An extreme in words: where, by how much and under which measure.
pub(super) fn describe(e: &Extreme, tf: TimeFormat) -> String {
    let d = (e.a - e.b).abs();
    let how = match e.measure {
        Measure::Absolute => String::new(),
        Measure::Excess => match e.peak {
            Some(p) => format!(
                ", {} × its tolerance (the field's peak |b| {p:.4e})",
                fmt_rel(e.value)
            ),
            None => format!(", {} × its tolerance", fmt_rel(e.value)),
        },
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

pub(super) fn short(commit: &str) -> &str {
    commit.get(..12).unwrap_or(commit)
}

pub(super) fn show(v: &Option<Value>) -> String {
    match v {
        None => "(absent)".into(),
        Some(v) => v.to_string(),
    }
}

pub(super) fn show_str(v: &Option<String>) -> &str {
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
        if let Some(note) = &self.config_note {
            writeln!(f, "config    {note}")?;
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
        if self.roundoff {
            write!(f, " (--roundoff: two builds of the solver)")?;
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
        write!(f, "; {} only in A, {} only in B", t.only_in_a, t.only_in_b)?;
        for (n, by, name, other) in [
            (t.left_out_by_a, &self.a, "A", "B"),
            (t.left_out_by_b, &self.b, "B", "A"),
        ] {
            if n > 0 {
                write!(
                    f,
                    "; {n} of {other}'s not compared (left out by {name}'s options: --every {})",
                    by.every
                )?;
            }
        }
        writeln!(f)?;
        let every = (self.a.every, self.b.every);
        for td in &self.topics {
            write_topic(f, td, tf, every)?;
        }
        writeln!(f, "verdict   {}", self.verdict)
    }
}

pub(super) fn write_topic(
    f: &mut fmt::Formatter<'_>,
    t: &TopicDiff,
    tf: TimeFormat,
    every: (u64, u64),
) -> fmt::Result {
    write!(f, "{:<16}", t.topic)?;
    if let (Some(l), Outcome::NotCompared) = (&t.not_compared, t.outcome) {
        let (n, other) = if t.in_a {
            (t.left_out_by_b.messages, "A")
        } else {
            (t.left_out_by_a.messages, "B")
        };
        return writeln!(
            f,
            " only in {other}: not compared (left out by {}'s options: {}; {})",
            l.side,
            l.options,
            plural(n, "message", "messages")
        );
    }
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
    for (s, by, n, other) in [
        (&t.left_out_by_a, "A", every.0, "B"),
        (&t.left_out_by_b, "B", every.1, "A"),
    ] {
        if s.messages > 0 {
            write!(
                f,
                ", {} of {other}'s not compared (left out by {by}'s options: --every {n})",
                s.messages
            )?;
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
