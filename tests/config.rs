//! The configuration's contract: `schemas/config.schema.json` agrees with
//! `src/config/` (fields, types, required, defaults, bounds), the shipped
//! examples are valid, and the binary refuses every bad input with exit
//! code 2 and a message naming the file, the field, the value and the rule.

use landing_fsi::Config;
use serde_json::{json, Map, Value};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

const SCHEMA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/schemas/config.schema.json");
const PAPER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/paper-7.2.json");
const CAR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/car-running-7.1.json");
const BIN: &str = env!("CARGO_BIN_EXE_landing-fsi");

// ---------------------------------------------------------------- helpers

fn read_json(path: &str) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("reading {path}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("parsing {path}: {e}"))
}

fn schema() -> Value {
    read_json(SCHEMA)
}

fn validator() -> jsonschema::Validator {
    jsonschema::draft202012::new(&schema()).expect("the schema compiles")
}

/// The resolved configuration (every optional field filled in) as JSON.
/// A configuration read as the binary reads it: parsed, its rules checked,
/// its defaults resolved (`landing_fsi::plan`).
fn parse(text: &str) -> Result<Config, landing_fsi::config::ConfigErrors> {
    Config::from_json(text).and_then(landing_fsi::plan::resolve)
}

fn resolved(config: &Config) -> Value {
    let config = landing_fsi::plan::resolve(config.clone()).expect("valid");
    serde_json::to_value(config).expect("config serialises")
}

/// The resolved paper case with every optional section present too (wing
/// lift), so that every schema path has a value to probe.
fn resolved_full() -> Value {
    let mut full = resolved(&landing_fsi::plan::paper());
    full["lift"] = json!({ "fraction": 0.5, "law": "speed-squared", "reference_speed": 2.0 });
    full["water"]["absorbing_zone"] =
        json!({ "length": 30.0, "strength": 0.9, "form": "both", "ramp": "quadratic" });
    // A bed, with the operator that takes one.
    full["water"]["depth"] = json!(2.0);
    full["water"]["operator"] = json!("dense");
    full
}

/// A take-off's fields, which a landing cannot hold beside its touchdown.
const TAKE_OFF_ONLY: [&str; 3] = ["start", "motion", "rotation"];

/// `resolved_full` as a take-off: a `start` in place of the touchdown,
/// phases, a rotation, unilateral gear.
fn resolved_full_take_off() -> Value {
    let mut full = resolved_full();
    full.as_object_mut().unwrap().remove("touchdown");
    full["start"] = json!({ "x": -5.0, "vx": 0.0, "climb_out_height": 10.0 });
    full["motion"] = json!([{ "ax": 0.4, "until": { "time": 4.0 } }]);
    full["rotation"] = json!({ "speed": 1.0, "moment": 1.0, "duration": 0.5 });
    full["gear_contact"] = json!("unilateral");
    full["lift"]["reference_speed"] = json!(1.2);
    full
}

/// The incident waves that hold `path` (`waves.*`): regular waves with
/// every field (the wavelength in place of the period for
/// `waves.wavelength`), or a sea with every field for a sea's.
fn waves_for(path: &str) -> Value {
    let sea = [
        "waves.spectrum",
        "waves.significant_height",
        "waves.peak_period",
        "waves.gamma",
        "waves.components",
        "waves.seed",
    ];
    if sea.contains(&path) {
        json!({ "kind": "irregular", "spectrum": "jonswap", "significant_height": 0.02,
                "peak_period": 1.5, "gamma": 3.3, "components": 10, "seed": 1, "ramp": 3.0,
                "direction": "+x" })
    } else if path == "waves.wavelength" {
        json!({ "kind": "regular", "amplitude": 0.01, "wavelength": 3.5, "phase": 0.0,
                "ramp": 3.0, "direction": "+x" })
    } else {
        json!({ "kind": "regular", "amplitude": 0.01, "period": 1.5, "phase": 0.0,
                "ramp": 3.0, "direction": "+x" })
    }
}

/// The shipped plate (`floating_plate` in place of `floating_beam`).
const PLATE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/megafloat-plate.json");

/// The shipped plate with an aircraft (Endo and Yago's carriage).
const PLATE_LANDING: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/examples/plate-car-running-7.1.json"
);

/// Fields only a plate's landing holds: the aircraft's roll, its place
/// across the deck, the 3-D water's grid.
const PLATE_LANDING_ONLY: [&str; 6] = [
    "landing_beam.roll_inertia",
    "touchdown.y",
    "water.panel_size",
    "water.margin",
    "water.margin.x",
    "water.margin.y",
];

/// The plate landing resolved, with its roll and the margin per direction
/// where a path asks for them.
fn plate_landing_for(path: &str) -> Value {
    let mut doc = resolved(&parse(&std::fs::read_to_string(PLATE_LANDING).unwrap()).unwrap());
    doc["landing_beam"]["roll_inertia"] = json!(0.5);
    // Its zone fits its own margin only: without the margin it would not,
    // and the plate-only paths are probed one at a time.
    doc["water"]
        .as_object_mut()
        .unwrap()
        .remove("absorbing_zone");
    if path.starts_with("water.margin") {
        doc["water"]["margin"] = json!({ "x": 9.75, "y": 3.9 });
    }
    doc
}

/// The full document that holds `path`.
fn full_for(path: &str, landing: &Value, take_off: &Value) -> Value {
    let top = path.split('.').next().unwrap();
    if PLATE_LANDING_ONLY.contains(&path) {
        return plate_landing_for(path);
    }
    if top == "floating_plate" {
        return resolved(&parse(&std::fs::read_to_string(PLATE).unwrap()).unwrap());
    }
    if top == "waves" {
        let mut doc = landing.clone();
        doc["waves"] = waves_for(path);
        return doc;
    }
    if TAKE_OFF_ONLY.contains(&top) {
        take_off.clone()
    } else {
        landing.clone()
    }
}

/// Every property path of the schema (`water.density`, ...), recursively.
fn schema_paths(node: &Value, prefix: &str, out: &mut BTreeSet<String>) {
    if let Some(props) = node.get("properties").and_then(Value::as_object) {
        for (k, v) in props {
            let p = join(prefix, k);
            out.insert(p.clone());
            schema_paths(v, &p, out);
        }
    }
}

