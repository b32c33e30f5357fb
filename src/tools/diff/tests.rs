//! The comparison's own tests.

use super::*;
use crate::tools::diff::peaks::message_peaks;
use crate::tools::diff::report::place;
use crate::tools::diff::runs::resolve;
use crate::tools::diff::text::{describe, TimeFormat};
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
        peak_rtol: 0.0,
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
            peak_rtol: 0.0,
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

/// A tolerance on the field's peak: atol + rtol·|b| + peak_rtol·peak.
/// With peak_rtol 1e-3, the damper's 0.09 N on a value near zero is within
/// 1e-3 of the damper's peak 5 kN (excess 0.0179), though it is 1.5e4 of
/// the value itself; the spring's 200 N is twice 1e-3 of its peak 1e5 N:
/// it is over, the worst, with its peak reported.
#[test]
fn a_peak_tolerance_allows_a_fraction_of_the_fields_peak() {
    let tol = Tolerance {
        peak_rtol: 1e-3,
        ..Tolerance::default()
    };
    assert!(!tol.is_exact());
    assert_eq!(
        Tolerance {
            rtol: 1e-2,
            atol: 3.0,
            peak_rtol: 1e-3
        }
        .allowed(-100.0, 2000.0),
        3.0 + 1.0 + 2.0
    );
    let mut s = TopicState::new("/gear", true, true, tol, (3, 3));
    s.ref_peaks = [
        ("/gear.spring".into(), 1.0e5),
        ("/gear.damper".into(), 5000.0),
    ]
    .into();
    gear(&mut s, 1, (1.0e5 + 200.0, -0.0897), (1.0e5, -5.9e-6));
    gear(&mut s, 2, (2.0e4, 5000.0), (2.0e4, 5000.0));
    let d = s.finish();
    assert_eq!(d.values_over, 1);
    assert_eq!(d.outcome, Outcome::Different);
    let w = d.worst.clone().expect("a worst");
    assert_eq!(w.measure, Measure::Excess);
    assert_eq!(w.field, "/gear.spring");
    assert_eq!(w.peak, Some(1.0e5));
    assert!((w.value - 2.0).abs() < 1e-12, "{}", w.value);
    assert_eq!(d.first_over.expect("over").field, "/gear.spring");
    assert!(describe(&w, TimeFormat(Some(3))).contains("the field's peak |b| 1.0000e5"));

    // The damper alone: within, named the largest with its excess.
    let mut s = TopicState::new("/gear", true, true, tol, (3, 3));
    s.ref_peaks = [
        ("/gear.spring".into(), 1.0e5),
        ("/gear.damper".into(), 5000.0),
    ]
    .into();
    gear(&mut s, 1, (1.0e5, -0.0897), (1.0e5, -5.9e-6));
    let d = s.finish();
    assert_eq!((d.values_over, d.outcome), (0, Outcome::Equal));
    let w = d.worst.expect("largest");
    assert_eq!(w.field, "/gear.damper");
    assert!(
        (w.value - (0.0897 - 5.9e-6) / 5.0).abs() < 1e-12,
        "{}",
        w.value
    );
}

/// The first pass's fields are the comparison's: a path without its
/// trailing indices (`/gear.unit_force` for every unit, `/gear.nested.x`
/// for an array of arrays), an inner index kept (`/summary.peaks[1].value`),
/// `t` and `step` of the per-step topics left out; the peak is the largest
/// |b|. Every field the comparison creates finds its peak under its key.
#[test]
fn peaks_are_per_field_as_the_comparison_names_fields() {
    let mut peaks = Peaks::new();
    let mut path = String::new();
    let b = json!({"t": 9.0, "step": 30, "spring": -2.0, "unit_force": [1.0, -7.0],
                   "nested": {"x": [[1.0, -9.0], [2.0]]}});
    message_peaks("/gear", &b, &mut path, &mut peaks);
    let b2 = json!({"t": 9.5, "step": 31, "spring": 3.0, "unit_force": [0.5, 0.0],
                    "nested": {"x": [[0.0], []]}});
    message_peaks("/gear", &b2, &mut path, &mut peaks);
    let expect: Peaks = [
        ("/gear.nested.x".to_string(), 9.0),
        ("/gear.spring".to_string(), 3.0),
        ("/gear.unit_force".to_string(), 7.0),
    ]
    .into();
    assert_eq!(peaks, expect);
    let mut s = TopicState::new(
        "/gear",
        true,
        true,
        Tolerance {
            peak_rtol: 1e-9,
            ..Tolerance::default()
        },
        (3, 3),
    );
    s.ref_peaks = peaks.clone();
    let a = json!({"t": 9.0, "step": 30, "spring": -2.5, "unit_force": [1.5, -7.5],
                   "nested": {"x": [[1.5, -9.5], [2.5]]}});
    s.compare(0, &a, &b);
    assert_eq!(s.field_ids.len(), 3);
    for (key, &id) in &s.field_ids {
        assert_eq!(s.fields[id].ref_peak, peaks[key], "{key}");
    }

    let mut peaks = Peaks::new();
    let summary = json!({"steps_done": 50, "t": 0.25,
                         "peaks": [{"series": "a", "value": 3.0}, {"series": "b", "value": -4.0}]});
    message_peaks("/summary", &summary, &mut path, &mut peaks);
    let expect: Peaks = [
        ("/summary.peaks[0].value".to_string(), 3.0),
        ("/summary.peaks[1].value".to_string(), 4.0),
        ("/summary.steps_done".to_string(), 50.0),
        ("/summary.t".to_string(), 0.25),
    ]
    .into();
    assert_eq!(peaks, expect);
    assert_eq!(topic_of("/summary.peaks[1].value"), "/summary");
    assert_eq!(topic_of("/gear"), "/gear");
}

/// Configurations are resolved by this build before they are compared: a
/// default left out (`time.scheme`, the operator, the kernel length) is
/// the value written out; a field this build does not know is refused
/// with its path, and the comparison falls back to the text as written.
#[test]
fn configurations_resolve_before_they_compare() {
    let full = serde_json::to_value(crate::plan::resolve(crate::plan::paper()).unwrap()).unwrap();
    let mut sparse = serde_json::to_value(crate::plan::written(
        &crate::plan::resolve(crate::plan::paper()).unwrap(),
    ))
    .unwrap();
    sparse["time"].as_object_mut().unwrap().remove("scheme");
    assert_ne!(full, sparse);
    let text = |v: &Value| serde_json::to_vec(v).unwrap();
    assert_eq!(resolve(&text(&full)), resolve(&text(&sparse)));
    let mut future = full.clone();
    future["water"]["future_field"] = json!(1.0);
    let e = resolve(&text(&future)).expect_err("an unknown field");
    assert!(e.contains("future_field"), "{e}");
}
