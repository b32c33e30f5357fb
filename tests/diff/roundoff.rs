//! `diff` that knows round-off: the tolerance on each field's peak, the
//! `--roundoff` preset, and configurations compared resolved.

use super::*;

/// Every number of `topic` in two archives of one mesh and Δt, with the
/// excess over a tolerance on the field's peak alone, found here
/// independently of diff: (|a − b| / (peak_rtol · peak), field path with
/// its index, log time in ns, the field's peak), where a field is a key
/// (an array's elements share it) and its peak the largest |b| over every
/// message. `t` and `step` and non-numbers are left out.
fn peak_excesses(a: &Path, b: &Path, topic: &str, peak_rtol: f64) -> Vec<(f64, String, u64, f64)> {
    let (ma, mb) = (by_topic(a), by_topic(b));
    let numbers = |v: &Value| -> Vec<Option<f64>> {
        match v.as_array() {
            Some(arr) => arr.iter().map(Value::as_f64).collect(),
            None => vec![v.as_f64()],
        }
    };
    let mut peaks: BTreeMap<String, f64> = BTreeMap::new();
    for (_, y) in &mb[topic] {
        for (k, v) in y.as_object().unwrap() {
            if k == "t" || k == "step" {
                continue;
            }
            let p = peaks.entry(k.clone()).or_default();
            for q in numbers(v).into_iter().flatten() {
                *p = p.max(q.abs());
            }
        }
    }
    let mut out = Vec::new();
    for ((ta, x), (tb, y)) in ma[topic].iter().zip(&mb[topic]) {
        assert_eq!(ta, tb);
        for (k, v) in x.as_object().unwrap() {
            if k == "t" || k == "step" {
                continue;
            }
            let (xs, ys) = (numbers(v), numbers(&y[k]));
            for (i, (p, q)) in xs.iter().zip(&ys).enumerate() {
                let (Some(p), Some(q)) = (p, q) else { continue };
                if p != q {
                    let field = if v.is_array() {
                        format!("{topic}.{k}[{i}]")
                    } else {
                        format!("{topic}.{k}")
                    };
                    let peak = peaks[k];
                    out.push(((p - q).abs() / (peak_rtol * peak), field, *ta, peak));
                }
            }
        }
    }
    out
}

/// Round-off, honestly: the same case with `water.operator` "fast" against
/// "dense", the same equations solved in another order (the fast operator
/// by low-rank blocks and FFTs), whose numbers agree to ~3e-11 of each
/// field's peak but not bit for bit. Exact comparison finds them different
/// (exit 1, every per-step topic); `--roundoff` finds them equal (exit 0),
/// names the preset in the report and the verdict, and ranks by the excess
/// over 1e-9 of the field's peak. Flags given beside it win for what they
/// set: `--peak-rtol 0` is exact again, and `--peak-tol` tightens one topic.
#[test]
fn round_off_is_equal_under_roundoff_and_different_exactly() {
    use landing_fsi::config::WaterOperator;
    let mut c = small();
    c.water.operator = Some(WaterOperator::Dense);
    let dense = archive(&c, "ro-dense.mcap");
    c.water.operator = Some(WaterOperator::Fast);
    let fast = archive(&c, "ro-fast.mcap");

    let (code, r) = diff_json(&fast, &dense, &[]);
    assert_eq!(code, 1, "{}", r["verdict"]);
    for name in Topic::per_step().map(Topic::path) {
        assert_eq!(topic(&r, &name)["outcome"], "different", "{name}");
    }
    assert_eq!(r["roundoff"], false);
    assert_eq!(r["tolerance"]["peak_rtol"], 0.0);

    let (code, r) = diff_json(&fast, &dense, &["--roundoff"]);
    assert_eq!(code, 0, "{}", r["verdict"]);
    assert_eq!(r["outcome"], "equal");
    assert_eq!(r["roundoff"], true);
    assert_eq!(r["tolerance"]["peak_rtol"], 1e-9);
    assert_eq!(r["tolerance"]["rtol"], 0.0);
    let w = &r["worst"];
    assert_eq!(w["measure"], "excess", "{w}");
    let excess = w["value"].as_f64().unwrap();
    assert!(excess > 0.0 && excess <= 1.0, "{w}");
    let (wa, wb, peak) = (
        w["a"].as_f64().unwrap(),
        w["b"].as_f64().unwrap(),
        w["peak"].as_f64().unwrap(),
    );
    assert!(((wa - wb).abs() / (1e-9 * peak) - excess).abs() <= 1e-12 * excess);
    println!(
        "fast against dense: worst {excess:e} × 1e-9 of the peak at {}",
        w["field"]
    );
    let o = diff(&fast, &dense, &["--roundoff"]);
    assert_eq!(o.status.code(), Some(0));
    let out = text(&o);
    let line = verdict_line(&out);
    println!("{line}");
    assert!(
        line.starts_with("verdict   equal within tolerance: 410 messages on 10 topics compared")
            && line.contains("--roundoff: 1e-9 of each field's peak")
            && line.contains("the field's peak |b|"),
        "{line}"
    );
    assert!(
        out.contains("tolerance peak_rtol 1e-9 (--roundoff"),
        "{out}"
    );

    // Explicit flags win: no peak tolerance is exact comparison again.
    let (code, r) = diff_json(&fast, &dense, &["--roundoff", "--peak-rtol", "0"]);
    assert_eq!(code, 1);
    assert_eq!(r["worst"]["measure"], "peak_scaled");
    // /pressure's own peak tolerance, half and twice its worst excess's.
    let p = topic(&diff_json(&fast, &dense, &["--roundoff"]).1, "/pressure")["worst"]["value"]
        .as_f64()
        .unwrap();
    for (factor, expect) in [(0.5, 1), (2.0, 0)] {
        let spec = format!("/pressure={:?}", 1e-9 * p * factor);
        let (code, r) = diff_json(&fast, &dense, &["--roundoff", "--peak-tol", &spec]);
        assert_eq!(code, expect, "{spec}: {}", r["verdict"]);
        let over: Vec<&str> = r["topics"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|t| t["outcome"] == "different")
            .map(|t| t["topic"].as_str().unwrap())
            .collect();
        assert_eq!(over.is_empty(), expect == 0, "{over:?}");
        assert!(over.iter().all(|t| *t == "/pressure"), "{over:?}");
        assert_eq!(
            topic(&r, "/pressure")["tolerance"]["peak_rtol"].as_f64(),
            Some(1e-9 * p * factor)
        );
        assert_eq!(topic(&r, "/gear")["tolerance"]["peak_rtol"], 1e-9);
    }
}

