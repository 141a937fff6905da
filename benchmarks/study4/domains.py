"""The study's four domains (docs/experiments.md, "Step-size study"): what is run on each, how it is scored,
and the exploration rule, fixed before any result was seen and the same for every algorithm.

- ``puddle``: ``PuddleWorldGrid-v0`` (20 x 20 cells, random starts, 1000-step limit); score: mean
  return per episode over the budget (area under the learning curve; higher is better).
- ``mountain_car``: ``MountainCarTabular-v0`` (20 x 20 cells, 1000-step limit); score as puddle.
- ``cartpole``: ``NoisyCartPoleBoxes-v0`` without noise (pole.c's 162 boxes, start at zero, r = -1
  at failure only, 10,000-step trials); score: mean trial length in steps over the budget of
  trials (the return per trial is -1 for every failed trial, so it carries no information).
- ``chain``: ``RandomWalk21-v0`` (one action: C-Trace and SARSA(lambda) act as policy
  evaluators, i.e. constant-alpha every-visit Monte Carlo and TD(lambda)); score: RMS error of
  ``q_table[:, 0]`` against ``exact_values(21, gamma)`` after each episode, averaged over the
  budget (lower is better; the analysis negates it so that higher is better everywhere).

**Exploration rule** (one rule, chosen a priori, not tuned): epsilon-greedy with Q initialised to 0
(optimistic in all three control domains, where every reward is <= 0) and epsilon = 0.1, Sutton &
Barto's default, in the two grid worlds; epsilon = 0.01 on the pole-and-cart, where a controller
must survive thousands of steps and one random push in ten makes a failure likely within a few
hundred. The chain has one action, so exploration does not arise. gamma = 0.99 everywhere (the
package's default; the learners require gamma < 1).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from benchmarks.study4 import env_functions as ef
from benchmarks.study4.episodic_loop import empty_reference
from sb3_traces.envs.cartpole.env import MAX_EPISODE_STEPS as CARTPOLE_MAX_EPISODE_STEPS
from sb3_traces.envs.study import exact_values, mountain_car, puddle_world, random_walk

GAMMA = 0.99


@dataclass(frozen=True)
class Domain:
    """One study domain.

    :param name: short name used in run keys and the report
    :param title: name in figures and the report
    :param env_id: the registered gymnasium id the compiled functions reproduce
    :param reset: compiled ``reset(env_state, env_params, env_rng) -> obs``
    :param step: compiled ``step(env_state, action, env_params, env_rng) -> (obs, r, terminated)``
    :param state_size: length of ``env_state``
    :param max_episode_steps: the registered time limit
    :param score: ``"return"``, ``"length"`` or ``"rms_error"`` (see the module docstring)
    :param exploration: constructor arguments of the learners' exploration
    :param episodes: the budget in episodes, per scale
    :param make_params: the domain's ``env_params``
    """

    name: str
    title: str
    env_id: str
    reset: Callable
    step: Callable
    state_size: int
    max_episode_steps: int
    score: str
    exploration: dict
    episodes: dict = field(default_factory=dict)
    make_params: Callable[[], np.ndarray] = lambda: np.zeros(0)

    @property
    def higher_is_better(self) -> bool:
        """Whether a larger score is better (False only for the RMS error)."""
        return self.score != "rms_error"

    def reference(self) -> np.ndarray:
        """The exact values the chain is scored against (empty for the control domains)."""
        if self.score == "rms_error":
            return exact_values(random_walk.N_STATES, GAMMA)
        return empty_reference()

    @property
    def score_label(self) -> str:
        """Axis label of the score."""
        return {
            "return": "mean return per episode",
            "length": "mean trial length (steps)",
            "rms_error": "mean RMS error over episodes",
        }[self.score]


GRID_EXPLORATION = {"exploration": "epsilon_greedy", "epsilon": 0.1}
CARTPOLE_EXPLORATION = {"exploration": "epsilon_greedy", "epsilon": 0.01}

DOMAINS: dict[str, Domain] = {
    d.name: d
    for d in (
        Domain(
            "puddle", "puddle-world", "PuddleWorldGrid-v0", ef.puddle_reset, ef.puddle_step, 2,
            puddle_world.MAX_EPISODE_STEPS, "return", GRID_EXPLORATION,
            episodes={"quick": 20, "paper": 300},
        ),
        Domain(
            "mountain_car", "mountain-car", "MountainCarTabular-v0", ef.mountain_car_reset,
            ef.mountain_car_env_step, 2, mountain_car.MAX_EPISODE_STEPS, "return", GRID_EXPLORATION,
            episodes={"quick": 20, "paper": 300},
        ),
        Domain(
            "cartpole", "pole-and-cart", "NoisyCartPoleBoxes-v0", ef.cartpole_boxes_reset,
            ef.cartpole_boxes_step, ef.CARTPOLE_STATE_SIZE, CARTPOLE_MAX_EPISODE_STEPS, "length",
            CARTPOLE_EXPLORATION, episodes={"quick": 30, "paper": 300},
            make_params=ef.noiseless_cartpole_params,
        ),
        Domain(
            "chain", "21-state random walk", "RandomWalk21-v0", ef.random_walk_reset,
            ef.random_walk_env_step, 1, random_walk.MAX_EPISODE_STEPS, "rms_error", {},
            episodes={"quick": 20, "paper": 100},
        ),
    )
}
