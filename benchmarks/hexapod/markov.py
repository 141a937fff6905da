"""How non-Markov are the hexapod's boxes? History dependence within a box, measured.

The paper calls its robot's state non-Markov "by virtue of the coarse discretised state-space"
(docs/experiments.md, domain 3). Aliasing matters to a learner only where, within one (box, action),
what follows depends on the past. We measure that directly from a long trajectory, with the
previous (box, action) as the history ``h`` and the current (box, action) as the context ``c``:

- **next box**: the conditional mutual information ``I(S'; H | C)`` in bits, and as a share of
  ``H(S' | C)`` (1: the previous box decides where the robot goes next; 0: the box is Markov in
  its next box);
- **reward** and **discounted return**: the share of their variance within a context that the
  history explains (the correlation ratio ``eta^2`` pooled over contexts; 1 in the paper's own
  non-Markov problem, whose return in C or D is decided by the previous state).

Plug-in estimates are biased upwards where the (c, h) cells are sparse, so each comes with a
permutation baseline: ``h`` shuffled within each context (which keeps every count of ``c`` and of
``(c, h)`` marginals but breaks the dependence); ``corrected = raw - mean(baseline)``.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from benchmarks.hexapod.gait_values import gait_values
from benchmarks.hexapod.protocol import MODEL_SEED, SIMULATOR_VARIANTS
from benchmarks.hexapod.rollouts import boltzmann_policy, random_policy, roll_out
from sb3_traces.sweep import make_grid


def _joint_codes(*columns: np.ndarray) -> np.ndarray:
    """One integer per row for the tuple of integer ``columns`` (each compressed to 0..k-1, then mixed radix)."""
    code = np.zeros(len(columns[0]), dtype=np.int64)
    for column in columns:
        values, inverse = np.unique(np.asarray(column), return_inverse=True)
        code = code * values.size + inverse.ravel()
    return code


def _entropy_bits(*columns: np.ndarray) -> float:
    """Plug-in entropy (bits) of the joint distribution of the integer ``columns``."""
    counts = np.bincount(np.unique(_joint_codes(*columns), return_inverse=True)[1].ravel())
    p = counts / counts.sum()
    return float(-(p * np.log2(p)).sum())


def conditional_entropy(outcome: np.ndarray, context: np.ndarray) -> float:
    """``H(O | C)`` in bits, plug-in."""
    return _entropy_bits(outcome, context) - _entropy_bits(context)


def conditional_mutual_information(outcome: np.ndarray, history: np.ndarray, context: np.ndarray) -> float:
    """``I(O; H | C) = H(O | C) - H(O | C, H)`` in bits, plug-in."""
    return (_entropy_bits(outcome, context) - _entropy_bits(context)
            - _entropy_bits(outcome, context, history) + _entropy_bits(context, history))


def explained_variance_share(value: np.ndarray, history: np.ndarray, context: np.ndarray) -> float:
    """Pooled correlation ratio: the share of the within-context variance of ``value`` explained
    by the history, ``sum_(c,h) n (mean_ch - mean_c)^2 / sum (value - mean_c)^2`` (0 if constant)."""
    value = np.asarray(value, dtype=float)
    c_index = np.unique(context, return_inverse=True)[1].ravel()
    ch_index = np.unique(_joint_codes(context, history), return_inverse=True)[1].ravel()
    mean_c = (np.bincount(c_index, value) / np.bincount(c_index))[c_index]
    mean_ch = (np.bincount(ch_index, value) / np.bincount(ch_index))[ch_index]
    total = float(((value - mean_c) ** 2).sum())
    return float(((mean_ch - mean_c) ** 2).sum() / total) if total > 0.0 else 0.0


def shuffle_within(history: np.ndarray, context: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """``history`` permuted at random among the steps of the same context."""
    grouped = np.argsort(context, kind="stable")
    shuffled = np.lexsort((rng.random(context.size), context))
    out = np.empty_like(history)
    out[grouped] = history[shuffled]
    return out


def _with_baseline(measure: Callable[[np.ndarray], float], history: np.ndarray, context: np.ndarray,
                   rng: np.random.Generator, permutations: int) -> dict[str, float]:
    raw = measure(history)
    baseline = float(np.mean([measure(shuffle_within(history, context, rng)) for _ in range(permutations)]))
    return {"raw": raw, "baseline": baseline, "corrected": raw - baseline}


def history_dependence(context: np.ndarray, history: np.ndarray, next_context: np.ndarray,
                       values: dict[str, np.ndarray], seed: int = 0, permutations: int = 5) -> dict[str, Any]:
    """The module's measures for one trajectory.

    :param context: the current (box, action) of each step, as one integer
    :param history: the previous (box, action), as one integer
    :param next_context: the next box
    :param values: named per-step values (e.g. ``{"reward": r, "return": G}``)
    :return: ``{"steps", "next_box": {"entropy_bits", "cmi_bits": {raw, baseline, corrected}, "share"},
        "<value name>": {raw, baseline, corrected}}``
    """
    context, history, next_context = (np.asarray(x, dtype=np.int64) for x in (context, history, next_context))
    rng = np.random.default_rng(seed)
    entropy = conditional_entropy(next_context, context)
    cmi = _with_baseline(lambda h: conditional_mutual_information(next_context, h, context), history, context, rng,
                         permutations)
    result: dict[str, Any] = {
        "steps": int(context.size),
        "next_box": {"entropy_bits": entropy, "cmi_bits": cmi,
                     "share": cmi["corrected"] / entropy if entropy > 0.0 else 0.0},
    }
    for name, value in values.items():
        result[name] = _with_baseline(lambda h: explained_variance_share(value, h, context), history, context, rng,
                                      permutations)
    return result


def discounted_returns(rewards: np.ndarray, gamma: float) -> np.ndarray:
    """``G_t = sum_k gamma^k r_(t+k)`` to the end of the data (the last steps' returns are short:
    drop the last few ``1 / (1 - gamma)`` steps before using them)."""
    returns = np.empty(len(rewards))
    running = 0.0
    for t in range(len(rewards) - 1, -1, -1):
        running = rewards[t] + gamma * running
        returns[t] = running
    return returns


def trajectory_dependence(boxes: np.ndarray, actions: np.ndarray, rewards: np.ndarray, n_actions: int,
                          gamma: float, seed: int = 0, permutations: int = 5) -> dict[str, Any]:
    """:func:`history_dependence` of one continuing trajectory: ``boxes[t]`` the observation the
    action ``actions[t]`` was chosen in, ``rewards[t]`` its reward (``boxes`` has one more entry,
    the last observation). Steps whose return horizon is cut short by the data's end are dropped."""
    boxes, actions = np.asarray(boxes, dtype=np.int64), np.asarray(actions, dtype=np.int64)
    returns = discounted_returns(np.asarray(rewards, dtype=float), gamma)
    pair = boxes[:-1] * n_actions + actions
    steps = np.arange(1, len(actions) - int(np.ceil(10.0 / (1.0 - gamma))))  # gamma^cut <= e^-10
    return history_dependence(pair[steps], pair[steps - 1], boxes[steps + 1],
                              {"reward": np.asarray(rewards, dtype=float)[steps], "return": returns[steps]},
                              seed, permutations)


