"""What the runs cost, from their own records: the wall time each run took in its worker
(``elapsed_s``, written by the sweep), summed, and shown in one unit. Every report's figure comes
from here."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any


def worker_seconds(records: Iterable[dict[str, Any]]) -> float:
    """The runs' wall times summed (``elapsed_s`` of each record), in seconds."""
    return float(sum(r["elapsed_s"] for r in records))


def worker_time(seconds: float) -> str:
    """A total of runs' wall times in the largest unit that reads well (hours, minutes or seconds)."""
    if seconds >= 3600:
        return f"{seconds / 3600:.1f} worker-hours"
    if seconds >= 60:
        return f"{seconds / 60:.1f} worker-minutes"
    return f"{seconds:.1f} worker-seconds"
