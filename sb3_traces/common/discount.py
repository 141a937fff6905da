"""The default discount: the one an environment declares for its task, else 0.99.

**Our choice.** Where rewards come every step and the task runs on (the hexapod: the mickeys moved
in this step), a short horizon suits it: ``gamma = 0.9`` values about ten steps ahead, more than a
6-step gait cycle, and lets optimism left in a zero-reward loop fade within a few visits; at 0.99
such values stay stale for hundreds of visits (measured in ``docs/algorithms.md``). Where the only
signal is a failure far ahead (the cart-pole's -1), the horizon must be long: 0.99, the usual
default of SB3. So an environment may declare its discount as ``metadata["discount"]`` (this
package's hexapod envs do), and ``gamma=None`` takes it; anything else gets 0.99.
"""

from __future__ import annotations

from typing import Any

DEFAULT_GAMMA = 0.99


def declared_discount(vec_env: Any) -> float:
    """``metadata["discount"]`` of the first env of ``vec_env`` (a VecEnv, or None), else 0.99."""
    if vec_env is None:
        return DEFAULT_GAMMA
    try:
        metadata = vec_env.get_attr("metadata", [0])[0]
    except (AttributeError, IndexError):
        metadata = getattr(vec_env, "metadata", None)
    discount = (metadata or {}).get("discount")
    return DEFAULT_GAMMA if discount is None else float(discount)
