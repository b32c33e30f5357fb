#!/usr/bin/env python3
"""Draw the figures of Jin & Xing (2007) §7 from landing-fsi run archives.

Reads archives only (never simulates). Usage:

    scripts/figures.py --paper P.mcap --car C.mcap --sweeps DIR -o OUT
    scripts/figures.py --envelope RUN.mcap -o OUT
    scripts/figures.py --rao SWEEP_DIR -o OUT

`--paper` is a run of examples/paper-7.2.json (Figs. 5, 7, 8, 12, 17, 18, 19),
`--car` a run of examples/car-running-7.1.json (Fig. 4), and `--sweeps` a
folder holding one sub-folder per examples/sweep-*.json, named after the file
without `sweep-` and `.json` (e.g. DIR/gear-stiffness/index.json), as
`landing-fsi sweep` writes them (Figs. 6, 9, 10, 11, 13, 14, 15, 16). Any of
the three may be left out; the figures it feeds are then skipped.
`--envelope` is any run's archive (format version 2 on): OUT/envelope.png
draws the envelopes of /summary along the floating beam (the largest and
smallest W/d, M/(F₀d), V/F₀ and Ẅ/g over the run at every output point and
element centre), the overall extremes marked with their place and time.
`--rao` is the folder of a sweep over `waves.period` of regular waves (e.g.
examples/sweep-platform-300m-waves.json): OUT/rao.png draws |W|/a along the
deck for each period and at its ends and middle against the period
(scripts/rao_figure.py).

Each figure has a `data_figN(...)` function that takes what it needs from the
archive(s) and returns a dict of arrays, and a `figN(out, **data)` function
that draws those arrays to the PNG `out` and returns them as plotted (tests
compare them with the archive). Axes are the paper's non-dimensional ones:
W/d, w/d, Z/d, p/p0, F/F0, T/T0 (docs/model.md §9 scales from /mesh.scales),
positions X in metres.

`spectral_peak` measures a signal's dominant frequency (Hann window,
zero-padded FFT, parabolic refinement of the peak) under the rules of
src/numerics/spectrum.rs: no frequency, and the reason, when the strongest ordinate is
on the band's edge, or when the peak is not PEAK_TO_FLOOR times the
spectrum's median power (0 to Nyquist, outside the peak's main lobe).
The sweep figures give each case's frequency (or "no clear peak") in their
legends. Existing PNGs are kept unless --force.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from landing_replay import ArchiveError, read_archive  # noqa: E402
import rao_figure  # noqa: E402

PAPER_TIMES = (1.0, 2.0, 3.0, 4.0, 5.0)
EARLY_TIMES = (0.2, 0.4, 0.6, 0.8)  # Fig. 8: "before 1 s" (the paper's exact instants are not read off)

# Sweep folder (under --sweeps) -> the figures it feeds.
SWEEPS = {
    "floating-stiffness": ("fig6", "fig9"),
    "gear-stiffness": ("fig10", "fig15"),
    "gear-damping": ("fig11", "fig16"),
    "landing-mass": ("fig13",),
    "landing-stiffness": ("fig14",),
    "rho-infinity": ("schemes",),
}

# Config key -> (symbol, unit) for legends.
PARAMETERS = {
# Units as schemas/config.schema.json gives them (all per unit width).
    "floating_beam.bending_stiffness": ("$E_fI_f$", "N m²"),
    "gear.stiffness": ("$K$", "N/m"),
    "gear.damping": ("$C$", "N s/m"),
    "landing_beam.mass_per_length": ("$m_l$", "kg/m"),
    "landing_beam.bending_stiffness": ("$E_lI_l$", "N m²"),
}


# --------------------------------------------------------------------------
# Frequency


PEAK_TO_FLOOR = 20.0  # as src/numerics/spectrum.rs: noise alone exceeds it with probability ~1e-6 per bin


def spectral_peak(t, x, window=None, band=(0.05, 50.0), pad=16) -> dict:
    """The dominant frequency of samples x(t) (uniform t) with its conditions.

    Within `window` (t_from, t_to), inclusive (default: all of t), the mean is
    removed, a Hann window applied and the signal zero-padded to at least
    `pad` times its length (next power of two); the largest power-spectrum bin
    inside `band` (lo, hi) [Hz] is refined by a parabola through it and its
    neighbours. Returns {"frequency": Hz or None, "reason": None or why,
    "band_hz", "window_s", "peak_to_floor"}: no frequency when fewer than 8
    samples, no bin in band, the strongest bin on the band's edge (the peak is
    outside the band), or a peak under PEAK_TO_FLOOR × the median power of the
    whole spectrum (0 to Nyquist) outside the peak's main lobe (±2/T).
    """
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    if window is not None:
        keep = (t >= window[0]) & (t <= window[1])
        t, x = t[keep], x[keep]
    out = {"frequency": None, "reason": None, "band_hz": [float(band[0]), float(band[1])],
           "window_s": None if window is None else [float(window[0]), float(window[1])],
           "peak_to_floor": None}
    n = len(t)
    if n < 8:
        out["reason"] = "fewer than 8 samples in the window"
        return out
    dt = (t[-1] - t[0]) / (n - 1)
    if not np.allclose(np.diff(t), dt, rtol=1e-6, atol=1e-12):
        raise ValueError("spectral_peak needs uniformly spaced samples")
    y = (x - x.mean()) * np.hanning(n)
    nfft = 1 << int(np.ceil(np.log2(n * pad)))
    p = np.abs(np.fft.rfft(y, nfft)) ** 2
    f = np.fft.rfftfreq(nfft, dt)
    inband = np.flatnonzero((f >= band[0]) & (f <= band[1]))
    if len(inband) == 0:
        out["reason"] = "no frequency bin in the band"
        return out
    k = inband[np.argmax(p[inband])]
    if k == inband[0] or k == inband[-1]:
        side, edge = ("lower", band[0]) if k == inband[0] else ("upper", band[1])
        out["reason"] = (f"strongest at the band's {side} edge ({edge:g} Hz): the spectrum rises beyond the band, "
                         "the dominant peak is outside it")
        return out
    # the floor: the median power of the whole spectrum (0 to Nyquist) outside
    # the peak's main lobe, ±2/T (as src/numerics/spectrum.rs)
    lobe = 2.0 / (t[-1] - t[0])
    rest = np.abs(f - f[k]) > lobe
    if not rest.any():
        out["reason"] = f"the spectrum lies within the peak's main lobe (±{lobe:.3f} Hz): no floor to stand above"
        return out
    # zero padding oversamples the spectrum; the median is unchanged by it
    floor = float(np.median(p[rest]))
    ratio = float(p[k] / floor) if floor > 0 else float("inf")
    out["peak_to_floor"] = ratio if np.isfinite(ratio) else None
    if ratio < PEAK_TO_FLOOR:
        out["reason"] = f"no clear peak: the strongest is {ratio:.1f} × the spectrum's median power"
        return out
    y0, y1, y2 = p[k - 1], p[k], p[k + 1]
    den = y0 - 2 * y1 + y2
    d = 0.0 if den == 0 else 0.5 * (y0 - y2) / den
    out["frequency"] = float(f[k] + d * (f[1] - f[0]))
    return out


def dominant_frequency(t, x, window=None, band=(0.05, 50.0), pad=16):
    """The frequency of `spectral_peak` [Hz], or None when it reports none."""
    return spectral_peak(t, x, window, band, pad)["frequency"]


# --------------------------------------------------------------------------
# Reading


class Run:
    """One archive as the figures read it, through `landing_replay.read_archive`:
    each topic's field streamed from the file on first use, then kept."""

    def __init__(self, path):
        self.archive = read_archive(str(path))
        mesh = next(self.archive.messages("/mesh"), None)
        if mesh is None:
            raise ArchiveError(str(path), "holds no /mesh message")
        self.mesh = _json(self.archive.path, "/mesh", mesh[2])
        self.path = self.archive.path
        self.metadata = self.archive.metadata
        self.scales = self.mesh["scales"]
        self.every = int(self.archive.metadata.get("every", "1") or 1)
        self.topics = _Topics(self.archive)
        self._summary = False

    @property
    def summary(self) -> dict | None:
        """The /summary message (how the run ended, peaks, envelopes), if any."""
        if self._summary is False:
            last = None
            if "/summary" in self.archive.topics:
                for _, _, data in self.archive.messages("/summary"):
                    last = data
            self._summary = _json(self.path, "/summary", last) if last is not None else None
        return self._summary


