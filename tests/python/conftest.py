"""Shared fixtures: the landing-fsi binary and small archives made with it."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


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
