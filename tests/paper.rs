//! The paper's §7.2 landing (docs/model.md §1): its statements checked on the
//! simulated histories of `examples/paper-7.2.json` (the `draft` surface,
//! ln r in metres). Each test names its measuring method. Where the model
//! does not reproduce the paper, the test asserts what the model gives and
//! docs/validation.md records the finding.

mod common;
use common::*;
use landing_fsi::observe::History;
use landing_fsi::Config;
use std::sync::OnceLock;

fn paper() -> &'static History {
    static RUN: OnceLock<History> = OnceLock::new();
    RUN.get_or_init(|| run(&landing_fsi::plan::paper()).1)
}

fn series(name: &str) -> (Vec<f64>, Vec<f64>) {
    let h = paper();
    (h.series("t"), h.series(name))
}

/// "W/d of the middle rises to a maximum at around 0.6 s": the largest
/// sample over the first second lies in [0.45, 0.75] s.
#[test]
fn midpoint_deflection_peaks_near_0_6_s() {
    let (t, w) = series("floating_w_mid_over_d");
    let (i, when) = extreme_in(&t, &w, 0.0, 1.0, true);
    println!("extreme {} at {when} s", w[i]);
    assert!(
        (0.45..=0.75).contains(&when),
        "max W/d {} at {when} s",
        w[i]
    );
    assert!(
        w[i] > 0.05,
        "the middle rises (elastic up-bulge), W/d = {}",
        w[i]
    );
}

/// "... and falls to its minimum at around 1.46 s as the aircraft passes":
/// the smallest sample over the run lies in [1.40, 1.65] s.
#[test]
fn midpoint_deflection_lowest_as_aircraft_passes() {
    let (t, w) = series("floating_w_mid_over_d");
    let (i, when) = extreme_in(&t, &w, 0.0, 5.0, false);
    println!("extreme {} at {when} s", w[i]);
    assert!(
        (1.40..=1.65).contains(&when),
        "min W/d {} at {when} s",
        w[i]
    );
}

/// "F_d/F_0 oscillates with a stable frequency of 7 Hz" and "F_i with the
/// same frequency": the strongest peak of the Hann-windowed spectrum over
/// t ∈ [0.5, 5] s within 4–20 Hz lies in [6, 8] Hz for both, and they agree
/// to 0.1 Hz (1/(4.5 s) = 0.22 Hz is the window's resolution; the peaks are
/// the same physical oscillation, so they coincide far better).
#[test]
fn resultant_and_gear_force_oscillate_near_7_hz() {
    let (t, fd) = series("fd_over_f0");
    let (_, fi) = series("fi_over_f0");
    let f_d = dominant_frequency(&t, &fd, 0.5, 5.0, 4.0, 20.0);
    let f_i = dominant_frequency(&t, &fi, 0.5, 5.0, 4.0, 20.0);
    println!("F_d peak {f_d} Hz, F_i peak {f_i} Hz");
    assert!((6.0..=8.0).contains(&f_d), "F_d peak at {f_d} Hz");
    assert!((6.0..=8.0).contains(&f_i), "F_i peak at {f_i} Hz");
    assert!((f_d - f_i).abs() < 0.1, "F_d {f_d} Hz vs F_i {f_i} Hz");
    // "The landing system's 4.31 Hz is lower."
    assert!(f_d > 4.31);
}

/// "The moment T_d/T_0 has the same frequency as F_d": same method; within
/// the window's resolution 0.22 Hz.
#[test]
fn moment_has_the_force_frequency() {
    let (t, fd) = series("fd_over_f0");
    let (_, td) = series("td_over_t0");
    let f_d = dominant_frequency(&t, &fd, 0.5, 5.0, 4.0, 20.0);
    let f_t = dominant_frequency(&t, &td, 0.5, 5.0, 4.0, 20.0);
    println!("T_d peak {f_t} Hz");
    assert!((f_d - f_t).abs() < 0.22, "F_d {f_d} Hz vs T_d {f_t} Hz");
}

/// "The dynamic position Z/d of the middle of the landing beam decreases to
/// its minimum at around 1.5 s": the smallest sample lies in [1.4, 1.65] s.
#[test]
fn landing_beam_lowest_near_1_5_s() {
    let (t, z) = series("landing_z_mid_over_d");
    let (i, when) = extreme_in(&t, &z, 0.0, 5.0, false);
    println!("extreme {} at {when} s", z[i]);
    assert!((1.4..=1.65).contains(&when), "min Z/d {} at {when} s", z[i]);
}