def _json(path: str, topic: str, data: bytes):
    """A message's JSON object, or the one-line ArchiveError a damaged one gives."""
    try:
        doc = json.loads(data)
    except (ValueError, RecursionError):
        raise ArchiveError(path, f"its {topic} message is not JSON") from None
    if not isinstance(doc, dict):
        raise ArchiveError(path, f"its {topic} message is not a JSON object")
    return doc


class _Topics:
    """run.topics["/gear"]["force_over_f0"] → the field, read once."""

    def __init__(self, archive):
        self._archive = archive
        self._cache: dict = {}

    def __getitem__(self, topic):
        return _Fields(self, topic)


class _Fields:
    def __init__(self, topics: _Topics, topic: str):
        self._topics, self._topic = topics, topic

    def __getitem__(self, name):
        cache = self._topics._cache
        if (self._topic, name) not in cache:
            archive = self._topics._archive
            cache[self._topic, name] = _some(archive, self._topic, archive.field(self._topic, name))
        return cache[self._topic, name]


def load(path) -> Run:
    """One archive."""
    return Run(path)


def load_sweep(folder) -> list[tuple[str, dict, Run]]:
    """(case, changes, run) for each completed case of a sweep folder, in index order."""
    folder = pathlib.Path(folder)
    index = json.loads((folder / "index.json").read_text())
    out = []
    for row in index:
        if row.get("status") == "failed" or not row.get("archive"):
            print(f"figures: {folder}: case {row.get('case')} failed, not drawn", file=sys.stderr)
            continue
        out.append((row["case"], row.get("changes") or {}, load(folder / row["archive"])))
    return out


