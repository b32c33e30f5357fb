"""The RAO figure of a sweep over the period of regular waves (figures.py
`--rao DIR`): |W|/a along the deck for each period, and at the deck's ends
and middle against the period.

The first harmonic is taken as `landing-fsi rao` takes it (src/tools/rao.rs),
independently of it: W(X, t) ≈ Re[Ŵ e^{−iωt}], Ŵ = (2/T_w) ∫ W e^{iωt} dt by
the trapezoid over the last `periods` whole periods (the nearest whole number
of steps), |Ŵ|/a the RAO.
"""

from __future__ import annotations

import numpy as np

#: Whole periods the harmonic is taken over (src/tools/rao.rs RAO_PERIODS).
PERIODS = 3


def wave_of(config: dict) -> tuple[float, float]:
    """(period T [s], amplitude a [m]) of a run in regular waves."""
    w = config.get("waves") or {}
    if w.get("kind") != "regular":
        raise ValueError("not a run in regular waves")
    if w.get("period") is None:
        raise ValueError("its waves give a wavelength, not a period: sweep waves.period")
    return float(w["period"]), float(w["amplitude"])


def first_harmonic(t: np.ndarray, w: np.ndarray, period: float, periods: int = PERIODS) -> np.ndarray:
    """|Ŵ| of each column of `w` (steps × points) over the last `periods` periods."""
    dt = t[1] - t[0]
    span = int(round(periods * period / dt))
    if span + 1 > len(t):
        raise ValueError(f"the run is shorter than {periods} periods of {period} s")
    tt, ww = t[-span - 1:], w[-span - 1:]
    weights = np.ones(len(tt))
    weights[0] = weights[-1] = 0.5
    omega = 2 * np.pi / period
    z = (weights * np.exp(1j * omega * tt)) @ ww
    return np.abs(2.0 * z / span)


def data_rao(cases, times_of, interface_x) -> dict:
    """From (name, changes, run) of each completed case (figures.load_sweep):
    the periods (ascending), X of the element centres, |W|/a there per period,
    and |W|/a at the deck's ends and middle (the output points nearest
    X = −L/2, 0, L/2)."""
    rows = []
    for _, _, run in cases:
        period, a = wave_of(run.archive.config)
        t = times_of(run, "/floating_beam")
        centres = first_harmonic(t, run.topics["/floating_beam"]["w_centres"], period) / a
        points = first_harmonic(t, run.topics["/floating_beam"]["w_points"], period) / a
        rows.append((period, centres, points))
    if not rows:
        raise ValueError("no completed case")
    rows.sort(key=lambda r: r[0])
    run = cases[0][2]
    xp = np.asarray(run.mesh["floating_points"], float)
    half = 0.5 * float(run.mesh["floating_length"])
    at = {name: int(np.argmin(np.abs(xp - x))) for name, x in (("X = −L/2", -half), ("X = 0", 0.0), ("X = +L/2", half))}
    return dict(
        periods=np.array([r[0] for r in rows]),
        x=interface_x(run),
        along=np.array([r[1] for r in rows]),
        at={name: np.array([r[2][i] for r in rows]) for name, i in at.items()},
    )


def rao(out, periods, x, along, at, save, plt) -> dict:
    """Draw the figure to `out` (with figures.py's `save` and pyplot)."""
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    for period, row in zip(periods, along):
        left.plot(x, row, label=f"T = {period:.3g} s")
    left.set_xlabel("X [m]")
    left.set_ylabel("|W|/a")
    left.set_title("RAO along the deck")
    left.legend(fontsize=8)
    for name, values in at.items():
        right.plot(periods, values, "o-", label=name)
    right.set_xlabel("wave period T [s]")
    right.set_ylabel("|W|/a")
    right.set_title("RAO at the deck's ends and middle")
    right.legend(fontsize=8)
    fig.tight_layout()
    save(fig, out)
    return dict(periods=periods, x=x, along=along, at=at)
