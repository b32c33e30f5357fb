//! Writing the archive. The observer, on the solver thread, copies each
//! archived step into a snapshot and hands them, [`STEPS_PER_CHUNK`] at a
//! time, to chunk workers, which encode the JSON messages and compress
//! the chunk; one writer thread puts the chunks into the file in order.
//! A chunk depends only on its own steps, so the file is the same whatever
//! the number of workers and whichever finishes first.

use super::encode::{
    mesh_message, Batch, Encoding, PeakMsg, Snapshot, SummaryMsg, ToWriter, UnitEnvelopeMsg,
    UnitPeak, UnitSummaryMsg,
};
use super::format::CONFIG_ATTACHMENT;
use super::format::METADATA_NAME;
use super::mcap_file::{ChunkBuilder, Compressor, McapFile};
use super::metadata::options_dt_ns;
use super::metadata::{metadata, ArchiveOptions};
use super::topics::Topic;
use crate::observe::design::{Design, Envelope};
use crate::observe::{headline_of, Frame, Observer, Peaks, RunEnd, Scales};
use crate::time::model::Model;
use anyhow::{anyhow, Context};
use mcap::records::Metadata;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

/// Archived steps per MCAP chunk: small, because a killed run loses the
/// chunk being filled and the few still being encoded; large enough to
/// compress well (§7.2: about 3 MB of JSON per chunk).
const STEPS_PER_CHUNK: usize = 20;

/// Chunks queued beyond the ones the workers are encoding: enough to ride
/// out a slow chunk. Chunks not yet written are bounded too (credits the
/// writer returns), so memory stays flat whatever a worker or the disk do.
const SLACK: usize = 2;