def times_of(run: Run, topic: str) -> np.ndarray:
    return _some(run.archive, topic, run.archive.times(topic))


def _some(archive, topic: str, values: np.ndarray) -> np.ndarray:
    """`values`, unless there are none: a file cut before its first step (or
    with every message of the topic lost) has nothing to draw, said in one line."""
    if len(values) == 0:
        why = f" ({archive.damage})" if archive.damage else ""
        raise ArchiveError(archive.path, f"no {topic} message readable{why}: nothing to draw")
    return values


def interface_x(run: Run) -> np.ndarray:
    """X of the interface element centres, in /pressure and /floating_beam order [m]."""
    m = run.mesh
    i = np.asarray(m["interface"], int)
    return 0.5 * (np.asarray(m["start_x"], float)[i] + np.asarray(m["end_x"], float)[i])


def rows_at(run: Run, topic: str, times) -> tuple[np.ndarray, np.ndarray]:
    """Row indices of the archived steps at `times` (within Δt/2), and those times.

    Times the archive does not hold (the run ended earlier) are left out.
    """
    t = times_of(run, topic)
    dt = run.mesh["dt"] * max(run.every, 1)
    rows, kept = [], []
    for want in times:
        k = int(np.argmin(np.abs(t - want)))
        if abs(t[k] - want) <= 0.5 * dt + 1e-12:
            rows.append(k)
            kept.append(t[k])
    return np.asarray(rows, int), np.asarray(kept, float)


def case_label(name: str, changes: dict) -> str:
    parts = []
    for key, value in changes.items():
        sym, unit = PARAMETERS.get(key, (key, ""))
        if value is None:
            continue  # a field set back to its default (e.g. Newmark's α beside generalized-α)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            parts.append(f"{sym} = {value:g} {unit}".strip())
        else:
            parts.append(f"{sym} = {value}")
    return ", ".join(parts) or name


# --------------------------------------------------------------------------
# Drawing helpers


def _save(fig, out) -> None:
    out = pathlib.Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def _legend(ax):
    if ax.get_legend_handles_labels()[1]:
        ax.legend(fontsize=8)
    else:
        ax.text(0.5, 0.5, "no archived step at the requested times", ha="center", transform=ax.transAxes)


def _profiles(ax, x, times, values, ylabel, xlabel="X [m]"):
    for k, tk in enumerate(times):
        ax.plot(x, values[k], label=f"t = {tk:g} s")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    _legend(ax)


def _histories(ax, ts, ys, labels, ylabel):
    for t, y, lab in zip(ts, ys, labels):
        ax.plot(t, y, label=lab, lw=1)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    if any(labels):
        ax.legend(fontsize=8)


# Legend frequencies of the §7.2 figures: the paper case's windows and fixed
# bands. (The sweep index derives each case's bands from its configuration,
# src/tools/sweep_bands.rs; for §7.2's cases they hold the same peaks.)
# field -> (window start from the run's end [s], band [Hz], caption)
FREQUENCY = {
    "mid_over_p0": (lambda end: 0.6 * end, (1.0, 5.0), "f: t ≥ 0.6 t_end, 1–5 Hz"),
    "fd_over_f0": (lambda end: 0.5, (4.0, 20.0), "f: t ≥ 0.5 s, 4–20 Hz"),
}


def _with_freq(labels, ts, ys, fieldname):
    start, band, _ = FREQUENCY.get(fieldname, (lambda end: 0.0, (0.05, 50.0), ""))
    out = []
    for lab, t, y in zip(labels, ts, ys):
        f = dominant_frequency(t, y, window=(start(t[-1]), t[-1]), band=band) if len(t) else None
        out.append(f"{lab} (f = {f:.2f} Hz)" if f is not None else f"{lab} (f: no clear peak in {band[0]:g}–{band[1]:g} Hz)")
    return out


# --------------------------------------------------------------------------
# §7.2 landing: Figs. 5, 7, 8, 12, 17, 18, 19


def data_fig5(run, times=PAPER_TIMES) -> dict:
    rows, t = rows_at(run, "/floating_beam", times)
    prow, _ = rows_at(run, "/pressure", t)
    s = run.scales
    return {
        "x": interface_x(run),
        "times": t,
        "w_over_d": run.topics["/floating_beam"]["w_centres"][rows] / s["length"],
        "p_over_p0": run.topics["/pressure"]["total"][prow] / s["pressure"],
    }