# --------------------------------------------------------------------------- on the simulator
#: sub-ranges per variable for "where in its box is the robot" (4 x 4 x 4 x 4 = 256 codes)
SUB_RANGES = 4


def position_in_box(joints: np.ndarray) -> np.ndarray:
    """Code 0..255 of where the joints ``[alpha_A, beta_A, alpha_B, beta_B]`` (one row per step)
    sit inside their box: each variable's range cut into ``SUB_RANGES`` equal parts."""
    from sb3_traces.envs.hexapod.constants import ALPHA_EDGES, ALPHA_MAX, ALPHA_MIN, BETA_EDGES, BETA_MAX, BETA_MIN

    code = np.zeros(len(joints), dtype=np.int64)
    for column, (edges, low, high) in enumerate([(ALPHA_EDGES, ALPHA_MIN, ALPHA_MAX), (BETA_EDGES, BETA_MIN, BETA_MAX)] * 2):
        bounds = np.concatenate([[low], edges, [high]])
        value = joints[:, column]
        index = np.clip(np.searchsorted(edges, value, side="right"), 0, len(edges))
        share = (value - bounds[index]) / (bounds[index + 1] - bounds[index])
        code = code * SUB_RANGES + np.clip((share * SUB_RANGES).astype(np.int64), 0, SUB_RANGES - 1)
    return code


