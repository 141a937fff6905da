"""Learning-rate, temperature and epsilon schedules: what the learner used at every step.

SB3 evaluates a schedule at the progress remaining, ``1 - t / total`` before step ``t``. Two checks:

- the trace learners' tables after every step of a run with a jumping learning-rate schedule equal
  the definition (``tests/core/reference.py``) replayed on the recorded steps with that step's
  beta: a segment keeps the beta it started with, the 1-step updates take the current one;
- for every tabular class and every schedule it takes, a run with the schedule equals the same run
  made one ``learn(1)`` at a time with the schedule's value at that step set as a constant, and
  differs from the run at the schedule's starting value.
"""

from __future__ import annotations

import numpy as np
import pytest
from stable_baselines3.common.callbacks import BaseCallback

from sb3_traces import AHC, CTrace, PTrace, QLambda, QLearning, QTrace, SarsaLambda
from tests.core.reference import ReferenceLearner
from tests.core.tiny_envs import RecordSteps, loop_mdp

STEPS = 400
GAMMA = 0.9


def progress_before(t: int, total: int = STEPS) -> float:
    """SB3's progress remaining when step ``t`` (from 0) is taken."""
    return 1.0 - float(t) / float(total)


def jumping_rate(progress: float) -> float:
    """A learning rate that jumps between 0.9 and 0.15 every ~11 steps (so segments straddle jumps)."""
    return 0.9 if int(progress * 37) % 2 else 0.15


def falling_temperature(progress: float) -> float:
    return 0.05 + 10.0 * progress * progress


def falling_epsilon(progress: float) -> float:
    return progress


class TableAfterEveryStep(BaseCallback):
    def __init__(self) -> None:
        super().__init__()
        self.tables: list[np.ndarray] = []

    def _on_step(self) -> bool:
        self.tables.append(self.model.q_table.copy())
        return True


@pytest.mark.parametrize(
    "algorithm, rule", [(PTrace, "ptrace"), (QTrace, "qtrace"), (CTrace, "ctrace"), (QLearning, "qlearning")]
)
def test_learning_rate_schedule_gives_every_step_its_beta(algorithm, rule):
    env = RecordSteps(loop_mdp())
    snapshots = TableAfterEveryStep()
    model = algorithm(env, learning_rate=jumping_rate, gamma=GAMMA, temperature=0.7, q_init=0.0, seed=3)
    model.learn(STEPS, callback=snapshots)
    steps = env.steps
    assert len(steps) == len(snapshots.tables) == STEPS
    assert {step[4] for step in steps} == {0, 1, 2}, "the run needs terminations and truncations"
    reference = ReferenceLearner(rule, np.zeros_like(model.q_table), 1, GAMMA)
    non_policy = 0
    for t, (s, a, _, r, outcome, s_next) in enumerate(steps):
        non_policy += not reference.step(0, s, a, r, outcome, s_next, jumping_rate(progress_before(t)))
        np.testing.assert_allclose(snapshots.tables[t], reference.q, rtol=1e-10, atol=1e-12, err_msg=f"after step {t}")
    assert 20 < non_policy < STEPS - 20
    constant = algorithm(loop_mdp(), learning_rate=jumping_rate(1.0), gamma=GAMMA, temperature=0.7, q_init=0.0,
                         seed=3).learn(STEPS)
    assert not np.allclose(constant.q_table, model.q_table)


def tables_of(model) -> list[np.ndarray]:
    """Every array of the learning table (an array, or a namedtuple of arrays for AHC), copied."""
    table = model.policy.learning_table
    return [np.array(a) for a in (table if isinstance(table, tuple) else (table,))]


def same_tables(a, b) -> bool:
    return all(np.array_equal(x, y) for x, y in zip(tables_of(a), tables_of(b)))


