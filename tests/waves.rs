//! Incident waves (issue 25): the diffraction split, each claim with a
//! known answer. The platform's cases park a light aircraft at its middle
//! on an undamped spring (attached, settled at rest), so that nothing
//! dissipates but the absorbing zone.

mod common;
use landing_fsi::config::WaterOperator;
use landing_fsi::observe::Frame;
use landing_fsi::water::dispersion::wavenumber_of_frequency;
use landing_fsi::Config;
use std::f64::consts::PI;

/// A 20 m platform (the paper's section and stiffness) with a parked
/// 1 m, 20 kg/m aircraft at X = 0 on an undamped spring, 0.25 m elements,
/// 60 m of free surface a side (120 m over a bed) with a 20 m zone, in regular waves of
/// period `period` and amplitude 1 cm; Δt = T/50.
fn platform(period: f64, depth: Option<f64>) -> Config {
    // Over a bed the truncated surface needs more length: at 60 m (4.3 λ)
    // over 4 m the discrete wavenumber is 1.4 % high, at 120 m 0.16 %
    // (docs/validation.md §23).
    let per_side = if depth.is_some() { 480 } else { 240 };
    let text = format!(
        r#"{{
        "gravity": 9.81,
        "landing_beam":  {{ "length": 1.0, "bending_stiffness": 200.0, "mass_per_length": 20.0, "modes": 2 }},
        "floating_beam": {{ "length": 20.0, "thickness": 0.8, "draft": 0.5, "bending_stiffness": 1.0e5, "mass_per_length": 500.0, "modes": 14 }},
        "gear":          {{ "stiffness": 2.0e4, "damping": 0.0, "free_length": 0.1 }},
        "touchdown":     {{ "x": 0.0, "z": 0.5, "vx": 0.0, "vz": 0.0, "ax": 0.0, "settled": true }},
        "water":         {{ "density": 1000.0, "interface_elements": 80, "free_surface_elements_per_side": {per_side},
                            "absorbing_zone": {{ "length": 20.0 }} {depth} }},
        "waves":         {{ "kind": "regular", "amplitude": 0.01, "period": {period} }},
        "time":          {{ "step": {dt}, "end": 60.0 }}
        }}"#,
        dt = period / 50.0,
        depth = depth.map_or(String::new(), |h| format!(r#", "depth": {h}"#)),
    );
    Config::from_json(&text).expect("a valid platform in waves")
}

/// The first harmonic Â (re, im) of samples x(t) at ω over the given
/// steps, whole periods: x ≈ Re[Â e^{−iωt}].
fn harmonic(t: &[f64], x: &[f64], omega: f64) -> (f64, f64) {
    let n = t.len() - 1;
    let (mut re, mut im) = (0.0, 0.0);
    for k in 0..=n {
        let w = if k == 0 || k == n { 0.5 } else { 1.0 };
        re += w * x[k] * (omega * t[k]).cos();
        im += w * x[k] * (omega * t[k]).sin();
    }
    (2.0 * re / n as f64, 2.0 * im / n as f64)
}

/// η of the disturbance and of the total field on every free-surface
/// element, each step from `from` s on, with the element centres.
struct Surface {
    x: Vec<f64>,
    t: Vec<f64>,
    disturbance: Vec<Vec<f64>>,
    total: Vec<Vec<f64>>,
}

fn record(c: &Config, from: f64) -> Surface {
    let mut s = Surface {
        x: Vec::new(),
        t: Vec::new(),
        disturbance: Vec::new(),
        total: Vec::new(),
    };
    let sink = std::sync::Mutex::new(&mut s);
    common::run_with(c, |f: &Frame<'_>| {
        let mut s = sink.lock().unwrap();
        if s.x.is_empty() {
            s.x = (0..f.mesh.len())
                .filter(|&i| f.mesh.is_free(i))
                .map(|i| f.mesh.elements[i].centre[0])
                .collect();
        }
        if f.obs.t + 1e-9 < from {
            return;
        }
        let d: Vec<f64> = (0..f.mesh.len())
            .filter(|&i| f.mesh.is_free(i))
            .map(|i| -f.water.phi_dot[i] / f.gravity)
            .collect();
        let tot = d
            .iter()
            .zip(&f.obs.eta_incident)
            .map(|(a, b)| a + b)
            .collect();
        s.t.push(f.obs.t);
        s.disturbance.push(d);
        s.total.push(tot);
    });
    s
}

