"""Beyond the paper: C-Trace with a neural network (``CTraceDQN``) against DQN, same network, same data.

Every learner sees what DQN sees: the continuous observation (the non-Markov problem's four states
one-hot, as SB3 encodes a ``Discrete`` observation) and the env's own reward. Two settings, each
used by every learner alike, so that the regression target is the only difference:

- ``sb3``: SB3's DQN defaults with the budget rule of ``benchmarks/deep_baselines.py`` (the target
  network and ``learning_starts`` scaled to the budget);
- ``zoo``: rl-zoo3's tuned DQN settings for CartPole-v1 (``RL_ZOO_DQN_CARTPOLE``: 256x256 network,
  lr 2.3e-3, 128 gradient steps every 256 steps, ...), on every domain.

Domains and budgets: ``CartPole-v1`` (50,000 steps, rl-zoo3's budget); ``NoisyCartPole-v0`` with
``reward_mode="survival"`` (+1 per step), random starts and CartPole-v1's 500-step episodes, both
noise models at 0, 4 and 8 % (level 0 is the same env under both models, run once); the
non-Markov problem (10,000 trials); ``HexapodContinuous-v0`` (20,000 steps). Measures: on-line
(the training episodes' returns, learning included) and greedy after training (cart-poles: 20
episodes from random starts; hexapod: 1,000 steps; non-Markov: the exact payoff of the greedy
policy). Each cart-pole model is saved, loaded and checked to act as before.

Writes ``results.jsonl`` (one line per run), ``report.md`` and figures::

    python -m benchmarks.deep_ctrace --scale quick   # every domain, 2 seeds, short budgets (a few minutes)
    python -m benchmarks.deep_ctrace --scale paper   # the grid of SCALES["paper"] (about 3 worker-hours)
"""

from __future__ import annotations

import platform
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import stable_baselines3
import torch
from stable_baselines3.common.monitor import Monitor

from benchmarks.deep_baselines import deep_hyperparameters
from benchmarks.experiment_cli import SweepOptions, experiment_main
from benchmarks.hexapod import EVAL_STEPS
from benchmarks.hexapod_rollouts import ForwardMickeys, per_window
from benchmarks.nonmarkov import BLOCK, TRIAL_STEPS, greedy_policy
from benchmarks.nonmarkov_reference import deterministic, memoryless_payoff
from sb3_traces.registry import ALGOS
from sb3_traces.sweep import make_grid
from sb3_traces.zoo.hyperparams.ctrace_dqn import RL_ZOO_DQN_CARTPOLE

CARTPOLE, NOISY_CARTPOLE, NONMARKOV, HEXAPOD = "CartPole-v1", "NoisyCartPole-v0", "NonMarkov-v0", "HexapodContinuous-v0"
EPISODE_STEPS = 500  # CartPole-v1's time limit, for the noisy pole-and-cart too
EVAL_EPISODES = 20
CURVE_BINS = 20  # points of a cart-pole learning curve
NOISE_LEVELS = (0.0, 0.04, 0.08)
NOISE_MODELS = ("proportional", "normalised")

#: (algorithm, settings label, extra constructor keywords): the learners compared
DQN_SB3, DQN_ZOO = ("dqn", "sb3", {}), ("dqn", "zoo", {})
CTRACE_SB3, CTRACE_ZOO = ("ctrace_dqn", "sb3", {}), ("ctrace_dqn", "zoo", {})
CTRACE_ZOO_JUDGED = ("ctrace_dqn", "zoo", {"cut_rule": "training"})
PTRACE_SB3, PTRACE_ZOO = ("ptrace_dqn", "sb3", {}), ("ptrace_dqn", "zoo", {})
MAIN = (DQN_SB3, CTRACE_SB3, DQN_ZOO, CTRACE_ZOO)

