"""The sweep behind the Q-table learners' default exploration: ``relative_temperature`` and gamma.

Every learner starts from its class defaults (``temperature="auto"``, ``q_init="optimistic"``) with
``relative_temperature`` and ``gamma`` set by the grid, learns each shipped task with a bar for its
recommended run (the 162-box cart-pole ``NoisyCartPoleBoxes-v0``, no noise, 200,000 steps; the
non-Markov problem ``NonMarkov-v0``, 20,000; the hexapod ``Hexapod-v0``, 20,000), and its greedy
policy is scored as ``benchmarks.defaults`` scores the defaults (one function): steps balanced (a
success at 1,000 or more), the greedy policy's exact payoff (a success at the optimum, 1.0), or
greedy forward mickeys as a fraction of the hand-crafted gait's from the same start (a success at
0.8 or more). The hexapod runs also record the reward per step during learning.

Two rules, applied to every learner alike:

- a continuing task (the hexapod: the learner walks while it learns) declares its own level: the
  largest ratio at which every learner's on-line reward per step stays within 5 % of its best over
  the grid (:func:`declared_level`; the env's ``metadata["relative_temperature"]``);
- each learner's own default ``relative_temperature`` is, over the tasks it suits that declare no
  level (each at the discount it declares), the grid value whose worst task does best, then the
  one with the most successes, then the larger (more exploration) (:func:`pick`). P-Trace suits episodic tasks only (it
  drops a truncated episode's returns).

The tuning seeds (100-119) are disjoint from the seeds the defaults are reported on (0-9), and the
grid is wide enough that no choice sits on its edge (the report checks both). The table of every
cell is the report; ``docs/algorithms.md`` discusses it.

Writes ``results.jsonl`` and ``report.md``. Two files hold the earlier, smaller sweep (seeds 0-4,
the hexapod scored from one fixed start against a constant gait figure, 6 ratios, two tasks), kept
for the start's sensitivity: ``results_five_seed_sweep.jsonl`` (the current start) and
``results_first_start_rule.jsonl`` (the hexapod runs under the first optimistic start,
``FIRST_RULE``, made by the version that had it)::

    python -m benchmarks.defaults.exploration --scale quick
    python -m benchmarks.defaults.exploration --scale paper
"""

from __future__ import annotations

import functools
import sys
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common.experiment_cli import SweepOptions, experiment_main
from benchmarks.common.markdown import markdown_table
from benchmarks.defaults.reach import score as greedy_score
from sb3_traces.sweep import ResultsFile, make_grid, run_id

TASKS = {
    "NoisyCartPoleBoxes-v0": {"steps": 200_000, "success": 1_000, "discount": 0.99},
    "NonMarkov-v0": {"steps": 20_000, "success": 1.0, "discount": 0.99},
    "Hexapod-v0": {"steps": 20_000, "success": 0.8, "discount": 0.9, "continuing": True},
}
#: learner -> the tasks it suits, and any setting it needs beyond the grid
LEARNERS: dict[str, dict[str, Any]] = {
    "ctrace": {"tasks": tuple(TASKS)},
    "qtrace": {"tasks": tuple(TASKS)},
    "ptrace": {"tasks": ("NoisyCartPoleBoxes-v0", "NonMarkov-v0")},
    "qlearning": {"tasks": tuple(TASKS)},
    # the ratio grid ran SARSA(lambda) and Q(lambda) at 0.1, the others at SWEEP_LEARNING_RATE
    "sarsa_lambda": {"tasks": tuple(TASKS), "hyper": {"learning_rate": 0.1}},
    "q_lambda": {"tasks": tuple(TASKS), "hyper": {"learning_rate": 0.1}},
}
RATIOS = (0.002, 0.005, 0.01, 0.02, 0.03, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0)
#: a continuing task's declared level: the largest ratio at which every learner's on-line reward per
#: step is at least this share of its best over the grid
ONLINE_SHARE = 0.95
#: disjoint from the seeds the defaults are reported on (``benchmarks.defaults``: 0-9)
TUNING_SEEDS = range(100, 120)
Q_INIT_VARIANTS = (310.0, 620.0)
#: the learning rates of the learning-rate block (each learner at the ratio it takes on each task)
LEARNING_RATES = (0.05, 0.1, 0.2, 0.5)
#: the learning rate of every run whose settings name none: the one the ratio grid was run at
SWEEP_LEARNING_RATE = 0.5
#: the first optimistic start, replaced because it held ~3 times a walking policy's value on the
#: hexapod; its hexapod runs (made by the version that had it) are kept as the start's sensitivity
FIRST_RULE = "every untried entry at max(0, r_max) / (1 - gamma), r_max the largest single reward: about 2,000"
FIRST_RULE_RESULTS = "results_first_start_rule.jsonl"
#: the earlier sweep under the current start (seeds 0-4, 6 ratios, the hexapod scored from one fixed
#: start against a constant 7,412): the first rule's runs are compared with it, protocol for protocol
FIVE_SEED_RESULTS = "results_five_seed_sweep.jsonl"
EARLIER_PROTOCOL = ("the earlier sweep's protocol: seeds 0-4, the greedy walk scored from one fixed start "
                    "against a constant 7,412")
