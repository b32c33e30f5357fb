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
use crate::numerics::spectrum::{spectral_peak, SpectralPeak};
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

/// How one case went.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Run now, completed.
    Completed,
    /// Its archive already existed for the same configuration.
    Skipped,
    /// Refused or failed; see `error`.
    Failed,
}

/// A peak of a headline series.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Peak {
    /// Value with its sign (paper scales).
    pub value: f64,
    /// When (s).
    pub t: f64,
}

/// One line of the index.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct IndexEntry {
    /// Case name.
    pub case: String,
    /// The changes to the base.
    pub changes: BTreeMap<String, Value>,
    /// Archive file name within the output folder.
    pub archive: String,
    /// How it went.
    pub status: Status,
    /// Why it failed.
    pub error: Option<String>,
    /// SHA-256 of the resolved configuration.
    pub config_sha256: Option<String>,
    /// Peak of each headline series (from /summary).
    pub peaks: BTreeMap<String, Peak>,
    /// Strongest 4–20 Hz peak of F_d over t ≥ 0.5 s (Hz); `None` when
    /// there is no clear peak in the band (`spectra.fd.reason` says why).
    pub fd_frequency: Option<f64>,
    /// Same for F_i (Hz).
    pub fi_frequency: Option<f64>,
    /// Strongest 1–5 Hz peak of the mid-point pressure over the last
    /// 40 % of the run (t ≥ 3 s for the paper's 5 s) (Hz); `None` when
    /// there is none.
    pub p_mid_frequency: Option<f64>,
    /// The three estimates in full (`fd`, `fi`, `p_mid`): band, window,
    /// taper, peak-to-floor ratio, and the reason when there is no frequency.
    pub spectra: BTreeMap<String, SpectralPeak>,
}

/// The spectral estimates of the index: key, topic, field, window start
/// (s, from the run's end `end`), band (Hz).
type Estimate = (
    &'static str,
    &'static str,
    &'static str,
    fn(f64) -> f64,
    (f64, f64),
);
const ESTIMATES: [Estimate; 3] = [
    ("fd", "/loads", "fd_over_f0", |_| 0.5, (4.0, 20.0)),
    ("fi", "/gear", "force_over_f0", |_| 0.5, (4.0, 20.0)),
    (
        "p_mid",
        "/pressure",
        "mid_over_p0",
        |end| 0.6 * end,
        (1.0, 5.0),
    ),
];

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