/// The gear carries the aircraft's weight once the impact has passed: the
/// mean F_i over the last second is −m_l l g = −0.4 F_0 to 2 % (the slow
/// swing of the deck as the aircraft brakes to a stop is what remains).
#[test]
fn gear_carries_the_weight() {
    let (t, fi) = series("fi_over_f0");
    let mean = mean_in(&t, &fi, 4.0, 5.0);
    println!("mean F_i/F_0 over 4-5 s: {mean}");
    let weight = -20.0 * 1.0 * 9.8 / (1000.0 * 9.8 * 0.05 * 1.0);
    assert!(
        (mean / weight - 1.0).abs() < 0.02,
        "mean F_i/F_0 {mean} vs {weight}"
    );
}

/// The mid-point pressure after 3 s (paper: "about 2.5 Hz"; its ANSYS
/// estimate of the beam's first frequency on the water, hydrostatic force
/// only, is 2.19 Hz). Measured as the strongest peak of the Hann-windowed
/// spectrum over t ∈ [3, 5] s within 1–5 Hz. The model gives 2.17 Hz,
/// converged in the number of floating modes (16, 24, 32, 40 give 2.18,
/// 2.17, 2.17, 2.17); the paper's 2.5 Hz is not reproduced.
/// docs/validation.md gives the wet-mode explanation.
#[test]
fn midpoint_pressure_settles_near_2_2_hz() {
    let (t, p) = series("p_mid_over_p0");
    let f = dominant_frequency(&t, &p, 3.0, 5.0, 1.0, 5.0);
    println!("p_mid peak after 3 s: {f} Hz");
    assert!((2.05..=2.3).contains(&f), "p_mid peak at {f} Hz");
    assert!(
        f < 2.5 - 0.15,
        "the paper's 2.5 Hz is not what the model gives: {f} Hz"
    );
}

/// "A stiffer floating beam raises the pressure frequency": halving and
/// doubling E_f I_f moves the late mid-point pressure peak (same method)
/// down and up. The frequencies follow a flexural-gravity wet mode of the
/// beam, ω² = (E_fI_f k⁴ + ρg)/(m_f + ρ/k), at k ≈ 2.4 m⁻¹: that relation
/// predicts the three within 10 %.
#[test]
fn stiffer_floating_beam_raises_the_pressure_frequency() {
    let (t, p) = series("p_mid_over_p0");
    let f = dominant_frequency(&t, &p, 3.0, 5.0, 1.0, 5.0);
    let mut freqs = Vec::new();
    for factor in [0.5, 2.0] {
        let mut c = landing_fsi::plan::paper();
        c.floating_beam.bending_stiffness *= factor;
        let (_, h) = run(&c);
        freqs.push(dominant_frequency(
            &h.series("t"),
            &h.series("p_mid_over_p0"),
            3.0,
            5.0,
            1.0,
            5.0,
        ));
    }
    println!(
        "p_mid peak for EI x0.5, x1, x2: {} {f} {} Hz",
        freqs[0], freqs[1]
    );
    assert!(
        freqs[0] < f && f < freqs[1],
        "EI ×0.5, ×1, ×2: {} {f} {} Hz",
        freqs[0],
        freqs[1]
    );
    let wet = |ei: f64| {
        let k: f64 = 2.4;
        ((ei * k.powi(4) + 9800.0) / (50.0 + 1000.0 / k)).sqrt() / (2.0 * std::f64::consts::PI)
    };
    for (ei, fm) in [(1000.0, freqs[0]), (2000.0, f), (4000.0, freqs[1])] {
        assert!(
            (fm / wet(ei) - 1.0).abs() < 0.1,
            "EI {ei}: measured {fm} Hz, wet mode {} Hz",
            wet(ei)
        );
    }
}

/// The step-to-step oscillation near the Nyquist frequency 1/(2Δt) in F_d
/// and F_i is a feature of the scheme: the landing beam's symmetric modes
/// 7, 9, … 15 lie above 100 Hz (mode 7 ≈ 100 Hz, mode 15 ≈ 940 Hz), where
/// Newmark's average-acceleration rule maps them onto a rotation of nearly
/// π per step, and the stiff damper (C = 10⁴ N s/m) feeds them from the
/// moving contact. Evidence: keeping only the landing modes below Nyquist
/// (M_l = 6, highest 61 Hz) or removing the damper cuts the step-to-step
/// part of F_d more than tenfold, while the 7 Hz content stays.
#[test]
fn step_to_step_oscillation_comes_from_landing_modes_above_nyquist() {
    let (t, fd) = series("fd_over_f0");
    let full = alternating_rms(&t, &fd);
    let mut c = landing_fsi::plan::paper();
    c.landing_beam.modes = 6;
    let (_, h6) = run(&c);
    let below = alternating_rms(&h6.series("t"), &h6.series("fd_over_f0"));
    let mut c = landing_fsi::plan::paper();
    c.gear.single_mut().unwrap().damping = 0.0;
    let (_, h0) = run(&c);
    let undamped = alternating_rms(&h0.series("t"), &h0.series("fd_over_f0"));
    println!("step-to-step rms of F_d/F_0: M_l = 16 {full}, M_l = 6 {below}, C = 0 {undamped}");
    assert!(full > 0.01, "the paper run shows it: rms {full} F_0");
    assert!(below < full / 10.0, "M_l = 6: {below} vs {full}");
    assert!(undamped < full / 10.0, "C = 0: {undamped} vs {full}");
    let f6 = dominant_frequency(
        &h6.series("t"),
        &h6.series("fd_over_f0"),
        0.5,
        5.0,
        4.0,
        20.0,
    );
    assert!(
        (6.0..=8.0).contains(&f6),
        "the 7 Hz oscillation stays: {f6} Hz"
    );
}

