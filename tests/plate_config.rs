//! The platform as a plate in the configuration and the command line
//! (issue 26, its structure): `floating_plate` in place of `floating_beam`,
//! its rules, `check`'s dry modes, and `run`'s refusal while the 3-D water
//! is still to come.

mod common;

use common::{bin, temp_path};
use landing_fsi::structure::beam_modes::BeamModes;
use landing_fsi::Config;
use serde_json::{json, Value};
use std::f64::consts::PI;

const PLATE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/megafloat-plate.json");
const PAPER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/paper-7.2.json");

fn doc(path: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The errors `Config::from_json` and the resolution give, as `path: rule`.
fn errors(d: &Value) -> Vec<String> {
    match Config::from_json(&d.to_string()).and_then(landing_fsi::plan::resolve) {
        Ok(_) => vec![],
        Err(e) => e.0.iter().map(|e| e.to_string()).collect(),
    }
}

fn refused_with(d: &Value, path: &str, words: &str) {
    let e = errors(d);
    assert!(
        e.iter().any(|e| e.starts_with(path) && e.contains(words)),
        "want {path} … {words}, got {e:?}"
    );
}

#[test]
fn the_shipped_plate_is_valid_and_round_trips_through_config() {
    assert!(errors(&doc(PLATE)).is_empty());
    let out = bin().args(["config", PLATE]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let written: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(written.get("floating_beam").is_none(), "{written}");
    assert!(written["water"].get("interface_elements").is_none());
    let a = Config::from_json(&written.to_string()).and_then(landing_fsi::plan::resolve);
    let b = Config::from_json(&doc(PLATE).to_string()).and_then(landing_fsi::plan::resolve);
    let (mut a, mut b) = (a.unwrap(), b.unwrap());
    // `config` points `$schema` at the installed schema's absolute path.
    a.schema = None;
    b.schema = None;
    assert_eq!(a, b);
}

#[test]
fn a_platform_is_a_beam_or_a_plate_never_both_nor_neither() {
    let mut both = doc(PLATE);
    both["floating_beam"] = doc(PAPER)["floating_beam"].clone();
    refused_with(&both, "floating_plate", "cannot stand beside floating_beam");
    let mut neither = doc(PLATE);
    neither.as_object_mut().unwrap().remove("floating_plate");
    refused_with(&neither, "floating_beam", "is required");
    // A beam's water needs its element counts; a plate's has none.
    let mut beam = doc(PAPER);
    beam["water"]
        .as_object_mut()
        .unwrap()
        .remove("interface_elements");
    refused_with(
        &beam,
        "water.interface_elements",
        "is required with a floating_beam",
    );
    let mut plate = doc(PLATE);
    plate["water"]["free_surface_elements_per_side"] = json!(100);
    refused_with(
        &plate,
        "water.free_surface_elements_per_side = 100",
        "belongs to a floating_beam's 2-D water",
    );
}

#[test]
fn the_plates_fields_are_checked_by_name_value_and_rule() {
    let with = |path: &str, v: Value| {
        let mut d = doc(PLATE);
        d["floating_plate"][path] = v;
        d
    };
    refused_with(
        &with("breadth", json!(0.0)),
        "floating_plate.breadth = 0",
        "must be a finite number > 0",
    );
    refused_with(
        &with("poisson_ratio", json!(0.5)),
        "floating_plate.poisson_ratio = 0.5",
        "must lie in [0, 0.5)",
    );
    refused_with(
        &with("draft", json!(4.0)),
        "floating_plate.draft = 4",
        "must not exceed floating_plate.thickness",
    );
    refused_with(
        &with("mass_per_area", json!(1000.0)),
        "floating_plate.mass_per_area = 1000",
        "must equal water.density × floating_plate.draft = 1025",
    );
    refused_with(
        &with("modes", json!({"x": 1, "y": 6})),
        "floating_plate.modes.x = 1",
        "must be between 2 and 60",
    );
    refused_with(
        &with("modes", json!(61)),
        "floating_plate.modes = 61",
        "must be between 2 and 60",
    );
    refused_with(
        &with("modes", json!({"x": 4})),
        "floating_plate.modes",
        "a count, or an object",
    );
    let mut bed = doc(PLATE);
    bed["water"]["depth"] = json!(0.5);
    refused_with(
        &bed,
        "water.depth = 0.5",
        "must exceed floating_plate.draft = 1 m",
    );
    // The absorbing zone lies in the margins (60 m of 5 m panels here),
    // one undamped panel inside it and two panels deep at least.
    let zone = |length: f64| {
        let mut d = doc(PLATE);
        d["water"]["absorbing_zone"] = json!({ "length": length });
        d
    };
    refused_with(
        &zone(60.0),
        "water.absorbing_zone.length = 60",
        "must leave at least one undamped panel (5 m) between the plate and the zone: the grid's narrower margin is 60 m, so at most 55 m",
    );
    refused_with(
        &zone(8.0),
        "water.absorbing_zone.length = 8",
        "must span at least 2 panels (2 × 5 m)",
    );
    refused_with(
        &zone(-1.0),
        "water.absorbing_zone.length = -1",
        "must be a finite number > 0",
    );
    assert!(errors(&zone(55.0)).is_empty(), "{:?}", errors(&zone(55.0)));
    // `check` shows it, resolved, with the undamped gaps beside the plate.
    let c = Config::from_json(&zone(40.0).to_string())
        .and_then(landing_fsi::plan::resolve)
        .expect("valid");
    let report = landing_fsi::tools::plate_check::PlateCheckReport::new(&c);
    let z = report.grid.absorbing_zone.as_ref().expect("a zone");
    assert_eq!((z.gap_x, z.gap_y), (20.0, 20.0));
    assert_eq!(
        z.strength,
        landing_fsi::water::zone::default_strength(40.0, c.gravity)
    );
    assert!(report
        .to_string()
        .contains("absorbing zone  40 m in from each of the grid's four edges, starting 20 m beyond the plate's ends"));
    // An aircraft on the plate meets the gear's rules against the plate's
    // deck (the paper's touchdown is below the 3 m plate's top).
    let mut landing = doc(PLATE);
    for key in ["landing_beam", "gear", "touchdown"] {
        landing[key] = doc(PAPER)[key].clone();
    }
    refused_with(&landing, "touchdown.z = 0.15", "inside the deck");
}

#[test]
fn a_single_count_scales_the_shorter_side_by_the_aspect_ratio() {
    let mut d = doc(PLATE);
    d["floating_plate"]["modes"] = json!(40);
    let c = Config::from_json(&d.to_string()).unwrap();
    // 40 × 60/1000 = 2.4: at least 3 across.
    assert_eq!(c.floating_plate.as_ref().unwrap().counts(), (40, 3));
    d["floating_plate"]["breadth"] = json!(400.0);
    let c = Config::from_json(&d.to_string()).unwrap();
    assert_eq!(c.floating_plate.as_ref().unwrap().counts(), (40, 16));
}

#[test]
fn check_lists_the_dry_modes_ascending_with_the_rigid_ones_at_zero() {
    let out = bin().args(["check", "--json", PLATE]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    let f: Vec<f64> = report["floating_dry_frequencies"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(f.len(), 40 * 6);
    assert_eq!(&f[..3], &[0.0, 0.0, 0.0]);
    assert!(f.windows(2).all(|w| w[0] <= w[1]), "not ascending");
    // A plate 1000 m × 60 m bends first as a beam, between the stiffness
    // of free anticlastic curvature, EI = D(1 − ν²)B, and of cylindrical
    // bending, EI = D·B: 0.0151 and 0.0159 Hz.
    let (d, nu, m, b, l) = (2.0374e10, 0.3, 1025.0, 60.0, 1000.0);
    let hz = |ei: f64| BeamModes::new(l, ei, m * b, 3).omega()[2] / (2.0 * PI);
    let (low, high) = (hz(d * (1.0 - nu * nu) * b), hz(d * b));
    assert!(low < f[3] && f[3] < high, "{low} < {} < {high}", f[3]);
    assert_eq!(report["floating_dry_shapes"][3], json!([2, 0]));
    let text = bin().args(["check", PLATE]).output().unwrap();
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(
        text.contains("dry modes       240 by Rayleigh–Ritz over 40 × 6"),
        "{text}"
    );
    assert!(text.contains("mode   4:"), "{text}");
    assert!(
        text.contains("bending along X: 2 nodal lines across"),
        "{text}"
    );
    assert!(
        text.contains("run             runs with --no-archive"),
        "{text}"
    );
    assert!(
        text.contains("water           deep, on 224 × 36 = 8064 square panels of 5 m"),
        "{text}"
    );
}

#[test]
fn run_refuses_a_plate_before_it_writes_anything() {
    let archive = temp_path("plate-config", "plate.mcap");
    let out = bin()
        .args(["run", PLATE, "-o"])
        .arg(&archive)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(
            "a floating_plate's run archive (its 3-D fields in MCAP) is not in this build yet"
        ),
        "{err}"
    );
    assert!(!archive.exists());
}
