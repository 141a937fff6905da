"""The conclusion study's domains (docs/experiments.md, "Step-size study"), registered on import.

| id | obs | actions | max_episode_steps |
|---|---|---|---|
| ``PuddleWorld-v0`` | Box(2) (x, y) | 4 | 1000 |
| ``PuddleWorldGrid-v0`` | Discrete(400): 20 x 20 grid | 4 | 1000 |
| ``MountainCarTabular-v0`` | Discrete(400): 20 x 20 position x velocity | 3 | 1000 |
| ``RandomWalk21-v0`` | Discrete(23): states 0..22, 0 and 22 terminal | 1 | 10000 |

Each is also registered as ``sb3_traces/<id>``. Time limits: 1000 for puddle-world is RLPy's
episode cap; mountain-car gets the same 1000, five times gymnasium's 200 (``MountainCar-v0``), as a
tabular learner starting from zero needs long first episodes to reach the goal and the study
compares learning speed, not a 200-step score. The random walk terminates with probability 1 (mean
episode 121 steps from the middle; the chance of lasting 10,000 steps is below 1e-40), so its
limit never cuts a prediction episode in practice and never biases the returns.

Every env accepts ``render_mode="rgb_array"`` (SB3 makes envs from ids with it). Each domain's
dynamics is one compiled pure function (``puddle_world_step``, ``mountain_car_step``,
``random_walk_step``), its noise passed in, and the grid encoder is ``grid_index_2d``, so a
compiled runner can reproduce an env step for step. The random walk's ground truth is
``exact_values(n_states, gamma)`` and ``rms_error(estimate, gamma)``; the package's learners take
gamma < 1, so score them against the gamma they learnt with.
"""

from sb3_traces.lazy_exports import lazy_exports
from sb3_traces.envs import time_limits
from sb3_traces.envs.registration import register_env

__all__ = [
    "ENV_IDS",
    "MountainCarEnv",
    "MountainCarTabularEnv",
    "PuddleWorldEnv",
    "PuddleWorldGridEnv",
    "RandomWalkEnv",
    "exact_values",
    "grid_cell",
    "grid_index_2d",
    "is_goal",
    "mountain_car_step",
    "puddle_penalty",
    "puddle_world_step",
    "random_walk_step",
    "rms_error",
]

_MODULE = "sb3_traces.envs.study"
register_env(
    "PuddleWorld-v0",
    f"{_MODULE}.puddle_world:PuddleWorldEnv",
    max_episode_steps=time_limits.PUDDLE_WORLD,
)
register_env(
    "PuddleWorldGrid-v0",
    f"{_MODULE}.puddle_world:PuddleWorldGridEnv",
    max_episode_steps=time_limits.PUDDLE_WORLD,
)
register_env(
    "MountainCarTabular-v0",
    f"{_MODULE}.mountain_car:MountainCarTabularEnv",
    max_episode_steps=time_limits.MOUNTAIN_CAR,
)
register_env(
    "RandomWalk21-v0",
    f"{_MODULE}.random_walk:RandomWalkEnv",
    max_episode_steps=time_limits.RANDOM_WALK,
    kwargs={"n_states": 21},
)

#: Every id this module registers (bare form; each also exists as ``sb3_traces/<id>``).
ENV_IDS = ("PuddleWorld-v0", "PuddleWorldGrid-v0", "MountainCarTabular-v0", "RandomWalk21-v0")

# the domains are imported when first used: registering the ids above loads no compiled dynamics
__getattr__, __dir__ = lazy_exports(__name__, {
    "mountain_car": "sb3_traces.envs.study.mountain_car",
    "puddle_world": "sb3_traces.envs.study.puddle_world",
    "random_walk": "sb3_traces.envs.study.random_walk",
    "grid_cell": "sb3_traces.envs.study.grid",
    "grid_index_2d": "sb3_traces.envs.study.grid",
    "MountainCarEnv": "sb3_traces.envs.study.mountain_car",
    "MountainCarTabularEnv": "sb3_traces.envs.study.mountain_car",
    "mountain_car_step": "sb3_traces.envs.study.mountain_car",
    "PuddleWorldEnv": "sb3_traces.envs.study.puddle_world",
    "PuddleWorldGridEnv": "sb3_traces.envs.study.puddle_world",
    "is_goal": "sb3_traces.envs.study.puddle_world",
    "puddle_penalty": "sb3_traces.envs.study.puddle_world",
    "puddle_world_step": "sb3_traces.envs.study.puddle_world",
    "RandomWalkEnv": "sb3_traces.envs.study.random_walk",
    "exact_values": "sb3_traces.envs.study.random_walk",
    "random_walk_step": "sb3_traces.envs.study.random_walk",
    "rms_error": "sb3_traces.envs.study.random_walk",
})
