"""sb3-traces: actual-return reinforcement learning (Pendrith & Ryan 1996) for Stable-Baselines3.

Importing the package registers its gymnasium environments, bare (``"Hexapod-v0"``) and
namespaced (``"sb3_traces/Hexapod-v0"``), and nothing heavier: the learners (``from sb3_traces
import CTrace``: every class of ``sb3_traces.registry.LEARNERS``), the policies, ``ALGOS`` and
``get_algorithm`` are imported when first used, so ``sb3-traces --help`` starts without torch,
Stable-Baselines3 or numba.
"""

from __future__ import annotations

import importlib
import importlib.util
from typing import Any

from sb3_traces.compiled import install_hook

__version__ = "0.1.0"

install_hook.install()  # the compile cache follows every edit: installed when numba is imported

import sb3_traces.envs  # noqa: E402,F401  (registers the environments)
import sb3_traces.envs.study  # noqa: E402,F401
import sb3_traces.hardware  # noqa: E402,F401

#: names exported here, by the module that defines them (the learners are added from the registry)
_EXPORTS = {
    "ALGOS": "sb3_traces.registry",
    "get_algorithm": "sb3_traces.registry",
    "ActorCriticTablePolicy": "sb3_traces.policies",
    "BoxesTablePolicy": "sb3_traces.policies",
    "TabularQPolicy": "sb3_traces.policies",
}


def _learners() -> dict[str, str]:
    """Class name -> module of every learner of ``sb3_traces.registry.LEARNERS``."""
    from sb3_traces.registry import LEARNERS

    return {entry.partition(":")[2]: entry.partition(":")[0] for entry in LEARNERS}


def __getattr__(name: str) -> Any:
    """The learners, policies and registry, imported on first use (PEP 562)."""
    if name == "__all__":
        return sorted([*_EXPORTS, *_learners(), "__version__"])
    # a dunder probed by tools, or a submodule ``from sb3_traces import compiled`` is about to import
    if name.startswith("__") or importlib.util.find_spec(f"{__name__}.{name}") is not None:
        raise AttributeError(f"module 'sb3_traces' has no attribute {name!r}")
    module = _EXPORTS.get(name) or _learners().get(name)
    if module is None:
        raise AttributeError(f"module 'sb3_traces' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_EXPORTS, *_learners()})
