"""Experiment 3 on the MuJoCo hexapod: the protocol, fixed before any learner ran on the robot.

The same protocol, grid, rule and criteria as ``Hexapod-v0``'s paper scale (``benchmarks.hexapod``),
mapped to this robot's reward unit; only the tuning is smaller, for cost (this robot costs about
2 ms of CPU a step, two orders of magnitude above the compiled kinematic simulator, so the
kinematic tuning, 2 learners x 48 cells x 5 seeds x 20,000 steps, would take about six CPU-hours
here; the one below took about half an hour):

- **Runs**: continuing (no resets, as the paper's robot walked), learning factor 0.5, Boltzmann
  exploration, 20,000 steps per reported run, seeds 0-9; greedy checkpoints (1,000 steps each, no
  exploration, no learning) at 1,000 to 10,000 every 1,000, then 12,500, 15,000, 17,500 and
  20,000, as on ``Hexapod-v0``. "Comparable to the gait" is ``hexapod_criteria``'s threshold and
  the claims are judged as in the kinematic report (on-line over the first 10,000 steps; a
  majority comparable by 7,500; "much less" = 10 % of the gait).
- **The grid** (both learners alike, 48 cells): q_init = m x ``REWARD_UNIT`` / (1 - gamma) for m
  in 0, 0.5, 1, 2; T = the kinematic grid's temperatures (3, 10, 30, 100) divided by the kinematic
  gait's reward per step (62), times this robot's ``REWARD_UNIT`` (T = 3/62, 10/62, 30/62 and
  100/62 of this gait's reward per step: the same exploration relative to what walking earns);
  gamma in 0.9, 0.95, 0.99.
- **The rule** (``hexapod_rule``, unchanged): each learner its best grid cell by the mean on-line
  forward mickeys per 100 steps on the tuning seed 100, over 5,000-step runs (the kinematic rule
  tunes on 5 seeds of 20,000 steps; one seed of 5,000 here, for cost, the same for both learners:
  a second seed was planned and dropped when the shared machine gave these runs under one core). Each learner then runs at its own chosen cell on the reported seeds: the comparison
  is rule against rule, as the kinematic report's "rule, continuing" rows.
- **References** (seeds 0-2, 20,000 steps each): the deterministic gait, the gait under each chosen
  cell's exploration over its own values (``gait_values``, from 5,000-step model data), random
  actions, the best box policy by hill climbing; SB3's PPO and DQN on
  ``HexapodPhysicsContinuous-v0`` at their project defaults (``deep_baselines``, seeds 0-4,
  20,000 steps).
- **How non-Markov the boxes are** (``markov``): the report's measure on ``Hexapod-v0``, its
  loaded-servos variant and this robot side by side, same behaviours, same sample sizes
  (10,000 steps each).
"""

from __future__ import annotations

from typing import Any

from benchmarks.hexapod.protocol import SCALES as KINEMATIC_SCALES
from benchmarks.hexapod.rule import REWARD_UNIT as KINEMATIC_REWARD_UNIT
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

#: the kinematic grid's temperatures relative to its gait's reward per step (3/62 ... 100/62)
RELATIVE_TEMPERATURES = tuple(t / KINEMATIC_REWARD_UNIT for t in KINEMATIC_SCALES["paper"]["temperatures"])

SCALES: dict[str, dict[str, Any]] = {
    "quick": {"steps": 600, "tuning_steps": 400, "seeds": range(2), "tuning_seeds": range(100, 101),
              "q_multiples": (1.0,), "relative_temperatures": RELATIVE_TEMPERATURES[1:3], "gammas": (0.9,),
              "checkpoints": (300, 600), "reference_seeds": range(2), "reference_steps": 600, "model_steps": 1_000,
              "deep": ("dqn", "ppo"), "deep_seeds": range(1), "deep_steps": 600,
              "markov_steps": 2_000, "markov_relative_temperature": 0.16,
              "hill_climb": {"seeds": (0,), "steps": 200, "passes": 1, "boxes": 2}},
    "paper": {"steps": 20_000, "tuning_steps": 5_000, "seeds": range(10), "tuning_seeds": range(100, 101),
              "q_multiples": KINEMATIC_SCALES["paper"]["q_multiples"], "relative_temperatures": RELATIVE_TEMPERATURES,
              "gammas": KINEMATIC_SCALES["paper"]["gammas"], "checkpoints": KINEMATIC_SCALES["paper"]["checkpoints"],
              "reference_seeds": range(3), "reference_steps": 20_000, "model_steps": 5_000,
              "deep": ("dqn", "ppo"), "deep_seeds": range(5), "deep_steps": 20_000,
              "markov_steps": 10_000, "markov_relative_temperature": 0.16,
              "hill_climb": {"seeds": (0,), "steps": 500, "passes": 1, "boxes": 6}},
}


def q_init_for(multiple: float, gamma: float) -> float:
    """The initial Q of every entry: ``multiple * REWARD_UNIT / (1 - gamma)``."""
    return float(multiple) * REWARD_UNIT / (1.0 - float(gamma))


def learner_settings(multiple: float, temperature: float, gamma: float, steps: int,
                     checkpoints) -> dict[str, Any]:
    """A learner run's settings (``benchmarks.hexapod.run_learner``'s layout) on this robot; the
    temperature in reward units (mickeys)."""
    return {"steps": int(steps), "protocol": "continuing", "env": {"env_id": ENV_ID},
            "q_init_multiple": float(multiple), "checkpoints": [int(c) for c in checkpoints],
            "hyper": {"learning_rate": LEARNING_RATE, "gamma": float(gamma), "temperature": float(temperature),
                      "q_init": q_init_for(multiple, gamma)}}


def grid_settings(config: dict[str, Any], steps: int, checkpoints) -> list[dict[str, Any]]:
    """Learner settings of every (q_init multiple, T, gamma) cell of the grid."""
    return [learner_settings(m, t * REWARD_UNIT, g, steps, checkpoints) for m in config["q_multiples"]
            for t in config["relative_temperatures"] for g in config["gammas"]]
