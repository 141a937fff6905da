"""A table or learner state too large for the memory fails when it is built, with its size.

The limit is this machine's physical memory, or the one stated in the environment variable
``SB3_TRACES_MEMORY_LIMIT`` (bytes, or with a unit: ``"512M"``, ``"8G"``, ``"1.5T"``). Each array
of a table or a learner state is checked before it is allocated, so an observation space too
large for tabular learning is refused at construction, not deep inside ``learn()``.
"""

from __future__ import annotations

import os

MEMORY_LIMIT_VARIABLE = "SB3_TRACES_MEMORY_LIMIT"
_UNITS = {"": 1, "K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40}


def _parse_bytes(text: str) -> int:
    value = text.strip().upper().removesuffix("B")
    unit = value[-1:] if value[-1:] in _UNITS else ""
    try:
        number = float(value[: len(value) - len(unit)])
    except ValueError:
        number = -1.0
    if not number > 0:
        raise ValueError(f"{MEMORY_LIMIT_VARIABLE}={text!r}: give a number of bytes, e.g. 8G, 512M or 1000000000")
    return int(number * _UNITS[unit])


def memory_limit() -> tuple[int, str]:
    """(bytes, where the limit comes from)."""
    stated = os.environ.get(MEMORY_LIMIT_VARIABLE)
    if stated:
        return _parse_bytes(stated), f"{MEMORY_LIMIT_VARIABLE}={stated}"
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"), "this machine's memory"
    except (ValueError, OSError, AttributeError):  # pragma: no cover (no sysconf: no limit known)
        return 2**63, "no known limit"


def format_bytes(n_bytes: float) -> str:
    for unit in ("B", "KB", "MB", "GB", "TB", "PB"):
        if n_bytes < 1000 or unit == "PB":
            return f"{n_bytes:,.0f} {unit}" if unit == "B" else f"{n_bytes:,.1f} {unit}"
        n_bytes /= 1000
    raise AssertionError  # pragma: no cover


def check_allocation(n_bytes: int, what: str) -> None:
    """Raise MemoryError if ``what`` (e.g. "a Q-table of 10^9 x 2 entries") needs more than the limit."""
    limit, source = memory_limit()
    if n_bytes > limit:
        raise MemoryError(
            f"{what} would need {format_bytes(n_bytes)}, more than {format_bytes(limit)} ({source}). Use a coarser "
            f"observation space (e.g. fewer bins in DiscretizeObservation), or state a larger limit in "
            f"{MEMORY_LIMIT_VARIABLE} (e.g. 64G) if the memory is there."
        )