/// An [`Observer`] that writes the run archive. Create it before the run;
/// the run's end (`finish`) writes /summary and closes the file.
pub struct ArchiveWriter {
    every: usize,
    free_surface: Vec<usize>,
    batch: Vec<Snapshot>,
    /// Steps archived so far.
    archived: usize,
    /// /events messages so far.
    events: usize,
    /// Whether /events is archived.
    archive_events: bool,
    /// Per gear unit: peak force (largest |F|, with sign), its time, and
    /// the first touchdown time, over every step (not only archived ones).
    unit_peaks: Vec<UnitPeak>,
    unit_names: Vec<String>,
    chunks: usize,
    peaks: Peaks,
    /// Envelopes of W, M, V and the accelerations over the archived steps.
    envelope: Envelope,
    /// Design quantities of a step when no per-step topic takes them.
    design: Design,
    scales: Scales,
    steps_planned: usize,
    dt_ns: u64,
    /// (step, t) of the last archived step.
    last: (usize, f64),
    /// Whether any per-step topic is archived (else only /mesh, /summary).
    per_step: bool,
    jobs: Option<SyncSender<Batch>>,
    to_writer: Option<SyncSender<ToWriter>>,
    recycled: Receiver<Snapshot>,
    /// One per chunk that may be sent before the writer has written it.
    credits: Receiver<()>,
    workers: Vec<JoinHandle<anyhow::Result<()>>>,
    writer: Option<JoinHandle<anyhow::Result<()>>>,
    path: PathBuf,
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
        let options = &options.for_model(model);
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
        let (file, channels, zstd) = match write_head(file, model, options) {
            Ok(head) => head,
            Err(e) => {
                // Leave no half-written file that would then need --force
                // (only a regular file: never a device such as /dev/full).
                if std::fs::symlink_metadata(path).is_ok_and(|m| m.is_file()) {
                    let _ = std::fs::remove_file(path);
                }
                return Err(e.context(format!("writing {}", path.display())));
            }
        };
        let per_step = channels
            .keys()
            .any(|t| !matches!(t, Topic::Mesh | Topic::Summary));
        let encoding = Arc::new(Encoding {
            channels,
            scales: Scales::of(&model.config),
            gravity: model.config.gravity,
            z0: model.config.touchdown.z,
            dt_ns: options_dt_ns(model.config.time.step),
            unit_names: model
                .structure
                .gear
                .units
                .iter()
                .map(|u| u.name.clone())
                .collect(),
        });
        let n = rayon::current_num_threads().clamp(1, 8);
        let pool = (n + SLACK) * STEPS_PER_CHUNK;
        let (recycle, recycled) = sync_channel::<Snapshot>(pool);
        for _ in 0..pool {
            recycle.send(Snapshot::default()).expect("fresh channel");
        }
        let (jobs, jobs_rx) = sync_channel::<Batch>(SLACK);
        let jobs_rx = Arc::new(Mutex::new(jobs_rx));
        let (to_writer, writer_rx) = sync_channel::<ToWriter>(n + SLACK);
        let in_flight = 2 * n + SLACK;
        let (credit, credits) = sync_channel::<()>(in_flight);
        for _ in 0..in_flight {
            credit.send(()).expect("fresh channel");
        }
        let summary_channel = encoding.channels[&Topic::Summary];
        let writer = std::thread::Builder::new()
            .name("archive-writer".into())
            .spawn(move || write_in_order(file, writer_rx, credit, summary_channel, zstd))
            .context("starting the archive writer")?;
        let mut workers = Vec::with_capacity(n);
        for k in 0..n {
            let (encoding, jobs, recycle, out) = (
                encoding.clone(),
                jobs_rx.clone(),
                recycle.clone(),
                to_writer.clone(),
            );
            let worker = std::thread::Builder::new()
                .name(format!("archive-chunks-{k}"))
                .spawn(move || {
                    let current = std::cell::Cell::new(None);
                    let served = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                        encoding.serve(&jobs, &recycle, &out, &current)
                    }));
                    let result = served.unwrap_or_else(|p| {
                        Err(anyhow!(
                            "an archive worker panicked: {}",
                            panic_message(&*p)
                        ))
                    });
                    // Tell the writer at once, so the run stops now.
                    if let Err(e) = &result {
                        let _ = out.send(ToWriter::Failed {
                            chunk: current.get(),
                            error: anyhow!("{e:#}"),
                        });
                    }
                    result
                })
                .context("starting an archive worker")?;
            workers.push(worker);
        }
        let free_surface = (0..model.mesh().len())
            .filter(|&i| model.mesh().is_free(i))
            .collect();
        Ok(ArchiveWriter {
            every: options.every.max(1),
            free_surface,
            batch: Vec::with_capacity(STEPS_PER_CHUNK),
            archived: 0,
            events: 0,
            archive_events: options.topics.contains(&Topic::Events),
            unit_peaks: vec![UnitPeak::default(); model.structure.gear.len()],
            unit_names: model
                .structure
                .gear
                .units
                .iter()
                .map(|u| u.name.clone())
                .collect(),
            chunks: 0,
            peaks: Peaks::default(),
            envelope: Envelope::new(&model.design),
            design: Design::default(),
            scales: Scales::of(&model.config),
            steps_planned: model.steps(),
            dt_ns: options_dt_ns(model.config.time.step),
            last: (0, 0.0),
            per_step,
            jobs: Some(jobs),
            to_writer: Some(to_writer),
            recycled,
            credits,
            workers,
            writer: Some(writer),
            path: path.to_path_buf(),
        })
    }

    /// Hand the filled batch to a worker.
    fn send_batch(&mut self) -> anyhow::Result<()> {
        let steps = std::mem::replace(&mut self.batch, Vec::with_capacity(STEPS_PER_CHUNK));
        let batch = Batch {
            chunk: self.chunks,
            steps,
        };
        self.chunks += 1;
        if self.credits.recv().is_err() {
            return Err(self.stop()); // the writer has stopped
        }
        match self.jobs.as_ref().map(|j| j.send(batch)) {
            Some(Ok(())) => Ok(()),
            _ => Err(self.stop()),
        }
    }

    /// Close the queues, wait for every thread and return the first cause
    /// of failure (the writer's first: a full disk stops everything).
    fn stop(&mut self) -> anyhow::Error {
        self.jobs = None;
        self.to_writer = None;
        self.join()
            .err()
            .unwrap_or_else(|| anyhow!("the archive writer stopped"))
    }

    fn join(&mut self) -> anyhow::Result<()> {
        let panicked = |_| Err(anyhow!("an archive thread panicked"));
        let workers: Vec<_> = self
            .workers
            .drain(..)
            .map(|w| w.join().unwrap_or_else(panicked))
            .collect();
        if let Some(w) = self.writer.take() {
            w.join()
                .unwrap_or_else(panicked)
                .with_context(|| format!("writing {}", self.path.display()))?;
        }
        workers
            .into_iter()
            .collect::<anyhow::Result<()>>()
            .context("encoding the archive")
    }
}

