"""One run of the deep C-Trace benchmark: train a learner for its budget on one domain, then measure.

Every learner sees what DQN sees: the env's own observation (the non-Markov problem's four states
one-hot, as SB3 encodes a ``Discrete`` observation) and reward. Measures: on-line (the training
episodes' returns, learning included; the area under that learning curve) and greedy after
training (episodic domains: 20 episodes from fixed seeds; hexapod: 1,000 steps; non-Markov: the
exact payoff of the greedy policy). Each episodic model is saved, loaded and checked to act as
before. Torch runs with one thread and deterministic algorithms, recorded in each result: a run
repeats bit for bit on the same machine with the same library versions.
"""

from __future__ import annotations

import platform
import tempfile
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import stable_baselines3
import torch
from stable_baselines3.common.monitor import Monitor

from benchmarks.deep_ctrace.protocol import CURVE_BINS, EPISODE_STEPS, EVAL_EPISODES, HEXAPOD, NONMARKOV, NOISY_CARTPOLE
from benchmarks.hexapod.protocol import EVAL_STEPS
from benchmarks.hexapod.rollouts import ForwardMickeys, per_window
from benchmarks.nonmarkov.protocol import TRIAL_STEPS
from benchmarks.nonmarkov.run import payoff_measures
from sb3_traces.registry import ALGOS

#: the cart-poles: an evaluation episode "balances" at their 500-step limit
CART_POLES = ("CartPole-v1", NOISY_CARTPOLE)


def make_env(domain: str, env_kwargs: dict[str, Any]) -> gym.Env:
    """The training env of ``domain`` (``env_kwargs``: the noisy pole-and-cart's noise)."""
    if domain == NOISY_CARTPOLE:
        return gym.make(domain, reward_mode="survival", start_state="random", max_episode_steps=EPISODE_STEPS, **env_kwargs)
    if domain == HEXAPOD:
        return ForwardMickeys(gym.make(domain))
    return gym.make(domain)


