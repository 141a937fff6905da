"""Experiment 3 on the MuJoCo hexapod: the protocol, fixed before any learner ran on the robot.

The same protocol and rule as ``Hexapod-v0``'s (``benchmarks.hexapod``), sized to complete on
a shared, heavily loaded two-core machine within the session (this robot costs ~3 ms of CPU a
step, about 160 times the kinematic simulator's, and the runs had a small share of the CPU):

- **Runs**: continuing (no resets, as the paper's robot walked), learning factor 0.5, Boltzmann
  exploration, 5,000 steps per reported run (half the paper's "first hour": its first claim is
  judged over these 5,000 steps, and its "about 5,000 steps" one by the run's end, stricter than
  the kinematic report's 7,500), greedy checkpoints at 2,500 and 5,000 (1,000 steps each, no
  exploration, no learning).
- **The grid** (both learners alike): q_init = m x ``REWARD_UNIT`` / (1 - gamma) for m in 0, 1;
  T = t x ``REWARD_UNIT`` for t in 0.16, 0.5 (the kinematic robot's rule chose 0.048 and 0.16;
  its quick look here favoured the larger); gamma in 0.9, 0.95. ``REWARD_UNIT`` is this robot's
  gait's reward per step, measured on the gait alone before any learner ran.
- **The rule** (``hexapod_rule``, unchanged): each learner its best grid cell on the tuning seed
  100 by the mean on-line forward mickeys per 100 steps over 2,000-step runs (one seed and short
  runs, for cost, the same for both learners). Each learner then runs at its own chosen cell on
  the reported seeds 0-9: the comparison is rule against rule, as the kinematic report's
  "rule, continuing" rows.
- **References** (seeds 0-2, 2,000 steps each): the deterministic gait, the gait under each chosen cell's
  exploration over its own values (``gait_values``), random actions, the best box policy by hill
  climbing; SB3's PPO and DQN on ``HexapodPhysicsContinuous-v0`` at their project defaults
  (``deep_baselines``, seeds 0-1).
- **How non-Markov the boxes are** (``markov``): the report's measure on ``Hexapod-v0``, its
  loaded-servos variant and this robot side by side, same behaviours, same sample sizes
  (10,000 steps each).
"""

from __future__ import annotations

from typing import Any

from sb3_traces.envs.hexapod.constants import LOADED_SERVOS

ENV_ID = "HexapodPhysics-v0"
DEEP_ENV_ID = "HexapodPhysicsContinuous-v0"
#: the gait's reward per step on this robot (forward less lateral mickeys), measured over 300 steps
#: of the gait (143: 155 forward, 12 lateral) before any learner ran; the unit of q_init and T
REWARD_UNIT = 143.0
LEARNING_RATE = 0.5
MODEL_SEED = 7  # seed of the data behind the gait's values
#: the envs whose boxes are measured side by side: label -> env options of ``roll_out``
MARKOV_ENVS = {
    "Hexapod-v0": {"env_id": "Hexapod-v0"},
    "Hexapod-v0, loaded servos": {"env_id": "Hexapod-v0", "params": LOADED_SERVOS},
    "HexapodPhysics-v0": {"env_id": ENV_ID},
}
#: a labelled diagnostic, not a model of the robot the learners run on: a board without speed
#: limits, so that each command jumps to its target within a pulse frame and the boxes encode the
#: targets while the servos take their own, load-dependent time to get there
DIAGNOSTIC_ENVS = {"HexapodPhysics-v0, no board speed limit": {"env_id": ENV_ID,
                                                               "params": {"alpha_speed": 1e3, "beta_speed": 1e3}}}
#: the gait's reward per step on each measured env (the unit of its Boltzmann temperature)
MARKOV_REWARD_UNITS = {"Hexapod-v0": 62.0, "Hexapod-v0, loaded servos": 62.0, "HexapodPhysics-v0": REWARD_UNIT,
                       "HexapodPhysics-v0, no board speed limit": REWARD_UNIT}

SCALES: dict[str, dict[str, Any]] = {
    "quick": {"steps": 600, "tuning_steps": 400, "seeds": range(2), "tuning_seeds": range(100, 101),
              "q_multiples": (1.0,), "relative_temperatures": (0.16, 0.5), "gammas": (0.9,),
              "checkpoints": (300, 600), "reference_seeds": range(2), "reference_steps": 600, "model_steps": 1_000,
              "deep": ("dqn", "ppo"), "deep_seeds": range(1), "deep_steps": 600,
              "markov_steps": 2_000, "markov_relative_temperature": 0.16,
              "hill_climb": {"seeds": (0,), "steps": 200, "passes": 1, "boxes": 2}},
    "paper": {"steps": 5_000, "tuning_steps": 2_000, "seeds": range(10), "tuning_seeds": range(100, 101),
              "q_multiples": (0.0, 1.0), "relative_temperatures": (0.16, 0.5), "gammas": (0.9, 0.95),
              "checkpoints": (2_500, 5_000), "reference_seeds": range(3), "reference_steps": 2_000,
              "model_steps": 5_000, "deep": ("dqn", "ppo"), "deep_seeds": range(2), "deep_steps": 5_000,
              "markov_steps": 10_000, "markov_relative_temperature": 0.16,
              "hill_climb": {"seeds": (0,), "steps": 500, "passes": 1, "boxes": 6}},
}


def q_init_for(multiple: float, gamma: float) -> float:
    """The initial Q of every entry: ``multiple * REWARD_UNIT / (1 - gamma)``."""
    return float(multiple) * REWARD_UNIT / (1.0 - float(gamma))


def learner_settings(multiple: float, relative_temperature: float, gamma: float, steps: int,
                     checkpoints) -> dict[str, Any]:
    """A learner run's settings (``benchmarks.hexapod.run_learner``'s layout) on this robot."""
    return {"steps": int(steps), "protocol": "continuing", "env": {"env_id": ENV_ID},
            "q_init_multiple": float(multiple), "checkpoints": [int(c) for c in checkpoints],
            "hyper": {"learning_rate": LEARNING_RATE, "gamma": float(gamma),
                      "temperature": float(relative_temperature) * REWARD_UNIT,
                      "q_init": q_init_for(multiple, gamma)}}


def grid_settings(config: dict[str, Any], steps: int, checkpoints) -> list[dict[str, Any]]:
    """Learner settings of every (q_init multiple, T, gamma) cell of the grid."""
    return [learner_settings(m, t, g, steps, checkpoints) for m in config["q_multiples"]
            for t in config["relative_temperatures"] for g in config["gammas"]]
