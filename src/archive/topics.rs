//! The topics of a run archive and the schemas of their messages.

/// A topic of the archive: its stable name and its schema (embedded from
/// `schemas/`, so the file on disk is the one in the binary).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Topic {
    /// W and Ẇ at output points and interface centres.
    FloatingBeam,
    /// w, ẇ along the landing beam; its position.
    LandingBeam,
    /// Pressure on every interface element.
    Pressure,
    /// φ, φ̇, η on every free-surface element.
    FreeSurface,
    /// Contact and gear force.
    Gear,
    /// F_d, T_d and their parts.
    Loads,
    /// q, Q and their rates.
    Modal,
    /// Energy components and balance.
    Energy,
    /// Elements and output points, once at t = 0.
    Mesh,
    /// A gear unit touching down or lifting off, at the step it happens.
    Events,
    /// How the run ended, once.
    Summary,
}

impl Topic {
    /// Every topic, in channel order.
    pub const ALL: [Topic; 11] = [
        Topic::Mesh,
        Topic::FloatingBeam,
        Topic::LandingBeam,
        Topic::Pressure,
        Topic::FreeSurface,
        Topic::Gear,
        Topic::Loads,
        Topic::Modal,
        Topic::Energy,
        Topic::Events,
        Topic::Summary,
    ];

    /// The per-step topics: one message every archived step (all but
    /// /mesh, /events and /summary).
    pub fn per_step() -> impl Iterator<Item = Topic> {
        Topic::ALL
            .into_iter()
            .filter(|t| !matches!(t, Topic::Mesh | Topic::Events | Topic::Summary))
    }

    /// The topics a run may select (`--topics`): the per-step ones and
    /// /events; /mesh and /summary are always written.
    pub fn selectable() -> impl Iterator<Item = Topic> {
        Topic::ALL
            .into_iter()
            .filter(|t| !matches!(t, Topic::Mesh | Topic::Summary))
    }

    /// Short name, e.g. `free_surface`.
    pub fn name(self) -> &'static str {
        match self {
            Topic::FloatingBeam => "floating_beam",
            Topic::LandingBeam => "landing_beam",
            Topic::Pressure => "pressure",
            Topic::FreeSurface => "free_surface",
            Topic::Gear => "gear",
            Topic::Loads => "loads",
            Topic::Modal => "modal",
            Topic::Energy => "energy",
            Topic::Mesh => "mesh",
            Topic::Events => "events",
            Topic::Summary => "summary",
        }
    }

    /// MCAP topic, e.g. `/free_surface`.
    pub fn path(self) -> String {
        format!("/{}", self.name())
    }

    /// The topic with this short name or path.
    pub fn from_name(s: &str) -> Option<Topic> {
        let s = s.strip_prefix('/').unwrap_or(s);
        Topic::ALL.into_iter().find(|t| t.name() == s)
    }

    /// The JSON Schema text (draft 2020-12).
    pub fn schema(self) -> &'static str {
        match self {
            Topic::FloatingBeam => include_str!("../../schemas/floating_beam.schema.json"),
            Topic::LandingBeam => include_str!("../../schemas/landing_beam.schema.json"),
            Topic::Pressure => include_str!("../../schemas/pressure.schema.json"),
            Topic::FreeSurface => include_str!("../../schemas/free_surface.schema.json"),
            Topic::Gear => include_str!("../../schemas/gear.schema.json"),
            Topic::Loads => include_str!("../../schemas/loads.schema.json"),
            Topic::Modal => include_str!("../../schemas/modal.schema.json"),
            Topic::Energy => include_str!("../../schemas/energy.schema.json"),
            Topic::Mesh => include_str!("../../schemas/mesh.schema.json"),
            Topic::Events => include_str!("../../schemas/events.schema.json"),
            Topic::Summary => include_str!("../../schemas/summary.schema.json"),
        }
    }

    /// Schema name registered in the MCAP file, e.g. `landing_fsi.FreeSurface`.
    pub fn schema_name(self) -> String {
        let camel: String = self
            .name()
            .split('_')
            .map(|w| {
                let mut c = w.chars();
                c.next()
                    .map(|f| f.to_uppercase().chain(c).collect::<String>())
                    .unwrap_or_default()
            })
            .collect();
        format!("landing_fsi.{camel}")
    }
}
