#!/usr/bin/env python3
"""Every archived number of the fast water operator against dense.

    .venv/bin/python scripts/compare_operators.py CONFIG.json [CONFIG.json ...] [--keep DIR]

For each case: `landing-fsi run` with `"water.operator"` set to "fast" and
to "dense", each topic's peak (the largest |value| of its floating-point
fields in the dense archive; step numbers, times and counts left out), then
`landing-fsi diff FAST DENSE --tol TOPIC=0:ATOL` with ATOL = --scale × the
topic's peak (default 1e-9, issue #11's bound). Prints, per topic, the
largest difference and its ratio to the peak; exits 0 when every case is
equal within tolerance, 1 when one is not, 2 when a run or a diff fails.
The binary: $LANDING_FSI_BIN or target/release/landing-fsi.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile

from mcap.reader import make_reader

HERE = pathlib.Path(__file__).resolve().parent

#: Fields that count things rather than measure them.
NOT_MEASURED = ("t", "step", "time")


def largest(value, acc: float = 0.0) -> float:
    """The largest |x| over the floats in a decoded JSON value."""
    if isinstance(value, bool) or isinstance(value, int):
        return acc
    if isinstance(value, float):
        return max(acc, abs(value))
    if isinstance(value, list):
        for v in value:
            acc = largest(v, acc)
        return acc
    if isinstance(value, dict):
        for k, v in value.items():
            if k not in NOT_MEASURED:
                acc = largest(v, acc)
    return acc


def topic_peaks(path: pathlib.Path) -> dict[str, float]:
    peaks: dict[str, float] = {}
    with open(path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages():
            try:
                value = json.loads(message.data)
            except ValueError:
                continue
            peaks[channel.topic] = largest(value, peaks.get(channel.topic, 0.0))
    return peaks


def run(binary: str, config: dict, out: pathlib.Path) -> None:
    cfg = out.with_suffix(".json")
    cfg.write_text(json.dumps(config))
    proc = subprocess.run([binary, "run", str(cfg), "-o", str(out), "--force", "-q"],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"compare_operators: {cfg}: landing-fsi run exited {proc.returncode}: "
                         f"{proc.stderr.strip()[-500:]}")


def compare(binary: str, path: pathlib.Path, folder: pathlib.Path, scale: float) -> int:
    config = json.loads(path.read_text())
    archives = {}
    for op in ("fast", "dense"):
        c = json.loads(json.dumps(config))
        c.setdefault("water", {})["operator"] = op
        archives[op] = folder / f"{path.stem}-{op}.mcap"
        run(binary, c, archives[op])
    peaks = topic_peaks(archives["dense"])
    args = [binary, "diff", str(archives["fast"]), str(archives["dense"]), "--json"]
    for topic, peak in sorted(peaks.items()):
        args += ["--tol", f"{topic}=0:{scale * peak:.6e}"]
    proc = subprocess.run(args, capture_output=True, text=True)
    if proc.returncode not in (0, 1):
        raise SystemExit(f"compare_operators: diff exited {proc.returncode}: {proc.stderr.strip()}")
    report = json.loads(proc.stdout)
    print(f"{path}: fast against dense, tolerance {scale:g} × each topic's peak: "
          f"{report['outcome']} (diff exit {proc.returncode})")
    for t in report["topics"]:
        worst = t["max_abs"]["value"] if t["max_abs"] else None
        peak = peaks.get(t["topic"], 0.0)
        if worst is None:
            print(f"  {t['topic']:<16} {t['outcome']}")
            continue
        ratio = worst / peak if peak else float("inf")
        print(f"  {t['topic']:<16} {t['outcome']:<10} largest difference {worst:.2e}, "
              f"topic peak {peak:.4g}, ratio {ratio:.2e}")
    return proc.returncode


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("configs", nargs="+", type=pathlib.Path)
    p.add_argument("--scale", type=float, default=1e-9, help="tolerance per unit of topic peak (default 1e-9)")
    p.add_argument("--keep", type=pathlib.Path, help="write the archives here instead of a temporary folder")
    args = p.parse_args()
    binary = os.environ.get("LANDING_FSI_BIN", str(HERE.parent / "target" / "release" / "landing-fsi"))
    if not pathlib.Path(binary).exists():
        sys.exit(f"compare_operators: {binary} not found: run `cargo build --release --bin landing-fsi`")
    worst = 0
    with tempfile.TemporaryDirectory(prefix="compare-operators-") as tmp:
        folder = args.keep or pathlib.Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        for path in args.configs:
            worst = max(worst, compare(binary, path, folder, args.scale))
    return worst


if __name__ == "__main__":
    sys.exit(main())
