"""Shared fixtures: the landing-fsi binary and small archives made with it."""

import json
import os
import pathlib
import signal
import subprocess
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


# --------------------------------------------------------------------------
# No process outlives the suite (issue 31)

#: Set in this process's environment for the whole session, so inherited by
#: every process the suite starts, also one whose parent has ended (an
#: orphan, adopted by init: no longer a descendant of pytest).
SUITE_MARK = "LANDING_FSI_TEST_SUITE"
_MARK = f"{SUITE_MARK}={os.getpid()}-{time.time_ns()}".encode()


def _read(path: str) -> bytes:
    with open(path, "rb") as f:
        return f.read()


def processes() -> dict:
    """pid → dict(ppid, pgid, state, start, cmdline, marked) of the
    processes /proc shows (marked: started by this test session)."""
    found = {}
    for entry in os.scandir("/proc"):
        if not entry.name.isdigit():
            continue
        try:
            stat = _read(f"/proc/{entry.name}/stat").decode(errors="replace")
            cmdline = _read(f"/proc/{entry.name}/cmdline").replace(b"\0", b" ").decode(errors="replace").strip()
            try:
                marked = _MARK in _read(f"/proc/{entry.name}/environ").split(b"\0")
            except PermissionError:
                marked = False  # another user's
        except (FileNotFoundError, ProcessLookupError):
            continue  # it ended meanwhile
        comm = stat[stat.index("(") + 1:stat.rindex(")")]
        rest = stat[stat.rindex(")") + 2:].split()  # fields 3 (state), 4 (ppid), 5 (pgid), … 22 (start time)
        found[int(entry.name)] = dict(ppid=int(rest[1]), pgid=int(rest[2]), state=rest[0], start=int(rest[19]),
                                      cmdline=cmdline or f"[{comm}]", marked=marked)
    return found


def started_here() -> dict:
    """(pid, start time) → command line of every living process this session
    started: the descendants of this process, and the marked ones (orphans
    included). Zombies, which have ended, are left out."""
    table = processes()
    children = {}
    for pid, p in table.items():
        children.setdefault(p["ppid"], []).append(pid)
    mine, todo = set(), list(children.get(os.getpid(), []))
    while todo:
        pid = todo.pop()
        mine.add(pid)
        todo.extend(children.get(pid, []))
    mine |= {pid for pid, p in table.items() if p["marked"]}
    mine.discard(os.getpid())
    return {(pid, table[pid]["start"]): table[pid]["cmdline"] for pid in mine if table[pid]["state"] != "Z"}


def in_group(pgid: int) -> dict:
    """pid → command line of the living processes of process group `pgid`."""
    return {pid: p["cmdline"] for pid, p in processes().items() if p["pgid"] == pgid and p["state"] != "Z"}


