"""What the deep C-Trace benchmark runs: domains, learners, their settings and budgets, the grid of each scale.

Every learner of a domain has the same network, optimiser, replay buffer, exploration and step
budget; only the regression target differs:

- ``DQN``: the 1-step target; ``DQN n=k``: SB3's own ``n_steps=k`` returns (its
  ``NStepReplayBuffer``: ``k`` rewards, whatever the actions were, then a bootstrap);
- ``CTraceDQN``: C-Trace's corrected truncated return (cut before a non-policy action);
- ``PTraceDQN``: pure returns only (a sample counts if its segment ends with a termination).

Settings: ``tuned`` is the domain's own entry of rl-zoo3's DQN table (``RL_ZOO_DQN``, copied from
rl-zoo3's ``dqn.yml`` and compared with the installed file by a test), run length included. The
domains of this package keep the settings they were first run with: ``zoo`` (rl-zoo3's CartPole-v1
entry, on every domain) and ``sb3`` (SB3's DQN defaults with the budget rule of
``benchmarks/common/deep_baselines.py``).
"""

from __future__ import annotations

from typing import Any, NamedTuple

from benchmarks.common.deep_baselines import deep_hyperparameters
from sb3_traces.ctrace_dqn.zoo_settings import RL_ZOO_DQN, RL_ZOO_DQN_CARTPOLE
from sb3_traces.sweep import make_grid

CARTPOLE, ACROBOT, LUNARLANDER, MOUNTAINCAR = "CartPole-v1", "Acrobot-v1", "LunarLander-v3", "MountainCar-v0"
NOISY_CARTPOLE, NONMARKOV, HEXAPOD = "NoisyCartPole-v0", "NonMarkov-v0", "HexapodContinuous-v0"
#: the standard suite, in the order of priority (the grid runs them in this order)
SUITE = (CARTPOLE, ACROBOT, LUNARLANDER, MOUNTAINCAR)
EPISODE_STEPS = 500  # CartPole-v1's time limit, for the noisy pole-and-cart too
EVAL_EPISODES = 20
CURVE_BINS = 20  # points of an episodic domain's learning curve
NOISE_LEVELS = (0.0, 0.04, 0.08)
NOISE_MODELS = ("proportional", "normalised")

#: a learner: (algorithm, settings label, extra constructor keywords)
Learner = tuple[str, str, dict[str, Any]]

DQN, CTRACE, PTRACE = ("dqn", "tuned", {}), ("ctrace_dqn", "tuned", {}), ("ptrace_dqn", "tuned", {})


def dqn_n(n: int) -> Learner:
    """DQN regressing on SB3's ``n``-step returns (``DQN(n_steps=n)``)."""
    return ("dqn", "tuned", {"n_steps": n})


#: SB3's n-step DQN at the two usual lengths
N_STEPS = (3, 10)


class MatchedN(NamedTuple):
    """The n of a domain's n-step DQN matched to CTraceDQN, and where it was measured."""

    n: int
    source: str


#: per domain, the n matched to CTraceDQN's mean sampled segment at the end of its runs there at
#: the same settings, fixed before the matched n-step runs (a test recomputes it from the records)
MATCHED_N: dict[str, MatchedN] = {
    CARTPOLE: MatchedN(39, "38.8 over the first protocol's CTraceDQN runs at the same settings, seeds 0-9"),
    MOUNTAINCAR: MatchedN(17, "17.15 over this suite's own CTraceDQN runs, seeds 0-4, made before any n = 17 run"),
    ACROBOT: MatchedN(12, "12.30 over this suite's own CTraceDQN runs, seeds 0-4, made before any n = 12 run"),
    LUNARLANDER: MatchedN(13, "12.78 over this suite's own CTraceDQN runs, seeds 0-4, made before any n = 13 run"),
}


def suite_learners(domain: str) -> list[Learner]:
    """Every learner of the comparison on ``domain`` (the matched n only where it was measured)."""
    n_steps = list(N_STEPS)
    if domain in MATCHED_N and MATCHED_N[domain].n not in n_steps:
        n_steps.append(MATCHED_N[domain].n)
    return [DQN, *map(dqn_n, n_steps), CTRACE, PTRACE]


