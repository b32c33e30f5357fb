//! `diff` across format versions: an archive rewritten as version 1 or 2
//! of the same run.

use super::*;

/// A copy of the archive at `src` as format version `version` wrote it:
/// every field a later version added (`archive::ADDED_FIELDS`) removed from
/// the messages and the schemas, the topics a later version added dropped,
/// /summary's peaks cut to version 1's six before version 2, and the
/// metadata and /mesh saying `version`. Written by the stock `mcap` writer.
fn as_version(src: &Path, out: &Path, version: u32) -> PathBuf {
    use landing_fsi::archive::{ADDED_FIELDS, ADDED_TOPICS};
    let bytes = std::fs::read(src).expect("read");
    let later = |topic: &str| -> Vec<&str> {
        ADDED_FIELDS
            .iter()
            .filter(|&&(v, t, _)| v > version && t == topic)
            .map(|&(_, _, f)| f)
            .collect()
    };
    let dropped = |topic: &str| ADDED_TOPICS.iter().any(|&(v, t)| v > version && t == topic);
    let file = std::fs::File::create(out).unwrap();
    let mut w = mcap::WriteOptions::new()
        .profile("landing-fsi")
        .create(std::io::BufWriter::new(file))
        .unwrap();
    let summary = mcap::read::Summary::read(&bytes).unwrap().unwrap();
    for m in &summary.metadata_indexes {
        let mut meta = mcap::read::metadata(&bytes, m).unwrap();
        meta.metadata
            .insert("format_version".into(), version.to_string());
        w.write_metadata(&meta).unwrap();
    }
    for a in &summary.attachment_indexes {
        w.attach(&mcap::read::attachment(&bytes, a).unwrap())
            .unwrap();
    }
    let mut ids = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let topic = m.channel.topic.clone();
        if dropped(&topic) {
            continue;
        }
        let fields = later(&topic);
        if let std::collections::btree_map::Entry::Vacant(slot) = ids.entry(m.channel.id) {
            let s = m.channel.schema.as_ref().unwrap();
            let mut schema: Value = serde_json::from_slice(&s.data).unwrap();
            for f in &fields {
                schema["properties"].as_object_mut().unwrap().remove(*f);
                schema["required"]
                    .as_array_mut()
                    .unwrap()
                    .retain(|r| r.as_str() != Some(*f));
            }
            if topic == "/mesh" {
                schema["properties"]["format_version"]["const"] = version.into();
            }
            let data = serde_json::to_vec(&schema).unwrap();
            let sid = w.add_schema(&s.name, &s.encoding, &data).unwrap();
            let cid = w
                .add_channel(sid, &topic, &m.channel.message_encoding, &BTreeMap::new())
                .unwrap();
            slot.insert(cid);
        }
        let mut v: Value = serde_json::from_slice(&m.data).unwrap();
        for f in &fields {
            v.as_object_mut().unwrap().remove(*f);
        }
        if topic == "/mesh" {
            v["format_version"] = version.into();
        }
        if topic == "/summary" && version < 2 {
            v["peaks"].as_array_mut().unwrap().truncate(6);
        }
        let header = mcap::records::MessageHeader {
            channel_id: ids[&m.channel.id],
            sequence: m.sequence,
            log_time: m.log_time,
            publish_time: m.publish_time,
        };
        w.write_to_known_channel(&header, &serde_json::to_vec(&v).unwrap())
            .unwrap();
    }
    w.finish().unwrap();
    out.to_path_buf()
}

/// An archive of format version 1 (or 2) against the same run in version
/// 3: the fields only the newer version has are listed apart as format
/// changes, with both versions and the version that added each, and are
/// not differences (exit 0, "identical" in every topic); the same with a
/// real change of the run finds it (exit 1) and still lists the format's
/// changes apart. `verify` finds each rewritten file whole.
#[test]
fn format_versions_differ_without_the_runs_differing() {
    let mut c = small();
    c.time.end = 0.05;
    let v3 = archive(&c, "fmt-v3.mcap");
    for version in [1u32, 2] {
        let old = as_version(&v3, &temp(&format!("fmt-v{version}.mcap")), version);
        let v = landing_fsi::archive::verify(&old);
        assert_eq!(v.verdict, landing_fsi::archive::Verdict::Whole, "{v}");
        assert_eq!(v.format_version, Some(version));
        for (a, b) in [(&old, &v3), (&v3, &old)] {
            let (code, r) = diff_json(a, b, &[]);
            assert_eq!(code, 0, "{}", r["verdict"]);
            assert_eq!(r["outcome"], "identical", "{}", r["verdict"]);
            let changes = r["format_changes"].as_array().expect("format changes");
            let fields: Vec<&str> = changes
                .iter()
                .map(|c| c["field"].as_str().unwrap())
                .collect();
            assert!(fields.contains(&"/gear.unit_deck_moment"), "{fields:?}");
            assert!(fields.contains(&"/summary.gear_unit_envelopes"));
            assert!(fields.contains(&"/mesh.format_version"));
            assert_eq!(
                fields.contains(&"/gear.unit_force"),
                version == 1,
                "version 2 has the unit arrays"
            );
            assert_eq!(fields.contains(&"/summary.peaks"), version == 1);
            for ch in changes {
                let since = ch["since"].as_u64().unwrap() as u32;
                assert!(
                    since > version && since <= landing_fsi::archive::FORMAT_VERSION,
                    "{ch}"
                );
            }
            for t in r["topics"].as_array().unwrap() {
                assert!(t["fields_only_in_a"].as_array().unwrap().is_empty(), "{t}");
                assert!(t["fields_only_in_b"].as_array().unwrap().is_empty(), "{t}");
                assert!(t["shape_changes"].as_array().unwrap().is_empty(), "{t}");
            }
            let verdict = r["verdict"].as_str().unwrap();
            assert!(verdict.starts_with("identical"), "{verdict}");
            assert!(verdict.contains("format versions"), "{verdict}");
        }
        let out = diff(&old, &v3, &[]);
        assert_eq!(out.status.code(), Some(0));
        let t = text(&out);
        assert!(
            t.contains(&format!("format    A version {version}, B version 4:")),
            "{t}"
        );
        assert!(
            t.contains("/gear.unit_deck_moment: field only in B, version 3"),
            "{t}"
        );
    }
    // A real change found across the versions.
    let mut stiffer = c.clone();
    stiffer.floating_beam.bending_stiffness *= 1.001;
    let v3b = archive(&stiffer, "fmt-v3-stiffer.mcap");
    let old = as_version(&v3, &temp("fmt-v1-again.mcap"), 1);
    let (code, r) = diff_json(&old, &v3b, &[]);
    assert_eq!(code, 1, "{}", r["verdict"]);
    assert_eq!(r["outcome"], "different");
    assert!(!r["format_changes"].as_array().unwrap().is_empty());
    let fb = topic(&r, "/floating_beam");
    assert_eq!(fb["outcome"], "different");
    assert!(fb["fields_only_in_b"].as_array().unwrap().is_empty());
}
