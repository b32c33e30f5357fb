//! How a step becomes messages: each topic's JSON shape, encoded by the
//! chunk workers of [`super::write`].

use super::format::FORMAT_VERSION;
use super::mcap_file::{Chunk, ChunkBuilder, Compressor};
use super::topics::Topic;
use crate::observe::design::{Design, Envelope, Extreme, UnitEnvelope};
use crate::observe::{ContactChange, Observation, Scales};
use crate::time::model::Model;
use crate::water::mesh::{ElementKind, Mesh};
use anyhow::anyhow;
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::mpsc::{Receiver, SyncSender};
use std::sync::Mutex;

/// One archived step, copied off the solver thread: a step of the
/// per-step topics, or (between them, with `--every`) a step that only has
/// contact events, so that no event is lost.
#[derive(Default)]
pub(super) struct Snapshot {
    pub(super) obs: Observation,
    /// M, V and accelerations of the step (derived on the solver thread,
    /// since the envelope needs them there too).
    pub(super) design: Design,
    pub(super) phi: Vec<f64>,
    pub(super) phi_dot: Vec<f64>,
    /// Whether the per-step topics are written for this step.
    pub(super) per_step: bool,
    /// Sequence number of this step on the per-step topics.
    pub(super) sequence: u32,
    /// Sequence number of this step's first /events message.
    pub(super) event_sequence: u32,
}

/// The steps of one chunk, for a worker.
pub(super) struct Batch {
    /// The chunk's place in the file, from 0 (after /mesh).
    pub(super) chunk: usize,
    pub(super) steps: Vec<Snapshot>,
}

/// What the writer thread receives.
pub(super) enum ToWriter {
    Chunk(usize, Box<Chunk>),
    /// A worker failed, on `chunk` if it had one: the file ends before it.
    Failed {
        chunk: Option<usize>,
        error: anyhow::Error,
    },
    /// The run is over after `chunks` chunks; /summary at `time_ns`.
    Finish {
        chunks: usize,
        time_ns: u64,
        summary: Vec<u8>,
    },
}

/// Where a step's messages go: channel by topic, sequence and time.
pub(super) struct Place<'a> {
    pub(super) channels: &'a BTreeMap<Topic, u16>,
    pub(super) sequence: u32,
    pub(super) time: u64,
}

impl Place<'_> {
    /// Append `msg` as JSON on `topic`'s channel, if it is archived.
    fn put<T: Serialize>(
        &self,
        chunk: &mut ChunkBuilder,
        topic: Topic,
        msg: &T,
    ) -> serde_json::Result<()> {
        match self.channels.get(&topic) {
            Some(&channel) => chunk.message(channel, self.sequence, self.time, |b| {
                serde_json::to_writer(b, msg)
            }),
            None => Ok(()),
        }
    }
}

/// What a worker needs to encode a step.
pub(super) struct Encoding {
    pub(super) channels: BTreeMap<Topic, u16>,
    pub(super) scales: Scales,
    pub(super) gravity: f64,
    pub(super) z0: f64,
    pub(super) dt_ns: u64,
    pub(super) unit_names: Vec<String>,
}

impl Encoding {
    /// A worker: batches of steps in, sealed chunks out.
    pub(super) fn serve(
        &self,
        jobs: &Mutex<Receiver<Batch>>,
        recycle: &SyncSender<Snapshot>,
        out: &SyncSender<ToWriter>,
        current: &std::cell::Cell<Option<usize>>,
    ) -> anyhow::Result<()> {
        let mut zstd = Compressor::new()?;
        let mut chunk = ChunkBuilder::new();
        loop {
            let job = jobs
                .lock()
                .map_err(|_| anyhow!("an archive worker panicked"))?
                .recv();
            let Ok(batch) = job else {
                return Ok(()); // the run is over
            };
            current.set(Some(batch.chunk));
            for snap in batch.steps {
                self.step(&snap, &mut chunk)?;
                // The observer may already be gone (run over): fine.
                let _ = recycle.send(snap);
            }
            let sealed = chunk.seal(&mut zstd)?;
            if out
                .send(ToWriter::Chunk(batch.chunk, Box::new(sealed)))
                .is_err()
            {
                return Err(anyhow!("the archive writer stopped"));
            }
            current.set(None);
        }
    }

