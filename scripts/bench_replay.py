#!/usr/bin/env python3
"""How fast scripts/replay turns the §7.2 archive into an .rrd: steps/s.

    .venv/bin/python scripts/bench_replay.py [ARCHIVE] [--repeat N]

Without ARCHIVE it uses /tmp/x.mcap, making it first when missing with
`landing-fsi run examples/paper-7.2.json -o /tmp/x.mcap` (1000 steps, every
topic, 54 MB). It times the replay in-process (read and decode the archive,
build every column, write the .rrd and flush it), best and median of
--repeat runs, with the phases; then the whole command `scripts/replay
ARCHIVE --save out.rrd` once, Python start-up and imports included.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

TARGET = 1000.0  # steps/s, the figure


def make_archive(path: pathlib.Path) -> None:
    binary = pathlib.Path(os.environ.get("LANDING_FSI_BIN", ROOT / "target" / "release" / "landing-fsi"))
    if not binary.exists():
        sys.exit(f"bench_replay: {binary} not found: run `cargo build --release --bin landing-fsi`")
    print(f"making {path} with {binary.name} run examples/paper-7.2.json …", file=sys.stderr)
    subprocess.run([str(binary), "run", str(ROOT / "examples" / "paper-7.2.json"), "-o", str(path), "-q", "--force"],
                   check=True)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("archive", nargs="?", default="/tmp/x.mcap")
    p.add_argument("--repeat", type=int, default=5)
    args = p.parse_args()
    archive_path = pathlib.Path(args.archive)
    if not archive_path.exists():
        make_archive(archive_path)

    t0 = time.perf_counter()
    import rerun as rr

    from landing_replay import APPLICATION_ID, archive, blueprint, recording

    imports = time.perf_counter() - t0

    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(max(1, args.repeat)):
            out = pathlib.Path(tmp) / f"bench{i}.rrd"
            t0 = time.perf_counter()
            run = archive.read(str(archive_path))
            t1 = time.perf_counter()
            sc = recording.scene([run])
            rec = rr.RecordingStream(APPLICATION_ID, recording_id=f"bench-{i}")
            rec.save(out, default_blueprint=blueprint.single(sc))
            recording.log_run(rec, run, "", sc)
            t2 = time.perf_counter()
            rec.flush()
            rec.disconnect()
            t3 = time.perf_counter()
            runs.append((t3 - t0, t1 - t0, t2 - t1, t3 - t2, out.stat().st_size))
        steps = len(run.steps)
        topics = len(run.topics)

        cli_out = pathlib.Path(tmp) / "cli.rrd"
        t0 = time.perf_counter()
        done = subprocess.run([str(HERE / "replay"), str(archive_path), "--save", str(cli_out)],
                              capture_output=True, text=True, env=dict(os.environ, LANDING_REPLAY_PYTHON=sys.executable))
        whole = time.perf_counter() - t0
        if done.returncode != 0:
            print(done.stderr, file=sys.stderr)
            return 1

    totals = [r[0] for r in runs]
    best = min(runs)
    median = statistics.median(totals)
    size = archive_path.stat().st_size
    print(f"archive   {archive_path}: {size / 1e6:.1f} MB, {steps} archived steps, {topics} per-step topics")
    print(f"replay    in-process, read → .rrd flushed ({best[4] / 1e6:.1f} MB), best of {len(runs)}: "
          f"{best[0]:.3f} s = {steps / best[0]:.0f} steps/s "
          f"(read {best[1]:.3f} s, columns {best[2]:.3f} s, flush {best[3]:.3f} s); "
          f"median {median:.3f} s = {steps / median:.0f} steps/s")
    print(f"command   scripts/replay … --save, Python start-up and imports ({imports:.2f} s here) included: "
          f"{whole:.2f} s = {steps / whole:.0f} steps/s")
    verdict = "met" if steps / median >= TARGET else "NOT met"
    print(f"target    ≥ {TARGET:.0f} steps/s in-process (median): {verdict}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
