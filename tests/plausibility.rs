//! Physical plausibility (issue 29, item 1): impossible gear states are
//! refused before the run or stop it, and implausible inputs are warned
//! about, each naming its fields.

mod common;
use landing_fsi::plan::resolve;
use landing_fsi::tools::check::{warnings, CheckReport};
use landing_fsi::Config;

fn refusal(c: Config) -> String {
    resolve(c).expect_err("refused").to_string()
}

fn kinds(c: &Config) -> Vec<&'static str> {
    warnings(c).into_iter().map(|w| w.kind).collect()
}

/// K typed in kN/m: the parked stroke exceeds the free length, refused on
/// the stiffness with the stroke and the unit.
#[test]
fn a_gear_too_soft_to_hold_the_parked_aircraft_is_refused() {
    let mut c = landing_fsi::plan::paper();
    c.gear.single_mut().unwrap().stiffness /= 1000.0;
    let e = refusal(c);
    assert!(
        e.contains("gear.stiffness") && e.contains("static stroke") && e.contains("free length"),
        "{e}"
    );
}

/// A nose-down pitch that puts the nose unit 2 m inside the deck at t = 0
/// is refused on touchdown.z, naming the unit; touching is allowed.
#[test]
fn a_unit_starting_inside_the_deck_is_refused() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/airport-widebody.json"
    ))
    .unwrap();
    let c = Config::from_json(&text)
        .and_then(resolve)
        .expect("the example");
    let mut bad = c.clone();
    bad.touchdown.pitch = -0.2;
    let e = refusal(bad);
    assert!(
        e.contains("touchdown.z") && e.contains("\"nose\"") && e.contains("inside the deck"),
        "{e}"
    );
    // The example itself starts above the deck: no refusal; a unit exactly
    // touching is fine too.
    let report = CheckReport::new(&c);
    assert!(report.gear_units.iter().all(|u| u.initial_gap >= 0.0));
    let mut touching = landing_fsi::plan::paper();
    let gap = CheckReport::new(&touching).gear_units[0].initial_gap;
    touching.touchdown.z -= gap;
    resolve(touching).expect("touching at t = 0 is allowed");
}

/// `check` states every unit's free length and parked static stroke.
#[test]
fn check_states_each_units_static_stroke() {
    let c = landing_fsi::plan::paper();
    let r = CheckReport::new(&c);
    let u = &r.gear_units[0];
    let g = c.gear.units()[0].clone();
    let want = c.landing_beam.mass_per_length * c.landing_beam.length * c.gravity / g.stiffness;
    assert!((u.static_stroke.unwrap() / want - 1.0).abs() < 1e-12);
    assert_eq!(u.free_length, g.free_length);
    assert!(r.to_string().contains("parked static stroke"), "{r}");
}

/// A landing that compresses its unit to the free length stops there: the
/// binary ends with exit 3, and the message names the unit, the step and
/// the time; the archive is finished and says `diverged`.
#[test]
fn a_unit_that_bottoms_stops_the_run() {
    let mut c = landing_fsi::plan::paper();
    // Parked at 50 % of its free length, landing at 6 m/s: it bottoms.
    let g = c.gear.single_mut().unwrap();
    let w = c.landing_beam.mass_per_length * c.landing_beam.length * c.gravity;
    g.stiffness = w / (0.5 * g.free_length);
    g.damping = 0.0;
    c.touchdown.vz = -6.0;
    c.time.end = 1.0;
    c.water.free_surface_elements_per_side = 100;
    let dir = common::temp_path("plausibility", "bottom");
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("bottom.json");
    std::fs::write(
        &cfg,
        serde_json::to_string(&landing_fsi::plan::written(&c)).unwrap(),
    )
    .unwrap();
    let out = common::bin()
        .args(["run", cfg.to_str().unwrap(), "-o"])
        .arg(dir.join("bottom.mcap"))
        .args(["--force", "--quiet"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(
        err.contains("bottomed")
            && err.contains("\"gear\"")
            && err.contains("step")
            && err.contains("t = "),
        "{err}"
    );
    let info = common::bin()
        .arg("info")
        .arg(dir.join("bottom.mcap"))
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&info.stdout).contains("diverged"));
}

/// Warnings, each naming its fields: sink rate, climbing, g, deck
/// deflection, static stroke; none on the paper's case.
#[test]
fn implausible_inputs_are_warned_about() {
    let paper = landing_fsi::plan::paper();
    let base = kinds(&paper);
    for k in [
        "sink_rate",
        "climbing_touchdown",
        "gravity",
        "deck_deflection",
        "static_stroke",
    ] {
        assert!(!base.contains(&k), "{k} on the paper's case");
    }
    let with = |f: &dyn Fn(&mut Config)| {
        let mut c = paper.clone();
        f(&mut c);
        kinds(&c)
    };
    assert!(with(&|c| c.touchdown.vz = -10.0).contains(&"sink_rate"));
    assert!(!with(&|c| c.touchdown.vz = -3.0).contains(&"sink_rate"));
    assert!(with(&|c| c.touchdown.vz = 2.0).contains(&"climbing_touchdown"));
    assert!(with(&|c| c.gravity = 981.0).contains(&"gravity"));
    assert!(with(&|c| c.floating_beam.bending_stiffness /= 1e7).contains(&"deck_deflection"));
    assert!(with(&|c| {
        let w = c.landing_beam.mass_per_length * c.landing_beam.length * c.gravity;
        let g = c.gear.single_mut().unwrap();
        g.stiffness = w / (0.9 * g.free_length);
    })
    .contains(&"static_stroke"));
}

/// ρ mistyped as 10250: the refusal names water.density as the likely slip
/// beside the mass it is checked on.
#[test]
fn a_mistyped_density_is_named() {
    let mut c = landing_fsi::plan::paper();
    c.water.density = 10250.0;
    let e = refusal(c);
    assert!(
        e.contains("floating_beam.mass_per_length") && e.contains("water.density = 10250"),
        "{e}"
    );
    let mut c = landing_fsi::plan::paper();
    c.floating_beam.mass_per_length *= 1.1;
    let e = refusal(c);
    assert!(e.contains("floating_beam.draft"), "{e}");
}

/// `info` says what its extremes are (issue 29, item 5): one taken at t = 0
/// is marked as the initial state, and the landing beam's w is labelled as
/// its whole displacement, rigid-body heave and pitch included.
#[test]
fn info_marks_initial_state_extremes_and_rigid_body_motion() {
    let mut c = landing_fsi::plan::paper();
    c.water.free_surface_elements_per_side = 100;
    c.time.end = 0.1;
    c.gear_contact = landing_fsi::config::GearContact::Unilateral;
    c.touchdown.pitch = 0.05;
    let dir = common::temp_path("plausibility", "info");
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("pitch.json");
    std::fs::write(
        &cfg,
        serde_json::to_string(&landing_fsi::plan::written(&c)).unwrap(),
    )
    .unwrap();
    let archive = dir.join("pitch.mcap");
    let run = common::bin()
        .args([
            "run",
            cfg.to_str().unwrap(),
            "-o",
            archive.to_str().unwrap(),
            "--force",
            "-q",
        ])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let out = common::bin().arg("info").arg(&archive).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    let landing_w = text
        .lines()
        .find(|l| l.contains("landing") && l.contains(" w "))
        .expect(&text);
    assert!(
        landing_w.contains("t = 0.000 s (the initial state)"),
        "{landing_w}"
    );
    assert!(
        text.contains("rigid-body heave and pitch included"),
        "{text}"
    );
}
