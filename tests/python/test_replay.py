"""scripts/replay: a run archive into Rerun, read back with Rerun's own tools
(`rerun rrd verify`, the Python chunk reader `rerun.chunk.RrdReader`) and
checked against the archive as the stock `mcap` reader sees it."""

import importlib.util
import json
import os
import pathlib
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap.writer import Writer

from conftest import ROOT, small_config, stop_group

sys.path.insert(0, str(ROOT / "scripts"))
from landing_replay.quantities import si_number  # noqa: E402  (the readout's number format)

REPLAY = ROOT / "scripts" / "replay"
RERUN = pathlib.Path(sys.executable).parent / "rerun"
#: The viewer binary the `rerun` entry script runs (rerun_cli/__main__.py).
RERUN_BINARY = pathlib.Path(importlib.util.find_spec("rerun_cli").submodule_search_locations[0]) / "rerun"
DT_NS = 5_000_000

#: The time-series panels and, per panel, the topics that feed it (one entity each).
PANEL_FEEDS = {
    "gear": ["gear"], "water": ["loads"], "deck": ["floating_beam", "gear"],
    "moment": ["floating_beam", "gear", "loads"], "aircraft": ["landing_beam", "gear"], "pressure": ["pressure"],
    "acceleration": ["landing_beam", "gear"], "shear": ["gear"],
}
DIFFERENCES = ["F_i", "F_d", "T_d", "W_mid", "p_mid", "compression", "z_mid", "M_mid", "a_landing", "energy_total"]
DRAWN = ("water", "free_surface", "floating_beam", "landing_beam", "gear", "ruler", "scale")
ENTITIES = (
    {f"{view}/{e}" for view in ("side", "closeup") for e in DRAWN}  # the close-up: a 1 m aircraft on a 15 m deck
    | {"pressure/p_d", "energy/terms", "energy/balance", "modal/q", "modal/Q", "run"}
    | {f"series/{p}/{t}" for p, topics in PANEL_FEEDS.items() for t in topics}
    | {f"design/{q}/{k}" for q in ("moment", "acceleration") for k in ("now", "max", "min", "axis", "ticks")}
    # under each gear unit (format 3)
    | {f"design/{q}/{k}" for q in ("moment", "acceleration") for k in ("units", "unit_max", "unit_min", "readout")}
)
#: Entities that hold no per-step data.
STATIC = {"side/water", "side/ruler", "side/scale", "closeup/water", "closeup/scale", "run"}


# --------------------------------------------------------------------------
# Helpers


def replay(*args, env=None, timeout=120):
    environment = dict(os.environ, LANDING_REPLAY_PYTHON=sys.executable)
    if env:
        environment.update(env)
    return subprocess.run([str(REPLAY), *map(str, args)], capture_output=True, text=True, env=environment,
                          timeout=timeout)


