//! Parameter sweeps: a base configuration and named variations, each run
//! to its own archive, with an index of what changed and what came out.
//!
//! A sweep file:
//! ```json
//! { "base": "paper-7.2.json",
//!   "cases": [ { "name": "stiff", "set": { "floating_beam.bending_stiffness": 4000 } } ],
//!   "grid": { "gear.stiffness": [1e4, 2e4], "gear.damping": [5e3, 1e4] },
//!   "archive": { "every": 1, "no_free_surface": false } }
//! ```
//! `base` is a configuration file (relative to the sweep file) or an inline
//! configuration; `set` and `grid` address fields by dotted JSON paths. The
//! grid's cases are the Cartesian product of its values, named by them.
//!
//! Every case can be expanded and validated ([`validate`]) before any
//! runs (`landing-fsi check SWEEP.json`; `landing-fsi sweep` names refused
//! cases before running the others), so a typo in the tenth case shows at
//! once, not after nine runs. An archive in the output folder is never
//! replaced unless asked (`force`): one of the same configuration that
//! completed is skipped (status `skipped`), an unfinished one of it is run
//! again, one of another configuration (or any other file) is kept and its
//! case fails.

use crate::archive::{sha256_hex, ArchiveOptions, ArchiveReader, ArchiveWriter, Topic};
use crate::config::Config;
use crate::observe::run::Simulation;
use crate::observe::RunEnd;
use crate::time::model::Model;
use anyhow::{anyhow, bail, Context};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

use crate::tools::sweep_index::write_index;
pub use crate::tools::sweep_index::{
    headline, Design, Estimate, Extreme, Extremes, Headline, IndexEntry, Peak, Status, UnitPeak,
};

/// A sweep file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Editors' schema reference (ignored).
    #[serde(rename = "$schema", default)]
    pub schema: Option<String>,
    /// Free text (ignored).
    #[serde(default)]
    pub description: Option<String>,
    /// The base configuration: a path (relative to the sweep file) or inline.
    pub base: Value,
    /// Named cases, each a set of changes to the base.
    #[serde(default)]
    pub cases: Vec<CaseSpec>,
    /// Values per dotted path; every combination becomes a case.
    #[serde(default)]
    pub grid: BTreeMap<String, Vec<Value>>,
    /// What each case archives.
    #[serde(default)]
    pub archive: SweepArchive,
}

/// One named case.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CaseSpec {
    /// Case name: also its archive's file name (`NAME.mcap`).
    pub name: String,
    /// Dotted path → new value.
    #[serde(default)]
    pub set: BTreeMap<String, Value>,
}

/// Archive settings of a sweep's cases.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SweepArchive {
    /// Archive every N-th step (default 1).
    #[serde(default)]
    pub every: Option<usize>,
    /// Leave out /free_surface.
    #[serde(default)]
    pub no_free_surface: bool,
}

impl SweepArchive {
    /// The archive options of every case.
    fn options(&self) -> ArchiveOptions {
        let mut options = ArchiveOptions {
            every: self.every.unwrap_or(1).max(1),
            ..ArchiveOptions::default()
        };
        if self.no_free_surface {
            options.topics.remove(&Topic::FreeSurface);
        }
        options
    }

    /// The `landing-fsi run` arguments that give a case these options.
    fn run_args(&self) -> Vec<String> {
        let mut args = vec!["--every".into(), self.options().every.to_string()];
        if self.no_free_surface {
            args.push("--no-free-surface".into());
        }
        args
    }
}