impl Observer for ArchiveWriter {
    fn observe(&mut self, frame: &Frame<'_>) -> anyhow::Result<()> {
        let o = frame.obs;
        for (u, peak) in self.unit_peaks.iter_mut().enumerate() {
            peak.update(o, u);
        }
        let archived = o.step % self.every == 0;
        let events = self.archive_events && !o.events.is_empty();
        if archived {
            self.peaks
                .update(&headline_of(o, self.scales, frame.design));
            self.last = (o.step, o.t);
        }
        if !self.per_step {
            if archived {
                frame.design.evaluate(o, &mut self.design);
                self.envelope.update(o, &self.design);
            }
            return Ok(());
        }
        if !(archived || events) {
            return Ok(());
        }
        let Ok(mut snap) = self.recycled.recv() else {
            return Err(self.stop());
        };
        snap.obs.assign(o);
        snap.per_step = archived;
        snap.sequence = self.archived as u32;
        snap.event_sequence = self.events as u32;
        if archived {
            frame.design.evaluate(o, &mut snap.design);
            self.envelope.update(o, &snap.design);
            copy_selected(&mut snap.phi, &frame.water.phi, &self.free_surface);
            copy_selected(&mut snap.phi_dot, &frame.water.phi_dot, &self.free_surface);
            self.archived += 1;
        }
        if events {
            self.events += o.events.len();
        }
        self.batch.push(snap);
        if self.batch.len() == STEPS_PER_CHUNK {
            self.send_batch()?;
        }
        Ok(())
    }

    fn finish(&mut self, end: &RunEnd) -> anyhow::Result<()> {
        if self.jobs.is_none() {
            return Err(self.stop());
        }
        if !self.batch.is_empty() {
            self.send_batch()?;
        }
        let finish = ToWriter::Finish {
            chunks: self.chunks,
            time_ns: self.last.0 as u64 * self.dt_ns,
            summary: self.summary(end)?,
        };
        // Closing the job queue lets the workers end once it is empty.
        self.jobs = None;
        let sent = self.to_writer.take().map(|w| w.send(finish));
        let joined = self.join();
        match sent {
            Some(Ok(())) => joined,
            _ => Err(joined
                .err()
                .unwrap_or_else(|| anyhow!("the archive writer stopped"))),
        }
    }
}

impl Drop for ArchiveWriter {
    fn drop(&mut self) {
        // A run that never reached `finish` (another observer failed, or a
        // panic elsewhere): write the steps held, close the queues so the
        // threads end; the file gets its summary section, without /summary.
        if !self.batch.is_empty() && self.jobs.is_some() {
            let _ = self.send_batch();
        }
        self.jobs = None;
        self.to_writer = None;
        let _ = self.join();
    }
}

type ArchiveFile = McapFile<BufWriter<File>>;

/// The file up to and including /mesh: header, schemas and channels,
/// metadata, the resolved configuration, and the mesh's chunk (flushed).
fn write_head(
    out: File,
    model: &Model,
    options: &ArchiveOptions,
) -> anyhow::Result<(ArchiveFile, BTreeMap<Topic, u16>, Compressor)> {
    let config_json = serde_json::to_vec_pretty(&model.config).expect("config serialises");
    let library = concat!("landing-fsi ", env!("CARGO_PKG_VERSION"));
    let mut file = McapFile::create(
        BufWriter::with_capacity(1 << 16, out),
        "landing-fsi",
        library,
    )?;
    let mut channels = BTreeMap::new();
    for topic in Topic::ALL {
        let wanted =
            matches!(topic, Topic::Mesh | Topic::Summary) || options.topics.contains(&topic);
        if !wanted {
            continue;
        }
        let id = channels.len() as u16 + 1;
        file.schema(
            id,
            &topic.schema_name(),
            "jsonschema",
            topic.schema().as_bytes(),
        )?;
        file.channel(id, id, &topic.path(), "json")?;
        channels.insert(topic, id);
    }
    file.metadata(&Metadata {
        name: METADATA_NAME.into(),
        metadata: metadata(model, &config_json, options),
    })?;
    file.attachment(CONFIG_ATTACHMENT, "application/json", &config_json)?;
    let mut zstd = Compressor::new()?;
    let mut mesh = ChunkBuilder::new();
    mesh.message(channels[&Topic::Mesh], 0, 0, |b| {
        serde_json::to_writer(b, &mesh_message(model))
    })?;
    file.chunk(mesh.seal(&mut zstd)?)?;
    Ok((file, channels, zstd))
}

