"""``ALGOS``: every algorithm by name, ours beside SB3's own, so a comparison is a loop over names.

:data:`LEARNERS` is the one list of this package's learners. Each class carries its own name
(``CTrace.name == "ctrace"``) and settings, and every table of names is derived from them: ``ALGOS``,
``sb3_traces``'s exports, the command line's help, rl-zoo3's algorithms, hyper-parameter tables
and optuna samplers. Adding an algorithm is its own folder plus one line here (docs/design.md,
"Adding an algorithm").
"""

from __future__ import annotations

import importlib

from stable_baselines3 import A2C, DDPG, DQN, PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm

from sb3_traces.common.tabular_algorithm import TabularAlgorithm

#: this package's learners as ``"module:Class"``, in the order the tables list them
LEARNERS: tuple[str, ...] = (
    "sb3_traces.qlearning:QLearning",
    "sb3_traces.ptrace:PTrace",
    "sb3_traces.qtrace:QTrace",
    "sb3_traces.ctrace:CTrace",
    "sb3_traces.boxes:BOXES",
    "sb3_traces.boxes_sl:BoxesSammutLaw",
    "sb3_traces.ahc:AHC",
    "sb3_traces.sarsa_lambda:SarsaLambda",
    "sb3_traces.q_lambda:QLambda",
    "sb3_traces.ctrace_dqn:CTraceDQN",
    "sb3_traces.ctrace_dqn:PTraceDQN",
)


def load_learner(entry: str) -> type[BaseAlgorithm]:
    """The class an entry of :data:`LEARNERS` names, checked to carry a name of its own."""
    module_name, _, class_name = entry.partition(":")
    cls = getattr(importlib.import_module(module_name), class_name)
    if "name" not in vars(cls) or not isinstance(cls.name, str):
        raise TypeError(f"{entry}: the class must set its own `name` (the name ALGOS lists it by)")
    return cls


def by_name(classes: list[type[BaseAlgorithm]]) -> dict[str, type[BaseAlgorithm]]:
    """``{cls.name: cls}``, refusing two classes with one name."""
    table: dict[str, type[BaseAlgorithm]] = {}
    for cls in classes:
        if cls.name in table:
            raise ValueError(f"{cls.__name__} and {table[cls.name].__name__} are both named {cls.name!r}")
        table[cls.name] = cls
    return table


_OURS = [load_learner(entry) for entry in LEARNERS]

#: tabular learners of this package
TABULAR_ALGOS: dict[str, type[BaseAlgorithm]] = by_name([cls for cls in _OURS if issubclass(cls, TabularAlgorithm)])

#: this package's learners with SB3's DQN Q-network (C-Trace's and P-Trace's returns as targets)
DEEP_TRACE_ALGOS: dict[str, type[BaseAlgorithm]] = by_name([cls for cls in _OURS if not issubclass(cls, TabularAlgorithm)])

#: SB3's deep-RL algorithms
SB3_ALGOS: dict[str, type[BaseAlgorithm]] = {"a2c": A2C, "ddpg": DDPG, "dqn": DQN, "ppo": PPO, "sac": SAC, "td3": TD3}

ALGOS: dict[str, type[BaseAlgorithm]] = {**TABULAR_ALGOS, **DEEP_TRACE_ALGOS, **SB3_ALGOS}


def get_algorithm(name: str) -> type[BaseAlgorithm]:
    """The class registered as ``name`` (case-insensitive), or a ValueError listing the known names."""
    try:
        return ALGOS[name.lower()]
    except KeyError:
        raise ValueError(f"unknown algorithm {name!r}; known: {', '.join(sorted(ALGOS))}") from None