/// Every key path of a JSON document, recursively through objects.
fn value_paths(v: &Value, prefix: &str, out: &mut BTreeSet<String>) {
    if let Value::Object(m) = v {
        for (k, c) in m {
            let p = join(prefix, k);
            out.insert(p.clone());
            value_paths(c, &p, out);
        }
    }
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

/// The schema node describing `path`.
fn schema_node<'a>(schema: &'a Value, path: &str) -> &'a Value {
    path.split('.').fold(schema, |node, key| {
        node.get("properties")
            .and_then(|p| p.get(key))
            .unwrap_or_else(|| panic!("schema has no {path}"))
    })
}

/// The schema node of the object holding `path`, and the last key.
fn schema_parent<'a, 'p>(schema: &'a Value, path: &'p str) -> (&'a Value, &'p str) {
    match path.rsplit_once('.') {
        Some((parent, key)) => (schema_node(schema, parent), key),
        None => (schema, path),
    }
}

fn parent_mut<'a, 'p>(doc: &'a mut Value, path: &'p str) -> (&'a mut Map<String, Value>, &'p str) {
    let (parents, key) = match path.rsplit_once('.') {
        Some((p, k)) => (Some(p), k),
        None => (None, path),
    };
    let mut node = doc;
    if let Some(p) = parents {
        for part in p.split('.') {
            node = node
                .get_mut(part)
                .unwrap_or_else(|| panic!("document has no {path}"));
        }
    }
    (node.as_object_mut().expect("an object"), key)
}

fn set(doc: &mut Value, path: &str, v: Value) {
    let (m, k) = parent_mut(doc, path);
    m.insert(k.to_string(), v);
}

fn remove(doc: &mut Value, path: &str) {
    let (m, k) = parent_mut(doc, path);
    assert!(m.remove(k).is_some(), "document has no {path}");
}

fn type_names(node: &Value) -> Vec<String> {
    match node.get("type") {
        Some(Value::String(s)) => vec![s.clone()],
        Some(Value::Array(a)) => a
            .iter()
            .map(|t| t.as_str().expect("type name").to_string())
            .collect(),
        _ => vec![],
    }
}

/// The paper example as JSON, changed by `f`, as text.
fn paper_with(f: impl FnOnce(&mut Value)) -> String {
    let mut doc = read_json(PAPER);
    f(&mut doc);
    serde_json::to_string_pretty(&doc).expect("serialises")
}

// ------------------------------------------------------------- the schema

#[test]
fn schema_is_valid_draft_2020_12_with_titles_and_closed_objects() {
    let s = schema();
    jsonschema::draft202012::meta::validate(&s).expect("valid against the 2020-12 meta-schema");
    assert_eq!(s["$schema"], "https://json-schema.org/draft/2020-12/schema");
    for key in ["$id", "title", "description"] {
        assert!(
            s[key].as_str().is_some_and(|t| !t.is_empty()),
            "schema lacks {key}"
        );
    }
    assert_eq!(s["additionalProperties"], false);
    let mut paths = BTreeSet::new();
    schema_paths(&s, "", &mut paths);
    assert!(paths.len() > 40, "only {} paths", paths.len());
    for p in &paths {
        let node = schema_node(&s, p);
        for key in ["title", "description"] {
            let text = node[key].as_str().unwrap_or("");
            assert!(text.len() >= 10, "{p} has no proper {key}: {text:?}");
        }
        let types = type_names(node);
        assert!(!types.is_empty(), "{p} has no type");
        if types.iter().any(|t| t == "object") {
            assert_eq!(node["additionalProperties"], false, "{p} is an open object");
        }
        // Every quantity states its unit (or that it is a count or
        // dimensionless) in its title.
        if types.iter().any(|t| t == "number" || t == "integer") {
            let title = node["title"].as_str().unwrap();
            assert!(
                title.ends_with(')') && title.contains(" ("),
                "{p}: the title {title:?} states no unit"
            );
        }
    }
    // The decisions the switches stand for are cited.
    for (p, cite) in [
        ("water.wetted_surface", "D1"),
        ("water.gtilde_rule", "D3"),
        ("time.initial_state", "D2"),
        ("water.log_kernel_length", "D11"),
        ("water.free_surface_element_length", "D9"),
    ] {
        let d = schema_node(&s, p)["description"].as_str().unwrap();
        assert!(d.contains(cite), "{p} does not cite {cite}");
    }
}

#[test]
fn schema_validates_the_shipped_examples_and_their_resolved_forms() {
    let v = validator();
    // Every configuration in examples/ (the sweep specifications are
    // another format), as shipped and resolved.
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples");
    let mut paths: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path().to_string_lossy().into_owned())
        .filter(|p| p.ends_with(".json"))
        .filter(|p| {
            let d = read_json(p);
            d.get("floating_beam").is_some() || d.get("floating_plate").is_some()
        })
        .collect();
    paths.sort();
    assert!(paths.len() >= 13, "{paths:?}");
    for path in paths.iter().map(String::as_str) {
        let doc = read_json(path);
        let errors: Vec<String> = v.iter_errors(&doc).map(|e| e.to_string()).collect();
        assert!(errors.is_empty(), "{path}: {errors:?}");
        let text = std::fs::read_to_string(path).unwrap();
        let config = parse(&text).unwrap_or_else(|e| panic!("{path}: {e}"));
        let full = resolved(&config);
        let errors: Vec<String> = v.iter_errors(&full).map(|e| e.to_string()).collect();
        assert!(errors.is_empty(), "{path} resolved: {errors:?}");
    }
    // A minimal document (required fields only) is valid for both.
    let mut doc = read_json(PAPER);
    for p in [
        "$schema",
        "description",
        "water.wetted_surface",
        "water.gtilde_rule",
        "water.log_kernel_length",
        "time.newmark_alpha",
        "time.newmark_delta",
        "time.initial_state",
    ] {
        remove(&mut doc, p);
    }
    assert!(v.is_valid(&doc));
    parse(&doc.to_string()).expect("the minimal document is valid");
}

