"""Register an environment under its bare id and under the ``sb3_traces/`` namespace.

gymnasium 1.x has no entry-point plugin loading, so ``import sb3_traces`` calls this for every
environment the package ships (docs/design.md, "Adding a domain").
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

NAMESPACE = "sb3_traces"


def register_env(env_id: str, entry_point: str, **kwargs: Any) -> None:
    """Register ``env_id`` (e.g. ``"Hexapod-v0"``) bare and as ``"sb3_traces/Hexapod-v0"``.

    Idempotent: re-importing the package (or reloading a module) does not warn or re-register.
    """
    for full_id in (env_id, f"{NAMESPACE}/{env_id}"):
        if full_id not in gym.registry:
            gym.register(id=full_id, entry_point=entry_point, **kwargs)
