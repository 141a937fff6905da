"""When ``learn()`` dumps its logs: every ``log_interval`` episodes, as SB3's off-policy
algorithms do, and at least every ``STEPS_PER_LOGGED_EPISODE * log_interval`` steps, so that a
task with long episodes or none (the hexapod's 1000-step episodes, a continuing task) shows its
curves too: with the default ``log_interval=100``, a point every 1,000 steps at the latest.
``log_interval=0`` never dumps.
"""

from __future__ import annotations

#: Steps per episode of ``log_interval`` beyond which the logs are dumped by steps instead.
STEPS_PER_LOGGED_EPISODE = 10


def steps_between_dumps(log_interval: int) -> int:
    """The most steps between two dumps (0: never dump)."""
    return STEPS_PER_LOGGED_EPISODE * log_interval if log_interval > 0 else 0


def episodes_due(log_interval: int, episodes_before: int, episodes_now: int) -> bool:
    """Whether the episodes that just ended crossed a multiple of ``log_interval``."""
    return log_interval > 0 and episodes_now // log_interval > episodes_before // log_interval
