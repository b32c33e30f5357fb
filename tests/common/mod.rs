//! Shared helpers of the integration tests: running a configuration and
//! measuring what the histories show.
#![allow(dead_code)]

use landing_fsi::observe::{Frame, History, Observer};
use landing_fsi::{Config, Model, RunEnd, Simulation};
use std::sync::atomic::AtomicBool;

/// Run `config` to its end, keeping the headline histories.
pub fn run(config: &Config) -> (Model, History) {
    let model = Model::new(config).expect("valid model");
    let mut history = History::default();
    let end = Simulation::new(&model)
        .run(&mut history, &AtomicBool::new(false))
        .expect("observer never fails");
    assert!(matches!(end, RunEnd::Completed { .. }), "run ended {end}");
    (model, history)
}

/// Run `config` and hand every frame to `f`.
pub fn run_with(config: &Config, f: impl FnMut(&Frame<'_>) + Send) -> Model {
    struct Call<F>(F);
    impl<F: FnMut(&Frame<'_>) + Send> Observer for Call<F> {
        fn observe(&mut self, frame: &Frame<'_>) -> anyhow::Result<()> {
            (self.0)(frame);
            Ok(())
        }
    }
    let model = Model::new(config).expect("valid model");
    let end = Simulation::new(&model)
        .run(&mut Call(f), &AtomicBool::new(false))
        .expect("observer never fails");
    assert!(matches!(end, RunEnd::Completed { .. }), "run ended {end}");
    model
}

/// The aircraft parked at `x` from touchdown: no roll, no sink rate.
pub fn parked(mut c: Config, x: f64) -> Config {
    c.touchdown.x = x;
    c.touchdown.vx = 0.0;
    c.touchdown.ax = Some(0.0);
    c.touchdown.vz = 0.0;
    c
}

/// Index and time of the extreme (max if `largest`) of `x` over t ∈ [a, b].
pub fn extreme_in(t: &[f64], x: &[f64], a: f64, b: f64, largest: bool) -> (usize, f64) {
    let mut best: Option<usize> = None;
    for i in 0..t.len() {
        if t[i] < a || t[i] > b {
            continue;
        }
        match best {
            None => best = Some(i),
            Some(j) if (largest && x[i] > x[j]) || (!largest && x[i] < x[j]) => best = Some(i),
            _ => {}
        }
    }
    let i = best.expect("window holds samples");
    (i, t[i])
}

/// Frequency (Hz) of the strongest spectral peak of `x` over t ∈ [a, b]
/// within [lo, hi] Hz ([`landing_fsi::numerics::spectrum::spectral_peak`]:
/// Hann window, 0.001 Hz scan, parabolic refinement); panics with the
/// reason when there is no clear peak.
pub fn dominant_frequency(t: &[f64], x: &[f64], a: f64, b: f64, lo: f64, hi: f64) -> f64 {
    let s = landing_fsi::numerics::spectrum::spectral_peak(t, x, (a, b), (lo, hi));
    s.frequency
        .unwrap_or_else(|| panic!("no frequency: {}", s.reason.unwrap_or_default()))
}

/// Hann-windowed power spectrum ([`landing_fsi::numerics::spectrum::spectrum`]).
pub fn spectrum(
    t: &[f64],
    x: &[f64],
    a: f64,
    b: f64,
    lo: f64,
    hi: f64,
    df: f64,
) -> (Vec<f64>, Vec<f64>) {
    landing_fsi::numerics::spectrum::spectrum(t, x, (a, b), (lo, hi), df)
}

/// Mean of `x` over t ∈ [a, b].
pub fn mean_in(t: &[f64], x: &[f64], a: f64, b: f64) -> f64 {
    let v: Vec<f64> = (0..t.len())
        .filter(|&i| t[i] >= a && t[i] <= b)
        .map(|i| x[i])
        .collect();
    v.iter().sum::<f64>() / v.len() as f64
}

/// Value of a history series at time `t` (nearest sample).
pub fn at(t: &[f64], x: &[f64], time: f64) -> f64 {
    let i = (0..t.len())
        .min_by(|&i, &j| (t[i] - time).abs().total_cmp(&(t[j] - time).abs()))
        .expect("samples");
    x[i]
}

/// Files that are not whole landing-fsi archives, each with the words its
/// refusal must contain: `good` cut to two thirds, random bytes, an MCAP
/// file of another program, and a missing file. `temp(name)` gives paths.
pub fn unreadable_archives(
    good: &std::path::Path,
    temp: impl Fn(&str) -> std::path::PathBuf,
) -> Vec<(std::path::PathBuf, &'static str)> {
    let bytes = std::fs::read(good).expect("good archive");
    let cut = temp("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).expect("write");
    let random = temp("random.mcap");
    let noise: Vec<u8> = (0..5000u32)
        .map(|i| (i.wrapping_mul(2654435761) >> 13) as u8)
        .collect();
    std::fs::write(&random, noise).expect("write");
    let foreign = temp("foreign.mcap");
    {
        let file = std::fs::File::create(&foreign).expect("create");
        let mut w = mcap::Writer::new(std::io::BufWriter::new(file)).expect("mcap");
        let ch = w
            .add_channel(0, "/chatter", "json", &Default::default())
            .expect("channel");
        let header = mcap::records::MessageHeader {
            channel_id: ch,
            sequence: 0,
            log_time: 0,
            publish_time: 0,
        };
        w.write_to_known_channel(&header, b"{}").expect("message");
        w.finish().expect("finish");
    }
    let missing = temp("missing.mcap");
    let _ = std::fs::remove_file(&missing);
    vec![
        (cut, "truncated"),
        (random, "not an MCAP file"),
        (foreign, "not a landing-fsi archive"),
        (missing, "cannot read"),
    ]
}

/// The `landing-fsi` binary of this build.
pub fn bin() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_landing-fsi"))
}

/// A fresh path `name` in this test binary's temporary folder for `suite`.
pub fn temp_path(suite: &str, name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("landing-fsi-{suite}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let p = dir.join(name);
    let _ = std::fs::remove_file(&p);
    p
}

/// The paper's case on a short free surface: 240 elements, 50 steps of 5 ms.
pub fn small() -> Config {
    let mut c = landing_fsi::plan::paper();
    c.water.free_surface_elements_per_side = 100;
    c.time.end = 0.25;
    c
}

/// Closed-form deflection (Z up) of a free–free beam of length `l` on a
/// Winkler foundation `k` under a downward point load `p` at `xc`
/// ([`hetenyi_derivative`] of order 0).
pub fn hetenyi(ei: f64, k: f64, l: f64, p: f64, xc: f64, x: f64) -> f64 {
    hetenyi_derivative(ei, k, l, p, xc, x, 0)
}

/// The `n`-th x-derivative (n ≤ 3, x ≠ xc for n = 3) of the closed-form
/// deflection (Z up) of a free–free beam of length `l` on a Winkler
/// foundation `k` under a downward point load `p` at `xc`: the
/// infinite-beam solution (p β/2k) e^{−β|ξ|}(cos βξ + sin β|ξ|) plus the
/// four homogeneous solutions that zero moment and shear at both ends
/// (Hetényi's superposition). Homogeneous terms are written decaying away
/// from each end so the 4 × 4 system is well conditioned.
pub fn hetenyi_derivative(ei: f64, k: f64, l: f64, p: f64, xc: f64, x: f64, n: u32) -> f64 {
    use nalgebra::{Complex, Matrix4, Vector4};
    let beta = (k / (4.0 * ei)).powf(0.25);
    let a = 0.5 * l;
    let amp = p * beta / (2.0 * k);
    let s = Complex::new(-beta, beta);
    // n-th derivative of the infinite-beam solution at x (downward positive).
    let w_inf = |x: f64, n: u32| {
        let xi = x - xc;
        let v = (Complex::new(1.0, -1.0) * s.powu(n) * (s * xi.abs()).exp()).re;
        amp * v * if xi < 0.0 && n % 2 == 1 { -1.0 } else { 1.0 }
    };
    // Homogeneous basis: Re/Im of e^{s(x+a)}, decaying from the left end,
    // and of e^{s'(x−a)}, s' = β(1 + i), decaying from the right end.
    let sr = Complex::new(beta, beta);
    let basis = |j: usize, x: f64, n: u32| -> f64 {
        let (e, d) = if j < 2 {
            (s * (x + a), s)
        } else {
            (sr * (x - a), sr)
        };
        let z = d.powu(n) * e.exp();
        if j % 2 == 0 {
            z.re
        } else {
            z.im
        }
    };
    let mut m = Matrix4::zeros();
    let mut rhs = Vector4::zeros();
    for (row, (xe, order)) in [(-a, 2), (-a, 3), (a, 2), (a, 3)].into_iter().enumerate() {
        for j in 0..4 {
            m[(row, j)] = basis(j, xe, order);
        }
        rhs[row] = -w_inf(xe, order);
    }
    let coef = m.lu().solve(&rhs).expect("regular");
    let w = w_inf(x, n) + (0..4).map(|j| coef[j] * basis(j, x, n)).sum::<f64>();
    -w
}

/// Size of the step-to-step part of a series: rms over t ≥ 0.5 s of the
/// second difference / 4 (exactly the amplitude of a pure (−1)ⁿ signal;
/// a 7 Hz oscillation at Δt = 5 ms contributes only 1.2 % of its amplitude).
pub fn alternating_rms(t: &[f64], x: &[f64]) -> f64 {
    let v: Vec<f64> = (1..x.len() - 1)
        .filter(|&i| t[i] >= 0.5)
        .map(|i| (x[i + 1] - 2.0 * x[i] + x[i - 1]) / 4.0)
        .collect();
    (v.iter().map(|d| d * d).sum::<f64>() / v.len() as f64).sqrt()
}

/// The archive `bytes` rewritten by the stock `mcap` writer (its own
/// chunking, channels in the chunks, message indexes), with its metadata,
/// `/mesh` and `/mesh`'s schema saying format `version`.
pub fn rewrite_with_stock_writer(bytes: &[u8], out: &std::path::Path, version: &str) {
    rewrite_edited(bytes, out, version, &mut StockEdit::default());
}

/// A change to a message's header, given its topic.
pub type HeaderEdit<'a> = dyn FnMut(&str, &mut mcap::records::MessageHeader) + 'a;

/// What [`rewrite_edited`] changes in the copy.
#[derive(Default)]
pub struct StockEdit<'a> {
    /// Leave the metadata record out.
    pub drop_metadata: bool,
    /// Leave the config.json attachment out.
    pub drop_config: bool,
    /// Leave the /summary message out.
    pub drop_summary: bool,
    /// Leave these topics out (channels and messages), the metadata kept.
    pub drop_topics: Vec<&'a str>,
    /// Attach this as config.json instead, with its SHA-256 in the metadata.
    pub config: Option<Vec<u8>>,
    /// Change a message's header (by topic); called for every message.
    pub header: Option<&'a mut HeaderEdit<'a>>,
}

/// [`rewrite_with_stock_writer`] with `edit`'s changes.
pub fn rewrite_edited(
    bytes: &[u8],
    out: &std::path::Path,
    version: &str,
    edit: &mut StockEdit<'_>,
) {
    use std::collections::BTreeMap;
    let file = std::fs::File::create(out).unwrap();
    let mut w = mcap::WriteOptions::new()
        .profile("landing-fsi")
        .chunk_size(Some(64 * 1024))
        .create(std::io::BufWriter::new(file))
        .unwrap();
    let summary = mcap::read::Summary::read(bytes).unwrap().unwrap();
    for m in summary
        .metadata_indexes
        .iter()
        .filter(|_| !edit.drop_metadata)
    {
        let mut meta = mcap::read::metadata(bytes, m).unwrap();
        meta.metadata
            .insert("format_version".into(), version.into());
        if let Some(c) = &edit.config {
            meta.metadata
                .insert("config_sha256".into(), landing_fsi::archive::sha256_hex(c));
        }
        w.write_metadata(&meta).unwrap();
    }
    for a in summary
        .attachment_indexes
        .iter()
        .filter(|a| !(edit.drop_config && a.name == "config.json"))
    {
        let mut a = mcap::read::attachment(bytes, a).unwrap();
        if let (Some(c), "config.json") = (&edit.config, a.name.as_str()) {
            a.data = c.clone().into();
        }
        w.attach(&a).unwrap();
    }
    let mut ids = BTreeMap::new();
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let mut m = m.unwrap();
        if edit.drop_topics.contains(&m.channel.topic.as_str()) {
            continue;
        }
        if let std::collections::btree_map::Entry::Vacant(slot) = ids.entry(m.channel.id) {
            let s = m.channel.schema.as_ref().unwrap();
            let mut data = s.data.to_vec();
            if m.channel.topic == "/mesh" {
                // The schema of /mesh names its format version.
                let mut schema: serde_json::Value = serde_json::from_slice(&data).unwrap();
                schema["properties"]["format_version"]["const"] =
                    version.parse::<u64>().unwrap().into();
                data = serde_json::to_vec(&schema).unwrap();
            }
            let sid = w.add_schema(&s.name, &s.encoding, &data).unwrap();
            let cid = w
                .add_channel(
                    sid,
                    &m.channel.topic,
                    &m.channel.message_encoding,
                    &BTreeMap::new(),
                )
                .unwrap();
            slot.insert(cid);
        }
        if m.channel.topic == "/mesh" {
            let mut v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            v["format_version"] = version.parse::<u64>().unwrap().into();
            m.data = serde_json::to_vec(&v).unwrap().into();
        }
        if edit.drop_summary && m.channel.topic == "/summary" {
            continue;
        }
        let mut header = mcap::records::MessageHeader {
            channel_id: ids[&m.channel.id],
            sequence: m.sequence,
            log_time: m.log_time,
            publish_time: m.publish_time,
        };
        if let Some(f) = edit.header.as_mut() {
            f(&m.channel.topic, &mut header);
        }
        w.write_to_known_channel(&header, &m.data).unwrap();
    }
    w.finish().unwrap();
}

/// The floating beam's static deflection W(x) (m) with the aircraft parked
/// at `x_contact`: the modal static solution's floating coordinates summed
/// over the mode shapes at `x`.
pub fn static_deflection(model: &Model, x_contact: f64, x: f64) -> f64 {
    let q = model.static_solution(x_contact);
    let nl = model.structure.n_landing();
    let fl = model.structure.floating_beam();
    (0..fl.len()).map(|m| fl.value(m, x) * q[nl + m]).sum()
}