def fig5(out, x, times, w_over_d, p_over_p0) -> dict:
    fig, (a, b) = plt.subplots(2, 1, figsize=(7, 7), sharex=True)
    _profiles(a, x, times, w_over_d, "W/d", xlabel="")
    _profiles(b, x, times, p_over_p0, "$p/p_0$")
    fig.suptitle("Fig. 5: floating beam W/d and pressure $p/p_0$ along the beam")
    fig.tight_layout()
    _save(fig, out)
    return {"x": x, "times": times, "w_over_d": w_over_d, "p_over_p0": p_over_p0}


def data_fig7(run) -> dict:
    return {
        "t_w": times_of(run, "/floating_beam"),
        "w_mid_over_d": run.topics["/floating_beam"]["w_mid_over_d"],
        "t_p": times_of(run, "/pressure"),
        "p_mid_over_p0": run.topics["/pressure"]["mid_over_p0"],
    }


def fig7(out, t_w, w_mid_over_d, t_p, p_mid_over_p0) -> dict:
    fig, (a, b) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    _histories(a, [t_w], [w_mid_over_d], [""], "W/d at X = 0")
    _histories(b, [t_p], [p_mid_over_p0], [""], "$p/p_0$ at X = 0")
    # The paper's statement: the pressure after 3 s (here: the last 40 % of
    # the run, as the sweep index measures it) in 1-5 Hz.
    t_end = float(t_p[-1]) if len(t_p) else 0.0
    fp = dominant_frequency(t_p, p_mid_over_p0, window=(0.6 * t_end, t_end), band=(1.0, 5.0))
    fig.suptitle("Fig. 7: floating beam mid-point W/d and $p/p_0$"
                 + (f" ($p$ after {0.6 * t_end:.1f} s: {fp:.2f} Hz)" if fp is not None
                    else f" ($p$ after {0.6 * t_end:.1f} s: no clear peak in 1–5 Hz)"))
    fig.tight_layout()
    _save(fig, out)
    return {"t_w": t_w, "w_mid_over_d": w_mid_over_d, "t_p": t_p, "p_mid_over_p0": p_mid_over_p0}


def data_fig8(run, times=EARLY_TIMES) -> dict:
    rows, t = rows_at(run, "/floating_beam", times)
    return {
        "x": interface_x(run),
        "times": t,
        "w_over_d": run.topics["/floating_beam"]["w_centres"][rows] / run.scales["length"],
    }


def fig8(out, x, times, w_over_d) -> dict:
    fig, ax = plt.subplots(figsize=(7, 4))
    _profiles(ax, x, times, w_over_d, "W/d")
    ax.set_title("Fig. 8: floating beam W/d along the beam, t < 1 s")
    fig.tight_layout()
    _save(fig, out)
    return {"x": x, "times": times, "w_over_d": w_over_d}


def data_fig12(run) -> dict:
    loads = run.topics["/loads"]
    return {"t": times_of(run, "/loads"), "fd_over_f0": loads["fd_over_f0"], "td_over_t0": loads["td_over_t0"]}


def fig12(out, t, fd_over_f0, td_over_t0) -> dict:
    fig, (a, b) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    _histories(a, [t], [fd_over_f0], [""], "$F_d/F_0$")
    _histories(b, [t], [td_over_t0], [""], "$T_d/T_0$")
    fig.suptitle("Fig. 12: hydrodynamic force $F_d/F_0$ and moment $T_d/T_0$")
    fig.tight_layout()
    _save(fig, out)
    return {"t": t, "fd_over_f0": fd_over_f0, "td_over_t0": td_over_t0}


def data_fig17(run, times=PAPER_TIMES) -> dict:
    rows, t = rows_at(run, "/landing_beam", times)
    return {
        "x": np.asarray(run.mesh["landing_points"], float),
        "times": t,
        "w_over_d": run.topics["/landing_beam"]["w"][rows] / run.scales["length"],
    }


def fig17(out, x, times, w_over_d) -> dict:
    fig, ax = plt.subplots(figsize=(7, 4))
    _profiles(ax, x, times, w_over_d, "w/d", xlabel="x̄ along the landing beam [m]")
    ax.set_title("Fig. 17: landing beam w/d along it")
    fig.tight_layout()
    _save(fig, out)
    return {"x": x, "times": times, "w_over_d": w_over_d}


def data_fig18(run) -> dict:
    return {"t": times_of(run, "/landing_beam"), "z_mid_over_d": run.topics["/landing_beam"]["z_mid_over_d"]}


def fig18(out, t, z_mid_over_d) -> dict:
    fig, ax = plt.subplots(figsize=(7, 4))
    _histories(ax, [t], [z_mid_over_d], [""], "Z/d at the landing beam's middle")
    ax.set_title("Fig. 18: landing beam mid-point Z/d")
    fig.tight_layout()
    _save(fig, out)
    return {"t": t, "z_mid_over_d": z_mid_over_d}