#: per scale: budgets, and per domain the learners and seeds; the paper scale's grid is ordered so
#: that the must-show (CartPole-v1) runs first, and the noisy cells (none run yet when the CPU got
#: scarce) before the hexapod's last seeds
SCALES: dict[str, dict[str, Any]] = {
    "quick": {
        "steps": {CARTPOLE: 3_000, NOISY_CARTPOLE: 3_000, NONMARKOV: 1_000, HEXAPOD: 2_000},
        "grid": [
            (CARTPOLE, [*MAIN, CTRACE_ZOO_JUDGED, PTRACE_ZOO], range(2)),
            (NONMARKOV, [*MAIN, PTRACE_SB3], range(2)),
            (HEXAPOD, [DQN_ZOO, CTRACE_ZOO], range(2)),
            (NOISY_CARTPOLE, [DQN_ZOO, CTRACE_ZOO], range(2)),
        ],
        "noise_levels": (0.0, 0.08),
    },
    "paper": {
        "steps": {CARTPOLE: 50_000, NOISY_CARTPOLE: 50_000, NONMARKOV: 2 * 10_000, HEXAPOD: 20_000},
        "grid": [
            (CARTPOLE, MAIN, range(10)),
            (CARTPOLE, [CTRACE_ZOO_JUDGED, PTRACE_ZOO], range(5)),
            (NONMARKOV, [*MAIN, PTRACE_SB3, PTRACE_ZOO], range(10)),
            (NOISY_CARTPOLE, MAIN, range(5)),
            (HEXAPOD, MAIN, range(10)),
        ],
        "noise_levels": NOISE_LEVELS,
    },
}


# --------------------------------------------------------------------------- environments and models
def noise_settings(levels: tuple[float, ...]) -> list[dict[str, Any]]:
    """Noise model and level of each noisy pole-and-cart cell; level 0 once (it is one env)."""
    cells = [{"noise_model": NOISE_MODELS[0], "noise_level": 0.0}] if 0.0 in levels else []
    return cells + [{"noise_model": m, "noise_level": level} for m in NOISE_MODELS for level in levels if level > 0.0]


def make_env(domain: str, env_kwargs: dict[str, Any]) -> gym.Env:
    """The training env of ``domain`` (``env_kwargs``: the noisy pole-and-cart's noise)."""
    if domain == NOISY_CARTPOLE:
        return gym.make(domain, reward_mode="survival", start_state="random", max_episode_steps=EPISODE_STEPS, **env_kwargs)
    if domain == HEXAPOD:
        return ForwardMickeys(gym.make(domain))
    return gym.make(domain)


def hyperparameters(label: str, budget: int) -> dict[str, Any]:
    """The keywords of settings ``label`` for a run of ``budget`` steps (module docstring)."""
    if label == "sb3":
        return deep_hyperparameters("dqn", budget)
    if label == "zoo":
        return dict(RL_ZOO_DQN_CARTPOLE)
    raise ValueError(f"unknown settings {label!r}; choose 'sb3' or 'zoo'")


def make_keys(scale: str) -> list[dict[str, Any]]:
    """The run keys of ``scale``, in the order they run: block by block of the grid, and within a
    block seed by seed (every learner and cell of seed 0, then of seed 1, ...)."""
    config = SCALES[scale]
    keys = []
    for domain, learners, seeds in config["grid"]:
        steps, block = config["steps"][domain], []
        cells = noise_settings(config["noise_levels"]) if domain == NOISY_CARTPOLE else [{}]
        for algorithm, label, extra in learners:
            kwargs = {**hyperparameters(label, steps), **extra}
            settings = [{"steps": steps, "hyper": label, "kwargs": kwargs, "env": cell} for cell in cells]
            block += make_grid([algorithm], [domain], seeds, settings)
        keys += sorted(block, key=lambda key: key["seed"])  # seed by seed: a stop leaves every cell with runs
    return keys