/// Parse a sweep file, naming the expected form of a malformed part.
pub fn parse_spec(text: &str) -> anyhow::Result<SweepSpec> {
    let doc: Value = serde_json::from_str(text).context("not JSON")?;
    let Some(obj) = doc.as_object() else {
        bail!("expected an object {{\"base\": …, \"cases\": […], \"grid\": {{…}}, \"archive\": {{…}}}}");
    };
    const FIELDS: [&str; 6] = ["$schema", "description", "base", "cases", "grid", "archive"];
    for k in obj.keys() {
        if !FIELDS.contains(&k.as_str()) {
            bail!(
                "unknown field {k:?} (a sweep file has: {})",
                FIELDS.join(", ")
            );
        }
    }
    let form_cases =
        "`cases`: expected a list of {\"name\": \"NAME\", \"set\": {\"dotted.path\": value, …}}";
    let form_grid = "`grid`: expected an object of dotted path → list of values, e.g. {\"gear.damping\": [5000, 10000]}";
    if !obj.contains_key("base") {
        bail!("`base`: missing (a configuration file name relative to the sweep file, or an inline configuration)");
    }
    if let Some(c) = obj.get("cases") {
        let Some(list) = c.as_array() else {
            bail!("{form_cases}; got {}", kind(c))
        };
        for (i, case) in list.iter().enumerate() {
            let Some(o) = case.as_object() else {
                bail!("{form_cases}; cases[{i}] is {}", kind(case))
            };
            if !o.get("name").is_some_and(Value::is_string) {
                bail!("{form_cases}; cases[{i}] has no string \"name\"");
            }
            for k in o.keys() {
                if k != "name" && k != "set" {
                    bail!("{form_cases}; cases[{i}] has unknown field {k:?}");
                }
            }
            if o.get("set").is_some_and(|v| !v.is_object()) {
                bail!("{form_cases}; cases[{i}].set is {}", kind(&o["set"]));
            }
        }
    }
    if let Some(g) = obj.get("grid") {
        let Some(map) = g.as_object() else {
            bail!("{form_grid}; got {}", kind(g))
        };
        for (k, v) in map {
            if !v.is_array() {
                bail!("{form_grid}; grid.{k} is {}", kind(v));
            }
        }
    }
    if let Some(a) = obj.get("archive") {
        let form = "`archive`: expected {\"every\": N, \"no_free_surface\": true|false}";
        let Some(o) = a.as_object() else {
            bail!("{form}; got {}", kind(a))
        };
        for (k, v) in o {
            let ok = match k.as_str() {
                "every" => v.as_u64().is_some_and(|n| n >= 1),
                "no_free_surface" => v.is_boolean(),
                _ => bail!("{form}; unknown field {k:?}"),
            };
            if !ok {
                bail!("{form}; archive.{k} = {v}");
            }
        }
    }
    serde_json::from_value(doc).context("sweep file")
}

/// A JSON value's kind, for messages.
fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "a list",
        Value::Object(_) => "an object",
    }
}

/// Every case of a sweep checked before any runs.
pub struct Validated {
    /// The sweep file, parsed.
    pub spec: SweepSpec,
    /// The valid cases with their resolved configurations, in case order.
    pub cases: Vec<(CaseSpec, Config)>,
    /// One line per broken rule of a refused case: `case NAME: field =
    /// value: rule`.
    pub refused: Vec<String>,
}

/// Read, expand and validate the sweep at `sweep_path`: every case's
/// configuration is checked before any runs. Errs on an unreadable or
/// malformed sweep file (naming the expected form); refused cases are
/// listed in [`Validated::refused`].
pub fn validate(sweep_path: &Path) -> anyhow::Result<Validated> {
    let (spec, expanded) = load(sweep_path)?;
    let mut cases = Vec::with_capacity(expanded.len());
    let mut refused = Vec::new();
    for (case, doc) in expanded {
        match Config::from_json(&doc.to_string()).and_then(crate::plan::resolve) {
            Ok(c) => cases.push((case, c)),
            Err(e) => refused.extend(e.0.iter().map(|e| format!("case {}: {e}", case.name))),
        }
    }
    Ok(Validated {
        spec,
        cases,
        refused,
    })
}

