//! Generalized-α on the coupled model (docs/model.md §7, docs/validation.md
//! §17): the paper's §7.2 landing under both schemes, the targets,
//! convergence in Δt, the energy the scheme removes, long-run stability.

mod common;
use common::*;
use landing_fsi::config::SchemeName;
use landing_fsi::observe::History;
use landing_fsi::Config;
use std::sync::OnceLock;

/// `c` stepped with generalized-α at ρ∞.
fn alpha(mut c: Config, rho: f64) -> Config {
    c.time.scheme = SchemeName::GeneralizedAlpha;
    c.time.newmark_alpha = None;
    c.time.newmark_delta = None;
    c.time.rho_infinity = Some(rho);
    c
}

/// The paper's §7.2 run under Newmark (index 0) and generalized-α at
/// ρ∞ = 0.5, 0.8 and the default (the last).
fn runs() -> &'static Vec<(String, History)> {
    static RUNS: OnceLock<Vec<(String, History)>> = OnceLock::new();
    RUNS.get_or_init(|| {
        let mut out = vec![("newmark".to_string(), run(&landing_fsi::plan::paper()).1)];
        for rho in [0.5, 0.8, landing_fsi::config::DEFAULT_RHO_INFINITY] {
            out.push((
                format!("ρ∞ = {rho}"),
                run(&alpha(landing_fsi::plan::paper(), rho)).1,
            ));
        }
        out
    })
}

fn peak_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// The largest work the landing beam's weight has done so far,
/// max_t (E_gravity(0) − E_gravity(t)) (J/m).
fn peak_gravity_work(h: &History) -> f64 {
    let g0 = h.energy[0].gravity;
    h.energy.iter().map(|e| g0 - e.gravity).fold(0.0, f64::max)
}

/// §7.2's targets: generalized-α at the default ρ∞ cuts the step-to-step
/// part of F_d, F_i and p_mid at least 20× (the landing beam's modes
/// above the Nyquist frequency are damped), moves the 7 Hz F_d peak and
/// the 2.18 Hz late p_mid peak by less than 1 %, keeps W_mid within 1 %
/// of Newmark's peak at every step, and removes less than 2 % of the peak
/// gravity work. Figures for ρ∞ = 0.5 and 0.8 are printed beside
/// (docs/validation.md §17).
#[test]
fn paper_case_is_smoothed_and_otherwise_unchanged() {
    let r = runs();
    let (_, nm) = &r[0];
    let t = nm.series("t");
    let metric = |h: &History, s: &str| alternating_rms(&h.series("t"), &h.series(s));
    let freq_fd =
        |h: &History| dominant_frequency(&t, &h.series("fd_over_f0"), 0.5, 5.0, 4.0, 20.0);
    let freq_p =
        |h: &History| dominant_frequency(&t, &h.series("p_mid_over_p0"), 3.0, 5.0, 1.0, 5.0);
    let w_nm = nm.series("floating_w_mid_over_d");
    let w_peak = peak_abs(&w_nm);
    println!(
        "{:<14} {:>10} {:>10} {:>10} {:>9} {:>9} {:>10} {:>10}",
        "scheme", "rms F_d", "rms F_i", "rms p_mid", "f F_d", "f p_mid", "ΔW_mid/pk", "E_num/W_g"
    );
    for (k, (name, h)) in r.iter().enumerate() {
        let w = h.series("floating_w_mid_over_d");
        let dw = w
            .iter()
            .zip(&w_nm)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
            / w_peak;
        let e_num = h.energy.last().unwrap().numerical_dissipated / peak_gravity_work(h);
        println!(
            "{name:<14} {:>10.3e} {:>10.3e} {:>10.3e} {:>9.4} {:>9.4} {:>10.3e} {:>10.3e}",
            metric(h, "fd_over_f0"),
            metric(h, "fi_over_f0"),
            metric(h, "p_mid_over_p0"),
            freq_fd(h),
            freq_p(h),
            dw,
            e_num
        );
        if k + 1 == r.len() {
            for s in ["fd_over_f0", "fi_over_f0", "p_mid_over_p0"] {
                let ratio = metric(nm, s) / metric(h, s);
                assert!(
                    ratio >= 20.0,
                    "{name}: {s} step-to-step falls only {ratio:.1}×"
                );
            }
            let df = freq_fd(h) / freq_fd(nm) - 1.0;
            let dp = freq_p(h) / freq_p(nm) - 1.0;
            assert!(df.abs() < 0.01, "{name}: F_d peak moves {df:e}");
            assert!(dp.abs() < 0.01, "{name}: p_mid peak moves {dp:e}");
            assert!(dw < 0.01, "{name}: W_mid off by {dw:e} of its peak");
            assert!(
                e_num.abs() < 0.02,
                "{name}: the scheme's energy change is {e_num:e} of the gravity work"
            );
        }
    }
}

