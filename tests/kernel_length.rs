//! D11: the length scale R0 of the log kernel ln(r/R0). On a truncated free
//! surface the discrete answer depends on R0; the default (the span of the
//! truncated surface) makes results independent of the unit of length and
//! leaves no growing spurious mode, where ln r in metres does not.

mod common;
use common::*;
use landing_fsi::config::WettedSurface;
use landing_fsi::water::mesh::Mesh;
use landing_fsi::water::stability::free_surface_growth_rate;
use landing_fsi::Config;

/// The paper's case with every quantity re-expressed in a unit of length
/// `lambda` metres⁻¹ (λ = 100: centimetres), mass and time unchanged:
/// lengths ×λ, g ×λ, ρ ×λ⁻³, m ×λ⁻², EI ×λ², K and C ×λ⁻¹.
fn rescaled(lambda: f64, kernel: Option<f64>) -> Config {
    let mut c = landing_fsi::plan::paper();
    c.water.log_kernel_length = kernel;
    let l = lambda;
    c.gravity *= l;
    c.landing_beam.length *= l;
    c.landing_beam.mass_per_length /= l * l;
    c.landing_beam.bending_stiffness *= l * l;
    let fb = &mut c.floating_beam;
    fb.length *= l;
    fb.thickness *= l;
    fb.draft *= l;
    fb.mass_per_length /= l * l;
    fb.bending_stiffness *= l * l;
    c.gear.single_mut().unwrap().stiffness /= l;
    c.gear.single_mut().unwrap().damping /= l;
    c.gear.single_mut().unwrap().free_length *= l;
    let t = &mut c.touchdown;
    t.x *= l;
    t.z *= l;
    t.vx *= l;
    t.vz *= l;
    t.ax = t.ax.map(|a| a * l);
    c.water.density /= l * l * l;
    // Resolved defaults that depend on lengths are re-derived.
    c.water.free_surface_element_length = None;
    c.output.floating_points = None;
    c.time.end = 1.0;
    c
}

/// Largest difference between two runs' dimensionless histories (every
/// headline column but t and x_contact), relative to each column's peak.
fn dimensionless_gap(a: &Config, b: &Config) -> f64 {
    let (_, ha) = run(a);
    let (_, hb) = run(b);
    (2..8)
        .map(|k| {
            let (x, y) = (ha.column(k), hb.column(k));
            let peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            x.iter()
                .zip(&y)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max)
                / peak
        })
        .fold(0.0, f64::max)
}

/// (a) Under the default R0 (the span, which scales with the unit) metres
/// and centimetres give the same dimensionless histories over 1 s to
/// round-off (measured 1.1e-11 of each series' peak; asserted 1e-9: the
/// dense solves and the kernel's ln R0 subtraction lose a few of the 16
/// digits). With R0 = 1 unit instead — ln r in metres for one run, in
/// centimetres for the other — they differ by 3e-6 already after 1 s
/// (asserted > 1e-7, four decades above round-off), and the difference
/// grows with time (test (c)).
#[test]
fn default_kernel_length_makes_results_unit_free() {
    let metres = rescaled(1.0, None);
    let centimetres = rescaled(100.0, None);
    let gap = dimensionless_gap(&metres, &centimetres);
    assert!(
        gap < 1e-9,
        "default R0: m vs cm differ by {gap:e} of the peak"
    );
    let gap_literal = dimensionless_gap(&rescaled(1.0, Some(1.0)), &rescaled(100.0, Some(1.0)));
    println!("m vs cm: default R0 {gap:.2e}, R0 = 1 unit {gap_literal:.2e}");
    assert!(gap_literal > 1e-7, "R0 = 1 unit: {gap_literal:e}");
}