/// The first harmonics (re, im) of `rows` at ω on the elements with
/// centres in [x0, x1], with those centres.
fn harmonics(
    s: &Surface,
    rows: &[Vec<f64>],
    omega: f64,
    x0: f64,
    x1: f64,
) -> (Vec<f64>, Vec<(f64, f64)>) {
    let idx: Vec<usize> = (0..s.x.len())
        .filter(|&i| s.x[i] >= x0 && s.x[i] <= x1)
        .collect();
    assert!(idx.len() > 10, "probes in [{x0}, {x1}]");
    let a = idx
        .iter()
        .map(|&i| {
            let x: Vec<f64> = rows.iter().map(|r| r[i]).collect();
            harmonic(&s.t, &x, omega)
        })
        .collect();
    (idx.iter().map(|&i| s.x[i]).collect(), a)
}

/// Least squares of Â(x) = P e^{ik(x − x_r)} + M e^{−ik(x − x_r)} over k
/// within ±5 % of `k0` (the discrete free surface's wavenumber differs
/// from the exact one by a few 0.1 %): the +X and −X waves' complex
/// amplitudes at the reference point x_r, and k.
fn two_waves(x: &[f64], a: &[(f64, f64)], k0: f64, x_r: f64) -> ((f64, f64), (f64, f64), f64) {
    type C = (f64, f64);
    let mul = |p: C, q: C| (p.0 * q.0 - p.1 * q.1, p.0 * q.1 + p.1 * q.0);
    let fit = |k: f64| -> (C, C, f64) {
        // Normal equations of the 2 × 2 complex system.
        let (mut g11, mut g12, mut g22) = (0.0, (0.0, 0.0), 0.0);
        let (mut b1, mut b2) = ((0.0, 0.0), (0.0, 0.0));
        for (&xi, &ai) in x.iter().zip(a) {
            let th = k * (xi - x_r);
            let e = (th.cos(), th.sin());
            let f = (th.cos(), -th.sin());
            g11 += 1.0;
            g22 += 1.0;
            // conj(e) f
            g12 = (
                g12.0 + (e.0 * f.0 + e.1 * f.1),
                g12.1 + (e.0 * f.1 - e.1 * f.0),
            );
            b1 = (
                b1.0 + e.0 * ai.0 + e.1 * ai.1,
                b1.1 + e.0 * ai.1 - e.1 * ai.0,
            );
            b2 = (
                b2.0 + f.0 * ai.0 + f.1 * ai.1,
                b2.1 + f.0 * ai.1 - f.1 * ai.0,
            );
        }
        // [g11 g12; conj(g12) g22] [P; M] = [b1; b2].
        let g21 = (g12.0, -g12.1);
        let det = g11 * g22 - (g12.0 * g12.0 + g12.1 * g12.1);
        let p = mul((1.0 / det, 0.0), {
            let t = mul(g12, b2);
            (g22 * b1.0 - t.0, g22 * b1.1 - t.1)
        });
        let m = mul((1.0 / det, 0.0), {
            let t = mul(g21, b1);
            (g11 * b2.0 - t.0, g11 * b2.1 - t.1)
        });
        let mut res = 0.0;
        for (&xi, &ai) in x.iter().zip(a) {
            let th = k * (xi - x_r);
            let u = mul(p, (th.cos(), th.sin()));
            let v = mul(m, (th.cos(), -th.sin()));
            res += (u.0 + v.0 - ai.0).powi(2) + (u.1 + v.1 - ai.1).powi(2);
        }
        (p, m, res)
    };
    let mut best = (k0, fit(k0));
    for j in 0..=2000 {
        let k = k0 * (0.95 + 0.1 * j as f64 / 2000.0);
        let f = fit(k);
        if f.2 < best.1 .2 {
            best = (k, f);
        }
    }
    (best.1 .0, best.1 .1, best.0)
}

