"""A learner written outside the package never runs old code from the on-disk cache.

The learner below lives in a file of its own (as a user's would), its step calling a helper; the
helper is edited between two fresh processes sharing one cache. The compiled runner, which binds
the learner into its loop, and ``learn()`` must both give the new result.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pytest

LEARNER = textwrap.dedent(
    """
    import numba
    from sb3_traces import QLearning
    from {helper_module} import reward_bonus


    @numba.njit(cache=True)
    def bonus(q, s, a):
        return reward_bonus()


    @numba.njit(cache=True)
    def bonus_step(q, tr, e, s, a, is_policy, r, outcome, s_next, beta, gamma, behaviour):
        q[s, a] += bonus(q, s, a)
        return 1


    class BonusLearner(QLearning):
        step_function = bonus_step
    """
)
HELPER = textwrap.dedent(
    """
    import numba


    @numba.njit(cache=True)
    def reward_bonus():
        return {value}
    """
)
PROBE = textwrap.dedent(
    """
    from bonus_learner import BonusLearner
    from sb3_traces.runner import run_nonmarkov

    run = run_nonmarkov(BonusLearner, seed=0, trials=5)
    model = BonusLearner("NonMarkov-v0", seed=0, q_init=0.0, temperature=1.0)
    model.learn(10)
    print(run.table.sum(), model.q_table.sum())
    """
)


def _write(directory, helper_value: str, helper_in_own_file: bool) -> None:
    helper = HELPER.format(value=helper_value)
    if helper_in_own_file:
        (directory / "bonus_helpers.py").write_text(helper)
        learner = LEARNER.format(helper_module="bonus_helpers")
    else:
        learner = LEARNER.replace("from {helper_module} import reward_bonus\n", "") + helper
    (directory / "bonus_learner.py").write_text(learner)


def _probe(directory) -> tuple[float, float]:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(directory), os.environ.get("PYTHONPATH", "")])}
    result = subprocess.run([sys.executable, "-B", "-c", PROBE], cwd=directory, env=env, capture_output=True,
                            text=True, timeout=900)
    assert result.returncode == 0, result.stderr[-3000:]
    runner_sum, learn_sum = map(float, result.stdout.split())
    return runner_sum, learn_sum


@pytest.mark.parametrize("helper_in_own_file", [False, True], ids=["helper-in-the-same-file", "helper-in-another-file"])
def test_an_edit_to_a_helper_of_an_external_learner_gives_the_new_result(tmp_path, helper_in_own_file):
    """10 steps, each adding the helper's value to one entry: the table sums to 10 x the value."""
    _write(tmp_path, "1.0", helper_in_own_file)
    assert _probe(tmp_path) == (10.0, 10.0)  # compiled and cached
    assert _probe(tmp_path) == (10.0, 10.0)  # from the cache
    _write(tmp_path, "2.25", helper_in_own_file)
    assert _probe(tmp_path) == (22.5, 22.5)
