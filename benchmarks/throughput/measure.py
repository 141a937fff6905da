"""Throughput: steps per second of every path on the noisy cart-pole, as ratios measured in one process.

The machine is shared and noisy, so absolute numbers drift; ratios of neighbouring measurements
much less (``docs/design.md``, "Performance").

Measured, in this order:

1. a bare gymnasium loop over ``NoisyCartPoleBoxes-v0`` (random actions): the yardstick of ``learn()``;
2. every tabular algorithm through SB3's ``learn()`` on the same env, each as the median of
   back-to-back pairs (learn, bare loop), without a callback and with a no-op callback (SB3's
   per-step callback machinery);
3. the compiled runner (``sb3_traces.runner.run_cartpole``) for every tabular algorithm and the
   compiled env alone, each against the hand-written reference loop (``reference_loop.py``: the
   practical limit) in back-to-back pairs, with the noise on (8 normals a step) and off (none);
4. SB3's DQN (default hyper-parameters) on ``NoisyCartPole-v0``;
5. cost per step of the update rules alone against reward sparsity and the number of states;
6. from 3., the projected cost of the experiment-1 grid at its caps.

Every rate is steps per CPU-second of this process (``time.process_time``), with torch held to one
thread, so "per core" means what it says.

Writes ``benchmarks/results/throughput.md`` (ratios, the targets met or missed and by how much),
``throughput.json`` (raw numbers) and ``throughput.png`` (the cost figure).

Run: ``python -m benchmarks.throughput --scale paper`` (about three minutes; the committed report),
``--scale quick`` for a smoke run (the default; written to ``results/scratch/quick/throughput/``).
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import platform
import time
from typing import Any

import gymnasium as gym
import numba
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

import sb3_traces  # noqa: F401  (registers the envs)
from benchmarks.hexapod_physics.throughput import measure as physics_rates
from benchmarks.hexapod_physics.throughput import rate_sentence
from benchmarks.throughput.reference_loop import check_same_work, hand_written_q_learning
from sb3_traces.common.action_selection import BOLTZMANN
from sb3_traces.common.docstrings import first_sentence
from sb3_traces.common.traces import CONTINUING, TERMINATED
from sb3_traces.compiled.behaviour import Behaviour
from sb3_traces.compiled.binding import bind
from sb3_traces.envs.cartpole.dynamics import cartpole_params
from sb3_traces.registry import TABULAR_ALGOS
from sb3_traces.runner import run_cartpole
from sb3_traces.runner.cartpole import cartpole_env_step, cartpole_reset

RESULTS = pathlib.Path(__file__).resolve().parents[1] / "results"
ENV_ID = "NoisyCartPoleBoxes-v0"
DEEP_ENV_ID = "NoisyCartPole-v0"
#: "the noisy cart-pole": model 1 at 3 %, sensor noise and disturbance both on (8 normals a step)
ENV_KWARGS = dict(noise_model="proportional", noise_level=0.03, sensor_noise=True, disturbance=True)
#: the runner is also measured without noise (no draws at all), against a hand loop without them
NOISE_LEVELS = (0.03, 0.0)
TEMPERATURE = 0.05
#: targets (docs/design.md): learn() / bare loop; runner / hand loop per learner; env alone / hand loop
TARGETS = {"learn_vs_bare": 0.5, "runner_vs_hand": {"ctrace": 0.5, "ptrace": 0.5, "qlearning": 0.5},
           "env_vs_hand": 0.5, "tabular_vs_dqn": 20.0}
#: the experiment-1 grid to project: runs, and the caps of one run
GRID_RUNS, GRID_MAX_STEPS, GRID_MAX_TRIALS = 3_000, 50_000_000, 100_000
SPARSITY_ALGOS = {"ptrace": {}, "ctrace": {}, "sarsa_lambda": {"lambda_": 0.9}, "q_lambda": {"lambda_": 0.9, "variant": "watkins"}}
REWARD_INTERVALS = (1, 2, 5, 10, 20, 50, 100)
STATE_COUNTS = (10, 100, 1_000, 10_000, 100_000)
#: step counts of one measurement (paper scale; quick: 5 %)
SCALES = {"paper": 1.0, "quick": 0.05}


def cpu_seconds() -> float:
    """CPU time of this process: on a shared machine, other processes' load does not count
    (it still slows caches and clocks: compare the ratios of one run)."""
    return time.process_time()


def _algo_kwargs(name: str) -> dict[str, Any]:
    return {} if name == "boxes" else {"temperature": TEMPERATURE}


def _env_kwargs(noise_level: float) -> dict[str, Any]:
    return dict(ENV_KWARGS, noise_level=noise_level)


def bare_gymnasium_steps_per_s(steps: int) -> float:
    """A bare gymnasium loop: ``env.step`` with random actions, ``reset`` at episode ends."""
    env = gym.make(ENV_ID, **ENV_KWARGS)
    env.reset(seed=0)
    actions = np.random.default_rng(0).integers(0, 2, steps).tolist()
    start = cpu_seconds()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return steps / (cpu_seconds() - start)


def vec_env_steps_per_s(steps: int, lean: bool) -> float:
    """SB3's wrapping alone (Monitor + LeanVecEnv, or + DummyVecEnv as SB3 does), random actions."""
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    from sb3_traces.common.lean_vec_env import LeanVecEnv

    vec_env = (LeanVecEnv if lean else DummyVecEnv)([lambda: Monitor(gym.make(ENV_ID, **ENV_KWARGS))])
    vec_env.seed(0)
    vec_env.reset()
    actions = np.random.default_rng(0).integers(0, 2, (steps, 1))
    start = cpu_seconds()
    for action in actions:
        vec_env.step(action)
    return steps / (cpu_seconds() - start)


