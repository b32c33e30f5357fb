//! `landing-fsi info`: what an archive holds, complete or cut short.

use crate::cli::input::Failure;
use landing_fsi::archive::{ArchiveError, ArchiveReader};
use landing_fsi::observe::{time_of, time_text};
use std::path::Path;
use std::process::ExitCode;

pub(crate) fn info(archive: &Path, json: bool) -> Result<ExitCode, Failure> {
    let reader = match ArchiveReader::open(archive) {
        Ok(r) => r,
        Err(ArchiveError::Truncated { .. }) => return info_truncated(archive, json),
        Err(e) => return Err(Failure::Input(format!("error: {e}"))),
    };
    let info = reader
        .info()
        .map_err(|e| Failure::Input(format!("error: {e}")))?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&info).expect("info serialises")
        );
        return Ok(ExitCode::SUCCESS);
    }
    let m = &info.metadata;
    let dt = info.config["time"]["step"].as_f64().unwrap_or(f64::NAN);
    println!(
        "{} ({} bytes, {} chunks)",
        info.path.display(),
        info.bytes,
        info.chunks
    );
    print_head(m, &info.config);
    println!(
        "          sha256 {} ({})",
        m.get("config_sha256").map(String::as_str).unwrap_or("?"),
        if info.config_hash_matches {
            "matches config.json"
        } else {
            "DOES NOT match config.json"
        }
    );
    print_topics(&info.topics, dt);
    match &info.summary {
        Some(s) => {
            let end = s["end"].as_str().unwrap_or("?");
            let done = s["steps_done"].as_u64().unwrap_or(0);
            print!(
                "ended     {end} after {done} of {} steps (t = {} s)",
                s["steps_planned"],
                time_text(done, dt)
            );
            if end == "diverged" {
                print!(
                    " (at step {}: {})",
                    s["diverged_at_step"],
                    s["cause"].as_str().unwrap_or("?")
                );
            }
            println!();
            print_design_extremes(s, dt);
            print_gear_units(s, dt);
            print_unit_envelopes(s, dt);
            let peaks = s["peaks"].as_array().map(Vec::as_slice).unwrap_or_default();
            if !peaks.is_empty() {
                println!("peaks     (largest magnitude, paper scales)");
            }
            let aircraft = !info.config["landing_beam"].is_null();
            for p in peaks {
                let series = p["series"].as_str().unwrap_or("?");
                if !aircraft && landing_fsi::observe::history::AIRCRAFT_COLUMNS.contains(&series) {
                    continue;
                }
                let t = p["t"].as_f64().unwrap_or(f64::NAN);
                println!(
                    "  {:<24} {:>12.5} at t = {} s{}",
                    series,
                    p["value"].as_f64().unwrap_or(f64::NAN),
                    time_of(t, dt),
                    initial(t)
                );
            }
        }
        None => println!("ended     (no /summary: the run did not finish the file)"),
    }
    println!("checked   {}", info.checked);
    Ok(ExitCode::SUCCESS)
}