def stop_group(proc: subprocess.Popen, sig=signal.SIGTERM, timeout=20):
    """End the process group of `proc` (started with start_new_session=True,
    so the group is its and its descendants'): `sig` to the whole group,
    then SIGKILL to it if `proc` has not ended within `timeout` s or any
    other process of the group is left once it has. `proc`'s exit code
    (negative: the signal that ended it). Fails if a process of the group
    outlives the SIGKILL."""
    try:
        os.killpg(proc.pid, sig)
    except ProcessLookupError:
        pass  # the whole group has ended already
    try:
        code = proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        code = None
    if code is None or in_group(proc.pid):
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        if code is None:
            code = proc.wait()
    deadline = time.monotonic() + 30  # SIGKILL cannot be caught: only the kernel's own delay
    while in_group(proc.pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    left = in_group(proc.pid)
    assert not left, f"still running after SIGKILL to its process group: {left}"
    return code


_FIRST_SEEN = {}  # (pid, start time) → the test after which it was first seen running


@pytest.fixture(scope="session", autouse=True)
def no_process_outlives_the_suite():
    """Fails the session if a process the suite started is still running at
    its end, naming each with the test after which it was first seen; then
    ends them (SIGKILL), so that a failing run leaves nothing either."""
    name, value = _MARK.decode().split("=", 1)
    os.environ[name] = value
    before = set(started_here())
    yield
    left = {k: v for k, v in started_here().items() if k not in before}
    if not left:
        return
    lines = [f"  pid {pid}: {cmd}  (first seen after {_FIRST_SEEN.get((pid, start), 'the last test')})"
             for (pid, start), cmd in sorted(left.items())]
    for pid, _ in left:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    pytest.fail(f"{len(left)} process(es) started by the test suite still running at its end "
                f"(now sent SIGKILL):\n" + "\n".join(lines), pytrace=False)


@pytest.fixture(autouse=True)
def _note_started_processes(request):
    """Which test a process was first seen running after (for the message above)."""
    yield
    for key in started_here():
        _FIRST_SEEN.setdefault(key, request.node.nodeid)


@pytest.fixture(scope="session")
def binary() -> pathlib.Path:
    path = pathlib.Path(os.environ.get("LANDING_FSI_BIN", ROOT / "target" / "release" / "landing-fsi"))
    if not path.exists():
        pytest.fail(f"landing-fsi binary not found at {path}: run `cargo build --release` (scripts/test does)")
    return path


def small_config(tmp: pathlib.Path, **time) -> pathlib.Path:
    """The paper's case on a short free surface, 50 steps by default."""
    config = json.loads((ROOT / "examples" / "paper-7.2.json").read_text())
    config["water"]["free_surface_elements_per_side"] = 100
    config["time"]["end"] = 0.25
    config["time"].update(time)
    path = tmp / "small.json"
    path.write_text(json.dumps(config))
    return path


@pytest.fixture(scope="session")
def small_archive(binary, tmp_path_factory) -> pathlib.Path:
    tmp = tmp_path_factory.mktemp("archive")
    out = tmp / "small.mcap"
    subprocess.run([binary, "run", small_config(tmp), "-o", out, "-q"], check=True)
    return out


# Fields format version 2 added, per topic (what a version-1 archive lacks).
VERSION_2_FIELDS = {
    "/floating_beam": ["w_ddot_points", "moment_points", "shear_points", "w_ddot_centres", "moment_centres",
                       "shear_centres", "moment_mid", "moment_mid_over_f0d"],
    "/landing_beam": ["w_ddot", "moment", "shear", "w_ddot_centre", "w_ddot_centre_over_g"],
    "/summary": ["design_envelope", "design_extremes", "gear_unit_envelopes"],
    # format version 3's, which version 1 lacks too
    "/gear": ["unit_deck_w", "unit_deck_w_ddot", "unit_deck_moment", "unit_deck_shear_left",
              "unit_deck_shear_right", "unit_landing_moment"],
}
VERSION_2_PEAKS = {"floating_m_mid_over_f0d", "landing_a_mid_over_g"}


def as_version_1(src: pathlib.Path, dst: pathlib.Path) -> pathlib.Path:
    """A copy of a version-2 archive as version 1 wrote it: the fields version 2
    added removed from the messages and the schemas, format_version 1 in the
    metadata and /mesh."""
    from mcap.reader import make_reader
    from mcap.writer import Writer

    def strip_schema(topic, data):
        doc = json.loads(data)
        for name in VERSION_2_FIELDS.get(topic, []):
            doc["properties"].pop(name, None)
            doc["required"] = [r for r in doc["required"] if r != name]
        if topic == "/mesh":
            doc["properties"]["format_version"]["const"] = 1
        return json.dumps(doc).encode()

    def strip_message(topic, data):
        if topic not in VERSION_2_FIELDS and topic != "/mesh":
            return data
        msg = json.loads(data)
        for name in VERSION_2_FIELDS.get(topic, []):
            msg.pop(name, None)
        if topic == "/mesh":
            msg["format_version"] = 1
        if topic == "/summary":
            msg["peaks"] = [p for p in msg["peaks"] if p["series"] not in VERSION_2_PEAKS]
        return json.dumps(msg, separators=(",", ":")).encode()

    with open(src, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        md = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        att = list(reader.iter_attachments())
        msgs = list(reader.iter_messages())
    with open(dst, "wb") as out:
        w = Writer(out)
        w.start(profile="landing-fsi", library="test (as version 1)")
        topic_of_schema = {c.schema_id: c.topic for c in summary.channels.values()}
        schema_ids = {sid: w.register_schema(s.name, s.encoding, strip_schema(topic_of_schema[sid], s.data))
                      for sid, s in summary.schemas.items()}
        channel_ids = {cid: w.register_channel(c.topic, c.message_encoding, schema_ids[c.schema_id])
                       for cid, c in summary.channels.items()}
        for name, values in md.items():
            w.add_metadata(name, {**values, "format_version": "1"})
        for a in att:
            w.add_attachment(a.create_time, a.log_time, a.name, a.media_type, a.data)
        for _, c, m in msgs:
            w.add_message(channel_ids[c.id], m.log_time, strip_message(c.topic, m.data), m.publish_time)
        w.finish()
    return dst


@pytest.fixture(scope="session")
def version_1_archive(small_archive, tmp_path_factory) -> pathlib.Path:
    """The small archive as format version 1 wrote it."""
    return as_version_1(small_archive, tmp_path_factory.mktemp("v1") / "v1.mcap")
