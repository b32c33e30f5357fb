//! `diff` names what it reports: per-unit values by their gear unit, and
//! /summary's values by their place on the beam or their entry.

use super::*;

/// Per-unit values are named by their unit in diff's report: two units,
/// one unit's damping changed; every place diff names in /gear's unit
/// arrays and /summary's unit lists carries the unit of its index.
#[test]
fn diff_names_the_gear_unit_of_a_per_unit_value() {
    use landing_fsi::config::{GearSpec, GearUnit};
    let mut c = small();
    c.time.end = 0.05;
    let g = c.gear.units()[0].clone();
    let units = |nose_damping: f64| {
        GearSpec::Units(vec![
            GearUnit {
                name: "main".into(),
                position: -0.2,
                stiffness: 0.5 * g.stiffness,
                damping: 0.5 * g.damping,
                free_length: g.free_length,
                lateral: 0.0,
                footprint: None,
            },
            GearUnit {
                name: "nose".into(),
                position: 0.3,
                stiffness: 0.5 * g.stiffness,
                damping: nose_damping,
                free_length: g.free_length,
                lateral: 0.0,
                footprint: None,
            },
        ])
    };
    c.gear = units(0.5 * g.damping);
    let a = archive(&c, "units-a.mcap");
    c.gear = units(0.6 * g.damping);
    let b = archive(&c, "units-b.mcap");
    let names = ["main", "nose"];
    let mut named = 0;
    for topics in ["gear", "summary"] {
        let (code, r) = diff_json(&a, &b, &["--topics", topics]);
        assert_eq!(code, 1);
        for t in r["topics"].as_array().unwrap() {
            for e in [&t["max_abs"], &t["worst"], &t["first_over"]] {
                let Some(field) = e["field"].as_str() else {
                    continue;
                };
                let index = [
                    "/gear.unit_",
                    "/summary.gear_units[",
                    "/summary.gear_unit_envelopes[",
                ]
                .iter()
                .find(|p| field.starts_with(*p))
                .and_then(|_| {
                    let i = field.find('[')?;
                    field[i + 1..i + 1 + field[i + 1..].find(']')?]
                        .parse::<usize>()
                        .ok()
                });
                match index {
                    Some(i) => {
                        assert_eq!(e["unit"].as_str(), Some(names[i]), "{e}");
                        named += 1;
                    }
                    None => assert!(e["unit"].is_null(), "{e}"),
                }
            }
        }
        let out = diff(&a, &b, &["--topics", topics]);
        let t = text(&out);
        if t.contains("/gear.unit_") {
            assert!(
                t.contains("(unit main)") || t.contains("(unit nose)"),
                "{t}"
            );
        }
    }
    println!("{named} places named by their unit");
    assert!(named > 0, "no unit value among the places reported");
}

/// /summary's values are placed and named as the per-step ones are: an
/// envelope value (`design_envelope.floating_centres.moment.max[3]`) by its
/// position from /mesh, a peak by its headline series and a design extreme
/// by its beam, quantity and kind, each checked against the archived
/// /summary itself (its `series`, `beam`, `quantity`, `kind`).
#[test]
fn summary_values_are_placed_and_named() {
    let a = archive(&small(), "summary-a.mcap");
    let mut c = small();
    c.gear.single_mut().unwrap().damping *= 1.1;
    let b = archive(&c, "summary-b.mcap");
    let (code, r) = diff_json(&a, &b, &["--topics", "summary"]);
    assert_eq!(code, 1, "{}", r["verdict"]);
    let mb = by_topic(&b);
    let (mesh, summary) = (&mb["/mesh"][0].1, &mb["/summary"][0].1);
    let index = |rest: &str| -> usize { rest[..rest.find(']').unwrap()].parse().unwrap() };
    let centre = |i: usize| {
        let e = mesh["interface"][i].as_u64().unwrap() as usize;
        0.5 * (mesh["start_x"][e].as_f64().unwrap() + mesh["end_x"][e].as_f64().unwrap())
    };
    let t = topic(&r, "/summary");
    let mut seen = 0;
    for e in [&t["max_abs"], &t["worst"], &t["first_over"]] {
        let field = e["field"].as_str().expect("a field");
        if let Some(rest) = field.strip_prefix("/summary.peaks[") {
            assert_eq!(e["entry"], summary["peaks"][index(rest)]["series"], "{e}");
        } else if let Some(rest) = field.strip_prefix("/summary.design_extremes[") {
            let x = &summary["design_extremes"][index(rest)];
            let name = format!(
                "{} {} {}",
                x["beam"].as_str().unwrap(),
                x["quantity"].as_str().unwrap(),
                x["kind"].as_str().unwrap()
            );
            assert_eq!(e["entry"].as_str(), Some(name.as_str()), "{e}");
        } else if let Some(rest) = field.strip_prefix("/summary.design_envelope.") {
            let (section, rest) = rest.split_once('.').unwrap();
            let i = index(rest.rsplit_once('[').unwrap().1);
            let (axis, m) = match section {
                "floating_centres" => ("X", centre(i)),
                "floating_points" => ("X", mesh["floating_points"][i].as_f64().unwrap()),
                _ => ("x", mesh["landing_points"][i].as_f64().unwrap()),
            };
            assert_eq!(e["position"]["axis"], axis, "{e}");
            assert_eq!(e["position"]["m"].as_f64(), Some(m), "{e}");
            // The section's own positions are the same numbers.
            let own = summary["design_envelope"][section]["x"][i]
                .as_f64()
                .unwrap();
            assert!((own - m).abs() < 1e-9, "{e}: the section's x is {own}");
        } else {
            continue;
        }
        seen += 1;
    }
    assert!(seen > 0, "none of {t} in /summary's lists");
    // The text names them as --json does.
    let out = text(&diff(&a, &b, &["--topics", "summary"]));
    for e in [&t["max_abs"], &t["worst"], &t["first_over"]] {
        let field = e["field"].as_str().unwrap();
        let named = match (e["entry"].as_str(), e["position"]["m"].as_f64()) {
            (Some(entry), _) => format!("{field} ({entry})"),
            (None, Some(_)) => format!("{field} ({} = ", e["position"]["axis"].as_str().unwrap()),
            (None, None) => field.to_string(),
        };
        assert!(out.contains(&named), "{named} not in\n{out}");
    }
}