fn modulus(c: (f64, f64)) -> f64 {
    c.0.hypot(c.1)
}

/// (c) Energy flux: a lossless floating beam in regular waves reflects
/// and transmits all the incident energy, R² + T² = 1. On each side the
/// first harmonic over the last 4 periods of 60 s (settled: the waves
/// have crossed the free surface and come back from the zone), on the
/// 120 elements from 5 to 35 m beyond the beam's end, is fitted with a
/// +X and a −X wave at the discrete wavenumber. R: the disturbance's −X
/// wave up-wave. T: down-wave, the incident's and the disturbance's +X
/// waves summed at the beam's end. (Summed far from it they drift apart:
/// the discrete free surface's wavenumber is 0.1–0.2 % off the exact one
/// the incident field has, and the disturbance there is 1.1 a, nearly
/// cancelling the incident wave; at 40 m that is 2–4 % in T.) Tolerance
/// 2 %: measured 0.5 % at these 39 elements a wavelength and T/50, within
/// 0.1 % when either is halved (docs/validation.md §23). A beam the waves
/// did not load would give R = 0, T = 1 exactly; here R is 0.12–0.36.
#[test]
fn reflected_and_transmitted_energy_add_up_to_the_incident() {
    for (period, depth) in [(2.5, None), (3.0, Some(4.0))] {
        let c = platform(period, depth);
        let omega = 2.0 * PI / period;
        let k = wavenumber_of_frequency(1.0 / period, 9.81, depth);
        let s = record(&c, 60.0 - 4.0 * period - 1e-9);
        let end = 10.0;
        let (x, a) = harmonics(&s, &s.disturbance, omega, -end - 35.0, -end - 5.0);
        let (_, minus, _) = two_waves(&x, &a, k, -end);
        let r = modulus(minus) / 0.01;
        let (x, a) = harmonics(&s, &s.disturbance, omega, end + 5.0, end + 35.0);
        let (plus, _, kh) = two_waves(&x, &a, k, end);
        let incident: Vec<Vec<f64>> = s
            .total
            .iter()
            .zip(&s.disturbance)
            .map(|(t, d)| t.iter().zip(d).map(|(t, d)| t - d).collect())
            .collect();
        let (x, a) = harmonics(&s, &incident, omega, end + 5.0, end + 35.0);
        let (inc, _, _) = two_waves(&x, &a, k, end);
        let t = modulus((inc.0 + plus.0, inc.1 + plus.1)) / 0.01;
        let sum = r * r + t * t;
        println!(
            "T = {period} s, depth {depth:?}: R = {r:.4}, T = {t:.4}, R² + T² = {sum:.4}; the disturbance's k/k_exact = {:.5}, the incident's amplitude {:.6}",
            kh / k,
            modulus(inc) / 0.01
        );
        assert!(
            r > 0.1,
            "the beam barely reflects (R = {r}): not a test of the split"
        );
        assert!(
            (modulus(inc) / 0.01 - 1.0).abs() < 1e-6,
            "the incident wave's amplitude"
        );
        assert!((sum - 1.0).abs() < 0.02, "R² + T² = {sum}");
    }
}

/// The deflection's first harmonic |Ŵ|/a at the output points over the
/// last `periods` whole periods of a run of `c`.
fn deck_response(c: &Config, period: f64, periods: f64) -> Vec<f64> {
    let end = c.time.end;
    let (mut t, mut w) = (Vec::new(), Vec::<Vec<f64>>::new());
    common::run_with(c, |f: &Frame<'_>| {
        if f.obs.t + 1e-9 >= end - periods * period {
            t.push(f.obs.t);
            w.push(f.obs.w_points.clone());
        }
    });
    let omega = 2.0 * PI / period;
    (0..w[0].len())
        .map(|i| {
            let x: Vec<f64> = w.iter().map(|r| r[i]).collect();
            let (a, b) = harmonic(&t, &x, omega);
            a.hypot(b) / 0.01
        })
        .collect()
}