/// The energy balance (D8) with the scheme's own energy change: every step
/// of generalized-α satisfies the equation at its α-points, not at its
/// ends, so the structure's energy changes by more than the trapezoidal
/// work of its forces; `numerical_dissipated` is that change (the identity
/// of src/time/scheme.rs's test, an algebraic consequence of the updates). With
/// it the residual is what it is under Newmark, the water's discretisation
/// alone: the two residual histories agree within 0.5 % of the peak
/// gravity work at every step, while the term itself reaches several times
/// that at ρ∞ = 0.5 (without it the balance would be off by as much).
#[test]
fn energy_balance_closes_with_the_schemes_term() {
    let r = runs();
    let nm = &r[0].1;
    let wg = peak_gravity_work(nm);
    assert!(nm.energy.iter().all(|e| e.numerical_dissipated == 0.0));
    for (name, h) in &r[1..] {
        let gap = h
            .energy
            .iter()
            .zip(&nm.energy)
            .fold(0.0f64, |m, (a, b)| m.max((a.residual - b.residual).abs()));
        let term = h
            .energy
            .iter()
            .fold(0.0f64, |m, e| m.max(e.numerical_dissipated.abs()));
        let e = h.energy.last().unwrap();
        println!(
            "{name}: residual gap to Newmark {:.3e} W_g; |numerical| up to {:.3e} W_g (end {:.3e}); damper {:.4e} vs Newmark {:.4e} J/m",
            gap / wg,
            term / wg,
            e.numerical_dissipated / wg,
            e.damper_dissipated,
            nm.energy.last().unwrap().damper_dissipated
        );
        assert!(gap < 0.005 * wg, "{name}: residual gap {gap:e}");
    }
    let half = &r[1];
    let term = half
        .1
        .energy
        .iter()
        .fold(0.0f64, |m, e| m.max(e.numerical_dissipated.abs()));
    assert!(term > 0.01 * wg, "{}: the term matters ({term:e})", half.0);
}

/// ρ∞ = 1 is Newmark's average-acceleration rule (src/time/scheme.rs): every
/// history sample and energy term of §7.2 is equal bit for bit.
#[test]
fn rho_infinity_one_is_newmark_bit_for_bit() {
    let nm = &runs()[0].1;
    let (_, one) = run(&alpha(landing_fsi::plan::paper(), 1.0));
    assert_eq!(one.rows.len(), nm.rows.len());
    for (a, b) in one.rows.iter().zip(&nm.rows) {
        assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()));
    }
    for (a, b) in one.energy.iter().zip(&nm.energy) {
        assert_eq!(a.residual.to_bits(), b.residual.to_bits());
    }
}