#: the settings the package's own domains were first run with (kept, so their runs stand)
DQN_SB3, DQN_ZOO = ("dqn", "sb3", {}), ("dqn", "zoo", {})
CTRACE_SB3, CTRACE_ZOO = ("ctrace_dqn", "sb3", {}), ("ctrace_dqn", "zoo", {})
CTRACE_ZOO_JUDGED = ("ctrace_dqn", "zoo", {"cut_rule": "training"})
PTRACE_SB3, PTRACE_ZOO = ("ptrace_dqn", "sb3", {}), ("ptrace_dqn", "zoo", {})
MAIN = (DQN_SB3, CTRACE_SB3, DQN_ZOO, CTRACE_ZOO)

#: seeds of the paper scale's CartPole-v1, every learner of the comparison
PAPER_SEEDS = 10
#: seeds of the paper scale's MountainCar-v0, Acrobot-v1 and LunarLander-v3 (their tuned entries
#: make about 60,000, 100,000 and 100,000 gradient steps of batch 128 a run, against CartPole-v1's
#: 24,500 of batch 64)
PAPER_SEEDS_OTHER = 5
#: the paper scale's suite: every suite domain, every learner (DQN, n-step DQN at 3, 10 and
#: CTraceDQN's own mean segment length, CTraceDQN, PTraceDQN), seed by seed, in the order they ran
PAPER_SUITE: list[tuple[str, list[Learner], range]] = [
    (CARTPOLE, suite_learners(CARTPOLE), range(PAPER_SEEDS)),
    (MOUNTAINCAR, suite_learners(MOUNTAINCAR), range(PAPER_SEEDS_OTHER)),
    (ACROBOT, suite_learners(ACROBOT), range(PAPER_SEEDS_OTHER)),
    (LUNARLANDER, suite_learners(LUNARLANDER), range(PAPER_SEEDS_OTHER)),
]

#: the runs of the first protocol, kept as recorded (on an earlier library stack): CartPole-v1 at
#: SB3's defaults and at rl-zoo3's CartPole-v1 settings, the non-Markov problem, the noisy
#: pole-and-cart, the hexapod
OWN_DOMAINS: list[tuple[str, list[Learner], range]] = [
    (CARTPOLE, MAIN, range(10)),
    (CARTPOLE, [CTRACE_ZOO_JUDGED, PTRACE_ZOO], range(5)),
    (NONMARKOV, [*MAIN, PTRACE_SB3, PTRACE_ZOO], range(10)),
    (NOISY_CARTPOLE, MAIN, range(4)),
    (HEXAPOD, MAIN[:3], range(10)),
    (HEXAPOD, MAIN[3:], range(5)),
]

#: SB3's n-step DQN on the non-Markov problem, at both settings, on today's library stack: a trial
#: is two steps, so every n >= 2 regresses on the whole trial's return (the actual return, taken
#: through exploratory actions too) and n = 3 stands for all of them, CTraceDQN's mean segment
#: there (1.5) included
NONMARKOV_N_STEP: list[tuple[str, list[Learner], range]] = [
    (NONMARKOV, [("dqn", "zoo", {"n_steps": 3}), ("dqn", "sb3", {"n_steps": 3})], range(10)),
]

#: the first protocol's one run never made (its sweep stopped at its CPU budget): left out rather
#: than run on today's library stack beside its cell's earlier runs
FIRST_PROTOCOL_GAPS = [
    {"algorithm": "ctrace_dqn", "domain": NOISY_CARTPOLE, "seed": 3, "hyper": "zoo",
     "env": {"noise_model": "normalised", "noise_level": 0.08}},
]


def is_gap(key: dict[str, Any]) -> bool:
    """Whether ``key`` is one of :data:`FIRST_PROTOCOL_GAPS`."""
    return any(key["algorithm"] == gap["algorithm"] and key["domain"] == gap["domain"] and key["seed"] == gap["seed"]
               and key["settings"]["hyper"] == gap["hyper"] and key["settings"]["env"] == gap["env"]
               for gap in FIRST_PROTOCOL_GAPS)