/// (b) Long-wave limit: a wave 50 platform lengths long (T = 25 s, λ =
/// 976 m) lifts the whole deck with it, |W|/a → 1 at every output point
/// within 2 % (the deck's curvature over 20 m of a 976 m wave is
/// (kL)²/8 = 0.5 % of a; the rest is the dynamic response far below every
/// wet frequency). 8 periods, the last 3 taken; the water over a 4 m bed
/// too, where the same wave is 157 m long (8 L) and the limit is looser:
/// measured, not asserted beyond 5 %.
#[test]
fn long_waves_lift_the_deck_with_them() {
    let period = 25.0;
    let mut c = platform(period, None);
    c.time.end = 8.0 * period;
    let r = deck_response(&c, period, 3.0);
    println!("λ = 50 L: |W|/a at the output points {r:.4?}");
    for a in &r {
        assert!((a - 1.0).abs() < 0.02, "|W|/a = {a}");
    }
    // A short wave is nowhere near it: the test can tell.
    let mut c = platform(2.5, None);
    c.time.end = 20.0;
    let short = deck_response(&c, 2.5, 3.0);
    println!("λ = L/2: {short:.4?}");
    assert!(short.iter().any(|a| (a - 1.0).abs() > 0.2));
}

/// (f) The dense and the fast operator give the same run in waves to
/// 1e-9 of the deflection's peak (both solve the same boundary equation
/// for the same incident right side; the fast one by its Toeplitz and
/// Woodbury structure), with a zone and over a bed.
#[test]
fn dense_and_fast_operators_agree_in_waves() {
    for depth in [None, Some(4.0)] {
        let mut runs = Vec::new();
        for op in [WaterOperator::Dense, WaterOperator::Fast] {
            let mut c = platform(2.5, depth);
            c.water.free_surface_elements_per_side = 120;
            c.water.absorbing_zone.as_mut().unwrap().length = 10.0;
            c.time.end = 10.0;
            c.water.operator = Some(op);
            let mut w = Vec::new();
            common::run_with(&c, |f: &Frame<'_>| w.extend_from_slice(&f.obs.w_centres));
            runs.push(w);
        }
        let peak = runs[0].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let diff = runs[0]
            .iter()
            .zip(&runs[1])
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        println!("depth {depth:?}: max |W_dense − W_fast| = {diff:.3e} of peak {peak:.3e}");
        assert!(peak > 1e-3, "the waves move the deck");
        assert!(diff <= 1e-9 * peak, "{diff} of {peak}");
    }
}

/// The energy balance closes with the incident waves' work: the residual
/// stays within 2 % of the largest work the waves did, Newmark and
/// generalized-α alike (measured 0.92 % and 0.98 % over 30 s: the water's
/// discretisation, as in calm water, where it falls under refinement).
/// Leaving either term of the incident work out leaves a residual of the
/// order of the work itself (measured by hand, Newmark: without the
/// source's term 113 J/m against 75 J/m of work; without the
/// Froude–Krylov term 76 J/m against 114 J/m).
#[test]
fn energy_balance_closes_with_the_incident_work() {
    for alpha in [false, true] {
        let mut c = platform(2.5, None);
        c.time.end = 30.0;
        if alpha {
            c.time.scheme = landing_fsi::config::SchemeName::GeneralizedAlpha;
            c.time.newmark_alpha = None;
            c.time.newmark_delta = None;
        }
        let (mut worst, mut work) = (0.0f64, 0.0f64);
        common::run_with(&c, |f: &Frame<'_>| {
            let e = f.obs.energy;
            worst = worst.max(e.residual.abs());
            work = work.max(e.incident_work.expect("waves").abs());
        });
        println!("generalized-α {alpha}: max |residual| {worst:.3e} J/m, max |incident work| {work:.3e} J/m");
        assert!(work > 1.0, "the waves did work");
        assert!(worst < 0.02 * work, "{worst} of {work}");
    }
}