def best_of(repeats: int, measure, *args):
    """The best of ``repeats`` measurements (a shared machine only ever slows a run down)."""
    return max(measure(*args) for _ in range(repeats))


class _NoOpCallback(BaseCallback):
    """A callback that does nothing: what SB3's per-step callback calls cost by themselves."""

    def _on_step(self) -> bool:
        return True


def learn_steps_per_s(name: str, steps: int, with_callback: bool = False) -> float:
    """``Algo(env).learn(steps)`` after a short warm-up (loading the compiled kernels)."""
    model = TABULAR_ALGOS[name](gym.make(ENV_ID, **ENV_KWARGS), seed=0, **_algo_kwargs(name))
    model.learn(200)
    callback = _NoOpCallback() if with_callback else None
    start = cpu_seconds()
    model.learn(steps, reset_num_timesteps=False, callback=callback)
    return steps / (cpu_seconds() - start)


def paired_learn_ratios(name: str, pairs: int, bare_steps: int, learn_steps: int, with_callback: bool) -> list[float]:
    """``learn()`` / bare loop, each ratio from a learn run and a bare run measured back to back
    (the machine's speed drifts between minutes, much less between neighbouring seconds)."""
    return [
        learn_steps_per_s(name, learn_steps, with_callback) / bare_gymnasium_steps_per_s(bare_steps)
        for _ in range(pairs)
    ]


def hand_loop_steps_per_s(steps: int, noise_level: float) -> float:
    """The hand-written reference loop (``reference_loop.py``), 1-step Q-learning at T = TEMPERATURE."""
    q = np.zeros((162, 2))
    hand_written_q_learning(q, 100, noise_level, TEMPERATURE, 0.5, 0.99, np.random.default_rng(0), np.random.default_rng(1))
    start = cpu_seconds()
    hand_written_q_learning(q, steps, noise_level, TEMPERATURE, 0.5, 0.99, np.random.default_rng(0), np.random.default_rng(1))
    return steps / (cpu_seconds() - start)


def runner_steps_per_s(name: str, steps: int, noise_level: float) -> tuple[float, Any]:
    """The compiled runner for ``steps`` steps (the criterion out of reach, so it runs them all)."""
    limits = dict(max_total_steps=steps, max_trials=steps, criterion=10**12, max_episode_steps=10**12)
    run_cartpole(name, seed=0, **_env_kwargs(noise_level), **_algo_kwargs(name), **dict(limits, max_total_steps=100))
    start = cpu_seconds()
    run = run_cartpole(name, seed=1, **_env_kwargs(noise_level), **_algo_kwargs(name), **limits)
    return run.steps / (cpu_seconds() - start), run