/// The build, run and configuration lines of `info`.
pub(crate) fn print_head(m: &std::collections::BTreeMap<String, String>, c: &serde_json::Value) {
    let get = |k: &str| m.get(k).map(String::as_str).unwrap_or("?");
    println!(
        "build     landing-fsi {} at {}{}, {}, {}",
        get("crate_version"),
        get("git_commit"),
        if get("git_dirty") == "true" {
            " (dirty)"
        } else {
            ""
        },
        get("rustc"),
        get("target")
    );
    println!(
        "run       {} elements ({} interface, {} free surface, {} side; {} surface), {} + {} modes, Δt = {} s, {} steps planned, every {}",
        get("elements"),
        get("interface_elements"),
        get("free_surface_elements"),
        get("side_elements"),
        get("wetted_surface"),
        get("landing_modes"),
        get("floating_modes"),
        get("dt"),
        get("steps_planned"),
        get("every"),
    );
    let (fb, lb, g, td) = (
        &c["floating_beam"],
        &c["landing_beam"],
        &c["gear"],
        &c["touchdown"],
    );
    println!(
        "floating  L = {} m, E_fI_f = {} N m², m_f = {} kg/m, draft d = {} m, {} modes",
        fb["length"], fb["bending_stiffness"], fb["mass_per_length"], fb["draft"], fb["modes"]
    );
    if lb.is_null() {
        println!("aircraft  none: the platform in waves alone");
        println!("run       to t = {} s", c["time"]["end"]);
        return;
    }
    // The gear: the paper's one unit (K, C) or every unit by name.
    let gear = match g.as_array() {
        Some(units) => {
            let list: Vec<String> = units
                .iter()
                .map(|u| {
                    format!(
                        "{} at x̄ = {} m: K = {} N/m, C = {} N s/m",
                        u["name"].as_str().unwrap_or("?"),
                        u["position"],
                        u["stiffness"],
                        u["damping"]
                    )
                })
                .collect();
            format!(
                "gear ({}) {}",
                c["gear_contact"].as_str().unwrap_or("attached"),
                list.join("; ")
            )
        }
        None => format!(
            "gear K = {} N/m, C = {} N s/m",
            g["stiffness"], g["damping"]
        ),
    };
    println!(
        "aircraft  l = {} m, E_lI_l = {} N m², m_l = {} kg/m, {} modes; {gear}",
        lb["length"], lb["bending_stiffness"], lb["mass_per_length"], lb["modes"]
    );
    // A landing's touchdown, or a take-off's start; the phases if given.
    let phases = c["motion"].as_array().map(|p| {
        let list: Vec<String> = p
            .iter()
            .map(|ph| {
                let until = ph["until"].as_object().and_then(|u| u.iter().next());
                match until {
                    Some((k, v)) => format!("a_X = {} m/s² until {k} {v}", ph["ax"]),
                    None => format!("a_X = {} m/s²", ph["ax"]),
                }
            })
            .collect();
        list.join(", then ")
    });
    let rotation = match c["rotation"].as_object() {
        Some(r) => format!(
            "; rotation from V_R = {} m/s by M = {} N m/m",
            r["speed"], r["moment"]
        ),
        None => String::new(),
    };
    match c["start"].as_object() {
        Some(s) => println!(
            "take-off  parked at X = {} m, V_X = {} m/s; {}{rotation}; run to t = {} s",
            s["x"],
            s.get("vx").cloned().unwrap_or(serde_json::json!(0.0)),
            phases.unwrap_or_default(),
            c["time"]["end"]
        ),
        None => match phases {
            Some(p) => println!(
                "touchdown X = {} m, V_X = {} m/s, V_Z = {} m/s, {p}; run to t = {} s",
                td["x"], td["vx"], td["vz"], c["time"]["end"]
            ),
            None => println!(
                "touchdown X = {} m, V_X = {} m/s, V_Z = {} m/s, a_X = {} m/s²; run to t = {} s",
                td["x"], td["vx"], td["vz"], td["ax"], c["time"]["end"]
            ),
        },
    }
}

/// The topics of `info`, times to Δt's precision.
pub(crate) fn print_topics(topics: &[landing_fsi::archive::TopicInfo], dt: f64) {
    println!("topics");
    for t in topics {
        println!(
            "  {:<16} {:>8} messages  t = {} … {} s",
            t.topic,
            t.messages,
            time_of(t.first_time, dt),
            time_of(t.last_time, dt)
        );
    }
}

/// `info` of a truncated archive: what its head and complete chunks hold.
pub(crate) fn info_truncated(archive: &Path, json: bool) -> Result<ExitCode, Failure> {
    let r = landing_fsi::archive::recover(archive)
        .map_err(|e| Failure::Input(format!("error: {e}")))?;
    let config: Option<serde_json::Value> = r
        .config_json
        .as_deref()
        .and_then(|j| serde_json::from_slice(j).ok());
    let dt = config
        .as_ref()
        .and_then(|c| c["time"]["step"].as_f64())
        .unwrap_or(f64::NAN);
    let dt_ns = r
        .metadata
        .as_ref()
        .and_then(|m| m.get("dt_ns")?.parse::<u64>().ok());
    let last_step = match (r.last_time_ns, dt_ns) {
        (Some(t), Some(d)) if d > 0 => Some(t / d),
        _ => None,
    };
    if json {
        let doc = serde_json::json!({
            "truncated": true,
            "path": r.path,
            "bytes": r.bytes,
            "metadata": r.metadata,
            "config": config,
            "topics": r.topics,
            "messages": r.messages,
            "last_step": last_step,
            "last_time": r.last_time_ns.map(|t| t as f64 / 1e9),
            "stopped": r.stopped,
            "checked": landing_fsi::archive::RECOVER_CHECKED,
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&doc).expect("info serialises")
        );
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "{} ({} bytes): TRUNCATED — the writer did not finish the file (no summary section); what its complete chunks hold:",
        r.path.display(),
        r.bytes
    );
    match (&r.metadata, &config) {
        (Some(m), Some(c)) => print_head(m, c),
        _ => println!("head      cut before the metadata and configuration"),
    }
    print_topics(&r.topics, dt);
    match last_step {
        Some(step) => println!(
            "readable  {} messages, up to step {step} (t = {} s)",
            r.messages,
            time_text(step, dt)
        ),
        None => println!("readable  {} messages", r.messages),
    }
    println!(
        "ended     unknown (no /summary){}",
        if config.is_some() {
            "; `landing-fsi reproduce` runs its configuration again"
        } else {
            ""
        }
    );
    println!("checked   {}", landing_fsi::archive::RECOVER_CHECKED);
    Ok(ExitCode::SUCCESS)
}

