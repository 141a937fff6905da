"""Register an environment under its bare id and under the ``sb3_traces/`` namespace; check an id is registered.

gymnasium 1.x has no entry-point plugin loading, so ``import sb3_traces`` calls this for every
environment the package ships (docs/design.md, "Adding a domain").
"""

from __future__ import annotations

import difflib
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


def check_env_id(env_id: str) -> str:
    """``env_id`` if gymnasium knows it (``import sb3_traces`` registered ours), else a ValueError
    suggesting close ids and listing this package's envs."""
    if env_id in gym.registry:
        return env_id
    ours = sorted(name.split("/", 1)[1] for name in gym.registry if name.startswith(f"{NAMESPACE}/"))
    close = difflib.get_close_matches(env_id, list(gym.registry), n=3)
    hint = f" Did you mean {', '.join(close)}?" if close else ""
    raise ValueError(f"unknown env id {env_id!r}.{hint} This package's envs: {', '.join(ours)}.")
