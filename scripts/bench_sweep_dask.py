#!/usr/bin/env python3
"""Dask's overhead on a sweep: scripts/sweep-dask on a LocalCluster against
`landing-fsi sweep -j N` on the same machine, same sweep, wall times.

    .venv/bin/python scripts/bench_sweep_dask.py [--cases 12] [--workers 2] [--end 60] [--rounds 4]

The sweep: --cases variations of the paper's §7.2 case (gear damping spread
over ±50 %), each to t = --end s (60 s, 12000 steps, by default: the length
of a full-scale roll-out, the runs a cluster is for; the paper's 5 s
cases take a quarter of a second each, less than Dask's own start), the free
surface not archived. Both commands run it from scratch into their own
folder, --rounds times each in alternating order (A B, B A, …), each
timed as a whole (Python start, cluster start and close included for
Dask). The same sweep by the same command moved by ±10 % from one run to
the next on the 2-core machine, and over a bench the machine's speed
drifts: the rounds of one bench ran 13.5 s, then 15.4–16.6 s, for the same
`landing-fsi sweep`. So each round's two runs, back to back, give a ratio,
and the target is judged on the median of those ratios (a drift of the
machine between rounds cancels out of it, and one disturbed round does
not move it); the ratio of the best time of each is printed beside it.
The archives and the index must come out identical. CPU time (user +
system of every process started, on Linux) is printed beside the wall
time. Also timed: a LocalCluster of --workers processes started, its
dashboard's first page loaded, and closed, with nothing to do (Dask's
fixed cost, which the overhead is then given without), and the CPU it
uses while idle, as sweep-dask sets it up and with Dask's defaults.
Target: the median round's Dask wall time within 10 % of `landing-fsi
sweep`'s.
"""

from __future__ import annotations

import argparse
import filecmp
import json
import os
import pathlib
import resource
import statistics
import subprocess
import sys
import tempfile
import time

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
TARGET = 0.10  # the overhead bound


def adopt_orphans():
    """On Linux, become the subreaper of everything this process starts: a
    LocalCluster's workers are children of its fork server, which outlives
    the client by a moment, and only processes waited for up the chain
    count in RUSAGE_CHILDREN. Whether it worked."""
    try:
        import ctypes

        return ctypes.CDLL(None, use_errno=True).prctl(36, 1, 0, 0, 0) == 0  # PR_SET_CHILD_SUBREAPER
    except (OSError, AttributeError):
        return False


def reap():
    """Wait for every adopted orphan (the fork server ends when its client has)."""
    while True:
        try:
            os.waitpid(-1, 0)
        except ChildProcessError:
            return