def data_fig19(run) -> dict:
    return {"t": times_of(run, "/gear"), "fi_over_f0": run.topics["/gear"]["force_over_f0"]}


def fig19(out, t, fi_over_f0) -> dict:
    fig, ax = plt.subplots(figsize=(7, 4))
    _histories(ax, [t], [fi_over_f0], [""], "$F_i/F_0$")
    ax.set_title("Fig. 19: gear force $F_i/F_0$")
    fig.tight_layout()
    _save(fig, out)
    return {"t": t, "fi_over_f0": fi_over_f0}


# --------------------------------------------------------------------------
# §7.1 car running: Fig. 4


def data_fig4(run) -> dict:
    return {
        "t": times_of(run, "/floating_beam"),
        "points": np.asarray(run.mesh["floating_points"], float),
        "w": run.topics["/floating_beam"]["w_points"],
    }


def fig4(out, t, points, w) -> dict:
    fig, ax = plt.subplots(figsize=(7, 4.5))
    names = [f"Z{2 * k + 1}" for k in range(len(points))] if len(points) == 5 else [f"P{k + 1}" for k in range(len(points))]
    for k, (name, xp) in enumerate(zip(names, points)):
        ax.plot(t, w[:, k] * 1e3, label=f"{name} (X = {xp:g} m)", lw=1)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("W [mm]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Fig. 4 (§7.1 car running): W at the measuring points\n"
                 "points taken evenly spaced along the plate, as Fig. 3 suggests (the paper gives no positions)",
                 fontsize=9)
    fig.tight_layout()
    _save(fig, out)
    return {"t": t, "points": points, "w": w}


# --------------------------------------------------------------------------
# Parameter studies: Figs. 6, 9-11, 13-16


def data_fig6(cases, t=3.0) -> dict:
    labels, ps, x = [], [], None
    for name, changes, run in cases:
        rows, _ = rows_at(run, "/pressure", [t])
        if len(rows) == 0:
            continue
        x = interface_x(run)
        labels.append(case_label(name, changes))
        ps.append(run.topics["/pressure"]["total"][rows[0]] / run.scales["pressure"])
    return {"x": x, "t": t, "labels": labels, "p_over_p0": np.asarray(ps)}


def fig6(out, x, t, labels, p_over_p0) -> dict:
    fig, ax = plt.subplots(figsize=(7, 4))
    for lab, p in zip(labels, p_over_p0):
        ax.plot(x, p, label=lab)
    ax.set_xlabel("X [m]")
    ax.set_ylabel("$p/p_0$")
    ax.grid(alpha=0.3)
    _legend(ax)
    ax.set_title(f"Fig. 6: pressure along the beam at t = {t:g} s\nfor several $E_fI_f$ (×0.5, ×1, ×2 of §7.2)",
                 fontsize=10)
    fig.tight_layout()
    _save(fig, out)
    return {"x": x, "t": t, "labels": labels, "p_over_p0": p_over_p0}


def _data_histories(cases, topic, fieldname) -> dict:
    labels, ts, ys = [], [], []
    for name, changes, run in cases:
        labels.append(case_label(name, changes))
        ts.append(times_of(run, topic))
        ys.append(run.topics[topic][fieldname])
    return {"labels": labels, "t": ts, "y": ys}


def _fig_histories(out, title, ylabel, fieldname, labels, t, y) -> dict:
    fig, ax = plt.subplots(figsize=(7, 4))
    _histories(ax, t, y, _with_freq(labels, t, y, fieldname), ylabel)
    if fieldname in FREQUENCY:
        title += f"\n(dominant {FREQUENCY[fieldname][2]}; Hann, zero-padded FFT)"
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    _save(fig, out)
    return {"labels": labels, "t": t, "y": y}


_STUDIES = {
    # fig: (topic, field, y label, title)
    "fig9": ("/pressure", "mid_over_p0", "$p/p_0$ at X = 0", "Fig. 9: mid-point pressure for several $E_fI_f$"),
    "fig10": ("/pressure", "mid_over_p0", "$p/p_0$ at X = 0", "Fig. 10: mid-point pressure for several gear stiffnesses K"),
    "fig11": ("/pressure", "mid_over_p0", "$p/p_0$ at X = 0", "Fig. 11: mid-point pressure for several gear dampings C"),
    "fig13": ("/loads", "fd_over_f0", "$F_d/F_0$", "Fig. 13: $F_d/F_0$ for several landing-beam masses $m_l$"),
    "fig14": ("/loads", "fd_over_f0", "$F_d/F_0$", "Fig. 14: $F_d/F_0$ for several landing-beam stiffnesses $E_lI_l$"),
    "fig15": ("/loads", "fd_over_f0", "$F_d/F_0$", "Fig. 15: $F_d/F_0$ for several gear stiffnesses K"),
    "fig16": ("/loads", "fd_over_f0", "$F_d/F_0$", "Fig. 16: $F_d/F_0$ for several gear dampings C"),
}


