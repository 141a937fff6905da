"""A table or learner state that would not fit fails at construction, with its size."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from sb3_traces import AHC, BOXES, CTrace, QLambda, QLearning, SarsaLambda
from sb3_traces.common.memory import MEMORY_LIMIT_VARIABLE, memory_limit
from sb3_traces.common.traces import allocate_traces


class HugeDiscreteEnv(gym.Env):
    """Only a shape: Discrete(n_states) observations, two actions (never stepped here)."""

    def __init__(self, n_states: int) -> None:
        self.observation_space = gym.spaces.Discrete(n_states)
        self.action_space = gym.spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return 0, {}

    def step(self, action):
        return 0, 0.0, False, False, {}


def test_a_table_larger_than_the_machine_is_refused_with_its_size():
    with pytest.raises(MemoryError, match=r"Q-table of 1,000,000,000,000 states x 2 actions would need 16\.0 TB"):
        CTrace(HugeDiscreteEnv(10**12))


@pytest.mark.parametrize(
    "algorithm, what",
    [(SarsaLambda, "eligibility traces"), (QLambda, "eligibility traces"), (BOXES, "BOXES"), (AHC, "AHC traces|actor-critic")],
)
def test_a_stated_limit_refuses_the_learner_state_or_table_at_construction(monkeypatch, algorithm, what):
    monkeypatch.setenv(MEMORY_LIMIT_VARIABLE, "4M")  # the 400k-entry Q-table (3.2 MB) fits, dense traces do not
    with pytest.raises(MemoryError, match=rf"({what}).* would need [\d.]+ MB, more than 4\.2 MB \({MEMORY_LIMIT_VARIABLE}=4M\)"):
        algorithm(HugeDiscreteEnv(200_000))


def test_below_the_limit_nothing_is_refused_and_a_sparse_trace_set_needs_little(monkeypatch):
    monkeypatch.setenv(MEMORY_LIMIT_VARIABLE, "3M")
    assert QLearning(HugeDiscreteEnv(100_000)).q_table.shape == (100_000, 2)
    assert CTrace(HugeDiscreteEnv(100_000))._learner_state.capacity == 4096  # O(active pairs), not 200,000
    with pytest.raises(MemoryError, match="trace sets of 1000 env"):
        allocate_traces(1000, 10**6)


def test_a_bad_limit_names_the_fix(monkeypatch):
    monkeypatch.setenv(MEMORY_LIMIT_VARIABLE, "lots")
    with pytest.raises(ValueError, match="e.g. 8G"):
        memory_limit()
    monkeypatch.setenv(MEMORY_LIMIT_VARIABLE, "1.5g")
    assert memory_limit()[0] == int(1.5 * 2**30)
    monkeypatch.delenv(MEMORY_LIMIT_VARIABLE)
    assert memory_limit()[0] > 2**30 and np.isfinite(memory_limit()[0])