    /// Append the step's message on every archived topic to `chunk`.
    pub(super) fn step(&self, s: &Snapshot, chunk: &mut ChunkBuilder) -> anyhow::Result<()> {
        let o = &s.obs;
        let d = &s.design;
        let sc = self.scales;
        let (step, t) = (o.step, o.t);
        let time = step as u64 * self.dt_ns;
        if let Some(&channel) = self.channels.get(&Topic::Events) {
            for (k, ev) in o.events.iter().enumerate() {
                let msg = EventMsg {
                    t,
                    step,
                    unit: &self.unit_names[ev.unit],
                    unit_index: ev.unit,
                    event: ev.kind,
                    t_crossing: ev.t_crossing,
                };
                chunk.message(channel, s.event_sequence + k as u32, time, |b| {
                    serde_json::to_writer(b, &msg)
                })?;
            }
        }
        if !s.per_step {
            return Ok(());
        }
        let sequence = s.sequence;
        let at = Place {
            channels: &self.channels,
            sequence,
            time: step as u64 * self.dt_ns,
        };
        at.put(
            chunk,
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
                w_ddot_points: &d.floating_points.acceleration,
                moment_points: &d.floating_points.moment,
                shear_points: &d.floating_points.shear,
                w_ddot_centres: &d.floating_centres.acceleration,
                moment_centres: &d.floating_centres.moment,
                shear_centres: &d.floating_centres.shear,
                moment_mid: d.moment_mid,
                moment_mid_over_f0d: d.moment_mid / sc.moment,
            },
        )?;
        at.put(
            chunk,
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
                w_ddot: &d.landing_points.acceleration,
                moment: &d.landing_points.moment,
                shear: &d.landing_points.shear,
                w_ddot_centre: d.landing_centre_acceleration,
                w_ddot_centre_over_g: d.landing_centre_acceleration / self.gravity,
            },
        )?;
        at.put(
            chunk,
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
        let eta = Eta(&s.phi_dot, self.gravity);
        // Incident waves: the water state is the disturbance; the incident
        // and the total elevation are written beside it.
        let waves = !o.eta_incident.is_empty();
        at.put(
            chunk,
            Topic::FreeSurface,
            &FreeSurfaceMsg {
                t,
                step,
                phi: &s.phi,
                phi_dot: &s.phi_dot,
                eta,
                eta_incident: waves.then_some(&o.eta_incident[..]),
                eta_total: waves.then_some(EtaTotal(eta, &o.eta_incident)),
            },
        )?;
        at.put(
            chunk,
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
                unit_x_contact: &o.gear.x_contact,
                unit_compression: &o.gear.compression,
                unit_compression_rate: &o.gear.compression_rate,
                unit_spring: &o.gear.spring,
                unit_damper: &o.gear.damper,
                unit_force: &o.gear.force,
                unit_in_contact: &o.gear.in_contact,
                unit_deck_w: &d.units.w,
                unit_deck_w_ddot: &d.units.acceleration,
                unit_deck_moment: &d.units.moment,
                unit_deck_shear_left: &d.units.shear_left,
                unit_deck_shear_right: &d.units.shear_right,
                unit_landing_moment: &d.units.landing_moment,
            },
        )?;
        at.put(
            chunk,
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
        at.put(
            chunk,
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
        at.put(
            chunk,
            Topic::Energy,
            &EnergyMsg {
                t,
                step,
                energy: o.energy,
            },
        )?;
        Ok(())
    }
}

/// η = −φ̇/g serialised without storing it.
#[derive(Clone, Copy)]
pub(super) struct Eta<'a>(pub(super) &'a [f64], pub(super) f64);

impl Serialize for Eta<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|v| -v / self.1))
    }
}

/// η_D + η_I, each as written (so that the total is their sum exactly).
pub(super) struct EtaTotal<'a>(pub(super) Eta<'a>, pub(super) &'a [f64]);

impl Serialize for EtaTotal<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let Eta(phi_dot, g) = self.0;
        s.collect_seq(phi_dot.iter().zip(self.1).map(|(v, i)| -v / g + i))
    }
}

