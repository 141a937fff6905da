"""``ALGOS``: every algorithm by name, ours beside SB3's own, so a comparison is a loop over names."""

from __future__ import annotations

from stable_baselines3 import A2C, DDPG, DQN, PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm

from sb3_traces.ahc import AHC
from sb3_traces.boxes import BOXES
from sb3_traces.boxes_sl import BoxesSammutLaw
from sb3_traces.ctrace import CTrace
from sb3_traces.ctrace_dqn import CTraceDQN, PTraceDQN
from sb3_traces.ptrace import PTrace
from sb3_traces.q_lambda import QLambda
from sb3_traces.qlearning import QLearning
from sb3_traces.qtrace import QTrace
from sb3_traces.sarsa_lambda import SarsaLambda

#: tabular learners of this package
TABULAR_ALGOS: dict[str, type[BaseAlgorithm]] = {
    "qlearning": QLearning,
    "ptrace": PTrace,
    "qtrace": QTrace,
    "ctrace": CTrace,
    "boxes": BOXES,
    "boxes_sl": BoxesSammutLaw,
    "ahc": AHC,
    "sarsa_lambda": SarsaLambda,
    "q_lambda": QLambda,
}

#: this package's learners with SB3's DQN Q-network (C-Trace's and P-Trace's returns as targets)
DEEP_TRACE_ALGOS: dict[str, type[BaseAlgorithm]] = {"ctrace_dqn": CTraceDQN, "ptrace_dqn": PTraceDQN}

#: SB3's deep-RL algorithms
SB3_ALGOS: dict[str, type[BaseAlgorithm]] = {"a2c": A2C, "ddpg": DDPG, "dqn": DQN, "ppo": PPO, "sac": SAC, "td3": TD3}

ALGOS: dict[str, type[BaseAlgorithm]] = {**TABULAR_ALGOS, **DEEP_TRACE_ALGOS, **SB3_ALGOS}


def get_algorithm(name: str) -> type[BaseAlgorithm]:
    """The class registered as ``name`` (case-insensitive), or a ValueError listing the known names."""
    try:
        return ALGOS[name.lower()]
    except KeyError:
        raise ValueError(f"unknown algorithm {name!r}; known: {', '.join(sorted(ALGOS))}") from None
