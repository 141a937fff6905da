"""The paper's domains as gymnasium environments, registered on import (bare and ``sb3_traces/``).

===========================  =====================  ==========  ==================
id                           observation            actions     max_episode_steps
===========================  =====================  ==========  ==================
``NoisyCartPole-v0``         Box(4) float32         Discrete(2) 10,000 (criterion)
``NoisyCartPoleBoxes-v0``    Discrete(162) BOXES    Discrete(2) 10,000 (criterion)
``NonMarkov-v0``             Discrete(4)            Discrete(2) none (2-step trials)
``Hexapod-v0``               Discrete(1024)         Discrete(4) 1,000 (reporting)
``HexapodContinuous-v0``     Box(6) float32         Discrete(4) 1,000 (reporting)
``HexapodPhysics-v0``        Discrete(1024)         Discrete(4) 1,000 (reporting)
``HexapodPhysicsContinuous`` Box(33) float32        Discrete(4) 1,000 (reporting)
===========================  =====================  ==========  ==================

``gymnasium.make(id, max_episode_steps=-1)`` removes a time limit. ``DiscretizeObservation`` puts
any Box-observation env in front of the tabular learners.
"""

from sb3_traces.lazy_exports import lazy_exports
from sb3_traces.envs import time_limits
from sb3_traces.envs.registration import register_env

CARTPOLE_MAX_EPISODE_STEPS = time_limits.CARTPOLE
HEXAPOD_MAX_EPISODE_STEPS = time_limits.HEXAPOD

register_env(
    "NoisyCartPole-v0",
    "sb3_traces.envs.cartpole.env:NoisyCartPoleEnv",
    max_episode_steps=CARTPOLE_MAX_EPISODE_STEPS,
)
register_env(
    "NoisyCartPoleBoxes-v0",
    "sb3_traces.envs.cartpole.env:NoisyCartPoleBoxesEnv",
    max_episode_steps=CARTPOLE_MAX_EPISODE_STEPS,
)
register_env("NonMarkov-v0", "sb3_traces.envs.nonmarkov:NonMarkovEnv")
register_env(
    "Hexapod-v0", "sb3_traces.envs.hexapod.env:HexapodEnv", max_episode_steps=HEXAPOD_MAX_EPISODE_STEPS
)
register_env(
    "HexapodContinuous-v0",
    "sb3_traces.envs.hexapod.env:HexapodEnv",
    max_episode_steps=HEXAPOD_MAX_EPISODE_STEPS,
    kwargs={"continuous_observation": True},
)
register_env(  # the MuJoCo robot; imported (with mujoco) only when made
    "HexapodPhysics-v0",
    "sb3_traces.envs.hexapod_physics.env:HexapodPhysicsEnv",
    max_episode_steps=HEXAPOD_MAX_EPISODE_STEPS,
)
register_env(
    "HexapodPhysicsContinuous-v0",
    "sb3_traces.envs.hexapod_physics.env:HexapodPhysicsEnv",
    max_episode_steps=HEXAPOD_MAX_EPISODE_STEPS,
    kwargs={"continuous_observation": True},
)

#: Every id this module registers (bare form; each also exists as ``sb3_traces/<id>``).
ENV_IDS = (
    "NoisyCartPole-v0",
    "NoisyCartPoleBoxes-v0",
    "NonMarkov-v0",
    "Hexapod-v0",
    "HexapodContinuous-v0",
    "HexapodPhysics-v0",
    "HexapodPhysicsContinuous-v0",
)

__all__ = [
    "ENV_IDS",
    "AlternatingTripodGait",
    "DiscretizeObservation",
    "HexapodEnv",
    "NoisyCartPoleBoxesEnv",
    "NoisyCartPoleEnv",
    "NonMarkovEnv",
    "alternating_tripod_gait",
]

# the classes are imported when first used: registering the ids above loads no compiled dynamics
__getattr__, __dir__ = lazy_exports(__name__, {
    "AlternatingTripodGait": "sb3_traces.envs.hexapod_gait",
    "DiscretizeObservation": "sb3_traces.envs.discretize",
    "HexapodEnv": "sb3_traces.envs.hexapod.env",
    "NoisyCartPoleBoxesEnv": "sb3_traces.envs.cartpole.env",
    "NoisyCartPoleEnv": "sb3_traces.envs.cartpole.env",
    "NonMarkovEnv": "sb3_traces.envs.nonmarkov",
    "alternating_tripod_gait": "sb3_traces.envs.hexapod_gait",
})