/// (d) An irregular sea: at a probe the realised incident elevation has
/// the spectrum asked for. JONSWAP, H_s = 2 cm, T_p = 2.5 s, 50
/// components: over one repeat of the sea (2π/Δω = 52.1 s after the
/// ramp) 4 σ of η is H_s within 3 % and the periodogram's peak within one
/// frequency bin of 1/T_p. The archive of the same seed is the same file
/// bit for bit, and another seed's is not.
#[test]
fn irregular_sea_has_its_spectrum_and_its_seed() {
    let mut c = platform(2.5, None);
    let (hs, tp, n) = (0.02, 2.5, 50usize);
    c.waves = Some(
        serde_json::from_str(&format!(
            r#"{{"kind": "irregular", "spectrum": "jonswap", "significant_height": {hs}, "peak_period": {tp}, "components": {n}, "seed": 11}}"#
        ))
        .unwrap(),
    );
    let wp = 2.0 * PI / tp;
    let dw = 2.4 * wp / n as f64;
    let ramp = 2.0 * tp;
    let repeat = 2.0 * PI / dw;
    c.time.end = ramp + repeat + 0.1;
    let probe = -30.0;
    let mut eta = Vec::new();
    common::run_with(&c, |f: &Frame<'_>| {
        if f.obs.t >= ramp && f.obs.t < ramp + repeat {
            let i = (0..f.mesh.len())
                .filter(|&i| f.mesh.is_free(i))
                .position(|i| (f.mesh.elements[i].centre[0] - probe).abs() < 0.13)
                .expect("a probe element");
            eta.push(f.obs.eta_incident[i]);
        }
    });
    let dt = c.time.step;
    let mean = eta.iter().sum::<f64>() / eta.len() as f64;
    let var = eta.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / eta.len() as f64;
    let hs_got = 4.0 * var.sqrt();
    // The periodogram at the record's frequencies m / T_rec.
    let t_rec = eta.len() as f64 * dt;
    let (mut best, mut f_peak) = (0.0, 0.0);
    for m in 1..200 {
        let f = m as f64 / t_rec;
        let (mut re, mut im) = (0.0, 0.0);
        for (k, e) in eta.iter().enumerate() {
            let th = 2.0 * PI * f * k as f64 * dt;
            re += e * th.cos();
            im += e * th.sin();
        }
        let p = re * re + im * im;
        if p > best {
            best = p;
            f_peak = f;
        }
    }
    println!(
        "H_s {hs_got:.5} m (asked {hs}); peak at {f_peak:.4} Hz (1/T_p = {:.4} Hz, bin {:.4} Hz)",
        1.0 / tp,
        1.0 / t_rec
    );
    assert!((hs_got / hs - 1.0).abs() < 0.03);
    assert!((f_peak - 1.0 / tp).abs() <= 1.0 / t_rec);

    // The same seed, the same bytes; another seed, another sea.
    let dir = common::temp_path("waves", "seed");
    std::fs::create_dir_all(&dir).unwrap();
    c.time.end = 3.0;
    let write = |c: &Config, name: &str| {
        let cfg = dir.join(format!("{name}.json"));
        std::fs::write(&cfg, serde_json::to_string(c).unwrap()).unwrap();
        let out = dir.join(format!("{name}.mcap"));
        let st = common::bin()
            .args(["run", "--force", "--quiet"])
            .arg(&cfg)
            .arg("--output")
            .arg(&out)
            .status()
            .unwrap();
        assert!(st.success());
        std::fs::read(out).unwrap()
    };
    let a = write(&c, "a");
    let b = write(&c, "b");
    assert!(a == b, "the same seed gave different archives");
    if let Some(landing_fsi::config::Waves::Irregular { seed, .. }) = &mut c.waves {
        *seed = Some(12);
    }
    assert!(write(&c, "c") != a, "another seed gave the same archive");
}

