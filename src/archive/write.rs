//! Writing the archive: the observer on the solver thread, the encoder on
//! its own thread.

use super::{metadata, options_dt_ns, Topic, CONFIG_ATTACHMENT, FORMAT_VERSION, METADATA_NAME};
use crate::mesh::{ElementKind, Mesh};
use crate::observe::{headline_of, Frame, Observation, Observer, Peaks, RunEnd, Scales};
use crate::Model;
use anyhow::{anyhow, Context};
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, WriteOptions, Writer};
use serde::Serialize;
use std::borrow::Cow;
use std::collections::{BTreeMap, BTreeSet};
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;

/// What to archive.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ArchiveOptions {
    /// Archive every N-th step (t = 0 always); 1 = every step.
    pub every: usize,
    /// The per-step topics to write (/mesh and /summary always are).
    pub topics: BTreeSet<Topic>,
}

impl Default for ArchiveOptions {
    fn default() -> Self {
        ArchiveOptions {
            every: 1,
            topics: Topic::per_step().collect(),
        }
    }
}

/// Steps in flight between the solver and the writer thread: enough to
/// ride out a slow chunk, bounded so memory stays flat.
const QUEUE: usize = 8;

/// Archived steps per MCAP chunk (chunks also end at 8 MiB): what a killed
/// run can lose, and large enough to compress well (§7.2: about 3 MiB).
const STEPS_PER_CHUNK: usize = 20;

/// One archived step, copied off the solver thread.
#[derive(Default)]
struct Snapshot {
    obs: Observation,
    phi: Vec<f64>,
    phi_dot: Vec<f64>,
}

enum Job {
    Step(Box<Snapshot>),
    Finish(RunEnd),
}

/// An [`Observer`] that writes the run archive. Create it before the run;
/// the run's end (`finish`) writes /summary and closes the file.
pub struct ArchiveWriter {
    every: usize,
    free_surface: Vec<usize>,
    jobs: Option<SyncSender<Job>>,
    recycled: Receiver<Box<Snapshot>>,
    thread: Option<JoinHandle<anyhow::Result<()>>>,
}

impl ArchiveWriter {
    /// Create `path` (refusing an existing file unless `force`) and write
    /// the header, schemas, channels, metadata, the resolved configuration
    /// and /mesh.
    pub fn create(
        path: &Path,
        model: &Model,
        options: &ArchiveOptions,
        force: bool,
    ) -> anyhow::Result<ArchiveWriter> {
        let file = if force {
            File::create(path)
        } else {
            File::options().write(true).create_new(true).open(path)
        }
        .map_err(|e| {
            if e.kind() == std::io::ErrorKind::AlreadyExists {
                anyhow!("{} exists; use --force to overwrite it", path.display())
            } else {
                anyhow!("cannot create {}: {e}", path.display())
            }
        })?;
        let config_json = serde_json::to_vec_pretty(&model.config).expect("config serialises");
        // Deterministic output: zstd in the writer thread itself (its
        // multi-threaded mode bought no speed on two cores), no clocks
        // anywhere. Level 1: the archive is written once and read rarely.
        let mut w = WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_threads(0)
            .chunk_size(Some(8 << 20))
            .compression_level(1)
            .profile("landing-fsi")
            .create(BufWriter::with_capacity(1 << 16, file))?;
        let mut channels = BTreeMap::new();
        let no_meta = BTreeMap::new();
        for topic in Topic::ALL {
            let wanted =
                matches!(topic, Topic::Mesh | Topic::Summary) || options.topics.contains(&topic);
            if !wanted {
                continue;
            }
            let schema = w.add_schema(
                &topic.schema_name(),
                "jsonschema",
                topic.schema().as_bytes(),
            )?;
            let channel = w.add_channel(schema, &topic.path(), "json", &no_meta)?;
            channels.insert(topic, channel);
        }
        w.write_metadata(&Metadata {
            name: METADATA_NAME.into(),
            metadata: metadata(model, &config_json, options),
        })?;
        w.attach(&Attachment {
            log_time: 0,
            create_time: 0,
            name: CONFIG_ATTACHMENT.into(),
            media_type: "application/json".into(),
            data: Cow::Borrowed(&config_json),
        })?;
        let mut sink = Sink {
            w,
            steps_in_chunk: 0,
            channels,
            sequence: BTreeMap::new(),
            dt_ns: options_dt_ns(model.config.time.step),
        };
        sink.put(Topic::Mesh, 0, &serde_json::to_vec(&mesh_message(model))?)?;
        let encoder = Encoder {
            topics: sink.channels.keys().copied().collect(),
            scales: model.scales,
            gravity: model.config.gravity,
            z0: model.config.touchdown.z,
            peaks: Peaks::default(),
            steps_planned: model.steps(),
            last: (0, 0.0),
        };

        // Two stages beside the solver: JSON encoding, then MCAP writing
        // and compression, each on its own thread.
        let (jobs, jobs_rx) = sync_channel::<Job>(QUEUE);
        let (recycle, recycled) = sync_channel::<Box<Snapshot>>(QUEUE + 1);
        for _ in 0..QUEUE {
            recycle.send(Box::default()).expect("fresh channel");
        }
        let (encoded, encoded_rx) = sync_channel::<Encoded>(QUEUE);
        let (reuse, reuse_rx) = sync_channel::<Vec<(Topic, Vec<u8>)>>(QUEUE + 1);
        for _ in 0..QUEUE {
            reuse.send(Vec::new()).expect("fresh channel");
        }
        let writer = std::thread::Builder::new()
            .name("archive-writer".into())
            .spawn(move || sink.serve(encoded_rx, reuse))
            .context("starting the archive writer")?;
        let thread = std::thread::Builder::new()
            .name("archive-encoder".into())
            .spawn(move || {
                let encoding = encoder.serve(jobs_rx, recycle, encoded, reuse_rx);
                let writing = writer
                    .join()
                    .unwrap_or_else(|_| Err(anyhow!("the archive writer panicked")));
                // The writer's error is the cause when both failed.
                writing.and(encoding)
            })
            .context("starting the archive encoder")?;
        let free_surface = (0..model.mesh().len())
            .filter(|&i| model.mesh().is_free(i))
            .collect();
        Ok(ArchiveWriter {
            every: options.every.max(1),
            free_surface,
            jobs: Some(jobs),
            recycled,
            thread: Some(thread),
        })
    }