#[test]
fn schema_properties_are_exactly_the_struct_fields() {
    let s = schema();
    let mut in_schema = BTreeSet::new();
    schema_paths(&s, "", &mut in_schema);
    for config in [
        landing_fsi::plan::paper(),
        parse(&std::fs::read_to_string(CAR).unwrap()).unwrap(),
    ] {
        let mut in_struct = BTreeSet::new();
        value_paths(&resolved(&config), "", &mut in_struct);
        // Resolution fills every optional field in.
        for p in [
            "water.free_surface_element_length",
            "water.log_kernel_length",
            "output.floating_points",
            "output.landing_points",
        ] {
            assert!(in_struct.contains(p), "resolved config lacks {p}");
        }
        // `$schema` and `description` are serialised only when present,
        // and neither the paper nor the car holds a plate's landing fields.
        let mut expected = in_schema.clone();
        for p in PLATE_LANDING_ONLY {
            expected.remove(p);
        }
        for p in [
            "$schema",
            "description",
            "lift",
            "lift.fraction",
            "lift.law",
            "lift.reference_speed",
            "start",
            "start.x",
            "start.vx",
            "start.climb_out_height",
            "motion",
            "rotation",
            "rotation.speed",
            "rotation.moment",
            "rotation.duration",
            "time.rho_infinity",
            "touchdown.settled",
            "water.absorbing_zone",
            "water.absorbing_zone.length",
            "water.absorbing_zone.strength",
            "water.absorbing_zone.form",
            "water.absorbing_zone.ramp",
            "water.depth",
            "floating_plate",
            "floating_plate.length",
            "floating_plate.breadth",
            "floating_plate.thickness",
            "floating_plate.draft",
            "floating_plate.bending_stiffness",
            "floating_plate.poisson_ratio",
            "floating_plate.mass_per_area",
            "floating_plate.modes",
            "floating_plate.modes.x",
            "floating_plate.modes.y",
            "waves",
            "waves.kind",
            "waves.amplitude",
            "waves.period",
            "waves.wavelength",
            "waves.phase",
            "waves.ramp",
            "waves.direction",
            "waves.spectrum",
            "waves.significant_height",
            "waves.peak_period",
            "waves.gamma",
            "waves.components",
            "waves.seed",
        ] {
            if !in_struct.contains(p) {
                expected.remove(p);
            }
        }
        let only_schema: Vec<_> = expected.difference(&in_struct).collect();
        let only_struct: Vec<_> = in_struct.difference(&expected).collect();
        assert!(
            only_schema.is_empty() && only_struct.is_empty(),
            "schema only: {only_schema:?}; struct only: {only_struct:?}"
        );
    }
}

#[test]
fn schema_types_match_the_serialised_struct() {
    let s = schema();
    let full = resolved(&landing_fsi::plan::paper());
    let mut paths = BTreeSet::new();
    value_paths(&full, "", &mut paths);
    for p in &paths {
        let value = p
            .split('.')
            .fold(&full, |node, key| node.get(key).expect("present"));
        let node = schema_node(&s, p);
        let types = type_names(node);
        let has = |t: &str| types.iter().any(|x| x == t);
        match value {
            Value::Number(n) if n.is_u64() => {
                assert!(
                    has("integer") && !has("number"),
                    "{p}: a count, schema {types:?}"
                )
            }
            Value::Number(_) => assert!(has("number") && !has("integer"), "{p}: {types:?}"),
            Value::String(text) => {
                assert!(has("string"), "{p}: {types:?}");
                if let Some(e) = node.get("enum") {
                    assert!(
                        e.as_array().unwrap().contains(value),
                        "{p}: {text} not in {e}"
                    );
                }
            }
            Value::Array(a) => {
                assert!(has("array"), "{p}: {types:?}");
                assert!(a.iter().all(Value::is_f64));
                assert_eq!(node["items"]["type"], "number", "{p}");
            }
            // The gear is the paper's object or an array of units.
            Value::Object(_) if p == "gear" => assert_eq!(types, ["object", "array"], "{p}"),
            Value::Object(_) => assert_eq!(types, ["object"], "{p}"),
            other => panic!("{p}: unexpected {other}"),
        }
    }
    // The enums list exactly the variants serde knows.
    for (p, variants) in [
        (
            "water.wetted_surface",
            &["draft", "waterline", "closed"][..],
        ),
        ("water.gtilde_rule", &["exact", "centre"][..]),
        ("time.initial_state", &["consistent", "paper"][..]),
    ] {
        assert_eq!(schema_node(&s, p)["enum"], json!(variants), "{p}");
        for v in variants {
            let text = paper_with(|d| set(d, p, json!(v)));
            assert!(parse(&text).is_ok(), "{p} = {v} refused");
        }
    }
}

#[test]
fn schema_required_and_defaults_agree_with_serde() {
    let s = schema();
    let landing = resolved_full();
    let take_off = resolved_full_take_off();
    let mut paths = BTreeSet::new();
    schema_paths(&s, "", &mut paths);
    let mut defaults = 0;
    for p in &paths {
        // generalized-α's parameter cannot sit beside Newmark's: below.
        if p == "time.rho_infinity" {
            continue;
        }
        let (parent, key) = schema_parent(&s, p);
        // A landing needs its touchdown (the schema's oneOf with `start`)
        // and touchdown.ax (or motion's phases, which a rule checks).
        let required = parent["required"]
            .as_array()
            .is_some_and(|r| r.contains(&json!(key)))
            || p == "touchdown"
            || p == "touchdown.ax"
            // ... as a take-off its start, in its place,
            || p == "start"
            // ... and a take-off its phases (a rule: `start` needs a motion).
            || p == "motion"
            // The aircraft, but for a platform in waves alone (the schema's
            // oneOf; a rule).
            || p == "landing_beam"
            || p == "gear"
            // The platform: a beam with its 2-D water's counts, or a plate
            // (the schema's oneOf; a rule).
            || p == "floating_beam"
            || p == "floating_plate"
            || p == "water.interface_elements"
            || p == "water.free_surface_elements_per_side"
            // Each kind of waves its own fields (the schema's if/then), a
            // regular wave its period or wavelength (a rule).
            || [
                "waves.amplitude",
                "waves.period",
                "waves.wavelength",
                "waves.spectrum",
                "waves.significant_height",
                "waves.peak_period",
            ]
            .contains(&p.as_str());
        let full = full_for(p, &landing, &take_off);
        let mut without = full.clone();
        // Written only when true: put the default in to take it out.
        if p == "touchdown.settled" {
            set(&mut without, p, json!(false));
        }
        remove(&mut without, p);
        let parsed = parse(&without.to_string());
        assert_eq!(
            parsed.is_ok(),
            !required,
            "{p}: schema says required = {required}, Rust says {parsed:?}"
        );
        if let Some(d) = schema_node(&s, p).get("default") {
            defaults += 1;
            let mut with = full.clone();
            set(&mut with, p, d.clone());
            let explicit = parse(&with.to_string());
            assert_eq!(
                parsed, explicit,
                "{p}: omitting it is not the same as writing the schema's default {d}"
            );
        }
    }
    let full = landing;
    assert_eq!(
        defaults, 15,
        "defaults: wetted_surface, gtilde_rule, scheme, α, δ, initial_state, output, landing_points, gear_contact, pitch, pitch_rate, settled, lift.fraction, start.vx, touchdown.y"
    );
    // time.rho_infinity: optional beside time.scheme = "generalized-alpha",
    // and omitting it is the documented 0.8.
    let mut alpha = full.clone();
    let time = alpha["time"].as_object_mut().unwrap();
    time.remove("newmark_alpha");
    time.remove("newmark_delta");
    time.insert("scheme".into(), json!("generalized-alpha"));
    let omitted = parse(&alpha.to_string()).expect("ρ∞ is optional");
    alpha["time"]["rho_infinity"] = json!(0.8);
    assert_eq!(parse(&alpha.to_string()).unwrap(), omitted);
    assert_eq!(
        omitted.time.rho_infinity,
        Some(landing_fsi::config::DEFAULT_RHO_INFINITY)
    );
}