/// A 60 s run (12 000 steps; the aircraft stops on the deck at 4.3 s and
/// stays) under generalized-α shows no growth: the swing of W_mid and of
/// F_d about their means over the last 10 s is within 2 % of that over
/// 10–20 s. The paper's mesh with the energy-consistent `closed` surface
/// and the default kernel length (D11), so that growth could only come
/// from the scheme. (On a free surface ten times shorter the swing grows
/// 2.2× over the minute under Newmark and generalized-α alike, to four
/// digits: a property of that truncated model, not of either scheme;
/// docs/validation.md §17.)
#[test]
fn sixty_seconds_show_no_growth() {
    let mut c = alpha(
        landing_fsi::plan::paper(),
        landing_fsi::config::DEFAULT_RHO_INFINITY,
    );
    c.water.log_kernel_length = None;
    c.water.wetted_surface = landing_fsi::config::WettedSurface::Closed;
    c.time.end = 60.0;
    let (_, h) = run(&c);
    let t = h.series("t");
    let w = h.series("floating_w_mid_over_d");
    let fd = h.series("fd_over_f0");
    let band = |x: &[f64], a: f64, b: f64| {
        let m = mean_in(&t, x, a, b);
        (0..t.len())
            .filter(|&i| t[i] >= a && t[i] <= b)
            .fold(0.0f64, |acc, i| acc.max((x[i] - m).abs()))
    };
    let (w1, w2) = (band(&w, 10.0, 20.0), band(&w, 50.0, 60.0));
    let (f1, f2) = (band(&fd, 10.0, 20.0), band(&fd, 50.0, 60.0));
    println!("60 s: W_mid swing 10–20 s {w1:.4e}, 50–60 s {w2:.4e}; F_d swing {f1:.4e}, {f2:.4e}");
    assert!(
        w2 <= 1.02 * w1 && f2 <= 1.02 * f1,
        "growth: W {w1:e} → {w2:e}, F_d {f1:e} → {f2:e}"
    );
    assert!(h.rows.iter().flatten().all(|v| v.is_finite()));
}

/// Unilateral gear units under generalized-α (examples/airport-widebody.json,
/// the first 3 s): every step ends with a consistent contact set — acting
/// units push, free units carry nothing — and units do touch down.
#[test]
fn unilateral_units_stay_consistent() {
    let text = std::fs::read_to_string("examples/airport-widebody.json").unwrap();
    let mut c = Config::from_json(&text)
        .and_then(landing_fsi::plan::resolve)
        .unwrap();
    c.time.end = 3.0;
    let c = alpha(c, landing_fsi::config::DEFAULT_RHO_INFINITY);
    let mut touchdowns = 0;
    run_with(&c, |f| {
        let g = &f.obs.gear;
        for u in 0..g.force.len() {
            if g.in_contact[u] {
                assert!(
                    g.force[u] < 0.0,
                    "t = {}: unit {u} pulls ({} N)",
                    f.obs.t,
                    g.force[u]
                );
            } else {
                assert_eq!(
                    g.force[u], 0.0,
                    "t = {}: a free unit carries a force",
                    f.obs.t
                );
            }
        }
        touchdowns += f.obs.events.len();
    });
    assert!(touchdowns > 0, "the units touch down");
}