def _make_study(fig):
    topic, fieldname, ylabel, title = _STUDIES[fig]
    title += " (×0.5, ×1, ×2 of §7.2)"

    def data(cases) -> dict:
        return _data_histories(cases, topic, fieldname)

    def draw(out, labels, t, y) -> dict:
        return _fig_histories(out, title, ylabel, fieldname, labels, t, y)

    data.__name__, draw.__name__ = f"data_{fig}", fig
    data.__doc__ = f"{fig}: {topic} {fieldname} against time for each sweep case."
    draw.__doc__ = f"Draw {title}."
    return data, draw


data_fig9, fig9 = _make_study("fig9")
data_fig10, fig10 = _make_study("fig10")
data_fig11, fig11 = _make_study("fig11")
data_fig13, fig13 = _make_study("fig13")
data_fig14, fig14 = _make_study("fig14")
data_fig15, fig15 = _make_study("fig15")
data_fig16, fig16 = _make_study("fig16")


# --------------------------------------------------------------------------
# Design envelope (any run)


def data_envelope(run) -> dict:
    """The floating beam's envelopes from /summary, in the paper's scales."""
    env = (run.summary or {}).get("design_envelope")
    if not env:
        version = run.metadata.get("format_version", "?")
        raise ArchiveError(
            run.path,
            f"no design envelope in its /summary (format version {version}"
            + ("; envelopes exist from version 2 on)" if str(version).strip() == "1" else "; did the run finish?)"),
        )
    sc = run.scales
    g = float(run.mesh["gravity"])
    parts = [env["floating_centres"], env["floating_points"]]
    x = np.concatenate([np.asarray(p["x"], float) for p in parts])
    order = np.argsort(x, kind="stable")
    scale = {"w": float(sc["length"]), "moment": float(sc["moment"]), "shear": float(sc["force"]), "acceleration": g}
    out = {"x": x[order]}
    for q, k in scale.items():
        for side in ("max", "min"):
            v = np.concatenate([np.asarray(p[q][side], float) for p in parts])[order] / k
            t = np.concatenate([np.asarray(p[q][f"t_{side}"], float) for p in parts])[order]
            out[f"{q}_{side}"], out[f"t_{q}_{side}"] = v, t
    extremes = {}
    for e in (run.summary.get("design_extremes") or []):
        if e["beam"] == "floating":
            extremes[f"{e['quantity']}_{e['kind']}"] = (e["value"] / scale[e["quantity"]], e["x"], e["t"])
    out["extremes"] = extremes
    return out


ENVELOPE_ROWS = [
    ("w", "$W/d$"),
    ("moment", "$M/(F_0 d)$"),
    ("shear", "$V/F_0$"),
    ("acceleration", "$\\ddot W/g$"),
]


def envelope(out, x, extremes, **data) -> dict:
    """Four rows along the floating beam: the largest and smallest value over
    the run at every position, the overall extremes marked with (X, t)."""
    fig, axes = plt.subplots(len(ENVELOPE_ROWS), 1, figsize=(8, 10), sharex=True)
    drawn = {"x": x}
    for ax, (q, label) in zip(axes, ENVELOPE_ROWS):
        hi, lo = data[f"{q}_max"], data[f"{q}_min"]
        ax.fill_between(x, lo, hi, color="tab:blue", alpha=0.15, lw=0)
        ax.plot(x, hi, color="tab:red", lw=1.5, label="largest")
        ax.plot(x, lo, color="tab:blue", lw=1.5, label="smallest")
        ax.axhline(0.0, color="0.6", lw=0.6)
        for kind, marker in (("max", "v"), ("min", "^")):
            if f"{q}_{kind}" in extremes:
                v, xe, te = extremes[f"{q}_{kind}"]
                ax.plot([xe], [v], marker, color="k", ms=6)
                ax.annotate(f"{v:.3g} at X = {xe:.2f} m, t = {te:.3f} s", (xe, v), textcoords="offset points",
                            xytext=(6, 6 if kind == "max" else -12), fontsize=8)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        drawn[f"{q}_max"], drawn[f"{q}_min"] = hi, lo
    axes[0].legend(loc="lower left", fontsize=8)
    axes[-1].set_xlabel("X [m]")
    axes[0].set_title("Envelopes along the floating beam over the run (/summary)")
    _save(fig, out)
    drawn["extremes"] = extremes
    return drawn


# --------------------------------------------------------------------------
# Gear units (format 2, any run)