#[derive(Serialize)]
pub(super) struct FloatingBeamMsg<'a> {
    pub(super) t: f64,
    pub(super) step: usize,
    pub(super) w_points: &'a [f64],
    pub(super) w_dot_points: &'a [f64],
    pub(super) w_centres: &'a [f64],
    pub(super) w_dot_centres: &'a [f64],
    pub(super) w_mid: f64,
    pub(super) w_mid_over_d: f64,
    pub(super) w_ddot_points: &'a [f64],
    pub(super) moment_points: &'a [f64],
    pub(super) shear_points: &'a [f64],
    pub(super) w_ddot_centres: &'a [f64],
    pub(super) moment_centres: &'a [f64],
    pub(super) shear_centres: &'a [f64],
    pub(super) moment_mid: f64,
    pub(super) moment_mid_over_f0d: f64,
}

#[derive(Serialize)]
pub(super) struct LandingBeamMsg<'a> {
    pub(super) t: f64,
    pub(super) step: usize,
    pub(super) w: &'a [f64],
    pub(super) w_dot: &'a [f64],
    pub(super) w_centre: f64,
    pub(super) x_centre: f64,
    pub(super) z_centre: f64,
    pub(super) z_mid_over_d: f64,
    pub(super) w_ddot: &'a [f64],
    pub(super) moment: &'a [f64],
    pub(super) shear: &'a [f64],
    pub(super) w_ddot_centre: f64,
    pub(super) w_ddot_centre_over_g: f64,
}

#[derive(Serialize)]
pub(super) struct PressureMsg<'a> {
    pub(super) t: f64,
    pub(super) step: usize,
    pub(super) hydrodynamic: &'a [f64],
    pub(super) hydrostatic: &'a [f64],
    pub(super) total: &'a [f64],
    pub(super) mid: f64,
    pub(super) mid_over_p0: f64,
}

#[derive(Serialize)]
pub(super) struct FreeSurfaceMsg<'a> {
    pub(super) t: f64,
    pub(super) step: usize,
    pub(super) phi: &'a [f64],
    pub(super) phi_dot: &'a [f64],
    pub(super) eta: Eta<'a>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) eta_incident: Option<&'a [f64]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) eta_total: Option<EtaTotal<'a>>,
}

#[derive(Serialize)]
pub(super) struct GearMsg<'a> {
    pub(super) t: f64,
    pub(super) step: usize,
    pub(super) x_contact: f64,
    pub(super) v_contact: f64,
    pub(super) spring: f64,
    pub(super) damper: f64,
    pub(super) force: f64,
    pub(super) compression: f64,
    pub(super) force_over_f0: f64,
    pub(super) unit_x_contact: &'a [f64],
    pub(super) unit_compression: &'a [f64],
    pub(super) unit_compression_rate: &'a [f64],
    pub(super) unit_spring: &'a [f64],
    pub(super) unit_damper: &'a [f64],
    pub(super) unit_force: &'a [f64],
    pub(super) unit_in_contact: &'a [bool],
    pub(super) unit_deck_w: &'a [f64],
    pub(super) unit_deck_w_ddot: &'a [f64],
    pub(super) unit_deck_moment: &'a [f64],
    pub(super) unit_deck_shear_left: &'a [f64],
    pub(super) unit_deck_shear_right: &'a [f64],
    pub(super) unit_landing_moment: &'a [f64],
}

#[derive(Serialize)]
pub(super) struct EventMsg<'a> {
    pub(super) t: f64,
    pub(super) step: usize,
    pub(super) unit: &'a str,
    pub(super) unit_index: usize,
    pub(super) event: ContactChange,
    pub(super) t_crossing: f64,
}

/// A gear unit's peak force and first touchdown over the run.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct UnitPeak {
    pub(super) force: f64,
    pub(super) force_t: f64,
    pub(super) first_touchdown: Option<f64>,
}

impl UnitPeak {
    pub(super) fn update(&mut self, o: &Observation, u: usize) {
        let f = o.gear.force[u];
        if f.abs() > self.force.abs() {
            self.force = f;
            self.force_t = o.t;
        }
        if self.first_touchdown.is_none() && o.gear.in_contact[u] {
            // At t = 0 a unit in contact touched down then; later, at the
            // interpolated crossing of the step's touchdown event.
            self.first_touchdown = Some(
                o.events
                    .iter()
                    .find(|e| e.unit == u && e.kind == ContactChange::Touchdown)
                    .map_or(o.t, |e| e.t_crossing),
            );
        }
    }
}

#[derive(Serialize)]
pub(super) struct UnitSummaryMsg<'a> {
    pub(super) name: &'a str,
    pub(super) peak_force: f64,
    pub(super) peak_force_t: f64,
    pub(super) first_touchdown_t: Option<f64>,
}