/// (b) The free-surface operator with the beam held fixed: under the
/// default R0 no mode grows (σ = 0: every eigenvalue λ of Φ̈ = −KΦ is
/// real and positive) for the paper's mesh on each surface and for other
/// spans and element sizes; with ln r in metres the paper's mesh has a
/// growing mode with σ ≈ 0.09 /s (D11 reports 0.06–0.13 /s for spans of
/// 1700–500 m).
#[test]
fn default_kernel_length_leaves_no_growing_mode() {
    let cases = [
        (1000, 0.375, WettedSurface::Draft),
        (1000, 0.375, WettedSurface::Closed),
        (1000, 0.375, WettedSurface::Waterline),
        (667, 0.375, WettedSurface::Draft),
        (300, 0.375, WettedSurface::Closed),
        (400, 1.0, WettedSurface::Draft),
    ];
    for (nf, len, surface) in cases {
        let mesh = Mesh::landing(15.0, 0.05, 40, nf, len, surface);
        let sigma = free_surface_growth_rate(&mesh, 9.8, mesh.span());
        assert!(sigma < 1e-9, "N_f {nf}, ℓ {len}, {surface:?}: σ = {sigma}");
    }
    let mesh = Mesh::landing(15.0, 0.05, 40, 1000, 0.375, WettedSurface::Draft);
    let sigma = free_surface_growth_rate(&mesh, 9.8, 1.0);
    assert!(
        (0.06..=0.13).contains(&sigma),
        "ln r in metres: σ = {sigma}"
    );
}

/// (c) 60 s with the aircraft parked at X = 2.5 m: under the default R0 the
/// mean heave Q₁ over 35–60 s equals that over 10–35 s to 3 % (what remains
/// is the slow, lightly damped heave of the whole beam on the water, which
/// 25 s windows do not quite average out), while ln r in metres drifts by
/// more than 30 % (the growing mode of (b), e^{0.09·60} ≈ 200).
#[test]
fn parked_load_has_no_heave_drift_over_60_s() {
    let drift = |kernel: Option<f64>| {
        let mut c = parked(landing_fsi::plan::paper(), 2.5);
        c.water.log_kernel_length = kernel;
        c.time.end = 60.0;
        c.time.step = 0.01;
        let mut t = Vec::new();
        let mut heave = Vec::new();
        run_with(&c, |f| {
            t.push(f.obs.t);
            heave.push(f.obs.big_q[0]);
        });
        let early = mean_in(&t, &heave, 10.0, 35.0);
        let late = mean_in(&t, &heave, 35.0, 60.0);
        ((late - early) / early).abs()
    };
    let default = drift(None);
    let metres = drift(Some(1.0));
    println!("relative heave drift over 60 s: default {default:.3e}, metres {metres:.3e}");
    assert!(default < 0.03, "default R0: {default}");
    assert!(metres > 0.3, "R0 = 1 m: {metres}");
}

/// Over a bed a spurious free-surface mode can grow with the default
/// kernel length too, depending on the free surface's length: the 300 m
/// benchmark platform alone over its 58.5 m of water, 2 m elements, a
/// 260 m zone: 300 elements a side grow at σ = 0.60 1/s (the waves of
/// examples/platform-300m-waves.json blew up to |W|/a ~ 1e33 there), 150
/// do not. `check` warns of the first (`growing_free_surface_mode`, with
/// σ, e^{σT} and 1/σ) and not of the second.
#[test]
fn check_warns_of_a_growing_free_surface_mode_over_a_bed() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/platform-300m-waves.json"
    ))
    .unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    doc["water"]["depth"] = serde_json::json!(58.5);
    let report = |per_side: usize| {
        let mut d = doc.clone();
        d["water"]["free_surface_elements_per_side"] = serde_json::json!(per_side);
        let c = landing_fsi::plan::resolve(landing_fsi::Config::from_json(&d.to_string()).unwrap())
            .unwrap();
        landing_fsi::tools::check::CheckReport::new(&c)
    };
    let grows = report(300);
    let sigma = grows.kernel_growth_rate.unwrap();
    println!("300 a side: σ = {sigma:.4} 1/s");
    assert!((sigma - 0.60).abs() < 0.01, "σ = {sigma}");
    let w = grows
        .warnings
        .iter()
        .find(|w| w.kind == "growing_free_surface_mode")
        .expect("a warning");
    assert!(
        w.message.contains("0.6 1/s") || w.message.contains("0.601 1/s"),
        "{}",
        w.message
    );
    let calm = report(150);
    println!("150 a side: σ = {:?}", calm.kernel_growth_rate);
    assert!(calm
        .warnings
        .iter()
        .all(|w| w.kind != "growing_free_surface_mode"));
}
