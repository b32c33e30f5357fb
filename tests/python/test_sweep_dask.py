"""scripts/sweep-dask: a sweep on a Dask cluster gives what `landing-fsi sweep`
gives (archives byte for byte, the same index), survives a worker killed in
the middle of a case, records failing cases, re-runs skip, and an unreachable
scheduler is a one-line error. Every address is on 127.0.0.1."""

import json
import os
import pathlib
import re
import shlex
import signal
import socket
import subprocess
import sys
import threading
import time

import psutil
import pytest

from conftest import ROOT, stop_group

SWEEP_DASK = ROOT / "scripts" / "sweep-dask"
DASK = pathlib.Path(sys.executable).parent / "dask"


def sweep_dask(*args, timeout=180):
    env = dict(os.environ, LANDING_PYTHON=sys.executable)
    return subprocess.run([str(SWEEP_DASK), *map(str, args)], capture_output=True, text=True, env=env,
                          timeout=timeout)


def sigint_as_in_a_terminal():
    """In the child before exec: SIGINT at its default, as a terminal's
    foreground job has it. A suite started in the background of a
    non-interactive shell inherits SIGINT ignored (POSIX), an ignored
    signal stays ignored across exec, and Python then installs no
    KeyboardInterrupt: the sweep would rightly not hear the Ctrl-C."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def base_config(end=0.25, free_surface=100):
    config = json.loads((ROOT / "examples" / "paper-7.2.json").read_text())
    config["water"]["free_surface_elements_per_side"] = free_surface
    config["time"]["end"] = end
    return config


def write_sweep(path, base, cases, grid=None):
    spec = {"base": base, "cases": cases, "archive": {"no_free_surface": True}}
    if grid:
        spec["grid"] = grid
    path.write_text(json.dumps(spec))
    return path


def snapshot(folder):
    """Every file of a folder (hidden ones too): name → bytes."""
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def index(folder):
    return {e["case"]: e for e in json.loads((folder / "index.json").read_text())}


def case_lines(stdout):
    """The per-case lines both tools print (the index line names its folder)."""
    return [line for line in stdout.splitlines() if not line.startswith("index: ")]


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


#: Four cases that run, one refused by the configuration's rules, one that
#: diverges at its first step: 6 cases of 50 steps.
SIX = [
    {"name": "base"},
    {"name": "stiff", "set": {"floating_beam.bending_stiffness": 4000.0}},
    {"name": "sunk", "set": {"floating_beam.draft": -0.05}},
    {"name": "blowup", "set": {"gear.damping": 1e308}},
]
GRID = {"gear.damping": [5000.0, 10000.0]}


@pytest.fixture(scope="module")
def existing_scheduler(tmp_path_factory):
    """`dask scheduler` and one `dask worker` on 127.0.0.1, as a user's cluster."""
    tmp = tmp_path_factory.mktemp("scheduler")
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    common = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=tmp)
    scheduler = subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                  "--dashboard-address", "127.0.0.1:0"], **common)
    worker = subprocess.Popen([str(DASK), "worker", address, "--host", "127.0.0.1", "--nworkers", "1",
                               "--nthreads", "1", "--no-dashboard", "--no-nanny"], **common)
    yield address
    for p in (worker, scheduler):
        p.terminate()
    for p in (worker, scheduler):
        try:
            p.wait(timeout=5)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


@pytest.fixture(scope="module")
def six(binary, tmp_path_factory, existing_scheduler):
    """The 6-case sweep by `landing-fsi sweep -j 2` and by sweep-dask on a
    LocalCluster of 2 workers; then both again into the same folders (the
    second sweep-dask on an existing scheduler)."""
    tmp = tmp_path_factory.mktemp("six")
    sweep = write_sweep(tmp / "six.json", base_config(), SIX, GRID)
    rust, dask = tmp / "rust", tmp / "dask"
    runs = {"rust": subprocess.run([binary, "sweep", sweep, "-o", rust, "-j", "2"], capture_output=True, text=True),
            "dask": sweep_dask(sweep, "-o", dask, "--workers", 2, "--binary", binary, "--dashboard", "127.0.0.1:0")}
    first = {"rust": snapshot(rust), "dask": snapshot(dask), "index": index(dask)}
    mtimes = {p.name: p.stat().st_mtime_ns for p in dask.iterdir()}
    again = {"rust": subprocess.run([binary, "sweep", sweep, "-o", rust, "-j", "2"], capture_output=True, text=True),
             "dask": sweep_dask(sweep, "-o", dask, "--scheduler", existing_scheduler, "--binary", binary)}
    second = {"rust": snapshot(rust), "dask": snapshot(dask), "index": index(dask)}
    return dict(dir=dask, runs=runs, first=first, again=again, second=second, mtimes=mtimes)


