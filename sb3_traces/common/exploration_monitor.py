"""Warn, once, when a Q-table learner's exploration has degenerated during ``learn()``.

The monitor looks at windows of at least :data:`WINDOW` steps that end with an episode (so a long
trial that ends in a terminal update is one window), or at :data:`MAX_WINDOW` steps on a task
whose episodes do not end:

- **nearly greedy**: under 0.1 % non-policy actions. P- and C-Trace learn when a segment ends (a
  non-policy action, an episode's end), so they then learn slowly or, on a continuing task, not
  at all; 1-step Q-learning stops trying alternatives.
- **nearly random**: non-policy actions at 95 % or more of a uniform policy's share
  ``(n_actions - 1) / n_actions``: the greedy policy barely shows in what the learner does.
- **no update**: a trace learner made no table update at all in the window.

Each warning names the fix, is issued once per model (``UserWarning``) and is recorded as the
TensorBoard text ``exploration/warning``.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from sb3_traces.compiled.learn_loop import WINDOW_ACTIONS, WINDOW_NON_POLICY, WINDOW_UPDATES

WINDOW = 2_000
MAX_WINDOW = 5 * WINDOW
GREEDY_SHARE = 0.001
RANDOM_FRACTION = 0.95
#: updates per step below which a trace learner "rarely updates"
RARE_UPDATES = 0.01


class ExplorationMonitor:
    """Reads the window counters ``learn()`` keeps (``learn_loop.WINDOW_*``); :meth:`check` warns."""

    def __init__(self, algorithm: str, n_actions: int, uses_traces: bool) -> None:
        self.algorithm = algorithm
        self.n_actions = n_actions
        self.uses_traces = uses_traces
        self.warned: set[str] = set()
        self.actions = self.non_policy = self.updates = 0

    @staticmethod
    def start_window(stats: np.ndarray) -> None:
        stats[WINDOW_NON_POLICY] = stats[WINDOW_ACTIONS] = stats[WINDOW_UPDATES] = 0.0

    @staticmethod
    def window_complete(stats: np.ndarray, episode_ended: bool) -> bool:
        """True when the window is long enough to judge (then call :meth:`check`)."""
        actions = stats[WINDOW_ACTIONS]
        return actions >= MAX_WINDOW or (episode_ended and actions >= WINDOW)

    def diagnose(self, temperature_text: str) -> list[tuple[str, str]]:
        """``(kind, message)`` for each degenerate pattern of the window just ended."""
        found = []
        share = self.non_policy / self.actions if self.actions else 0.0
        if self.n_actions > 1 and share < GREEDY_SHARE:
            found.append(("greedy", (
                f"{self.algorithm}: only {share:.3%} of the last {self.actions:,} actions were exploratory "
                f"({temperature_text}): exploration has all but stopped"
                + (" and trace segments rarely end, so the table is rarely updated"
                   if self.uses_traces and self.updates < RARE_UPDATES * self.actions else "")
                + ". Raise the temperature (temperature='auto' with a larger relative_temperature, a larger T, "
                "or exploration='epsilon_greedy' with epsilon=0.1).")))
        uniform = (self.n_actions - 1) / self.n_actions
        if self.n_actions > 1 and share >= RANDOM_FRACTION * uniform:
            found.append(("random", (
                f"{self.algorithm}: {share:.1%} of the last {self.actions:,} actions were exploratory, about what "
                f"uniformly random actions give ({uniform:.1%}; {temperature_text}): the greedy policy barely "
                "shows. Lower the temperature (a smaller T or relative_temperature; temperature='auto' follows "
                "the reward's scale).")))
        if self.uses_traces and self.updates == 0:
            found.append(("no update", (
                f"{self.algorithm}: no table update in the last {self.actions:,} steps: no trace segment ended "
                "(no non-policy action, no episode end). Raise the temperature or give the task a time limit.")))
        return found

    def check(self, stats: np.ndarray, temperature_text: str, logger: Any) -> None:
        """At the end of a window: warn about what is new, then start the next window."""
        self.actions = int(stats[WINDOW_ACTIONS])
        self.non_policy = int(stats[WINDOW_NON_POLICY])
        self.updates = int(stats[WINDOW_UPDATES])
        for kind, message in self.diagnose(temperature_text):
            if kind not in self.warned:
                self.warned.add(kind)
                warnings.warn(message, UserWarning, stacklevel=4)
                logger.record("exploration/warning", message, exclude=("stdout", "log", "json", "csv"))
        self.start_window(stats)