/// The rules of `Config::problems` that concern one field alone.
const SINGLE_FIELD_RULES: [&str; 7] = [
    "must be a finite number > 0",
    "must be a finite number ≥ 0",
    "must be between 3 and 200",
    "must be between 2 and 200",
    "must be at least 10",
    "must be at least 2",
    "must be at least 1/2",
];

/// For every field and a spread of probe values: whatever serde refuses
/// (types, enums, unknown fields, nulls) the schema refuses too, and
/// whatever the schema refuses `Config::from_json` refuses too, and every
/// refusal under a single-field rule the schema makes as well; so the
/// schema is neither looser on structure or bounds nor stricter than the
/// code.
#[test]
fn schema_is_as_strict_as_serde_and_no_stricter_than_validation() {
    let v = validator();
    let s = schema();
    let landing = resolved_full();
    let take_off = resolved_full_take_off();
    let full = landing.clone();
    let mut paths = BTreeSet::new();
    schema_paths(&s, "", &mut paths);
    let probes = [
        json!(0),
        json!(-1),
        json!(-0.25),
        json!(0.0),
        json!(0.5),
        json!(2.5),
        json!(3),
        json!(17),
        json!(201),
        json!(1000000),
        json!("closed"),
        json!("centre"),
        json!("paper"),
        json!("bogus"),
        Value::Null,
        json!(true),
        json!([0.0, 1.0]),
        json!([0.0, "a"]),
        json!({}),
        json!({ "bogus": 1 }),
    ];
    let mut checked = 0;
    let mut refused_by_schema = 0;
    let mut single_field = 0;
    for p in &paths {
        // Each of the field's own bounds, and either side of it.
        let node = schema_node(&s, p);
        let integer = type_names(node).iter().any(|t| t == "integer");
        let mut field_probes = probes.to_vec();
        for key in ["minimum", "exclusiveMinimum", "maximum"] {
            if let Some(b) = node.get(key).and_then(Value::as_f64) {
                if integer {
                    let b = b as i64;
                    field_probes.extend([json!(b - 1), json!(b), json!(b + 1)]);
                } else {
                    field_probes.extend([json!(b - 1e-6), json!(b), json!(b + 1e-6)]);
                }
            }
        }
        for probe in &field_probes {
            let mut doc = full_for(p, &landing, &take_off);
            set(&mut doc, p, probe.clone());
            let serde_ok = serde_json::from_value::<Config>(doc.clone()).is_ok();
            let parsed = parse(&doc.to_string());
            let config_ok = parsed.is_ok();
            let schema_ok = v.is_valid(&doc);
            // A rule on this field alone is one the schema expresses too.
            if let Err(errors) = &parsed {
                if let [e] = &errors.0[..] {
                    if e.path == *p && SINGLE_FIELD_RULES.iter().any(|r| e.rule.starts_with(r)) {
                        assert!(!schema_ok, "{p} = {probe}: the schema misses `{e}`");
                        single_field += 1;
                    }
                }
            }
            assert!(
                serde_ok || !schema_ok,
                "{p} = {probe}: serde refuses it but the schema accepts it"
            );
            assert!(
                schema_ok || !config_ok,
                "{p} = {probe}: the schema refuses it but landing-fsi accepts it"
            );
            checked += 1;
            refused_by_schema += usize::from(!schema_ok);
        }
    }
    assert!(checked > 800);
    assert!(
        single_field > 50,
        "only {single_field} single-field refusals"
    );
    assert!(refused_by_schema > checked / 2);
    // An unknown key in every object is refused by both.
    let mut objects = vec![String::new()];
    objects.extend(
        paths
            .iter()
            .filter(|p| type_names(schema_node(&s, p)).iter().any(|t| t == "object"))
            .cloned(),
    );
    // The root, the six sections, the gear (object form), the lift, the
    // absorbing zone, a take-off's start and rotation, the waves, the
    // plate with its modes per direction, and its water's margin per
    // direction.
    assert_eq!(objects.len(), 16);
    for o in &objects {
        let mut doc = full_for(o, &full, &take_off);
        set(&mut doc, &join(o, "bogus"), json!(1));
        assert!(!v.is_valid(&doc), "schema accepts an unknown key in {o:?}");
        assert!(serde_json::from_value::<Config>(doc).is_err());
    }
}