def test_local_cluster_gives_the_archives_and_index_of_landing_fsi_sweep(six):
    rust, dask = six["runs"]["rust"], six["runs"]["dask"]
    assert rust.returncode == 1, rust.stderr  # a case failed
    assert dask.returncode == rust.returncode, dask.stderr
    assert case_lines(dask.stdout) == case_lines(rust.stdout)
    a, b = six["first"]["dask"], six["first"]["rust"]
    assert sorted(a) == sorted(b) == sorted(["base.mcap", "stiff.mcap", "blowup.mcap", "damping=5000.0.mcap",
                                             "damping=10000.0.mcap", "index.json", "index.csv"])
    for name in a:
        assert a[name] == b[name], f"{name} differs from landing-fsi sweep's"
    # What the user is shown: the cluster, its dashboard, progress (a line
    # per case when stderr is not a terminal).
    assert "6 cases: 5 to run, 0 complete already, 1 refused" in dask.stderr
    assert "2 workers" in dask.stderr and "scheduler tcp://127.0.0.1:" in dask.stderr
    assert "dashboard http://127.0.0.1:" in dask.stderr
    assert "[5/5] " in dask.stderr and "blowup: failed: the run diverged at step 1" in dask.stderr


def test_a_failing_case_is_recorded_and_the_others_finish(six):
    ix = six["first"]["index"]
    assert ix["sunk"]["status"] == "failed"
    assert "floating_beam.draft = -0.05" in ix["sunk"]["error"]
    assert ix["blowup"]["status"] == "failed"
    assert ix["blowup"]["error"].startswith("diverged at step 1 (t = ")
    assert ix["blowup"]["peaks"] == {}
    for name in ("base", "stiff", "damping=5000.0", "damping=10000.0"):
        assert ix[name]["status"] == "completed" and ix[name]["error"] is None
        assert len(ix[name]["peaks"]) == 8
        assert ix[name]["config_sha256"]


def test_a_rerun_skips_every_completed_case(six):
    rust, dask = six["again"]["rust"], six["again"]["dask"]
    assert dask.returncode == rust.returncode == 1, dask.stderr
    assert "4 complete already" in dask.stderr
    ix = six["second"]["index"]
    for name in ("base", "stiff", "damping=5000.0", "damping=10000.0"):
        assert ix[name]["status"] == "skipped"
        assert ix[name]["peaks"] == six["first"]["index"][name]["peaks"], "skipped cases report the same"
        assert (six["dir"] / f"{name}.mcap").stat().st_mtime_ns == six["mtimes"][f"{name}.mcap"], "not rewritten"
    # The diverged case is tried again, as landing-fsi sweep tries it.
    assert ix["blowup"]["status"] == "failed"
    assert six["second"]["dask"] == six["second"]["rust"], "the same files as landing-fsi sweep's re-run"


class Lines:
    """What a process writes to a pipe, line by line as it comes (read on a thread)."""

    def __init__(self, pipe):
        self.lines, self.ended = [], False
        self._cond = threading.Condition()
        self._thread = threading.Thread(target=self._read, args=(pipe,), daemon=True)
        self._thread.start()

    def _read(self, pipe):
        for line in pipe:
            with self._cond:
                self.lines.append(line)
                self._cond.notify_all()
        with self._cond:
            self.ended = True
            self._cond.notify_all()

    def first(self, match, timeout=300):
        """The first line `match` accepts, once it is written; None if the
        pipe closed first (or after `timeout` s: a bound for a process that
        hangs, not a pace it must keep)."""
        with self._cond:
            self._cond.wait_for(lambda: self.ended or any(map(match, self.lines)), timeout)
            return next(filter(match, self.lines), None)

    def text(self):
        """Every line so far (all of them once the pipe has closed)."""
        with self._cond:
            return "".join(self.lines)

    def close(self):
        """All of it: waits for the pipe to close."""
        self._thread.join()
        return self.text()