#: each scale is a list of blocks; "declared" = each task at the discount it declares. The paper
#: scale: every learner at the declared discounts (the rule's data), and the two learners the
#: paper compares on the hexapod at three discounts (the sensitivity behind the declared ones)
SCALES = {
    "quick": [{"ratios": (0.05, 0.1), "gammas": "declared", "seeds": TUNING_SEEDS[:1], "learners": ("ctrace", "qlearning"),
               "steps_fraction": 0.1}],
    "paper": [{"ratios": RATIOS, "gammas": "declared", "seeds": TUNING_SEEDS, "learners": tuple(LEARNERS),
               "steps_fraction": 1.0},
              {"ratios": (0.05, 0.1, 0.2), "gammas": (0.9, 0.95, 0.99), "seeds": TUNING_SEEDS[:10],
               "learners": ("ctrace", "qlearning"), "steps_fraction": 1.0},
              # the start's sensitivity on the hexapod: fixed starts at 0.5 and 1 times the gait's
              # discounted reward (62 / (1 - 0.9)), at each learner's default ratio
              {"ratios": "default", "gammas": "declared", "seeds": TUNING_SEEDS, "learners": ("ctrace", "qlearning"),
               "tasks": ("Hexapod-v0",), "q_inits": Q_INIT_VARIANTS, "steps_fraction": 1.0},
              # the learning rate, each learner at the ratio it takes on each task
              {"ratios": "default", "gammas": "declared", "seeds": TUNING_SEEDS, "learners": tuple(LEARNERS),
               "learning_rates": LEARNING_RATES, "steps_fraction": 1.0}],
}


def run_cell(key: dict[str, Any]) -> dict[str, Any]:
    import sb3_traces  # noqa: F401  (registers the envs in a fresh worker)
    from sb3_traces.registry import ALGOS

    s = key["settings"]
    hyper = {"learning_rate": SWEEP_LEARNING_RATE, **s["hyper"]}
    model = ALGOS[key["algorithm"]](key["domain"], seed=key["seed"], gamma=s["gamma"],
                                    relative_temperature=s["relative_temperature"], **hyper)
    model.learn(s["steps"])
    rewards, lengths = (model.get_env().env_method(method)[0] for method in ("get_episode_rewards", "get_episode_lengths"))
    return {"score": greedy_score(key["domain"], model, key["seed"]), "final_temperature": float(model.policy.temperature),
            "optimistic_start": float(model.initial_value) if model.q_init == "optimistic" else None,
            "online_reward_per_step": float(sum(rewards) / sum(lengths)) if lengths else None}


