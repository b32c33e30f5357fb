//! Design quantities (src/observe/design.rs): the modes' second and third
//! derivatives, bending moment and shear force against closed forms and
//! equilibrium, the landing beam's acceleration against its position, and
//! the archive's envelopes against the archived steps.

mod common;
use common::*;
use landing_fsi::archive::{ArchiveOptions, ArchiveReader, ArchiveWriter};
use landing_fsi::observe::design::{Design, Envelope};
use landing_fsi::observe::{Fanout, Frame, Observation, Observer};
use landing_fsi::structure::beam_modes::BeamModes;
use landing_fsi::structure::sampling::DesignBasis;
use landing_fsi::water::green::Rule;
use landing_fsi::{Config, Model, Simulation};
use serde_json::Value;
use std::sync::atomic::AtomicBool;

/// The modes' derivatives written directly from docs/model.md §3 with cosh and
/// sinh (fine while μ stays small enough not to overflow).
fn direct(modes: &BeamModes, k: usize, x: f64, order: u8) -> f64 {
    let a = modes.half_length();
    let mu = modes.roots()[k];
    let s = mu / a;
    let u = mu * x / a;
    let p = s.powi(order as i32);
    let (ch, sh, c, sn) = (u.cosh(), u.sinh(), u.cos(), u.sin());
    if k % 2 == 0 {
        // ½[cosh u / cosh μ + cos u / cos μ]
        let (h, t) = match order {
            0 => (ch, c),
            1 => (sh, -sn),
            2 => (ch, -c),
            _ => (sh, sn),
        };
        0.5 * p * (h / mu.cosh() + t / mu.cos())
    } else {
        let (h, t) = match order {
            0 => (sh, sn),
            1 => (ch, c),
            2 => (sh, -sn),
            _ => (ch, -c),
        };
        0.5 * p * (h / mu.sinh() + t / mu.sin())
    }
}

/// Orders 2 and 3 equal the closed forms differentiated (modes 3–14, where
/// cosh μ is harmless), to 1e-12 of their scale ½(μ/a)^order.
#[test]
fn mode_derivatives_match_the_closed_forms() {
    let modes = BeamModes::new(15.0, 2000.0, 50.0, 14);
    let a = modes.half_length();
    for k in 2..14 {
        let s = modes.roots()[k] / a;
        for i in 0..=200 {
            let x = -a + 2.0 * a * i as f64 / 200.0;
            for order in 0..=3u8 {
                let scale = 0.5 * s.powi(order as i32);
                let got = modes.derivative(k, x, order);
                let want = direct(&modes, k, x, order);
                assert!(
                    (got - want).abs() <= 1e-12 * scale,
                    "mode {} order {order} at x = {x}: {got} vs {want}",
                    k + 1
                );
            }
        }
    }
    // The rigid modes: heave and pitch have no curvature.
    for x in [-a, -1.0, 0.0, 3.0, a] {
        for k in 0..2 {
            assert_eq!(modes.derivative(k, x, 2), 0.0);
            assert_eq!(modes.derivative(k, x, 3), 0.0);
        }
    }
}

/// Every derivative is the central difference of the one below it, up to
/// mode 400 (μ ≈ 627: cosh μ would overflow), with no non-finite value
/// anywhere on the beam including its ends. h = 10⁻⁴ a/μ makes the
/// difference's truncation (h s)²/6 ≈ 2·10⁻⁹ of the scale; 10⁻⁷ allowed.
#[test]
fn mode_derivatives_are_finite_differences_of_the_shapes_up_to_high_modes() {
    let modes = BeamModes::new(15.0, 2000.0, 50.0, 400);
    let a = modes.half_length();
    for k in (2..400).step_by(7).chain([398, 399]) {
        let s = modes.roots()[k] / a;
        let h = 1e-4 / s;
        for i in 0..=100 {
            let x = (-a + h) + (2.0 * (a - h)) * i as f64 / 100.0;
            for order in 1..=3u8 {
                let d = modes.derivative(k, x, order);
                assert!(d.is_finite(), "mode {} order {order} at {x}", k + 1);
                let fd = (modes.derivative(k, x + h, order - 1)
                    - modes.derivative(k, x - h, order - 1))
                    / (2.0 * h);
                let scale = 0.5 * s.powi(order as i32);
                assert!(
                    (d - fd).abs() <= 1e-7 * scale,
                    "mode {} order {order} at x = {x}: {d} vs difference {fd}",
                    k + 1
                );
            }
        }
        for x in [-a, a] {
            for order in 0..=3u8 {
                assert!(modes.derivative(k, x, order).is_finite());
            }
        }
    }
}

/// The curvatures are orthogonal with ∫ f_i″ f_j″ dx = (a/2)(μ_i/a)⁴ δ_ij
/// (docs/model.md §3: what makes K^(f) diagonal), modes 1–30, by a composite
/// Gauss rule (128 panels of 20 points, exact to round-off here), to 1e-10
/// of (a/2)(μ_max/a)⁴.
#[test]
fn curvatures_are_orthogonal_with_the_stiffness_norm() {
    let n = 30;
    let modes = BeamModes::new(15.0, 2000.0, 50.0, n);
    let a = modes.half_length();
    let rule = Rule::gauss(20);
    let panels = 128;
    let hw = a / panels as f64;
    let mut nodes = Vec::new();
    for p in 0..panels {
        let mid = -a + (2 * p + 1) as f64 * hw;
        for (&x, &w) in rule.nodes.iter().zip(&rule.weights) {
            nodes.push((mid + hw * x, w * hw));
        }
    }
    let curv: Vec<Vec<f64>> = (0..n)
        .map(|k| {
            nodes
                .iter()
                .map(|&(x, _)| modes.derivative(k, x, 2))
                .collect()
        })
        .collect();
    let top = 0.5 * a * (modes.roots()[n - 1] / a).powi(4);
    for i in 0..n {
        for j in 0..=i {
            let got: f64 = (0..nodes.len())
                .map(|q| nodes[q].1 * curv[i][q] * curv[j][q])
                .sum();
            let want = if i == j {
                0.5 * a * (modes.roots()[i] / a).powi(4)
            } else {
                0.0
            };
            assert!(
                (got - want).abs() < 1e-10 * top,
                "∫ f{}″ f{}″ = {got}, want {want}",
                i + 1,
                j + 1
            );
        }
    }
}

