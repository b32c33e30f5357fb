//! The time-step loop allocates nothing: a counting global allocator sees
//! no allocation, in any thread, over 200 steps of a run once it is going,
//! nor does deriving each step's design quantities, their envelope and the
//! headline row as the archive and history observers do — whichever water
//! operator runs.

use landing_fsi::config::WaterOperator;
use landing_fsi::observe::design::{Design, Envelope};
use landing_fsi::observe::{headline, Frame, Observer};
use landing_fsi::{Config, Model, Simulation};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
static COUNTING: AtomicBool = AtomicBool::new(false);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new: usize) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Counts between steps 50 and 250 (the first steps size the observation
/// buffers and start the pool's threads); derives the design quantities of
/// every step.
struct Window {
    design: Design,
    envelope: Option<Envelope>,
    checksum: f64,
    /// Gear contact changes seen while counting.
    events: usize,
}

impl Observer for Window {
    fn observe(&mut self, frame: &Frame<'_>) -> anyhow::Result<()> {
        match frame.obs.step {
            50 => COUNTING.store(true, Ordering::SeqCst),
            250 => COUNTING.store(false, Ordering::SeqCst),
            _ => {}
        }
        frame.design.evaluate(frame.obs, &mut self.design);
        self.envelope
            .get_or_insert_with(|| Envelope::new(frame.design))
            .update(frame.obs, &self.design);
        self.checksum += headline(frame)[8];
        if COUNTING.load(Ordering::Relaxed) {
            self.events += frame.obs.events.len();
        }
        Ok(())
    }
}

/// Runs `c` for 300 steps, counting allocations over steps 50–250;
/// returns the contact changes seen meanwhile.
fn allocations_in_window(c: &Config) -> (usize, usize) {
    ALLOCATIONS.store(0, Ordering::SeqCst);
    let model = Model::new(c).expect("model");
    let mut sim = Simulation::new(&model);
    let mut window = Window {
        design: Design::default(),
        envelope: None,
        checksum: 0.0,
        events: 0,
    };
    sim.run(&mut window, &AtomicBool::new(false)).expect("run");
    assert!(window.checksum.is_finite() && !window.envelope.expect("observed").is_empty());
    assert_eq!(sim.step_number(), 300);
    (ALLOCATIONS.load(Ordering::SeqCst), window.events)
}

// One test: the counter is global, so the cases run one after the other.
#[test]
fn stepping_does_not_allocate() {
    // Both water operators, without and with the absorbing zone.
    for (op, zone) in [
        (WaterOperator::Dense, false),
        (WaterOperator::Fast, false),
        (WaterOperator::Dense, true),
        (WaterOperator::Fast, true),
    ] {
        let mut c = landing_fsi::plan::paper();
        c.water.free_surface_elements_per_side = 200;
        c.water.operator = Some(op);
        c.water.absorbing_zone = zone.then_some(landing_fsi::config::AbsorbingZone {
            length: 20.0,
            strength: None,
            form: None,
            ramp: None,
        });
        c.time.end = 1.5;
        assert_eq!(Model::new(&c).expect("model").water.operator(), op);
        assert_eq!(
            allocations_in_window(&c),
            (0, 0),
            "allocations in 200 steps, {op:?}, zone {zone}"
        );
    }
    // Generalized-α on both operators: its old-state terms (r C Q̇₀,
    // C_d Φ̇_S of the old state, the equation residual) use buffers made
    // before the loop.
    for op in [WaterOperator::Dense, WaterOperator::Fast] {
        let mut c = landing_fsi::plan::paper();
        c.water.free_surface_elements_per_side = 200;
        c.water.operator = Some(op);
        c.time.scheme = landing_fsi::config::SchemeName::GeneralizedAlpha;
        c.time.newmark_alpha = None;
        c.time.newmark_delta = None;
        c.time.end = 1.5;
        assert_eq!(
            allocations_in_window(&c),
            (0, 0),
            "allocations in 200 steps, generalized-α, {op:?}"
        );
    }
    let mut c = landing_fsi::plan::paper();
    c.water.free_surface_elements_per_side = 200;

    // Three unilateral units bouncing, and wing lift: the contact-set
    // iteration, the Woodbury solve and the events allocate nothing either.
    use landing_fsi::config::{GearContact, GearSpec, GearUnit, Lift, LiftLaw};
    let unit = |name: &str, position: f64, k: f64| GearUnit {
        name: name.into(),
        position,
        stiffness: k,
        damping: 0.0,
        free_length: 0.1,
        lateral: 0.0,
        footprint: None,
    };
    c.gear_contact = GearContact::Unilateral;
    c.gear = GearSpec::Units(vec![
        unit("a", -0.4, 2e4),
        unit("b", 0.0, 1e4),
        unit("c", 0.3, 1e4),
    ]);
    c.lift = Some(Lift {
        fraction: 0.3,
        law: LiftLaw::SpeedSquared,
        reference_speed: None,
    });
    c.touchdown.z = 0.16;
    c.touchdown.vz = -0.3;
    c.time.step = 0.002;
    c.time.end = 0.6;
    let (allocations, events) = allocations_in_window(&c);
    assert!(events > 0, "no contact change in the counted window");
    assert_eq!(
        allocations, 0,
        "allocations in 200 steps with three unilateral units"
    );
    // … and under generalized-α.
    c.time.scheme = landing_fsi::config::SchemeName::GeneralizedAlpha;
    c.time.newmark_alpha = None;
    c.time.newmark_delta = None;
    let (allocations, events) = allocations_in_window(&c);
    assert!(
        events > 0,
        "no contact change in the counted window (generalized-α)"
    );
    assert_eq!(
        allocations, 0,
        "allocations in 200 steps with three unilateral units, generalized-α"
    );
    // The plate on 3-D water (issue 26 (g)): two unilateral units across a
    // rolling aircraft dropped onto the deck, rolling and braking, one with
    // a footprint; both plane operators, both schemes.
    for (op, scheme) in [
        ("fast", "newmark"),
        ("dense", "newmark"),
        ("fast", "generalized-alpha"),
    ] {
        let v = serde_json::json!({
            "gravity": 9.81,
            "landing_beam": { "length": 4.0, "bending_stiffness": 1.0e8, "mass_per_length": 100.0,
                              "modes": 4, "roll_inertia": 500.0 },
            "floating_plate": { "length": 20.0, "breadth": 10.0, "thickness": 1.0, "draft": 0.5,
                                "bending_stiffness": 2.0e7, "poisson_ratio": 0.3, "mass_per_area": 500.0,
                                "modes": { "x": 8, "y": 4 } },
            "gear": [
                { "name": "left", "position": 0.0, "lateral": 1.5, "stiffness": 1.0e6, "damping": 2.0e3,
                  "free_length": 1.0, "footprint": { "length": 0.6, "width": 0.4 } },
                { "name": "right", "position": 0.0, "lateral": -1.5, "stiffness": 1.0e6, "damping": 2.0e3,
                  "free_length": 1.0 }
            ],
            "gear_contact": "unilateral",
            "touchdown": { "x": -4.0, "y": 0.5, "z": 1.52, "vx": 5.0, "vz": -0.5, "ax": -1.0 },
            "water": { "density": 1000.0, "panel_size": 1.0, "margin": 4.0, "operator": op },
            "time": { "step": 0.005, "end": 1.5, "scheme": scheme }
        });
        let c = Config::from_json(&v.to_string()).expect("the plate case");
        assert_eq!(
            plate_allocations_in_window(&c),
            0,
            "allocations in 200 steps of the plate, {op}, {scheme}"
        );
    }
}

/// Counts allocations over steps 50–250 of a plate's run of `c`.
fn plate_allocations_in_window(c: &Config) -> usize {
    use landing_fsi::observe::plate::{plate_scales, PlateFrame, PlateObserver, PlateSimulation};
    use landing_fsi::time::plate_model::PlateModel;
    struct PlateWindow(f64);
    impl PlateObserver for PlateWindow {
        fn observe(&mut self, frame: &PlateFrame<'_>) -> anyhow::Result<()> {
            match frame.obs.step {
                50 => COUNTING.store(true, Ordering::SeqCst),
                250 => COUNTING.store(false, Ordering::SeqCst),
                _ => {}
            }
            let c = &frame.model.config;
            self.0 += frame.obs.headline(plate_scales(c), 10.0, c.gravity)[8];
            Ok(())
        }
    }
    ALLOCATIONS.store(0, Ordering::SeqCst);
    let model = PlateModel::new(c).expect("plate model");
    let mut sim = PlateSimulation::new(&model);
    let mut window = PlateWindow(0.0);
    sim.run(&mut window, &AtomicBool::new(false)).expect("run");
    assert!(window.0.is_finite());
    assert_eq!(sim.step_number(), 300);
    ALLOCATIONS.load(Ordering::SeqCst)
}