    /// The writer thread's error, once it has stopped.
    fn failure(&mut self) -> anyhow::Error {
        self.jobs = None;
        match self.thread.take().map(|t| t.join()) {
            Some(Ok(Err(e))) => e.context("writing the archive"),
            Some(Err(_)) => anyhow!("the archive writer panicked"),
            _ => anyhow!("the archive writer stopped"),
        }
    }
}

impl Observer for ArchiveWriter {
    fn observe(&mut self, frame: &Frame<'_>) -> anyhow::Result<()> {
        if frame.obs.step % self.every != 0 {
            return Ok(());
        }
        let Ok(mut snap) = self.recycled.recv() else {
            return Err(self.failure());
        };
        snap.obs.assign(frame.obs);
        copy_selected(&mut snap.phi, &frame.water.phi, &self.free_surface);
        copy_selected(&mut snap.phi_dot, &frame.water.phi_dot, &self.free_surface);
        let sent = self.jobs.as_ref().map(|j| j.send(Job::Step(snap)));
        match sent {
            Some(Ok(())) => Ok(()),
            _ => Err(self.failure()),
        }
    }

    fn finish(&mut self, end: &RunEnd) -> anyhow::Result<()> {
        let Some(jobs) = self.jobs.take() else {
            return Err(self.failure());
        };
        if jobs.send(Job::Finish(end.clone())).is_err() {
            return Err(self.failure());
        }
        drop(jobs);
        match self.thread.take().map(|t| t.join()) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(anyhow!("the archive writer panicked")),
            None => Ok(()),
        }
    }
}