def wait_for(condition, proc, what, timeout=300):
    """Wait until `condition()` holds, which the process `proc` is sure to
    bring about while it runs; fails if `proc` ends first (or after
    `timeout` s: a bound for a process that hangs, not a pace it must keep)."""
    deadline = time.monotonic() + timeout
    while not condition():
        assert proc.poll() is None, f"{what}: the sweep ended first (exit {proc.returncode})"
        assert time.monotonic() < deadline, f"{what}: not within {timeout} s"
        time.sleep(0.02)


def long_config(path):
    """A configuration no sweep ends while a test waits: 400 000 steps (the
    aircraft parked on the beam), on the free surface of `base_config(free_surface=600)`."""
    config = base_config(end=2000.0, free_surface=600)
    config["touchdown"].update(vx=0.0, ax=0.0)
    path.write_text(json.dumps(config))
    return path


def start_and_kill_a_worker(binary, sweep, out, tmp, *options):
    """sweep-dask on a LocalCluster of 2 workers; SIGKILL to the worker
    process of the first case's first run once that run has begun its
    archive. The sweep's (returncode, stdout, stderr) and the archive name
    of the case that was running.

    The sweep calls the binary through a wrapper that gives that one run
    (the first `run` call) a configuration it cannot finish first
    (`long_config`): the worker is killed in the middle of a case however
    fast or loaded the machine, rather than if a poll happens to catch a
    short case running. Its retry, and every other call, runs as asked."""
    held = tmp / "held"
    wrapper = tmp / "landing-fsi"
    q = shlex.quote
    wrapper.write_text(
        "#!/bin/sh\n"
        "# The first `run` (landing-fsi run CONFIG -o PART ...): the long configuration instead.\n"
        f'if [ "$1" = run ] && [ "$3" = -o ] && mkdir {q(str(held))} 2>/dev/null; then\n'
        f'  echo "$4" > {q(str(held / "part.tmp"))} && mv {q(str(held / "part.tmp"))} {q(str(held / "part"))}\n'
        "  shift 2\n"
        f'  exec {q(str(binary))} run {q(str(long_config(tmp / "long.json")))} "$@"\n'
        "fi\n"
        f'exec {q(str(binary))} "$@"\n')
    wrapper.chmod(0o755)
    env = dict(os.environ, LANDING_PYTHON=sys.executable)
    proc = subprocess.Popen([str(SWEEP_DASK), sweep, "-o", out, "--workers", "2", "--binary", wrapper,
                             "--dashboard", "127.0.0.1:0", "--threads", "1", *map(str, options)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            start_new_session=True)
    try:
        err = Lines(proc.stderr)
        wait_for(lambda: (held / "part").exists(), proc, "the first run's start")
        part = (held / "part").read_text().strip()
        wait_for(lambda: pathlib.Path(part).exists(), proc, f"the held run's {part}")
        run = next(p for p in psutil.process_iter(["cmdline"]) if part in (p.info["cmdline"] or []))
        assert run.info["cmdline"][0] == str(binary), run.info["cmdline"]
        worker = run.parent()
        assert worker is not None and "python" in worker.name().lower(), worker
        worker.send_signal(signal.SIGKILL)
        proc.wait(timeout=300)
        stdout, stderr = proc.stdout.read(), err.close()
    finally:
        if proc.poll() is None:
            stop_group(proc, signal.SIGKILL)
    run.wait(timeout=10)  # the run died with its worker
    archive = pathlib.Path(part).name[1:].split(".mcap.")[0] + ".mcap"
    return proc.returncode, stdout, stderr, archive


def test_a_worker_killed_in_the_middle_of_a_case(binary, tmp_path):
    """SIGKILL to the worker process running a case: the case is run again on
    a worker, every case ends completed, no temporary file is left, and every
    archive is the one `landing-fsi sweep` writes."""
    cases = [{"name": f"c{k}", "set": {"gear.damping": 5000.0 + 1000.0 * k}} for k in range(3)]
    # 200 steps on a 600-element free surface: little to read back for the index.
    sweep = write_sweep(tmp_path / "kill.json", base_config(end=1.0, free_surface=600), cases)
    out = tmp_path / "dask"
    code, _, stderr, _ = start_and_kill_a_worker(binary, sweep, out, tmp_path)
    assert code == 0, stderr
    assert sorted(p.name for p in out.iterdir()) == sorted([f"c{k}.mcap" for k in range(3)] + ["index.json", "index.csv"])
    assert all(e["status"] == "completed" for e in index(out).values())
    reference = tmp_path / "rust"
    subprocess.run([binary, "sweep", sweep, "-o", reference, "-j", "2"], check=True, capture_output=True)
    assert snapshot(out) == snapshot(reference)


def test_retries_counts_the_attempts_of_the_case_that_was_running(binary, tmp_path):
    """--retries 0: the case running on the killed worker fails, named as lost
    with its worker, and only it: a worker holds no case beyond the one it
    runs (4 cases on 2 workers), so no case waiting its turn is charged with
    the loss."""
    cases = [{"name": f"c{k}", "set": {"gear.damping": 5000.0 + 1000.0 * k}} for k in range(4)]
    sweep = write_sweep(tmp_path / "kill.json", base_config(end=1.0, free_surface=600), cases)
    out = tmp_path / "dask"
    code, _, stderr, archive = start_and_kill_a_worker(binary, sweep, out, tmp_path, "--retries", 0)
    assert code == 1, stderr
    ix = index(out)
    lost = archive.removesuffix(".mcap")
    assert ix[lost]["status"] == "failed"
    assert ix[lost]["error"].startswith("lost with its worker on 1 attempts"), ix[lost]["error"]
    assert [n for n, e in ix.items() if e["status"] != "completed"] == [lost], stderr
    assert sorted(p.name for p in out.iterdir()) == sorted(
        [f"c{k}.mcap" for k in range(4) if f"c{k}" != lost] + ["index.json", "index.csv"])


def test_an_unreachable_scheduler_is_a_one_line_error(binary, tmp_path):
    sweep = write_sweep(tmp_path / "one.json", base_config(), [{"name": "base"}])
    address = f"tcp://127.0.0.1:{free_port()}"  # nothing listens there
    r = sweep_dask(sweep, "-o", tmp_path / "out", "--scheduler", address, "--timeout", "1", "--binary", binary)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"sweep-dask: error: cannot reach the Dask scheduler at {address}"), r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "out").exists()


