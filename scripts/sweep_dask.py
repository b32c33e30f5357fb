#!/usr/bin/env python3
"""A landing-fsi sweep on a Dask cluster: `scripts/sweep-dask SWEEP.json -o DIR`.

The same sweep file, the same per-case archives and the same DIR/index.json
and DIR/index.csv as `landing-fsi sweep`, written by the same code: the
binary expands the sweep (`landing-fsi sweep --plan`: each case's resolved
configuration, archive name and configuration hash, and whether DIR already
holds it complete) and writes the index (`landing-fsi sweep --index-from`,
from the archives in DIR and the records of this run). This script only
schedules: each case is one Dask task that runs `landing-fsi run` on a
worker, into a temporary name in DIR renamed when the run is complete.

DIR must be reachable under the same path by the client and every worker (a
local folder for a LocalCluster, a shared filesystem on a cluster).

Failures:
- a case whose run fails (its configuration refused, the run diverged) is
  recorded with its error, as `landing-fsi sweep` records it; the rest go on;
- a case lost with its worker (the process died, the node went away) is run
  again elsewhere: Dask's scheduler retries it on up to --retries more
  workers (`allowed_failures`) before recording it as failed; a task that
  raises (the binary killed by a signal, DIR not writable) is retried
  --retries times (Dask's task `retries`);
- a re-run skips every case whose archive is complete for the same
  configuration hash.

Exit codes: 0 every case completed or skipped, 1 some case failed, 2 bad
input (sweep file, binary, unreachable scheduler), 130 interrupted.
"""

from __future__ import annotations

import argparse
import contextlib
import glob
import json
import logging
import multiprocessing
import os
import pathlib
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import uuid

EXIT_INPUT = 2
EXIT_INTERRUPTED = 130
#: `landing-fsi run` exit codes after which its archive is whole: completed, diverged.
WHOLE_ARCHIVE = (0, 3)


class Failure(Exception):
    """The one line printed; exit 1."""

    code = 1


class InputError(Failure):
    """Bad input: the one line printed; exit 2."""

    code = EXIT_INPUT


class CaseLost(Exception):
    """The case's run was killed from outside: worth another attempt."""


# --------------------------------------------------------------------------
# On the worker


def die_with_parent():
    """For subprocess's preexec_fn, on Linux: the run gets SIGKILL when the
    worker that started it dies, so a killed worker leaves no orphan run
    writing on (its .part is removed by the client at the end of the sweep).
    The C function is looked up here, before the fork."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        import ctypes

        prctl = ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None
    return lambda: prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


def part_prefix(archive: str) -> str:
    """Temporary names of a case's archive in DIR start so (hidden, not *.mcap)."""
    return f".{archive}."


def run_environment() -> dict[str, str]:
    """The environment of a case's run: this worker's, less what Dask's
    nanny set for the worker's own Python before starting it
    (`distributed.nanny.pre-spawn-environ`, where the value is still the
    one it set). Above all MALLOC_TRIM_THRESHOLD_=65536, which has glibc
    hand memory back to the system at each free of more than 64 KiB: a
    60 s §7.2 run then took 6× the page faults (24 800 against 4 000), its
    read-back for the index 9× (44 800 against 4 800) and 15–20 % more
    time; a Dask sweep of such cases on 2 cores used 1.075–1.168× the CPU
    time of `landing-fsi sweep`, and 1.023–1.031× without it (best runs of
    four bench runs before and three after, scripts/bench_sweep_dask.py). The BLAS and
    OpenMP thread counts it sets do not concern the binary; they go too.
    A LocalCluster's nannies set them in the client's own environment as
    well (at each worker's start), so the client's calls of the binary
    take this too; before Dask is imported there is nothing to take out."""
    env = dict(os.environ)
    dask = sys.modules.get("dask")
    if dask is None:
        return env
    for name, value in (dask.config.get("distributed.nanny.pre-spawn-environ", None) or {}).items():
        if value is not None and env.get(name) == str(value):
            del env[name]
    return env