/// A case's index line before anything is known of its run.
fn blank_entry(case: &CaseSpec) -> IndexEntry {
    IndexEntry {
        case: case.name.clone(),
        changes: case.set.clone(),
        archive: format!("{}.mcap", case.name),
        status: Status::Failed,
        error: None,
        config_sha256: None,
        peaks: BTreeMap::new(),
        fd_frequency: None,
        fi_frequency: None,
        p_mid_frequency: None,
        spectra: BTreeMap::new(),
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
    let path = dir.join(&entry.archive);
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
    match result {
        Ok(status) => match headline_results(&path, &mut entry) {
            Ok(()) => entry.status = status,
            Err(e) => entry.error = Some(format!("{e:#}")),
        },
        Err(e) => entry.error = Some(format!("{e:#}")),
    }
    entry
}

/// A case's configuration, checked, and the hash its archive records.
fn resolve(doc: &Value) -> anyhow::Result<(Config, String)> {
    let config = Config::from_json(&doc.to_string())
        .and_then(crate::plan::resolve)
        .map_err(|e| anyhow!("{e}"))?;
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

/// Peaks from /summary and dominant frequencies from /loads, /gear,
/// /pressure, read back from the archive (so skipped cases report the same).
fn headline_results(path: &Path, entry: &mut IndexEntry) -> anyhow::Result<()> {
    headline(path)?.apply(entry);
    Ok(())
}

/// The headline results of the archive at `path`, with its configuration
/// hash: what the index reports of it (also for a runner elsewhere).
pub fn headline(path: &Path) -> anyhow::Result<Headline> {
    let r = ArchiveReader::open(path)?;
    let mut h = Headline {
        config_sha256: r
            .metadata()
            .get("config_sha256")
            .cloned()
            .ok_or_else(|| anyhow!("{}: no config_sha256 in its metadata", path.display()))?,
        peaks: BTreeMap::new(),
        fd_frequency: None,
        fi_frequency: None,
        p_mid_frequency: None,
        spectra: BTreeMap::new(),
    };
    let entry = &mut h;
    let summary = r
        .run_summary()?
        .ok_or_else(|| anyhow!("{}: no /summary", path.display()))?;
    for p in summary["peaks"].as_array().into_iter().flatten() {
        if let (Some(name), Some(value), Some(t)) =
            (p["series"].as_str(), p["value"].as_f64(), p["t"].as_f64())
        {
            // To the nanosecond, as the log times: 1.535 s, not 1.5350000000000001 s.
            let t = (t * 1e9).round() / 1e9;
            entry.peaks.insert(name.to_string(), Peak { value, t });
        }
    }
    let mut series: BTreeMap<&str, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    for m in r.messages() {
        let m = m?;
        let Some(&(key, _, field, _, _)) = ESTIMATES.iter().find(|e| e.1 == m.topic) else {
            continue;
        };
        let v: Value = serde_json::from_slice(&m.data)?;
        let s = series.entry(key).or_default();
        s.0.push(v["t"].as_f64().unwrap_or(f64::NAN));
        s.1.push(v[field].as_f64().unwrap_or(f64::NAN));
    }
    let end = series
        .values()
        .filter_map(|(t, _)| t.last().copied())
        .fold(0.0, f64::max);
    // Window bounds to the nanosecond, as the log times (0.6 × 1.5 s is
    // recorded as 0.9 s, not 0.8999999999999999 s).
    let ns = |t: f64| (t * 1e9).round() / 1e9;
    for (key, topic, _, from, band) in ESTIMATES {
        let window = (ns(from(end)), end);
        let estimate = match series.get(key) {
            Some((t, x)) => spectral_peak(t, x, window, band),
            None => SpectralPeak {
                frequency: None,
                reason: Some(format!("{topic} not archived")),
                band_hz: [band.0, band.1],
                window_s: [window.0, window.1],
                window_function: crate::numerics::spectrum::WINDOW_FUNCTION.to_string(),
                peak_to_floor: None,
            },
        };
        let slot = match key {
            "fd" => &mut entry.fd_frequency,
            "fi" => &mut entry.fi_frequency,
            _ => &mut entry.p_mid_frequency,
        };
        *slot = estimate.frequency;
        entry.spectra.insert(key.to_string(), estimate);
    }
    Ok(h)
}

const CSV_PEAKS: [&str; 6] = [
    "floating_w_mid_over_d",
    "p_mid_over_p0",
    "fd_over_f0",
    "td_over_t0",
    "fi_over_f0",
    "landing_z_mid_over_d",
];

fn write_index(dir: &Path, index: &[IndexEntry]) -> anyhow::Result<()> {
    let json = dir.join("index.json");
    std::fs::write(&json, serde_json::to_string_pretty(index)? + "\n")
        .with_context(|| format!("writing {}", json.display()))?;
    let mut csv = String::from("case,status,archive,changes,error");
    for p in CSV_PEAKS {
        csv.push_str(&format!(",{p}_peak,{p}_peak_t"));
    }
    for (key, ..) in ESTIMATES {
        csv.push_str(&format!(
            ",{key}_frequency,{key}_band_hz,{key}_window_s,{key}_note"
        ));
    }
    csv.push('\n');
    let opt = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
    for e in index {
        let changes = serde_json::to_string(&e.changes)?;
        let status = serde_json::to_value(&e.status)?;
        csv.push_str(&format!(
            "{},{},{},{},{}",
            quote(&e.case),
            status.as_str().unwrap_or(""),
            quote(&e.archive),
            quote(&changes),
            quote(e.error.as_deref().unwrap_or(""))
        ));
        for p in CSV_PEAKS {
            let peak = e.peaks.get(p);
            csv.push_str(&format!(
                ",{},{}",
                opt(peak.map(|p| p.value)),
                opt(peak.map(|p| p.t))
            ));
        }
        for (key, ..) in ESTIMATES {
            match e.spectra.get(key) {
                Some(s) => csv.push_str(&format!(
                    ",{},{}-{},{}-{},{}",
                    opt(s.frequency),
                    s.band_hz[0],
                    s.band_hz[1],
                    s.window_s[0],
                    s.window_s[1],
                    quote(s.reason.as_deref().unwrap_or(""))
                )),
                None => csv.push_str(",,,,"),
            }
        }
        csv.push('\n');
    }
    let path = dir.join("index.csv");
    std::fs::write(&path, csv).with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

/// CSV field quoting (RFC 4180).
fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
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

/// The results of one archive the index reports: what
/// [`headline_results`] reads back.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Headline {
    /// SHA-256 of the archived configuration (its metadata's).
    pub config_sha256: String,
    /// See [`IndexEntry`].
    pub peaks: BTreeMap<String, Peak>,
    /// See [`IndexEntry`].
    pub fd_frequency: Option<f64>,
    /// See [`IndexEntry`].
    pub fi_frequency: Option<f64>,
    /// See [`IndexEntry`].
    pub p_mid_frequency: Option<f64>,
    /// See [`IndexEntry`].
    pub spectra: BTreeMap<String, SpectralPeak>,
}

impl Headline {
    /// Put these results into an index line.
    fn apply(&self, entry: &mut IndexEntry) {
        entry.peaks = self.peaks.clone();
        entry.fd_frequency = self.fd_frequency;
        entry.fi_frequency = self.fi_frequency;
        entry.p_mid_frequency = self.p_mid_frequency;
        entry.spectra = self.spectra.clone();
    }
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
        let entry = blank_entry(case);
        let mut p = PlannedCase {
            case: entry.case,
            changes: entry.changes,
            archive: entry.archive,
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
            let path = dir.join(&entry.archive);
            let result = (|| -> anyhow::Result<Status> {
                let (config, hash) = resolve(doc)?;
                entry.config_sha256 = Some(hash.clone());
                let record = records
                    .get(&case.name)
                    .ok_or_else(|| anyhow!("not run (the sweep was stopped)"))?;
                match record.status {
                    Status::Failed => bail!("{}", record.error.as_deref().unwrap_or("failed")),
                    Status::Skipped if !is_complete(&path, &hash) => {
                        bail!("{}: no completed run of this configuration", entry.archive)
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
            match (result, given) {
                (Ok(status), Some(h)) => {
                    h.apply(&mut entry);
                    entry.status = status;
                }
                (Ok(status), None) => match headline_results(&path, &mut entry) {
                    Ok(()) => entry.status = status,
                    Err(e) => entry.error = Some(format!("{e:#}")),
                },
                (Err(e), _) => entry.error = Some(format!("{e:#}")),
            }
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