#: per scale: per domain the steps (None: the tuned entry's run length), the grid, the noise levels
SCALES: dict[str, dict[str, Any]] = {
    "quick": {
        "steps": {CARTPOLE: 3_000, ACROBOT: 3_000, LUNARLANDER: 3_000, MOUNTAINCAR: 3_000, NOISY_CARTPOLE: 3_000,
                  NONMARKOV: 1_000, HEXAPOD: 2_000},
        "grid": [
            (CARTPOLE, [DQN, dqn_n(3), CTRACE, PTRACE, CTRACE_SB3], range(2)),
            (ACROBOT, [DQN, CTRACE], range(1)),
            (LUNARLANDER, [DQN, CTRACE], range(1)),
            (MOUNTAINCAR, [DQN, CTRACE], range(1)),
            (NONMARKOV, [DQN_ZOO, CTRACE_ZOO], range(2)),
            (HEXAPOD, [DQN_ZOO, CTRACE_ZOO], range(1)),
            (NOISY_CARTPOLE, [DQN_ZOO, CTRACE_ZOO], range(1)),
        ],
        "noise_levels": (0.0, 0.08),
    },
    "paper": {
        "steps": {NOISY_CARTPOLE: 50_000, NONMARKOV: 2 * 10_000, HEXAPOD: 20_000, CARTPOLE: None},
        "grid": [*PAPER_SUITE, *OWN_DOMAINS, *NONMARKOV_N_STEP],
        "noise_levels": NOISE_LEVELS,
    },
    "full": {  # the larger grid: every learner on every suite domain, 10 seeds
        "steps": {NOISY_CARTPOLE: 50_000, NONMARKOV: 2 * 10_000, HEXAPOD: 20_000,
                  **{domain: None for domain in SUITE}},
        "grid": [*((domain, suite_learners(domain), range(10)) for domain in SUITE), *OWN_DOMAINS, *NONMARKOV_N_STEP],
        "noise_levels": NOISE_LEVELS,
    },
}


def hyperparameters(label: str, domain: str, budget: int) -> dict[str, Any]:
    """The constructor keywords of settings ``label`` on ``domain`` for ``budget`` steps (module docstring)."""
    if label == "tuned":
        return {name: value for name, value in RL_ZOO_DQN[domain].items() if name != "n_timesteps"}
    if label == "sb3":
        return deep_hyperparameters("dqn", budget)
    if label == "zoo":
        return dict(RL_ZOO_DQN_CARTPOLE)
    raise ValueError(f"unknown settings {label!r}; choose 'tuned', 'zoo' or 'sb3'")


def budget(scale: str, domain: str) -> int:
    """Training steps of a run on ``domain`` at ``scale`` (None in the table: the tuned run length)."""
    steps = SCALES[scale]["steps"].get(domain)
    return RL_ZOO_DQN[domain]["n_timesteps"] if steps is None else steps


def noise_settings(levels: tuple[float, ...]) -> list[dict[str, Any]]:
    """Noise model and level of each noisy pole-and-cart cell; level 0 once (it is one env)."""
    cells = [{"noise_model": NOISE_MODELS[0], "noise_level": 0.0}] if 0.0 in levels else []
    return cells + [{"noise_model": m, "noise_level": level} for m in NOISE_MODELS for level in levels if level > 0.0]


def make_keys(scale: str) -> list[dict[str, Any]]:
    """The run keys of ``scale``, in the order they run: block by block of the grid, and within a
    block seed by seed (every learner and cell of seed 0, then of seed 1, ...)."""
    config = SCALES[scale]
    keys = []
    for domain, learners, seeds in config["grid"]:
        steps, block = budget(scale, domain), []
        cells = noise_settings(config["noise_levels"]) if domain == NOISY_CARTPOLE else [{}]
        for algorithm, label, extra in learners:
            kwargs = {**hyperparameters(label, domain, steps), **extra}
            settings = [{"steps": steps, "hyper": label, "kwargs": kwargs, "env": cell} for cell in cells]
            block += make_grid([algorithm], [domain], seeds, settings)
        keys += sorted(block, key=lambda key: key["seed"])  # seed by seed: a stop leaves every cell with runs
    return [key for key in keys if not is_gap(key)]

#: rl-zoo3's published DQN score per suite domain: (mean, std) of the greedy return of ONE trained
#: agent over about 150,000 evaluation steps, from the rl-baselines3-zoo repository's
#: ``benchmark.md`` (the installed package ships only the script that computes them; its
#: LunarLander row is LunarLander-v2, the version then current)
RL_ZOO_PUBLISHED: dict[str, tuple[float, float]] = {
    CARTPOLE: (500.000, 0.000),
    ACROBOT: (-76.639, 11.752),
    LUNARLANDER: (154.382, 79.241),
    MOUNTAINCAR: (-100.849, 9.925),
}
RL_ZOO_PUBLISHED_SOURCE = "rl-baselines3-zoo, benchmark.md (one run per env; LunarLander: v2)"