/// What a panic said, if it said it as text.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> &str {
    payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("(no message)")
}

fn copy_selected(dst: &mut Vec<f64>, src: &[f64], idx: &[usize]) {
    dst.clear();
    dst.extend(idx.iter().map(|&i| src[i]));
}

/// The writer thread: chunks in, in any order; the file out, in order.
fn write_in_order(
    mut file: ArchiveFile,
    rx: Receiver<ToWriter>,
    credit: SyncSender<()>,
    summary_channel: u16,
    mut zstd: Compressor,
) -> anyhow::Result<()> {
    let mut waiting = BTreeMap::new();
    let mut next = 0;
    let mut finish = None;
    // The first chunk a worker failed on: the file ends before it.
    let mut failed: Option<(usize, anyhow::Error)> = None;
    while let Ok(message) = rx.recv() {
        match message {
            ToWriter::Chunk(k, chunk) => {
                waiting.insert(k, chunk);
            }
            ToWriter::Failed { chunk, error } => match chunk {
                Some(k) if failed.as_ref().is_none_or(|f| k < f.0) => failed = Some((k, error)),
                Some(_) => {}
                None => {
                    file.finish()?;
                    return Err(error);
                }
            },
            ToWriter::Finish {
                chunks,
                time_ns,
                summary,
            } => finish = Some((chunks, time_ns, summary)),
        }
        while let Some(chunk) = waiting.remove(&next) {
            file.chunk(*chunk)?;
            next += 1;
            let _ = credit.send(());
        }
        // Every chunk before the failed one is in the file: end it there.
        if let Some((k, _)) = &failed {
            if next >= *k {
                file.finish()?;
                return Err(failed.expect("just matched").1);
            }
        }
        if finish.as_ref().is_some_and(|f| f.0 == next) {
            break;
        }
    }
    // Without a finish (the run went away, or a worker failed) the file
    // ends after the last chunk that has all its predecessors.
    if let Some((_, error)) = failed {
        file.finish()?;
        return Err(error);
    }
    if let Some((chunks, time_ns, summary)) = finish {
        if chunks == next {
            let mut last = ChunkBuilder::new();
            last.message(summary_channel, 0, time_ns, |b| {
                b.extend_from_slice(&summary);
                anyhow::Ok(())
            })?;
            file.chunk(last.seal(&mut zstd)?)?;
        }
    }
    file.finish()?;
    Ok(())
}

impl ArchiveWriter {
    /// The /summary message.
    fn summary(&self, end: &RunEnd) -> anyhow::Result<Vec<u8>> {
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
            design_envelope: (!self.envelope.is_empty()).then_some(&self.envelope),
            design_extremes: self.envelope.extremes(),
            gear_units: self
                .unit_names
                .iter()
                .zip(&self.unit_peaks)
                .map(|(name, p)| UnitSummaryMsg {
                    name,
                    peak_force: p.force,
                    peak_force_t: p.force_t,
                    first_touchdown_t: p.first_touchdown,
                })
                .collect(),
            gear_unit_envelopes: self
                .unit_names
                .iter()
                .zip(&self.envelope.units)
                .map(|(name, envelope)| UnitEnvelopeMsg { name, envelope })
                .collect(),
        };
        Ok(serde_json::to_vec(&msg)?)
    }
}