/// The cases of a sweep, each with its full configuration document.
pub fn expand(spec: &SweepSpec, sweep_path: &Path) -> anyhow::Result<Vec<(CaseSpec, Value)>> {
    let base = match &spec.base {
        Value::String(p) => {
            let path = sweep_path.parent().unwrap_or(Path::new(".")).join(p);
            let text = std::fs::read_to_string(&path)
                .with_context(|| format!("base: cannot read {}", path.display()))?;
            serde_json::from_str(&text)
                .with_context(|| format!("base: {} is not JSON", path.display()))?
        }
        v @ Value::Object(_) => v.clone(),
        _ => bail!("base: must be a configuration file name or an inline configuration"),
    };
    let mut cases = spec.cases.clone();
    let mut combos: Vec<BTreeMap<String, Value>> = vec![BTreeMap::new()];
    for (key, values) in &spec.grid {
        if values.is_empty() {
            bail!("grid.{key}: needs at least one value");
        }
        combos = combos
            .into_iter()
            .flat_map(|c| {
                values.iter().map(move |v| {
                    let mut c = c.clone();
                    c.insert(key.clone(), v.clone());
                    c
                })
            })
            .collect();
    }
    if !spec.grid.is_empty() {
        for set in combos {
            let name = set
                .iter()
                .map(|(k, v)| format!("{}={}", k.rsplit('.').next().unwrap_or(k), v))
                .collect::<Vec<_>>()
                .join(",");
            cases.push(CaseSpec { name, set });
        }
    }
    if cases.is_empty() {
        bail!("the sweep has no cases (give `cases` or `grid`)");
    }
    let mut seen = std::collections::BTreeSet::new();
    let mut out = Vec::new();
    for case in cases {
        if case.name.is_empty() || case.name.contains(['/', '\\']) || case.name.starts_with('.') {
            bail!("case name {:?}: must be a plain file name", case.name);
        }
        if !seen.insert(case.name.clone()) {
            bail!("case name {:?} appears twice", case.name);
        }
        let mut doc = base.clone();
        for (path, v) in &case.set {
            set_path(&mut doc, path, v.clone()).map_err(|e| anyhow!("case {}: {e}", case.name))?;
        }
        out.push((case, doc));
    }
    Ok(out)
}

/// Set the field at a dotted path; its parent object must exist.
fn set_path(doc: &mut Value, path: &str, v: Value) -> Result<(), String> {
    let mut keys: Vec<&str> = path.split('.').collect();
    let last = keys.pop().ok_or("empty path")?;
    let mut node = doc;
    for k in keys {
        node = node
            .get_mut(k)
            .ok_or_else(|| format!("{path}: no field {k:?} in the base configuration"))?;
    }
    let obj = node
        .as_object_mut()
        .ok_or_else(|| format!("{path}: its parent is not an object"))?;
    obj.insert(last.to_string(), v);
    Ok(())
}

/// Run a sweep into `dir` with `jobs` cases at once; writes `index.json`
/// and `index.csv` there and returns the index (in case order).
///
/// A refused case is recorded as failed with its errors. Without `force`, an
/// archive already in `dir` is skipped when it holds a completed run of the
/// case's configuration, run again when it is an unfinished run of it
/// (diverged, interrupted, cut short), and otherwise kept, its case failing; and a `dir` that is not
/// empty and not a sweep folder (no `index.json`) is refused.
pub fn run(
    sweep_path: &Path,
    dir: &Path,
    jobs: usize,
    force: bool,
    stop: &AtomicBool,
) -> anyhow::Result<Vec<IndexEntry>> {
    let (spec, cases) = load(sweep_path)?;
    if !force && dir.exists() && !dir.join("index.json").exists() {
        let empty = std::fs::read_dir(dir)
            .with_context(|| format!("cannot read {}", dir.display()))?
            .next()
            .is_none();
        if !empty {
            bail!(
                "{} exists and is not a sweep folder (no index.json); use --force to write into it or -o to name another folder",
                dir.display()
            );
        }
    }
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let options = spec.archive.options();
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<IndexEntry>>> = Mutex::new(vec![None; cases.len()]);
    std::thread::scope(|s| {
        for _ in 0..jobs.max(1).min(cases.len()) {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                let Some((case, doc)) = cases.get(k) else {
                    break;
                };
                let entry = run_case(case, doc, dir, &options, force, stop);
                results.lock().expect("index lock")[k] = Some(entry);
            });
        }
    });
    let index: Vec<IndexEntry> = results
        .into_inner()
        .expect("index lock")
        .into_iter()
        .flatten()
        .collect();
    write_index(dir, &index)?;
    Ok(index)
}