# --------------------------------------------------------------------------- measures
def binned_curve(lengths: list[int], returns: list[float], steps: int, bins: int = CURVE_BINS) -> list[float | None]:
    """Mean return of the training episodes that ended in each of ``bins`` equal spans of steps."""
    ends = np.cumsum(lengths)
    index = np.minimum((ends - 1) * bins // steps, bins - 1)
    values = np.asarray(returns, dtype=float)
    return [round(float(values[index == b].mean()), 3) if np.any(index == b) else None for b in range(bins)]


def cartpole_measures(model: Any, env: Monitor, key: dict[str, Any]) -> dict[str, Any]:
    """On-line returns and curve, greedy returns over ``EVAL_EPISODES`` episodes, and a save/load check."""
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
    return {
        "online_mean": float(np.mean(returns)),
        "online_last_10pct": float(np.mean(returns[-max(1, len(returns) // 10):])),
        "episodes": len(returns),
        "curve": binned_curve(lengths, returns, settings["steps"]),
        "greedy_returns": greedy,
        "greedy_mean": float(np.mean(greedy)),
        "greedy_solved": int(sum(r >= EPISODE_STEPS for r in greedy)),
        "reloaded_acts_the_same": reloaded_acts_the_same(model, np.array(observations[:500])),
    }


def reloaded_acts_the_same(model: Any, observations: np.ndarray) -> bool:
    """Save the model, load it with its class, and compare the greedy actions on ``observations``."""
    with tempfile.TemporaryDirectory() as folder:
        model.save(Path(folder) / "model")
        loaded = type(model).load(Path(folder) / "model", device="cpu")
    return bool(np.array_equal(model.predict(observations, deterministic=True)[0], loaded.predict(observations, deterministic=True)[0]))


def nonmarkov_measures(model: Any, env: Monitor, key: dict[str, Any]) -> dict[str, Any]:
    """Average payoff per trial (learning included), its curve, the greedy policy and its exact payoff."""
    trials = key["settings"]["steps"] // TRIAL_STEPS
    payoffs = np.asarray(env.get_episode_rewards()[:trials])
    policy = greedy_policy(model)
    return {
        "online_mean": float(payoffs.mean()),
        "curve": [round(float(b), 4) for b in payoffs.reshape(-1, BLOCK).mean(axis=1)],
        "greedy_policy": "".join(map(str, policy)),
        "greedy_mean": memoryless_payoff(deterministic(policy)),
    }


def hexapod_measures(model: Any, env: Monitor, key: dict[str, Any]) -> dict[str, Any]:
    """Forward mickeys per 100 steps on-line (learning included) and greedily for 1,000 steps after."""
    steps, seed = key["settings"]["steps"], key["seed"]
    curve = per_window(env.env.counts, steps)
    evaluation = ForwardMickeys(gym.make(HEXAPOD))  # as benchmarks/hexapod.py evaluates its SB3 baselines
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


MEASURES = {CARTPOLE: cartpole_measures, NOISY_CARTPOLE: cartpole_measures, NONMARKOV: nonmarkov_measures, HEXAPOD: hexapod_measures}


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


def run_deep_ctrace(key: dict[str, Any]) -> dict[str, Any]:
    """One run: train ``key``'s learner for its budget, then measure (``MEASURES[domain]``)."""
    import sb3_traces  # noqa: F401  (registers the envs in a fresh worker)

    determinism = deterministic_torch()
    cpu_start = time.process_time()
    settings = key["settings"]
    env = Monitor(make_env(key["domain"], settings["env"]))
    model = ALGOS[key["algorithm"]]("MlpPolicy", env, seed=key["seed"], device="cpu", verbose=0, **settings["kwargs"])
    model.learn(total_timesteps=settings["steps"])
    result = MEASURES[key["domain"]](model, env, key)
    if hasattr(model, "horizon"):  # the trace learners: how far their returns reach at the end
        greedy = model._greedy_actions if model.cut_rule == "training" else None
        result["segment_length"] = round(float(model.replay_buffer.sample(1_024, greedy=greedy).lengths.float().mean()), 2)
    result["cpu_s"] = round(time.process_time() - cpu_start, 2)
    result["determinism"] = determinism
    return result


# --------------------------------------------------------------------------- command line
def run(scale: str, out: Path, options: SweepOptions) -> list[dict[str, Any]]:
    """Run (or resume) the sweep of ``scale`` into ``out`` and write the report."""
    from benchmarks.deep_ctrace_report import write_report

    out.mkdir(parents=True, exist_ok=True)
    records = options.run(run_deep_ctrace, make_keys(scale), out / "results.jsonl", "deep C-Trace runs")
    write_report(records, scale, out)
    return records


def main(argv: list[str] | None = None) -> None:
    experiment_main("deep_ctrace", run, argv)


if __name__ == "__main__":
    main(sys.argv[1:])