def keys(blocks: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Every block's runs, once each (blocks may overlap)."""
    grid = {}
    for block in blocks:
        for key in block_keys(block):
            grid[run_id(key)] = key
    return list(grid.values())


@functools.cache
def default_ratio(name: str, task: str) -> float:
    """The ratio ``name`` takes on ``task`` with nothing passed: the task's declared one, else its own."""
    import gymnasium as gym

    from sb3_traces.common.task_declarations import declared_relative_temperature
    from sb3_traces.registry import ALGOS

    return declared_relative_temperature(gym.make(task), ALGOS[name].default_relative_temperature)


def block_keys(config: dict[str, Any]) -> list[dict[str, Any]]:
    grid = []
    for name in config["learners"]:
        base = LEARNERS[name].get("hyper", {})
        hypers = ([{**base, "q_init": q} for q in config["q_inits"]] if "q_inits" in config else
                  [{**base, "learning_rate": rate} for rate in config["learning_rates"]] if "learning_rates" in config
                  else [base])
        for task in config.get("tasks", LEARNERS[name]["tasks"]):
            ratios = (default_ratio(name, task),) if config["ratios"] == "default" else config["ratios"]
            gammas = (TASKS[task]["discount"],) if config["gammas"] == "declared" else config["gammas"]
            cells = [{"relative_temperature": r, "gamma": g, "hyper": hyper,
                      "steps": int(TASKS[task]["steps"] * config["steps_fraction"])}
                     for r in ratios for g in gammas for hyper in hypers]
            grid += make_grid([name], [task], config["seeds"], cells)
    return grid


def cell(records: list[dict[str, Any]], name: str, task: str, ratio: float, gamma: float,
         hyper: dict[str, Any] | None = None) -> list[dict[str, Any]]:
    """The cell's runs; ``hyper`` None: the learner's own settings (no q_init or learning-rate variant)."""
    hyper = LEARNERS[name].get("hyper", {}) if hyper is None else hyper
    return [r for r in records if r["key"]["algorithm"] == name and r["key"]["domain"] == task
            and r["key"]["settings"]["relative_temperature"] == ratio and r["key"]["settings"]["gamma"] == gamma
            and r["key"]["settings"]["hyper"] == hyper]


def scores(records: list[dict[str, Any]], name: str, task: str, ratio: float, gamma: float,
           hyper: dict[str, Any] | None = None) -> list[float]:
    """The cell's scores (:func:`cell`)."""
    return [r["result"]["score"] for r in cell(records, name, task, ratio, gamma, hyper)]


def successes(records: list[dict[str, Any]], name: str, task: str, ratio: float, gamma: float,
              hyper: dict[str, Any] | None = None) -> tuple[int, int]:
    cell = scores(records, name, task, ratio, gamma, hyper)
    return sum(score >= TASKS[task]["success"] for score in cell), len(cell)


def rule_tasks(name: str) -> list[str]:
    """The tasks the learner's own default is chosen on: those it suits that declare no level
    (a continuing task declares its own, :func:`declared_level`)."""
    return [t for t in LEARNERS[name]["tasks"] if not TASKS[t].get("continuing")]


def pick(per_task: np.ndarray, ratios: list[float]) -> int:
    """The rule's pick from ``per_task[task, ratio]`` success rates: the ratio whose worst task does
    best (a default should give no task up), then the most successes over the tasks, then the
    larger ratio (more exploration)."""
    return max(range(len(ratios)), key=lambda i: (per_task[:, i].min(), per_task[:, i].sum(), ratios[i]))


def summed(per_task: np.ndarray, ratios: list[float]) -> int:
    """For comparison with :func:`pick`: the ratio with the most successes summed over the tasks
    (ties: the larger), a rule that may give a task up."""
    return max(range(len(ratios)), key=lambda i: (per_task[:, i].sum(), ratios[i]))


def chosen_ratios(records: list[dict[str, Any]], over=rule_tasks, rule=pick) -> dict[str, tuple[float, int]]:
    """``rule`` (:func:`pick`) per learner over the tasks ``over(name)`` (:func:`rule_tasks`) at
    their declared discounts: ``{name: (ratio, successes there summed over the tasks)}``."""
    chosen = {}
    ratios = sorted({r["key"]["settings"]["relative_temperature"] for r in records})
    for name in dict.fromkeys(r["key"]["algorithm"] for r in records):
        tasks = [t for t in over(name) if any(r["key"]["domain"] == t for r in records)]
        cells = [[successes(records, name, t, ratio, TASKS[t]["discount"]) for ratio in ratios] for t in tasks]
        rates = np.array([[k / n if n else 0.0 for k, n in row] for row in cells])
        best = rule(rates, ratios)
        chosen[name] = (ratios[best], sum(row[best][0] for row in cells))
    return chosen


def choice_shares(records: list[dict[str, Any]], resamples: int = 1_000, seed: int = 0) -> dict[str, dict[float, float]]:
    """How stable the rule's choice is: per learner, the share of bootstrap resamples of the tuning
    seeds in which the rule (:func:`pick` over :func:`rule_tasks`) picks each ratio. A resample
    draws seeds with replacement, the same seeds for every ratio and task (a seed's runs share its
    draws)."""
    rng = np.random.default_rng(seed)
    ratios = sorted({r["key"]["settings"]["relative_temperature"] for r in records})
    shares = {}
    for name in dict.fromkeys(r["key"]["algorithm"] for r in records):
        success = {(task, ratio, r["key"]["seed"]): r["result"]["score"] >= TASKS[task]["success"]
                   for task in rule_tasks(name) for ratio in ratios
                   for r in cell(records, name, task, ratio, TASKS[task]["discount"])}  # at the declared discounts
        tasks = sorted({t for t, _, _ in success})
        seeds = sorted({seed for _, _, seed in success})
        table = np.array([[[success.get((t, ratio, seed), False) for ratio in ratios] for t in tasks] for seed in seeds])
        counts = np.zeros(len(ratios))
        for _ in range(resamples):
            counts[pick(table[rng.integers(0, len(seeds), len(seeds))].sum(axis=0), ratios)] += 1
        shares[name] = {ratio: float(c / resamples) for ratio, c in zip(ratios, counts)}
    return shares


def learning_rate_cells(records: list[dict[str, Any]], name: str) -> dict[str, list[tuple[int, int]]]:
    """Per task the learner suits: runs at the bar / runs at each of :data:`LEARNING_RATES`, at the
    ratio the learner takes on that task (its own, or the level the task declares)."""
    return {task: [successes(records, name, task, default_ratio(name, task), TASKS[task]["discount"],
                             {**LEARNERS[name].get("hyper", {}), "learning_rate": rate}) for rate in LEARNING_RATES]
            for task in LEARNERS[name]["tasks"]}


def current_learning_rate(name: str) -> float:
    """The learner's rate before the learning-rate rule: the one the ratio grid ran it at."""
    return float(LEARNERS[name].get("hyper", {}).get("learning_rate", SWEEP_LEARNING_RATE))


def clearly_better(k1: int, n1: int, k2: int, n2: int) -> bool:
    """Whether ``k1 / n1`` beats ``k2 / n2`` by a two-sided two-proportion z-test at 5 % (pooled)."""
    if not (n1 and n2):
        return False
    pooled = (k1 + k2) / (n1 + n2)
    spread = (pooled * (1 - pooled) * (1 / n1 + 1 / n2)) ** 0.5
    return spread > 0 and (k1 / n1 - k2 / n2) / spread > 1.96


def learning_rate_choice(records: list[dict[str, Any]], name: str) -> tuple[float, float, int] | None:
    """``(the rule's pick, the rate the learner takes, its successes there summed over the tasks)``
    (None before the block has run): the same
    rule (:func:`pick`) for the learning rate, over every task the learner suits (no task declares
    one), each at the ratio the learner takes there; the learner keeps its current rate
    (:func:`current_learning_rate`: the paper's 0.5, SARSA(lambda) and Q(lambda) 0.1) unless the
    pick's worst task is :func:`clearly_better` than the current rate's."""
    cells = {task: row for task, row in learning_rate_cells(records, name).items() if any(n for _, n in row)}
    if not cells:
        return None
    rates = np.array([[k / n if n else 0.0 for k, n in row] for row in cells.values()])
    best = pick(rates, list(LEARNING_RATES))
    current = LEARNING_RATES.index(current_learning_rate(name))

    def worst(i: int) -> tuple[int, int]:
        return min((row[i] for row in cells.values()), key=lambda kn: kn[0] / kn[1] if kn[1] else 0.0)

    kept = best if clearly_better(*worst(best), *worst(current)) else current
    return LEARNING_RATES[best], LEARNING_RATES[kept], sum(row[kept][0] for row in cells.values())


def chosen_learning_rates(records: list[dict[str, Any]]) -> dict[str, tuple[float, int]]:
    """Per learner, ``(the rate it takes, its successes there summed over its tasks)``
    (:func:`learning_rate_choice`)."""
    choices = {name: learning_rate_choice(records, name) for name in dict.fromkeys(r["key"]["algorithm"] for r in records)}
    return {name: choice[1:] for name, choice in choices.items() if choice is not None}


def online_shares(records: list[dict[str, Any]], task: str) -> dict[str, dict[float, float]]:
    """Per learner and ratio, the mean on-line reward per step over the runs (the task's declared
    discount, the learner's own settings) as a share of the learner's best over the ratios."""
    ratios = sorted({r["key"]["settings"]["relative_temperature"] for r in records})
    means: dict[str, dict[float, float]] = {}
    for name in dict.fromkeys(r["key"]["algorithm"] for r in records):
        cells = {ratio: [r["result"]["online_reward_per_step"] for r in cell(records, name, task, ratio, TASKS[task]["discount"])]
                 for ratio in ratios}
        if any(cells.values()):
            means[name] = {ratio: float(np.mean(v)) for ratio, v in cells.items() if v}
    return {name: {ratio: m / max(by.values()) for ratio, m in by.items()} for name, by in means.items()}


def declared_level(records: list[dict[str, Any]], task: str) -> float:
    """A continuing task's level (the learner performs while it learns): the largest ratio at which
    every learner's on-line reward per step is at least :data:`ONLINE_SHARE` of its best."""
    shares = online_shares(records, task)
    ratios = sorted(set.intersection(*(set(by) for by in shares.values())))
    kept = [r for r in ratios if all(by[r] >= ONLINE_SHARE for by in shares.values())]
    if not kept:
        raise ValueError(f"{task}: no ratio keeps every learner at {ONLINE_SHARE:.0%} of its best on-line reward")
    return max(kept)


def on_the_edge(chosen: dict[str, tuple[float, int]], ratios: list[float]) -> list[str]:
    """The learners whose choice is the grid's smallest or largest ratio (the grid then does not
    show that the choice is a maximum)."""
    return [name for name, (ratio, _) in chosen.items() if ratio in (min(ratios), max(ratios))]


def success_rows(records: list[dict[str, Any]], ratios: list[float]) -> list[list[str]]:
    """Per learner, task and discount: runs at the bar / runs, at each ratio."""
    rows = []
    for name in dict.fromkeys(r["key"]["algorithm"] for r in records):
        for task in LEARNERS[name]["tasks"]:
            for gamma in sorted({r["key"]["settings"]["gamma"] for r in records if r["key"]["domain"] == task}):
                counts = [successes(records, name, task, ratio, gamma) for ratio in ratios]
                if not any(n for _, n in counts):
                    continue
                declared = " (declared)" if gamma == TASKS[task]["discount"] else ""
                rows.append([name, task, f"{gamma}{declared}", *[f"{k}/{n}" if n else "-" for k, n in counts]])
    return rows


def learning_rate_lines(records: list[dict[str, Any]]) -> list[str]:
    """The report's section on the learning rate (empty before its block has run)."""
    choices = {name: learning_rate_choice(records, name) for name in dict.fromkeys(r["key"]["algorithm"] for r in records)}
    choices = {name: choice for name, choice in choices.items() if choice is not None}
    if not choices:
        return []
    rows = [[name, task, f"{default_ratio(name, task):g}", *[f"{k}/{n}" if n else "-" for k, n in row],
             *([f"{current_learning_rate(name):g}", f"{choices[name][0]:g}", f"**{choices[name][1]:g}**"] if i == 0
               else ["", "", ""])]
            for name in choices for i, (task, row) in enumerate(learning_rate_cells(records, name).items())]
    return ["## The learning rate", "",
            "Each learner at the ratio it takes on each task (its own default, or the level the task declares), at "
            "each learning rate; the same rule as for the ratio (the rate whose worst task does best, then the most "
            "successes, then the larger rate), over every task the learner suits (no task declares a rate); a "
            "learner keeps its current rate unless the pick's worst task beats the current rate's by a two-sided "
            "two-proportion test at 5 %. One step of coordinate search: the ratio grid above ran at the current "
            f"rates, {SWEEP_LEARNING_RATE:g} (SARSA(lambda) and Q(lambda): 0.1).", "",
            markdown_table(["learner", "task", "ratio", *[f"rate {r:g}" for r in LEARNING_RATES], "current",
                            "the rule's pick", "default"], rows), ""]


def start_rows(records: list[dict[str, Any]], five_seed: list[dict[str, Any]],
               first_rule: list[dict[str, Any]]) -> list[list[str]]:
    """The start's sensitivity on the hexapod, per learner the paper compares there: the optimistic
    start against fixed ones (this sweep, the ratio the learner takes there), and against the first rule
    (the earlier sweep's protocol, at the ratio that sweep chose)."""
    task = "Hexapod-v0"
    gamma = TASKS[task]["discount"]
    earlier = chosen_ratios(five_seed) if five_seed else {}
    rows = []
    for name in ("ctrace", "qlearning"):
        base = LEARNERS[name].get("hyper", {})
        ratio = default_ratio(name, task)
        starts = [("'optimistic' (the default)", None, records, ratio),
                  *[(f"{q:g}", {**base, "q_init": q}, records, ratio) for q in Q_INIT_VARIANTS]]
        if name in earlier:
            starts += [("'optimistic', earlier protocol", None, five_seed, earlier[name][0]),
                       ("the first rule, earlier protocol", None, first_rule, earlier[name][0])]
        for label, hyper, source, ratio in starts:
            cell = scores(source, name, task, ratio, gamma, hyper)
            if cell:
                k, n = successes(source, name, task, ratio, gamma, hyper)
                rows.append([name, label, f"{ratio:g}", f"{k}/{n}",
                             f"{np.median(cell):.2f} [{min(cell):.2f}-{max(cell):.2f}]"])
    return rows


def write_report(records: list[dict[str, Any]], scale: str, out: Path,
                 five_seed: list[dict[str, Any]] | None = None,
                 first_rule: list[dict[str, Any]] | None = None) -> str:
    """The report; ``five_seed`` and ``first_rule``: the earlier sweep's runs under the current and
    the first optimistic start (``FIRST_RULE``), kept as the start's sensitivity."""
    ratios = sorted({r["key"]["settings"]["relative_temperature"] for r in records})
    seeds = sorted({r["key"]["seed"] for r in records})
    rows = success_rows(records, ratios)
    chosen = chosen_ratios(records)
    shares = choice_shares(records)
    edge = on_the_edge(chosen, ratios)
    sensitivity = start_rows(records, five_seed or [], first_rule or [])
    continuing = [t for t in TASKS if TASKS[t].get("continuing") and any(r["key"]["domain"] == t for r in records)]
    level_lines = []
    for task in continuing:
        level = declared_level(records, task)
        shares_online = online_shares(records, task)
        on_line = [[name, *[f"{by[r]:.0%}" if r in by else "-" for r in ratios]] for name, by in shares_online.items()]
        at_level = [[name, "{}/{}".format(*successes(records, name, task, level, TASKS[task]["discount"]))]
                    for name in shares_online]
        level_lines += [
            f"## The level `{task}` declares", "",
            "A continuing task: the learner walks while it learns. Each learner's mean on-line reward per step over "
            "its 20,000 steps at each ratio, as a share of its best over the grid (the declared discount):", "",
            markdown_table(["learner", *[f"ratio {r:g}" for r in ratios]], on_line), "",
            f"The rule: the largest ratio at which every learner keeps at least {ONLINE_SHARE:.0%} of its best: "
            f"**{level:g}**{' (on the edge of the grid)' if level == max(ratios) else ''}. There, greedy runs at the bar:", "",
            markdown_table(["learner", "runs >= 0.8"], at_level), ""]
    both = chosen_ratios(records, over=lambda name: LEARNERS[name]["tasks"])
    sums = chosen_ratios(records, rule=summed)
    first_ratios = sorted({r["key"]["settings"]["relative_temperature"] for r in first_rule or []})
    lines = [
        f"# The default exploration: relative temperature and discount ({scale} scale)",
        "",
        "Runs that reach the bar: the cart-pole's greedy policy balancing >= 1,000 steps after 200,000 steps; the "
        "non-Markov problem's greedy policy optimal (payoff 1.0) after 20,000 steps; the hexapod's greedy policy "
        "walking >= 0.8 of the hand-crafted gait (the same start, the same 2,000 steps) after 20,000 steps; scored "
        "as `benchmarks.defaults` scores the defaults. `q_init='optimistic'`, "
        "`temperature='auto'`; learning rate 0.5 (SARSA(lambda) and Q(lambda): 0.1) except in the learning-rate "
        "section. "
        f"Tuning seeds {seeds[0]}-{seeds[-1]} (disjoint from the seeds the defaults are reported on, 0-9); "
        "the discount cells off the declared one have the first 10 of them.",
        "",
        markdown_table(["learner", "task", "gamma", *[f"ratio {r:g}" for r in ratios]], rows),
        "",
        "Each learner's own default (what it takes where the env declares no level), over the tasks it suits that "
        "declare none (the cart-pole, the non-Markov problem) at their declared discounts: the ratio whose worst task "
        "does best, then the most successes, then the larger ratio; how often the rule makes each choice over 1,000 "
        "bootstrap resamples of the tuning seeds; and, for comparison, the most successes summed over the same tasks, "
        "and the same rule over every task (no declared level):",
        "",
        markdown_table(["learner", "default relative_temperature", "successes", "the rule's choice in resamples",
                        "most successes summed", "over every task"],
                       [[n, f"{ratio:g}", total,
                         ", ".join(f"{r:g}: {share:.0%}" for r, share in shares[n].items() if share >= 0.005),
                         f"{sums[n][0]:g} ({sums[n][1]})", f"{both[n][0]:g} ({both[n][1]})"]
                        for n, (ratio, total) in chosen.items()]),
        "",
        ("No choice is on the grid's edge." if not edge else
         f"**On the grid's edge** (widen the grid): {', '.join(edge)}."),
        "",
        *level_lines,
        *learning_rate_lines(records),
        *(["## The start's sensitivity on the hexapod", "",
           "The optimistic start (the largest discounted run of rewards seen, about 700-800 here after 20,000 steps) "
           "against fixed starts at 0.5 and 1 times the gait's discounted reward (62 / (1 - 0.9) = 620), at the "
           f"ratio the learner takes on the hexapod (the declared level); and against the first rule ({FIRST_RULE}) under {EARLIER_PROTOCOL}, at the "
           "ratio that sweep chose. Greedy / gait: median [range] over the runs.", "",
           markdown_table(["learner", "q_init", "ratio", "runs >= 0.8", "greedy / gait"], sensitivity), ""]
          if sensitivity else []),
        *([f"Every hexapod cell under the first rule, {EARLIER_PROTOCOL}:", "",
           markdown_table(["learner", "task", "gamma", *[f"ratio {r:g}" for r in first_ratios]],
                          success_rows(first_rule, first_ratios)), ""] if first_rule else []),
        f"Command: `python -m benchmarks.defaults.exploration --scale {scale}`; raw results: `results.jsonl`.",
        "",
    ]
    text = "\n".join(lines)
    (out / "report.md").write_text(text)
    return text


def run(scale: str, out: Path, options: SweepOptions) -> list[dict[str, Any]]:
    out.mkdir(parents=True, exist_ok=True)
    records = options.run(run_cell, keys(SCALES[scale]), out / "results.jsonl", "default-exploration runs")
    earlier = [ResultsFile(out / name).read() if (out / name).exists() else [] for name in (FIVE_SEED_RESULTS, FIRST_RULE_RESULTS)]
    write_report(records, scale, out, *earlier)
    return records


def main(argv: list[str] | None = None) -> None:
    experiment_main("defaults.exploration", run, argv, folder="default_exploration")


if __name__ == "__main__":
    main(sys.argv[1:])