/// A case's archive file name within the output folder.
fn archive_name(case: &CaseSpec) -> String {
    format!("{}.mcap", case.name)
}

/// A case's index line before anything is known of its run.
fn blank_entry(case: &CaseSpec) -> IndexEntry {
    IndexEntry {
        case: case.name.clone(),
        changes: case.set.clone(),
        archive: None,
        status: Status::Failed,
        error: None,
        config_sha256: None,
        peaks: BTreeMap::new(),
        fd_frequency: None,
        fi_frequency: None,
        p_mid_frequency: None,
        own_frequencies: None,
        spectra: BTreeMap::new(),
        design: None,
    }
}

/// Complete a case's index line from how it went (`result`): its status,
/// or its error; the results given by a runner (`given`) or read back
/// from its archive at `path`; and the archive's name, when `path` holds
/// a run of the case's configuration (completed, or cut short: a diverged
/// or interrupted run's archive is whole), none when no archive of it was
/// written (refused, lost, or the name taken by another file, kept).
fn finish(
    entry: &mut IndexEntry,
    path: &Path,
    result: anyhow::Result<Status>,
    given: Option<&Headline>,
) {
    match (result, given) {
        (Ok(status), Some(h)) => {
            h.apply(entry);
            entry.status = status;
        }
        (Ok(status), None) => match headline(path) {
            Ok(h) => {
                h.apply(entry);
                entry.status = status;
            }
            Err(e) => entry.error = Some(format!("{e:#}")),
        },
        (Err(e), _) => entry.error = Some(format!("{e:#}")),
    }
    let written = entry.status != Status::Failed
        || entry
            .config_sha256
            .as_deref()
            .is_some_and(|hash| of_config(path, hash));
    if written {
        entry.archive = path.file_name().map(|n| n.to_string_lossy().into_owned());
    }
}

fn run_case(
    case: &CaseSpec,
    doc: &Value,
    dir: &Path,
    options: &ArchiveOptions,
    force: bool,
    stop: &AtomicBool,
) -> IndexEntry {
    let mut entry = blank_entry(case);
    let path = dir.join(archive_name(case));
    let result = (|| -> anyhow::Result<Status> {
        let (config, hash) = resolve(doc)?;
        entry.config_sha256 = Some(hash.clone());
        if is_complete(&path, &hash) {
            return Ok(Status::Skipped);
        }
        if path.exists() && !force && !of_config(&path, &hash) {
            bail!(
                "{} exists and is not a completed run of this case's configuration: kept; use --force to replace it",
                path.display()
            );
        }
        let model = Model::new(&config)?;
        let mut w = ArchiveWriter::create(&path, &model, options, true)?;
        match Simulation::new(&model).run(&mut w, stop)? {
            RunEnd::Completed { .. } => Ok(Status::Completed),
            end => bail!("{}", end.describe(config.time.step)),
        }
    })();
    finish(&mut entry, &path, result, None);
    entry
}

/// A case's configuration, checked, and the hash its archive records.
fn resolve(doc: &Value) -> anyhow::Result<(Config, String)> {
    let config = Config::from_json(&doc.to_string())
        .and_then(crate::plan::resolve)
        .map_err(|e| anyhow!("{e}"))?;
    if config.is_plate() {
        bail!("floating_plate: sweeps run floating beams (their archives); a plate runs one case at a time, `landing-fsi run CONFIG --no-archive --history FILE`");
    }
    let hash = sha256_hex(&serde_json::to_vec_pretty(&config)?);
    Ok((config, hash))
}