@numba.njit(cache=True)
def _compiled_env_loop(params, steps, env_rng, action_rng):
    """The runner's env step alone, random actions: the compiled env's own rate."""
    state, noise, observed = np.zeros(4), np.zeros(8), np.zeros(4)
    cartpole_reset(env_rng, False, params, state, noise, observed)
    boxes = 0
    for _ in range(steps):
        box, failed = cartpole_env_step(state, int(action_rng.random() < 0.5), params, env_rng, noise, observed)
        boxes += box
        if failed:
            cartpole_reset(env_rng, False, params, state, noise, observed)
    return boxes


def compiled_env_steps_per_s(steps: int, noise_level: float) -> float:
    params = cartpole_params(ENV_KWARGS["noise_model"], noise_level, ENV_KWARGS["disturbance"], ENV_KWARGS["sensor_noise"])
    _compiled_env_loop(params, 10, np.random.default_rng(0), np.random.default_rng(1))
    start = cpu_seconds()
    _compiled_env_loop(params, steps, np.random.default_rng(0), np.random.default_rng(1))
    return steps / (cpu_seconds() - start)


def paired_hand_ratios(measure, pairs: int, steps: int, hand_steps: int, noise_level: float) -> tuple[list[float], list[float]]:
    """(``measure`` / hand loop ratios, ``measure``'s rates), each pair measured back to back."""
    ratios, rates = [], []
    for _ in range(pairs):
        rate = measure(steps, noise_level)
        rates.append(rate)
        ratios.append(rate / hand_loop_steps_per_s(hand_steps, noise_level))
    return ratios, rates


def dqn_steps_per_s(steps: int) -> float:
    """SB3 DQN with its default hyper-parameters on the continuous noisy cart-pole."""
    import torch
    from stable_baselines3 import DQN

    torch.set_num_threads(1)
    model = DQN("MlpPolicy", gym.make(DEEP_ENV_ID, reward_mode="survival", **ENV_KWARGS), seed=0, device="cpu")
    model.learn(200)
    start = cpu_seconds()
    model.learn(steps, reset_num_timesteps=False)
    return steps / (cpu_seconds() - start)


# ------------------------------------------------------------------ cost of the update rules
class _ShapeEnv(gym.Env):
    """Only a shape (Discrete(n_states) x Discrete(2)) so an algorithm allocates its table/state."""

    def __init__(self, n_states: int) -> None:
        self.observation_space = gym.spaces.Discrete(n_states)
        self.action_space = gym.spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return 0, {}

    def step(self, action):
        return 0, 0.0, False, False, {}


def rule_cost_loop(learner_step):
    """The loop timing one learner's compiled ``step_function`` alone."""

    def step_transitions(table, learner_state, states, actions, reward_interval, episode_length, beta, gamma):
        """The learner's step over pre-drawn transitions: a reward of 1 every ``reward_interval``
        steps, an episode end every ``episode_length`` steps, every action a policy action (no trace
        cuts), chosen at T = TEMPERATURE."""
        behaviour = Behaviour(BOLTZMANN, TEMPERATURE, 0.0)
        updates = 0
        n = states.shape[0] - 1
        for t in range(n):
            r = 1.0 if (t + 1) % reward_interval == 0 else 0.0
            outcome = TERMINATED if (t + 1) % episode_length == 0 else CONTINUING
            updates += learner_step(
                table, learner_state, 0, states[t], actions[t], True, r, outcome, states[t + 1], beta, gamma, behaviour
            )
        return updates

    return step_transitions


def rule_cost_ns(name: str, n_states: int, reward_interval: int, steps: int, episode_length: int = 1000) -> float:
    """ns per step of ``name``'s update rule (uniformly random states: the worst case for traces)."""
    cls = TABULAR_ALGOS[name]
    model = cls(_ShapeEnv(n_states), seed=0, **SPARSITY_ALGOS[name])
    loop = bind(rule_cost_loop, learner_step=cls.step_function)
    rng = np.random.default_rng(0)
    states = rng.integers(0, n_states, steps + 1)
    actions = rng.integers(0, 2, steps)
    loop(model.policy.learning_table, model._allocate_learner_state(1), states[:101], actions[:100], reward_interval, episode_length, 0.5, 0.99)
    table, learner_state = model.policy.learning_table, model._allocate_learner_state(1)
    start = cpu_seconds()
    loop(table, learner_state, states, actions, reward_interval, episode_length, 0.5, 0.99)
    return (cpu_seconds() - start) / steps * 1e9