#[test]
fn schema_rejects_bad_documents() {
    let v = validator();
    let cases: Vec<(&str, String)> = vec![
        (
            "unknown top-level field",
            paper_with(|d| set(d, "colour", json!("red"))),
        ),
        (
            "unknown nested field",
            paper_with(|d| set(d, "gear.colour", json!("red"))),
        ),
        (
            "string for a number",
            paper_with(|d| set(d, "gravity", json!("9.8"))),
        ),
        (
            "fraction for a count",
            paper_with(|d| set(d, "landing_beam.modes", json!(16.5))),
        ),
        (
            "negative length",
            paper_with(|d| set(d, "floating_beam.length", json!(-15.0))),
        ),
        (
            "zero length",
            paper_with(|d| set(d, "landing_beam.length", json!(0))),
        ),
        (
            "zero time step",
            paper_with(|d| set(d, "time.step", json!(0.0))),
        ),
        (
            "negative damping",
            paper_with(|d| set(d, "gear.damping", json!(-1.0))),
        ),
        (
            "unknown enum value",
            paper_with(|d| set(d, "water.wetted_surface", json!("wet"))),
        ),
        (
            "missing field",
            paper_with(|d| remove(d, "floating_beam.draft")),
        ),
        ("missing section", paper_with(|d| remove(d, "time"))),
        (
            "too few modes",
            paper_with(|d| set(d, "floating_beam.modes", json!(2))),
        ),
        (
            "Newmark δ below 1/2",
            paper_with(|d| set(d, "time.newmark_delta", json!(0.4))),
        ),
        ("not an object", "[1, 2]".to_string()),
    ];
    for (what, text) in &cases {
        let doc: Value = serde_json::from_str(text).unwrap();
        assert!(!v.is_valid(&doc), "schema accepts a document with {what}");
        assert!(
            parse(text).is_err(),
            "landing-fsi accepts a document with {what}"
        );
    }
}

// ------------------------------------------------------ the §7.1 example

#[test]
fn car_running_example_reads_the_paper_per_unit_width() {
    let text = std::fs::read_to_string(CAR).unwrap();
    let c = parse(&text).expect("the §7.1 example is valid");
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
    let (fb, lb, w) = (&c.floating_beam, &c.landing_beam, &c.water);
    assert!(close(fb.length, 9.75) && close(fb.thickness, 0.0545) && close(fb.draft, 0.0163));
    // Table 1 and the carriage, divided by the 1.95 m breadth.
    assert!(close(fb.bending_stiffness * 1.95, 17530.0));
    assert!(close(lb.mass_per_length * lb.length * 1.95, 6.91));
    assert!(close(fb.mass_per_length, w.density * fb.draft));
    assert!(close(lb.bending_stiffness, 2e10) && close(c.gear.single().unwrap().stiffness, 2e10));
    assert_eq!(c.gear.single().unwrap().damping, 0.0);
    assert_eq!((lb.modes, fb.modes), (16, 16));
    assert_eq!(
        (w.interface_elements, w.free_surface_elements_per_side),
        (40, 1000)
    );
    // The paper's fluid surface: 50 × 9.75 m in all.
    let span = fb.length
        + 2.0 * w.free_surface_elements_per_side as f64 * w.free_surface_element_length.unwrap();
    assert!(close(span, 50.0 * 9.75), "span {span}");
    // Constant towing, set down with no vertical speed and no preload.
    let t = &c.touchdown;
    assert_eq!((t.vx, t.vz, t.ax), (0.61, 0.0, Some(0.0)));
    assert!(close(
        t.z - 0.5 * fb.thickness,
        c.gear.single().unwrap().free_length
    ));
    assert!(t.x < -0.8 * 0.5 * fb.length, "start near the left end");
    let (lo, hi) = landing_fsi::structure::motion::Motion::of(&c).range(c.time.end);
    assert!(-0.5 * fb.length <= lo && hi <= 0.5 * fb.length);
    assert!(close(hi - lo, 12.0 * 0.61));
    assert_eq!(c.steps(), 1000);
    assert!(close(c.time.step, 0.012) && close(c.time.end, 12.0));
    // Z1, Z3, Z5, Z7, Z9: five evenly spaced points, symmetric about the middle.
    let pts = c.output.floating_points.as_ref().unwrap();
    assert_eq!(pts.len(), 5);
    let gap = pts[1] - pts[0];
    assert!(gap > 0.0 && pts.windows(2).all(|p| close(p[1] - p[0], gap)));
    assert!(close(pts[0], -pts[4]) && pts[2] == 0.0);
    let description = c.description.as_deref().unwrap();
    for needle in ["1.95", "16.3", "Z1, Z3, Z5, Z7, Z9", "-4.375"] {
        assert!(description.contains(needle), "description lacks {needle}");
    }
}

// ------------------------------------------------------------ the binary

/// A uniquely named file in the temporary directory, removed on drop.
struct TempFile(PathBuf);

