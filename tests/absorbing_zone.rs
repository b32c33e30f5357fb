//! The absorbing zone on the truncated free surface (D12, src/water/zone.rs):
//! both water operators give the same step with it, it is refused where it
//! cannot work, it absorbs the waves it is meant for (reflection < 2 %), it
//! makes a short free surface behave like a long one, its energy closes
//! the balance, and it removes the metres kernel's growing mode.

mod common;

use common::run_with;
use landing_fsi::config::{
    AbsorbingZone, SchemeName, WaterOperator, WettedSurface, ZoneForm, ZoneRamp,
};
use landing_fsi::tools::zone_reflection::forced_heave;
use landing_fsi::Config;
use std::f64::consts::PI;

fn zone(length: f64) -> AbsorbingZone {
    AbsorbingZone {
        length,
        strength: None,
        form: None,
        ramp: None,
    }
}

/// Generalized-α with ρ∞ = 0.8 instead of Newmark.
fn generalized_alpha(c: &mut Config) {
    c.time.scheme = SchemeName::GeneralizedAlpha;
    c.time.newmark_alpha = None;
    c.time.newmark_delta = None;
    c.time.rho_infinity = Some(0.8);
}

fn max_abs(x: impl IntoIterator<Item = f64>) -> f64 {
    x.into_iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// φ, φ̇ on every element and the modal state of every step.
fn record(c: &Config) -> Vec<[Vec<f64>; 3]> {
    let mut rows = Vec::new();
    run_with(c, |f| {
        let mut modal = f.obs.big_q.clone();
        modal.extend(&f.obs.big_q_dot);
        modal.extend(&f.obs.q);
        rows.push([f.water.phi.clone(), f.water.phi_dot.clone(), modal]);
    });
    rows
}

fn worst(a: &[[Vec<f64>; 3]], b: &[[Vec<f64>; 3]]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for k in 0..3 {
        let peak = max_abs(a.iter().flat_map(|r| r[k].iter().copied()));
        let diff = max_abs(
            a.iter()
                .zip(b)
                .flat_map(|(x, y)| x[k].iter().zip(&y[k]).map(|(p, q)| p - q)),
        );
        out[k] = diff / peak;
    }
    out
}

/// The zone's column scaling in the dense matrix and its Woodbury
/// correction in the fast operator are the same step: φ, φ̇ and the modal
/// state agree to 1e-10 of their peaks (the operators' agreement without a
/// zone, tests/fast_operator.rs, for the same reason: round-off times
/// conditioning), for both forms and ramps, on a surface whose zone the
/// landing's waves reach within the run; and the zone changes the result
/// (φ by more than 1e-3 of its peak), so the comparison is not idle.
#[test]
fn dense_and_fast_operators_agree_with_the_zone() {
    for (surface, form, ramp, alpha) in [
        (
            WettedSurface::Draft,
            ZoneForm::Both,
            ZoneRamp::Quadratic,
            false,
        ),
        (
            WettedSurface::Closed,
            ZoneForm::Kinematic,
            ZoneRamp::Cubic,
            false,
        ),
        (
            WettedSurface::Closed,
            ZoneForm::Both,
            ZoneRamp::Quadratic,
            true,
        ),
    ] {
        let mut c = landing_fsi::plan::paper();
        if alpha {
            generalized_alpha(&mut c);
        }
        c.water.wetted_surface = surface;
        c.water.log_kernel_length = None;
        c.water.free_surface_elements_per_side = 60;
        c.time.end = 1.5;
        c.water.absorbing_zone = Some(AbsorbingZone {
            length: 12.0,
            strength: Some(3.0),
            form: Some(form),
            ramp: Some(ramp),
        });
        let mut dense = c.clone();
        dense.water.operator = Some(WaterOperator::Dense);
        let mut fast = c.clone();
        fast.water.operator = Some(WaterOperator::Fast);
        let (d, f) = (record(&dense), record(&fast));
        let w = worst(&d, &f);
        println!(
            "{surface:?} {form:?} {ramp:?} generalized-α {alpha}: dense vs fast φ {:.1e}, φ̇ {:.1e}, modal {:.1e}",
            w[0], w[1], w[2]
        );
        assert!(w.iter().all(|&x| x < 1e-10), "{w:?}");
        let mut none = fast.clone();
        none.water.absorbing_zone = None;
        let n = worst(&f, &record(&none));
        println!(
            "  zone vs none φ {:.1e}, φ̇ {:.1e}, modal {:.1e}",
            n[0], n[1], n[2]
        );
        assert!(n[0] > 1e-3, "{n:?}");
    }
}

/// The mid-point deflection W(0, t) of the paper's platform (closed
/// surface, default kernel) under the parked aircraft's weight applied at
/// t = 0 (a release from its heave offset relative to the loaded
/// equilibrium), every `stride`-th step over `end` s, on `nf` free-surface
/// elements per side with or without a zone of `la` m.
fn release(nf: usize, la: Option<f64>, end: f64, r0: Option<f64>) -> (Vec<f64>, Vec<f64>) {
    let mut c = common::parked(landing_fsi::plan::paper(), 0.0);
    c.water.wetted_surface = WettedSurface::Closed;
    c.water.log_kernel_length = r0;
    c.water.free_surface_elements_per_side = nf;
    c.water.absorbing_zone = la.map(zone);
    c.time.step = 0.01;
    c.time.end = end;
    let (mut t, mut w) = (Vec::new(), Vec::new());
    run_with(&c, |f| {
        t.push(f.obs.t);
        w.push(f.obs.w_mid);
    });
    (t, w)
}

/// A platform released from a heave offset, W(0, t) over 60 s: the
/// structure starts at rest in its unloaded position, i.e. W_s = 10.2 mm
/// above its equilibrium under the parked aircraft (the modal static
/// solution), the water at rest, and rings down toward W_s. Measured
/// against that offset (the release history's peak |W − W_s|), a 75 m free
/// surface (N_f = 200) with a 60 m zone agrees with a 600 m one (N_f =
/// 1600, 8× longer) without a zone to 1 %, while the 75 m one without a
/// zone is off by 10 % or more (its reflections come back from 10 s on).
/// Measured: 0.89 % and 14.5 % (0.67 % and 10.9 % of the peak of W itself,
/// which overshoots to 1.34 W_s).
///
/// All three use the same kernel length R0 = 1215 m, the long surface's
/// span (the default of each would be its own span, D11): R0 sets how a
/// truncated surface answers a net flux, the slow sinking of the platform,
/// which no zone can absorb (its waves are hundreds of metres long). With
/// each surface's own default R0 the short one with the zone is 1.08 % off
/// the peak of W.
#[test]
fn heave_release_short_surface_with_zone_matches_a_long_one() {
    let r0 = Some(15.0 + 2.0 * 1600.0 * 0.375);
    let mut c = common::parked(landing_fsi::plan::paper(), 0.0);
    c.water.wetted_surface = WettedSurface::Closed;
    c.water.log_kernel_length = r0;
    let model = landing_fsi::Model::new(&c).expect("model");
    let w_s = common::static_deflection(&model, 0.0, 0.0);
    let (_, long) = release(1600, None, 60.0, r0);
    let (_, with_zone) = release(200, Some(60.0), 60.0, r0);
    let (_, without) = release(200, None, 60.0, r0);
    let offset = max_abs(long.iter().map(|w| w - w_s));
    // The release starts at the offset: its peak is the offset itself.
    assert!(
        (offset - w_s.abs()).abs() < 1e-9 * w_s.abs(),
        "{offset} vs {w_s}"
    );
    let off = |a: &[f64]| max_abs(a.iter().zip(&long).map(|(x, y)| x - y)) / offset;
    let (z, n) = (off(&with_zone), off(&without));
    println!(
        "W(0, t) − W_s over 60 s against the 600 m surface: 75 m + zone {z:.4}, \
         75 m without {n:.4} of the offset {offset:.4e} m"
    );
    assert!(z < 0.01, "with the zone: {z}");
    assert!(n >= 0.10, "without: {n}");
}

/// Reflection coefficient of a zone of `la` m by forced heave of the §7.2
/// platform at wavelength λ ([`forced_heave`]): a free surface of elements
/// `el` m, the fit window from λ + 1 m to 3.5 λ + 1 m beyond the beam,
/// then λ/4 and the zone; Δt = T/40; run until the wave has been to the
/// far end and back twice, the last 6 periods sampled.
fn reflection(el: f64, la: f64, lambda: f64, with_zone: bool, alpha: bool) -> f64 {
    let mut c = landing_fsi::plan::paper();
    if alpha {
        generalized_alpha(&mut c);
    }
    c.water.log_kernel_length = None;
    c.water.free_surface_element_length = Some(el);
    let g = c.gravity;
    let omega = (2.0 * PI * g / lambda).sqrt();
    let period = 2.0 * PI / omega;
    let (w0, w1) = (lambda + 1.0, 3.5 * lambda + 1.0);
    let extent = w1 + 0.25 * lambda + la;
    c.water.free_surface_elements_per_side = (extent / el).ceil() as usize;
    c.water.absorbing_zone = with_zone.then(|| zone(la));
    c.time.step = (period / 40.0 * 1e6).round() / 1e6;
    let t_end = 2.0 * (extent + la) / (g / (2.0 * omega)) + 12.0 * period;
    c.time.end = t_end;
    let r = forced_heave(&c, omega, (w0, w1), t_end, 6).expect("water");
    println!(
        "λ = {lambda} m ({:.1} elements, {:.2} L_a): R = {:.4} (fit misfit {:.1e}, k/k0 {:.4})",
        lambda / el,
        lambda / la,
        r.coefficient(),
        r.misfit,
        r.k / (omega * omega / g)
    );
    r.coefficient()
}

/// The default zone (form `both`, quadratic ramp, ν_max = 0.65 ω_a) on the
/// §7.2 elements (0.375 m), 15 m long: below 2 % from 8 elements per
/// wavelength (3 m) to the zone's length (measured 0.33 %, 0.17 %,
/// 0.17 %, 0.18 % at λ = 3, 6, 10, 15 m; docs/validation.md has the whole
/// band); without the zone the same fit finds R ≈ 1.3 (the truncation
/// reflects everything and the field never settles; asserted > 0.3).
/// Under generalized-α (ρ∞ = 0.8) too (measured 0.33 % at 3 m, 0.18 % at
/// 15 m).
#[test]
fn zone_reflects_less_than_two_percent_over_its_band() {
    for lambda in [3.0, 6.0, 10.0, 15.0] {
        let r = reflection(0.375, 15.0, lambda, true, false);
        assert!(r < 0.02, "λ = {lambda} m: R = {r}");
    }
    let r = reflection(0.375, 15.0, 6.0, false, false);
    assert!(r > 0.3, "without the zone: R = {r}");
    // The same zone under generalized-α (ρ∞ = 0.8), at both ends of the band.
    for lambda in [3.0, 15.0] {
        let r = reflection(0.375, 15.0, lambda, true, true);
        assert!(r < 0.02, "generalized-α, λ = {lambda} m: R = {r}");
    }
}

/// The energy balance with the zone (D8 + D12): the paper's landing on the
/// `closed` surface over 10 s. Its residual is not zero without a zone
/// either (the water's discretisation, D8: 1.2 % of the peak gravity work
/// after 10 s on the 375 m surface, reached by no wave). On a 37.5 m
/// surface with a 25 m zone the zone takes 2.4 % of it, and the residual
/// with the zone's term follows the long surface's to 5 % of what the zone
/// took (measured 1.1 % for both forms); without the term it would be off
/// by all of it.
#[test]
fn energy_balance_closes_with_the_zone() {
    let run = |nf: usize, z: Option<AbsorbingZone>| {
        let mut c = landing_fsi::plan::paper();
        c.water.wetted_surface = WettedSurface::Closed;
        c.water.log_kernel_length = None;
        c.water.free_surface_elements_per_side = nf;
        c.water.absorbing_zone = z;
        c.time.end = 10.0;
        common::run(&c).1.energy
    };
    let long = run(1000, None);
    assert!(long.iter().all(|e| e.zone_absorbed.is_none()));
    let grav = long.iter().map(|e| e.gravity.abs()).fold(0.0, f64::max);
    for form in [ZoneForm::Both, ZoneForm::Kinematic] {
        let short = run(
            100,
            Some(AbsorbingZone {
                form: Some(form),
                ..zone(25.0)
            }),
        );
        let absorbed = short.last().expect("steps").zone_absorbed.expect("a zone");
        let off = max_abs(
            short
                .iter()
                .zip(&long)
                .map(|(a, b)| a.residual - b.residual),
        );
        let off_without_term = max_abs(
            short
                .iter()
                .zip(&long)
                .map(|(a, b)| a.residual - a.zone_absorbed.unwrap_or(0.0) - b.residual),
        );
        println!(
            "{form:?}: zone absorbed {:.2e} of the peak gravity work; residual against the long surface's {:.2e} of it ({:.2e} without the zone's term); long surface's final residual {:.2e}",
            absorbed / grav,
            off / absorbed,
            off_without_term / absorbed,
            long.last().expect("steps").residual / grav
        );
        assert!(absorbed > 0.01 * grav, "absorbed {absorbed}");
        assert!(off < 0.05 * absorbed, "{off} vs {absorbed}");
        assert!(off_without_term > 0.9 * absorbed);
    }
}

/// The paper's case with `water.absorbing_zone` set to `zone` (JSON).
fn paper_with_zone(zone: serde_json::Value) -> Result<Config, String> {
    let mut doc: serde_json::Value =
        serde_json::from_str(landing_fsi::config::PAPER_7_2).expect("the paper case");
    doc["water"]["absorbing_zone"] = zone;
    Config::from_json(&doc.to_string())
        .and_then(landing_fsi::plan::resolve)
        .map_err(|e| e.to_string())
}

/// Refused, naming field, value and rule: negative or zero length or
/// strength, a zone longer than the free surface (375 m on the paper's
/// mesh), one that leaves no undamped element next to the beam, one
/// shorter than two elements; the defaults resolve (form `both`, ramp
/// `quadratic`, ν_max = 0.65 √(2πg/L_a)).
#[test]
fn zone_refusals_and_defaults() {
    let refused = [
        (
            serde_json::json!({ "length": -1.0 }),
            "water.absorbing_zone.length = -1",
            "> 0",
        ),
        (
            serde_json::json!({ "length": 0.0 }),
            "water.absorbing_zone.length = 0",
            "> 0",
        ),
        (
            serde_json::json!({ "length": 30.0, "strength": -0.5 }),
            "water.absorbing_zone.strength = -0.5",
            "> 0",
        ),
        (
            serde_json::json!({ "length": 400.0 }),
            "water.absorbing_zone.length = 400",
            "must not exceed the free surface beyond each beam end, N_f × element length = 375 m",
        ),
        (
            serde_json::json!({ "length": 375.0 }),
            "water.absorbing_zone.length = 375",
            "leaves no undamped free surface",
        ),
        (
            serde_json::json!({ "length": 0.5 }),
            "water.absorbing_zone.length = 0.5",
            "at least 2 free-surface elements",
        ),
    ];
    for (zone, field, rule) in refused {
        let e = paper_with_zone(zone.clone()).expect_err("refused");
        assert!(e.contains(field) && e.contains(rule), "{zone}: {e}");
    }
    assert!(paper_with_zone(serde_json::json!({ "length": 30.0, "bogus": 1 })).is_err());
    let c = paper_with_zone(serde_json::json!({ "length": 30.0 })).expect("valid");
    let z = c.water.absorbing_zone.expect("zone");
    assert_eq!(z.form, Some(ZoneForm::Both));
    assert_eq!(z.ramp, Some(ZoneRamp::Quadratic));
    let nu = z.strength.expect("resolved");
    assert!(
        (nu - 0.65 * (2.0 * PI * 9.8 / 30.0f64).sqrt()).abs() < 1e-12,
        "{nu}"
    );
}

/// `check` on the paper's mesh with ln r in metres (its literal D11
/// kernel, σ ≈ 0.09 1/s): a 60 m zone of the default form leaves no
/// growing mode (σ = 0; every eigenvalue of the damped surface has Re s ≤
/// 0 to round-off). The `kinematic` form damps φ̇ only, which cannot
/// stabilise a negative stiffness, and leaves σ > 0 (docs/validation.md).
#[test]
fn check_reports_no_growing_mode_with_the_zone() {
    let c = landing_fsi::plan::paper();
    assert_eq!(c.water.log_kernel_length, Some(1.0));
    let without = landing_fsi::tools::check::CheckReport::new(&c);
    let sigma0 = without.kernel_growth_rate.expect("reported");
    let c = paper_with_zone(serde_json::json!({ "length": 60.0 })).expect("valid");
    let with = landing_fsi::tools::check::CheckReport::new(&c);
    let sigma = with.kernel_growth_rate.expect("reported");
    println!("σ without the zone {sigma0:.4} 1/s, with it {sigma:.3e} 1/s");
    assert!(sigma0 > 0.06);
    assert!(sigma <= 0.0, "σ = {sigma}");
    let text = with.to_string();
    assert!(text.contains("no growing free-surface mode"), "{text}");
    assert!(text.contains("absorbing zone  60 m"), "{text}");
}

/// `check` compares the zone with the waves the run excites that reach it
/// within the run: a 1 m zone 6.5 m from the beam, 20 s, the aircraft's
/// 2.56 m wave (2 m/s) is longer than the zone and reaches it (waves from
/// 0.27 m up do): warned, naming the field; a 5 m zone is not.
#[test]
fn check_warns_of_a_zone_too_short_for_the_run() {
    let make = |length: f64| {
        let mut c = landing_fsi::plan::paper();
        c.water.free_surface_elements_per_side = 20;
        c.water.log_kernel_length = None;
        c.water.absorbing_zone = Some(zone(length));
        c.time.end = 20.0;
        landing_fsi::plan::resolve(c).expect("valid")
    };
    let r = landing_fsi::tools::check::CheckReport::new(&make(1.0));
    let z = r.absorbing_zone.as_ref().expect("zone");
    assert!((z.distance - 6.5).abs() < 1e-9 && z.shortest_reaching < 0.3);
    let w: Vec<_> = r
        .warnings
        .iter()
        .filter(|w| w.kind == "zone_too_short")
        .collect();
    assert_eq!(w.len(), 1, "{:?}", r.warnings);
    assert!(
        w[0].message.contains("(phase speed V_X0), 2.56")
            && w[0].fields.contains(&"water.absorbing_zone.length"),
        "{}",
        w[0]
    );
    let r = landing_fsi::tools::check::CheckReport::new(&make(5.0));
    assert!(
        r.warnings.iter().all(|w| w.kind != "zone_too_short"),
        "{:?}",
        r.warnings
    );
}

/// The slow growth on a short free surface that docs/validation.md §17
/// found (§7.2's landing, `closed`, default kernel, 100 elements a side:
/// the swing of W_mid about its mean grows 2.2× over the minute, though
/// the fixed-beam surface has no growing mode): a 25 m zone on the same
/// 37.5 m surface stops it — the swing over 50–60 s is no larger than over
/// 10–20 s (2 % allowed, as there) — while without it the growth is seen
/// again (asserted > 1.5×).
#[test]
fn zone_stops_the_slow_growth_on_a_short_surface() {
    let swing = |z: Option<f64>| {
        let mut c = landing_fsi::plan::paper();
        c.water.log_kernel_length = None;
        c.water.wetted_surface = WettedSurface::Closed;
        c.water.free_surface_elements_per_side = 100;
        c.water.absorbing_zone = z.map(zone);
        c.time.end = 60.0;
        let (_, h) = common::run(&c);
        let t = h.series("t");
        let w = h.series("floating_w_mid_over_d");
        let band = |a: f64, b: f64| {
            let sel: Vec<f64> = (0..t.len())
                .filter(|&i| t[i] >= a && t[i] <= b)
                .map(|i| w[i])
                .collect();
            let m = sel.iter().sum::<f64>() / sel.len() as f64;
            max_abs(sel.iter().map(|x| x - m))
        };
        (band(10.0, 20.0), band(50.0, 60.0))
    };
    let (a, b) = swing(Some(25.0));
    let (a0, b0) = swing(None);
    println!("W_mid swing 10–20 s → 50–60 s: with the zone {a:.4e} → {b:.4e}, without {a0:.4e} → {b0:.4e}");
    assert!(b <= 1.02 * a, "with the zone: {a} → {b}");
    assert!(b0 > 1.5 * a0, "without: {a0} → {b0}");
}