impl Drop for ArchiveWriter {
    fn drop(&mut self) {
        // A run that never reached `finish` (a panic elsewhere): close the
        // queue so the writer thread ends; the file stays a valid stream of
        // whole chunks.
        self.jobs = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn copy_selected(dst: &mut Vec<f64>, src: &[f64], idx: &[usize]) {
    dst.clear();
    dst.extend(idx.iter().map(|&i| src[i]));
}

/// Encoded messages of one step, or the end of the file.
enum Encoded {
    Step(usize, Vec<(Topic, Vec<u8>)>),
    Finish(usize, Vec<u8>),
}

/// The MCAP writer's thread: messages in, compressed chunks out.
struct Sink {
    w: Writer<BufWriter<File>>,
    steps_in_chunk: usize,
    channels: BTreeMap<Topic, u16>,
    sequence: BTreeMap<u16, u32>,
    dt_ns: u64,
}

impl Sink {
    fn serve(
        mut self,
        rx: Receiver<Encoded>,
        reuse: SyncSender<Vec<(Topic, Vec<u8>)>>,
    ) -> anyhow::Result<()> {
        while let Ok(job) = rx.recv() {
            match job {
                Encoded::Step(step, msgs) => {
                    for (topic, data) in &msgs {
                        self.put(*topic, step, data)?;
                    }
                    let _ = reuse.send(msgs);
                    // Close the chunk every few steps: a killed run then
                    // loses at most those steps to the unfinished chunk.
                    self.steps_in_chunk += 1;
                    if self.steps_in_chunk == STEPS_PER_CHUNK {
                        self.w.flush()?;
                        self.steps_in_chunk = 0;
                    }
                }
                Encoded::Finish(step, summary) => {
                    self.put(Topic::Summary, step, &summary)?;
                    self.w.finish()?;
                    return Ok(());
                }
            }
        }
        // The run went away without `finish`: end the file cleanly.
        self.w.finish()?;
        Ok(())
    }

    /// Write one JSON message on `topic` at `step`.
    fn put(&mut self, topic: Topic, step: usize, data: &[u8]) -> anyhow::Result<()> {
        let Some(&channel) = self.channels.get(&topic) else {
            return Ok(());
        };
        let seq = self.sequence.entry(channel).or_insert(0);
        let time = step as u64 * self.dt_ns;
        self.w.write_to_known_channel(
            &MessageHeader {
                channel_id: channel,
                sequence: *seq,
                log_time: time,
                publish_time: time,
            },
            data,
        )?;
        *seq += 1;
        Ok(())
    }
}

/// The encoder's thread: snapshots in, JSON messages out.
struct Encoder {
    topics: BTreeSet<Topic>,
    scales: Scales,
    gravity: f64,
    z0: f64,
    peaks: Peaks,
    steps_planned: usize,
    /// (step, t) of the last archived step.
    last: (usize, f64),
}

/// Append `msg` as JSON for `topic` to `out`, reusing a buffer already there.
fn encode<T: Serialize>(
    out: &mut Vec<(Topic, Vec<u8>)>,
    k: &mut usize,
    topic: Topic,
    msg: &T,
) -> anyhow::Result<()> {
    if *k == out.len() {
        out.push((topic, Vec::new()));
    }
    let slot = &mut out[*k];
    slot.0 = topic;
    slot.1.clear();
    serde_json::to_writer(&mut slot.1, msg)?;
    *k += 1;
    Ok(())
}

impl Encoder {
    fn serve(
        mut self,
        jobs: Receiver<Job>,
        recycle: SyncSender<Box<Snapshot>>,
        out: SyncSender<Encoded>,
        reuse: Receiver<Vec<(Topic, Vec<u8>)>>,
    ) -> anyhow::Result<()> {
        while let Ok(job) = jobs.recv() {
            match job {
                Job::Step(snap) => {
                    let Ok(mut msgs) = reuse.recv() else {
                        return Err(anyhow!("the archive writer stopped"));
                    };
                    self.step(&snap, &mut msgs)?;
                    let step = snap.obs.step;
                    // The observer may already be gone (run over): fine.
                    let _ = recycle.send(snap);
                    if out.send(Encoded::Step(step, msgs)).is_err() {
                        return Err(anyhow!("the archive writer stopped"));
                    }
                }
                Job::Finish(end) => {
                    let summary = self.summary(&end)?;
                    if out.send(Encoded::Finish(self.last.0, summary)).is_err() {
                        return Err(anyhow!("the archive writer stopped"));
                    }
                    return Ok(());
                }
            }
        }
        Ok(())
    }

    fn step(&mut self, s: &Snapshot, out: &mut Vec<(Topic, Vec<u8>)>) -> anyhow::Result<()> {
        let o = &s.obs;
        let sc = self.scales;
        let (step, t) = (o.step, o.t);
        self.last = (step, t);
        self.peaks.update(&headline_of(o, sc));
        let mut k = 0;
        let on = |t: Topic| self.topics.contains(&t);
        if on(Topic::FloatingBeam) {
            encode(
                out,
                &mut k,
                Topic::FloatingBeam,
                &FloatingBeamMsg {
                    t,
                    step,
                    w_points: &o.w_points,
                    w_dot_points: &o.w_dot_points,
                    w_centres: &o.w_centres,
                    w_dot_centres: &o.w_dot_centres,
                    w_mid: o.w_mid,
                    w_mid_over_d: o.w_mid / sc.length,
                },
            )?;
        }
        if on(Topic::LandingBeam) {
            encode(
                out,
                &mut k,
                Topic::LandingBeam,
                &LandingBeamMsg {
                    t,
                    step,
                    w: &o.landing_w,
                    w_dot: &o.landing_w_dot,
                    w_centre: o.landing_z,
                    x_centre: o.x_contact,
                    z_centre: self.z0 + o.landing_z,
                    z_mid_over_d: o.landing_z / sc.length,
                },
            )?;
        }
        if on(Topic::Pressure) {
            encode(
                out,
                &mut k,
                Topic::Pressure,
                &PressureMsg {
                    t,
                    step,
                    hydrodynamic: &o.p_hydrodynamic,
                    hydrostatic: &o.p_hydrostatic,
                    total: &o.p_total,
                    mid: o.p_mid,
                    mid_over_p0: o.p_mid / sc.pressure,
                },
            )?;
        }
        if on(Topic::FreeSurface) {
            let eta = Eta(&s.phi_dot, self.gravity);
            encode(
                out,
                &mut k,
                Topic::FreeSurface,
                &FreeSurfaceMsg {
                    t,
                    step,
                    phi: &s.phi,
                    phi_dot: &s.phi_dot,
                    eta,
                },
            )?;
        }
        if on(Topic::Gear) {
            encode(
                out,
                &mut k,
                Topic::Gear,
                &GearMsg {
                    t,
                    step,
                    x_contact: o.x_contact,
                    v_contact: o.v_contact,
                    spring: o.fi_spring,
                    damper: o.fi_damper,
                    force: o.fi(),
                    compression: o.compression,
                    force_over_f0: o.fi() / sc.force,
                },
            )?;
        }
        if on(Topic::Loads) {
            encode(
                out,
                &mut k,
                Topic::Loads,
                &LoadsMsg {
                    t,
                    step,
                    fd: o.fd(),
                    fd_hydrodynamic: o.fd_parts.0,
                    fd_hydrostatic: o.fd_parts.1,
                    td: o.td(),
                    td_hydrodynamic: o.td_parts.0,
                    td_hydrostatic: o.td_parts.1,
                    fd_over_f0: o.fd() / sc.force,
                    td_over_t0: o.td() / sc.moment,
                },
            )?;
        }
        if on(Topic::Modal) {
            encode(
                out,
                &mut k,
                Topic::Modal,
                &ModalMsg {
                    t,
                    step,
                    q: &o.q,
                    q_dot: &o.q_dot,
                    q_ddot: &o.q_ddot,
                    big_q: &o.big_q,
                    big_q_dot: &o.big_q_dot,
                    big_q_ddot: &o.big_q_ddot,
                },
            )?;
        }
        if on(Topic::Energy) {
            encode(
                out,
                &mut k,
                Topic::Energy,
                &EnergyMsg {
                    t,
                    step,
                    energy: o.energy,
                },
            )?;
        }
        out.truncate(k);
        Ok(())
    }

    fn summary(&mut self, end: &RunEnd) -> anyhow::Result<Vec<u8>> {
        let (kind, steps_done, diverged, cause) = match end {
            RunEnd::Completed { steps } => ("completed", *steps, None, None),
            RunEnd::Interrupted { steps } => ("interrupted", *steps, None, None),
            RunEnd::Diverged { step, cause } => {
                ("diverged", step - 1, Some(*step), Some(cause.clone()))
            }
        };
        let peaks = self
            .peaks
            .peaks
            .iter()
            .map(|&(series, value, t)| PeakMsg { series, value, t })
            .collect();
        let (step, t) = self.last;
        let msg = SummaryMsg {
            t,
            step,
            steps_done,
            steps_planned: self.steps_planned,
            end: kind,
            diverged_at_step: diverged,
            cause,
            peaks,
        };
        Ok(serde_json::to_vec(&msg)?)
    }
}

/// η = −φ̇/g serialised without storing it.
struct Eta<'a>(&'a [f64], f64);

impl Serialize for Eta<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|v| -v / self.1))
    }
}

