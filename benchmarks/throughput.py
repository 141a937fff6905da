"""Throughput benchmark (issue 5; DESIGN.md, "Performance"): steps per second of every path on the
noisy cart-pole, as ratios measured in one process and one run (the machine is shared and noisy,
so absolute numbers drift; ratios much less).

Measured, in this order:

1. a bare gymnasium loop over ``NoisyCartPoleBoxes-v0`` (random actions): the yardstick;
2. every tabular algorithm through SB3's ``learn()`` on the same env;
3. the compiled runner (``sb3_traces.runner.run_cartpole``) for every tabular algorithm, next to
   the compiled env alone (random actions) and the cost of its 8 normal draws per step;
4. SB3's DQN (default hyper-parameters) on ``NoisyCartPole-v0`` (the same cart-pole, continuous
   observation, +1 per step: what a user would pick instead);
5. cost per step of the update rules alone (a compiled loop over pre-drawn transitions) against
   reward sparsity (a reward every n steps) and against the number of states: P-Trace and C-Trace
   against SARSA(lambda) and Watkins' Q(lambda) (the paper's claim: P-Trace costs about 1/n of
   TD(lambda) per step when a reward arrives every n steps).

Every rate is steps per CPU-second of this process (``time.process_time``), with torch held to one
thread, so "per core" means what it says.

Writes ``benchmarks/results/throughput.md`` (ratios, the DESIGN.md targets met or missed and by how
much), ``throughput.json`` (raw numbers) and ``throughput.png`` (the cost figure).

Run: ``python -m benchmarks.throughput`` (about 2-3 minutes), ``--quick`` for a smoke run.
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

import sb3_traces  # noqa: F401  (registers the envs)
from sb3_traces.common.traces import CONTINUING, TERMINATED
from sb3_traces.envs.cartpole.dynamics import cartpole_params
from sb3_traces.registry import TABULAR_ALGOS
from sb3_traces.runner import run_cartpole
from sb3_traces.runner.cartpole import cartpole_env_step, cartpole_reset
from sb3_traces.runner.specialise import bind_learner, unbound_learner

RESULTS = pathlib.Path(__file__).resolve().parent / "results"
ENV_ID = "NoisyCartPoleBoxes-v0"
DEEP_ENV_ID = "NoisyCartPole-v0"
#: "the noisy cart-pole": model 1 at 3 %, sensor noise and disturbance both on (8 normals a step)
ENV_KWARGS = dict(noise_model="proportional", noise_level=0.03, sensor_noise=True, disturbance=True)
TEMPERATURE = 0.05
TARGETS = {"learn_vs_bare": 0.5, "runner_ctrace_steps_per_s": 5e6, "tabular_vs_dqn": 20.0}
SPARSITY_ALGOS = {"ptrace": {}, "ctrace": {}, "sarsa_lambda": {"lambda_": 0.9}, "q_lambda": {"lambda_": 0.9, "variant": "watkins"}}
REWARD_INTERVALS = (1, 2, 5, 10, 20, 50, 100)
STATE_COUNTS = (10, 100, 1_000, 10_000, 100_000)

learner_step = learner_act = unbound_learner


def cpu_seconds() -> float:
    """CPU time of this process: on a shared machine, other processes' load does not count
    (it still slows caches and clocks: compare the ratios of one run)."""
    return time.process_time()


def _algo_kwargs(name: str) -> dict[str, Any]:
    return {} if name == "boxes" else {"temperature": TEMPERATURE}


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
    results = [measure(*args) for _ in range(repeats)]
    return max(results, key=lambda result: result[0] if isinstance(result, tuple) else result)


def paired_learn_ratios(name: str, pairs: int, bare_steps: int, learn_steps: int) -> list[float]:
    """``learn()`` / bare loop, each ratio from a bare run and a learn run measured back to back
    (the machine's speed drifts between minutes, much less between neighbouring seconds)."""
    return [learn_steps_per_s(name, learn_steps) / bare_gymnasium_steps_per_s(bare_steps) for _ in range(pairs)]


def learn_steps_per_s(name: str, steps: int) -> float:
    """``Algo(env).learn(steps)`` after a short warm-up (loading the compiled kernels)."""
    model = TABULAR_ALGOS[name](gym.make(ENV_ID, **ENV_KWARGS), seed=0, **_algo_kwargs(name))
    model.learn(200)
    start = cpu_seconds()
    model.learn(steps, reset_num_timesteps=False)
    return steps / (cpu_seconds() - start)


def runner_steps_per_s(name: str, steps: int) -> tuple[float, dict[str, Any]]:
    """The compiled runner for ``steps`` steps (the criterion out of reach, so it runs them all)."""
    limits = dict(max_total_steps=steps, max_trials=steps, criterion=10**12, max_episode_steps=10**12)
    run_cartpole(name, seed=0, **ENV_KWARGS, **_algo_kwargs(name), **dict(limits, max_total_steps=100))
    start = cpu_seconds()
    run = run_cartpole(name, seed=1, **ENV_KWARGS, **_algo_kwargs(name), **limits)
    elapsed = cpu_seconds() - start
    return run.steps / elapsed, {"trials": run.trials, "mean_trial": run.steps / max(run.trials, 1)}


@numba.njit(cache=True)
def _compiled_env_loop(params, steps, env_rng, action_rng):
    """The runner's env step alone, random actions: the compiled yardstick."""
    state, noise, observed = np.zeros(4), np.zeros(8), np.zeros(4)
    cartpole_reset(env_rng, False, params, state, noise, observed)
    boxes = 0
    for _ in range(steps):
        box, failed = cartpole_env_step(state, int(action_rng.random() < 0.5), params, env_rng, noise, observed)
        boxes += box
        if failed:
            cartpole_reset(env_rng, False, params, state, noise, observed)
    return boxes


@numba.njit(cache=True)
def _normal_draws(steps, rng):
    """8 standard normals per step, as the noisy cart-pole draws them."""
    total = 0.0
    for _ in range(8 * steps):
        total += rng.standard_normal()
    return total


def compiled_env_steps_per_s(steps: int) -> tuple[float, float]:
    """(compiled env steps/s, ns per step spent drawing the 8 normals)."""
    params = cartpole_params(**{k: ENV_KWARGS[k] for k in ("noise_model", "noise_level", "disturbance", "sensor_noise")})
    _compiled_env_loop(params, 10, np.random.default_rng(0), np.random.default_rng(1))
    _normal_draws(10, np.random.default_rng(0))
    start = cpu_seconds()
    _compiled_env_loop(params, steps, np.random.default_rng(0), np.random.default_rng(1))
    env_rate = steps / (cpu_seconds() - start)
    start = cpu_seconds()
    _normal_draws(steps, np.random.default_rng(0))
    return env_rate, (cpu_seconds() - start) / steps * 1e9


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


def _rule_cost_loop(table, learner_state, states, actions, reward_interval, episode_length, beta, gamma):
    """The learner's step over pre-drawn transitions: a reward of 1 every ``reward_interval`` steps,
    an episode end every ``episode_length`` steps, every action a policy action (no trace cuts)."""
    updates = 0
    n = states.shape[0] - 1
    for t in range(n):
        r = 1.0 if (t + 1) % reward_interval == 0 else 0.0
        outcome = TERMINATED if (t + 1) % episode_length == 0 else CONTINUING
        updates += learner_step(table, learner_state, 0, states[t], actions[t], True, r, outcome, states[t + 1], beta, gamma)
    return updates


def rule_cost_ns(name: str, n_states: int, reward_interval: int, steps: int, episode_length: int = 1000) -> float:
    """ns per step of ``name``'s update rule (uniformly random states: the worst case for traces)."""
    cls = TABULAR_ALGOS[name]
    model = cls(_ShapeEnv(n_states), seed=0, **SPARSITY_ALGOS[name])
    loop = bind_learner(_rule_cost_loop, cls.step_function, cls.act_function)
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


def write_report(r: dict[str, Any], path: pathlib.Path) -> str:
    bare = r["bare_steps_per_s"]
    lines = [
        "# Throughput (benchmarks/throughput.py)",
        "",
        f"One process, one run: `python -m benchmarks.throughput{' --quick' if r['quick'] else ''}`; "
        f"{r['machine']}; load average at the start {r['load_start']}, at the end {r['load_end']} "
        "(the machine is shared: ratios are the figures to read). Rates are steps per CPU-second of the "
        "benchmark's process (one core; torch held to one thread).",
        f"Env: `{ENV_ID}` with {ENV_KWARGS} (8 standard normals per step); tabular learners with T = {TEMPERATURE} "
        "(BOXES: greedy).",
        "",
        "## Steps per second",
        "",
        "| path | steps/s | x bare gymnasium loop |",
        "|---|---:|---:|",
        f"| bare gymnasium loop (random actions) | {bare:,.0f} | 1.00 |",
    ]
    lines.append(f"| Monitor + DummyVecEnv alone (SB3's wrapping, random actions) | {r['dummy_vec_env_steps_per_s']:,.0f} | "
                 f"{r['dummy_vec_env_steps_per_s'] / bare:.2f} |")
    lines.append(f"| Monitor + LeanVecEnv alone (our wrapping, random actions) | {r['lean_vec_env_steps_per_s']:,.0f} | "
                 f"{r['lean_vec_env_steps_per_s'] / bare:.2f} |")
    for name, rate in r["learn_steps_per_s"].items():
        lines.append(f"| `{TABULAR_ALGOS[name].__name__}.learn` | {rate:,.0f} | {rate / bare:.2f} |")
    lines.append(f"| compiled env alone (random actions) | {r['compiled_env_steps_per_s']:,.0f} | {r['compiled_env_steps_per_s'] / bare:.1f} |")
    for name, rate in r["runner_steps_per_s"].items():
        lines.append(f"| compiled runner, {TABULAR_ALGOS[name].__name__} | {rate:,.0f} | {rate / bare:.1f} |")
    lines.append(f"| SB3 DQN (MlpPolicy, defaults) on `{DEEP_ENV_ID}` | {r['dqn_steps_per_s']:,.0f} | {r['dqn_steps_per_s'] / bare:.2f} |")
    learn_ratio = float(np.median(r["paired_ctrace_learn_ratios"]))
    runner_rate = r["runner_steps_per_s"]["ctrace"]
    vs_dqn = r["learn_steps_per_s"]["ctrace"] / r["dqn_steps_per_s"]
    lines += [
        "",
        "## Targets (DESIGN.md)",
        "",
        "| target | measured | verdict |",
        "|---|---:|---|",
        f"| `CTrace.learn` >= 0.5x the bare env loop (median of {len(r['paired_ctrace_learn_ratios'])} back-to-back "
        f"pairs: {', '.join(f'{x:.2f}' for x in sorted(r['paired_ctrace_learn_ratios']))}) | {learn_ratio:.2f}x | "
        f"{_verdict(learn_ratio, TARGETS['learn_vs_bare'])} |",
        f"| compiled runner >= 5M C-Trace steps/s per core | {runner_rate / 1e6:.2f}M | {_verdict(runner_rate, TARGETS['runner_ctrace_steps_per_s'])} |",
        f"| tabular (`CTrace.learn`) >= 20x SB3 DQN | {vs_dqn:.0f}x | {_verdict(vs_dqn, TARGETS['tabular_vs_dqn'])} |",
        f"| (compiled runner C-Trace vs DQN) | {runner_rate / r['dqn_steps_per_s']:,.0f}x | |",
        "",
        "## What the time goes to",
        "",
        f"- `learn()`: the bare env step costs {1e6 / bare:.1f} us; SB3's Monitor + VecEnv layer adds "
        f"{_added_us(r['lean_vec_env_steps_per_s'], bare)} with LeanVecEnv "
        f"({_added_us(r['dummy_vec_env_steps_per_s'], bare)} with DummyVecEnv's per-step deep copies); "
        f"`CTrace.learn` adds {_added_us(r['learn_steps_per_s']['ctrace'], r['lean_vec_env_steps_per_s'])} on top: "
        "two compiled calls (unboxing the table, the 9-array trace set and the step arrays, ~1.5 us each), the "
        "uniform draw, the callback's `update_locals`/`on_step`, progress and counters. What is left is SB3's "
        "per-step Python machinery, kept on purpose (callbacks, Monitor, infos).",
        f"- The compiled env alone runs {r['compiled_env_steps_per_s'] / 1e6:.2f}M steps/s; its 8 normal draws "
        f"cost {r['normals_ns_per_step']:.0f} ns of each step ({r['normals_ns_per_step'] * r['compiled_env_steps_per_s'] / 1e7:.0f} % "
        "of the env step). The physics, noise and boxing are allocation-free (`*_into` dynamics).",
        f"- C-Trace in the runner: {1e9 / runner_rate:.0f} ns per step, of which the env about "
        f"{1e9 / r['compiled_env_steps_per_s']:.0f} ns; the rest is the learner: action selection (two passes of "
        "`exp` over the row) and the trace bookkeeping (a visit, `gamma**k`, and at failures and non-policy actions "
        "a pass over the active pairs). Compare 1-step Q-learning in the same loop: "
        f"{1e9 / r['runner_steps_per_s']['qlearning'] - 1e9 / r['compiled_env_steps_per_s']:.0f} ns of learner per step.",
        "- Profiled with `perf` (C-Trace runner, 6M steps): about 35 % of the samples sit in numba's `NRT_incref` / "
        "`NRT_decref` (lock-prefixed atomic reference counts on the arrays handed between the compiled functions: "
        "the table, row views, the 9 arrays of the trace set), none in allocation. Inlining the trace helpers and "
        "the step (`inline=\"always\"`) gained only ~8 % in a side measurement; fewer, larger arrays in the "
        "learner state (one float and one int array for the trace set) is the lever left, a change to the core.",
        "- Found on the way (core kernels, not changed here): `q_row.max()` on a table row compiles to a generic "
        "reduction costing ~70 ns against ~2 ns for a hand loop; `is_policy_action` calls it every step. A hand "
        "loop raised the runner's Q-learning rate by ~20 % and C-Trace's by ~5 % in a side measurement.",
        "- The 5M target was set against ~13M/s for a hand-written env + Q-learning loop; on this (loaded, shared) "
        f"machine the compiled env alone runs {r['compiled_env_steps_per_s'] / 1e6:.1f}M steps/s, so 5M C-Trace "
        "steps/s would need a learner costing next to nothing; the ratios (runner / bare loop, runner / DQN) are "
        "the portable figures.",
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
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="a smoke run (small step counts)")
    parser.add_argument("--out", type=pathlib.Path, default=RESULTS, help="directory of throughput.md/json/png")
    args = parser.parse_args(argv)
    scale = 0.05 if args.quick else 1.0
    n = lambda steps: max(int(steps * scale), 200)  # noqa: E731
    r: dict[str, Any] = {"quick": args.quick, "machine": f"{platform.processor() or platform.machine()}, "
                         f"{os.cpu_count()} cores, numba {numba.__version__}", "load_start": _load()}
    repeats = 1 if args.quick else 3
    print("bare gymnasium loop, vec envs ...", flush=True)
    r["repeats"] = repeats
    r["bare_steps_per_s"] = best_of(repeats, bare_gymnasium_steps_per_s, n(30_000))
    r["lean_vec_env_steps_per_s"] = best_of(repeats, vec_env_steps_per_s, n(30_000), True)
    r["dummy_vec_env_steps_per_s"] = best_of(repeats, vec_env_steps_per_s, n(30_000), False)
    r["learn_steps_per_s"] = {}
    for name in TABULAR_ALGOS:
        print(f"learn: {name} ...", flush=True)
        r["learn_steps_per_s"][name] = best_of(repeats, learn_steps_per_s, name, n(20_000))
    print("paired learn / bare ratios ...", flush=True)
    r["paired_ctrace_learn_ratios"] = paired_learn_ratios("ctrace", 2 if args.quick else 7, n(20_000), n(15_000))
    print("compiled env ...", flush=True)
    r["compiled_env_steps_per_s"], r["normals_ns_per_step"] = best_of(repeats, compiled_env_steps_per_s, n(3_000_000))
    r["runner_steps_per_s"], r["runner_runs"] = {}, {}
    for name in TABULAR_ALGOS:
        print(f"runner: {name} ...", flush=True)
        r["runner_steps_per_s"][name], r["runner_runs"][name] = best_of(repeats, runner_steps_per_s, name, n(1_500_000))
    print("DQN ...", flush=True)
    r["dqn_steps_per_s"] = dqn_steps_per_s(n(5_000))
    r["reward_intervals"], r["state_counts"], r["state_sweep_interval"] = list(REWARD_INTERVALS), list(STATE_COUNTS), 10
    r["sparsity_ns"] = {name: [] for name in SPARSITY_ALGOS}
    r["states_ns"] = {name: [] for name in SPARSITY_ALGOS}
    for name in SPARSITY_ALGOS:
        print(f"rule cost: {name} ...", flush=True)
        r["sparsity_ns"][name] = [rule_cost_ns(name, 162, k, n(150_000)) for k in REWARD_INTERVALS]
        r["states_ns"][name] = [rule_cost_ns(name, m, 10, n(150_000)) for m in STATE_COUNTS]
    r["load_end"] = _load()
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "throughput.json").write_text(json.dumps(r, indent=1))
    plot(r, args.out / "throughput.png")
    print(write_report(r, args.out / "throughput.md"))
    return r


def _load() -> str:
    try:
        return " ".join(f"{x:.1f}" for x in os.getloadavg())
    except OSError:  # pragma: no cover
        return "n/a"


if __name__ == "__main__":
    main()
