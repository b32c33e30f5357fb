//! `diff` and what one archive's options left out: topics (`--topics`,
//! `--no-free-surface`) and steps (`--every`).

use super::*;

/// Topics one file's options left out (`--topics gear,loads`): not
/// compared, and not differences (exit 0), each named with those options;
/// `--topics` restricted to the common topics: identical. A topic missing
/// from a file whose metadata says it archived it (dropped from the file
/// afterwards) still counts: only in B, exit 1.
#[test]
fn a_topic_only_in_one_file() {
    let opts = ArchiveOptions {
        topics: [Topic::Gear, Topic::Loads].into(),
        ..ArchiveOptions::default()
    };
    let a = archive_with(&small(), "one-a.mcap", &opts);
    let b = archive(&small(), "one-b.mcap");
    let (code, r) = diff_json(&a, &b, &[]);
    assert_eq!(code, 0, "{}", r["verdict"]);
    assert_eq!(r["outcome"], "identical");
    let fs = topic(&r, "/free_surface");
    assert_eq!(
        (fs["in_a"].as_bool(), fs["in_b"].as_bool()),
        (Some(false), Some(true))
    );
    assert_eq!(fs["outcome"], "not_compared");
    assert_eq!(fs["not_compared"]["side"], "A");
    assert_eq!(fs["not_compared"]["options"], "--topics gear,loads");
    assert_eq!(fs["left_out_by_a"]["messages"], 51);
    assert_eq!(fs["only_in_b"]["messages"], 0);
    assert_eq!(fs["compared"], 0);
    assert_eq!(topic(&r, "/gear")["outcome"], "identical");
    assert!(r["verdict"]
        .as_str()
        .unwrap()
        .contains("/free_surface not compared: left out by A's options (--topics gear,loads)"));
    let o = diff(&a, &b, &["--topics", "gear,free_surface"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(
        text(&o).contains("/free_surface    only in B: not compared (left out by A's options: --topics gear,loads; 51 messages)"),
        "{}",
        text(&o)
    );
    let (code, r) = diff_json(&a, &b, &["--topics", "/gear,loads,summary"]);
    assert_eq!(code, 0, "{}", r["verdict"]);
    assert_eq!(r["outcome"], "identical");
    assert_eq!(r["topics"].as_array().unwrap().len(), 3);
    // The selection's metadata difference is reported, not counted.
    assert!(r["metadata"]
        .as_array()
        .unwrap()
        .iter()
        .any(|m| m["key"] == "topics"));

    // /free_surface dropped from a copy of B whose metadata still lists
    // it: not an option of the run, a difference as before.
    let bytes = std::fs::read(&b).unwrap();
    let dropped = temp("one-b-dropped.mcap");
    common::rewrite_edited(
        &bytes,
        &dropped,
        "3",
        &mut common::StockEdit {
            drop_topics: vec!["/free_surface"],
            ..Default::default()
        },
    );
    let (code, r) = diff_json(&dropped, &b, &[]);
    assert_eq!(code, 1, "{}", r["verdict"]);
    let fs = topic(&r, "/free_surface");
    assert!(fs["not_compared"].is_null(), "{fs}");
    assert_eq!(fs["outcome"], "different");
    assert_eq!(fs["only_in_b"]["messages"], 51);
    assert!(r["verdict"]
        .as_str()
        .unwrap()
        .contains("/free_surface only in B"));
}

/// `--no-free-surface` on one side (the binary's flag): /free_surface is
/// not compared, named with A's option, and does not decide the verdict:
/// the same run is identical (exit 0); a stiffer beam without the free
/// surface against the full run is different (exit 1) by the other topics.
#[test]
fn a_free_surface_left_out_by_one_side_is_not_compared() {
    let cfg = write_config(&small(), "nofs.json");
    let mut stiffer = small();
    stiffer.floating_beam.bending_stiffness *= 1.001;
    let stiffer = write_config(&stiffer, "nofs-stiffer.json");
    let (a, s_a, b) = (
        temp("nofs-a.mcap"),
        temp("nofs-stiffer.mcap"),
        temp("nofs-b.mcap"),
    );
    for (c, out, extra) in [
        (&cfg, &a, Some("--no-free-surface")),
        (&stiffer, &s_a, Some("--no-free-surface")),
        (&cfg, &b, None),
    ] {
        let mut cmd = bin();
        cmd.args(["run", s(c), "-o", s(out), "-q"]);
        cmd.args(extra);
        assert!(cmd.status().unwrap().success());
    }
    for (x, y, side) in [(&a, &b, "A"), (&b, &a, "B")] {
        let (code, r) = diff_json(x, y, &[]);
        assert_eq!(code, 0, "{}", r["verdict"]);
        assert_eq!(r["outcome"], "identical");
        let fs = topic(&r, "/free_surface");
        assert_eq!(fs["outcome"], "not_compared");
        assert_eq!(fs["not_compared"]["side"], side);
        assert_eq!(fs["not_compared"]["options"], "--no-free-surface");
        let out = text(&diff(x, y, &[]));
        assert!(
            out.contains(&format!(
                "not compared (left out by {side}'s options: --no-free-surface; 51 messages)"
            )),
            "{out}"
        );
        assert!(
            verdict_line(&out).starts_with("verdict   identical: 359 messages on 9 topics"),
            "{out}"
        );
    }
    let (code, r) = diff_json(&s_a, &b, &[]);
    assert_eq!(code, 1, "{}", r["verdict"]);
    assert_eq!(topic(&r, "/free_surface")["outcome"], "not_compared");
    assert_eq!(topic(&r, "/floating_beam")["outcome"], "different");
}

/// `--every 2` against every step: the 26 common log times are compared,
/// B's 25 others were left out by A's options and are not differences: the
/// per-step topics are identical (exit 0 without /summary). /summary's
/// peaks and envelopes are over each file's archived steps: they differ,
/// and the verdict says why.
#[test]
fn every_other_step_is_compared_at_the_common_times() {
    let every = ArchiveOptions {
        every: 2,
        ..ArchiveOptions::default()
    };
    let a = archive_with(&small(), "every-a.mcap", &every);
    let b = archive(&small(), "every-b.mcap");
    let per_step: Vec<String> = Topic::per_step().map(|t| t.name().to_string()).collect();
    let (code, r) = diff_json(&a, &b, &["--topics", &per_step.join(",")]);
    assert_eq!(code, 0, "{}", r["verdict"]);
    assert_eq!(r["outcome"], "identical");
    assert_eq!(r["times"]["common"], 26);
    assert_eq!(r["times"]["left_out_by_a"], 25);
    assert_eq!(r["times"]["only_in_b"], 0);
    for name in Topic::per_step().map(Topic::path) {
        let t = topic(&r, &name);
        assert_eq!(t["compared"], 26, "{name}");
        assert_eq!(t["left_out_by_a"]["messages"], 25, "{name}");
        assert_eq!(t["left_out_by_a"]["first"], 0.005, "{name}");
        assert_eq!(t["only_in_b"]["messages"], 0, "{name}");
    }
    let out = text(&diff(&b, &a, &["--topics", &per_step.join(",")]));
    assert!(
        out.contains("25 of A's not compared (left out by B's options: --every 2)"),
        "{out}"
    );
    let (_, r) = diff_json(&a, &b, &[]);
    if topic(&r, "/summary")["outcome"] == "different" {
        assert!(
            r["verdict"]
                .as_str()
                .unwrap()
                .contains("/summary's peaks and envelopes are over each file's archived steps"),
            "{}",
            r["verdict"]
        );
    }
}
