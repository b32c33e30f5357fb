"""`landing_replay.read_archive`: its values equal the Rust `--history` CSV
and the stock `mcap` reader's; it streams; it reads cut-off files up to the
cut and refuses damaged ones in one line. The package installs with pip and
its console script runs; without its dependencies `scripts/replay` says in
one line how to install them."""

import csv
import json
import os
import pathlib
import shutil
import subprocess
import sys
import sysconfig
import tracemalloc

import numpy as np
import pytest
from mcap.reader import make_reader

from conftest import ROOT, small_config

sys.path.insert(0, str(ROOT / "scripts"))
import landing_replay  # noqa: E402
from landing_replay import ArchiveError, read_archive  # noqa: E402


@pytest.fixture(scope="module")
def with_history(binary, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("history")
    out, hist = tmp / "run.mcap", tmp / "run.csv"
    subprocess.run([binary, "run", small_config(tmp), "-o", out, "--history", hist, "-q"], check=True)
    return out, hist


def stock(path):
    """topic → (log times [ns], decoded messages), by the stock indexed reader."""
    out = {}
    with open(path, "rb") as f:
        for _, channel, m in make_reader(f).iter_messages(log_time_order=True):
            t, docs = out.setdefault(channel.topic, ([], []))
            t.append(m.log_time)
            docs.append(json.loads(m.data))
    return out


# The CSV columns and the archive fields they are.
HISTORY = {
    "x_contact": ("/gear", "x_contact"),
    "floating_w_mid_over_d": ("/floating_beam", "w_mid_over_d"),
    "p_mid_over_p0": ("/pressure", "mid_over_p0"),
    "fd_over_f0": ("/loads", "fd_over_f0"),
    "td_over_t0": ("/loads", "td_over_t0"),
    "fi_over_f0": ("/gear", "force_over_f0"),
    "landing_z_mid_over_d": ("/landing_beam", "z_mid_over_d"),
    "floating_m_mid_over_f0d": ("/floating_beam", "moment_mid_over_f0d"),
    "landing_a_mid_over_g": ("/landing_beam", "w_ddot_centre_over_g"),
}


def test_values_equal_the_rust_history_csv(with_history):
    path, hist = with_history
    rows = list(csv.DictReader(hist.open()))
    run = read_archive(path)
    assert len(rows) == 51
    assert set(rows[0]) == {"t", *HISTORY}, "every column is compared"
    # Log times are whole nanoseconds; the CSV's t is step × Δt in f64: equal
    # to far below a nanosecond.
    np.testing.assert_allclose(run.times("/gear"), [float(r["t"]) for r in rows], rtol=0, atol=1e-12)
    for column, (topic, name) in HISTORY.items():
        # Both print shortest round-trip decimals of the same f64: equal exactly.
        np.testing.assert_array_equal(run.field(topic, name), [float(r[column]) for r in rows], err_msg=column)


def test_every_field_equals_the_stock_readers(small_archive):
    run = read_archive(small_archive)
    ref = stock(small_archive)
    assert run.topics == sorted(ref)
    assert run.complete and run.damage is None
    for topic, (times, docs) in ref.items():
        np.testing.assert_array_equal(run.times(topic), np.array(times) * 1e-9)
        for name, first in docs[0].items():
            if isinstance(first, (str, dict)) or (isinstance(first, list) and first and isinstance(first[0], (str, dict))):
                continue
            want = np.array([[np.nan if x is None else x for x in d[name]] if isinstance(d[name], list)
                             else (np.nan if d[name] is None else d[name]) for d in docs], dtype=float)
            np.testing.assert_array_equal(run.field(topic, name), want, err_msg=f"{topic}.{name}")
    # Shapes: a number per step, or steps × values.
    assert run.field("/loads", "fd").shape == (51,)
    assert run.field("/pressure", "total").shape == (51, 40)
    # Dotted names go into objects, and through arrays of them.
    peaks = ref["/summary"][1][0]["peaks"]
    np.testing.assert_array_equal(run.field("/summary", "peaks.value"), [[p["value"] for p in peaks]])


def test_config_and_metadata(small_archive):
    run = read_archive(small_archive)
    with open(small_archive, "rb") as f:
        reader = make_reader(f)
        meta = next(m for m in reader.iter_metadata() if m.name == "landing-fsi").metadata
        config = next(a for a in reader.iter_attachments() if a.name == "config.json").data
    assert run.metadata == dict(meta)
    assert run.config == json.loads(config)
    assert run.format_version == 4
    assert run.config["time"]["end"] == 0.25


def test_unknown_topic_or_field_names_what_there_is(small_archive):
    run = read_archive(small_archive)
    with pytest.raises(KeyError, match="it has /energy"):
        run.times("/nope")
    with pytest.raises(KeyError, match="no field 'nope'.*fd_over_f0"):
        run.field("/loads", "nope")


def test_streaming_memory_is_bounded_by_a_chunk_not_the_file(binary, tmp_path):
    """A run whose messages are ~10 MB of JSON in ten chunks or more:
    reading one scalar field holds a few chunks' worth at most."""
    config = json.loads(small_config(tmp_path).read_text())
    config["water"]["free_surface_elements_per_side"] = 300
    config["time"]["end"] = 1.0
    cfg = tmp_path / "long.json"
    cfg.write_text(json.dumps(config))
    path = tmp_path / "long.mcap"
    subprocess.run([binary, "run", cfg, "-o", path, "-q"], check=True)
    total = sum(len(json.dumps(d)) for _, docs in stock(path).values() for d in docs)
    with open(path, "rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    chunk = max(c.uncompressed_size for c in chunks)
    assert total > 8e6 and len(chunks) >= 10
    run = read_archive(path)
    tracemalloc.start()
    fd = run.field("/loads", "fd_over_f0")
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert len(fd) == 201
    # A chunk compressed, decompressed, and its messages: a few chunks' worth.
    assert peak < 5 * chunk and peak < total / 2, (peak, chunk, total)


def test_a_cut_off_file_reads_to_its_last_whole_chunk(small_archive, tmp_path):
    data = small_archive.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 2 // 3])
    run = read_archive(cut)
    assert not run.complete
    t = run.times("/gear")
    assert 0 < len(t) < 51 and run.damage and "cut off" in run.damage
    full = read_archive(small_archive).field("/gear", "force_over_f0")
    np.testing.assert_array_equal(run.field("/gear", "force_over_f0"), full[: len(t)])


def test_damage_in_a_finished_file_is_one_line_naming_it(small_archive, tmp_path):
    data = bytearray(small_archive.read_bytes())
    with open(small_archive, "rb") as f:
        summary = make_reader(f).get_summary()
    gear = next(i for i, c in summary.channels.items() if c.topic == "/gear")
    # The first chunk that holds /gear messages (a read of one topic passes
    # over the chunks the file's index says hold none of it).
    chunk = next(c for c in summary.chunk_indexes if gear in c.message_index_offsets)
    data[chunk.chunk_start_offset + 9 + 24] ^= 1  # the chunk's CRC
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    run = read_archive(bad)
    with pytest.raises(ArchiveError) as e:
        run.field("/gear", "force_over_f0")
    assert str(bad) in str(e.value) and "CRC" in str(e.value) and "\n" not in str(e.value)
    for name, content, words in [("empty.mcap", b"", "not an MCAP file"),
                                 ("text.mcap", b"t,x\n0,1\n", "not an MCAP file")]:
        p = tmp_path / name
        p.write_bytes(content)
        with pytest.raises(ArchiveError, match=words):
            read_archive(p)
    with pytest.raises(ArchiveError, match="no such file"):
        read_archive(tmp_path / "missing.mcap")


# --------------------------------------------------------------------------
# The package


def _bare_venv(where: pathlib.Path, see_test_venv: bool) -> pathlib.Path:
    """A venv without pip; with `see_test_venv`, the test venv's packages
    (pip, setuptools, numpy, …) visible through a .pth file, so installing
    into it needs no network."""
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", where], check=True)
    python = where / "bin" / "python"
    if see_test_venv:
        purelib = subprocess.run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                                 capture_output=True, text=True, check=True).stdout.strip()
        pathlib.Path(purelib, "test-venv.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    return python


def test_the_package_installs_with_pip_and_its_console_script_runs(tmp_path, small_archive):
    """`pip install .` of a copy of the repository's package files into a
    fresh venv (offline: --no-deps, --no-build-isolation, the pinned
    dependencies and setuptools seen from this test's venv); then
    `landing-replay --help` and `read_archive` from the installed copy."""
    src = tmp_path / "src"
    (src / "scripts").mkdir(parents=True)
    shutil.copy(ROOT / "pyproject.toml", src)
    shutil.copy(ROOT / "README.md", src)
    shutil.copytree(ROOT / "scripts" / "landing_replay", src / "scripts" / "landing_replay",
                    ignore=shutil.ignore_patterns("__pycache__"))
    python = _bare_venv(tmp_path / "venv", see_test_venv=True)
    out = subprocess.run([python, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation",
                          "--disable-pip-version-check", src], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    script = tmp_path / "venv" / "bin" / "landing-replay"
    help_ = subprocess.run([script, "--help"], capture_output=True, text=True, cwd=tmp_path)
    assert help_.returncode == 0, help_.stderr
    assert "--compare" in help_.stdout and "--every" in help_.stdout
    code = ("import landing_replay, sys; a = landing_replay.read_archive(sys.argv[1]); "
            "print(landing_replay.__file__); print(len(a.times('/gear')))")
    got = subprocess.run([python, "-c", code, small_archive], capture_output=True, text=True, cwd=tmp_path)
    assert got.returncode == 0, got.stderr
    where, steps = got.stdout.split()
    assert str(tmp_path / "venv") in where and steps == "51"


def _pins(lines) -> dict:
    out = {}
    for line in lines:
        line = line.split("#")[0].strip()
        if "==" in line:
            name, version = line.split("==")
            out[name.strip().lower()] = version.strip()
    return out


def test_the_packages_pins_are_the_requirements(tmp_path):
    """pyproject.toml's dependencies and extras pin exactly what
    scripts/requirements.txt pins (the suite's venv is made from the latter,
    so the package is tested with the versions it declares)."""
    import tomllib

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    declared = project["dependencies"] + [d for extra in project["optional-dependencies"].values() for d in extra]
    assert all("==" in d for d in declared), declared
    pins = _pins(declared)
    required = _pins((ROOT / "scripts" / "requirements.txt").read_text().splitlines())
    assert {k: required.get(k) for k in pins} == pins


@pytest.mark.skipif(os.environ.get("LANDING_TEST_ONLINE", "0") != "1",
                    reason="needs PyPI: scripts/test sets LANDING_TEST_ONLINE=1 (0 to run offline)")
def test_one_pip_install_from_the_repository_into_a_fresh_venv(tmp_path, small_archive):
    """What the README says, literally: a fresh venv, `pip install` of the
    repository (dependencies from PyPI at their pins), then the console
    script and the reader from that venv alone."""
    venv = tmp_path / "fresh"
    subprocess.run([sys.executable, "-m", "venv", venv], check=True)
    python = venv / "bin" / "python"
    out = subprocess.run([python, "-m", "pip", "install", "--quiet", "--disable-pip-version-check", ROOT],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    help_ = subprocess.run([venv / "bin" / "landing-replay", "--help"], capture_output=True, text=True, cwd=tmp_path)
    assert help_.returncode == 0 and "--compare" in help_.stdout, help_.stderr
    code = ("import importlib.metadata as m, sys, landing_replay; a = landing_replay.read_archive(sys.argv[1]); "
            "print(len(a.field('/loads', 'fd_over_f0'))); "
            "print(' '.join(f'{d}=={m.version(d)}' for d in ('numpy', 'pyarrow', 'zstandard', 'rerun-sdk')))")
    got = subprocess.run([python, "-c", code, small_archive], capture_output=True, text=True, cwd=tmp_path)
    assert got.returncode == 0, got.stderr
    steps, versions = got.stdout.strip().splitlines()
    assert steps == "51"
    project = (ROOT / "pyproject.toml").read_text()
    for pin in versions.split():
        assert f'"{pin}"' in project, pin


def test_replay_without_its_dependencies_says_how_to_install_them(tmp_path, small_archive):
    python = _bare_venv(tmp_path / "bare", see_test_venv=False)
    out = subprocess.run([ROOT / "scripts" / "replay", small_archive], capture_output=True, text=True,
                         env=dict(os.environ, LANDING_REPLAY_PYTHON=str(python)))
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in out.stderr, out.stderr
    assert "missing Python packages" in lines[0] and "pip install" in lines[0] and "numpy" in lines[0]


def _as_version(src, dst, version):
    """The archive copied by the stock writer, its metadata and /mesh (and
    /mesh's schema) saying format `version`."""
    from mcap.writer import Writer

    with open(src, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        md = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        att = list(reader.iter_attachments())
        msgs = list(reader.iter_messages())
    with open(dst, "wb") as out:
        w = Writer(out)
        w.start(profile="landing-fsi", library="test")
        ids, sids = {}, {}
        for cid, c in summary.channels.items():
            s = summary.schemas[c.schema_id]
            data = s.data
            if c.topic == "/mesh":
                doc = json.loads(data)
                doc["properties"]["format_version"]["const"] = version
                data = json.dumps(doc).encode()
            sids[cid] = w.register_schema(s.name, s.encoding, data)
            ids[cid] = w.register_channel(c.topic, c.message_encoding, sids[cid])
        for name, values in md.items():
            w.add_metadata(name, {**values, "format_version": str(version)})
        for a in att:
            w.add_attachment(a.create_time, a.log_time, a.name, a.media_type, a.data)
        for _, c, m in msgs:
            data = m.data
            if c.topic == "/mesh":
                doc = json.loads(data)
                doc["format_version"] = version
                data = json.dumps(doc).encode()
            w.add_message(ids[c.id], m.log_time, data, m.publish_time)
        w.finish()
    return dst


def test_format_versions_1_to_4_are_read_and_5_refused(small_archive, binary, tmp_path):
    from landing_replay import archive

    want = read_archive(small_archive).field("/gear", "force_over_f0")
    for version in (1, 2, 3, 4):
        p = _as_version(small_archive, tmp_path / f"v{version}.mcap", version)
        run = read_archive(p)
        assert run.format_version == version
        np.testing.assert_array_equal(run.field("/gear", "force_over_f0"), want)
        assert archive.read(str(p)).held_steps == 51
        # and by the Rust tools
        assert subprocess.run([binary, "verify", p], capture_output=True).returncode == 0
        assert subprocess.run([binary, "info", p], capture_output=True).returncode == 0
    p = _as_version(small_archive, tmp_path / "v5.mcap", 5)
    with pytest.raises(ArchiveError, match="format version 5; this reader reads versions 1, 2, 3 and 4"):
        read_archive(p)
    with pytest.raises(ArchiveError, match="format version 5; this replay reads versions 1, 2, 3 and 4"):
        archive.read(str(p))


def test_figures_refuse_a_bad_or_partial_archive_in_one_line(binary, small_archive, tmp_path):
    gear_only = tmp_path / "gear.mcap"
    subprocess.run([binary, "run", small_config(tmp_path), "--topics", "gear", "-o", gear_only, "-q"], check=True)
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(small_archive.read_bytes()[:3000])
    for bad, words in [(gear_only, "no topic '/floating_beam'"), (cut, "truncated")]:
        out = subprocess.run([sys.executable, ROOT / "scripts" / "figures.py", "--paper", bad, "-o", tmp_path / "f"],
                             capture_output=True, text=True)
        assert out.returncode == 2, out.stderr
        lines = out.stderr.strip().splitlines()
        assert len(lines) == 1 and str(bad) in lines[0] and words in lines[0], out.stderr


def test_a_message_nested_past_the_parser_is_one_line(small_archive, tmp_path):
    """A /loads message that is 100 000 '[' (JSON nested deeper than Python's
    parser recurses), written by the stock writer: read_archive and the
    replay's reader refuse it in one line naming the file, not with a
    RecursionError."""
    from mcap.writer import Writer

    from landing_replay import archive

    bad = tmp_path / "deep.mcap"
    with open(small_archive, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        md = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        att = list(reader.iter_attachments())
        msgs = list(reader.iter_messages())
    with open(bad, "wb") as out:
        w = Writer(out)
        w.start(profile="landing-fsi", library="test")
        ids = {}
        for cid, c in summary.channels.items():
            s = summary.schemas[c.schema_id]
            ids[cid] = w.register_channel(c.topic, c.message_encoding, w.register_schema(s.name, s.encoding, s.data))
        for name, values in md.items():
            w.add_metadata(name, values)
        for a in att:
            w.add_attachment(a.create_time, a.log_time, a.name, a.media_type, a.data)
        deep = False
        for _, c, m in msgs:
            data = m.data
            if c.topic == "/loads" and not deep:
                data, deep = b"[" * 100_000, True
            w.add_message(ids[c.id], m.log_time, data, m.publish_time)
        w.finish()
    with pytest.raises(ArchiveError) as e:
        read_archive(bad).field("/loads", "fd_over_f0")
    assert str(bad) in str(e.value) and "not JSON" in str(e.value) and "\n" not in str(e.value)
    with pytest.raises(ArchiveError) as e:
        archive.read(str(bad))
    assert str(bad) in str(e.value) and "\n" not in str(e.value)


@pytest.fixture(scope="module")
def two_units(binary, tmp_path_factory):
    """(archive, config) of a run with two unilateral gear units that touch
    down and lift off (101 steps), and two landing-beam modes."""
    tmp_path = tmp_path_factory.mktemp("units")
    config = json.loads(small_config(tmp_path).read_text())
    config["landing_beam"]["modes"] = 2
    config["gear_contact"] = "unilateral"
    config["gear"] = [
        {"name": "main", "position": -0.2, "stiffness": 2e4, "damping": 0.0, "free_length": 0.1},
        {"name": "nose", "position": 0.3, "stiffness": 1e4, "damping": 0.0, "free_length": 0.1},
    ]
    config["touchdown"].update({"x": 0.0, "vx": 0.0, "ax": 0.0, "vz": -0.3, "z": 0.16})
    config["time"].update({"step": 0.002, "end": 0.2})
    path = tmp_path / "units.json"
    path.write_text(json.dumps(config))
    archive = tmp_path / "units.mcap"
    subprocess.run([binary, "run", path, "-o", archive, "-q"], check=True)
    return archive, config


def test_fields_kinds_units_and_centres(two_units):
    """The reader's API for any archive (issue 29, item 7): booleans as bool
    (`unit_in_contact`), text as str (`/events.unit`), several fields in one
    pass and a field once read kept, each field's unit from the schema, and
    the X of the element centres from /mesh in the order of the arrays."""
    archive, config = two_units
    run = read_archive(archive)

    contact = run.field("/gear", "unit_in_contact")
    assert contact.dtype == bool and contact.shape == (101, 2) and contact.any() and not contact.all()
    units = run.field("/events", "unit")
    assert units.dtype.kind == "U" and set(units) <= {"main", "nose"} and len(units) > 0
    assert run.field("/events", "event").dtype.kind == "U"

    # One pass for several fields; then every read is kept.
    passes = []
    original = run.messages

    def counting(topic=None):
        passes.append(topic)
        return original(topic)

    run.messages = counting
    got = run.fields("/floating_beam", "w_centres", "moment_mid", "w_mid")
    assert passes == ["/floating_beam"] and got["w_centres"].shape[0] == 101
    run.field("/floating_beam", "moment_mid")
    run.fields("/floating_beam", "w_centres", "w_mid")
    assert passes == ["/floating_beam"]
    assert np.array_equal(got["moment_mid"], read_archive(archive).field("/floating_beam", "moment_mid"))

    assert run.unit("/floating_beam", "w_centres") == "m"
    assert run.unit("/loads", "fd") == "N/m"
    assert run.unit("/gear", "unit_in_contact") == "1"
    assert run.unit("/summary", "peaks.value") is not None
    with pytest.raises(KeyError):
        run.unit("/loads", "no_such_field")

    x = run.centres("interface")
    n = config["water"]["interface_elements"]
    length = config["floating_beam"]["length"]
    assert x.shape == (n,) and np.allclose(x, -length / 2 + (np.arange(n) + 0.5) * length / n)
    xf = run.centres("free_surface")
    assert xf.shape == (2 * config["water"]["free_surface_elements_per_side"],)
    assert xf[0] < -length / 2 and xf[-1] > length / 2 and np.all(np.diff(xf) > 0)
    assert run.field("/free_surface", "eta").shape[1] == xf.shape[0]


def test_landing_python_chooses_the_interpreter_for_every_script(tmp_path, small_archive):
    """$LANDING_PYTHON picks the interpreter of scripts/replay as it does for
    scripts/sweep-dask; the older $LANDING_REPLAY_PYTHON still works."""
    marker = tmp_path / "used"
    fake = tmp_path / "python"
    fake.write_text(f"#!/bin/sh\necho \"$0\" > {marker}\nexit 7\n")
    fake.chmod(0o755)
    for var in ["LANDING_PYTHON", "LANDING_REPLAY_PYTHON"]:
        env = {k: v for k, v in os.environ.items() if k not in ("LANDING_PYTHON", "LANDING_REPLAY_PYTHON")}
        env[var] = str(fake)
        marker.unlink(missing_ok=True)
        out = subprocess.run([ROOT / "scripts" / "replay", small_archive], env=env, capture_output=True)
        assert out.returncode == 7 and marker.read_text().strip() == str(fake), var
    env = {k: v for k, v in os.environ.items() if k != "LANDING_REPLAY_PYTHON"}
    env["LANDING_PYTHON"] = str(fake)
    marker.unlink(missing_ok=True)
    out = subprocess.run([ROOT / "scripts" / "sweep-dask", "x.json", "-o", tmp_path / "d"], env=env, capture_output=True)
    assert out.returncode == 7 and marker.read_text().strip() == str(fake)


def test_a_topics_read_passes_over_the_chunks_without_it(small_archive, tmp_path, monkeypatch):
    """A finished file's chunk index says which chunks hold which channels:
    /mesh (written once, at the start) decompresses one chunk, /loads every
    chunk but that one. With the index's CRC broken the reader trusts it
    not and reads every chunk, to the same values."""
    from landing_replay import mcap_read

    opened = []
    original = mcap_read.decompress

    def counting(c):
        opened.append(c.offset)
        return original(c)

    monkeypatch.setattr(mcap_read, "decompress", counting)
    with open(small_archive, "rb") as f:
        summary = make_reader(f).get_summary()
    chunks = len(summary.chunk_indexes)
    assert chunks >= 3
    run = read_archive(small_archive)
    mesh = run.field("/mesh", "start_x")
    assert len(opened) == 1
    opened.clear()
    loads = run.field("/loads", "fd_over_f0")
    assert len(loads) == 51 and 0 < len(opened) < chunks
    mesh_chunks = {c.chunk_start_offset for c in summary.chunk_indexes
                   if any(summary.channels[i].topic == "/mesh" for i in c.message_index_offsets)}
    assert not mesh_chunks & set(opened)

    data = bytearray(small_archive.read_bytes())
    data[-8 - 4] ^= 1  # the footer's summary CRC
    bad = tmp_path / "bad-index.mcap"
    bad.write_bytes(bytes(data))
    opened.clear()
    run = read_archive(bad)
    np.testing.assert_array_equal(run.field("/mesh", "start_x"), mesh)
    assert len(opened) == chunks
    np.testing.assert_array_equal(run.field("/loads", "fd_over_f0"), loads)


def test_a_chunk_decompressed_in_pieces_reads_the_same(small_archive, monkeypatch):
    """Chunks whose declared size exceeds mcap_read.ONE_SHOT_LIMIT are
    decompressed piece by piece (a false claim costs no more memory than
    the decoder yields): the values are those of one call."""
    from landing_replay import mcap_read

    want = read_archive(small_archive).fields("/gear", "force_over_f0", "unit_force")
    monkeypatch.setattr(mcap_read, "ONE_SHOT_LIMIT", 0)
    got = read_archive(small_archive).fields("/gear", "force_over_f0", "unit_force")
    for name in want:
        np.testing.assert_array_equal(got[name], want[name])


# --------------------------------------------------------------------------
# Positions along X, and the tables (issue 29)

#: The array fields along X of each per-step topic → the /mesh grid they
#: sit on ('units': a value per gear unit).
ALONG_X = {
    "/floating_beam": {"w_points": "points", "w_dot_points": "points", "w_ddot_points": "points",
                       "moment_points": "points", "shear_points": "points", "w_centres": "interface",
                       "w_dot_centres": "interface", "w_ddot_centres": "interface",
                       "moment_centres": "interface", "shear_centres": "interface"},
    "/pressure": {"hydrodynamic": "interface", "hydrostatic": "interface", "total": "interface"},
    "/free_surface": {"phi": "free_surface", "phi_dot": "free_surface", "eta": "free_surface"},
    "/landing_beam": {n: "landing" for n in ("w", "w_dot", "w_ddot", "moment", "shear")},
    "/gear": {n: "units" for n in ("unit_x_contact", "unit_compression", "unit_compression_rate", "unit_spring",
                                   "unit_damper", "unit_force", "unit_in_contact", "unit_deck_w", "unit_deck_w_ddot",
                                   "unit_deck_moment", "unit_deck_shear_left", "unit_deck_shear_right",
                                   "unit_landing_moment")},
}


def _mesh_grids(path):
    """Each grid's X [m], from /mesh as the stock reader reads it."""
    (mesh,) = stock(path)["/mesh"][1]
    start, end = np.array(mesh["start_x"]), np.array(mesh["end_x"])
    return {
        "interface": 0.5 * (start[mesh["interface"]] + end[mesh["interface"]]),
        "free_surface": 0.5 * (start[mesh["free_surface"]] + end[mesh["free_surface"]]),
        "points": np.array(mesh["floating_points"]),
        "landing": np.array(mesh["landing_points"]),
        "units": np.array([u["position"] for u in mesh["gear_units"]]),
    }


@pytest.mark.parametrize("which", ["small", "two_units"])
def test_positions_of_every_array_field(which, small_archive, two_units):
    """positions(topic, name) for every field of every topic: the /mesh X of
    each value of the arrays along X (shape[-1] that of the field), and a
    ValueError naming the topic and the field for the rest."""
    path = small_archive if which == "small" else two_units[0]
    grids = _mesh_grids(path)
    run = read_archive(path)
    seen = set()
    for topic, (_, docs) in stock(path).items():
        for name, value in docs[0].items():
            if isinstance(value, dict):
                continue
            along = ALONG_X.get(topic, {}).get(name)
            if along is None:
                with pytest.raises(ValueError) as e:
                    run.positions(topic, name)
                assert f"{topic}.{name}" in str(e.value) and ("not an array" in str(e.value)) != isinstance(value, list), e.value
                continue
            x, v = run.positions(topic, name), run.field(topic, name)
            assert x.shape == (v.shape[-1],) and v.ndim == 2
            np.testing.assert_array_equal(x, grids[along])
            seen.add((topic, name))
    assert seen == {(t, n) for t, names in ALONG_X.items() for n in names}
    assert len(grids["units"]) == (1 if which == "small" else 2)

    # The deck frame: the landing beam and the units move with X_C.
    xc = run.field("/landing_beam", "x_centre")
    deck = run.positions("/landing_beam", "w", frame="deck")
    assert deck.shape == run.field("/landing_beam", "w").shape
    np.testing.assert_allclose(deck, xc[:, None] + grids["landing"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(xc, run.field("/gear", "x_contact"), rtol=0, atol=1e-12)
    units = run.positions("/gear", "unit_force", frame="deck")
    np.testing.assert_array_equal(units, run.field("/gear", "unit_x_contact"))
    np.testing.assert_allclose(units, xc[:, None] + grids["units"], rtol=0, atol=1e-12)
    for topic, names in ALONG_X.items():
        if topic not in ("/landing_beam", "/gear"):
            for name in names:
                np.testing.assert_array_equal(run.positions(topic, name, frame="deck"), run.positions(topic, name))


def test_positions_of_the_summary_and_what_is_not_along_x(two_units):
    """/summary's design envelope sits on the grids of the fields it sums up
    (its own `x` says the same), its per-unit lists at the units' x̄; what
    moved over the run has no deck positions; /modal, /mesh, scalars and an
    unknown frame are refused, each in words that name the field."""
    path, _ = two_units
    run = read_archive(path)
    grids = _mesh_grids(path)
    for section, grid in [("floating_points", "points"), ("floating_centres", "interface"),
                          ("landing_points", "landing")]:
        own = run.field("/summary", f"design_envelope.{section}.x")[0]
        np.testing.assert_allclose(own, grids[grid], rtol=0, atol=1e-12)
        for name in (f"design_envelope.{section}.x", f"design_envelope.{section}.moment.max",
                     f"design_envelope.{section}.w.t_min"):
            x = run.positions("/summary", name)
            assert x.shape[-1] == run.field("/summary", name).shape[-1]
            np.testing.assert_array_equal(x, grids[grid])
    assert run.unit("/summary", "design_envelope.floating_points.moment.max") == "N"
    assert run.unit("/summary", "design_envelope.floating_points.moment.t_max") == "s"
    for name in ("gear_units.peak_force", "gear_unit_envelopes.moment.max"):
        np.testing.assert_array_equal(run.positions("/summary", name), grids["units"])
        assert run.positions("/summary", name).shape[-1] == run.field("/summary", name).shape[-1]
    for topic, name, frame, words in [
        ("/summary", "design_envelope.landing_points.w.max", "deck", "landing beam moved"),
        ("/summary", "gear_units.peak_force", "deck", "x_max"),
        ("/summary", "peaks.value", "own", "headline series"),
        ("/summary", "design_envelope", "own", "object"),
        ("/modal", "q", "own", "mode"),
        ("/mesh", "start_x", "own", "geometry"),
        ("/loads", "fd_over_f0", "own", "one value per message"),
        ("/events", "unit_index", "own", "one value per message"),
    ]:
        with pytest.raises(ValueError, match=words) as e:
            run.positions(topic, name, frame=frame)
        assert f"{topic}.{name}" in str(e.value) and "\n" not in str(e.value)
    with pytest.raises(ValueError, match="frame is 'own' or 'deck'"):
        run.positions("/pressure", "total", frame="absolute")
    with pytest.raises(KeyError, match="no field 'nope'"):
        run.positions("/pressure", "nope")


def test_to_pandas_is_the_fields_by_time(two_units):
    pd = pytest.importorskip("pandas")
    path, _ = two_units
    run = read_archive(path)
    df = run.to_pandas("/loads")
    scalars = [n for n in stock(path)["/loads"][1][0] if n != "t"]
    assert list(df.columns) == scalars and df.index.name == "t"
    np.testing.assert_array_equal(df.index.to_numpy(), run.times("/loads"))
    for name in scalars:
        np.testing.assert_array_equal(df[name].to_numpy(), run.field("/loads", name))
    assert df.attrs["units"] == {n: run.unit("/loads", n) for n in scalars}
    assert df.attrs["topic"] == "/loads" and df.attrs["path"] == str(path)

    gear = run.to_pandas("/gear", ["force", "compression"])
    assert list(gear.columns) == ["force", "compression"] and len(gear) == 101
    assert all("unit_" not in c for c in run.to_pandas("/gear").columns)
    events = run.to_pandas("/events")
    np.testing.assert_array_equal(events["unit"].to_numpy(dtype=str), run.field("/events", "unit"))
    np.testing.assert_array_equal(events.index.to_numpy(), run.times("/events"))
    mesh = run.to_pandas("/mesh")
    assert len(mesh) == 1 and mesh["scales.force"].iloc[0] > 0
    assert isinstance(df, pd.DataFrame)
    with pytest.raises(ValueError, match="w_centres is an array per message") as e:
        run.to_pandas("/floating_beam", ["w_mid", "w_centres"])
    assert "to_xarray" in str(e.value)


def test_to_xarray_has_t_and_x_with_units(two_units):
    xr = pytest.importorskip("xarray")
    path, _ = two_units
    run = read_archive(path)
    grids = _mesh_grids(path)
    beam = run.to_xarray("/floating_beam")
    assert isinstance(beam, xr.Dataset)
    assert beam.attrs["topic"] == "/floating_beam" and beam.attrs["path"] == str(path)
    assert dict(beam.sizes) == {"t": 101, "X_points": len(grids["points"]), "X_interface": len(grids["interface"])}
    np.testing.assert_array_equal(beam["t"].to_numpy(), run.times("/floating_beam"))
    np.testing.assert_array_equal(beam["X_interface"].to_numpy(), grids["interface"])
    np.testing.assert_array_equal(beam["X_points"].to_numpy(), grids["points"])
    assert beam["t"].attrs["units"] == "s" and beam["X_interface"].attrs["units"] == "m"
    for name in stock(path)["/floating_beam"][1][0]:
        if name == "t":
            continue
        np.testing.assert_array_equal(beam[name].to_numpy(), run.field("/floating_beam", name))
        assert beam[name].attrs.get("units") == run.unit("/floating_beam", name)
    assert beam["w_centres"].dims == ("t", "X_interface") and beam["moment_points"].dims == ("t", "X_points")
    table = run.to_xarray("/floating_beam", ["w_centres"])["w_centres"].to_pandas()
    np.testing.assert_array_equal(table.columns.to_numpy(), grids["interface"])

    eta = run.to_xarray("/free_surface", "eta")
    assert list(eta.data_vars) == ["eta"] and eta["eta"].dims == ("t", "X_free_surface")
    np.testing.assert_array_equal(eta["X_free_surface"].to_numpy(), grids["free_surface"])

    landing = run.to_xarray("/landing_beam")
    assert landing["w"].dims == ("t", "x_landing")
    np.testing.assert_array_equal(landing["x_landing"].to_numpy(), grids["landing"])
    np.testing.assert_array_equal(landing["X_landing"].to_numpy(), run.positions("/landing_beam", "w", frame="deck"))

    gear = run.to_xarray("/gear")
    assert list(gear["unit"].to_numpy()) == ["main", "nose"] and gear["unit_force"].dims == ("t", "unit")
    np.testing.assert_array_equal(gear["x_unit"].to_numpy(), grids["units"])
    np.testing.assert_array_equal(gear["X_unit"].to_numpy(), run.field("/gear", "unit_x_contact"))
    assert gear["unit_in_contact"].dtype == bool and gear["unit_force"].attrs["units"] == "N/m"

    modal = run.to_xarray("/modal")
    assert modal["q"].dims == ("t", "mode_landing") and modal["Q"].dims == ("t", "mode_floating")
    assert modal.sizes["mode_landing"] == 2

    summary = run.to_xarray("/summary")
    assert summary["design_envelope.floating_centres.moment.max"].dims == ("t", "X_interface")
    assert summary["design_envelope.floating_centres.moment.max"].attrs["units"] == "N"
    assert "peaks.value" not in summary
    with pytest.raises(ValueError, match="peaks.value is not along X"):
        run.to_xarray("/summary", ["peaks.value"])


def test_the_tables_without_their_packages_say_how_to_install_them(small_archive, monkeypatch):
    """Without pandas (or xarray) to_pandas (to_xarray) raises ImportError
    with one line naming the extra; the rest of the reader works."""
    import builtins

    run = read_archive(small_archive)
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError) as e:
        run.to_pandas("/loads")
    assert 'pip install "landing-replay[pandas]"' in str(e.value) and "\n" not in str(e.value)
    monkeypatch.undo()

    real = builtins.__import__

    def without_xarray(name, *args, **kwargs):
        if name == "xarray" or name.startswith("xarray."):
            raise ModuleNotFoundError(f"No module named {name!r}")
        return real(name, *args, **kwargs)

    monkeypatch.delitem(sys.modules, "xarray", raising=False)
    monkeypatch.setattr(builtins, "__import__", without_xarray)
    with pytest.raises(ImportError) as e:
        run.to_xarray("/loads")
    assert 'pip install "landing-replay[xarray]"' in str(e.value) and "\n" not in str(e.value)
    assert len(run.field("/loads", "fd_over_f0")) == 51


def test_values_of_one_kind_and_shape_or_one_line(small_archive):
    """How message values become arrays: numbers (JSON null as NaN) as
    float64, booleans as bool, text as str; mixed kinds or ragged arrays
    are refused in one line naming the field."""
    run = read_archive(small_archive)
    got = run._array("/t", "f", [[1, None, 2.5], [3, 4, 5]])
    assert got.dtype == np.float64 and np.isnan(got[0, 1]) and got[1, 2] == 5
    assert run._array("/t", "f", [[True, False]]).dtype == bool
    assert run._array("/t", "f", ["a", "bc"]).dtype.kind == "U"
    assert run._array("/t", "f", []).shape == (0,)
    for rows in ([[1.0, "a"]], [[True, 1.0]], [[1.0, 2.0], [3.0]], [{"a": 1}], [[[1.0], 2.0]]):
        with pytest.raises(ArchiveError, match="/t.f is not values of one kind and shape") as e:
            run._array("/t", "f", rows)
        assert "\n" not in str(e.value)