# ------------------------------------------------------------------ report
def _verdict(value: float, target: float) -> str:
    return "met" if value >= target else f"missed by {100 * (1 - value / target):.0f} % ({value / target:.2f}x of target)"


def _added_us(rate: float, reference_rate: float) -> str:
    """Extra microseconds per step of ``rate`` over ``reference_rate`` (noise can make it negative)."""
    extra = 1e6 / rate - 1e6 / reference_rate
    return f"{extra:.1f} us" if extra > 0 else f"nothing measurable ({extra:.1f} us)"


def _median(values) -> float:
    return float(np.median(values))


def _pairs(values) -> str:
    return ", ".join(f"{x:.2f}" for x in sorted(values))


def physics_sentence(r: dict[str, Any]) -> str:
    """The physics robot's env rate beside ``Hexapod-v0``'s, measured in this process."""
    rates = r["physics"]
    return (f"Random actions, continuing, {r['physics_steps']:,} timed steps each "
            f"(`benchmarks.hexapod_physics.throughput`): `HexapodPhysics-v0` {rates['HexapodPhysics-v0']:,.0f} steps/s, "
            f"`Hexapod-v0` {rates['Hexapod-v0']:,.0f} steps/s. {rate_sentence(rates)}")


def write_report(r: dict[str, Any], path: pathlib.Path) -> str:
    bare = r["bare_steps_per_s"]
    names = list(r["learn_ratios"])
    label = {name: TABULAR_ALGOS[name].__name__ for name in names}
    noisy, quiet = (f"{level:g}" for level in NOISE_LEVELS)
    lines = [
        "# Throughput (benchmarks/throughput.py)",
        "",
        f"One process, one run: `python -m benchmarks.throughput --scale {r['scale']}`; {r['machine']}; load "
        f"average at the start {r['load_start']}, at the end {r['load_end']} (the machine is shared: ratios of "
        "neighbouring measurements are the figures to read). Rates are steps per CPU-second of the benchmark's "
        "process (one core; torch held to one thread). Each ratio is the median of back-to-back pairs; all pairs "
        "are listed.",
        f"Env: `{ENV_ID}` with {ENV_KWARGS} (8 standard normals a step), and for the compiled paths also at "
        f"noise level 0 (no draws at all); tabular learners at T = {TEMPERATURE} (BOXES: greedy; AHC: its actor).",
        "",
        "## SB3 path: `learn()` against a bare gymnasium loop",
        "",
        f"The bare loop (random actions, `env.step` and `reset` only) runs {bare:,.0f} steps/s; SB3's Monitor + "
        f"DummyVecEnv alone {r['dummy_vec_env_steps_per_s'] / bare:.2f}x of it, Monitor + LeanVecEnv (ours) "
        f"{r['lean_vec_env_steps_per_s'] / bare:.2f}x.",
        "",
        "| learner | `learn()` / bare loop | pairs | with a no-op callback | pairs | target 0.5x |",
        "|---|---:|---|---:|---|---|",
    ]
    for name in names:
        ratio, with_callback = _median(r["learn_ratios"][name]), _median(r["learn_callback_ratios"][name])
        lines.append(
            f"| `{label[name]}` | {ratio:.2f}x | {_pairs(r['learn_ratios'][name])} | {with_callback:.2f}x | "
            f"{_pairs(r['learn_callback_ratios'][name])} | {_verdict(ratio, TARGETS['learn_vs_bare'])} |"
        )
    lines += [
        "",
        "Without a callback `learn()` skips SB3's per-step callback calls (`update_locals(locals())`, `on_step()`: "
        "they would call nothing); with one, they cost what the right-hand column shows.",
        "",
        "## Compiled runner against the hand-written loop (the practical limit)",
        "",
        "The hand loop (`benchmarks/reference_loop.py`) is cart-pole physics + the 162 boxes + Boltzmann over 2 "
        "actions + 1-step Q-learning in one compiled loop, no framework, drawing what the env draws: 8 normals a "
        f"step with the noise on, none at level 0. Checked before timing: fed the runner's generators it gives "
        f"`run_cartpole('qlearning')`'s trials and table bit for bit ({r['same_work_checked']}), so it does the "
        "runner's work and no more. It runs "
        + " and ".join(f"{_median(r['hand_rates'][f'{level:g}']) / 1e6:.1f}M steps/s at level {level:g}" for level in NOISE_LEVELS)
        + ".",
        "",
        f"| path | x hand loop, noise {noisy} | pairs | steps/s | x hand loop, noise {quiet} | pairs | steps/s | target |",
        "|---|---:|---|---:|---:|---|---:|---|",
    ]
    rows = [("compiled env alone (random actions)", "env", TARGETS["env_vs_hand"])]
    rows += [(f"runner, `{label[name]}`", name, TARGETS["runner_vs_hand"].get(name)) for name in names]
    for title, key, target in rows:
        cells = []
        for level in (noisy, quiet):
            ratios = r["hand_ratios"][level][key]
            cells += [f"{_median(ratios):.2f}x", _pairs(ratios), f"{_median(r['path_rates'][level][key]):,.0f}"]
        verdict = "" if target is None else f">= {target}x: " + _verdict(min(_median(r["hand_ratios"][lv][key]) for lv in (noisy, quiet)), target)
        lines.append(f"| {title} | " + " | ".join(cells) + f" | {verdict} |")
    dqn = r["dqn_steps_per_s"]
    ctrace_learn = _median(r["learn_ratios"]["ctrace"]) * bare
    lines += [
        "",
        f"SB3's DQN (MlpPolicy, defaults) on `{DEEP_ENV_ID}`: {dqn:,.0f} steps/s; `CTrace.learn` runs "
        f"{ctrace_learn / dqn:,.0f}x that ({_verdict(ctrace_learn / dqn, TARGETS['tabular_vs_dqn'])} for the 20x target), "
        f"the compiled runner {_median(r['path_rates'][noisy]['ctrace']) / dqn:,.0f}x.",
        "",
        "## The MuJoCo hexapod against the kinematic one",
        "",
        physics_sentence(r),
        "",
        "## Projected cost of the experiment-1 grid",
        "",
        f"{GRID_RUNS:,} runs capped at {GRID_MAX_TRIALS:,} trials / {GRID_MAX_STEPS / 1e6:.0f}M steps each. A run "
        "costs its steps at the runner's rate; the upper bound has every run censored at the step cap (the trial "
        "cap ends a run of trials shorter than "
        f"{GRID_MAX_STEPS // GRID_MAX_TRIALS} steps on average sooner). Worker-hours of one core for the whole grid, "
        "with the grid's runs spread evenly over the learners:",
        "",
        "| learner | s per 50M-step run, noise " + noisy + " | noise " + quiet + " |",
        "|---|---:|---:|",
    ]
    for name in names:
        lines.append(f"| `{label[name]}` | {GRID_MAX_STEPS / _median(r['path_rates'][noisy][name]):.0f} | "
                     f"{GRID_MAX_STEPS / _median(r['path_rates'][quiet][name]):.0f} |")
    for level in (noisy, quiet):
        seconds = {name: GRID_MAX_STEPS / _median(r["path_rates"][level][name]) for name in names}
        mean_seconds = float(np.mean(list(seconds.values())))
        mean_rate = GRID_MAX_STEPS / mean_seconds
        lines += ["", (
            f"Noise {level}: upper bound {GRID_RUNS * mean_seconds / 3600:.1f} worker-hours "
            f"({GRID_RUNS * mean_seconds / 3600 / os.cpu_count():.1f} h on this machine's {os.cpu_count()} cores), "
            f"AHC {seconds['ahc'] / mean_seconds / len(names):.0%} of it. One worker-hour holds the grid if its runs "
            f"average at most {3600 / GRID_RUNS * mean_rate / 1e6:.1f}M steps (the learners' mean rate "
            f"{mean_rate / 1e6:.1f}M steps/s): runs that reach the criterion early cost little, censored ones the cap."
        )]
    lines += ["", "The grid's target (one worker-hour at these caps) is therefore met only if most runs stop well "
              "before the step cap; the runs' lengths are the experiment's own result, not known here."]
    lines += ["", "## What the time goes to", ""] + analysis(r) + [
        "",
        "## Cost per step of the update rules (figure: throughput.png)",
        "",
        "A compiled loop over pre-drawn transitions (uniformly random states, every action a policy action, "
        "episodes of 1000 steps, lambda = 0.9 for SARSA(lambda) and Watkins' Q(lambda)).",
        "",
        "ns per step against the reward interval n (162 states):",
        "",
        "| n | " + " | ".join(TABULAR_ALGOS[name].__name__ for name in SPARSITY_ALGOS) + " |",
        "|---:|" + "---:|" * len(SPARSITY_ALGOS),
    ]
    for i, n in enumerate(r["reward_intervals"]):
        lines.append(f"| {n} | " + " | ".join(f"{r['sparsity_ns'][name][i]:.0f}" for name in SPARSITY_ALGOS) + " |")
    lines += [
        "",
        f"ns per step against the number of states (reward every {r['state_sweep_interval']} steps):",
        "",
        "| states | " + " | ".join(TABULAR_ALGOS[name].__name__ for name in SPARSITY_ALGOS) + " |",
        "|---:|" + "---:|" * len(SPARSITY_ALGOS),
    ]
    for i, n in enumerate(r["state_counts"]):
        lines.append(f"| {n:,} | " + " | ".join(f"{r['states_ns'][name][i]:.0f}" for name in SPARSITY_ALGOS) + " |")
    ratio_1 = r["sparsity_ns"]["sarsa_lambda"][0] / r["sparsity_ns"]["ptrace"][0]
    ratio_n = r["sparsity_ns"]["sarsa_lambda"][-1] / r["sparsity_ns"]["ptrace"][-1]
    lines += [
        "",
        f"SARSA(lambda) / P-Trace cost per step: {ratio_1:.1f}x with a reward every step, "
        f"{ratio_n:.1f}x with a reward every {r['reward_intervals'][-1]} steps. P-Trace's work happens at rewards, "
        "non-policy actions and episode ends (O(active pairs) each), TD(lambda)'s every step (O(active traces)).",
        "",
    ]
    text = "\n".join(lines)
    path.write_text(text)
    return text