/// A change of the physics is not round-off: E_fI_f × (1 + 1e-6) moves the
/// results by ~1e-6 of their peaks, a thousand times `--roundoff`'s 1e-9:
/// different (exit 1), first at the first step.
#[test]
fn a_millionth_stiffer_floating_beam_differs_under_roundoff() {
    let a = archive(&small(), "ppm-a.mcap");
    let mut c = small();
    c.floating_beam.bending_stiffness *= 1.0 + 1e-6;
    let b = archive(&c, "ppm-b.mcap");
    let (code, r) = diff_json(&a, &b, &["--roundoff"]);
    assert_eq!(code, 1, "{}", r["verdict"]);
    assert_eq!(r["outcome"], "different");
    assert_eq!(r["first_over"]["t"], 0.005);
    let w = &r["worst"];
    assert_eq!(w["measure"], "excess");
    assert!(w["value"].as_f64().unwrap() > 10.0, "{w}");
    let o = diff(&a, &b, &["--roundoff"]);
    assert_eq!(o.status.code(), Some(1));
    println!("{}", verdict_line(&text(&o)));
}

/// `--peak-rtol` on /gear (E_fI_f × 1.001): the worst field, its value,
/// time, excess and peak, the count of values over and the first time
/// over are the ones found here independently, with the peak over the
/// whole run of B (the messages at t = 0, equal in both, included).
/// `--tol` beside it keeps the peak tolerance; bad `--peak-tol` and
/// `--peak-rtol` values are refused (exit 2).
#[test]
fn the_peak_tolerance_names_the_worst_field() {
    let a = archive(&small(), "peak-a.mcap");
    let mut c = small();
    c.floating_beam.bending_stiffness *= 1.001;
    let b = archive(&c, "peak-b.mcap");
    let peak_rtol = 1e-4;
    let all = peak_excesses(&a, &b, "/gear", peak_rtol);
    let (code, r) = diff_json(
        &a,
        &b,
        &["--topics", "gear", "--peak-rtol", &format!("{peak_rtol:?}")],
    );
    let over: Vec<&(f64, String, u64, f64)> = all.iter().filter(|x| x.0 > 1.0).collect();
    println!(
        "{} of {} differing /gear values over",
        over.len(),
        all.len()
    );
    assert!(!over.is_empty() && over.len() < all.len());
    assert_eq!(code, 1, "{}", r["verdict"]);
    let g = topic(&r, "/gear");
    assert_eq!(g["values_over"], over.len() as u64);
    let best = all.iter().map(|x| x.0).fold(0.0, f64::max);
    let w = &g["worst"];
    assert_eq!(w["measure"], "excess");
    let value = w["value"].as_f64().unwrap();
    assert!((value - best).abs() <= 1e-12 * best, "{w}: {best}");
    let t_ns = (w["t"].as_f64().unwrap() * 1e9).round() as u64;
    assert!(
        all.iter().any(|x| (x.0 - best).abs() <= 1e-12 * best
            && x.1 == w["field"].as_str().unwrap()
            && x.2 == t_ns
            && Some(x.3) == w["peak"].as_f64()),
        "{w}"
    );
    assert_eq!(r["worst"], *w, "the report's worst is /gear's");
    let first = over.iter().map(|x| x.2).min().unwrap();
    let fo = &g["first_over"];
    assert_eq!((fo["t"].as_f64().unwrap() * 1e9).round() as u64, first);
    assert!(over
        .iter()
        .any(|x| x.2 == first && x.1 == fo["field"].as_str().unwrap()));
    let line = verdict_line(&text(&diff(
        &a,
        &b,
        &["--topics", "gear", "--peak-rtol", &format!("{peak_rtol:?}")],
    )))
    .to_string();
    assert!(
        line.contains(&format!("worst {}", w["field"].as_str().unwrap()))
            && line.contains("× its tolerance (the field's peak |b|"),
        "{line}"
    );

    // The same through --peak-tol on the topic, and with --tol beside it
    // (rtol and atol added: the excess can only fall).
    let spec = format!("/gear={peak_rtol:?}");
    let (_, r2) = diff_json(&a, &b, &["--topics", "gear", "--peak-tol", &spec]);
    assert_eq!(topic(&r2, "/gear")["worst"], *w);
    assert_eq!(r2["tolerance"]["peak_rtol"], 0.0);
    let (_, r3) = diff_json(
        &a,
        &b,
        &[
            "--topics",
            "gear",
            "--peak-tol",
            &spec,
            "--tol",
            "gear=1e-5:1",
        ],
    );
    let t3 = &topic(&r3, "/gear")["tolerance"];
    assert_eq!(
        (
            t3["rtol"].as_f64(),
            t3["atol"].as_f64(),
            t3["peak_rtol"].as_f64()
        ),
        (Some(1e-5), Some(1.0), Some(peak_rtol))
    );
    assert!(topic(&r3, "/gear")["worst"]["value"].as_f64().unwrap() < value);

    for bad in [
        vec!["--peak-tol", "/gears=1"],
        vec!["--peak-tol", "/gear"],
        vec!["--peak-tol", "/gear=-1"],
        vec!["--peak-tol", "/gear=nan"],
        vec!["--peak-rtol", "-1e-9"],
        vec!["--peak-rtol", "inf"],
    ] {
        let o = diff(&a, &b, &bad);
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
    }
}

