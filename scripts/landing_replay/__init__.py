"""Replay a landing-fsi run archive (MCAP, JSON messages) into Rerun.

Modules: `archive` reads the archive (streaming, so a truncated file gives
what it holds), `recording` turns a run into Rerun columns, `blueprint`
lays the views out, `cli` is the command line (`scripts/replay`).
"""

#: The archive format version (metadata `format_version`) this tool reads.
SUPPORTED_FORMAT_VERSION = 1

#: Rerun application id of the recordings this tool makes.
APPLICATION_ID = "landing_fsi_replay"