def test_ctrl_c_stops_the_sweep_and_the_index_tells_what_was_done(binary, tmp_path):
    """SIGINT to the whole process group (Ctrl-C in a terminal) once a case
    has ended: exit 130, no run left behind, no temporary file, and the
    index names as completed exactly the cases whose archives are in DIR
    (also one that ended while the sweep was being stopped), the others as
    not run.

    The signal goes when the sweep prints its first case's end (its
    progress line), and the sweep cannot have ended by then: its first
    case, `long`, runs 400 000 steps. (The test once waited for an archive
    in DIR with 8 short cases: on a loaded machine all 8 ended first, and
    no Ctrl-C was sent.)"""
    # The paper's R0 = 1 m has a free-surface mode that grows at 0.12 1/s
    # (check warns): it would end `long` at t ≈ 164 s, a few seconds of
    # compute, and on a busy machine before the signal; the default R0
    # (the span) has none, so `long` runs all its steps.
    long = {"name": "long", "set": {"time.end": 2000.0, "touchdown.vx": 0.0, "touchdown.ax": 0.0,
                                    "water.log_kernel_length": None}}
    cases = [long] + [{"name": f"c{k}", "set": {"gear.damping": 5000.0 + 1000.0 * k}} for k in range(7)]
    sweep = write_sweep(tmp_path / "int.json", base_config(end=1.0, free_surface=600), cases)
    out = tmp_path / "dask"
    env = dict(os.environ, LANDING_PYTHON=sys.executable)
    proc = subprocess.Popen([str(SWEEP_DASK), sweep, "-o", out, "--workers", "2", "--binary", binary,
                             "--dashboard", "127.0.0.1:0", "--threads", "1"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            start_new_session=True, preexec_fn=sigint_as_in_a_terminal)
    try:
        err = Lines(proc.stderr)
        ended = err.first(lambda line: re.match(r"\[\d+/8\] ", line))
        assert ended and ended.startswith("[1/8] c") and ": completed" in ended, err.text()
        os.killpg(proc.pid, signal.SIGINT)
        proc.wait(timeout=300)
        stdout, stderr = proc.stdout.read(), err.close()
    finally:
        if proc.poll() is None:
            stop_group(proc, signal.SIGKILL)
    assert proc.returncode == 130, stderr
    assert "interrupted" in stderr and "Traceback" not in stderr, stderr
    archives = {p.name.removesuffix(".mcap") for p in out.glob("*.mcap")}
    assert archives and not list(out.glob(".*")), sorted(p.name for p in out.iterdir())
    ix = index(out)
    assert {n for n, e in ix.items() if e["status"] == "completed"} == archives
    assert all(e["error"] == "not run (the sweep was stopped)" for n, e in ix.items() if n not in archives)
    assert "long" not in archives and len(archives) < len(cases), "stopped before the end"
    left = [p for p in psutil.process_iter(["cmdline"]) if any(str(out) in a for a in p.info["cmdline"] or [])]
    assert not left, left


def one_line_error(r, start):
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"sweep-dask: error: {start}"), r.stderr


