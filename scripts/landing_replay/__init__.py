"""Tools for landing-fsi run archives (MCAP, JSON messages).

`read_archive(path)` reads a run into numpy, streaming (see `reader`).
Modules: `mcap_read` reads MCAP records without trusting the file,
`reader` is the public reader (`frames`: its pandas and xarray tables,
optional), `archive` reads a run for the replay
(streaming, so a truncated file gives what it holds), `recording` turns a
run into Rerun columns, `blueprint` lays the views out, `cli` is the
command line (`landing-replay`, `scripts/replay`).
"""

#: Every archive format version (metadata `format_version`) this tool reads,
#: with what each changed: the one place in Python that knows (the Rust side's
#: is `landing_fsi::archive::FORMAT_VERSION`). Fields added by a version are
#: optional to every reader here: an older archive simply lacks them.
FORMAT_VERSIONS = {
    1: "the first published archives",
    2: "/floating_beam and /landing_beam gain bending moment, shear force and vertical acceleration "
    "(moment_*, shear_*, w_ddot_*); /summary gains design_envelope and design_extremes; "
    "gear units: /gear gains per-unit arrays (unit_*), /mesh gear_units and gear_contact, "
    "/summary gear_units, /energy gear_switching and lift_work, and a new topic /events "
    "(unilateral gear) holds contact changes",
    3: "/energy gains numerical_dissipated (the time scheme's own energy change, 0 under Newmark); "
    "the metadata names generalized-alpha's parameters where a run uses it; "
    "/energy gains zone_absorbed where the run has an absorbing zone (water.absorbing_zone); "
    "design quantities under each gear unit: /gear gains unit_deck_w, unit_deck_w_ddot, unit_deck_moment, "
    "unit_deck_shear_left, unit_deck_shear_right (the floating beam at the unit's moving contact point) and "
    "unit_landing_moment; /summary gains gear_unit_envelopes",
    4: "incident waves (the configuration's waves), only where a run has them: /free_surface gains "
    "eta_incident and eta_total (its phi, phi_dot and eta are then the disturbance's), /energy gains "
    "incident_work; /pressure and /loads include the incident (Froude-Krylov) pressure",
}

#: The newest format version this tool reads (what landing-fsi writes now).
SUPPORTED_FORMAT_VERSION = max(FORMAT_VERSIONS)


def readable_versions() -> str:
    """The versions this tool reads, in words: "1, 2, 3 and 4"."""
    names = [str(v) for v in sorted(FORMAT_VERSIONS)]
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def has_design_quantities(version) -> bool:
    """Whether an archive of this format version holds M, V and accelerations."""
    try:
        return int(version) >= 2
    except (TypeError, ValueError):
        return False

#: Rerun application id of the recordings this tool makes.
APPLICATION_ID = "landing_fsi_replay"

#: What the tools need, as `pip` names them (module → distribution).
REQUIREMENTS = {"numpy": "numpy", "pyarrow": "pyarrow", "zstandard": "zstandard", "rerun": "rerun-sdk"}


def __getattr__(name):
    # The reader is imported on first use, so `landing_replay` itself (and
    # the dependency check of the command line) needs nothing installed.
    if name in ("read_archive", "Archive", "ArchiveError"):
        from . import reader

        return getattr(reader, name)
    raise AttributeError(f"module 'landing_replay' has no attribute {name!r}")


__all__ = ["read_archive", "Archive", "ArchiveError", "FORMAT_VERSIONS", "SUPPORTED_FORMAT_VERSION", "APPLICATION_ID"]
