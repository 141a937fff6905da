"""The benchmark's ``DQN n=k`` learners regress on k-step returns: built as every run builds them,
their replay buffer is SB3's ``NStepReplayBuffer`` with ``n_steps == k``, a sampled target is the
k-step return computed by hand from the recorded trajectory, and a saved model loads with the same
buffer (SB3 warns at load that ``n_steps`` "is ignored because a custom replay_buffer_class" was
passed; the buffer keeps its own ``n_steps``, as checked here)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3 import DQN
from stable_baselines3.common.buffers import NStepReplayBuffer
from stable_baselines3.common.monitor import Monitor

from benchmarks.deep_ctrace import run
from benchmarks.deep_ctrace.protocol import MATCHED_N, PAPER_SUITE, make_keys

#: on CartPole-v1 two of its tuned train_freq (256), below its learning_starts (1,000): random actions, no
#: update; elsewhere (learning_starts 0) updates run, and both sides of a check use the final target network
STEPS = 512


class Recorder(gym.Wrapper):
    """Distinct rewards (the step's index) and a record of every step, in the buffer's order."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        self.rewards, self.terminated, self.truncated, self.next_observations = [], [], [], []

    def step(self, action):
        observation, _, terminated, truncated, info = self.env.step(action)
        reward = float(len(self.rewards) % 7 + 1)
        self.rewards.append(reward)
        self.terminated.append(terminated)
        self.truncated.append(truncated)
        self.next_observations.append(observation)
        return observation, reward, terminated, truncated, info


def n_step_keys(domain: str):
    return [k for k in make_keys("paper") if k["domain"] == domain and k["settings"]["kwargs"].get("n_steps", 1) > 1]


#: (domain, settings, n) of every n-step learner of the paper grid
N_STEP_LEARNERS = sorted({(k["domain"], k["settings"]["hyper"], k["settings"]["kwargs"]["n_steps"])
                          for k in make_keys("paper") if k["settings"]["kwargs"].get("n_steps", 1) > 1})


def hand_target(recorder: Recorder, model: DQN, start: int, n: int) -> float:
    """``sum_j gamma^j r_{start+j}`` over at most ``n`` rewards (to the episode's end), plus
    ``gamma^m max_a Q_target(s_{start+m}, a)`` unless the episode terminated."""
    total, gamma = 0.0, model.gamma
    for m in range(n):
        t = start + m
        total += gamma**m * recorder.rewards[t]
        if recorder.terminated[t] or recorder.truncated[t]:
            break
    bootstrap = 0.0 if recorder.terminated[t] else float(model.q_net_target(
        th.as_tensor(np.asarray(recorder.next_observations[t])[None], dtype=th.float32)).max())
    return total + gamma ** (m + 1) * bootstrap


def test_paper_grid_has_the_three_n_step_learners_on_each_suite_domain():
    for domain, _, _ in PAPER_SUITE:
        assert sorted({k["settings"]["kwargs"]["n_steps"] for k in n_step_keys(domain)}) == [3, 10, MATCHED_N[domain].n]


@pytest.mark.parametrize("domain, hyper, n", N_STEP_LEARNERS)
def test_benchmark_n_step_dqn_regresses_on_n_step_returns(tmp_path, domain, hyper, n):
    key = next(k for k in n_step_keys(domain) if (k["settings"]["hyper"], k["settings"]["kwargs"]["n_steps"]) == (hyper, n))
    recorder = Recorder(run.make_env(domain, key["settings"]["env"]))
    model = run.build_model(key, Monitor(recorder)).learn(STEPS)
    buffer = model.replay_buffer
    assert isinstance(buffer, NStepReplayBuffer) and (buffer.n_steps, buffer.gamma) == (n, model.gamma)
    assert buffer.pos == STEPS == len(recorder.rewards)

    starts = np.arange(STEPS - n)  # clear of the buffer's newest step (SB3 cuts sampling there)
    samples = buffer._get_samples(starts)
    with th.no_grad():
        next_q = model.q_net_target(samples.next_observations).max(dim=1, keepdim=True).values
        targets = (samples.rewards + (1 - samples.dones) * samples.discounts * next_q).squeeze(1).numpy()
        expected = np.array([hand_target(recorder, model, int(t), n) for t in starts])
        one_step = np.array([hand_target(recorder, model, int(t), 1) for t in starts])
    np.testing.assert_allclose(targets, expected, rtol=1e-5)
    assert not np.allclose(targets, one_step, rtol=1e-3)  # so a dropped n_steps would fail above

    model.save(tmp_path / "model")
    with pytest.warns(UserWarning, match="is ignored because a custom"):  # SB3's load path; harmless
        loaded = DQN.load(tmp_path / "model", device="cpu")
    assert isinstance(loaded.replay_buffer, NStepReplayBuffer) and loaded.replay_buffer.n_steps == n