/// The configurations are compared resolved by this build: B is A's
/// archive with its config.json as `landing-fsi config` writes it (the
/// defaults that follow from other fields left out: operator, element and
/// kernel lengths, output points, the scheme's parameters) and without
/// `time.scheme` (as a build before generalized-α wrote it): the raw texts
/// differ, the configurations do not (exit 0, "config    same"). A
/// config.json with a field this build does not know is compared as
/// written, and the report says so.
#[test]
fn configurations_are_compared_resolved() {
    let a = archive(&small(), "cfg-a.mcap");
    let bytes = std::fs::read(&a).unwrap();
    let json = ArchiveReader::open(&a).unwrap().config_json().unwrap();
    let full: Value = serde_json::from_slice(&json).unwrap();
    let config = Config::from_json(std::str::from_utf8(&json).unwrap()).unwrap();
    let mut sparse = serde_json::to_value(landing_fsi::plan::written(&config)).unwrap();
    sparse["time"].as_object_mut().unwrap().remove("scheme");
    assert!(full["water"]["operator"].is_string() && sparse["water"]["operator"].is_null());
    assert!(full["time"]["scheme"].is_string());
    let rewrite = |v: &Value, name: &str| {
        let p = temp(name);
        common::rewrite_edited(
            &bytes,
            &p,
            "3",
            &mut common::StockEdit {
                config: Some(serde_json::to_vec_pretty(v).unwrap()),
                ..Default::default()
            },
        );
        p
    };
    let b = rewrite(&sparse, "cfg-sparse.mcap");
    let (code, r) = diff_json(&a, &b, &[]);
    assert_eq!(code, 0, "{}", r["verdict"]);
    assert_eq!(r["outcome"], "identical");
    assert_eq!(r["config"].as_array().unwrap().len(), 0, "{}", r["config"]);
    assert_eq!(r["config_resolved"], true);
    assert!(r["config_note"].is_null());
    assert_eq!(r["b"]["config_hash_matches"], true);
    let out = text(&diff(&a, &b, &[]));
    assert!(out.contains("config    same"), "{out}");

    let mut future = full.clone();
    future["water"]["future_field"] = 1.0.into();
    let c = rewrite(&future, "cfg-future.mcap");
    let (code, r) = diff_json(&a, &c, &[]);
    assert_eq!(code, 0, "{}", r["verdict"]);
    assert_eq!(r["config_resolved"], false);
    let note = r["config_note"].as_str().unwrap();
    assert!(
        note.starts_with("compared as written: B's (") && note.contains("future_field"),
        "{note}"
    );
    let keys: Vec<&str> = r["config"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["key"].as_str().unwrap())
        .collect();
    assert_eq!(keys, ["water.future_field"]);
    let out = text(&diff(&a, &c, &[]));
    assert!(out.contains(&format!("config    {note}")), "{out}");
    assert!(
        out.contains("water.future_field: A (absent), B 1.0"),
        "{out}"
    );
    assert!(verdict_line(&out).contains("the configs differ in 1 key as written"));
}
