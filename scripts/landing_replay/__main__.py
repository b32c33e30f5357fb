"""`python -m landing_replay ARCHIVE …` (what `scripts/replay` runs)."""

from .cli import run

run()