/// The overall extremes of the design quantities in /summary (format
/// version 2 on; nothing for older archives), one line per quantity.
/// Each gear unit's peak force and first touchdown (format 2).
pub(crate) fn print_gear_units(summary: &serde_json::Value, dt: f64) {
    let Some(units) = summary["gear_units"].as_array().filter(|u| !u.is_empty()) else {
        return;
    };
    println!("gear      (over every step)");
    for u in units {
        let first = match u["first_touchdown_t"].as_f64() {
            Some(t) => format!("first touchdown at t = {t:.6} s"),
            None => "never touched the deck".into(),
        };
        println!(
            "  {:<12} peak force {:>12.5e} N/m at t = {} s, {first}",
            u["name"].as_str().unwrap_or("?"),
            u["peak_force"].as_f64().unwrap_or(f64::NAN),
            time_of(u["peak_force_t"].as_f64().unwrap_or(f64::NAN), dt)
        );
    }
}

/// Each gear unit's design envelopes (format 3): the largest and smallest
/// of every quantity under it, when and where on the deck.
pub(crate) fn print_unit_envelopes(summary: &serde_json::Value, dt: f64) {
    let Some(units) = summary["gear_unit_envelopes"].as_array() else {
        return;
    };
    if units.is_empty() {
        return;
    }
    println!("under gear (over the archived steps; X: the unit's contact point on the deck then)");
    for u in units {
        let name = u["name"].as_str().unwrap_or("?");
        for (i, (key, unit)) in landing_fsi::observe::design::UNIT_QUANTITIES
            .iter()
            .enumerate()
        {
            let e = &u[*key];
            let get = |k: &str| e[k].as_f64().unwrap_or(f64::NAN);
            let label = match *key {
                "w" => "deck w",
                "acceleration" => "deck accel.",
                "moment" => "deck moment",
                "shear_left" => "deck V left",
                "shear_right" => "deck V right",
                _ => "landing moment",
            };
            println!(
                "  {:<12} {label:<14} max {:>12.5e} {unit} at X = {:.3} m, t = {} s; min {:>12.5e} {unit} at X = {:.3} m, t = {} s",
                if i == 0 { name } else { "" },
                get("max"),
                get("x_max"),
                time_of(get("t_max"), dt),
                get("min"),
                get("x_min"),
                time_of(get("t_min"), dt),
            );
        }
    }
}

/// " (the initial state)" for a value taken at t = 0: a peak or extreme
/// there is the start, not the landing's response.
fn initial(t: f64) -> &'static str {
    if t == 0.0 {
        " (the initial state)"
    } else {
        ""
    }
}

pub(crate) fn print_design_extremes(summary: &serde_json::Value, dt: f64) {
    let Some(list) = summary["design_extremes"].as_array() else {
        return;
    };
    if list.is_empty() {
        return;
    }
    println!("extremes  (over the archived steps; x in each beam's frame)");
    for beam in ["floating", "landing"] {
        for quantity in ["w", "moment", "shear", "acceleration"] {
            let pick = |kind: &str| {
                list.iter()
                    .find(|e| e["beam"] == beam && e["quantity"] == quantity && e["kind"] == kind)
            };
            let (Some(hi), Some(lo)) = (pick("max"), pick("min")) else {
                continue;
            };
            let show = |e: &serde_json::Value| {
                let t = e["t"].as_f64().unwrap_or(f64::NAN);
                format!(
                    "{:>12.5e} {} at x = {:.3} m, t = {} s{}",
                    e["value"].as_f64().unwrap_or(f64::NAN),
                    e["unit"].as_str().unwrap_or("?"),
                    e["x"].as_f64().unwrap_or(f64::NAN),
                    time_of(t, dt),
                    initial(t)
                )
            };
            println!(
                "  {beam:<8} {quantity:<12} max {}; min {}",
                show(hi),
                show(lo)
            );
            if beam == "landing" && quantity == "w" {
                // w is the landing beam's displacement from its touchdown
                // position: heave, pitch and bending together.
                println!("  {:<21} (w: the landing beam's whole displacement, its rigid-body heave and pitch included)", "");
            }
        }
    }
}