#[derive(Serialize)]
pub(super) struct LoadsMsg {
    pub(super) t: f64,
    pub(super) step: usize,
    pub(super) fd: f64,
    pub(super) fd_hydrodynamic: f64,
    pub(super) fd_hydrostatic: f64,
    pub(super) td: f64,
    pub(super) td_hydrodynamic: f64,
    pub(super) td_hydrostatic: f64,
    pub(super) fd_over_f0: f64,
    pub(super) td_over_t0: f64,
}

#[derive(Serialize)]
pub(super) struct ModalMsg<'a> {
    pub(super) t: f64,
    pub(super) step: usize,
    pub(super) q: &'a [f64],
    pub(super) q_dot: &'a [f64],
    pub(super) q_ddot: &'a [f64],
    #[serde(rename = "Q")]
    pub(super) big_q: &'a [f64],
    #[serde(rename = "Q_dot")]
    pub(super) big_q_dot: &'a [f64],
    #[serde(rename = "Q_ddot")]
    pub(super) big_q_ddot: &'a [f64],
}

#[derive(Serialize)]
pub(super) struct EnergyMsg {
    pub(super) t: f64,
    pub(super) step: usize,
    #[serde(flatten)]
    pub(super) energy: crate::observe::Energy,
}

#[derive(Serialize)]
pub(super) struct PeakMsg {
    pub(super) series: &'static str,
    pub(super) value: f64,
    pub(super) t: f64,
}

#[derive(Serialize)]
pub(super) struct SummaryMsg<'a> {
    pub(super) t: f64,
    pub(super) step: usize,
    pub(super) steps_done: usize,
    pub(super) steps_planned: usize,
    pub(super) end: &'static str,
    pub(super) diverged_at_step: Option<usize>,
    pub(super) cause: Option<String>,
    pub(super) peaks: Vec<PeakMsg>,
    pub(super) design_envelope: Option<&'a Envelope>,
    pub(super) design_extremes: Vec<Extreme>,
    pub(super) gear_units: Vec<UnitSummaryMsg<'a>>,
    pub(super) gear_unit_envelopes: Vec<UnitEnvelopeMsg<'a>>,
}

/// A gear unit's design envelopes, under its name.
#[derive(Serialize)]
pub(super) struct UnitEnvelopeMsg<'a> {
    pub(super) name: &'a str,
    #[serde(flatten)]
    pub(super) envelope: &'a UnitEnvelope,
}

#[derive(Serialize)]
pub(super) struct MeshMsg<'a> {
    pub(super) t: f64,
    pub(super) step: usize,
    pub(super) format_version: u32,
    pub(super) start_x: Vec<f64>,
    pub(super) start_z: Vec<f64>,
    pub(super) end_x: Vec<f64>,
    pub(super) end_z: Vec<f64>,
    pub(super) kind: Vec<ElementKind>,
    pub(super) free_surface: Vec<usize>,
    pub(super) interface: Vec<usize>,
    pub(super) floating_points: &'a [f64],
    pub(super) landing_points: &'a [f64],
    pub(super) landing_modes: usize,
    pub(super) floating_modes: usize,
    pub(super) floating_length: f64,
    pub(super) landing_length: f64,
    pub(super) draft: f64,
    pub(super) thickness: f64,
    pub(super) gravity: f64,
    pub(super) density: f64,
    pub(super) dt: f64,
    pub(super) scales: Scales,
    pub(super) gear_units: Vec<MeshUnitMsg<'a>>,
    pub(super) gear_contact: crate::config::GearContact,
}

#[derive(Serialize)]
pub(super) struct MeshUnitMsg<'a> {
    pub(super) name: &'a str,
    pub(super) position: f64,
    pub(super) stiffness: f64,
    pub(super) damping: f64,
    pub(super) free_length: f64,
}

pub(super) fn mesh_message(model: &Model) -> MeshMsg<'_> {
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
        scales: Scales::of(&model.config),
        gear_units: model
            .structure
            .gear
            .units
            .iter()
            .map(|u| MeshUnitMsg {
                name: &u.name,
                position: u.position,
                stiffness: u.spring,
                damping: u.damper,
                free_length: u.free_length,
            })
            .collect(),
        gear_contact: c.gear_contact,
    }
}
