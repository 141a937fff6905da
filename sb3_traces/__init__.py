"""sb3-traces: actual-return reinforcement learning (Pendrith & Ryan 1996) for Stable-Baselines3.

Importing the package registers its gymnasium environments, bare (``"Hexapod-v0"``) and
namespaced (``"sb3_traces/Hexapod-v0"``).
"""

__version__ = "0.1.0"

from sb3_traces.compiled import cache as compile_cache

compile_cache.install()  # before any compiled function is defined: the cache follows every edit

import sb3_traces.envs  # noqa: F401  (registers the environments)
import sb3_traces.envs.study  # noqa: F401
import sb3_traces.hardware  # noqa: F401
from sb3_traces.ahc import AHC
from sb3_traces.boxes import BOXES
from sb3_traces.boxes_sl import BoxesSammutLaw
from sb3_traces.ctrace import CTrace
from sb3_traces.ctrace_dqn import CTraceDQN, PTraceDQN
from sb3_traces.policies import ActorCriticTablePolicy, BoxesTablePolicy, TabularQPolicy
from sb3_traces.ptrace import PTrace
from sb3_traces.q_lambda import QLambda
from sb3_traces.qlearning import QLearning
from sb3_traces.qtrace import QTrace
from sb3_traces.sarsa_lambda import SarsaLambda
from sb3_traces.registry import ALGOS, get_algorithm

__all__ = [
    "AHC",
    "ALGOS",
    "BOXES",
    "BoxesSammutLaw",
    "ActorCriticTablePolicy",
    "BoxesTablePolicy",
    "CTrace",
    "CTraceDQN",
    "PTrace",
    "PTraceDQN",
    "QLambda",
    "QLearning",
    "QTrace",
    "SarsaLambda",
    "TabularQPolicy",
    "get_algorithm",
    "__version__",
]