def run_case(binary: str, run_args: list[str], case: dict, out_dir: str, threads: int | None) -> dict:
    """Run one planned case with the binary on this worker; its record for
    `landing-fsi sweep --index-from`. Raises CaseLost when the run was killed."""
    exe = shutil.which(binary)
    if exe is None:
        return {"status": "failed", "error": f"{binary}: not found on {socket.gethostname()}"}
    out = pathlib.Path(out_dir)
    final = out / case["archive"]
    part = out / f"{part_prefix(case['archive'])}{socket.gethostname()}-{os.getpid()}-{uuid.uuid4().hex[:8]}.part"
    with tempfile.TemporaryDirectory(prefix="sweep-dask-") as local:
        config = pathlib.Path(local) / "config.json"
        config.write_text(json.dumps(case["config"]))
        command = [exe, "run", str(config), "-o", str(part), "-q", *run_args]
        if threads is not None:
            command += ["--threads", str(threads)]
        env = run_environment()
        try:
            proc = subprocess.run(command, capture_output=True, text=True, env=env, preexec_fn=die_with_parent())
        except BaseException:
            part.unlink(missing_ok=True)
            raise
    lines = [line.removeprefix("error: ") for line in proc.stderr.splitlines() if line.strip()]
    message = "; ".join(lines) or f"exit {proc.returncode}"
    if proc.returncode in WHOLE_ARCHIVE:
        os.replace(part, final)  # atomic within DIR: never a half archive under the final name
        # How the run ended is read back from the archive by the index.
        record = {"status": "completed", "shown": "completed" if proc.returncode == 0 else f"failed: {message}"}
        if proc.returncode == 0:
            # The index's read-back of this archive (peaks, spectra), made here
            # while other cases run rather than for every case at the end; the
            # index falls back to reading the archive if this fails.
            head = subprocess.run([exe, "sweep", "--headline", str(final)], capture_output=True,
                                  text=True, env=env, preexec_fn=die_with_parent())
            if head.returncode == 0:
                try:
                    record["headline"] = json.loads(head.stdout)
                except ValueError:
                    pass
        return record
    part.unlink(missing_ok=True)
    if proc.returncode < 0 or proc.returncode == EXIT_INTERRUPTED:
        how = f"signal {-proc.returncode}" if proc.returncode < 0 else "SIGINT"
        raise CaseLost(f"landing-fsi run was killed ({how}) on {socket.gethostname()}")
    return {"status": "failed", "error": message}


# --------------------------------------------------------------------------
# On the client