def learnt_one_step_at_a_time(cls, kwargs, name, schedule):
    """``STEPS`` calls of ``learn(1)``, each with the schedule's value at that step as a constant."""
    model = cls(loop_mdp(), seed=5, **kwargs, **{name: schedule(1.0)})
    for t in range(STEPS):
        setattr(model, name, schedule(progress_before(t)))
        if name == "learning_rate":
            model._setup_lr_schedule()  # SB3 builds lr_schedule from learning_rate once, at set-up
        model.learn(1, reset_num_timesteps=(t == 0))
    return model


BOLTZMANN = [QLearning, PTrace, QTrace, CTrace, SarsaLambda, QLambda]
ZERO_START = {"q_init": 0.0}  # a fixed start: the optimistic bound rises with the rewards seen
CASES = [
    *[(cls, ZERO_START, "temperature", falling_temperature) for cls in BOLTZMANN],
    *[(cls, {**ZERO_START, "exploration": "epsilon_greedy"}, "epsilon", falling_epsilon) for cls in BOLTZMANN],
    *[(cls, {**ZERO_START, "temperature": 0.7}, "learning_rate", jumping_rate) for cls in BOLTZMANN],
    (AHC, {}, "learning_rate", jumping_rate),
]


@pytest.mark.parametrize("cls, kwargs, name, schedule", CASES, ids=[f"{c[0].__name__}-{c[2]}" for c in CASES])
def test_a_schedule_is_used_at_every_step(cls, kwargs, name, schedule):
    scheduled = cls(loop_mdp(), seed=5, **kwargs, **{name: schedule}).learn(STEPS)
    assert same_tables(scheduled, learnt_one_step_at_a_time(cls, kwargs, name, schedule))
    assert not same_tables(scheduled, cls(loop_mdp(), seed=5, **kwargs, **{name: schedule(1.0)}).learn(STEPS))


# ------------------------------------------------------------------ values checked where they are used
def _nan_between_check_points(good: float):
    """``good`` everywhere but (0.4995, 0.4999): no multiple of 1/1000 falls there, so the check
    at construction (at p = k/1000) passes, while a 10,000-step run takes steps at p = 0.4998, 0.4997 and 0.4996."""
    return lambda p: float("nan") if 0.4995 < p < 0.4999 else good


def _jumps_after_calls(calls: int, good: float, bad: float):
    """A schedule with state: ``good`` for its first ``calls`` calls, ``bad`` from then on."""
    count = [0]

    def schedule(p: float) -> float:
        count[0] += 1
        return good if count[0] <= calls else bad

    return schedule


@pytest.mark.parametrize("schedule, value", [
    (_nan_between_check_points(0.5), "nan"),
    (_jumps_after_calls(1_500, 0.5, 2.0), "2.0"),
], ids=["nan-between-check-points", "2.0-mid-run"])
def test_a_learning_rate_schedule_is_checked_at_every_value_used(schedule, value):
    model = QLearning(loop_mdp(), seed=0, learning_rate=schedule, q_init=0.0, exploration="epsilon_greedy")
    with pytest.raises(ValueError, match=rf"learning_rate \(beta\) must be in \(0, 1\], got {value} at progress "
                                         r"remaining 0\.\d+ \(a schedule"):
        model.learn(10_000)
    assert np.isfinite(model.q_table).all(), "refused before the value reached the table"
    assert 0 < model.num_timesteps < 10_000


def test_a_temperature_schedule_is_checked_at_every_value_used():
    model = QLearning(loop_mdp(), seed=0, temperature=_nan_between_check_points(100.0), q_init=0.0)
    with pytest.raises(ValueError, match=r"temperature must be > 0 and finite, got nan at progress remaining 0\.4998"):
        model.learn(10_000)
    assert model.num_timesteps == 5_002  # the step at p = 0.4998 was not taken


def test_an_epsilon_schedule_is_checked_at_every_value_used():
    model = QLearning(loop_mdp(), seed=0, exploration="epsilon_greedy", epsilon=_jumps_after_calls(1_500, 0.1, 1.5))
    with pytest.raises(ValueError, match=r"epsilon must be in \[0, 1\], got 1.5 at progress remaining"):
        model.learn(10_000)