/// Refused before any work, each naming field, value and rule: ρ∞ outside
/// [0, 1], ρ∞ with Newmark, Newmark's parameters with generalized-α.
#[test]
fn scheme_parameters_are_checked() {
    let paper = std::fs::read_to_string("examples/paper-7.2.json").unwrap();
    let doc: serde_json::Value = serde_json::from_str(&paper).unwrap();
    let with = |f: &dyn Fn(&mut serde_json::Map<String, serde_json::Value>)| {
        let mut d = doc.clone();
        f(d["time"].as_object_mut().unwrap());
        Config::from_json(&d.to_string())
            .err()
            .map(|e| e.to_string())
    };
    let ga = |t: &mut serde_json::Map<String, serde_json::Value>| {
        t.remove("newmark_alpha");
        t.remove("newmark_delta");
        t.insert("scheme".into(), "generalized-alpha".into());
    };
    for (rho, ok) in [
        (-0.1, false),
        (0.0, true),
        (0.5, true),
        (1.0, true),
        (1.01, false),
    ] {
        let e = with(&|t| {
            ga(t);
            t.insert("rho_infinity".into(), rho.into());
        });
        assert_eq!(e.is_none(), ok, "ρ∞ = {rho}: {e:?}");
        if let Some(e) = e {
            assert!(
                e.contains(&format!("time.rho_infinity = {rho}: must lie in [0, 1]")),
                "{e}"
            );
        }
    }
    let e = with(&|t| {
        t.insert("rho_infinity".into(), 0.5.into());
    })
    .expect("ρ∞ with newmark");
    assert!(
        e.contains(
            "time.rho_infinity = 0.5: is a parameter of time.scheme = \"generalized-alpha\""
        ),
        "{e}"
    );
    let e = with(&|t| {
        ga(t);
        t.insert("newmark_delta".into(), 0.6.into());
    })
    .expect("δ with generalized-alpha");
    assert!(
        e.contains("time.newmark_delta = 0.6: is a parameter of time.scheme = \"newmark\""),
        "{e}"
    );
    let e = with(&|t| {
        t.insert("scheme".into(), "runge-kutta".into());
    })
    .expect("unknown scheme");
    assert!(
        e.contains("time.scheme") || e.contains("runge-kutta"),
        "{e}"
    );
}

/// The archive names the scheme and its parameters, and `diff` shows a
/// scheme change as a configuration difference.
#[test]
fn the_archive_names_the_scheme() {
    let dir = temp_path("alpha", "x");
    let dir = dir.parent().unwrap();
    let mut paths = Vec::new();
    for (name, c) in [("newmark", small()), ("alpha", alpha(small(), 0.5))] {
        let cfg = dir.join(format!("{name}.json"));
        std::fs::write(&cfg, serde_json::to_string(&c).unwrap()).unwrap();
        let out = dir.join(format!("{name}.mcap"));
        let o = bin()
            .args([
                "run",
                cfg.to_str().unwrap(),
                "-q",
                "--force",
                "-o",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        paths.push(out);
    }
    // `check` names it too.
    let o = bin()
        .args(["check", dir.join("alpha.json").to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("generalized-alpha") && text.contains("ρ∞ = 0.5"),
        "{text}"
    );
    let r = landing_fsi::archive::ArchiveReader::open(&paths[1]).unwrap();
    let m = r.metadata();
    assert!(m["scheme"].starts_with("generalized-alpha"), "{m:?}");
    assert_eq!(m["rho_infinity"], "0.5");
    let (am, af) = landing_fsi::time::scheme::Scheme::chung_hulbert(0.5);
    assert_eq!(m["alpha_m"], am.to_string());
    assert_eq!(m["alpha_f"], af.to_string());
    assert!(!m.contains_key("newmark_alpha"));
    let r0 = landing_fsi::archive::ArchiveReader::open(&paths[0]).unwrap();
    assert_eq!(r0.metadata()["newmark_delta"], "0.5");
    let o = bin()
        .args([
            "diff",
            paths[0].to_str().unwrap(),
            paths[1].to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("time.scheme") && text.contains("time.rho_infinity"),
        "{text}"
    );
}

/// Both water operators take the scheme's weights: under generalized-α the
/// fast operator's histories equal the dense one's to 1e-10 of each
/// series' peak (the agreement tests/fast_operator.rs asserts for Newmark).
#[test]
fn both_water_operators_agree() {
    use landing_fsi::config::WaterOperator;
    let runs: Vec<History> = [WaterOperator::Dense, WaterOperator::Fast]
        .iter()
        .map(|&op| {
            let mut c = alpha(small(), 0.5);
            c.water.operator = Some(op);
            run(&c).1
        })
        .collect();
    for k in 1..runs[0].rows[0].len() {
        let (a, b) = (runs[0].column(k), runs[1].column(k));
        let peak = peak_abs(&a).max(1e-300);
        let worst = a
            .iter()
            .zip(&b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(
            worst <= 1e-10 * peak,
            "column {k}: {worst:e} of peak {peak:e}"
        );
    }
}
