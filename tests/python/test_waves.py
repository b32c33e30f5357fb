"""Incident waves (format 4) through the Python tools: the reader gives the
incident and the total elevation, the replay shows the total, and a wave
run replays to a recording."""

import json
import subprocess
import sys

import numpy as np
from mcap.reader import make_reader

from conftest import ROOT

sys.path.insert(0, str(ROOT / "scripts"))
from landing_replay import archive as replay_archive  # noqa: E402
from landing_replay import read_archive  # noqa: E402


def wave_archive(binary, tmp):
    """The paper's case with a closed surface, a zone and 1 cm regular waves
    of 1.5 s (λ = 3.5 m), 2 s long."""
    config = json.loads((ROOT / "examples" / "paper-7.2.json").read_text())
    config["water"].update(free_surface_elements_per_side=100, wetted_surface="closed",
                           absorbing_zone={"length": 10.0})
    config["water"].pop("log_kernel_length")
    config["waves"] = {"kind": "regular", "amplitude": 0.01, "period": 1.5, "ramp": 1.0}
    config["time"]["end"] = 2.0
    path = tmp / "waves.json"
    path.write_text(json.dumps(config))
    out = tmp / "waves.mcap"
    subprocess.run([binary, "run", path, "-o", out, "-q"], check=True)
    return out


def raw_free_surface(path):
    with open(path, "rb") as f:
        return [json.loads(m.data) for _, _, m in make_reader(f).iter_messages(topics=["/free_surface"])]


def test_reader_gives_incident_and_total_elevation(binary, tmp_path):
    out = wave_archive(binary, tmp_path)
    run = read_archive(out)
    assert run.format_version == 4
    eta = run.field("/free_surface", "eta")
    incident = run.field("/free_surface", "eta_incident")
    total = run.field("/free_surface", "eta_total")
    # The total is written as the sum of the two, exactly.
    assert np.array_equal(total, eta + incident)
    # After the 1 s ramp the incident wave has its full 1 cm everywhere
    # (the last 0.5 s is a third of a period: its largest |η| ≥ a cos 60°).
    t = run.field("/free_surface", "t")
    late = incident[t >= 1.5]
    assert np.abs(late).max() <= 0.01 + 1e-12
    assert np.abs(late).max(axis=0).min() >= 0.005
    # At t = 0 the ramp has not begun: calm.
    assert np.all(incident[0] == 0.0)


def test_replay_shows_the_total_elevation(binary, tmp_path):
    out = wave_archive(binary, tmp_path)
    run = replay_archive.read(str(out))
    shown = run.topics["/free_surface"]["eta"]
    raw = raw_free_surface(out)
    idx = run.surface.index
    want = np.array([np.asarray(m["eta_total"])[idx] for m in raw])
    assert shown.shape == want.shape
    assert np.array_equal(shown, want)
    assert not np.array_equal(shown, np.array([np.asarray(m["eta"])[idx] for m in raw]))


def test_a_wave_run_replays_to_a_recording(binary, tmp_path):
    out = wave_archive(binary, tmp_path)
    rrd = tmp_path / "waves.rrd"
    r = subprocess.run([ROOT / "scripts" / "replay", out, "--save", rrd], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert rrd.stat().st_size > 10_000


def test_rao_figure_of_a_period_sweep_agrees_with_landing_fsi_rao(binary, tmp_path):
    """figures.py --rao draws a sweep over waves.period; its first harmonic,
    computed in numpy, is `landing-fsi rao`'s (Rust) to 1e-9 of the largest."""
    config = json.loads((ROOT / "examples" / "paper-7.2.json").read_text())
    config["water"].update(free_surface_elements_per_side=100, wetted_surface="closed",
                           absorbing_zone={"length": 10.0})
    config["water"].pop("log_kernel_length")
    config["waves"] = {"kind": "regular", "amplitude": 0.01, "period": 1.5}
    config["time"]["end"] = 12.0
    (tmp_path / "base.json").write_text(json.dumps(config))
    sweep = {"base": "base.json", "cases": [{"name": f"T{p}", "set": {"waves.period": p}} for p in (1.0, 1.5, 2.0)],
             "archive": {"no_free_surface": True}}
    (tmp_path / "sweep.json").write_text(json.dumps(sweep))
    subprocess.run([binary, "sweep", tmp_path / "sweep.json", "-o", tmp_path / "sweep", "--force"], check=True,
                   capture_output=True)
    out = subprocess.run([sys.executable, ROOT / "scripts" / "figures.py", "--rao", tmp_path / "sweep", "-o",
                          tmp_path / "fig"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "fig" / "rao.png").stat().st_size > 10_000

    sys.path.insert(0, str(ROOT / "scripts"))
    import figures
    import rao_figure

    data = rao_figure.data_rao(figures.load_sweep(tmp_path / "sweep"), figures.times_of, figures.interface_x)
    assert list(data["periods"]) == [1.0, 1.5, 2.0]
    for period, row in zip(data["periods"], data["along"]):
        name = {1.0: "T1.0", 1.5: "T1.5", 2.0: "T2.0"}[period]
        r = subprocess.run([binary, "rao", tmp_path / "sweep" / f"{name}.mcap", "--json"], capture_output=True, text=True)
        assert r.returncode in (0, 1), r.stderr
        rust = np.array([p["amplitude"] for p in json.loads(r.stdout)["centres"]])
        assert np.abs(row - rust).max() <= 1e-9 * rust.max()
    # The periods differ in their response: the figure shows something.
    assert np.abs(data["along"][0] - data["along"][2]).max() > 0.05