/// A design basis for the floating beam of `c` with `n` modes at `xs`.
fn floating_basis(c: &Config, n: usize, xs: &[f64]) -> (BeamModes, DesignBasis) {
    let fb = &c.floating_beam;
    let modes = BeamModes::new(fb.length, fb.bending_stiffness, fb.mass_per_length, n);
    let none = BeamModes::new(1.0, 1.0, 1.0, 0);
    let basis = DesignBasis::new(
        (&modes, fb.bending_stiffness),
        (&none, 1.0),
        xs,
        &[],
        &[],
        c.gravity,
    );
    (modes, basis)
}

/// The parked static load of the paper's beam: modal coordinates under a
/// downward point load `p` at `xc`, (K^(f) + K_d) Q = −p Φ(xc)ᵀ.
fn static_modal(c: &Config, modes: &BeamModes, p: f64, xc: f64) -> Vec<f64> {
    let fb = &c.floating_beam;
    let m = fb.mass_per_length * fb.length / 4.0;
    let kd = c.water.density * c.gravity * fb.length / 4.0;
    (0..modes.len())
        .map(|k| -p * modes.value(k, xc) / (m * modes.omega()[k].powi(2) + kd))
        .collect()
}

/// Static limit: the aircraft's weight (196 N/m) parked at X = 2.5 m on
/// the paper's beam. The modal bending moment and deflection converge to
/// the closed-form free–free beam on a Winkler foundation k = ρg
/// (Hetényi) as modes are added. Measured (max-norm over 301 points,
/// relative to the peak): the moment's gap falls about as 1/n (the
/// moment has a corner under the point load, so its modal terms fall
/// only as 1/μ²): 41 %, 21 %, 10 %, 5.0 %, 2.5 % for 16 … 256 modes, the
/// modal moment under the load short of the exact one, and first below
/// 1 % at NEEDED_FOR_MOMENT = 640 modes; the deflection (terms 1/μ⁴, gap
/// ~ 1/n³: 2.8 %, 0.37 %, 0.042 % …) at 24. Asserted: every doubling from
/// 16 to 256 shrinks the moment gap by 1.8–2.2 (first order), the modal
/// moment under the load is below the exact one, and the 1 % counts.
#[test]
fn static_moment_converges_to_hetenyi() {
    let c = landing_fsi::plan::paper();
    let fb = &c.floating_beam;
    let (ei, k) = (fb.bending_stiffness, c.water.density * c.gravity);
    let p = c.landing_beam.mass_per_length * c.landing_beam.length * c.gravity;
    let xc = 2.5;
    let xs: Vec<f64> = (0..=300).map(|i| -7.5 + 15.0 * i as f64 / 300.0).collect();
    let exact_m: Vec<f64> = xs
        .iter()
        .map(|&x| ei * hetenyi_derivative(ei, k, fb.length, p, xc, x, 2))
        .collect();
    let exact_w: Vec<f64> = xs
        .iter()
        .map(|&x| hetenyi(ei, k, fb.length, p, xc, x))
        .collect();
    let peak = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let (peak_m, peak_w) = (peak(&exact_m), peak(&exact_w));
    // The closed form's own checks. Under a downward point load the deck
    // is lowest, concave up (∂²W/∂X² > 0): the largest moment is there,
    // sagging.
    let at_load = ei * hetenyi_derivative(ei, k, fb.length, p, xc, xc, 2);
    assert!(at_load > 0.0 && (at_load.abs() - peak_m).abs() < 1e-9 * peak_m);
    // Infinite-beam check of the closed form: M(xc) → p/(4β) when the
    // load is far from the ends (βL/2 ≈ 5 here: within 1 %).
    let beta = (k / (4.0 * ei)).powf(0.25);
    let far = ei * hetenyi_derivative(ei, k, fb.length, p, 0.0, 0.0, 2);
    assert!((far / (p / (4.0 * beta)) - 1.0).abs() < 0.01, "{far}");

    let gap = |n: usize| -> (f64, f64) {
        let (modes, basis) = floating_basis(&c, n, &xs);
        let o = Observation {
            big_q: static_modal(&c, &modes, p, xc),
            big_q_ddot: vec![0.0; n],
            ..Observation::default()
        };
        let mut d = Design::default();
        basis.evaluate(&o, &mut d);
        // Under the load every elastic mode adds a sagging term: the modal
        // moment there grows towards the exact one from below.
        let under = d.floating_points.moment[200];
        assert!(
            xs[200] == xc && under < exact_m[200],
            "{under} vs {}",
            exact_m[200]
        );
        let gm = d
            .floating_points
            .moment
            .iter()
            .zip(&exact_m)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / peak_m;
        let gw = xs
            .iter()
            .zip(&exact_w)
            .map(|(&x, e)| {
                let w: f64 = (0..n).map(|j| modes.value(j, x) * o.big_q[j]).sum();
                (w - e).abs()
            })
            .fold(0.0, f64::max)
            / peak_w;
        (gm, gw)
    };
    let ns = [16, 32, 64, 128, 256];
    let gaps: Vec<(f64, f64)> = ns.iter().map(|&n| gap(n)).collect();
    for (n, (gm, gw)) in ns.iter().zip(&gaps) {
        println!("{n:>4} modes: moment gap {gm:.3e}, deflection gap {gw:.3e} (of the peak)");
    }
    for w in gaps.windows(2) {
        let ratio = w[0].0 / w[1].0;
        assert!(
            (1.8..2.2).contains(&ratio),
            "moment gap ratio {ratio} per doubling"
        );
    }
    // The fewest modes that bring each gap below 1 % (both gaps fall
    // monotonically with n: bisection on n).
    let fewest = |which: usize, mut lo: usize, mut hi: usize| {
        let below = |n: usize| {
            let g = gap(n);
            (if which == 0 { g.0 } else { g.1 }) < 0.01
        };
        assert!(!below(lo) && below(hi));
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if below(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    };
    let (nm, nw) = (fewest(0, 256, 1024), fewest(1, 4, 64));
    println!("1 % of the peak: moment from {nm} modes, deflection from {nw}");
    assert_eq!((nm, nw), (NEEDED_FOR_MOMENT, NEEDED_FOR_DEFLECTION));
}

/// Modes after which the static moment's gap first stays below 1 %
/// (measured by [`static_moment_converges_to_hetenyi`]).
const NEEDED_FOR_MOMENT: usize = 640;
/// The same for the deflection.
const NEEDED_FOR_DEFLECTION: usize = 24;

/// ∫_{x0}^{x1} of the piecewise-constant element values `p` over the
/// interface elements `[lo, hi]`.
fn element_integral(bounds: &[(f64, f64)], p: &[f64], x0: f64, x1: f64) -> f64 {
    bounds
        .iter()
        .zip(p)
        .map(|(&(lo, hi), &v)| v * (hi.min(x1) - lo.max(x0)).max(0.0))
        .sum()
}

/// Shear equilibrium at every interface centre of the frame. Returns per
/// centre (X, r, r_M): r is V(X) from the modes' third derivatives minus
/// the integral, from the nearer end, of the distributed loads on the
/// floating beam (hydrodynamic and hydrostatic pressure, gravity and
/// buoyancy, inertia −m_f Ẅ) and the gear force F_i where it lies in that
/// interval; r_M the same with each load replaced by its projection on
/// the M_f modes (Σ_m f_m (2/a) ∫ f_m q), which the modal equations
/// balance exactly.
fn shear_residuals(model: &Model, f: &Frame<'_>) -> Vec<(f64, f64, f64)> {
    let c = &model.config;
    let fb = &c.floating_beam;
    let o = f.obs;
    let a = 0.5 * fb.length;
    let fl = model.structure.floating_beam();
    let mesh = f.mesh;
    let bounds: Vec<(f64, f64)> = mesh.elements[mesh.interface.clone()]
        .iter()
        .map(|e| (e.start[0].min(e.end[0]), e.start[0].max(e.end[0])))
        .collect();
    let mut d = Design::default();
    f.design.evaluate(o, &mut d);
    let rho_g = c.water.density * c.gravity;
    let weight = (c.water.density * fb.draft - fb.mass_per_length) * c.gravity;
    let m_f = fb.mass_per_length;
    // Upward load on [x0, x1], point by point.
    let load = |x0: f64, x1: f64| {
        let hydrodynamic = element_integral(&bounds, &o.p_hydrodynamic, x0, x1);
        let modal: f64 = (0..fl.len())
            .map(|m| fl.integral(m, x0, x1) * (-rho_g * o.big_q[m] - m_f * o.big_q_ddot[m]))
            .sum();
        let gear = if o.x_contact >= x0 && o.x_contact < x1 {
            o.fi()
        } else {
            0.0
        };
        hydrodynamic + modal + weight * (x1 - x0) + gear
    };
    // Modal loads ∫ f_m q dX over the whole beam, each load exactly.
    let generalised: Vec<f64> = (0..fl.len())
        .map(|m| {
            let hydrodynamic: f64 = bounds
                .iter()
                .zip(&o.p_hydrodynamic)
                .map(|(&(lo, hi), p)| p * fl.integral(m, lo, hi))
                .sum();
            hydrodynamic - rho_g * 0.5 * a * o.big_q[m] - m_f * 0.5 * a * o.big_q_ddot[m]
                + weight * fl.integral(m, -a, a)
                + o.fi() * fl.value(m, o.x_contact)
        })
        .collect();
    let projected = |x0: f64, x1: f64| -> f64 {
        (0..fl.len())
            .map(|m| 2.0 / a * generalised[m] * fl.integral(m, x0, x1))
            .sum()
    };
    f.design
        .floating_centres()
        .iter()
        .zip(&d.floating_centres.shear)
        .map(|(&x, &v)| {
            let (full, proj) = if x <= 0.0 {
                (load(-a, x), projected(-a, x))
            } else {
                (-load(x, a), -projected(x, a))
            };
            (x, v - full, v - proj)
        })
        .collect()
}

/// Shear equilibrium in the coupled run (the paper's case on a short free
/// surface, 80 interface elements, at t = 0.25 s with the gear at
/// X_C = −2.0125 m), for M_f = 8, 16, 32, 64:
/// - with the loads projected on the modes, V balances them to round-off
///   (asserted below 1e-9 |F_i|): the modal equations hold at every step
///   and V = E_fI_f W‴ is their exact consequence;
/// - against the loads themselves the residual is the modes' truncation of
///   the loads, the gear's point load above all (a step in V that no
///   finite sum of smooth modes makes). Relative to |F_i|, measured: at
///   the centre nearest the gear (0.044 m from it) 0.49, 0.45, 0.40, 0.32
///   — the Gibbs overshoot of the step, of order one; beyond 1 m from the
///   gear 0.10, 0.093, 0.044, 0.027, about 1/M_f from 16 modes on; the rms
///   over the beam 0.125, 0.083, 0.057, 0.039, about 1/√M_f.
///   Asserted: every doubling of M_f shrinks the rms and the residual
///   beyond 1 m, and by 64 modes they are below 5 % and 3 %.
#[test]
fn shear_force_balances_the_loads_up_to_modal_truncation() {
    let (mut away, mut rms) = (Vec::new(), Vec::new());
    for nf in [8, 16, 32, 64] {
        let mut c = small();
        c.water.interface_elements = 80;
        c.floating_beam.modes = nf;
        let model = Model::new(&c).expect("model");
        let end = model.steps();
        let mut last = Vec::new();
        let (mut fi, mut xc) = (0.0, 0.0);
        let mut step = 0;
        run_with(&c, |f| {
            let r = shear_residuals(&model, f);
            let scale = f.obs.fi().abs();
            let exact = r.iter().map(|p| p.2.abs()).fold(0.0, f64::max);
            assert!(
                exact < 1e-9 * scale,
                "step {}: projected residual {exact}",
                f.obs.step
            );
            step = f.obs.step;
            if f.obs.step == end {
                last = r;
                fi = f.obs.fi();
                xc = f.obs.x_contact;
            }
        });
        assert_eq!(step, end);
        let far = last
            .iter()
            .filter(|p| (p.0 - xc).abs() >= 1.0)
            .map(|p| p.1.abs())
            .fold(0.0, f64::max)
            / fi.abs();
        let mean =
            (last.iter().map(|p| p.1 * p.1).sum::<f64>() / last.len() as f64).sqrt() / fi.abs();
        let near = last
            .iter()
            .min_by(|p, q| (p.0 - xc).abs().total_cmp(&(q.0 - xc).abs()))
            .map(|p| (p.0, p.1.abs() / fi.abs()))
            .expect("centres");
        println!(
            "M_f = {nf:>3}: residual/|F_i| beyond 1 m of the gear {far:.3e}, rms {mean:.3e}, \
             at X = {:.4} (gear at {xc:.4}) {:.3e}",
            near.0, near.1
        );
        away.push(far);
        rms.push(mean);
    }
    for k in 1..away.len() {
        assert!(
            away[k] < away[k - 1] && rms[k] < rms[k - 1],
            "{away:?} {rms:?}"
        );
    }
    assert!(away[3] < 0.03 && rms[3] < 0.05, "{away:?} {rms:?}");
}

/// The landing beam's centre acceleration against the second time
/// difference of its position (both as the archive has them): with
/// Newmark's average acceleration, (z_{n+1} − 2z_n + z_{n−1})/Δt² equals
/// (a_{n+1} + 2a_n + a_{n−1})/4 exactly, so it differs from a_n by
/// (Δt²/4) times the acceleration's own second difference: O(Δt²) once Δt
/// resolves what the acceleration holds. Asserted: the identity to 1e-9
/// of the peak acceleration at every step of the paper's case (16 landing
/// modes, Δt = 5 ms); and with 4 landing modes (the 16-mode centre
/// acceleration holds elastic modes up to ~1 kHz that no Δt here
/// resolves) halving Δt from 1 ms divides max |D²z − a| over
/// t ∈ [0.05, 0.25] s by 4 ± 10 % (measured 4.00).
#[test]
fn landing_centre_acceleration_is_the_second_difference_of_its_position() {
    let gap = |c: &Config| {
        let dt = c.time.step;
        let (mut z, mut acc, mut t) = (Vec::new(), Vec::new(), Vec::new());
        run_with(c, |f| {
            t.push(f.obs.t);
            z.push(f.obs.landing_z);
            acc.push(f.design.landing_centre_acceleration(f.obs));
        });
        let peak = acc.iter().fold(0.0f64, |m, a| m.max(a.abs()));
        let mut gap = 0.0f64;
        for n in 1..z.len() - 1 {
            let d2 = (z[n + 1] - 2.0 * z[n] + z[n - 1]) / (dt * dt);
            let newmark = 0.25 * (acc[n + 1] + 2.0 * acc[n] + acc[n - 1]);
            assert!(
                (d2 - newmark).abs() < 1e-9 * peak,
                "Δt = {dt}, t = {}: D²z {d2} vs Newmark mean {newmark}",
                t[n]
            );
            if t[n] >= 0.05 {
                gap = gap.max((d2 - acc[n]).abs());
            }
        }
        println!(
            "M_l = {}, Δt = {dt}: max |D²z − a| = {gap:.3e} m/s² (peak a {peak:.3e})",
            c.landing_beam.modes
        );
        gap
    };
    gap(&small());
    let mut gaps = Vec::new();
    for dt in [0.001, 0.0005] {
        let mut c = small();
        c.landing_beam.modes = 4;
        c.time.step = dt;
        gaps.push(gap(&c));
    }
    let ratio = gaps[0] / gaps[1];
    assert!((3.6..4.4).contains(&ratio), "ratio {ratio} for Δt halved");
}

/// The archive's envelope is what the archived steps hold: for every
/// position and quantity the /summary maximum and minimum equal the
/// largest and smallest over the /floating_beam and /landing_beam
/// messages, at the time of the first step that reaches them, and the
/// overall extremes pick the largest of those with its place.
#[test]
fn summary_envelope_is_the_extreme_of_the_archived_steps() {
    let c = small();
    let path = temp_path("design", "envelope.mcap");
    let model = Model::new(&c).expect("model");
    let mut own = EnvelopeCheck(Envelope::new(&model.design), Design::default());
    {
        let mut w =
            ArchiveWriter::create(&path, &model, &ArchiveOptions::default(), true).expect("create");
        let mut sinks = Fanout(vec![&mut w, &mut own]);
        Simulation::new(&model)
            .run(&mut sinks, &AtomicBool::new(false))
            .expect("run");
    }
    let r = ArchiveReader::open(&path).expect("open");
    let summary = r.run_summary().expect("read").expect("summary");
    let env = &summary["design_envelope"];
    let mut msgs: std::collections::BTreeMap<String, Vec<Value>> = Default::default();
    for m in r.messages() {
        let m = m.expect("message");
        msgs.entry(m.topic)
            .or_default()
            .push(serde_json::from_slice(&m.data).expect("json"));
    }
    let check = |topic: &str, field: &str, section: &str, quantity: &str| {
        let rows = &msgs[topic];
        let n = rows[0][field].as_array().expect("array").len();
        assert!(n > 0);
        for i in 0..n {
            let series: Vec<(f64, f64)> = rows
                .iter()
                .map(|r| (r[field][i].as_f64().unwrap(), r["t"].as_f64().unwrap()))
                .collect();
            let mut hi = series[0];
            let mut lo = series[0];
            for &s in &series {
                if s.0 > hi.0 {
                    hi = s;
                }
                if s.0 < lo.0 {
                    lo = s;
                }
            }
            let e = &env[section][quantity];
            assert_eq!(
                e["max"][i].as_f64(),
                Some(hi.0),
                "{section}.{quantity}[{i}]"
            );
            assert_eq!(e["t_max"][i].as_f64(), Some(hi.1));
            assert_eq!(e["min"][i].as_f64(), Some(lo.0));
            assert_eq!(e["t_min"][i].as_f64(), Some(lo.1));
        }
    };
    let fb = "/floating_beam";
    for (field, section, q) in [
        ("w_points", "floating_points", "w"),
        ("moment_points", "floating_points", "moment"),
        ("shear_points", "floating_points", "shear"),
        ("w_ddot_points", "floating_points", "acceleration"),
        ("w_centres", "floating_centres", "w"),
        ("moment_centres", "floating_centres", "moment"),
        ("shear_centres", "floating_centres", "shear"),
        ("w_ddot_centres", "floating_centres", "acceleration"),
    ] {
        check(fb, field, section, q);
    }
    for (field, q) in [
        ("w", "w"),
        ("moment", "moment"),
        ("shear", "shear"),
        ("w_ddot", "acceleration"),
    ] {
        check("/landing_beam", field, "landing_points", q);
    }
    // The overall largest floating moment is the largest of the two sets.
    let extremes = summary["design_extremes"].as_array().expect("extremes");
    let top = extremes
        .iter()
        .find(|e| e["beam"] == "floating" && e["quantity"] == "moment" && e["kind"] == "max")
        .expect("max moment");
    let all: Vec<f64> = ["floating_points", "floating_centres"]
        .iter()
        .flat_map(|s| env[s]["moment"]["max"].as_array().unwrap().clone())
        .map(|v| v.as_f64().unwrap())
        .collect();
    let best = all.iter().cloned().fold(f64::MIN, f64::max);
    assert_eq!(top["value"].as_f64(), Some(best));
    assert_eq!(extremes.len(), 16, "2 beams × 4 quantities × max/min");
    // An envelope kept beside the archive writer agrees with /summary.
    let mine = serde_json::to_value(own.0.extremes()).expect("json");
    assert_eq!(&mine, &summary["design_extremes"]);
    // Every message carries the mid-point moment in the paper's scale.
    let fb0 = &msgs[fb][10];
    let ratio = fb0["moment_mid"].as_f64().unwrap() / fb0["moment_mid_over_f0d"].as_f64().unwrap();
    assert!((ratio / landing_fsi::observe::Scales::of(&model.config).moment - 1.0).abs() < 1e-12);
}

/// An observer that keeps its own envelope, to compare with the archive's.
struct EnvelopeCheck(Envelope, Design);
impl Observer for EnvelopeCheck {
    fn observe(&mut self, f: &Frame<'_>) -> anyhow::Result<()> {
        f.design.evaluate(f.obs, &mut self.1);
        self.0.update(f.obs, &self.1);
        Ok(())
    }
}

/// Format versions at the edge: this build writes 4 and reads 1 to 4;
/// a file that says 5 is refused with the versions it could read. (The
/// version lives in the metadata record, which has no CRC: patching its
/// one-digit value gives the same file under another version.)
#[test]
fn archives_of_format_versions_1_to_4_are_read_and_5_refused() {
    assert_eq!(landing_fsi::archive::FORMAT_VERSION, 4);
    let mut c = small();
    c.time.end = 0.02;
    let model = Model::new(&c).expect("model");
    let path = temp_path("design", "v3.mcap");
    {
        let mut w =
            ArchiveWriter::create(&path, &model, &ArchiveOptions::default(), true).expect("create");
        Simulation::new(&model)
            .run(&mut w, &AtomicBool::new(false))
            .expect("run");
    }
    let bytes = std::fs::read(&path).expect("read");
    let key = b"\x0e\x00\x00\x00format_version\x01\x00\x00\x00";
    let at = bytes
        .windows(key.len())
        .position(|w| w == key)
        .expect("format_version in the metadata")
        + key.len();
    assert_eq!(bytes[at], b'4');
    let info = ArchiveReader::open(&path)
        .expect("v3")
        .info()
        .expect("info");
    assert_eq!(info.metadata["format_version"], "4");
    for (digit, readable) in [(b'1', true), (b'2', true), (b'3', true), (b'5', false)] {
        let mut patched = bytes.clone();
        patched[at] = digit;
        let p = temp_path("design", &format!("v{}.mcap", digit as char));
        std::fs::write(&p, patched).expect("write");
        match ArchiveReader::open(&p) {
            Ok(r) => {
                assert!(readable, "version {} was read", digit as char);
                assert_eq!(r.metadata()["format_version"], (digit as char).to_string());
            }
            Err(e) => {
                assert!(!readable, "version {} refused: {e}", digit as char);
                let msg = e.to_string();
                assert!(
                    msg.contains("format version 5; this build reads 1, 2, 3 and 4"),
                    "{msg}"
                );
            }
        }
    }
}

/// The largest floating-beam bending moment of a run: (value, X, t, X_C(t)).
fn largest_moment(c: &Config) -> (f64, f64, f64, f64) {
    let model = Model::new(c).expect("model");
    let mut env = EnvelopeCheck(Envelope::new(&model.design), Design::default());
    Simulation::new(&model)
        .run(&mut env, &AtomicBool::new(false))
        .expect("run");
    let e = env
        .0
        .extremes()
        .into_iter()
        .find(|e| e.beam == "floating" && e.quantity == "moment" && e.kind == "max")
        .expect("max");
    (e.value, e.x, e.t, model.motion.position(e.t))
}

/// The paper's landing on a shorter free surface (100 elements a side,
/// 80 interface elements, to t = 2.5 s): the largest floating-beam bending
/// moment is sagging and lies under the gear as it rolls past the middle
/// (X within one element of X_C at that time, t within 1.8–2.1 s), for
/// M_f = 16, 32, 64; its value converges in M_f (measured in
/// docs/validation.md; asserted: the change from 32 to 64 modes is less
/// than half the change from 16 to 32).
#[test]
fn largest_floating_moment_lies_under_the_gear_and_converges_in_modes() {
    let mut found = Vec::new();
    for nf in [16, 32, 64] {
        let mut c = small();
        c.water.interface_elements = 80;
        c.floating_beam.modes = nf;
        c.time.end = 2.5;
        let (m, x, t, xc) = largest_moment(&c);
        println!(
            "M_f = {nf:>3}: largest M = {m:.4} N at X = {x:.4} m, t = {t:.3} s (X_C = {xc:.4} m)"
        );
        assert!(m > 0.0 && (x - xc).abs() < 15.0 / 80.0 && (1.8..2.1).contains(&t));
        found.push(m);
    }
    assert!(
        (found[2] - found[1]).abs() < 0.5 * (found[1] - found[0]).abs(),
        "{found:?}"
    );
}

/// Under a parked unit (the static limit) the design values at the unit's
/// contact point converge to the closed forms: the floating beam's moment
/// and the two side limits of its shear force to Hetényi's free–free beam
/// on the ρg foundation, its deflection too, and the landing beam's
/// moment at its single unit to the two cantilevers' −m_l g l²/8. First
/// through the whole model (its static solution with the aircraft parked
/// at X_C = 2.5 m, 16 + 16 modes, through `Model::design`), then the
/// floating beam alone for 16 … 256 modes. Measured (gaps relative to the
/// exact value at the load, 16, 32, 64, 128, 256 modes): the moment
/// 41 %, 21 %, 10 %, 5.0 %, 2.5 % low — first order, 1/n, the same as
/// the largest gap along the beam (`static_moment_converges_to_hetenyi`),
/// since the gap is largest under the load; the shear's side limits, the
/// modal sum (which tends to the mean of the two) ∓ F/2: 3.6e-4, 1.0e-2,
/// 2.7e-5, 2.5e-3, 1.6e-6 — oscillating with where the load sits among
/// the modes' waves, the worst falling as 1/n; the deflection 2.8e-2 …
/// 6.4e-6 (1/n³). The landing beam's moment at its unit: 5.6 % (16
/// modes), 1.3 % (64), also 1/n.
#[test]
fn parked_unit_values_converge_to_the_closed_forms() {
    let c = landing_fsi::plan::paper();
    let fb = &c.floating_beam;
    let lb = &c.landing_beam;
    let (ei, k) = (fb.bending_stiffness, c.water.density * c.gravity);
    let p = lb.mass_per_length * lb.length * c.gravity;
    let xc = 2.5;
    let exact = |x: f64, n: u32| hetenyi_derivative(ei, k, fb.length, p, xc, x, n);
    let (m_exact, w_exact) = (ei * exact(xc, 2), exact(xc, 0));
    let (v_left, v_right) = (ei * exact(xc - 1e-9, 3), ei * exact(xc + 1e-9, 3));
    // The closed form's own statement of the jump: V(X⁺) − V(X⁻) = F = −p.
    assert!(
        ((v_right - v_left) + p).abs() < 1e-6 * p,
        "{v_left} {v_right}"
    );
    println!("exact under the load: M = {m_exact:.4} N, V⁻ = {v_left:.4}, V⁺ = {v_right:.4} N/m, W = {w_exact:.6e} m");

    // (a) The whole model parked: its floating state is the beam's static
    // modal solution under the weight, and Model::design derives at the
    // unit what the floating beam's own basis derives.
    let model = Model::new(&c).expect("model");
    let x = model.static_solution(xc);
    let nl = lb.modes;
    let nf = fb.modes;
    let mut o = Observation::with_units(1);
    o.q = x.as_slice()[..nl].to_vec();
    o.big_q = x.as_slice()[nl..].to_vec();
    o.q_ddot = vec![0.0; nl];
    o.big_q_ddot = vec![0.0; nf];
    o.x_contact = xc;
    o.gear.x_contact[0] = xc;
    o.gear.force[0] = -p;
    let mut d = Design::default();
    model.design.evaluate(&o, &mut d);
    let u = d.units.clone();
    assert_eq!(u.moment.len(), 1);
    let modal = static_modal(&c, model.structure.floating_beam(), p, xc);
    for (a, b) in o.big_q.iter().zip(&modal) {
        assert!((a - b).abs() < 1e-9 * modal[0].abs(), "{a} vs {b}");
    }
    assert!((u.shear_right[0] - u.shear_left[0] + p).abs() < 1e-12 * p);
    let m16 = u.moment[0];
    assert!(
        m16 > 0.0 && m16 < m_exact,
        "sagging, short of the exact: {m16}"
    );
    // The landing beam: two cantilevers from its unit, hogging.
    let cantilever = -lb.mass_per_length * c.gravity * lb.length * lb.length / 8.0;
    let landing_gap = |m: f64| (m - cantilever).abs() / cantilever.abs();
    println!(
        "landing moment at its unit: {:.5} N against {cantilever:.5} N (gap {:.2e}, 16 modes)",
        u.landing_moment[0],
        landing_gap(u.landing_moment[0])
    );
    let mut c64 = c.clone();
    c64.landing_beam.modes = 64;
    let m64 = Model::new(&c64).expect("model");
    let x64 = m64.static_solution(xc);
    o.q = x64.as_slice()[..64].to_vec();
    o.q_ddot = vec![0.0; 64];
    o.big_q = x64.as_slice()[64..].to_vec();
    m64.design.evaluate(&o, &mut d);
    let l64 = d.units.landing_moment[0];
    println!(
        "landing moment at its unit, 64 modes: {l64:.5} N (gap {:.2e})",
        landing_gap(l64)
    );
    assert!(landing_gap(l64) < 0.5 * landing_gap(u.landing_moment[0]));
    assert!(landing_gap(l64) < 0.03);

    // (b) The floating beam alone, 16 … 256 modes.
    let none = BeamModes::new(1.0, 1.0, 1.0, 0);
    let gaps: Vec<[f64; 4]> = [16, 32, 64, 128, 256]
        .iter()
        .map(|&n| {
            let (modes, basis) = floating_basis(&c, n, &[]);
            let basis = basis.with_gear_units(&modes, &none, &[0.0]);
            let mut o = Observation::with_units(1);
            o.big_q = static_modal(&c, &modes, p, xc);
            o.big_q_ddot = vec![0.0; n];
            o.gear.x_contact[0] = xc;
            o.gear.force[0] = -p;
            let mut s = landing_fsi::observe::design::UnitSection::default();
            basis.evaluate_units(&o, &mut s);
            if n == 16 {
                // The model's static state equals static_modal to 1e-9.
                assert!((s.moment[0] - m16).abs() < 1e-9 * m16, "the model's basis is the beam's");
            }
            let g = [
                (m_exact - s.moment[0]) / m_exact,
                (s.shear_left[0] - v_left) / v_left.abs(),
                (s.shear_right[0] - v_right) / v_right.abs(),
                (s.w[0] - w_exact) / w_exact.abs(),
            ];
            println!(
                "{n:>4} modes: M {:.4} N (gap {:.3e}), V⁻ {:.4} ({:.2e}), V⁺ {:.4} ({:.2e}), W gap {:.2e}",
                s.moment[0], g[0], s.shear_left[0], g[1], s.shear_right[0], g[2], g[3]
            );
            g
        })
        .collect();
    for w in gaps.windows(2) {
        assert!(w[1][0] > 0.0, "short of the exact moment");
        let ratio = w[0][0] / w[1][0];
        assert!((1.8..2.2).contains(&ratio), "moment gap ratio {ratio}");
    }
    assert!((0.40..0.42).contains(&gaps[0][0]), "{}", gaps[0][0]);
    // The shear's side limits: within 1.1 % at every count, their worst
    // (at 32 and 128 modes) falling as 1/n.
    for g in &gaps {
        assert!(g[1].abs() < 0.011 && g[2].abs() < 0.011, "{g:?}");
    }
    assert!(gaps[3][1].abs() < 0.3 * gaps[1][1].abs(), "{gaps:?}");
    // The deflection: 1/n³.
    for w in gaps.windows(2) {
        let ratio = w[0][3].abs() / w[1][3].abs();
        assert!((6.0..10.0).contains(&ratio), "deflection gap ratio {ratio}");
    }
}

/// Two gear units (the paper's gear split in halves at two landing-beam
/// output points): where a unit's moving contact point coincides with a
/// floating-beam output point, /gear's values under the unit are
/// /floating_beam's at that point — moment and acceleration bit for bit
/// (the same sums in the same order), deflection and the mean of the two
/// shear side limits to round-off (1e-12 of the field's peak: another
/// summation) — and the landing moment at x̄_u is /landing_beam's at that
/// output point bit for bit; the side limits differ by the unit's force;
/// every /gear message is valid against its schema; and /summary's
/// `gear_unit_envelopes` are the extremes of the archived /gear values,
/// with the time and contact point of the first step that reaches each.
#[test]
fn unit_values_are_the_output_point_values_where_they_coincide_and_bound_the_envelope() {
    use landing_fsi::config::{GearSpec, GearUnit};
    let mut c = small();
    let one = Model::new(&c).expect("model");
    let g = c.gear.units()[0].clone();
    let (i0, i1) = (2, 7);
    let at = [one.landing_points[i0], one.landing_points[i1]];
    c.gear = GearSpec::Units(
        [("main", at[0]), ("nose", at[1])]
            .into_iter()
            .map(|(name, position)| GearUnit {
                name: name.into(),
                position,
                stiffness: 0.5 * g.stiffness,
                damping: 0.5 * g.damping,
                free_length: g.free_length,
                lateral: 0.0,
                footprint: None,
            })
            .collect(),
    );
    // The contact points at a few steps, then output points there.
    let picked = [0usize, 7, 23, 50];
    let contact = std::sync::Mutex::new(Vec::new());
    run_with(&c, |f| {
        if picked.contains(&f.obs.step) {
            contact.lock().unwrap().push(f.obs.gear.x_contact.clone());
        }
    });
    let contact = contact.into_inner().unwrap();
    c.output.floating_points = Some(contact.iter().flatten().copied().collect());
    let model = Model::new(&c).expect("model");
    let path = temp_path("design", "units.mcap");
    {
        let mut w =
            ArchiveWriter::create(&path, &model, &ArchiveOptions::default(), true).expect("create");
        Simulation::new(&model)
            .run(&mut w, &AtomicBool::new(false))
            .expect("run");
    }
    let r = ArchiveReader::open(&path).expect("open");
    let gear_schema: Value =
        serde_json::from_str(landing_fsi::archive::Topic::Gear.schema()).expect("schema");
    let validator = jsonschema::validator_for(&gear_schema).expect("validator");
    let mut by_topic: std::collections::BTreeMap<String, Vec<Value>> = Default::default();
    for m in r.messages() {
        let m = m.expect("message");
        by_topic
            .entry(m.topic)
            .or_default()
            .push(serde_json::from_slice(&m.data).expect("json"));
    }
    let gear = &by_topic["/gear"];
    assert_eq!(gear.len(), 51);
    for m in gear {
        assert!(validator.is_valid(m), "{m}");
    }
    let f = |v: &Value, k: &str, i: usize| v[k][i].as_f64().expect(k);
    let peak = |topic: &str, k: &str| {
        by_topic[topic]
            .iter()
            .flat_map(|m| {
                m[k].as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap().abs())
            })
            .fold(0.0, f64::max)
    };
    let (w_peak, v_peak) = (
        peak("/floating_beam", "w_points"),
        peak("/floating_beam", "shear_points"),
    );
    for (p, &step) in picked.iter().enumerate() {
        let gm = &gear[step];
        let fm = &by_topic["/floating_beam"][step];
        let lm = &by_topic["/landing_beam"][step];
        assert_eq!(gm["step"].as_u64(), Some(step as u64));
        for u in 0..2 {
            let j = 2 * p + u;
            assert_eq!(f(gm, "unit_x_contact", u), contact[p][u]);
            assert_eq!(f(gm, "unit_deck_moment", u), f(fm, "moment_points", j));
            assert_eq!(f(gm, "unit_deck_w_ddot", u), f(fm, "w_ddot_points", j));
            assert!((f(gm, "unit_deck_w", u) - f(fm, "w_points", j)).abs() < 1e-12 * w_peak);
            let mean = 0.5 * (f(gm, "unit_deck_shear_left", u) + f(gm, "unit_deck_shear_right", u));
            assert!((mean - f(fm, "shear_points", j)).abs() < 1e-12 * v_peak);
            let li = [i0, i1][u];
            assert_eq!(f(gm, "unit_landing_moment", u), f(lm, "moment", li));
        }
    }
    // The jump across each unit is its force, at every step.
    for m in gear {
        for u in 0..2 {
            let jump = f(m, "unit_deck_shear_right", u) - f(m, "unit_deck_shear_left", u);
            let force = f(m, "unit_force", u);
            assert!(
                (jump - force).abs() <= 1e-12 * force.abs().max(v_peak),
                "{jump} vs {force}"
            );
        }
    }
    // The envelopes are the archived extremes, with when and where.
    let summary = r.run_summary().expect("read").expect("summary");
    let envs = summary["gear_unit_envelopes"]
        .as_array()
        .expect("envelopes");
    assert_eq!(envs.len(), 2);
    for (u, env) in envs.iter().enumerate() {
        assert_eq!(env["name"], ["main", "nose"][u]);
        for (q, field) in [
            ("w", "unit_deck_w"),
            ("acceleration", "unit_deck_w_ddot"),
            ("moment", "unit_deck_moment"),
            ("shear_left", "unit_deck_shear_left"),
            ("shear_right", "unit_deck_shear_right"),
            ("landing_moment", "unit_landing_moment"),
        ] {
            let rows: Vec<(f64, f64, f64)> = gear
                .iter()
                .map(|m| {
                    (
                        f(m, field, u),
                        m["t"].as_f64().unwrap(),
                        f(m, "unit_x_contact", u),
                    )
                })
                .collect();
            let (mut hi, mut lo) = (rows[0], rows[0]);
            for &r in &rows {
                if r.0 > hi.0 {
                    hi = r;
                }
                if r.0 < lo.0 {
                    lo = r;
                }
            }
            let e = &env[q];
            let got = |k: &str| e[k].as_f64().unwrap();
            assert_eq!((got("max"), got("t_max"), got("x_max")), hi, "{u} {q}");
            assert_eq!((got("min"), got("t_min"), got("x_min")), lo, "{u} {q}");
        }
    }
    // `info` prints them, per unit.
    let out = bin().arg("info").arg(&path).output().expect("info runs");
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    let m = envs[1]["moment"]["max"].as_f64().unwrap();
    assert!(text.contains("under gear"), "{text}");
    assert!(
        text.lines()
            .any(|l| l.contains("deck moment") && l.contains(&format!("{m:.5e}"))),
        "{text}"
    );
    assert!(
        text.lines().any(|l| l.trim_start().starts_with("nose")),
        "{text}"
    );
}