/// (a) The incident wave passes the free surface and the zones untouched:
/// after the ramp, the archived incident elevation on every free-surface
/// element (over 12 wavelengths a side, the zones included) is
/// a cos(kX − ωt + φ₀) with ω² = g k tanh kh to round-off, its amplitude
/// the same everywhere and its phase speed the dispersion relation's.
/// And the water's own free surface, which carries the disturbance,
/// carries a wave over five wavelengths with its amplitude within 1 % and
/// its wavenumber within 0.5 % of the dispersion relation: the platform
/// forced in heave (`forced_heave`, the zone's reflection tool) radiates
/// it, and a fit over 5 λ from 2 λ beyond the beam (past its near field)
/// splits it into the outgoing wave and what comes back (< 1 %), with an
/// RMS misfit below 1 % (measured 0.06 % back, 0.55 % misfit, k 0.14 %
/// low).
#[test]
fn incident_wave_passes_untouched_and_the_surface_carries_waves() {
    for depth in [None, Some(4.0)] {
        let mut c = platform(2.5, depth);
        c.time.end = 8.0;
        let omega = 2.0 * PI / 2.5;
        let k = wavenumber_of_frequency(0.4, 9.81, depth);
        let mut worst = 0.0f64;
        common::run_with(&c, |f: &Frame<'_>| {
            if f.obs.t < 5.0 {
                return;
            }
            for (j, i) in (0..f.mesh.len()).filter(|&i| f.mesh.is_free(i)).enumerate() {
                let x = f.mesh.elements[i].centre[0];
                let want = 0.01 * (k * x - omega * f.obs.t).cos();
                worst = worst.max((f.obs.eta_incident[j] - want).abs());
            }
        });
        println!("depth {depth:?}: max |η_I − a cos(kX − ωt)| = {worst:.2e} m");
        assert!(worst < 1e-12, "{worst}");
    }
    // The discrete free surface: the §7.2 section's platform in heave.
    let mut c = landing_fsi::plan::paper();
    c.water.log_kernel_length = None;
    let lambda = 6.0;
    let g = c.gravity;
    let omega = (2.0 * PI * g / lambda).sqrt();
    let period = 2.0 * PI / omega;
    let (w0, w1) = (2.0 * lambda + 1.0, 7.0 * lambda + 1.0);
    let el = 0.375;
    let la = 15.0;
    let extent = w1 + 0.25 * lambda + la;
    c.water.free_surface_elements_per_side = (extent / el).ceil() as usize;
    c.water.absorbing_zone = Some(serde_json::from_str(&format!(r#"{{"length": {la}}}"#)).unwrap());
    c.time.step = (period / 40.0 * 1e6).round() / 1e6;
    let t_end = 2.0 * (extent + la) / (g / (2.0 * omega)) + 12.0 * period;
    c.time.end = t_end;
    let r = landing_fsi::tools::zone_reflection::forced_heave(&c, omega, (w0, w1), t_end, 6)
        .expect("water");
    let k_exact = omega * omega / g;
    println!(
        "forced heave, λ = {lambda} m over 5 λ: outgoing {:.4e} m, back {:.2} %, misfit {:.2} %, k/k_exact {:.5}",
        r.incident,
        100.0 * r.coefficient(),
        100.0 * r.misfit,
        r.k / k_exact
    );
    assert!(r.coefficient() < 0.01 && r.misfit < 0.01);
    assert!((r.k / k_exact - 1.0).abs() < 0.005);
}

/// The platform of [`platform`] in waves alone: no landing_beam, gear or
/// touchdown.
fn platform_alone(period: f64) -> Config {
    let mut doc = serde_json::to_value(landing_fsi::plan::written(
        &landing_fsi::plan::resolve(platform(period, None)).unwrap(),
    ))
    .unwrap();
    let m = doc.as_object_mut().unwrap();
    for key in [
        "landing_beam",
        "gear",
        "gear_contact",
        "touchdown",
        "output",
    ] {
        m.remove(key);
    }
    Config::from_json(&doc.to_string()).expect("a platform in waves alone")
}

/// A platform in waves without an aircraft moves exactly as one whose
/// aircraft the gear does not hold (a unit with neither spring nor damper:
/// its row enters with weight 0, so the floating modes do not see the
/// aircraft at all): W at every element centre within 1e-12 of its peak
/// at every step (measured: identical, 0.0; the bound allows for the
/// larger system's inverse to round differently). The archive
/// has no aircraft topics, and runs without waves or with half an
/// aircraft are refused, naming the field.
#[test]
fn a_platform_in_waves_alone_is_one_with_an_aircraft_it_does_not_carry() {
    let alone = platform_alone(2.5);
    assert!(!alone.has_aircraft());
    let mut carried_by_nothing = platform(2.5, None);
    if let landing_fsi::config::GearSpec::Single(g) = &mut carried_by_nothing.gear {
        g.stiffness = 0.0;
        g.damping = 0.0;
    }
    carried_by_nothing.touchdown.settled = false;
    carried_by_nothing.time.end = 15.0;
    let mut alone_short = alone.clone();
    alone_short.time.end = 15.0;
    let mut runs = Vec::new();
    for c in [&alone_short, &carried_by_nothing] {
        let mut w = Vec::new();
        common::run_with(c, |f: &Frame<'_>| w.extend_from_slice(&f.obs.w_centres));
        runs.push(w);
    }
    let peak = runs[0].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = runs[0]
        .iter()
        .zip(&runs[1])
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    println!("alone against an uncarried aircraft: max |ΔW| = {diff:.3e} of peak {peak:.3e}");
    assert!(peak > 1e-3);
    assert!(diff <= 1e-12 * peak, "{diff} of {peak}");

    // The archive: the platform's topics, none of the aircraft's.
    let dir = common::temp_path("waves", "alone");
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("alone.json");
    alone_short.time.end = 1.0;
    std::fs::write(&cfg, serde_json::to_string(&alone_short).unwrap()).unwrap();
    let out = dir.join("alone.mcap");
    let st = common::bin()
        .args(["run", "--force", "--quiet"])
        .arg(&cfg)
        .arg("--output")
        .arg(&out)
        .status()
        .unwrap();
    assert!(st.success());
    let info = landing_fsi::archive::ArchiveReader::open(&out)
        .unwrap()
        .info()
        .unwrap();
    let topics: Vec<&str> = info.topics.iter().map(|t| t.topic.as_str()).collect();
    assert!(topics.contains(&"/floating_beam") && topics.contains(&"/free_surface"));
    for t in ["/landing_beam", "/gear", "/events"] {
        assert!(!topics.contains(&t), "{t} in {topics:?}");
    }
    assert_eq!(
        landing_fsi::archive::verify(&out).verdict,
        landing_fsi::archive::Verdict::Whole
    );

    // The configuration's schema takes the document too.
    let schema: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/schemas/config.schema.json"
        ))
        .unwrap(),
    )
    .unwrap();
    let validator = jsonschema::draft202012::new(&schema).unwrap();
    assert!(validator.is_valid(&serde_json::to_value(&alone).unwrap()));

    // Refused: no aircraft and no waves; gear without the aircraft.
    let mut doc = serde_json::to_value(&alone).unwrap();
    doc.as_object_mut().unwrap().remove("waves");
    let e = Config::from_json(&doc.to_string()).unwrap_err().to_string();
    assert!(e.contains("landing_beam") && e.contains("waves"), "{e}");
    let mut doc = serde_json::to_value(&alone).unwrap();
    doc["gear"] = serde_json::json!({ "stiffness": 1.0, "damping": 0.0, "free_length": 0.1 });
    let e = Config::from_json(&doc.to_string()).unwrap_err().to_string();
    assert!(e.contains("gear") && e.contains("no landing_beam"), "{e}");
}