def parse_args(argv):
    p = argparse.ArgumentParser(
        prog="sweep-dask",
        description="Run a landing-fsi sweep on a Dask cluster: the same archives and index as `landing-fsi sweep`.",
        epilog="DIR must be reachable under the same path by every worker. Examples:\n"
        "  scripts/sweep-dask examples/sweep-gear-damping.json -o sweeps/damping --workers 4\n"
        "  scripts/sweep-dask big.json -o /shared/big --scheduler tcp://127.0.0.1:8786",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("sweep", type=pathlib.Path, help="the sweep file (as for `landing-fsi sweep`)")
    p.add_argument("-o", "--output", type=pathlib.Path, metavar="DIR",
                   help="output folder (default: the sweep file's name without .json)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="an existing Dask scheduler (default: a LocalCluster on this machine)")
    p.add_argument("--timeout", type=float, metavar="SECONDS", default=10.0,
                   help="how long to try reaching --scheduler (default 10)")
    p.add_argument("--workers", type=int, metavar="N", default=None,
                   help="LocalCluster worker processes (default: the number of cores)")
    p.add_argument("--binary", metavar="PATH", default=None,
                   help="the landing-fsi binary, on the client and every worker (default: landing-fsi on PATH)")
    p.add_argument("--retries", type=int, metavar="K", default=2,
                   help="further attempts of a case lost with its worker or killed (default 2)")
    p.add_argument("--threads", type=int, metavar="T", default=None,
                   help="solver threads of each case's run (default on a LocalCluster: the cores over "
                   "--workers, as `landing-fsi sweep -j N` shares them; on --scheduler: the binary's, "
                   "every core of the worker's machine); results do not depend on it")
    p.add_argument("--dashboard", metavar="HOST:PORT", default="127.0.0.1:8787",
                   help="LocalCluster dashboard address (default 127.0.0.1:8787; port 0: any free port); "
                   "its pages are loaded on the first visit")
    args = p.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        p.error("--workers: must be at least 1")
    if args.retries < 0:
        p.error("--retries: must be at least 0")
    if args.threads is not None and args.threads < 1:
        p.error("--threads: must be at least 1")
    if args.scheduler and args.workers is not None:
        p.error("--workers: only for a LocalCluster (without --scheduler)")
    return args


def local_threads(workers: int, cores: int) -> int:
    """Each case's solver threads on a LocalCluster of `workers` processes:
    the cores shared out, as `landing-fsi sweep -j N` shares one pool of
    them. N processes each running a case with every core's threads
    oversubscribe the machine N-fold (a pair of 60 s §7.2 runs at once on 2
    cores: 2.58 s with 2 threads each, 2.25 s with 1)."""
    return max(1, cores // max(workers, 1))


def client_binary(binary: str | None) -> str:
    name = binary or "landing-fsi"
    exe = shutil.which(name)
    if exe is None:
        built = pathlib.Path(__file__).resolve().parent.parent / "target" / "release" / "landing-fsi"
        hint = f", e.g. --binary {built}" if binary is None and built.is_file() else ""
        raise InputError(f"{name}: not found or not executable (give --binary PATH{hint}, "
                         "or put landing-fsi on PATH: cargo install --path .)")
    return exe


def landing_fsi(exe: str, *args) -> subprocess.CompletedProcess:
    return subprocess.run([exe, *map(str, args)], capture_output=True, text=True, env=run_environment())


def sweep_plan(exe: str, sweep: pathlib.Path, out: pathlib.Path) -> dict:
    proc = landing_fsi(exe, "sweep", sweep, "-o", out, "--plan")
    if proc.returncode != 0:
        raise InputError(proc.stderr.strip().removeprefix("error: ") or f"landing-fsi sweep --plan: exit {proc.returncode}")
    try:
        plan = json.loads(proc.stdout)
        plan["run_args"], plan["cases"]  # noqa: B018 - what a plan holds
    except (ValueError, TypeError, KeyError):
        raise InputError(f"{exe}: not a landing-fsi binary (`sweep --plan` gave no plan)") from None
    return plan


#: Dask's housekeeping, slowed down for tasks that each wait minutes on a
#: subprocess: the statistical profiler (it samples every thread every
#: 10 ms), the event-loop tick (20 ms), the system monitor and work
#: stealing (the client hands out no more cases than there are task
#: threads: there is nothing to steal). (A LocalCluster's memory monitors
#: are off altogether: `memory_limit=0` in `_connect`.)
#: An idle 2-worker LocalCluster uses 0.09–0.13 CPU-second per second with
#: Dask's defaults, 0.014–0.024 with these and LOCAL (scripts/bench_sweep_dask.py).
QUIET = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "500ms",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.scheduler.work-stealing": False,
}


#: A LocalCluster's worker processes forked from one server process that
#: has imported Dask once, rather than each started afresh and importing it
#: again (Dask's default, spawn). With QUIET, a 2-worker cluster on a shared
#: 2-core machine closed in 0.03–0.07 s against 0.4–0.9 s and took 1.8–2.1
#: CPU-s to start and close against 2.4–2.7; its start took about as long
#: (2.0–3.7 s against 1.6–3.8 s, with the machine's load) (scripts/bench_sweep_dask.py).
LOCAL = {"distributed.worker.multiprocessing-method": "forkserver"} \
    if "forkserver" in multiprocessing.get_all_start_methods() else {}


def start_fork_server():
    """Start the fork server a LocalCluster's workers come from now, so that
    its import of Dask runs on another core while this process imports Dask
    and starts the scheduler and its dashboard (it would otherwise start
    only when the first worker is wanted, after both). Started just after
    the client's import of Dask, in three paired timings on the 2-core
    machine, the cluster was up 0.98–1.15 s from the client's start against
    1.31–1.77 s; started before that import, as here, it overlaps the
    import too. Dask's own preload list is set later and is moot once the
    server runs. The server, and so every worker it forks, ignores Ctrl-C,
    as _connect wants of the workers."""
    if not LOCAL:
        return
    import multiprocessing.forkserver

    multiprocessing.get_context("forkserver").set_forkserver_preload(["distributed"])
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        multiprocessing.forkserver.ensure_running()
    finally:
        signal.signal(signal.SIGINT, previous)


@contextlib.contextmanager
def connect(args):
    """A Client on the given scheduler, or on a LocalCluster of --workers processes."""
    if not args.scheduler:
        start_fork_server()
    try:
        import dask
        import distributed  # noqa: F401
    except ImportError as e:
        raise InputError(f"{e.name or 'dask'} is not installed for {sys.executable}: "
                         "pip install -r scripts/requirements.txt (scripts/test does it in .venv)") from None

    with dask.config.set({**QUIET, **({} if args.scheduler else LOCAL)}):
        with _connect(args) as client:
            yield client


@contextlib.contextmanager
def _connect(args):
    from distributed import Client, LocalCluster

    # The library's own log lines would repeat what the one-line errors say.
    logging.getLogger("distributed").setLevel(logging.ERROR)
    if args.scheduler:
        try:
            client = Client(args.scheduler, timeout=f"{args.timeout}s")
        except (OSError, TimeoutError, ValueError) as e:
            reason = str(e).splitlines()[0] if str(e) else type(e).__name__
            raise InputError(f"cannot reach the Dask scheduler at {args.scheduler}: {reason}") from None
        with client:
            yield client
        return
    workers = args.workers
    # The worker processes ignore Ctrl-C (they inherit this): the client
    # stops the sweep and closes the cluster, which ends them and their runs.
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,  # one case at a time per worker process
            # No memory limit, so no monitor of it in the nannies and
            # workers: a worker holds only case records; the runs' memory is
            # their own processes', which a worker's limit would not count.
            memory_limit=0,
            processes=True,
            host="127.0.0.1",  # scheduler, nanny and workers on loopback only
            dashboard_address=args.dashboard,
            scheduler_kwargs={
                # A case lost with its worker is tried on up to --retries more workers.
                "allowed_failures": args.retries,
                # Its HTTP server listens from the start; the dashboard's
                # pages are attached when first asked for (lazy_dashboard).
                "dashboard": False,
            },
            # Failed attempts are retried and failed cases recorded in the index.
            silence_logs=logging.CRITICAL,
        )
    except Exception as e:  # noqa: BLE001 - whatever stops the cluster, one line
        raise Failure(f"cannot start a LocalCluster of {workers} workers: {e}") from None
    finally:
        signal.signal(signal.SIGINT, previous)
    with cluster, Client(cluster) as client:
        if args.dashboard:
            client.run_on_scheduler(lazy_dashboard)
        yield client


def lazy_dashboard(dask_scheduler):
    """On a LocalCluster's scheduler, started without Dask's dashboard but
    with its HTTP server: attach the dashboard on the first request for a
    page the server does not have (/status, /, …), then send the browser
    there again. Attached at the start, its import (Bokeh) held back the
    first cases: a LocalCluster of 2 workers was up in 0.96–1.08 s with it
    against 0.61–0.71 s without (three paired starts on the 2-core
    machine); attached once the first cases ran, it took its CPU from them.
    Here it is paid by whoever opens the dashboard, once, in the first page
    load (0.7–0.9 s, scripts/bench_sweep_dask.py). Runs on the
    scheduler's event loop (`Client.run_on_scheduler`), as does the
    handler, which attaches the pages as the Scheduler does when started
    with them."""
    import importlib.util

    from tornado import web

    server = dask_scheduler.http_application  # tries its own routes, then each application's

    class Attach(web.RequestHandler):
        def get(self, _path):
            if waiting in server.applications:
                if importlib.util.find_spec("bokeh") is None:
                    raise web.HTTPError(503, reason="the dashboard needs bokeh: pip install -r scripts/requirements.txt")
                import distributed.dashboard.scheduler as dashboard

                server.applications.remove(waiting)
                # The prefix the Scheduler gives it by default (LocalCluster sets none).
                dashboard.connect(server, dask_scheduler.http_server, dask_scheduler, prefix="/")
            self.redirect(self.request.uri)  # now served by the dashboard, or its 404

        head = get

    waiting = web.Application([(r"/(.*)", Attach)])
    server.add_application(waiting)


def run(args) -> int:
    exe = client_binary(args.binary)
    if not args.scheduler:
        args.workers = args.workers or os.cpu_count() or 1
        if args.threads is None:
            args.threads = local_threads(args.workers, os.cpu_count() or 1)
    sweep = args.sweep.resolve()
    # Absolute: the workers resolve DIR as the client does.
    out = (args.output or args.sweep.with_suffix("")).resolve()
    plan = sweep_plan(exe, sweep, out)
    records: dict[str, dict] = {}
    todo = []
    for case in plan["cases"]:
        if case["error"] is not None:
            continue  # refused: the index says why
        if case["complete"]:
            records[case["case"]] = {"status": "skipped"}
        else:
            todo.append(case)
    summary = (f"{len(plan['cases'])} cases: {len(todo)} to run, {len(records)} complete already, "
               f"{len(plan['cases']) - len(todo) - len(records)} refused")
    interrupted = False
    if todo:
        try:
            with connect(args) as client:
                say(summary)
                out.mkdir(parents=True, exist_ok=True)
                interrupted = schedule(client, args, plan["run_args"], todo, out, records)
        finally:
            remove_parts(out, plan["cases"])  # the cluster is closed: nothing writes them now
        if interrupted:
            # A case may have ended between the stop and the cluster's close
            # without the client hearing of it: its archive tells.
            for case in sweep_plan(exe, sweep, out)["cases"]:
                if case["case"] not in records and case["complete"]:
                    records[case["case"]] = {"status": "completed"}
    else:
        say(summary)
    code = write_index(exe, sweep, out, records)
    return EXIT_INTERRUPTED if interrupted else code


#: How often the client looks for workers that joined while cases wait and
#: redraws the progress bar's time.
POLL_SECONDS = 1.0


def schedule(client, args, run_args, todo, out, records) -> bool:
    """Run `todo` on the cluster; fill `records`; whether it was interrupted.

    The cases are handed to the scheduler no faster than the cluster's task
    threads take them (one per thread; workers may join or leave): a worker
    holds no case beyond the ones it runs. So a case waiting its turn is not
    charged with the loss of a worker it never ran on (Dask counts every
    case a dead worker held against its `allowed_failures`), and the last
    cases go to whichever workers are free first rather than to the queue
    of a busy one (the scheduler assigns up front what it does not queue)."""
    from distributed import wait

    # A path (not a name looked up on PATH) is made absolute: workers need not share our cwd.
    worker_binary = str(pathlib.Path(args.binary).resolve()) if args.binary and os.sep in args.binary \
        else args.binary or "landing-fsi"
    if __name__ != "__main__":
        # Imported (scripts/sweep_dask_slurm.py, a user's script): the task
        # refers to this module by name, so the scheduler and every worker,
        # also those that join later, get it (a script's __main__ is sent by
        # value instead). Under a fixed name: a re-run replaces it.
        from distributed.diagnostics.plugin import SchedulerUploadFile, UploadFile

        for plugin in (SchedulerUploadFile(__file__), UploadFile(__file__)):
            client.register_plugin(plugin, name="landing-fsi-sweep-dask")
    info = client.scheduler_info()
    say(f"scheduler {info.get('address', '?')}, {len(info.get('workers', {}))} workers")
    say(f"dashboard {client.dashboard_link}")
    if not info.get("workers"):
        say("no workers yet: the cases wait for workers to join the scheduler")
    waiting = list(reversed(todo))  # pop() takes the cases in the sweep's order
    running: dict = {}  # future → case name

    threads, counted = 0, 0.0  # the cluster's task threads, and when they were counted

    def top_up():
        """Hand out cases to the threads free. The threads are counted again
        (a call to the scheduler) at most every POLL_SECONDS: a case's end
        frees its thread, and the next case goes out at once, before the
        ended one's record is fetched (each call to the scheduler or a worker
        between the two held the worker idle: 20–40 ms a case before)."""
        nonlocal threads, counted
        if time.monotonic() - counted >= POLL_SECONDS:
            threads, counted = sum(client.nthreads().values()), time.monotonic()
        while waiting and len(running) < max(threads, 1):
            case = waiting.pop()
            future = client.submit(
                run_case, worker_binary, run_args, case, str(out), args.threads,
                key=f"landing-fsi-case-{uuid.uuid4().hex[:8]}-{case['case']}",
                retries=args.retries, pure=False,
            )
            running[future] = case["case"]

    bar = ProgressBar(len(todo))
    try:
        while waiting or running:
            if waiting:
                top_up()
            try:
                done, _ = wait(list(running), timeout=POLL_SECONDS, return_when="FIRST_COMPLETED")
            except TimeoutError:
                bar.draw()  # the time goes on on a terminal
                continue  # no case ended: look for workers that joined
            ended = [(future, running.pop(future)) for future in done]
            if waiting:
                top_up()
            for future, name in ended:
                records[name] = record = record_of(future)
                bar.done(name, record.pop("shown", None)
                         or record["status"] + (f": {record['error']}" if record.get("error") else ""))
    except KeyboardInterrupt:
        client.cancel(list(running))
        for future, name in running.items():
            if future.status == "finished":
                records[name] = record_of(future)
                records[name].pop("shown", None)
        bar.close()
        say(f"interrupted: {len(records)} cases done, the rest are not run")
        return True
    bar.close()
    return False


def record_of(future) -> dict:
    """The case record of a finished task (see `landing-fsi sweep --index-from`)."""
    from distributed import KilledWorker

    if future.status == "finished":
        return future.result()
    if future.status == "cancelled":
        return {"status": "failed", "error": "cancelled"}
    e = future.exception()
    if isinstance(e, KilledWorker):
        error = f"lost with its worker on {e.allowed_failures + 1} attempts (last on {e.last_worker.address})"
    else:
        error = f"{type(e).__name__}: {e}"
    return {"status": "failed", "error": error}


class ProgressBar:
    """Cases done out of all, on stderr: one bar redrawn on a terminal, else
    a line per case (for logs)."""

    def __init__(self, total: int, width: int = 40):
        self.total, self.count, self.failed, self.width = total, 0, 0, width
        self.start = time.monotonic()
        self.tty = sys.stderr.isatty()
        self.draw()

    def done(self, name: str, shown: str):
        self.count += 1
        self.failed += shown.startswith("failed")
        if not self.tty:
            print(f"[{self.count}/{self.total}] {name}: {shown}", file=sys.stderr, flush=True)
        self.draw()

    def draw(self):
        if not self.tty:
            return
        filled = self.width * self.count // max(self.total, 1)
        failed = f", {self.failed} failed" if self.failed else ""
        sys.stderr.write(f"\r[{'#' * filled}{' ' * (self.width - filled)}] {self.count}/{self.total} cases"
                         f"{failed} | {time.monotonic() - self.start:.1f} s")
        sys.stderr.flush()

    def close(self):
        if self.tty:
            sys.stderr.write("\n")
            sys.stderr.flush()


def remove_parts(out: pathlib.Path, cases):
    """Temporary archives left by runs killed with their worker."""
    for case in cases:
        for part in out.glob(glob.escape(part_prefix(case["archive"])) + "*.part"):
            part.unlink(missing_ok=True)


def write_index(exe, sweep, out, records) -> int:
    with tempfile.NamedTemporaryFile("w", suffix=".json", prefix="sweep-dask-records-", delete=False) as f:
        json.dump(records, f)
    try:
        proc = landing_fsi(exe, "sweep", sweep, "-o", out, "--index-from", f.name)
    finally:
        os.unlink(f.name)
    sys.stdout.write(proc.stdout)
    if proc.returncode not in (0, 1):
        raise InputError(proc.stderr.strip().removeprefix("error: "))
    return proc.returncode


def say(msg: str):
    print(f"sweep-dask: {msg}", file=sys.stderr, flush=True)


def main(argv=None) -> int:
    args = parse_args(argv)
    try:
        return run(args)
    except Failure as e:
        print(f"sweep-dask: error: {e}", file=sys.stderr)
        return e.code
    except KeyboardInterrupt:
        print("sweep-dask: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def exit_now(code: int):
    """End the process without the interpreter's teardown of every module
    Dask imported: 0.35–0.45 s after the index was written, in
    which nothing is left to do (the cluster is closed, its processes
    ended, every file closed) but which the user waits for. Output is
    flushed first; only for the command, not when imported."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    exit_now(main())
