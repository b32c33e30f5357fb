//! Archive cost on the paper's §7.2 case: the same run with and without
//! the archive (every step, every topic), alternated; prints the times,
//! their ratio, archive bytes per step and the write rate.
//! `cargo bench --bench archive [-- REPEATS]`.

use landing_fsi::archive::{ArchiveOptions, ArchiveWriter};
use landing_fsi::observe::Discard;
use landing_fsi::{Config, Model, Simulation};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

fn main() {
    let repeats: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(3);
    let config = Config::paper();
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
    let _ = std::fs::remove_file(&path);
    let best = |v: &[f64]| v.iter().cloned().fold(f64::INFINITY, f64::min);
    let (p, a) = (best(&plain), best(&archived));
    let steps = config.steps() as f64 + 1.0;
    println!("§7.2, 1000 steps, every topic at every step ({repeats} runs each, best):");
    println!(
        "  without archive {p:.3} s, with archive {a:.3} s, ratio {:.2}",
        a / p
    );
    println!(
        "  archive {:.1} MB, {:.0} bytes/step, written at {:.1} MB/s of run time",
        bytes as f64 / 1e6,
        bytes as f64 / steps,
        bytes as f64 / 1e6 / a
    );
}