/// Whether `path` is an archive (finished or cut short) of the
/// configuration hashed `hash`: this case's own earlier attempt, which a
/// re-run may replace.
fn of_config(path: &Path, hash: &str) -> bool {
    let metadata = match ArchiveReader::open(path) {
        Ok(r) => Some(r.metadata().clone()),
        Err(_) => crate::archive::recover(path).ok().and_then(|r| r.metadata),
    };
    metadata.is_some_and(|m| m.get("config_sha256").map(String::as_str) == Some(hash))
}

/// Whether `path` holds a completed run of the configuration hashed `hash`
/// (a re-run skips it).
fn is_complete(path: &Path, hash: &str) -> bool {
    ArchiveReader::open(path).is_ok_and(|r| {
        r.metadata().get("config_sha256").map(String::as_str) == Some(hash)
            && r.run_summary()
                .ok()
                .flatten()
                .is_some_and(|s| s["end"] == "completed")
    })
}

/// The default output folder of a sweep file: its stem beside it.
pub fn default_dir(sweep_path: &Path) -> PathBuf {
    sweep_path.with_extension("")
}

// Sweeps run elsewhere (e.g. on a Dask cluster by scripts/sweep-dask): the
// plan says what to run and how; the index is then written here from the
// archives and the runner's records, by the same code as `run`'s.

/// A sweep's cases as a runner elsewhere needs them.
#[derive(Debug, Clone, Serialize)]
pub struct Plan {
    /// The `landing-fsi run` options that give a case the sweep's archive
    /// settings (`run CONFIG -o FILE` + these writes the case's archive).
    pub run_args: Vec<String>,
    /// In sweep order.
    pub cases: Vec<PlannedCase>,
}

/// One case of a [`Plan`].
#[derive(Debug, Clone, Serialize)]
pub struct PlannedCase {
    /// Case name.
    pub case: String,
    /// The changes to the base.
    pub changes: BTreeMap<String, Value>,
    /// Archive file name within the output folder.
    pub archive: String,
    /// SHA-256 of the resolved configuration (none when refused).
    pub config_sha256: Option<String>,
    /// The resolved configuration, every default filled in (none when refused).
    pub config: Option<Value>,
    /// Why the configuration is refused: the case is not to be run.
    pub error: Option<String>,
    /// The output folder already holds this case's archive, completed for
    /// the same configuration: a re-run skips it.
    pub complete: bool,
}

/// What a runner elsewhere reports of one case.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseRecord {
    /// `completed`: run, and its archive (however the run ended) is under
    /// its final name; `skipped`: its archive was complete already;
    /// `failed`: no archive from this attempt, see `error`.
    pub status: Status,
    /// Why it failed.
    #[serde(default)]
    pub error: Option<String>,
    /// The headline results of a completed case, read back from its archive
    /// by the runner right after the run (`landing-fsi sweep --headline`),
    /// so that the index need not read every archive again at the end.
    #[serde(default)]
    pub headline: Option<Headline>,
}

/// A sweep file and its cases with their configuration documents.
fn load(sweep_path: &Path) -> anyhow::Result<(SweepSpec, Vec<(CaseSpec, Value)>)> {
    let text = std::fs::read_to_string(sweep_path)
        .with_context(|| format!("cannot read {}", sweep_path.display()))?;
    let spec = parse_spec(&text).with_context(|| format!("{}", sweep_path.display()))?;
    let cases = expand(&spec, sweep_path).with_context(|| format!("{}", sweep_path.display()))?;
    Ok((spec, cases))
}