def test_a_missing_or_wrong_binary_is_a_one_line_error(tmp_path):
    sweep = write_sweep(tmp_path / "one.json", base_config(), [{"name": "base"}])
    missing = tmp_path / "bin" / "landing-fsi"
    one_line_error(sweep_dask(sweep, "-o", tmp_path / "out", "--binary", missing),
                   f"{missing}: not found or not executable (give --binary PATH")
    # Not landing-fsi (or one without `sweep --plan`): its output is no plan.
    one_line_error(sweep_dask(sweep, "-o", tmp_path / "out", "--binary", "/bin/true"),
                   "/bin/true: not a landing-fsi binary")
    # Without --binary and none on PATH: the error names the one built here.
    r = subprocess.run([sys.executable, ROOT / "scripts" / "sweep_dask.py", sweep, "-o", tmp_path / "out"],
                       capture_output=True, text=True, timeout=60, env=dict(os.environ, PATH=str(tmp_path)))
    one_line_error(r, "landing-fsi: not found or not executable (give --binary PATH")
    if (ROOT / "target" / "release" / "landing-fsi").is_file():
        assert f"--binary {ROOT / 'target' / 'release' / 'landing-fsi'}" in r.stderr
    assert not (tmp_path / "out").exists()


def test_a_python_without_dask_is_a_one_line_error(binary, tmp_path):
    """The script run by a Python that cannot import dask (as if it were not
    installed there): one line that says how to install it, exit 2."""
    sweep = write_sweep(tmp_path / "one.json", base_config(), [{"name": "base"}])
    code = ("import runpy, sys\n"
            "sys.modules['dask'] = None  # import dask fails as when it is not installed\n"
            f"sys.argv = ['sweep-dask', {str(sweep)!r}, '-o', {str(tmp_path / 'out')!r}, '--binary', {str(binary)!r}]\n"
            f"runpy.run_path({str(ROOT / 'scripts' / 'sweep_dask.py')!r}, run_name='__main__')\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    one_line_error(r, "dask is not installed for ")
    assert "pip install -r scripts/requirements.txt" in r.stderr
    assert not (tmp_path / "out").exists()


def test_imported_as_a_module_on_workers_that_lack_it(binary, tmp_path, existing_scheduler):
    """sweep_dask imported by another script (as scripts/sweep_dask_slurm.py
    does) on a scheduler whose worker runs elsewhere, without scripts/ on
    its path: the worker gets the module and runs the cases. (Last in this
    file: were the worker to die of it, the scheduler fixture would have no
    worker left.)"""
    cases = [{"name": f"c{k}", "set": {"gear.damping": 5000.0 + 1000.0 * k}} for k in range(2)]
    sweep = write_sweep(tmp_path / "two.json", base_config(), cases)
    out = tmp_path / "out"
    code = ("import sys\n"
            f"sys.path.insert(0, {str(ROOT / 'scripts')!r})\n"
            "import sweep_dask\n"
            f"sys.exit(sweep_dask.main([{str(sweep)!r}, '-o', {str(out)!r}, '--scheduler', {existing_scheduler!r}, "
            f"'--binary', {str(binary)!r}]))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert all(e["status"] == "completed" for e in index(out).values())


def test_a_local_cluster_shares_the_cores_among_its_workers():
    sys.path.insert(0, str(ROOT / "scripts"))
    import sweep_dask

    assert [sweep_dask.local_threads(w, 8) for w in (1, 2, 3, 8, 16)] == [8, 4, 2, 1, 1]
    assert sweep_dask.local_threads(2, 2) == 1


def test_the_dashboard_is_attached_when_first_asked_for(tmp_path):
    """A LocalCluster's dashboard (Bokeh) is imported only on the first
    request for one of its pages, and then serves them: /status, / (which
    sends the browser to /status), while the scheduler's own routes answer
    from the start and an unknown page is a 404, not a loop of redirects.
    In a Python of its own, so that no other test's import of the dashboard
    counts."""
    script = tmp_path / "dashboard.py"
    script.write_text(
        "import argparse, json, sys, urllib.error, urllib.request\n"
        f"sys.path.insert(0, {str(ROOT / 'scripts')!r})\n"
        "import sweep_dask\n"
        "def loaded():\n"
        "    return 'distributed.dashboard.scheduler' in sys.modules\n"
        "def get(url):\n"
        "    try:\n"
        "        with urllib.request.urlopen(url, timeout=30) as r:\n"
        "            return [r.status, r.geturl(), r.read().decode()]\n"
        "    except urllib.error.HTTPError as e:\n"
        "        return [e.code, url, '']\n"
        "if __name__ == '__main__':\n"
        "    args = argparse.Namespace(scheduler=None, workers=1, dashboard='127.0.0.1:0', retries=0)\n"
        "    with sweep_dask.connect(args) as client:\n"
        "        status = client.dashboard_link\n"
        "        base = status.removesuffix('/status')\n"
        "        seen = {'health': get(base + '/health'), 'before': client.run_on_scheduler(loaded)}\n"
        "        seen['status'] = get(status)\n"
        "        seen['after'] = client.run_on_scheduler(loaded)\n"
        "        seen.update(root=get(base + '/'), tasks=get(base + '/tasks'), unknown=get(base + '/no-such-page'))\n"
        "    print(json.dumps(seen))\n")
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    seen = json.loads(r.stdout.strip().splitlines()[-1])
    assert seen["health"][0] == 200 and seen["health"][2] == "ok"
    assert seen["before"] is False and seen["after"] is True
    for page in ("status", "root", "tasks"):
        code, url, body = seen[page]
        assert code == 200 and "Dask" in body and "Bokeh" in body, (page, code, url, body[:300])
    assert seen["root"][1].endswith("/status")
    assert seen["unknown"][0] == 404


def test_runs_do_not_inherit_the_environment_dask_sets_for_its_workers(binary, tmp_path):
    """Dask's nannies set MALLOC_TRIM_THRESHOLD_=65536 (and BLAS thread
    counts) for their workers' Python (`distributed.nanny.pre-spawn-environ`),
    and in the client's process too; the binary's runs, read-backs and index
    get the environment without them (with it, a run took 6× the page
    faults), while a value the user set is theirs and is kept. Seen through
    a --binary wrapper that writes each call's environment down."""
    log = tmp_path / "env.log"
    wrapper = tmp_path / "landing-fsi"
    wrapper.write_text("#!/bin/sh\n"
                       f"echo \"$1 ${{MALLOC_TRIM_THRESHOLD_-unset}} ${{OMP_NUM_THREADS-unset}}\" >> {log}\n"
                       f"exec {binary} \"$@\"\n")
    wrapper.chmod(0o755)
    sweep = write_sweep(tmp_path / "two.json", base_config(), [{"name": "a"}, {"name": "b"}])
    seen = {}
    for user in (None, "131072"):
        log.unlink(missing_ok=True)
        env = {k: v for k, v in os.environ.items() if k not in ("MALLOC_TRIM_THRESHOLD_", "OMP_NUM_THREADS")}
        if user:
            env["MALLOC_TRIM_THRESHOLD_"] = user
        r = subprocess.run([str(SWEEP_DASK), sweep, "-o", tmp_path / f"out-{user}", "--workers", "2",
                            "--binary", wrapper, "--dashboard", "127.0.0.1:0"],
                           capture_output=True, text=True, timeout=120, env=dict(env, LANDING_PYTHON=sys.executable))
        assert r.returncode == 0, r.stderr
        seen[user] = sorted(log.read_text().splitlines())
    # The plan, two runs, their two read-backs (`sweep --headline`) and the index.
    assert seen[None] == ["run unset unset"] * 2 + ["sweep unset unset"] * 4, seen[None]
    assert seen["131072"] == ["run 131072 unset"] * 2 + ["sweep 131072 unset"] * 4, seen["131072"]