def data_gear(run) -> dict:
    """Each unit's force over the parked weight, the deck's deflection under
    each unit, and the contact changes (from /events) with their times."""
    units = run.mesh.get("gear_units")
    if not units:
        version = run.metadata.get("format_version", "?")
        raise ArchiveError(run.path, f"no gear units in its /mesh (format version {version}; units exist from version 2 on)")
    weight = float(run.mesh["landing_length"]) * float(run.archive.config["landing_beam"]["mass_per_length"]) * float(run.mesh["gravity"])
    g = run.topics["/gear"]
    t = times_of(run, "/gear")
    force = np.asarray(g["unit_force"], float) / weight
    xs = np.asarray(g["unit_x_contact"], float)
    t_fb = times_of(run, "/floating_beam")
    rows, _ = rows_at(run, "/floating_beam", t)
    w = np.asarray(run.topics["/floating_beam"]["w_centres"], float)[rows]
    xc = interface_x(run)
    deck = np.array([[np.interp(xs[i, u], xc, w[i]) for u in range(len(units))] for i in range(len(rows))])
    events = []
    if "/events" in run.archive.topics:
        ti = run.archive.field("/events", "t_crossing")
        ui = run.archive.field("/events", "unit_index").astype(int)
        steps = run.archive.field("/events", "step").astype(int)
        contact = np.asarray(g["unit_in_contact"], float)
        gsteps = np.asarray(run.archive.field("/gear", "step"), int)
        for tc, u, st in zip(np.ravel(ti), np.ravel(ui), np.ravel(steps)):
            k = np.searchsorted(gsteps, st)
            touch = bool(contact[k, u]) if k < len(gsteps) and gsteps[k] == st else None
            events.append((float(tc), int(u), "touchdown" if touch else "lift-off"))
    del t_fb
    return {"t": t[: len(rows)], "names": [u["name"] for u in units], "force_over_w": force[: len(rows)],
            "deck_w": deck, "events": events}


def gear(out, t, names, force_over_w, deck_w, events) -> dict:
    """Two rows: each unit's force over the weight W = m_l l g (negative in
    compression) and the deck's deflection under it; touchdowns (▼) and
    lift-offs (▲) marked at their estimated times."""
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for u, name in enumerate(names):
        c = colours[u % len(colours)]
        a.plot(t, force_over_w[:, u], color=c, lw=1.2, label=f"{name}")
        b.plot(t, deck_w[:, u], color=c, lw=1.2, label=f"deck under {name}")
    for i, (tc, u, kind) in enumerate(events):
        c = colours[u % len(colours)]
        y = np.interp(tc, t, force_over_w[:, u])
        a.plot([tc], [y], "v" if kind == "touchdown" else "^", color=c, ms=7, mec="k")
        # Staggered, so that changes close in time stay readable.
        a.annotate(f"{names[u]} {kind} {tc:.3f} s", (tc, y), textcoords="offset points",
                   xytext=(4, -14 - 11 * (i % 3)), fontsize=7)
    a.set_ylabel("unit force / W")
    a.set_title("Gear units: force (negative in compression) and the deck under each unit")
    b.set_ylabel("W under the unit [m]")
    b.set_xlabel("t [s]")
    for ax in (a, b):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    _save(fig, out)
    return {"t": t, "force_over_w": force_over_w, "deck_w": deck_w, "events": events}


# --------------------------------------------------------------------------
# Command line


class Exists(Exception):
    """Figures that would overwrite existing files (kept unless forced)."""


def data_schemes(cases) -> dict:
    """examples/sweep-rho-infinity.json: each case's F_d and mid-point pressure."""
    out = {"names": [], "t": [], "fd": [], "p": []}
    for name, _, run in cases:
        out["names"].append(name)
        out["t"].append(times_of(run, "/loads"))
        out["fd"].append(run.topics["/loads"]["fd_over_f0"])
        out["p"].append(run.topics["/pressure"]["mid_over_p0"])
    return out


def _power(t, x, a, b):
    """Hann-windowed power spectrum of x over t in [a, b]: (Hz, power)."""
    k = (t >= a) & (t <= b)
    y = np.asarray(x, float)[k]
    y = (y - y.mean()) * np.hanning(len(y))
    dt = float(t[1] - t[0])
    return np.fft.rfftfreq(len(y), dt), np.abs(np.fft.rfft(y)) ** 2


