"""The scale-free defaults: temperature='auto' and q_init='optimistic' (common/scale_free.py)."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.vec_env import DummyVecEnv

import sb3_traces  # noqa: F401  (registers the envs)
from sb3_traces import ALGOS, CTrace, PTrace, QLearning
from sb3_traces.common.scale_free import (
    TIED_TEMPERATURE,
    auto_temperature,
    discounted_run,
    mean_action_gap,
    optimistic_bound,
    raise_bound,
)
from sb3_traces.runner import run_cartpole, run_nonmarkov

def test_mean_action_gap_skips_tied_states():
    q = np.array([[0.0, 0.0, 0.0], [1.0, 4.0, 2.0], [-1.0, -1.0, -3.0], [5.0, 5.0, 5.0]])
    assert mean_action_gap(q) == (3.0 + 2.0) / 2
    assert mean_action_gap(np.zeros((3, 2))) == 0.0
    assert auto_temperature(np.zeros((3, 2)), 0.1) == TIED_TEMPERATURE
    assert auto_temperature(q, 0.1) == pytest.approx(0.25)


def test_raise_bound_lifts_only_the_entries_at_the_old_bound():
    q = np.array([[2.0, 0.5], [2.0, 2.0], [-1.0, 2.0000001]])
    assert raise_bound(q, 2.0, 7.0) == 3
    np.testing.assert_array_equal(q, [[7.0, 0.5], [7.0, 7.0], [-1.0, 2.0000001]])


def test_the_optimistic_start_is_the_best_discounted_run_and_never_below_zero():
    run, best = 0.0, 0.0
    for reward in (1.0, 2.0, -5.0, 3.0):
        run = discounted_run(run, reward, 0.5)
        best = max(best, run)
    assert best == 2.5  # 1, then 2 + 0.5 * 1 = 2.5, then -3.75, then 3 - 1.875 = 1.125
    assert optimistic_bound(best) == 2.5
    assert optimistic_bound(-3.0) == 0.0  # rewards <= 0 (the cart-pole's failure signal): U = 0


def _hexapod_run(reward_scale: float, steps: int = 3_000):
    rewards, ends = [], []

    class Recorder(gym.Wrapper):
        def step(self, action):
            result = self.env.step(action)
            rewards.append(result[1])
            ends.append(result[2] or result[3])
            return result

    env = Recorder(gym.make("Hexapod-v0", reward_scale=reward_scale, max_episode_steps=700))
    model = CTrace(env, seed=3, gamma=0.9)
    model.learn(steps)
    return model, np.array(rewards), np.array(ends)


def test_scaling_the_reward_scales_the_table_and_changes_nothing_else():
    """Scaling every reward by 4 (exact in floating point) scales the automatic temperature, the
    optimistic bound and so every entry by 4: the same actions, bit for bit. With a fixed T the
    runs would differ."""
    base, base_rewards, _ = _hexapod_run(1.0)
    scaled, scaled_rewards, _ = _hexapod_run(4.0)
    np.testing.assert_array_equal(scaled_rewards, 4.0 * base_rewards)
    np.testing.assert_array_equal(scaled.q_table, 4.0 * base.q_table)
    assert scaled.policy.temperature == 4.0 * base.policy.temperature
    assert base.policy.temperature != TIED_TEMPERATURE


def test_untried_entries_hold_the_best_discounted_run_of_rewards_seen():
    model, rewards, ends = _hexapod_run(1.0)
    run, best = 0.0, 0.0
    for reward, end in zip(rewards.astype(np.float32), ends):  # the learner sees float32 rewards
        run = float(reward) + 0.9 * run
        best = max(best, run)
        run = 0.0 if end else run  # a new episode (here the 700-step time limit) starts a new run
    assert ends.sum() == 4 and model.initial_value == best > 0.0
    assert model._reward_runs[0] == run != 0.0  # kept for a later learn(reset_num_timesteps=False)
    # never above the bound on any discounted return of the rewards seen, and well below it here
    assert best < 0.7 * rewards.max() / (1.0 - 0.9)
    untried = model.q_table == best
    assert untried.sum() > 100  # most of the 4,096 entries are never reached in 3,000 steps


@pytest.mark.parametrize("name", ["ctrace", "qlearning", "ptrace"])
def test_optimism_on_a_failure_signal_is_the_zero_start(name):
    """Rewards are <= 0 on the cart-pole: the optimistic bound is 0, the same run as q_init=0."""
    optimistic = ALGOS[name]("NoisyCartPoleBoxes-v0", seed=1).learn(5_000)
    zero = ALGOS[name]("NoisyCartPoleBoxes-v0", seed=1, q_init=0.0).learn(5_000)
    np.testing.assert_array_equal(optimistic.q_table, zero.q_table)
    assert optimistic.initial_value == 0.0


def test_a_single_action_starts_at_zero():
    model = CTrace("RandomWalk21-v0", seed=0).learn(2_000)
    assert model.initial_value == 0.0
    assert model.q_table[0, 0] == 0.0 and model.q_table[-1, 0] == 0.0  # terminal rows: never updated


def test_the_bound_and_the_temperature_mode_survive_save_and_load(tmp_path):
    model, _, _ = _hexapod_run(1.0, steps=1_000)
    model.save(tmp_path / "m")
    loaded = CTrace.load(tmp_path / "m", env="Hexapod-v0")
    assert loaded.temperature == "auto" and loaded.q_init == "optimistic"
    assert loaded.initial_value == model.initial_value
    loaded.learn(500, reset_num_timesteps=False)  # raises further from the saved bound, not from 0
    assert loaded.initial_value >= model.initial_value


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"temperature": "hot"}, "temperature must be 'auto'"),
        ({"q_init": "high"}, "q_init must be 'optimistic'"),
        ({"q_init": float("inf")}, "q_init must be finite"),
        ({"q_init": float("nan")}, "q_init must be finite"),
        ({"relative_temperature": 0.0}, "relative_temperature must be a finite number > 0"),
        ({"relative_temperature": "0.1"}, r"got the string '0.1'; convert it first"),
    ],
)
def test_bad_defaults_are_refused_with_the_fix(kwargs, message):
    with pytest.raises((ValueError, TypeError), match=message):
        CTrace("NonMarkov-v0", **kwargs)


def test_the_runner_asks_for_numbers():
    with pytest.raises(ValueError, match="needs a number for temperature.*temperature=0.02"):
        run_cartpole("ctrace", seed=0, max_total_steps=100)
    with pytest.raises(ValueError, match="needs a number for q_init.*q_init=0.0"):
        run_nonmarkov("ctrace", seed=0, trials=10, q_init="optimistic")
    assert run_nonmarkov("ctrace", seed=0, trials=10).settings  # q_init 0.0 unless given


def _warnings_of(model, steps):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model.learn(steps)
    return [str(w.message) for w in caught if issubclass(w.category, UserWarning)]


def test_a_nearly_greedy_learner_is_warned_once_naming_the_fix():
    env = gym.make("Hexapod-v0").unwrapped  # continuing: no time limit ends a segment
    model = CTrace(env, seed=0, gamma=0.9, exploration="epsilon_greedy", epsilon=0.0, q_init=0.0)
    messages = _warnings_of(model, 10_500)  # no episode ends: the monitor's longest window, 10,000 steps
    greedy = [m for m in messages if "exploration has all but stopped" in m]
    stalled = [m for m in messages if "no table update" in m]
    assert len(greedy) == 1 and "Raise the temperature" in greedy[0]
    assert len(stalled) == 1
    assert model._n_updates == 0


def test_a_nearly_random_learner_is_warned_and_it_reaches_tensorboard(tmp_path):
    model = QLearning("NoisyCartPoleBoxes-v0", seed=0, temperature=1e6, tensorboard_log=str(tmp_path))
    messages = _warnings_of(model, 4_000)
    assert sum("barely shows" in m for m in messages) == 1
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    run = next(tmp_path.iterdir())
    events = EventAccumulator(str(run), size_guidance={"tensors": 0}).Reload()
    assert any("exploration/warning" in tag for tag in events.Tags()["tensors"])


def test_the_automatic_default_explores_without_warnings_on_the_shipped_tasks():
    for env_id, steps in (("NoisyCartPoleBoxes-v0", 20_000), ("Hexapod-v0", 6_000), ("NonMarkov-v0", 6_000)):
        assert _warnings_of(CTrace(env_id, seed=0), steps) == [], env_id
    assert _warnings_of(PTrace("NoisyCartPoleBoxes-v0", seed=0), 20_000) == []


def test_p_trace_on_a_continuing_task_is_told_it_never_learns():
    """P-Trace keeps only pure returns to an episode's end: on the hexapod, cut at 1,000 steps,
    it never updates, and says so."""
    messages = _warnings_of(PTrace("Hexapod-v0", seed=0), 4_000)
    assert sum("no table update" in m for m in messages) == 1


class _OnesForSteps(gym.Env):
    """Reward 1 on every step of an episode ``length`` steps long (whatever the action)."""

    observation_space = gym.spaces.Discrete(8)
    action_space = gym.spaces.Discrete(2)

    def __init__(self, length: int):
        self.length, self.t = length, 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return 0, {}

    def step(self, action):
        self.t += 1
        return self.t, 1.0, self.t == self.length, False, {}


def test_each_env_of_a_vec_env_starts_its_own_run_at_its_own_episode_start():
    """Episodes of 2 and 5 steps side by side: the best run is the 5-step episode's, 1 + 0.9 + ...
    + 0.9**4. Runs not restarted would grow past it; all restarted when one env's episode ends
    would never reach it."""
    env = DummyVecEnv([lambda: _OnesForSteps(2), lambda: _OnesForSteps(5)])
    model = CTrace(env, seed=0, gamma=0.9)
    model.learn(60)
    assert model.initial_value == pytest.approx(sum(0.9**k for k in range(5)), rel=1e-6)