/// The plan of a sweep whose archives go to `dir` (which need not exist).
pub fn plan(sweep_path: &Path, dir: &Path) -> anyhow::Result<Plan> {
    let (spec, cases) = load(sweep_path)?;
    let mut planned = Vec::with_capacity(cases.len());
    for (case, doc) in &cases {
        let mut p = PlannedCase {
            case: case.name.clone(),
            changes: case.set.clone(),
            archive: archive_name(case),
            config_sha256: None,
            config: None,
            error: None,
            complete: false,
        };
        match resolve(doc) {
            Ok((config, hash)) => {
                p.complete = is_complete(&dir.join(&p.archive), &hash);
                p.config = Some(serde_json::to_value(&config)?);
                p.config_sha256 = Some(hash);
            }
            Err(e) => p.error = Some(format!("{e:#}")),
        }
        planned.push(p);
    }
    Ok(Plan {
        run_args: spec.archive.run_args(),
        cases: planned,
    })
}

/// Write `dir`'s `index.json` and `index.csv` for a sweep run elsewhere,
/// from the archives in `dir` and the runner's `records` (case → record;
/// a case without one was not run); returns the index (in case order).
/// Each entry is what [`run`] gives for the same results: refused
/// configurations, failures and how a run ended are told the same way.
pub fn index_from(
    sweep_path: &Path,
    dir: &Path,
    records: &BTreeMap<String, CaseRecord>,
) -> anyhow::Result<Vec<IndexEntry>> {
    let (_, cases) = load(sweep_path)?;
    if let Some(name) = records
        .keys()
        .find(|n| !cases.iter().any(|(c, _)| &c.name == *n))
    {
        bail!("records: case {name:?} is not in the sweep");
    }
    // Reading the archives back is most of the work: in parallel.
    let index: Vec<IndexEntry> = cases
        .par_iter()
        .map(|(case, doc)| {
            let mut entry = blank_entry(case);
            let name = archive_name(case);
            let path = dir.join(&name);
            let result = (|| -> anyhow::Result<Status> {
                let (config, hash) = resolve(doc)?;
                entry.config_sha256 = Some(hash.clone());
                let record = records
                    .get(&case.name)
                    .ok_or_else(|| anyhow!("not run (the sweep was stopped)"))?;
                match record.status {
                    Status::Failed => bail!("{}", record.error.as_deref().unwrap_or("failed")),
                    Status::Skipped if !is_complete(&path, &hash) => {
                        bail!("{name}: no completed run of this configuration")
                    }
                    Status::Skipped => Ok(Status::Skipped),
                    Status::Completed => match archived_end(&path, &hash)? {
                        RunEnd::Completed { .. } => Ok(Status::Completed),
                        end => bail!("{}", end.describe(config.time.step)),
                    },
                }
            })();
            // The runner's read-back where it made one of this configuration.
            let given = records
                .get(&case.name)
                .and_then(|r| r.headline.as_ref())
                .filter(|h| Some(&h.config_sha256) == entry.config_sha256.as_ref());
            finish(&mut entry, &path, result, given);
            entry
        })
        .collect();
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    write_index(dir, &index)?;
    Ok(index)
}

/// How the run archived at `path` ended, read back from its /summary; the
/// archive must be of the configuration hashed `hash`.
fn archived_end(path: &Path, hash: &str) -> anyhow::Result<RunEnd> {
    let r = ArchiveReader::open(path)?;
    if r.metadata().get("config_sha256").map(String::as_str) != Some(hash) {
        bail!("{}: not a run of this case's configuration", path.display());
    }
    let s = r
        .run_summary()?
        .ok_or_else(|| anyhow!("{}: no /summary: the run did not finish", path.display()))?;
    let count = |key: &str| {
        s[key]
            .as_u64()
            .map(|n| n as usize)
            .ok_or_else(|| anyhow!("{}: /summary has no {key}", path.display()))
    };
    Ok(match s["end"].as_str() {
        Some("completed") => RunEnd::Completed {
            steps: count("steps_done")?,
        },
        Some("interrupted") => RunEnd::Interrupted {
            steps: count("steps_done")?,
        },
        Some("diverged") => RunEnd::Diverged {
            step: count("diverged_at_step")?,
            cause: s["cause"].as_str().unwrap_or_default().to_string(),
        },
        _ => bail!("{}: /summary end {} is not known", path.display(), s["end"]),
    })
}