#[derive(Serialize)]
struct FloatingBeamMsg<'a> {
    t: f64,
    step: usize,
    w_points: &'a [f64],
    w_dot_points: &'a [f64],
    w_centres: &'a [f64],
    w_dot_centres: &'a [f64],
    w_mid: f64,
    w_mid_over_d: f64,
}

#[derive(Serialize)]
struct LandingBeamMsg<'a> {
    t: f64,
    step: usize,
    w: &'a [f64],
    w_dot: &'a [f64],
    w_centre: f64,
    x_centre: f64,
    z_centre: f64,
    z_mid_over_d: f64,
}

#[derive(Serialize)]
struct PressureMsg<'a> {
    t: f64,
    step: usize,
    hydrodynamic: &'a [f64],
    hydrostatic: &'a [f64],
    total: &'a [f64],
    mid: f64,
    mid_over_p0: f64,
}

#[derive(Serialize)]
struct FreeSurfaceMsg<'a> {
    t: f64,
    step: usize,
    phi: &'a [f64],
    phi_dot: &'a [f64],
    eta: Eta<'a>,
}

#[derive(Serialize)]
struct GearMsg {
    t: f64,
    step: usize,
    x_contact: f64,
    v_contact: f64,
    spring: f64,
    damper: f64,
    force: f64,
    compression: f64,
    force_over_f0: f64,
}