# --------------------------------------------------------------------------- measures
def binned_curve(lengths: list[int], returns: list[float], steps: int, bins: int = CURVE_BINS) -> list[float | None]:
    """Mean return of the training episodes that ended in each of ``bins`` equal spans of steps."""
    ends = np.cumsum(lengths)
    index = np.minimum((ends - 1) * bins // steps, bins - 1)
    values = np.asarray(returns, dtype=float)
    return [round(float(values[index == b].mean()), 3) if np.any(index == b) else None for b in range(bins)]


def area_under_curve(lengths: list[int], returns: list[float]) -> float:
    """The area under the on-line learning curve (each training step scored with the return of the
    episode it belongs to), per step: the step-weighted mean return of the finished episodes."""
    weights = np.asarray(lengths, dtype=float)
    return float(np.dot(weights, returns) / weights.sum())


def episodic_measures(model: Any, env: Monitor, key: dict[str, Any]) -> dict[str, Any]:
    """On-line returns, their curve and area, greedy returns over ``EVAL_EPISODES`` episodes, and a
    save/load check."""
    settings, seed = key["settings"], key["seed"]
    lengths, returns = env.get_episode_lengths(), env.get_episode_rewards()
    evaluation = make_env(key["domain"], settings["env"])
    greedy, observations = [], []
    for episode in range(EVAL_EPISODES):
        observation, _ = evaluation.reset(seed=1_000_000 + 100 * seed + episode)
        total, done = 0.0, False
        while not done:
            observations.append(observation)
            action = int(model.predict(observation, deterministic=True)[0])
            observation, reward, terminated, truncated, _ = evaluation.step(action)
            total, done = total + float(reward), terminated or truncated
        greedy.append(total)
    result = {
        "online_mean": float(np.mean(returns)),
        "online_last_10pct": float(np.mean(returns[-max(1, len(returns) // 10):])),
        "auc": round(area_under_curve(lengths, returns), 4),
        "episodes": len(returns),
        "curve": binned_curve(lengths, returns, settings["steps"]),
        "greedy_returns": greedy,
        "greedy_mean": float(np.mean(greedy)),
        "reloaded_acts_the_same": reloaded_acts_the_same(model, np.array(observations[:500])),
    }
    if key["domain"] in CART_POLES:
        result["greedy_solved"] = int(sum(r >= EPISODE_STEPS for r in greedy))
    return result


def reloaded_acts_the_same(model: Any, observations: np.ndarray) -> bool:
    """Save the model, load it with its class, and compare the greedy actions on ``observations``."""
    with tempfile.TemporaryDirectory() as folder:
        model.save(Path(folder) / "model")
        loaded = type(model).load(Path(folder) / "model", device="cpu")
    return bool(np.array_equal(model.predict(observations, deterministic=True)[0], loaded.predict(observations, deterministic=True)[0]))


def nonmarkov_measures(model: Any, env: Monitor, key: dict[str, Any]) -> dict[str, Any]:
    """Average payoff per trial (learning included), its curve, the greedy policy and its exact payoff."""
    trials = key["settings"]["steps"] // TRIAL_STEPS
    mean, curve, policy, greedy = payoff_measures(np.asarray(env.get_episode_rewards()[:trials]), model)
    return {"online_mean": mean, "curve": curve, "greedy_policy": policy, "greedy_mean": greedy}


def hexapod_measures(model: Any, env: Monitor, key: dict[str, Any]) -> dict[str, Any]:
    """Forward mickeys per 100 steps on-line (learning included) and greedily for 1,000 steps after."""
    steps, seed = key["settings"]["steps"], key["seed"]
    curve = per_window(env.env.counts, steps)
    evaluation = ForwardMickeys(gym.make(HEXAPOD))  # as the hexapod benchmark evaluates its SB3 baselines
    observation, _ = evaluation.reset(seed=10_000 + seed)
    for _ in range(EVAL_STEPS):
        observation, _, terminated, truncated, _ = evaluation.step(int(model.predict(observation, deterministic=True)[0]))
        if terminated or truncated:
            observation, _ = evaluation.reset()
    return {
        "online_mean": float(curve.mean()),
        "curve": [round(float(c), 1) for c in curve.reshape(-1, 10).mean(axis=1)],  # per 1,000 steps
        "greedy_mean": float(per_window(evaluation.counts, EVAL_STEPS).mean()),
    }


#: the measures of the domains that are not episodic; every other domain: ``episodic_measures``
MEASURES = {NONMARKOV: nonmarkov_measures, HEXAPOD: hexapod_measures}


#: torch's intra-op threads in every run (a run's float sums depend on how they are split)
TORCH_THREADS = 1


def deterministic_torch(threads: int = TORCH_THREADS) -> dict[str, Any]:
    """Fix what torch's results depend on within one machine: ``threads`` intra-op threads and
    deterministic algorithms; return what a record keeps of it (and the library versions, since a
    run repeats bit for bit only on the same machine with the same versions)."""
    torch.set_num_threads(threads)
    torch.use_deterministic_algorithms(True)
    return {
        "torch": torch.__version__,
        "torch_threads": torch.get_num_threads(),
        "deterministic_algorithms": torch.are_deterministic_algorithms_enabled(),
        "stable_baselines3": stable_baselines3.__version__,
        "numpy": np.__version__,
        "gymnasium": gym.__version__,
        "machine": platform.machine(),
    }


def build_model(key: dict[str, Any], env: gym.Env) -> Any:
    """``key``'s learner on ``env``, with its settings' constructor keywords (``DQN n=k``: SB3's
    ``DQN(n_steps=k)``, which replays from its ``NStepReplayBuffer``)."""
    return ALGOS[key["algorithm"]]("MlpPolicy", env, seed=key["seed"], device="cpu", verbose=0, **key["settings"]["kwargs"])


def run_deep_ctrace(key: dict[str, Any]) -> dict[str, Any]:
    """One run: train ``key``'s learner for its budget, then measure (module docstring)."""
    import sb3_traces  # noqa: F401  (registers the envs in a fresh worker)

    determinism = deterministic_torch()
    cpu_start = time.process_time()
    settings = key["settings"]
    env = Monitor(make_env(key["domain"], settings["env"]))
    model = build_model(key, env)
    model.learn(total_timesteps=settings["steps"])
    result = MEASURES.get(key["domain"], episodic_measures)(model, env, key)
    if hasattr(model, "horizon"):  # the trace learners: how far their returns reach at the end
        greedy = model._greedy_actions if model.cut_rule == "training" else None
        result["segment_length"] = round(float(model.replay_buffer.sample(1_024, greedy=greedy).lengths.float().mean()), 2)
    result["cpu_s"] = round(time.process_time() - cpu_start, 2)
    result["determinism"] = determinism
    return result