def timed(command: list[str], env=None) -> tuple[float, float]:
    """Wall time and CPU time (user + system, of every process it started:
    the runs, Dask's workers) of a command."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    proc = subprocess.run([str(c) for c in command], capture_output=True, text=True, env=env)
    elapsed = time.perf_counter() - start
    reap()
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        sys.exit(f"bench_sweep_dask: {command[0]} exited {proc.returncode}:\n{proc.stderr[-2000:]}")
    return elapsed, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def cluster_cost(workers: int, defaults: bool, idle: float) -> dict:
    """A LocalCluster as sweep-dask makes it (its own code, `connect`), or
    with Dask's defaults instead of sweep-dask's settings (QUIET, LOCAL):
    seconds to start it, to load its dashboard's first page (which attaches
    the dashboard) and to close it, the CPU-seconds its processes (client,
    scheduler, workers) use for those, and per second while idle for
    `idle` s. In a child Python, as multiprocessing needs an
    importable main."""
    code = (
        "import argparse, json, sys, time\n"
        f"sys.path.insert(0, {str(HERE)!r})\n"
        "import psutil, sweep_dask, urllib.request\n"
        "def cpu():\n"
        "    me = psutil.Process()\n"
        "    return sum(sum(p.cpu_times()[:2]) for p in [me, *me.children(recursive=True)])\n"
        "if __name__ == '__main__':\n"
        f"    if {defaults}:\n"
        "        sweep_dask.QUIET, sweep_dask.LOCAL = {}, {}\n"
        f"    args = argparse.Namespace(scheduler=None, workers={workers}, dashboard='127.0.0.1:0', retries=2)\n"
        "    t = time.perf_counter()\n"
        "    with sweep_dask.connect(args) as client:\n"
        "        start = time.perf_counter() - t\n"
        "        t = time.perf_counter()\n"
        "        urllib.request.urlopen(client.dashboard_link).read()\n"
        "        dashboard = time.perf_counter() - t\n"
        "        c, t = cpu(), time.perf_counter()\n"
        f"        time.sleep({idle})\n"
        "        idle = (cpu() - c) / (time.perf_counter() - t)\n"
        "        t = time.perf_counter()\n"
        "    print(json.dumps({'start': start, 'dashboard': dashboard, 'close': time.perf_counter() - t, 'idle': idle}))\n"
    )
    with tempfile.NamedTemporaryFile("w", suffix=".py", delete=False) as f:
        f.write(code)
    try:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        out = subprocess.run([sys.executable, f.name], capture_output=True, text=True, check=True)
        reap()
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    finally:
        os.unlink(f.name)
    cost = json.loads(out.stdout.strip().splitlines()[-1])
    # Every process's CPU over the child's life (Python's start included) but the idle spell's.
    cost["cpu"] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime) - cost["idle"] * idle
    return cost


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", type=int, default=12)
    p.add_argument("--workers", type=int, default=2, help="Dask workers and landing-fsi sweep -j")
    p.add_argument("--end", type=float, default=60.0,
                   help="each case's end time (s; default 60: 12000 steps, a full-scale roll-out's length)")
    p.add_argument("--rounds", type=int, default=4,
                   help="times each sweep is run, alternating which goes first; the median of the rounds' "
                   "ratios is judged (default 4)")
    p.add_argument("--idle", type=float, default=5.0,
                   help="seconds an idle LocalCluster is watched for its CPU use (default 5)")
    args = p.parse_args()
    if not adopt_orphans():
        print("(not Linux: the CPU times may miss a LocalCluster's worker processes)")
    binary = pathlib.Path(os.environ.get("LANDING_FSI_BIN", ROOT / "target" / "release" / "landing-fsi"))
    if not binary.exists():
        sys.exit(f"bench_sweep_dask: {binary} not found: run `cargo build --release --bin landing-fsi`")
    config = json.loads((ROOT / "examples" / "paper-7.2.json").read_text())
    config["time"]["end"] = args.end
    damping = config["gear"]["damping"]
    cases = [{"name": f"c{k:02}", "set": {"gear.damping": damping * (0.5 + k / max(args.cases - 1, 1))}}
             for k in range(args.cases)]
    with tempfile.TemporaryDirectory(prefix="bench-sweep-dask-") as tmp:
        tmp = pathlib.Path(tmp)
        sweep = tmp / "sweep.json"
        sweep.write_text(json.dumps({"base": config, "cases": cases, "archive": {"no_free_surface": True}}))
        steps = round(args.end / config["time"]["step"])
        print(f"{args.cases} cases of {steps} steps (§7.2 mesh), {args.workers} at once, "
              f"{os.cpu_count()} cores; load average before: {os.getloadavg()[0]:.1f}")
        env = dict(os.environ, LANDING_PYTHON=sys.executable)

        def rust_sweep(k):
            out = tmp / f"rust{k}"
            return timed([binary, "sweep", sweep, "-o", out, "-j", args.workers]), out

        def dask_sweep(k):
            out = tmp / f"dask{k}"
            return timed([HERE / "sweep-dask", sweep, "-o", out, "--workers", args.workers, "--binary", binary,
                          "--dashboard", "127.0.0.1:0"], env=env), out

        # Rounds in the order A B, B A, A B, …: a drift of the machine's
        # speed within a round weighs on both alike, over the rounds.
        rusts, dasks_ = [], []
        for k in range(args.rounds):
            order = (rust_sweep, dask_sweep) if k % 2 == 0 else (dask_sweep, rust_sweep)
            for run in order:
                (timing, out) = run(k)
                (rusts if run is rust_sweep else dasks_).append((timing, out))
        print("round   landing-fsi sweep      sweep-dask        ratio")
        print("        wall s   CPU s       wall s   CPU s     wall")
        ratios = []
        for k, ((r, _), (d, _)) in enumerate(zip(rusts, dasks_)):
            ratios.append(d[0] / r[0])
            print(f"  {k:<4} {r[0]:7.2f} {r[1]:7.2f}     {d[0]:7.2f} {d[1]:7.2f}    {ratios[-1]:6.3f}")
        (rust, rust_dir), (dask, dask_dir) = min(rusts, key=lambda r: r[0][0]), min(dasks_, key=lambda r: r[0][0])
        names = sorted(p.name for p in rust_dir.iterdir())
        same = names == sorted(p.name for p in dask_dir.iterdir()) and all(
            filecmp.cmp(rust_dir / n, dask_dir / n, shallow=False) for n in names)
        ours = cluster_cost(args.workers, defaults=False, idle=args.idle)
        dasks = cluster_cost(args.workers, defaults=True, idle=args.idle)
    (rust, rust_cpu), (dask, dask_cpu) = rust, dask
    median = statistics.median(ratios)
    fixed = ours["start"] + ours["close"]
    print(f"median of the {args.rounds} rounds' ratios dask / landing-fsi: {median:.3f} "
          f"(wall overhead {100 * (median - 1):+.1f} %, target ≤ {100 * TARGET:.0f} %: "
          f"{'met' if median - 1 <= TARGET else 'MISSED'}; rounds {100 * (min(ratios) - 1):+.1f} to "
          f"{100 * (max(ratios) - 1):+.1f} %)")
    print(f"best of {args.rounds}                    wall s     CPU s")
    print(f"landing-fsi sweep -j {args.workers}      {rust:8.2f}  {rust_cpu:8.2f}")
    print(f"sweep-dask --workers {args.workers}      {dask:8.2f}  {dask_cpu:8.2f}")
    print(f"ratio of the best times     {dask / rust:8.3f}  {dask_cpu / rust_cpu:8.3f}  "
          f"(wall overhead {100 * (dask / rust - 1):+.1f} %)")
    print(f"of which the LocalCluster's start + close {fixed:.2f} s (Dask's fixed cost): the rest "
          f"{dask - rust - fixed:+.2f} s ({100 * (dask - rust - fixed) / rust:+.1f} %); the fixed cost is "
          f"≤ {100 * TARGET:.0f} % of sweeps from {fixed / TARGET:.0f} s")
    print(f"LocalCluster of {args.workers} workers              start s  dashboard s  close s  their CPU-s  idle CPU-s/s")
    for name, c in (("sweep-dask's (forkserver, quiet)", ours), ("Dask's defaults (spawn)", dasks)):
        print(f"  {name:32} {c['start']:7.2f}  {c['dashboard']:11.2f}  {c['close']:7.2f}  {c['cpu']:11.2f}  {c['idle']:12.3f}")
    print("  (dashboard: its first page load, which attaches it; a sweep nobody watches does not pay it)")
    print(f"archives and index identical: {'yes' if same else 'NO'}; "
          f"load average after: {os.getloadavg()[0]:.1f}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
