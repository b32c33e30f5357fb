"""scripts/compare_operators.py: fast against dense on a short §7.2 run."""

import json
import os
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "compare_operators.py"


def compare(binary, tmp_path, *options):
    """The script on §7.2 cut to 0.5 s."""
    config = json.loads((ROOT / "examples" / "paper-7.2.json").read_text())
    config["time"]["end"] = 0.5
    path = tmp_path / "short.json"
    path.write_text(json.dumps(config))
    env = dict(os.environ, LANDING_FSI_BIN=str(binary))
    return subprocess.run([sys.executable, SCRIPT, path, *options], capture_output=True, text=True, env=env)


def test_fast_equals_dense_within_1e_9_of_every_topic_peak(binary, tmp_path):
    proc = compare(binary, tmp_path, "--keep", tmp_path / "runs")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    lines = proc.stdout.splitlines()
    assert "equal (diff exit 0)" in lines[0]
    ratios = [float(line.rsplit("ratio ", 1)[1]) for line in lines if "ratio " in line]
    # Every measured topic is there, each within its tolerance.
    assert len(ratios) >= 8 and max(ratios) <= 1e-9
    assert (tmp_path / "runs" / "short-fast.mcap").exists()


def test_a_tolerance_below_the_round_off_reports_the_difference(binary, tmp_path):
    proc = compare(binary, tmp_path, "--scale", "1e-18")
    # The operators differ by round-off: at 1e-18 of the peaks that shows.
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "different" in proc.stdout