def hexapod_dependence(trajectory, gamma: float, seed: int, permutations: int = 5) -> dict[str, Any]:
    """The measures of one hexapod trajectory, with two histories: the previous (box, action)
    (what a learner could have remembered) and the joints' position inside the current box (what
    the box hides: an upper reference for how much aliasing there is to exploit)."""
    from sb3_traces.envs.hexapod.constants import N_ACTIONS

    by_history = trajectory_dependence(trajectory.boxes, trajectory.actions, trajectory.rewards, N_ACTIONS, gamma,
                                       seed, permutations)
    boxes, actions = trajectory.boxes, trajectory.actions
    returns = discounted_returns(trajectory.rewards, gamma)
    steps = np.arange(1, len(actions) - int(np.ceil(10.0 / (1.0 - gamma))))
    position = position_in_box(trajectory.joints)[steps - 1]  # joints after step t-1 = when a_t is chosen
    by_position = history_dependence(boxes[steps] * N_ACTIONS + actions[steps], position, boxes[steps + 1],
                                     {"reward": trajectory.rewards[steps], "return": returns[steps]}, seed, permutations)
    return {"previous_box": by_history, "position_in_box": by_position}


def nonmarkov_problem_dependence(trials: int, seed: int, permutations: int = 5) -> dict[str, Any]:
    """The same measure on the paper's non-Markov problem (``NonMarkov-v0``) under random actions,
    the calibration: its return in C or D is decided by the previous state (share 1)."""
    import gymnasium as gym

    env = gym.make("NonMarkov-v0")
    rng = np.random.default_rng(seed)
    context, history, rewards = [], [], []
    state, _ = env.reset(seed=seed)
    for _ in range(trials):
        first_action = int(rng.integers(2))
        middle, _, _, _, _ = env.step(first_action)
        second_action = int(rng.integers(2))
        _, reward, _, _, _ = env.step(second_action)
        history.append(state * 2 + first_action)
        context.append(middle * 2 + second_action)
        rewards.append(reward)
        state, _ = env.reset()
    context, history = np.array(context), np.array(history)
    return history_dependence(context, history, np.zeros_like(context), {"reward": np.array(rewards),
                                                                         "return": np.array(rewards)},
                              seed, permutations)


def markov_keys(config: dict[str, Any], rules: dict[str, Any]) -> list[dict[str, Any]]:
    """Behaviours measured: random actions, and the gait under the exploration of each learner's
    rule setting (the behaviour a learner that has found the gait shows); the paper's non-Markov
    problem as the calibration."""
    behaviours = [{"behaviour": "random", "gamma": 0.9}]
    for temperature, gamma in dict.fromkeys((t, g) for _, t, g in rules["per_learner"].values()):
        behaviours.append({"behaviour": "gait_boltzmann", "temperature": temperature, "gamma": gamma})
    settings = [{**b, "steps": config["markov_steps"], "model_steps": config["model_steps"], "env": env}
                for env in [{}, *SIMULATOR_VARIANTS.values()] for b in behaviours]
    keys = make_grid(["markov"], ["Hexapod-v0"], config["markov_seeds"], settings)
    return keys + make_grid(["markov"], ["NonMarkov-v0"], config["markov_seeds"],
                            [{"behaviour": "random", "trials": config["markov_steps"] // 2}])


def run_markov(key: dict[str, Any]) -> dict[str, Any]:
    """One measurement of :func:`markov_keys`."""
    import sb3_traces  # noqa: F401  (registers the envs in a fresh worker)
    settings, seed = key["settings"], key["seed"]
    if key["domain"] == "NonMarkov-v0":
        return {"nonmarkov_problem": nonmarkov_problem_dependence(settings["trials"], seed)}
    if settings["behaviour"] == "random":
        policy = random_policy
    else:
        params = tuple(sorted(settings["env"].get("params", {}).items()))
        q = gait_values(settings["gamma"], settings["model_steps"], MODEL_SEED, params)
        policy = boltzmann_policy(q, settings["temperature"])
    trajectory = roll_out(policy, settings["steps"], 500 + seed, env_kwargs=settings["env"])
    return hexapod_dependence(trajectory, settings["gamma"], seed)