impl TempFile {
    fn new(tag: &str, contents: &str) -> TempFile {
        static N: AtomicUsize = AtomicUsize::new(0);
        let n = N.fetch_add(1, Ordering::SeqCst);
        let path = std::env::temp_dir().join(format!(
            "landing-fsi-config-test-{}-{n}-{tag}.json",
            std::process::id()
        ));
        std::fs::write(&path, contents).expect("writing a temporary file");
        TempFile(path)
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

struct Outcome {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

fn landing_fsi(args: &[&str]) -> Outcome {
    let out = Command::new(BIN)
        .args(args)
        .output()
        .expect("runs landing-fsi");
    Outcome {
        code: out.status.code(),
        stdout: String::from_utf8(out.stdout).expect("utf-8 stdout"),
        stderr: String::from_utf8(out.stderr).expect("utf-8 stderr"),
    }
}

fn check_path(path: &Path) -> Outcome {
    landing_fsi(&["check", path.to_str().expect("utf-8 path")])
}

/// `check` on `contents` must refuse with exit code 2, print nothing on
/// stdout, and say on stderr which file and every one of `needles`.
fn refused(tag: &str, contents: &str, needles: &[&str]) {
    let file = TempFile::new(tag, contents);
    let out = check_path(&file.0);
    assert_eq!(
        out.code,
        Some(2),
        "{tag}: exit code; stderr: {}",
        out.stderr
    );
    assert!(
        out.stdout.is_empty(),
        "{tag}: printed a report: {}",
        out.stdout
    );
    let name = format!("error: {}: ", file.0.display());
    assert!(
        out.stderr.contains(&name),
        "{tag}: stderr does not name the file: {}",
        out.stderr
    );
    for n in needles {
        assert!(
            out.stderr.contains(n),
            "{tag}: stderr lacks {n:?}: {}",
            out.stderr
        );
    }
}

#[test]
fn check_refuses_structural_errors() {
    refused(
        "unknown-field",
        &paper_with(|d| set(d, "floating_beam.colour", json!("red"))),
        &["floating_beam.colour", "unknown field `colour`"],
    );
    refused(
        "unknown-top-level-field",
        &paper_with(|d| set(d, "colour", json!("red"))),
        &["colour: unknown field `colour`", "expected one of"],
    );
    refused(
        "wrong-type",
        &paper_with(|d| set(d, "gear.stiffness", json!("stiff"))),
        &[
            "gear.stiffness",
            "\"stiff\"",
            "invalid type",
            "expected f64",
        ],
    );
    refused(
        "fractional-count",
        &paper_with(|d| set(d, "water.interface_elements", json!(40.5))),
        &["water.interface_elements", "40.5", "expected usize"],
    );
    refused(
        "negative-count",
        &paper_with(|d| set(d, "landing_beam.modes", json!(-16))),
        &["landing_beam.modes", "-16", "expected usize"],
    );
    refused(
        "unknown-variant",
        &paper_with(|d| set(d, "water.gtilde_rule", json!("midpoint"))),
        &[
            "water.gtilde_rule",
            "unknown variant `midpoint`",
            "`exact`",
            "`centre`",
        ],
    );
    refused(
        "missing-field",
        &paper_with(|d| remove(d, "floating_beam.draft")),
        &["floating_beam: missing field `draft`"],
    );
    refused(
        "missing-section",
        &paper_with(|d| remove(d, "time")),
        &["(document): missing field `time`"],
    );
    refused(
        "null-for-required-number",
        &paper_with(|d| set(d, "gravity", Value::Null)),
        &["gravity", "invalid type: null", "expected f64"],
    );
}

#[test]
fn check_refuses_non_finite_numbers() {
    let text = paper_with(|_| {}).replacen("9.8", "1e999", 1);
    assert!(text.contains("\"gravity\": 1e999"), "{text}");
    refused(
        "non-finite-gravity",
        &text,
        &["gravity = 1e999", "number out of range"],
    );
    let text = paper_with(|d| set(d, "floating_beam.draft", json!(1234.5))).replacen(
        "1234.5",
        "-2.5e+400",
        1,
    );
    refused(
        "non-finite-draft",
        &text,
        &["floating_beam.draft = -2.5e+400", "number out of range"],
    );
}

#[test]
fn check_refuses_non_positive_quantities() {
    for (path, value, shown) in [
        ("floating_beam.length", json!(-15.0), "-15"),
        ("floating_beam.length", json!(0.0), "0"),
        ("floating_beam.thickness", json!(-0.1), "-0.1"),
        ("landing_beam.length", json!(0), "0"),
        ("landing_beam.bending_stiffness", json!(0.0), "0"),
        ("floating_beam.bending_stiffness", json!(-2000.0), "-2000"),
        ("landing_beam.mass_per_length", json!(-20.0), "-20"),
        ("water.density", json!(0.0), "0"),
        ("gravity", json!(-9.8), "-9.8"),
        ("gear.free_length", json!(0.0), "0"),
        ("time.step", json!(0.0), "0"),
        ("time.step", json!(-0.005), "-0.005"),
        ("time.end", json!(-5.0), "-5"),
        ("water.log_kernel_length", json!(0.0), "0"),
        ("water.free_surface_element_length", json!(-0.375), "-0.375"),
    ] {
        refused(
            &format!("{path}-{shown}"),
            &paper_with(|d| set(d, path, value)),
            &[&format!("{path} = {shown}: must be a finite number > 0")],
        );
    }
    for path in ["gear.stiffness", "gear.damping"] {
        refused(
            &format!("{path}-negative"),
            &paper_with(|d| set(d, path, json!(-1.0))),
            &[&format!("{path} = -1: must be a finite number ≥ 0")],
        );
    }
    // Every problem is reported, not just the first.
    refused(
        "several",
        &paper_with(|d| {
            set(d, "gravity", json!(-1.0));
            set(d, "water.density", json!(0.0));
            set(d, "time.step", json!(-1.0));
        }),
        &["gravity = -1", "water.density = 0", "time.step = -1"],
    );
}

#[test]
fn check_refuses_bad_discretisation() {
    refused(
        "too-few-landing-modes",
        &paper_with(|d| set(d, "landing_beam.modes", json!(1))),
        &["landing_beam.modes = 1: must be between 2 and 200"],
    );
    refused(
        "too-many-floating-modes",
        &paper_with(|d| set(d, "floating_beam.modes", json!(201))),
        &["floating_beam.modes = 201: must be between 3 and 200"],
    );
    refused(
        "interface-elements-below-modes",
        &paper_with(|d| set(d, "water.interface_elements", json!(8))),
        &[
            "water.interface_elements = 8",
            "at least floating_beam.modes = 16",
        ],
    );
    refused(
        "interface-elements-below-4",
        &paper_with(|d| {
            set(d, "floating_beam.modes", json!(3));
            set(d, "water.interface_elements", json!(3));
        }),
        &["water.interface_elements = 3: must be at least 4"],
    );
    refused(
        "free-surface-elements",
        &paper_with(|d| set(d, "water.free_surface_elements_per_side", json!(9))),
        &["water.free_surface_elements_per_side = 9: must be at least 10"],
    );
    refused(
        "end-before-one-step",
        &paper_with(|d| set(d, "time.end", json!(0.001))),
        &["time.end = 0.001: must be at least one time.step = 0.005"],
    );
    refused(
        "newmark-alpha",
        &paper_with(|d| set(d, "time.newmark_alpha", json!(0.2))),
        &[
            "time.newmark_alpha = 0.2",
            "(δ + 1/2)²/4 = 0.25",
            "unconditional stability",
        ],
    );
    refused(
        "newmark-alpha-for-delta",
        &paper_with(|d| set(d, "time.newmark_delta", json!(0.6))),
        &[
            "time.newmark_alpha = 0.25",
            "(δ + 1/2)²/4 = 0.3025",
            "for δ = 0.6",
        ],
    );
    refused(
        "newmark-delta",
        &paper_with(|d| set(d, "time.newmark_delta", json!(0.4))),
        &[
            "time.newmark_delta = 0.4: must be at least 1/2",
            "unconditionally stable",
        ],
    );
    refused(
        "landing-points",
        &paper_with(|d| set(d, "output", json!({ "landing_points": 1 }))),
        &["output.landing_points = 1: must be at least 2"],
    );
    refused(
        "floating-point-off-the-beam",
        &paper_with(|d| set(d, "output", json!({ "floating_points": [0.0, 7.6] }))),
        &[
            "output.floating_points[1] = 7.6: must lie on the floating beam",
            "[-7.5, 7.5]",
        ],
    );
}

#[test]
fn check_refuses_physically_inconsistent_cases() {
    refused(
        "contact-leaves-deck",
        &paper_with(|d| {
            set(d, "touchdown.vx", json!(5.0));
            set(d, "touchdown.ax", json!(0.0));
        }),
        &[
            "touchdown = x -2.5 vx 5 ax 0",
            "the contact point leaves the deck",
            "X = 22.500000 m",
            "[-7.5, 7.5]",
            "time.end = 5",
        ],
    );
    refused(
        "contact-leaves-deck-backwards",
        &paper_with(|d| {
            set(d, "touchdown.vx", json!(-2.0));
            set(d, "touchdown.ax", json!(-0.4));
        }),
        &[
            "touchdown = x -2.5 vx -2 ax -0.4",
            "leaves the deck",
            "X = -17.500000 m",
        ],
    );
    refused(
        "touchdown-off-deck",
        &paper_with(|d| {
            set(d, "touchdown.x", json!(-8.0));
            set(d, "touchdown.vx", json!(0.0));
        }),
        &["touchdown = x -8 vx 0 ax -0.4", "leaves the deck"],
    );
    refused(
        "buoyancy",
        &paper_with(|d| set(d, "floating_beam.mass_per_length", json!(40.0))),
        &[
            "floating_beam.mass_per_length = 40",
            "must equal water.density × floating_beam.draft = 50",
            "floating equilibrium",
        ],
    );
    refused(
        "z-below-deck",
        &paper_with(|d| set(d, "touchdown.z", json!(0.04))),
        &[
            "touchdown.z = 0.04: must be above the deck",
            "thickness/2 = 0.05",
        ],
    );
    refused(
        "z-on-deck",
        &paper_with(|d| set(d, "touchdown.z", json!(0.05))),
        &["touchdown.z = 0.05: must be above the deck"],
    );
    refused(
        "draft-above-thickness",
        &paper_with(|d| {
            set(d, "floating_beam.draft", json!(0.2));
            set(d, "floating_beam.mass_per_length", json!(200.0));
        }),
        &["floating_beam.draft = 0.2: must not exceed floating_beam.thickness = 0.1"],
    );
}

#[test]
fn check_refuses_missing_and_malformed_files() {
    let missing = std::env::temp_dir().join(format!(
        "landing-fsi-config-test-{}-does-not-exist.json",
        std::process::id()
    ));
    assert!(!missing.exists());
    let out = check_path(&missing);
    assert_eq!(out.code, Some(2), "{}", out.stderr);
    assert!(out.stdout.is_empty());
    assert!(
        out.stderr
            .contains(&format!("error: cannot read {}", missing.display())),
        "{}",
        out.stderr
    );
    let paper = paper_with(|_| {});
    refused(
        "truncated",
        &paper[..paper.len() / 2],
        &["(document)", "EOF while parsing", "at line"],
    );
    refused("empty", "", &["(document): EOF while parsing a value"]);
    refused(
        "syntax",
        "{\n  \"gravity\": 9.8\n  \"time\": {}\n}",
        &["(document)", "expected `,` or `}` at line 3 column 3"],
    );
    refused(
        "trailing",
        &format!("{paper}\n{{\"gravity\": -1}}"),
        &["(document): trailing characters at line"],
    );
    refused(
        "not-an-object",
        "[1, 2]",
        &["(document): invalid type: array, expected a JSON object"],
    );
    // serde would read a struct written as an array positionally.
    refused(
        "positional-section",
        &paper_with(|d| set(d, "gear", json!([2.0e4, 1.0e4, 0.1]))),
        &["gear[0]: invalid type: floating point `20000.0`, expected a gear unit object"],
    );
    let positional = paper_with(|d| {
        let doc = d.clone();
        *d = Value::Array(
            [
                "$schema",
                "description",
                "gravity",
                "landing_beam",
                "floating_beam",
                "gear",
                "touchdown",
                "water",
                "time",
            ]
            .iter()
            .map(|k| doc[*k].clone())
            .collect(),
        );
    });
    refused(
        "positional-document",
        &positional,
        &["(document): invalid type: array, expected a JSON object"],
    );
}

#[test]
fn check_accepts_the_paper_case() {
    let out = landing_fsi(&["check", PAPER]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    assert!(out.stderr.is_empty(), "{}", out.stderr);
    assert!(out.stdout.contains("N = 2040"), "{}", out.stdout);
    assert!(
        out.stdout
            .contains("stops at t = 5.000000 s at X = 2.500000 m"),
        "{}",
        out.stdout
    );
    assert!(out.stdout.contains("balanced"));
    // No file: the embedded copy of the same case.
    let default = landing_fsi(&["check"]);
    assert_eq!(default.code, Some(0));
    assert_eq!(default.stdout, out.stdout);

    let out = landing_fsi(&["check", "--json", PAPER]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let report: Value = serde_json::from_str(&out.stdout).expect("--json prints JSON");
    assert_eq!(report["elements"], 2040);
    assert_eq!(report["free_surface_per_side"], 1000);
    assert_eq!(report["interface_elements"], 40);
    assert_eq!(report["side_elements"], 0);
    assert_eq!(report["steps"], 1000);
    let near = |v: &Value, x: f64| v.as_f64().is_some_and(|v| (v - x).abs() < 1e-9);
    assert!(near(&report["stop_time"], 5.0), "{}", report["stop_time"]);
    assert!(near(&report["final_x"], 2.5), "{}", report["final_x"]);
    assert_eq!(report["buoyancy_balanced"], true);
}

#[test]
fn check_accepts_the_car_running_case() {
    let out = landing_fsi(&["check", CAR]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    assert!(out.stdout.contains("N = 2040"), "{}", out.stdout);
    assert!(
        out.stdout.contains("still rolling at the end"),
        "{}",
        out.stdout
    );
    let out = landing_fsi(&["check", "--json", CAR]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let r: Value = serde_json::from_str(&out.stdout).expect("--json prints JSON");
    assert_eq!(r["elements"], 2040);
    assert_eq!(r["steps"], 1000);
    assert!(r["stop_time"].is_null(), "a_X = 0: it never stops");
    let (lo, hi) = (
        r["contact_range"][0].as_f64().unwrap(),
        r["contact_range"][1].as_f64().unwrap(),
    );
    assert!(-4.875 <= lo && hi <= 4.875, "contact {lo}..{hi}");
    assert!((hi - 2.945).abs() < 1e-9, "final X {hi}");
    assert_eq!(r["buoyancy_balanced"], true);
    assert_eq!(r["ends_unreached"], true);
}

/// `config` writes a new case without the paper's description, with a
/// `$schema` that resolves from anywhere: the absolute path of the schema
/// file (here the source tree's), byte for byte the schema on disk. A given
/// file keeps its own description.
#[test]
fn a_new_case_has_no_paper_text_and_an_absolute_schema() {
    let out = landing_fsi(&["config"]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let doc: Value = serde_json::from_str(&out.stdout).unwrap();
    assert!(doc.get("description").is_none(), "{}", out.stdout);
    let schema = std::path::PathBuf::from(doc["$schema"].as_str().expect("$schema"));
    assert!(schema.is_absolute(), "{}", schema.display());
    let here = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("schemas/config.schema.json");
    assert_eq!(
        std::fs::read(&schema).unwrap(),
        std::fs::read(here).unwrap()
    );
    let out = landing_fsi(&["config", CAR]);
    let doc: Value = serde_json::from_str(&out.stdout).unwrap();
    let car: Value = serde_json::from_str(&std::fs::read_to_string(CAR).unwrap()).unwrap();
    assert_eq!(doc["description"], car["description"]);
    assert!(std::path::Path::new(doc["$schema"].as_str().unwrap()).is_absolute());
}

#[test]
fn printed_config_is_valid_against_the_schema() {
    let v = validator();
    for args in [&["config"][..], &["config", CAR][..]] {
        let out = landing_fsi(args);
        assert_eq!(out.code, Some(0), "{}", out.stderr);
        let doc: Value = serde_json::from_str(&out.stdout).expect("config prints JSON");
        let errors: Vec<String> = v.iter_errors(&doc).map(|e| e.to_string()).collect();
        assert!(errors.is_empty(), "{args:?}: {errors:?}");
        let again = Config::from_json(&out.stdout)
            .and_then(landing_fsi::plan::resolve)
            .expect("the printed config reads back");
        assert_eq!(
            serde_json::to_value(landing_fsi::plan::written(&again)).unwrap(),
            doc,
            "{args:?}: printing is not a fixed point"
        );
    }
}

/// The meaning of a configuration without its words: resolved, with
/// `description` and `$schema` cleared.
fn meaning(text: &str) -> Config {
    let mut c = Config::from_json(text)
        .and_then(landing_fsi::plan::resolve)
        .expect("valid");
    c.description = None;
    c.schema = None;
    c
}

/// `config` leaves out the defaults that follow from other fields or from
/// the time scheme, so that a written case follows edits: the new case
/// resolves to the paper's §7.2 configuration exactly; `time.scheme`
/// alone switches it to generalized-α (ρ∞ 0.8); a 60 m beam gets output
/// points at its ends, quarter points and middle (±30, ±15, 0 m), not the
/// paper's ±7.5 m; values the input sets away from their defaults are kept.
#[test]
fn a_written_case_follows_edits() {
    let out = landing_fsi(&["config"]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let doc: Value = serde_json::from_str(&out.stdout).unwrap();
    assert_eq!(
        meaning(&out.stdout),
        meaning(landing_fsi::config::PAPER_7_2)
    );
    for (section, key) in [
        ("output", "floating_points"),
        ("time", "newmark_alpha"),
        ("time", "newmark_delta"),
        ("water", "free_surface_element_length"),
        ("water", "operator"),
    ] {
        assert!(
            doc[section].get(key).is_none(),
            "{section}.{key}: {}",
            out.stdout
        );
    }
    // The paper's own choice of R0 = 1 m (D11) is not the default span: kept.
    assert_eq!(doc["water"]["log_kernel_length"], 1.0);
    assert_eq!(doc["time"]["scheme"], "newmark");

    let mut alpha = doc.clone();
    alpha["time"]["scheme"] = json!("generalized-alpha");
    let c = parse(&alpha.to_string()).expect("switched by time.scheme alone");
    assert_eq!(
        c.time.scheme_kind(),
        landing_fsi::config::TimeSchemeKind::GeneralizedAlpha { rho_infinity: 0.8 }
    );
    let mut long = doc.clone();
    long["floating_beam"]["length"] = json!(60.0);
    let c = parse(&long.to_string()).unwrap();
    assert_eq!(
        c.output.floating_points.as_deref(),
        Some(&[-30.0, -15.0, 0.0, 15.0, 30.0][..])
    );
    assert_eq!(c.water.free_surface_element_length, Some(1.5));

    // Set away from the defaults: written as given.
    let mut own: Value = serde_json::from_str(landing_fsi::config::PAPER_7_2).unwrap();
    own["time"]["newmark_delta"] = json!(0.6);
    own["time"]["newmark_alpha"] = json!(0.3025);
    own["output"] = json!({ "floating_points": [-1.0, 0.0, 1.0] });
    own["water"]["operator"] = json!("dense");
    own["water"]["free_surface_element_length"] = json!(0.3);
    own["water"]
        .as_object_mut()
        .unwrap()
        .remove("log_kernel_length");
    let path =
        std::env::temp_dir().join(format!("landing-fsi-written-{}.json", std::process::id()));
    std::fs::write(&path, own.to_string()).unwrap();
    let out = landing_fsi(&["config", path.to_str().unwrap()]);
    std::fs::remove_file(&path).ok();
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let doc: Value = serde_json::from_str(&out.stdout).unwrap();
    assert_eq!(doc["time"]["newmark_delta"], 0.6);
    assert_eq!(doc["time"]["newmark_alpha"], 0.3025);
    assert_eq!(doc["output"]["floating_points"], json!([-1.0, 0.0, 1.0]));
    assert_eq!(doc["water"]["operator"], "dense");
    assert_eq!(doc["water"]["free_surface_element_length"], 0.3);
    // R0 absent: the span (15 + 2 · 1000 · 0.3 = 615 m), derived, left out.
    assert!(
        doc["water"].get("log_kernel_length").is_none(),
        "{}",
        out.stdout
    );
    assert_eq!(meaning(&out.stdout), meaning(&own.to_string()));
}
