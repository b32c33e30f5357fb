//! Archive cost on the paper's §7.2 case: the same run with and without
//! the archive (every step, every topic), alternated; prints the times,
//! their ratio, archive bytes per step and the write rate; then the
//! chunks' zstd settings against plain level 1 on the archive's own JSON.
//! `cargo bench --bench archive [-- REPEATS]`.

use landing_fsi::archive::{ArchiveOptions, ArchiveReader, ArchiveWriter, Compressor};
use landing_fsi::observe::Discard;
use landing_fsi::{Model, Simulation};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

fn main() {
    let repeats: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(3);
    let config = landing_fsi::plan::paper();
    let path = std::env::temp_dir().join(format!("landing-fsi-bench-{}.mcap", std::process::id()));
    let (mut plain, mut archived) = (Vec::new(), Vec::new());
    let mut bytes = 0;
    for _ in 0..repeats {
        let t = Instant::now();
        let model = Model::new(&config).expect("paper case");
        Simulation::new(&model)
            .run(&mut Discard, &AtomicBool::new(false))
            .expect("run");
        plain.push(t.elapsed().as_secs_f64());

        let t = Instant::now();
        let model = Model::new(&config).expect("paper case");
        let mut w = ArchiveWriter::create(&path, &model, &ArchiveOptions::default(), true)
            .expect("archive");
        Simulation::new(&model)
            .run(&mut w, &AtomicBool::new(false))
            .expect("run");
        archived.push(t.elapsed().as_secs_f64());
        bytes = std::fs::metadata(&path).expect("archive").len();
    }
    let best = |v: &[f64]| v.iter().cloned().fold(f64::INFINITY, f64::min);
    let median = |v: &[f64]| {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (p, a) = (best(&plain), best(&archived));
    let (pm, am) = (median(&plain), median(&archived));
    let steps = config.steps() as f64 + 1.0;
    println!("§7.2, 1000 steps, every topic at every step ({repeats} runs each, alternated):");
    println!(
        "  best:   without archive {p:.3} s, with archive {a:.3} s, ratio {:.2}",
        a / p
    );
    println!(
        "  median: without archive {pm:.3} s, with archive {am:.3} s, ratio {:.2}",
        am / pm
    );
    println!(
        "  archive {:.1} MB, {:.0} bytes/step, written at {:.1} MB/s of run time",
        bytes as f64 / 1e6,
        bytes as f64 / steps,
        bytes as f64 / 1e6 / a
    );

    // The archive's JSON, cut into pieces the size of its chunks.
    let reader = ArchiveReader::open(&path).expect("archive");
    let json: Vec<u8> = reader
        .messages()
        .flat_map(|m| m.expect("message").data)
        .collect();
    let _ = std::fs::remove_file(&path);
    let piece = json.len() / 50;
    let rate = |compress: &mut dyn FnMut(&[u8]) -> usize| {
        let mut out = (f64::INFINITY, 0);
        for _ in 0..repeats {
            let t = Instant::now();
            let size = json.chunks(piece).map(&mut *compress).sum();
            out = (out.0.min(t.elapsed().as_secs_f64()), size);
        }
        (
            json.len() as f64 / 1e6 / out.0,
            json.len() as f64 / out.1 as f64,
        )
    };
    let mut chunks = Compressor::new().expect("zstd");
    let ours = rate(&mut |d| chunks.compress(d).expect("zstd").len());
    let mut level1 = zstd::bulk::Compressor::new(1).expect("zstd");
    let plain1 = rate(&mut |d| level1.compress(d).expect("zstd").len());
    println!(
        "  zstd on {:.0} MB of JSON in {:.1} MB pieces, one thread:",
        json.len() as f64 / 1e6,
        piece as f64 / 1e6
    );
    println!(
        "    the archive's settings {:.0} MB/s, ratio {:.2}",
        ours.0, ours.1
    );
    println!(
        "    plain level 1          {:.0} MB/s, ratio {:.2}",
        plain1.0, plain1.1
    );
}