def archive_messages(path):
    """topic → list of decoded messages, in log-time order (the stock indexed reader)."""
    out = {}
    with open(path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages(log_time_order=True):
            out.setdefault(channel.topic, []).append(json.loads(message.data))
    return out


def archive_metadata(path):
    with open(path, "rb") as f:
        reader = make_reader(f)
        return {m.name: m.metadata for m in reader.iter_metadata()}, json.loads(
            next(iter(reader.iter_attachments())).data)


class Entity:
    def __init__(self):
        self.static = {}
        self.parts = []

    def finish(self):
        self.step = np.concatenate([p["step"].to_numpy() for p in self.parts]) if self.parts else np.zeros(0, int)
        self.sim_time = (np.concatenate([p["sim_time"].to_numpy().astype("timedelta64[ns]").astype(np.int64)
                                         for p in self.parts]) if self.parts else np.zeros(0, int))
        order = np.argsort(self.step, kind="stable")
        self.order = order
        self.step, self.sim_time = self.step[order], self.sim_time[order]

    def column(self, name):
        values = []
        for p in self.parts:
            values += p[name].to_pylist()
        return [values[i] for i in self.order]

    def scalars(self):
        return np.array(self.column("Scalars:scalars"), dtype=np.float64)


def load(rrd):
    """Entity path (without the leading /) → Entity, from the recording in `rrd`."""
    from rerun.chunk import RrdReader

    reader = RrdReader(rrd)
    entities = {}
    for chunk in reader.stream():
        path = chunk.entity_path.lstrip("/")
        if path.startswith("__"):
            continue
        e = entities.setdefault(path, Entity())
        batch = chunk.to_record_batch()
        cols = {f.name: batch.column(i) for i, f in enumerate(batch.schema) if not f.name.startswith("rerun.")}
        if chunk.is_static:
            e.static.update({k: v.to_pylist()[-1] for k, v in cols.items()})
        else:
            e.parts.append(cols)
    for e in entities.values():
        e.finish()
    return entities


def views(rrd):
    """The blueprint's views: (class, name, origin, contents queries), and whether there is a blueprint."""
    from rerun.chunk import RrdReader

    reader = RrdReader(rrd)
    blueprints = reader.blueprints()
    assert len(blueprints) == 1, "the .rrd carries one blueprint"
    found, contents = {}, {}
    for chunk in reader.stream(store=blueprints[0]):
        batch = chunk.to_record_batch()
        cols = {f.name: batch.column(i).to_pylist()[-1] for i, f in enumerate(batch.schema)
                if f.name.split(":")[0] in ("ViewBlueprint", "ViewContents")}
        path = chunk.entity_path
        if re.fullmatch(r"/view/[^/]+", path) and "ViewBlueprint:class_identifier" in cols:
            found[path] = (cols["ViewBlueprint:class_identifier"][0], cols["ViewBlueprint:display_name"][0],
                           cols["ViewBlueprint:space_origin"][0])
        elif path.endswith("/ViewContents") and "ViewContents:query" in cols:
            contents[path[: -len("/ViewContents")]] = cols["ViewContents:query"]
    return [(cls, name, origin, contents.get(p, [])) for p, (cls, name, origin) in found.items()]


def factor_of(view_list, view="Side view"):
    """The deflection factor a side view's (or the close-up's) title states."""
    names = [n for c, n, o, q in view_list if c == "2D" and n.startswith(view)]
    m = re.search(r"deflections ×([0-9.e+]+)", names[0])
    assert m, names
    return float(m.group(1))


def bending_factor_of(view_list, view="Side view"):
    """The factor on the aircraft's bending: stated where it differs from the deflections'."""
    names = [n for c, n, o, q in view_list if c == "2D" and n.startswith(view)]
    m = re.search(r"aircraft bending ×([0-9.e+]+)", names[0])
    return float(m.group(1)) if m else factor_of(view_list, view)


def line_fit(x, w):
    """w less its least-squares line over x (trapezoid weights): the elastic part."""
    x = np.asarray(x, float)
    weight = np.zeros_like(x)
    weight[:-1] += 0.5 * np.diff(x)
    weight[1:] += 0.5 * np.diff(x)
    a = np.stack([np.ones_like(x), x], axis=1) * np.sqrt(weight)[:, None]
    coef, *_ = np.linalg.lstsq(a, np.asarray(w) * np.sqrt(weight), rcond=None)
    return np.asarray(w) - np.stack([np.ones_like(x), x], axis=1) @ coef


def deck_samples(mesh, fb):
    """X of the floating beam's samples, sorted, and W there (one /floating_beam message)."""
    centres = [0.5 * (mesh["start_x"][i] + mesh["end_x"][i]) for i in mesh["interface"]]
    x = np.array(centres + list(mesh["floating_points"]))
    order = np.argsort(x, kind="stable")
    return x[order], np.array(fb["w_centres"] + fb["w_points"])[order], order


def one_line_error(out, path, *words):
    assert "Traceback" not in out.stderr, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert lines[0].startswith("replay: ") and str(path) in lines[0], lines[0]
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


# --------------------------------------------------------------------------
# Fixtures


@pytest.fixture(scope="module")
def rrd(small_archive, tmp_path_factory):
    out = tmp_path_factory.mktemp("replay") / "small.rrd"
    done = replay(small_archive, "--save", out)
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    return out


@pytest.fixture(scope="module")
def loaded(rrd):
    return load(rrd)


@pytest.fixture(scope="module")
def other_archive(binary, tmp_path_factory):
    """The small run with half the gear damping: a second solver result to compare."""
    tmp = tmp_path_factory.mktemp("other")
    config = json.loads(small_config(tmp).read_text())
    config["gear"]["damping"] = 5000.0
    path = tmp / "other.json"
    path.write_text(json.dumps(config))
    out = tmp / "other.mcap"
    subprocess.run([binary, "run", path, "-o", out, "-q"], check=True)
    return out


@pytest.fixture(scope="module")
def multi_chunk_archive(binary, tmp_path_factory):
    """2 s on a 300-element-a-side surface: many chunks, so a cut keeps some."""
    tmp = tmp_path_factory.mktemp("multi")
    config = json.loads(small_config(tmp).read_text())
    config["water"]["free_surface_elements_per_side"] = 300
    config["time"]["end"] = 2.0
    path = tmp / "multi.json"
    path.write_text(json.dumps(config))
    out = tmp / "multi.mcap"
    subprocess.run([binary, "run", path, "-o", out, "-q"], check=True)
    return out


# --------------------------------------------------------------------------
# One run to .rrd


def test_replay_to_rrd_passes_rerun_verify(rrd):
    out = subprocess.run([str(RERUN), "rrd", "verify", str(rrd)], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "without error" in (out.stdout + out.stderr)


def test_rrd_has_the_entities_and_every_step_on_both_timelines(loaded, small_archive):
    assert set(loaded) == ENTITIES
    steps = [m["step"] for m in archive_messages(small_archive)["/gear"]]
    assert len(steps) == 51
    for path, e in loaded.items():
        if path in STATIC or path.endswith("/axis") or path.endswith("/ticks"):
            assert not e.parts, path  # static only
            continue
        assert list(e.step) == steps, path  # one time point per archived step on `step`
        assert list(e.sim_time) == [s * DT_NS for s in steps], path  # sim_time = step × Δt, in ns


def test_series_equal_the_archive_in_si_units(loaded, small_archive):
    msgs = archive_messages(small_archive)
    gear, loads, fb = msgs["/gear"], msgs["/loads"], msgs["/floating_beam"]
    pressure, energy, lb = msgs["/pressure"], msgs["/energy"], msgs["/landing_beam"]
    f_i = loaded["series/gear/gear"].scalars()
    assert f_i.shape == (51, 3), "force, spring, damper; one unit: no column of its own"
    for col, field in enumerate(("force", "spring", "damper")):
        assert list(f_i[:, col]) == [m[field] for m in gear], field
    for col, field in enumerate(("fd", "fd_hydrodynamic", "fd_hydrostatic")):
        assert list(loaded["series/water/loads"].scalars()[:, col]) == [m[field] for m in loads]
    assert list(loaded["series/moment/loads"].scalars()[:, 0]) == [m["td"] for m in loads]
    assert list(loaded["series/moment/floating_beam"].scalars()[:, 0]) == [m["moment_mid"] for m in fb]
    assert list(loaded["series/moment/gear"].scalars()[:, 0]) == [m["unit_deck_moment"][0] for m in gear]
    assert list(loaded["series/deck/floating_beam"].scalars()[:, 0]) == [m["w_mid"] for m in fb]
    assert list(loaded["series/deck/gear"].scalars()[:, 0]) == [m["unit_deck_w"][0] for m in gear]
    assert list(loaded["series/pressure/pressure"].scalars()[:, 0]) == [m["mid"] for m in pressure]
    assert list(loaded["series/aircraft/landing_beam"].scalars()[:, 0]) == [m["w_centre"] for m in lb]
    assert list(loaded["series/aircraft/gear"].scalars()[:, 0]) == [m["unit_compression"][0] for m in gear]
    assert list(loaded["series/acceleration/landing_beam"].scalars()[:, 0]) == [m["w_ddot_centre"] for m in lb]
    shear = loaded["series/shear/gear"].scalars()
    assert list(shear[:, 0]) == [m["unit_deck_shear_left"][0] for m in gear]
    assert list(shear[:, 1]) == [m["unit_deck_shear_right"][0] for m in gear]
    # V jumps by the unit's force across it.
    np.testing.assert_allclose(shear[:, 1] - shear[:, 0], [m["unit_force"][0] for m in gear],
                               atol=1e-9 * max(abs(m["unit_force"][0]) for m in gear))
    terms = loaded["energy/terms"].scalars()
    assert list(terms[:, 0]) == [m["kinetic"] for m in energy]
    assert list(loaded["energy/balance"].scalars()[:, 1]) == [m["residual"] for m in energy]
    assert list(loaded["modal/Q"].scalars()[20]) == msgs["/modal"][20]["Q"]
    assert loaded["series/gear/gear"].static["SeriesLines:names"] == ["F_i, every unit", "spring K e", "damper C ė"]


def test_paper_scales_divide_every_panel_by_the_papers_scales(small_archive, tmp_path):
    out = tmp_path / "paper.rrd"
    done = replay(small_archive, "--save", out, "--paper-scales")
    assert done.returncode == 0, done.stderr
    got = load(out)
    msgs = archive_messages(small_archive)
    sc = msgs["/mesh"][0]["scales"]
    g = msgs["/mesh"][0]["gravity"]
    # Each panel's values over its scale: the archive's own scaled fields, to round-off.
    np.testing.assert_allclose(got["series/gear/gear"].scalars()[:, 0], [m["force_over_f0"] for m in msgs["/gear"]],
                               rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(got["series/moment/loads"].scalars()[:, 0], [m["td_over_t0"] for m in msgs["/loads"]],
                               rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(got["series/deck/floating_beam"].scalars()[:, 0],
                               [m["w_mid_over_d"] for m in msgs["/floating_beam"]], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(got["series/pressure/pressure"].scalars()[:, 0],
                               [m["mid_over_p0"] for m in msgs["/pressure"]], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(got["series/acceleration/landing_beam"].scalars()[:, 0],
                               [m["w_ddot_centre_over_g"] for m in msgs["/landing_beam"]], rtol=1e-12, atol=1e-15)
    (tensor,) = got["pressure/p_d"].column("BarChart:values")[17]
    np.testing.assert_allclose(tensor["buffer"], np.array(msgs["/pressure"][17]["total"]) / sc["pressure"], rtol=1e-12)
    a = np.array([m["w_ddot_centres"] + m["w_ddot_points"] for m in msgs["/floating_beam"]]) / g
    assert np.abs(a).max() > 0
    names = {n for _, n, _, _ in views(out)}
    assert {"Gear force (÷F₀)", "Moments (÷T₀)", "Pressure at the middle (÷p₀)", "Deck deflection (÷d)",
            "Accelerations (÷g)", "Deck bending moment M (÷T₀)"} <= names, names
    assert "**Units: the paper's scales**" in got["run"].static["TextDocument:text"][0]


def test_pressure_profile_per_step_along_the_beam(loaded, small_archive):
    msgs = archive_messages(small_archive)
    mesh = msgs["/mesh"][0]
    bars = loaded["pressure/p_d"]
    values = bars.column("BarChart:values")
    assert len(values) == 51
    for k in (0, 17, 50):
        (tensor,) = values[k]
        assert tensor["shape"] == [len(mesh["interface"])]
        assert tensor["buffer"] == msgs["/pressure"][k]["total"]  # Pa
    centres = [0.5 * (mesh["start_x"][i] + mesh["end_x"][i]) for i in mesh["interface"]]
    assert bars.static["BarChart:abscissa"][0]["buffer"] == centres


def check_drawing(loaded, view, msgs, f, fa, k, follow=False):
    """One step of a side view or the close-up, against the archive: the
    geometry to scale, W and η ×f, the aircraft's bending ×fa, every leg at
    its true length standing on the deck as drawn."""
    mesh = msgs["/mesh"][0]
    d, h = mesh["draft"], mesh["thickness"]
    lb, gear, fb = msgs["/landing_beam"][k], msgs["/gear"][k], msgs["/floating_beam"][k]
    shift = lb["x_centre"] if follow else 0.0
    xs, w, _ = deck_samples(mesh, fb)
    (outline,) = loaded[f"{view}/floating_beam"].column("LineStrips2D:strips")[k]
    outline = np.array(outline)
    n = len(xs)
    top, bottom = outline[:n], outline[n:2 * n][::-1]
    np.testing.assert_allclose(top[:, 0], xs - shift, rtol=1e-6, atol=1e-5)
    np.testing.assert_allclose(top[:, 1], -(-d + h + f * w), rtol=1e-6, atol=1e-6)
    # The deck's thickness is drawn to scale whatever the factor.
    np.testing.assert_allclose(bottom[:, 1] - top[:, 1], h, rtol=1e-5)
    # The aircraft: its bending (displacement less its least-squares line) ×fa.
    (strip,) = loaded[f"{view}/landing_beam"].column("LineStrips2D:strips")[k]
    strip = np.array(strip)
    xl = np.array(mesh["landing_points"])
    np.testing.assert_allclose(strip[:, 0], lb["x_centre"] + xl - shift, rtol=1e-6, atol=1e-5)
    bent = line_fit(xl, np.array(lb["w"]))
    np.testing.assert_allclose(line_fit(xl, -strip[:, 1]), fa * bent, atol=1e-5 * max(1.0, fa * np.abs(bent).max()))
    # Each leg: from the drawn aircraft at its x̄, its true length (free − compression) down,
    # onto the drawn deck (the contact's own 2e-4 m, ×f).
    legs = loaded[f"{view}/gear"].column("LineStrips2D:strips")[k]
    for u, unit in enumerate(mesh["gear_units"]):
        seg = np.array(legs[u])
        assert seg[0, 0] == seg[1, 0] == pytest.approx(gear["unit_x_contact"][u] - shift, abs=1e-5)
        attach = np.interp(unit["position"], xl, -strip[:, 1])
        assert -seg[0, 1] == pytest.approx(attach, abs=1e-5)
        length = unit["free_length"] - gear["unit_compression"][u]
        assert seg[1, 1] - seg[0, 1] == pytest.approx(length, rel=1e-5)
        if gear["unit_in_contact"][u]:
            assert -seg[1, 1] == pytest.approx(-d + h + f * gear["unit_deck_w"][u], abs=2e-4 * f + 1e-5)


def test_side_view_draws_the_geometry_to_scale_and_the_deflections_times_its_factor(loaded, rrd, small_archive):
    msgs = archive_messages(small_archive)
    mesh = msgs["/mesh"][0]
    found = views(rrd)
    f, fa = factor_of(found), bending_factor_of(found)
    # Auto: nice 1-2-5 numbers, stated in the run document too.
    for x in (f, fa):
        assert x >= 1 and x / 10 ** np.floor(np.log10(x)) in (1, 2, 5)
    assert fa <= f
    assert f"deflections ×{f:g}" in loaded["run"].static["TextDocument:text"][0]
    # The largest deflection is drawn at about a twentieth of the view's width (2 L here), at most.
    fb = msgs["/floating_beam"]
    peak = max(max(abs(x) for x in m["w_centres"] + m["w_points"]) for m in fb)
    assert f * peak <= 0.05 * 2 * mesh["floating_length"] * (1 + 1e-9)
    for k in (0, 30, 50):
        check_drawing(loaded, "side", msgs, f, fa, k)
    # The free surface: two strips (left, right of the platform) of −f η.
    k = 30
    fs = loaded["side/free_surface"].column("LineStrips2D:strips")[k]
    assert len(fs) == 2
    x = np.array([p[0] for s in fs for p in s])
    assert (np.abs(x) > mesh["floating_length"] / 2).all()
    eta = np.array(msgs["/free_surface"][k]["eta"])
    fs_centres = np.array([0.5 * (mesh["start_x"][i] + mesh["end_x"][i]) for i in mesh["free_surface"]])
    near = np.abs(fs_centres) <= mesh["floating_length"]  # L/2 + the default reach L/2
    np.testing.assert_allclose([p[1] for s in fs for p in s], -f * eta[near], rtol=1e-6, atol=1e-9)
    # The ruler: X in metres, round values.
    ruler = loaded["side/ruler"].static
    assert "0 m" in ruler["Points2D:labels"] and all(t.endswith(" m") for t in ruler["Points2D:labels"])


def test_close_up_follows_the_aircraft_on_a_long_deck(loaded, rrd, small_archive):
    msgs = archive_messages(small_archive)
    found = views(rrd)
    [name] = [n for c, n, o, q in found if n.startswith("Close-up")]
    assert {o for c, n, o, q in found if n == name} == {"/closeup"}
    f, fa = factor_of(found, "Close-up"), bending_factor_of(found, "Close-up")
    assert f < factor_of(found), "a narrower view: a smaller factor"
    for k in (0, 30, 50):
        check_drawing(loaded, "closeup", msgs, f, fa, k, follow=True)
    # The ruler moves with the deck: the deck's own X, at X − X_C.
    marks = loaded["closeup/ruler"]
    labels = marks.static["Points2D:labels"]
    for k in (0, 50):
        x_c = msgs["/landing_beam"][k]["x_centre"]
        pos = np.array(marks.column("Points2D:positions")[k])
        np.testing.assert_allclose(pos[:, 0] + x_c, [float(t.split()[0]) for t in labels], atol=1e-5)


def test_no_close_up_when_the_aircraft_spans_much_of_the_deck(binary, tmp_path):
    config = json.loads(small_config(tmp_path).read_text())
    config["floating_beam"]["length"] = 3.0  # a 1 m aircraft on a 3 m deck
    config["touchdown"].update(x=-0.5, vx=0.5, ax=0.0)
    config["time"]["end"] = 0.05
    path = tmp_path / "short.json"
    path.write_text(json.dumps(config))
    archive = tmp_path / "short.mcap"
    subprocess.run([binary, "run", path, "-o", archive, "-q"], check=True)
    out = tmp_path / "short.rrd"
    done = replay(archive, "--save", out)
    assert done.returncode == 0, done.stderr
    assert not any(p.startswith("closeup/") for p in load(out))
    assert not any(n.startswith("Close-up") for _, n, _, _ in views(out))


def test_blueprint_is_present_and_names_the_views(rrd):
    found = views(rrd)
    names = {name for _, name, _, _ in found}
    kinds = {name: cls for cls, name, _, _ in found}
    side = [n for n in names if n.startswith("Side view: deflections ×")]
    assert len(side) == 1 and kinds[side[0]] == "2D"
    assert kinds["Pressure p_d along the beam [Pa], X [m]"] == "BarChart"
    for title in ("Gear force [N/m]", "Water force on the deck [N/m]", "Deck deflection [m]", "Moments [N m/m]",
                  "Aircraft and gear [m]", "Pressure at the middle [Pa]", "Accelerations [m/s²]",
                  "Deck shear force beside each unit [N/m]", "Energy terms [J/m]", "Energy total and residual [J/m]"):
        assert kinds[title] == "TimeSeries", title
    # Eight grouped panels, each over its entities.
    panels = {n: q for c, n, o, q in found if c == "TimeSeries" and not n.startswith(("Energy", "Landing", "Floating"))}
    assert len(panels) == 8
    assert any("/series/moment/**" in q for q in panels["Moments [N m/m]"]), panels["Moments [N m/m]"]
    assert kinds["Run"] == "TextDocument"
    origins = {name: origin for _, name, origin, _ in found}
    assert origins[side[0]] == "/side" and origins["Run"] == "/run"


def view_properties(rrd):
    """View name → {archetype: {component: value}} of its blueprint properties (ScalarAxis, PlotLegend, …)."""
    from rerun.chunk import RrdReader

    reader = RrdReader(rrd)
    names, props = {}, {}
    for chunk in reader.stream(store=reader.blueprints()[0]):
        batch = chunk.to_record_batch()
        vals = {f.name: batch.column(i).to_pylist()[-1] for i, f in enumerate(batch.schema)
                if ":" in f.name and not f.name.startswith("rerun.")}
        parts = chunk.entity_path.split("/")
        if len(parts) == 3 and "ViewBlueprint:display_name" in vals:
            names[parts[2]] = vals["ViewBlueprint:display_name"][0]
        elif len(parts) == 4 and parts[1] == "view":
            props.setdefault(parts[2], {})[parts[3]] = vals
    return {names[k]: v for k, v in props.items() if k in names}


def test_time_series_panels_keep_the_legend_above_the_curves(rrd, loaded):
    """Each panel's vertical range puts the data in its lower part and leaves
    the top, where the legend is (top left), to the legend's lines."""
    props = view_properties(rrd)
    for title, entities in (("Gear force [N/m]", ["series/gear/gear"]),
                            ("Moments [N m/m]", ["series/moment/floating_beam", "series/moment/gear",
                                                 "series/moment/loads"])):
        values = np.concatenate([loaded[e].scalars().ravel() for e in entities])
        lines = sum(len(loaded[e].static["SeriesLines:names"]) for e in entities)
        lo, hi = values.min(), values.max()
        (r0, r1), = props[title]["ScalarAxis"]["ScalarAxis:range"]
        assert r0 < lo and r1 > hi + 0.1 * lines * (hi - lo), (title, r0, r1, lo, hi)
        assert props[title]["PlotLegend"]["PlotLegend:corner"] == [1]  # LeftTop
        assert props[title]["PlotLegend"]["PlotLegend:visible"] == [True]


def test_design_panels_hold_the_moment_now_and_its_running_envelope(loaded, rrd, small_archive):
    msgs = archive_messages(small_archive)
    mesh = msgs["/mesh"][0]
    centres = [0.5 * (mesh["start_x"][i] + mesh["end_x"][i]) for i in mesh["interface"]]
    x = np.array(centres + list(mesh["floating_points"]))
    order = np.argsort(x, kind="stable")
    fb = msgs["/floating_beam"]
    moment = np.array([m["moment_centres"] + m["moment_points"] for m in fb])[:, order]
    acc = np.array([m["w_ddot_centres"] + m["w_ddot_points"] for m in fb])[:, order]
    names = {n: c for c, n, _, _ in views(rrd)}
    assert names["Deck bending moment M [N m/m]"] == names["Deck acceleration Ẅ [m/s²]"] == "2D"
    for entity, values, unit in (("moment", moment, "N m/m"), ("acceleration", acc, "m/s²")):
        # One factor maps the panel's unit to the screen: the run's peak at most at a quarter of the beam's length.
        (strip,) = loaded[f"design/{entity}/now"].column("LineStrips2D:strips")[23]
        i = int(np.argmax(np.abs(values[23])))
        f = -np.array(strip)[i, 1] / values[23][i]
        assert 0 < f * np.abs(values).max() <= mesh["floating_length"] / 4 * (1 + 1e-6)
        for k in (0, 23, 50):
            for key, want in (("now", values[k]), ("max", values[: k + 1].max(axis=0)),
                              ("min", values[: k + 1].min(axis=0))):
                (strip,) = loaded[f"design/{entity}/{key}"].column("LineStrips2D:strips")[k]
                strip = np.array(strip)
                np.testing.assert_allclose(strip[:, 0], x[order], rtol=1e-6)
                np.testing.assert_allclose(strip[:, 1], -f * want, rtol=1e-5, atol=1e-6 * f * np.abs(values).max())
        # The axes: X in metres, and values in the panel's unit where they are drawn.
        ticks = loaded[f"design/{entity}/ticks"].static
        labels, pos = ticks["Points2D:labels"], np.array(ticks["Points2D:positions"])
        assert "0 m" in labels
        valued = [(t, p) for t, p in zip(labels, pos) if t.endswith(unit)]
        assert len(valued) >= 3
        for t, p in valued:
            number = float(t.split()[0].replace("−", "-"))
            scale = {"k": 1e3, "M": 1e6, "G": 1e9, "m": 1e-3}.get(t.split()[1][0], 1.0) if entity == "moment" else 1.0
            assert p[1] == pytest.approx(-f * number * scale, rel=1e-2, abs=1e-6 * f * np.abs(values).max())
    text = loaded["run"].static["TextDocument:text"][0]
    assert "## Design extremes (from /summary)" in text
    assert "| floating | moment | max |" in text


def test_design_panels_mark_each_unit_now_and_its_extremes_so_far(loaded, rrd, small_archive):
    """Under the gear (format 3): in both design panels a marker at the unit's
    contact point with its value now, markers at its largest and smallest so
    far where they occurred, and a readout of the numbers."""
    msgs = archive_messages(small_archive)
    gear = msgs["/gear"]
    x = np.array([m["unit_x_contact"][0] for m in gear])
    for entity, field, unit in (("moment", "unit_deck_moment", "N m/m"), ("acceleration", "unit_deck_w_ddot", "m/s²")):
        v = np.array([m[field][0] for m in gear])
        (now,) = loaded[f"design/{entity}/units"].column("Points2D:positions")[23]
        f = -now[1] / v[23]
        assert f > 0
        for k in (0, 23, 50):
            (now,) = loaded[f"design/{entity}/units"].column("Points2D:positions")[k]
            np.testing.assert_allclose(now, [x[k], -f * v[k]], rtol=1e-6, atol=1e-9)
            i = int(np.argmax(v[: k + 1]))  # the first step reaching the largest so far
            (top,) = loaded[f"design/{entity}/unit_max"].column("Points2D:positions")[k]
            np.testing.assert_allclose(top, [x[i], -f * v[i]], rtol=1e-6, atol=1e-9)
            j = int(np.argmin(v[: k + 1]))
            (low,) = loaded[f"design/{entity}/unit_min"].column("Points2D:positions")[k]
            np.testing.assert_allclose(low, [x[j], -f * v[j]], rtol=1e-6, atol=1e-9)
            (text,) = loaded[f"design/{entity}/readout"].column("Points2D:labels")[k]
            assert text == f"gear: {si_number(v[k], unit)} (max {si_number(v[i], unit)} at {i * 0.005:.4g} s)", text
    names = {n: c for c, n, _, _ in views(rrd)}
    # The attached gear has no contact events: no panel for them.
    assert "Gear contact events" not in names
    text = loaded["run"].static["TextDocument:text"][0]
    assert "## Under each gear unit (from /summary)" in text and "| gear | M [N] |" in text
    assert "## Gear contact events" not in text


def test_a_version_1_archive_replays_without_the_design_panels(version_1_archive, tmp_path):
    out = tmp_path / "v1.rrd"
    done = replay(version_1_archive, "--save", out)
    assert done.returncode == 0, done.stderr
    got = load(out)
    assert not any(p.startswith("design/") for p in got)
    assert "series/deck/floating_beam" in got and "series/moment/floating_beam" not in got
    assert "series/aircraft/gear" in got, "format 1's one compression"
    assert not any(n.startswith("Deck bending moment") for _, n, _, _ in views(out))


def test_run_document_holds_the_metadata_and_config(loaded, small_archive):
    text = loaded["run"].static["TextDocument:text"][0]
    assert loaded["run"].static["TextDocument:media_type"][0] == "text/markdown"
    metadata, config = archive_metadata(small_archive)
    for key, value in metadata["landing-fsi"].items():
        assert f"| {key} | {value} |" in text
    block = text.split("```json\n", 1)[1].split("\n```", 1)[0]
    assert json.loads(block) == config
    assert "Ended** completed after 50 of 50 steps" in text


def test_every_and_time_window(small_archive, tmp_path):
    out = tmp_path / "window.rrd"
    done = replay(small_archive, "--save", out, "--every", 5, "--from", 0.05, "--to", 0.2)
    assert done.returncode == 0, done.stderr
    got = load(out)
    assert list(got["series/water/loads"].step) == [10, 15, 20, 25, 30, 35, 40]
    assert list(got["side/landing_beam"].step) == [10, 15, 20, 25, 30, 35, 40]
    empty = replay(small_archive, "--save", tmp_path / "none.rrd", "--from", 9, "--to", 10)
    assert empty.returncode == 2
    one_line_error(empty, small_archive, "no archived step in the window")


def test_exaggerate_sets_the_stated_factor(small_archive, tmp_path):
    out = tmp_path / "x7.rrd"
    done = replay(small_archive, "--save", out, "--exaggerate", 7)
    assert done.returncode == 0, done.stderr
    found = views(out)
    # Every deflection ×7 in both views, the aircraft's bending too; the geometry still to scale.
    assert factor_of(found) == bending_factor_of(found) == 7
    assert factor_of(found, "Close-up") == bending_factor_of(found, "Close-up") == 7
    got, msgs = load(out), archive_messages(small_archive)
    for k in (12, 40):
        check_drawing(got, "side", msgs, 7, 7, k)
        check_drawing(got, "closeup", msgs, 7, 7, k, follow=True)
    assert "set by --exaggerate" in got["run"].static["TextDocument:text"][0]


# --------------------------------------------------------------------------
# Two runs


def test_compare_puts_both_runs_under_prefixes_with_differences(small_archive, other_archive, tmp_path):
    out = tmp_path / "compare.rrd"
    done = replay(small_archive, "--compare", other_archive, "--save", out)
    assert done.returncode == 0, done.stderr
    verify = subprocess.run([str(RERUN), "rrd", "verify", str(out)], capture_output=True, text=True)
    assert verify.returncode == 0, verify.stderr
    got = load(out)
    expected = ({f"a/{e}" for e in ENTITIES} | {f"b/{e}" for e in ENTITIES}
                | {f"diff/series/{d}" for d in DIFFERENCES} | {"diff/run"})
    assert set(got) == expected
    a, b = archive_messages(small_archive), archive_messages(other_archive)
    fa = np.array([m["force"] for m in a["/gear"]])
    fb = np.array([m["force"] for m in b["/gear"]])
    assert not np.array_equal(fa, fb), "the runs differ"
    assert list(got["a/series/gear/gear"].scalars()[:, 0]) == list(fa)
    assert list(got["b/series/gear/gear"].scalars()[:, 0]) == list(fb)
    diff = got["diff/series/F_i"]
    assert list(diff.step) == list(range(51))
    assert list(diff.scalars()[:, 0]) == list(fb - fa)  # N/m
    wa = np.array([m["w_mid"] for m in a["/floating_beam"]])
    wb = np.array([m["w_mid"] for m in b["/floating_beam"]])
    assert list(got["diff/series/W_mid"].scalars()[:, 0]) == list(wb - wa)
    assert "gear.damping | 10000.0 | 5000.0" in got["diff/run"].static["TextDocument:text"][0]
    found = views(out)
    names = {n for _, n, _, _ in found}
    assert any(n.startswith("Side view a (") for n in names) and any(n.startswith("Side view b (") for n in names)
    assert "Δ gear force F_i [N/m] (b − a)" in names
    both = [q for _, n, _, q in found if n == "Gear force [N/m]"][0]
    assert {x.split()[-1] for x in both} == {"/a/series/gear/**", "/b/series/gear/**"}, both


def test_compare_at_common_times_only(small_archive, binary, tmp_path):
    config = json.loads(small_config(tmp_path).read_text())
    config["time"]["end"] = 0.1  # 20 steps: the common part of the two runs
    path = tmp_path / "short.json"
    path.write_text(json.dumps(config))
    short = tmp_path / "short.mcap"
    subprocess.run([binary, "run", path, "-o", short, "-q"], check=True)
    out = tmp_path / "common.rrd"
    done = replay(small_archive, "--compare", short, "--save", out)
    assert done.returncode == 0, done.stderr
    got = load(out)
    assert list(got["diff/series/F_d"].step) == list(range(21))
    assert got["diff/series/F_d"].static["SeriesLines:names"] == ["Δ water force F_d [N/m] (b − a)"]
    assert np.allclose(got["diff/series/F_d"].scalars()[:, 0], 0.0), "the same run over its first 20 steps"


# --------------------------------------------------------------------------
# Files that cannot be replayed, and one that is cut short


def _rewrite(src, dst, *, profile="landing-fsi", metadata=None, drop_metadata=False, topics=None):
    """Copy an archive record by record with the stock writer, changing what is asked."""
    with open(src, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        md = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        att = list(reader.iter_attachments())
        msgs = list(reader.iter_messages())
    with open(dst, "wb") as out:
        w = Writer(out)
        w.start(profile=profile, library="test")
        schema_ids = {sid: w.register_schema(s.name, s.encoding, s.data) for sid, s in summary.schemas.items()}
        channel_ids = {}
        for cid, c in summary.channels.items():
            topic = c.topic if topics is None else topics.get(c.topic, c.topic)
            channel_ids[cid] = w.register_channel(topic, c.message_encoding, schema_ids[c.schema_id])
        if not drop_metadata:
            for name, values in md.items():
                w.add_metadata(name, {**values, **(metadata or {})})
        for a in att:
            w.add_attachment(a.create_time, a.log_time, a.name, a.media_type, a.data)
        for _, c, m in msgs:
            w.add_message(channel_ids[c.id], m.log_time, m.data, m.publish_time)
        w.finish()
    return dst


def _foreign(dst):
    with open(dst, "wb") as out:
        w = Writer(out)
        w.start(profile="ros1", library="test")
        sid = w.register_schema("Pose", "jsonschema", b"{}")
        cid = w.register_channel("/pose", "json", sid)
        w.add_message(cid, 0, b'{"x": 1}', 0)
        w.finish()
    return dst


def _write(path, data):
    path.write_bytes(data)
    return path


BAD = {
    "missing": (lambda src, p: p / "nope.mcap", "no such file"),
    "directory": (lambda src, p: p, "is a directory"),
    "empty": (lambda src, p: _write(p / "empty.mcap", b""), "empty file"),
    "not mcap": (lambda src, p: _write(p / "text.mcap", b"t,x\n0,1\n"), "not an MCAP file"),
    "foreign mcap": (lambda src, p: _foreign(p / "ros.mcap"), "not a landing-fsi archive (MCAP profile 'ros1')"),
    "no metadata": (lambda src, p: _rewrite(src, p / "bare.mcap", drop_metadata=True),
                    "not a landing-fsi archive (no 'landing-fsi' metadata record)"),
    "format version 5": (lambda src, p: _rewrite(src, p / "v5.mcap", metadata={"format_version": "5"}),
                         "archive format version 5; this replay reads versions 1, 2, 3 and 4"),
    "truncated before any step": (
        lambda src, p: _write(p / "cut.mcap", src.read_bytes()[:5000]),
        "truncated"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_a_file_that_cannot_be_replayed_is_one_line_and_exit_2(case, small_archive, tmp_path):
    make, words = BAD[case]
    bad = make(small_archive, tmp_path)
    out = replay(bad, "--save", tmp_path / "out.rrd")
    assert out.returncode == 2, (out.returncode, out.stderr)
    one_line_error(out, bad, words)
    assert not (tmp_path / "out.rrd").exists(), "nothing is written for a refused archive"


def test_a_wrong_format_version_in_the_compared_file_is_refused_too(small_archive, tmp_path):
    v5 = _rewrite(small_archive, tmp_path / "v5.mcap", metadata={"format_version": "5"})
    out = replay(small_archive, "--compare", v5, "--save", tmp_path / "out.rrd")
    assert out.returncode == 2
    one_line_error(out, v5, "format version 5")


def _chunks_before(path, cut):
    """topic → archived steps in the chunks that end at or before byte `cut` (the stock stream reader)."""
    steps = {}
    with open(path, "rb") as f:
        channels = {}
        for record in StreamReader(f, emit_chunks=True).records:
            if type(record).__name__ == "Channel":  # channels may precede the chunks or be inside them
                channels[record.id] = record.topic
            if not isinstance(record, Chunk):
                continue
            if f.tell() > cut:
                break
            for r in breakup_chunk(record):
                if type(r).__name__ == "Channel":
                    channels[r.id] = r.topic
                elif isinstance(r, Message):
                    steps.setdefault(channels[r.channel_id], []).append(json.loads(r.data)["step"])
    return steps


def test_a_truncated_archive_replays_what_it_holds_and_says_so(multi_chunk_archive, tmp_path):
    with open(multi_chunk_archive, "rb") as f:
        summary = make_reader(f).get_summary()
    gear = next(c.id for c in summary.channels.values() if c.topic == "/gear")
    steps = [c for c in summary.chunk_indexes if gear in c.message_index_offsets]
    last = max(steps, key=lambda c: c.chunk_start_offset)
    cut = last.chunk_start_offset + last.chunk_length // 2  # inside the last chunk of steps, as a killed run leaves it
    cut_file = tmp_path / "killed.mcap"
    cut_file.write_bytes(multi_chunk_archive.read_bytes()[:cut])
    expected = _chunks_before(multi_chunk_archive, cut)
    assert 100 < len(expected["/gear"]) < 401
    out = tmp_path / "killed.rrd"
    done = replay(cut_file, "--save", out)
    assert done.returncode == 3, done.stderr  # what the file holds is replayed, and the exit says it was not all
    assert "Traceback" not in done.stderr
    assert "replayed only what the file holds (exit 3)" in done.stderr.splitlines()[-1]
    note = [line for line in done.stderr.splitlines() if "(truncated)" in line]
    assert len(note) == 1 and str(cut_file) in note[0], done.stderr
    held = len(set().union(*map(set, expected.values())))
    assert f"replaying the {held} steps it holds" in note[0]
    got = load(out)
    assert subprocess.run([str(RERUN), "rrd", "verify", str(out)], capture_output=True).returncode == 0
    assert list(got["series/gear/gear"].step) == expected["/gear"]
    assert list(got["series/water/loads"].step) == expected["/loads"]
    assert list(got["side/free_surface"].step) == expected["/free_surface"]
    full = archive_messages(multi_chunk_archive)["/gear"]
    assert list(got["series/gear/gear"].scalars()[:, 0]) == [m["force"] for m in full[: len(expected["/gear"])]]
    text = got["run"].static["TextDocument:text"][0]
    assert "**Truncated.**" in text and "no `/summary`" in text


def test_a_damaged_chunk_ends_the_replay_there_and_says_so(multi_chunk_archive, tmp_path):
    with open(multi_chunk_archive, "rb") as f:
        chunks = sorted(make_reader(f).get_summary().chunk_indexes, key=lambda c: c.chunk_start_offset)
    bad = chunks[-2]  # the last-but-one chunk: one whole chunk of steps before it, one after
    data = bytearray(multi_chunk_archive.read_bytes())
    middle = bad.chunk_start_offset + bad.chunk_length // 2
    data[middle:middle + 64] = bytes(64)
    damaged = _write(tmp_path / "damaged.mcap", bytes(data))
    expected = _chunks_before(multi_chunk_archive, bad.chunk_start_offset)
    out = tmp_path / "damaged.rrd"
    done = replay(damaged, "--save", out)
    assert done.returncode == 3, done.stderr
    assert "Traceback" not in done.stderr and "(damaged)" in done.stderr, done.stderr
    # Where it stopped: the chunk's place in the file, and the last time replayed.
    [note] = [line for line in done.stderr.splitlines() if "(damaged)" in line]
    assert f"byte {bad.chunk_start_offset}" in note, note
    got = load(out)
    assert list(got["series/gear/gear"].step) == expected["/gear"]
    last = expected["/gear"][-1] * DT_NS / 1e9
    assert f"… {last:g} s" in note, note
    assert "**Damaged.**" in got["run"].static["TextDocument:text"][0]


def test_a_killed_run_replays_whole_steps_from_t0(binary, tmp_path):
    config = json.loads(small_config(tmp_path).read_text())
    config["water"]["free_surface_elements_per_side"] = 200
    config["touchdown"].update(vx=0.0, ax=0.0)
    config["time"]["end"] = 2000.0
    cfg = tmp_path / "long.json"
    cfg.write_text(json.dumps(config))
    killed = tmp_path / "killed.mcap"
    proc = subprocess.Popen([binary, "run", cfg, "-o", killed, "-q"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while not killed.exists() or killed.stat().st_size < 3_000_000:
        assert time.time() < deadline and proc.poll() is None, "the run did not start"
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    out = tmp_path / "killed.rrd"
    done = replay(killed, "--save", out)
    assert done.returncode == 3, done.stderr
    assert "(truncated)" in done.stderr and "replaying the" in done.stderr
    got = load(out)
    steps = list(got["series/water/loads"].step)
    assert len(steps) > 50 and steps == list(range(len(steps)))


# --------------------------------------------------------------------------
# Where the data go


def test_no_viewer_here_says_how_to_save_or_serve(small_archive):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["LANDING_REPLAY_PYTHON"] = sys.executable
    out = subprocess.run([str(REPLAY), str(small_archive)], capture_output=True, text=True, env=env, timeout=60)
    assert out.returncode == 1
    assert "Traceback" not in out.stderr
    assert "cannot start a viewer" in out.stderr
    assert "--save" in out.stderr and "--serve" in out.stderr and "--connect" in out.stderr


@pytest.mark.filterwarnings("ignore:RRD file has no footer")
def test_connect_streams_to_a_viewer_over_grpc(small_archive, tmp_path):
    port = free_port()
    received = tmp_path / "received.rrd"
    # The viewer binary itself, not the `rerun` entry script: the script runs
    # it as a child, which outlived the script when the script was ended
    # (issue 31). Its group is ended as a whole all the same.
    viewer = subprocess.Popen([str(RERUN_BINARY), "--port", str(port), "--save", str(received)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.time() + 30
        while True:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=0.5).close()
                break
            except OSError:
                assert time.time() < deadline and viewer.poll() is None, "the receiving viewer did not start"
                time.sleep(0.1)
        done = replay(small_archive, "--connect", f"rerun+http://127.0.0.1:{port}/proxy")
        assert done.returncode == 0, done.stderr
        # The replay has sent everything (it flushes before it exits); the
        # viewer writes it to its file at its own pace. Wait for the file to
        # hold it all, not for a time that assumes a pace.
        deadline = time.time() + 60
        while True:
            got = _complete(received)
            if got is not None:
                break
            assert time.time() < deadline and viewer.poll() is None, "the viewer did not save what it received"
            time.sleep(0.1)
    finally:
        stop_group(viewer)
    assert ENTITIES <= set(got)
    assert len(got["series/gear/gear"].step) == 51


def _complete(rrd):
    """The recording in `rrd` once it holds every entity and all 51 steps
    of the small run; None while the viewer is still writing it."""
    try:
        got = load(rrd)
    except Exception:  # noqa: BLE001 - not there yet, or its last message half written
        return None
    if ENTITIES <= set(got) and len(got["series/gear/gear"].step) == 51:
        return got
    return None


def _port_free(port):
    with socket.socket() as s:
        try:
            s.bind(("0.0.0.0", port))
            return True
        except OSError:
            return False


def test_serve_hosts_the_web_viewer_until_stopped(small_archive):
    if not (_port_free(9876) and _port_free(9090)):
        pytest.skip("the default gRPC / web ports (9876, 9090) are taken")
    env = dict(os.environ, LANDING_REPLAY_PYTHON=sys.executable, BROWSER="true")
    proc = subprocess.Popen([str(REPLAY), str(small_archive), "--serve"], stderr=subprocess.PIPE,
                            stdout=subprocess.DEVNULL, text=True, env=env, start_new_session=True)
    try:
        lines = []
        deadline = time.time() + 60
        while not any("serving" in line for line in lines):
            assert time.time() < deadline and proc.poll() is None, lines
            lines.append(proc.stderr.readline())
        with urllib.request.urlopen("http://127.0.0.1:9090/", timeout=10) as page:
            assert page.status == 200
    finally:
        # SIGTERM to its whole group: the replay and anything it started.
        code = stop_group(proc, signal.SIGTERM)
    assert code == 0


def test_connect_url_spellings():
    sys.path.insert(0, str(ROOT / "scripts"))
    from landing_replay.cli import _connect_url

    url = "rerun+http://10.0.0.2:9876/proxy"
    assert _connect_url(["a.mcap", "--connect", url]) == ["a.mcap", "--connect", "--url", url]
    assert _connect_url([f"--connect={url}", "a.mcap"]) == ["--connect", "--url", url, "a.mcap"]
    assert _connect_url(["--connect", "a.mcap"]) == ["--connect", "a.mcap"]


def test_bad_options_exit_2(small_archive, tmp_path):
    for args in (["--every", "0"], ["--exaggerate", "-1"], ["--from", "1", "--to", "0"]):
        out = replay(small_archive, *args, "--save", tmp_path / "o.rrd")
        assert out.returncode == 2, (args, out.stderr)
        assert "Traceback" not in out.stderr
    headless = replay(small_archive, "--headless")
    assert headless.returncode == 2 and "--headless shows nothing" in headless.stderr


# --------------------------------------------------------------------------
# Gear units (format 2)


def test_every_gear_unit_is_drawn_and_plotted_with_its_contact_events(binary, tmp_path):
    """Two unilateral units bouncing: one gear segment per unit from the
    landing beam at its x̄ down its length, each unit's force over F₀ as its
    own series, and every /events message in the contact log."""
    from mcap.reader import make_reader

    config = json.loads(small_config(tmp_path).read_text())
    config["landing_beam"]["modes"] = 2
    config["gear_contact"] = "unilateral"
    config["gear"] = [
        {"name": "main", "position": -0.2, "stiffness": 2e4, "damping": 0.0, "free_length": 0.1},
        {"name": "nose", "position": 0.3, "stiffness": 1e4, "damping": 0.0, "free_length": 0.1},
    ]
    config["touchdown"].update({"x": 0.0, "vx": 0.0, "ax": 0.0, "vz": -0.3, "z": 0.16})
    config["time"].update({"step": 0.002, "end": 0.4})
    path = tmp_path / "units.json"
    path.write_text(json.dumps(config))
    archive = tmp_path / "units.mcap"
    subprocess.run([binary, "run", path, "-o", archive, "-q"], check=True)
    msgs = archive_messages(archive)
    events, mesh = msgs["/events"], msgs["/mesh"][0]
    assert len(events) >= 3
    rrd = tmp_path / "units.rrd"
    r = replay(archive, "--save", rrd)
    assert r.returncode == 0, r.stderr
    loaded = load(rrd)
    # Each unit's force, a column per unit after the sum and its parts, in N/m.
    gear = loaded["series/gear/gear"]
    assert gear.static["SeriesLines:names"] == ["F_i, every unit", "spring K e", "damper C ė", "F main", "F nose"]
    expect = np.array([g["unit_force"] for g in msgs["/gear"]])
    assert (gear.scalars()[:, 3:] == expect).all()
    assert (expect == 0).any() and (expect < 0).any(), "the units both act and fly"
    # The contact log holds every event, at its step; the run document all of them as a table.
    log = loaded["events"]
    assert list(log.step) == sorted(e["step"] for e in events)
    texts = [t[0] if isinstance(t, list) else t for t in log.column("TextLog:text")]
    assert all(any(e["unit"] in t and e["event"] in t for t in texts) for e in events)
    assert "Gear contact events" in {n for _, n, _, _ in views(rrd)}
    text = loaded["run"].static["TextDocument:text"][0]
    table = text.split("## Gear contact events (from /events)", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in table.splitlines() if line.startswith("| ") and line[2].isdigit()]
    assert len(rows) == len(events)
    assert all(f"| {e['step']} |" in row and e["unit"] in row and e["event"] in row for e, row in zip(events, rows))
    # Each unit's moment under it, one column per unit.
    np.testing.assert_allclose(loaded["series/moment/gear"].scalars(),
                               np.array([g["unit_deck_moment"] for g in msgs["/gear"]]), rtol=1e-12, atol=1e-15)
    (marks,) = [loaded["design/moment/units"].column("Points2D:positions")[100]]
    np.testing.assert_allclose(np.array(marks)[:, 0], msgs["/gear"][100]["unit_x_contact"], rtol=1e-6)
    # The side view: one leg per unit, at X_C + x̄, from the drawn aircraft down its true length to the
    # drawn deck (two units: the aircraft moved by the line through both).
    found = views(rrd)
    f, fa = factor_of(found), bending_factor_of(found)
    for k in (0, 60, 100, 150, 200):
        assert len(loaded["side/gear"].column("LineStrips2D:strips")[k]) == 2
        check_drawing(loaded, "side", msgs, f, fa, k)


def test_an_existing_save_file_is_kept_unless_forced(small_archive, tmp_path):
    out = tmp_path / "mine.rrd"
    out.write_bytes(b"my recording")
    kept = replay(small_archive, "--save", out)
    assert kept.returncode == 2
    one_line_error(kept, out, "exists; use --force")
    assert out.read_bytes() == b"my recording"
    done = replay(small_archive, "--save", out, "--force")
    assert done.returncode == 0, done.stderr
    assert out.read_bytes() != b"my recording"


def test_a_take_off_replays_with_its_lift_off_and_the_aircraft_drawn_in_the_air(binary, tmp_path):
    """A take-off (issue 28): parked, rolling, lifting off; the side view
    draws every step to scale, the unit's leg at its true length after
    lift-off too, and the lift-off is in the contact log."""
    config = json.loads(small_config(tmp_path).read_text())
    del config["touchdown"]
    config.update({
        "start": {"x": -5.0},
        "motion": [{"ax": 0.4, "until": {"time": 4.0}}],
        "gear": {"stiffness": 2.0e5, "damping": 3.0e4, "free_length": 0.1},
        "gear_contact": "unilateral",
        "lift": {"law": "speed-squared", "reference_speed": 1.2},
    })
    config["time"]["end"] = 3.5
    path = tmp_path / "take-off.json"
    path.write_text(json.dumps(config))
    archive = tmp_path / "take-off.mcap"
    subprocess.run([binary, "run", path, "-o", archive, "-q"], check=True)
    rrd = tmp_path / "take-off.rrd"
    done = replay(archive, "--save", rrd)
    assert done.returncode == 0, done.stderr
    msgs = archive_messages(archive)
    assert [e["event"] for e in msgs["/events"]] == ["lift-off"]
    loaded = load(rrd)
    texts = [t[0] if isinstance(t, list) else t for t in loaded["events"].column("TextLog:text")]
    assert any("lift-off" in t for t in texts)
    found = views(rrd)
    f, fa = factor_of(found), bending_factor_of(found)
    lift_off = msgs["/events"][0]["step"]
    for k in (0, lift_off - 10, lift_off + 20, len(msgs["/gear"]) - 1):
        check_drawing(loaded, "side", msgs, f, fa, k)