def plot(r: dict[str, Any], path: pathlib.Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    for name in SPARSITY_ALGOS:
        label = TABULAR_ALGOS[name].__name__
        left.plot(r["reward_intervals"], r["sparsity_ns"][name], marker="o", label=label)
        right.plot(r["state_counts"], r["states_ns"][name], marker="o", label=label)
    left.set(xscale="log", yscale="log", xlabel="reward every n steps", ylabel="ns per step (update rule)",
             title="cost per step against reward sparsity (162 states)")
    right.set(xscale="log", yscale="log", xlabel="number of states",
              title=f"against the number of states (reward every {r['state_sweep_interval']})")
    for axis in (left, right):
        axis.grid(True, which="both", alpha=0.3)
        axis.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.throughput", description=first_sentence(__doc__))
    parser.add_argument("--scale", choices=("quick", "paper"), default="quick",
                        help="quick (a smoke run, the default) or paper (the committed report's numbers)")
    parser.add_argument("--out", type=pathlib.Path, default=None,
                        help="directory of throughput.md/json/png (default: benchmarks/results for paper, "
                             "benchmarks/results/scratch/quick/throughput for quick)")
    args = parser.parse_args(argv)
    scale = args.scale
    quick = scale == "quick"
    out = args.out or (RESULTS if scale == "paper" else RESULTS / "scratch" / "quick" / "throughput")
    n = lambda steps: max(int(steps * SCALES[scale]), 200)  # noqa: E731
    pairs = 2 if quick else 5
    r: dict[str, Any] = {"scale": scale, "machine": f"{platform.processor() or platform.machine()}, "
                         f"{os.cpu_count()} cores, numba {numba.__version__}", "load_start": _load(), "pairs": pairs}
    print("bare gymnasium loop, vec envs ...", flush=True)
    r["bare_steps_per_s"] = best_of(pairs, bare_gymnasium_steps_per_s, n(30_000))
    r["lean_vec_env_steps_per_s"] = best_of(pairs, vec_env_steps_per_s, n(30_000), True)
    r["dummy_vec_env_steps_per_s"] = best_of(pairs, vec_env_steps_per_s, n(30_000), False)
    r["learn_ratios"], r["learn_callback_ratios"] = {}, {}
    for name in TABULAR_ALGOS:
        print(f"learn: {name} ...", flush=True)
        r["learn_ratios"][name] = paired_learn_ratios(name, pairs, n(20_000), n(15_000), with_callback=False)
        r["learn_callback_ratios"][name] = paired_learn_ratios(name, max(pairs - 2, 2), n(20_000), n(15_000), with_callback=True)
    print("the hand loop does the runner's work ...", flush=True)
    checks = []
    for level in NOISE_LEVELS:
        run = run_cartpole("qlearning", seed=3, **_env_kwargs(level), temperature=TEMPERATURE, max_total_steps=n(200_000),
                           max_trials=10**9, criterion=10**12, max_episode_steps=10**12)
        check_same_work(run)
        checks.append(f"{run.steps:,} steps, {run.trials:,} trials at level {level:g}")
    r["same_work_checked"] = "; ".join(checks)
    r["hand_ratios"], r["path_rates"], r["hand_rates"] = {}, {}, {}
    for level in NOISE_LEVELS:
        key = f"{level:g}"
        r["hand_ratios"][key], r["path_rates"][key] = {}, {}
        print(f"compiled env and runner against the hand loop, noise {key} ...", flush=True)
        hand_pairs = pairs  # five interleaved pairs at paper scale
        r["hand_ratios"][key]["env"], r["path_rates"][key]["env"] = paired_hand_ratios(
            compiled_env_steps_per_s, hand_pairs, n(3_000_000), n(4_000_000), level
        )
        for name in TABULAR_ALGOS:
            runner_rate = lambda steps, noise_level, name=name: runner_steps_per_s(name, steps, noise_level)[0]  # noqa: E731
            r["hand_ratios"][key][name], r["path_rates"][key][name] = paired_hand_ratios(
                runner_rate, hand_pairs, n(1_500_000), n(4_000_000), level
            )
        r["hand_rates"][key] = [hand_loop_steps_per_s(n(4_000_000), level) for _ in range(hand_pairs)]
    print("DQN ...", flush=True)
    r["dqn_steps_per_s"] = dqn_steps_per_s(n(5_000))
    print("HexapodPhysics-v0 against Hexapod-v0 ...", flush=True)
    r["physics_steps"] = n(2_000)
    r["physics"] = physics_rates(r["physics_steps"])
    r["reward_intervals"], r["state_counts"], r["state_sweep_interval"] = list(REWARD_INTERVALS), list(STATE_COUNTS), 10
    r["sparsity_ns"] = {name: [] for name in SPARSITY_ALGOS}
    r["states_ns"] = {name: [] for name in SPARSITY_ALGOS}
    for name in SPARSITY_ALGOS:
        print(f"rule cost: {name} ...", flush=True)
        r["sparsity_ns"][name] = [rule_cost_ns(name, 162, k, n(150_000)) for k in REWARD_INTERVALS]
        r["states_ns"][name] = [rule_cost_ns(name, m, 10, n(150_000)) for m in STATE_COUNTS]
    r["load_end"] = _load()
    out.mkdir(parents=True, exist_ok=True)
    (out / "throughput.json").write_text(json.dumps(r, indent=1))
    plot(r, out / "throughput.png")
    print(write_report(r, out / "throughput.md"))
    return r


def analysis(r: dict[str, Any]) -> list[str]:
    """What the time goes to: differences of this run's rates, and what perf showed (measured
    separately, on the same machine, with the commands named)."""
    noisy, quiet = (f"{level:g}" for level in NOISE_LEVELS)
    ns = {level: {key: 1e9 / _median(rates) for key, rates in r["path_rates"][level].items()} for level in (noisy, quiet)}
    hand = {level: 1e9 / _median(r["hand_rates"][level]) for level in (noisy, quiet)}
    bare_us = 1e6 / r["bare_steps_per_s"]
    learn_us = {name: bare_us / _median(ratios) for name, ratios in r["learn_ratios"].items()}
    callback_us = {name: bare_us / _median(ratios) for name, ratios in r["learn_callback_ratios"].items()}
    return [
        f"- The hand loop takes {hand[noisy]:.0f} ns a step with the noise on and {hand[quiet]:.0f} ns without: the "
        f"8 normals cost {(hand[noisy] - hand[quiet]) / 8:.1f} ns each. They are drawn one by one where they are used, "
        "in the env's order; a block of draws would cost the same per draw in compiled code and change nothing else.",
        f"- The runner's QLearning takes {ns[noisy]['qlearning']:.0f} ns ({ns[quiet]['qlearning']:.0f} ns without noise): "
        f"{ns[noisy]['qlearning'] - hand[noisy]:.0f} ns over the hand loop for the framework (the generic act function "
        "with its mode and policy flag, the learner's step behind a function boundary, the env's parameter array, the "
        "run's counters and trial records). C-Trace takes "
        f"{ns[noisy]['ctrace'] - ns[noisy]['qlearning']:.0f} ns more than QLearning ({ns[quiet]['ctrace'] - ns[quiet]['qlearning']:.0f} ns "
        "without noise, where trials and segments are longer): its trace bookkeeping, a visit every step (index lookup, "
        "gamma^k at a revisit) and a pass over the active pairs at every non-policy action and failure.",
        "- Reference counting, before and after (perf, `perf record` of a process running the C-Trace runner for 4-8M "
        "steps; samples attributed to numba's `NRT_incref`/`NRT_decref` by their addresses in that process): before, "
        "36 % of all samples and about three quarters of the compiled code's were in those two functions (every call "
        "of a trace helper incremented and decremented each of the nine arrays of the old trace set, each table row "
        "view, each env work array: 9-10 pairs of atomic operations per call in the generated IR). Now no sample "
        "falls in them: the rules, the action selection, the env step and the trace step functions are compiled "
        "without NRT (`_nrt=False`); only the trace set's growth and the run's set-up use it.",
        f"- AHC is the slowest in the runner ({ns[quiet]['ahc'] / 1000:.1f} us a step without noise, where its trials "
        "last tens of thousands of steps): like pole.c it updates every box with a trace every step (about 60 boxes, "
        "measured over such a run), and the traces of boxes left long ago decay geometrically into subnormal numbers "
        "(1.5 trace values a step on average, measured), whose arithmetic is slow on x86. Measured separately: the "
        "same 1.5M-step run without noise takes 1.29 us a step, and 0.31 us with the processor's flush-to-zero and "
        "denormals-are-zero modes set. Dropping traces that have underflowed would recover that, but changes AHC's "
        "results in the last bits: not done here. AHC is the largest share of the grid's upper bound above.",
        f"- `learn()`: the bare env step costs {bare_us:.1f} us; Monitor + LeanVecEnv add "
        f"{1e6 / r['lean_vec_env_steps_per_s'] - bare_us:.1f} us; `CTrace.learn` adds "
        f"{learn_us['ctrace'] - 1e6 / r['lean_vec_env_steps_per_s']:.1f} us on top: two compiled calls (each converts "
        "one `LearnLoop` object and a few scalars: the table, learner state, generator and buffers travel inside it), the "
        "action copy handed to the VecEnv, SB3's counters. SB3's per-step callback calls (with any callback) add "
        f"{callback_us['ctrace'] - learn_us['ctrace']:.1f} us, mostly `update_locals(locals())`. SARSA(lambda) and "
        f"Q(lambda) do O(active traces) work every step ({learn_us['sarsa_lambda'] - learn_us['ctrace']:.1f} and "
        f"{learn_us['q_lambda'] - learn_us['ctrace']:.1f} us more than C-Trace here): with a callback they fall just "
        "under 0.5x.",
        "- Before these changes (measured in one process on the same machine, commit c1bdd62): hand loop 13.4-13.6M "
        "steps/s with the noise on; runner QLearning 4.0M (0.30x), P-Trace 1.6M (0.12x), C-Trace 1.4M (0.10x), "
        "compiled env alone 5.5M (0.41x); `learn()` 0.36x (SarsaLambda) to 0.44x (QLearning) of the bare loop, "
        "C-Trace 0.41x.",
    ]


def _load() -> str:
    try:
        return " ".join(f"{x:.1f}" for x in os.getloadavg())
    except OSError:  # pragma: no cover
        return "n/a"


if __name__ == "__main__":
    main()
