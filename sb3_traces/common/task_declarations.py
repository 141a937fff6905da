"""What an environment may declare about its task, for the Q-table learners' defaults.

An env's ``metadata`` may carry two of this package's keys; ``None`` for the matching learner
parameter takes the declared value, and anything passed wins.

- ``"discount"`` (``gamma=None``), else 0.99. **Our choice.** Where rewards come every step and
  the task runs on (the hexapod: the mickeys moved in this step), a short horizon suits it:
  ``gamma = 0.9`` values about ten steps ahead, more than a 6-step gait cycle, and lets optimism
  left in a zero-reward loop fade within a few visits; at 0.99 such values stay stale for hundreds
  of visits (measured in ``docs/algorithms.md``). Where the only signal is a failure far ahead
  (the cart-pole's -1), the horizon must be long: 0.99, the usual default of SB3.
- ``"relative_temperature"`` (``relative_temperature=None``), else the learner's own
  ``default_relative_temperature``. **Our choice.** How much exploration a task needs is a property
  of the task as much as of the learner: on the hexapod, which never ends, every learner's greedy
  walk improves with exploration up to random actions, while its walk during learning holds up to
  a point and then falls; on the cart-pole, exploration beyond a little drops the pole. The
  hexapod declares the largest ratio at which every learner's on-line walk stays within 5 % of its
  best (``benchmarks/defaults/exploration.py``; the measurements are in ``docs/algorithms.md``).
"""

from __future__ import annotations

from typing import Any

DEFAULT_GAMMA = 0.99


def env_metadata(vec_env: Any) -> dict[str, Any]:
    """``metadata`` of the first env of ``vec_env`` (a VecEnv, an Env, or None), else ``{}``."""
    if vec_env is None:
        return {}
    try:
        metadata = vec_env.get_attr("metadata", [0])[0]
    except (AttributeError, IndexError):
        metadata = getattr(vec_env, "metadata", None)
    return metadata or {}


def declared_discount(vec_env: Any) -> float:
    """``metadata["discount"]`` of the first env of ``vec_env``, else 0.99."""
    discount = env_metadata(vec_env).get("discount")
    return DEFAULT_GAMMA if discount is None else float(discount)


def declared_relative_temperature(vec_env: Any, default: float) -> float:
    """``metadata["relative_temperature"]`` of the first env of ``vec_env``, else ``default``."""
    ratio = env_metadata(vec_env).get("relative_temperature")
    return default if ratio is None else float(ratio)