/// Why F_d rings at 7 Hz, above the 4.31 Hz of the landing system on its
/// spring: the damper (C ω ≈ 4·10⁵ N/m at 7 Hz, twenty times K) holds the
/// landing beam's centre, so the ring is its first symmetric bending mode
/// with the centre clamped — two cantilevers of length l/2:
/// f = 1.8751² / (2π (l/2)²) · √(E_lI_l/m_l) = 7.08 Hz. The paper's
/// parameter studies follow from that (its Figs. 13–15): F_d's frequency
/// falls with m_l and rises with E_lI_l as √(E_lI_l/m_l) (×2 each: ×1/√2
/// and ×√2, asserted to 3 %), and does not move with K (asserted to 1 %).
#[test]
fn force_frequency_is_the_clamped_landing_beam_mode() {
    let (t, fd) = series("fd_over_f0");
    let f = dominant_frequency(&t, &fd, 0.5, 5.0, 4.0, 20.0);
    let cantilever =
        1.8751f64.powi(2) / (2.0 * std::f64::consts::PI * 0.25) * (200.0f64 / 20.0).sqrt();
    println!("F_d {f} Hz, clamped-centre landing beam {cantilever} Hz");
    assert!((f / cantilever - 1.0).abs() < 0.02, "{f} vs {cantilever}");
    let measure = |edit: &dyn Fn(&mut Config)| {
        let mut c = landing_fsi::plan::paper();
        edit(&mut c);
        let (_, h) = run(&c);
        dominant_frequency(&h.series("t"), &h.series("fd_over_f0"), 0.5, 5.0, 4.0, 20.0)
    };
    let heavy = measure(&|c| c.landing_beam.mass_per_length *= 2.0);
    let stiff = measure(&|c| c.landing_beam.bending_stiffness *= 2.0);
    let spring = measure(&|c| c.gear.single_mut().unwrap().stiffness *= 2.0);
    println!("m_l ×2: {heavy} Hz, E_lI_l ×2: {stiff} Hz, K ×2: {spring} Hz");
    let r2 = 2f64.sqrt();
    assert!((heavy * r2 / f - 1.0).abs() < 0.03, "m_l ×2: {heavy}");
    assert!((stiff / (f * r2) - 1.0).abs() < 0.03, "E_lI_l ×2: {stiff}");
    assert!((spring / f - 1.0).abs() < 0.01, "K ×2: {spring}");
}

/// D2: the `paper` initial state (Φ̇ = 0 everywhere at t = 0) gives the same
/// displacements as the `consistent` one (measured: mid-point W equal to
/// 3e-13 of its peak; asserted 1e-9) but leaves a step-to-step zig-zag in
/// the pressure (rms of the second difference/4 over the first 0.5 s:
/// 0.19 p0 against 0.038 p0; asserted three times larger).
#[test]
fn paper_initial_state_adds_a_pressure_zigzag() {
    let (_, w) = series("floating_w_mid_over_d");
    let (_, p) = series("p_mid_over_p0");
    let mut c = landing_fsi::plan::paper();
    c.time.initial_state = landing_fsi::config::InitialState::Paper;
    let (_, h) = run(&c);
    let (wp, pp) = (h.series("floating_w_mid_over_d"), h.series("p_mid_over_p0"));
    let peak = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let dw = w
        .iter()
        .zip(&wp)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let early = |x: &[f64]| {
        let v: Vec<f64> = (1..100)
            .map(|i| (x[i + 1] - 2.0 * x[i] + x[i - 1]) / 4.0)
            .collect();
        (v.iter().map(|d| d * d).sum::<f64>() / v.len() as f64).sqrt()
    };
    let (zc, zp) = (early(&p), early(&pp));
    println!("W_mid gap {dw:.3e} of peak {peak:.3e}; p_mid step-to-step rms over 0.5 s: consistent {zc:.3e}, paper {zp:.3e}");
    assert!(dw < 1e-9 * peak, "displacements differ by {dw}");
    assert!(zp > 3.0 * zc, "zig-zag: paper {zp} vs consistent {zc}");
}