def schemes(out, names, t, fd, p) -> dict:
    """Figs. 7 and 12 under each time scheme: p_mid and F_d against time
    (a window of the pass), and the spectrum of F_d over 0.5-5 s: which
    frequencies generalized-α damps."""
    fig, (a, b, c) = plt.subplots(3, 1, figsize=(8, 9))
    for n, ti, f, pm in zip(names, t, fd, p):
        k = (ti >= 1.0) & (ti <= 1.6)
        a.plot(ti[k], pm[k], lw=0.9, label=n)
        b.plot(ti[k], f[k], lw=0.9, label=n)
        hz, pw = _power(ti, f, 0.5, 5.0)
        c.semilogy(hz[1:], pw[1:], lw=0.8, label=n)
    a.set_ylabel("$p/p_0$ at X = 0")
    b.set_ylabel("$F_d/F_0$")
    b.set_xlabel("t [s]")
    c.set_xlabel("frequency [Hz]")
    c.set_ylabel("power of $F_d/F_0$ (0.5-5 s)")
    c.set_xlim(0, 100)
    for ax in (a, b, c):
        ax.grid(alpha=0.3)
        _legend(ax)
    fig.suptitle("§7.2 under Newmark and generalized-α (ρ∞): the pass, and F_d's spectrum")
    fig.tight_layout()
    _save(fig, out)
    return {"names": names}


def draw_all(out, paper=None, car=None, sweeps=None, envelope_run=None, gear_run=None, force=False,
             rao_sweep=None) -> list[pathlib.Path]:
    """Every figure the given archives feed, into folder `out`; the PNGs written.

    Existing PNGs among them are kept (`Exists` names them, nothing drawn)
    unless `force`.
    """
    out = pathlib.Path(out)
    planned = []
    if paper:
        planned += ["fig5", "fig7", "fig8", "fig12", "fig17", "fig18", "fig19"]
    if car:
        planned.append("fig4")
    if envelope_run:
        planned.append("envelope")
    if gear_run:
        planned.append("gear")
    if rao_sweep:
        planned.append("rao")
    if sweeps:
        planned += [n for folder, figs in SWEEPS.items()
                    if (pathlib.Path(sweeps) / folder / "index.json").exists() for n in figs]
    there = [str(out / f"{n}.png") for n in planned if (out / f"{n}.png").exists()]
    if there and not force:
        raise Exists(f"{len(there)} of the figures exist ({', '.join(there)}); "
                     "use --force to overwrite them or -o to name another folder")
    out.mkdir(parents=True, exist_ok=True)
    g = globals()
    written = []

    def go(name, data):
        path = out / f"{name}.png"
        g[name](path, **data)
        written.append(path)
        print(f"figures: {path}")

    if paper:
        run = load(paper)
        for n in ("fig5", "fig7", "fig8", "fig12", "fig17", "fig18", "fig19"):
            go(n, g[f"data_{n}"](run))
    if car:
        go("fig4", data_fig4(load(car)))
    if envelope_run:
        go("envelope", data_envelope(load(envelope_run)))
    if gear_run:
        go("gear", data_gear(load(gear_run)))
    if rao_sweep:
        data = rao_figure.data_rao(load_sweep(rao_sweep), times_of, interface_x)
        path = out / "rao.png"
        rao_figure.rao(path, save=_save, plt=plt, **data)
        written.append(path)
        print(f"figures: {path}")
    if sweeps:
        for folder, figs in SWEEPS.items():
            d = pathlib.Path(sweeps) / folder
            if not (d / "index.json").exists():
                print(f"figures: {d}/index.json missing: {', '.join(figs)} skipped", file=sys.stderr)
                continue
            cases = load_sweep(d)
            for n in figs:
                go(n, g[f"data_{n}"](cases))
    return written


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--paper", help="archive of examples/paper-7.2.json")
    ap.add_argument("--car", help="archive of examples/car-running-7.1.json")
    ap.add_argument("--sweeps", help="folder of sweep folders (floating-stiffness/, gear-stiffness/, ...)")
    ap.add_argument("--envelope", metavar="RUN.mcap", help="any run's archive: envelopes along the floating beam")
    ap.add_argument("--gear", metavar="RUN.mcap", help="any run's archive (format 2): each gear unit's force and the deck under it")
    ap.add_argument("--rao", metavar="SWEEP_DIR", help="a sweep over waves.period of regular waves: the RAO along the deck and against T")
    ap.add_argument("-o", "--output", default="figures", help="output folder (default: figures)")
    ap.add_argument("--force", action="store_true", help="overwrite existing PNGs (default: keep them, draw nothing)")
    a = ap.parse_args(argv)
    if not (a.paper or a.car or a.sweeps or a.envelope or a.gear or a.rao):
        ap.error("give at least one of --paper, --car, --sweeps, --envelope, --gear, --rao")
    try:
        draw_all(a.output, a.paper, a.car, a.sweeps, a.envelope, a.gear, force=a.force, rao_sweep=a.rao)
    except Exists as e:
        print(f"figures: {e}", file=sys.stderr)
        return 2
    except ArchiveError as e:
        print(f"figures: {e}", file=sys.stderr)
        return 2
    except ValueError as e:
        # --rao: a case not in regular waves, or too short.
        print(f"figures: {a.rao}: {e}", file=sys.stderr)
        return 2
    except KeyError as e:
        # A topic or field the archive does not hold (e.g. run with --topics).
        print(f"figures: {e.args[0] if e.args else e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