#[derive(Serialize)]
struct LoadsMsg {
    t: f64,
    step: usize,
    fd: f64,
    fd_hydrodynamic: f64,
    fd_hydrostatic: f64,
    td: f64,
    td_hydrodynamic: f64,
    td_hydrostatic: f64,
    fd_over_f0: f64,
    td_over_t0: f64,
}

#[derive(Serialize)]
struct ModalMsg<'a> {
    t: f64,
    step: usize,
    q: &'a [f64],
    q_dot: &'a [f64],
    q_ddot: &'a [f64],
    #[serde(rename = "Q")]
    big_q: &'a [f64],
    #[serde(rename = "Q_dot")]
    big_q_dot: &'a [f64],
    #[serde(rename = "Q_ddot")]
    big_q_ddot: &'a [f64],
}

#[derive(Serialize)]
struct EnergyMsg {
    t: f64,
    step: usize,
    #[serde(flatten)]
    energy: crate::observe::Energy,
}

#[derive(Serialize)]
struct PeakMsg {
    series: &'static str,
    value: f64,
    t: f64,
}

#[derive(Serialize)]
struct SummaryMsg {
    t: f64,
    step: usize,
    steps_done: usize,
    steps_planned: usize,
    end: &'static str,
    diverged_at_step: Option<usize>,
    cause: Option<String>,
    peaks: Vec<PeakMsg>,
}

#[derive(Serialize)]
struct MeshMsg<'a> {
    t: f64,
    step: usize,
    format_version: u32,
    start_x: Vec<f64>,
    start_z: Vec<f64>,
    end_x: Vec<f64>,
    end_z: Vec<f64>,
    kind: Vec<ElementKind>,
    free_surface: Vec<usize>,
    interface: Vec<usize>,
    floating_points: &'a [f64],
    landing_points: &'a [f64],
    landing_modes: usize,
    floating_modes: usize,
    floating_length: f64,
    landing_length: f64,
    draft: f64,
    thickness: f64,
    gravity: f64,
    density: f64,
    dt: f64,
    scales: Scales,
}

fn mesh_message(model: &Model) -> MeshMsg<'_> {
    let mesh: &Mesh = model.mesh();
    let c = &model.config;
    let e = &mesh.elements;
    MeshMsg {
        t: 0.0,
        step: 0,
        format_version: FORMAT_VERSION,
        start_x: e.iter().map(|e| e.start[0]).collect(),
        start_z: e.iter().map(|e| e.start[1]).collect(),
        end_x: e.iter().map(|e| e.end[0]).collect(),
        end_z: e.iter().map(|e| e.end[1]).collect(),
        kind: e.iter().map(|e| e.kind).collect(),
        free_surface: (0..mesh.len()).filter(|&i| mesh.is_free(i)).collect(),
        interface: mesh.interface.clone().collect(),
        floating_points: c.output.floating_points.as_deref().unwrap_or(&[]),
        landing_points: &model.landing_points,
        landing_modes: c.landing_beam.modes,
        floating_modes: c.floating_beam.modes,
        floating_length: c.floating_beam.length,
        landing_length: c.landing_beam.length,
        draft: c.floating_beam.draft,
        thickness: c.floating_beam.thickness,
        gravity: c.gravity,
        density: c.water.density,
        dt: c.time.step,
        scales: model.scales,
    }
}
