"""The tables of the deep C-Trace report: each learner's measures with 95 % intervals, and every
comparison judged by the one verdict rule of the benchmarks (:mod:`benchmarks.common.verdicts`).

A comparison "A is ahead of B" on a measure rests on Welch's 95 % interval of ``mean(A) - mean(B)``
over seeds: **agrees** (A ahead) when the interval lies above 0, **disagrees** (A behind) when it
lies below, **not separable** when it holds 0, **cannot be judged** when the runs cannot decide
(fewer than 2 seeds a side, or every run of both scored the same, e.g. nothing learnt).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from benchmarks.common.markdown import markdown_table
from benchmarks.common.stats import format_ci
from benchmarks.common.verdicts import Verdict, difference_interval, judge, mean_interval
from benchmarks.deep_ctrace.protocol import CARTPOLE, HEXAPOD, NOISE_MODELS, NOISY_CARTPOLE, NONMARKOV

CLASS_NAMES = {"dqn": "DQN", "ctrace_dqn": "CTraceDQN", "ptrace_dqn": "PTraceDQN"}
HYPER_NAMES = {"sb3": "SB3 defaults", "zoo": "rl-zoo3 CartPole"}
#: the model the noiseless cell is filed under (level 0 is one env, run once)
NOISE_MODELS_AT_ZERO = NOISE_MODELS[0]
#: the measures of an episodic domain: record field -> column name
EPISODIC_MEASURES = {"greedy_mean": "greedy return (20 episodes)", "online_mean": "on-line return",
                     "auc": "area under the learning curve (per step)"}
MEASURE_NAMES = {
    CARTPOLE: ("greedy return (20 episodes)", "on-line return"),
    NOISY_CARTPOLE: ("greedy return (20 episodes)", "on-line return"),
    NONMARKOV: ("greedy policy's payoff", "payoff per trial, learning included"),
    HEXAPOD: ("greedy mickeys / 100 steps", "on-line mickeys / 100 steps"),
}


# --------------------------------------------------------------------------- grouping
def learner(key: dict[str, Any]) -> str:
    """A learner's label: its class and target (``DQN n=3``), with the settings where they are not
    the domain's own tuned ones, and the cut rule if it is not the default."""
    kwargs, hyper = key["settings"]["kwargs"], key["settings"]["hyper"]
    name = CLASS_NAMES[key["algorithm"]] + (f" n={kwargs['n_steps']}" if kwargs.get("n_steps", 1) > 1 else "")
    if hyper == "tuned":
        return name
    variant = ", cuts judged when training" if kwargs.get("cut_rule") == "training" else ""
    return f"{name} ({HYPER_NAMES[hyper]}{variant})"


def is_dqn(name: str) -> bool:
    """Whether the learner labelled ``name`` is a DQN (1-step or n-step) rather than a trace learner."""
    return name.startswith("DQN")


def cell(key: dict[str, Any]) -> tuple[str, float] | None:
    """The noisy pole-and-cart's (model, level); None elsewhere."""
    env = key["settings"]["env"]
    return (env["noise_model"], env["noise_level"]) if env else None


def grouped(records: list[dict[str, Any]], domain: str, tuned: bool | None = None) -> dict[tuple, list[dict[str, Any]]]:
    """Records of ``domain`` by (cell, learner), in the order the grid lists them; ``tuned``: only
    the runs at the domain's tuned settings (True) or only the others (False)."""
    groups: dict[tuple, list[dict[str, Any]]] = {}
    for record in records:
        key = record["key"]
        if key["domain"] == domain and (tuned is None or (key["settings"]["hyper"] == "tuned") == tuned):
            groups.setdefault((cell(key), learner(key)), []).append(record)
    return groups


def results_of(group: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [record["result"] for record in group]


def seeds_text(group: list[dict[str, Any]]) -> str:
    """The seeds of ``group``'s runs: ``"0-9"`` when consecutive, else the list."""
    seeds = sorted({record["key"]["seed"] for record in group})
    return f"{seeds[0]}-{seeds[-1]}" if seeds == list(range(seeds[0], seeds[-1] + 1)) and len(seeds) > 1 else ", ".join(map(str, seeds))


# --------------------------------------------------------------------------- the one rule, for "A ahead of B"
def ahead(a: list[float], b: list[float]) -> Verdict:
    """The verdict on "A is ahead of B" (``mean(a) > mean(b)``) by the one rule (module docstring)."""
    interval = difference_interval(a, b)
    if len(set(a) | set(b)) == 1:
        return judge(interval, above=0.0, cannot="every run of both scored the same")
    return judge(interval, above=0.0)


def comparison_text(a: list[float], b: list[float], digits: int) -> str:
    """``"+12.3 ± 4.5: agrees"``: Welch's difference, its half-width and the verdict on "A ahead"."""
    interval, verdict = difference_interval(a, b), ahead(a, b)
    if interval.undecided:
        return f"{interval.estimate:+.{digits}f}: {verdict}"
    half = (interval.high - interval.low) / 2
    return f"{interval.estimate:+.{digits}f} ± {half:.{digits}f}: {verdict.verdict}"


def mean_text(values: list[float], digits: int) -> str:
    return format_ci(values, digits) if len(values) else "-"


# --------------------------------------------------------------------------- the suite
def suite_table(groups: dict[tuple, list[dict[str, Any]]], digits: int) -> str:
    """Per learner: seeds, the three measures (mean ± 95 % half-width), segment, CPU and wall-clock."""
    rows = []
    for (_, name), group in groups.items():
        results = results_of(group)
        row = [name, len(results)]
        row += [mean_text([r[field] for r in results], digits) for field in EPISODIC_MEASURES]
        row += [f"{np.mean([r['segment_length'] for r in results]):.1f}" if "segment_length" in results[0] else "-",
                f"{np.mean([r['cpu_s'] for r in results]):.0f}", f"{np.mean([g['elapsed_s'] for g in group]):.0f}"]
        rows.append(row)
    header = ["learner", "seeds", *EPISODIC_MEASURES.values(), "mean segment at the end (steps)", "CPU s per run",
              "wall-clock s per run"]
    return markdown_table(header, rows)


def n_step_learners(groups: dict[tuple, list[dict[str, Any]]]) -> list[str]:
    return [name for _, name in groups if name.startswith("DQN n=")]


def best_n_step(groups: dict[tuple, list[dict[str, Any]]], field: str) -> str | None:
    """The n-step DQN with the highest mean ``field`` (chosen on the same runs: the comparison
    against it favours the baseline)."""
    names = n_step_learners(groups)
    if not names:
        return None
    return max(names, key=lambda name: np.mean([r[field] for r in results_of(groups[(None, name)])]))


def comparison_rows(groups: dict[tuple, list[dict[str, Any]]], subject: str, digits: int) -> list[list[Any]]:
    """``subject`` against DQN, each n-step DQN, and the best n-step DQN of each measure."""
    if (None, subject) not in groups:
        return []
    mine = results_of(groups[(None, subject)])
    rows = []
    for baseline in ["DQN", *n_step_learners(groups)]:
        if (None, baseline) not in groups:
            continue
        theirs = results_of(groups[(None, baseline)])
        rows.append([f"{subject} − {baseline}"] + [comparison_text([r[f] for r in mine], [r[f] for r in theirs], digits)
                                                    for f in EPISODIC_MEASURES])
    if len(n_step_learners(groups)) > 1:
        row = [f"{subject} − best n-step DQN of the measure"]
        for field in EPISODIC_MEASURES:
            best = best_n_step(groups, field)
            theirs = [r[field] for r in results_of(groups[(None, best)])]
            row.append(f"{comparison_text([r[field] for r in mine], theirs, digits)} ({best})")
        rows.append(row)
    return rows


def comparison_table(groups: dict[tuple, list[dict[str, Any]]], digits: int) -> str:
    header = ["difference (Welch 95 %): verdict on 'ahead'", *EPISODIC_MEASURES.values()]
    rows = [row for subject in ("CTraceDQN", "PTraceDQN") for row in comparison_rows(groups, subject, digits)]
    return markdown_table(header, rows) if rows else ""


def headline(groups: dict[tuple, list[dict[str, Any]]], field: str) -> dict[str, Any] | None:
    """CTraceDQN on ``field``, against DQN and against the best n-step DQN where they ran: the
    intervals and the verdicts on "CTraceDQN ahead"."""
    if (None, "CTraceDQN") not in groups:
        return None
    mine = [r[field] for r in results_of(groups[(None, "CTraceDQN")])]
    answer: dict[str, Any] = {"ctrace": mean_interval(mine), "best": best_n_step(groups, field)}
    for name, baseline in (("vs_dqn", "DQN"), ("vs_best", answer["best"])):
        if baseline is not None and (None, baseline) in groups:
            theirs = [r[field] for r in results_of(groups[(None, baseline)])]
            answer[name] = {"mean": mean_interval(theirs), "difference": difference_interval(mine, theirs),
                            "verdict": ahead(mine, theirs)}
    return answer


# --------------------------------------------------------------------------- the package's own domains
def measure_table(groups: dict[tuple, list[dict[str, Any]]], domain: str, digits: int) -> str:
    greedy_name, online_name = MEASURE_NAMES[domain]
    rows = []
    for (where, name), group in groups.items():
        results = results_of(group)
        row = [] if where is None else [where[0] if where[1] else "(none)", f"{100 * where[1]:g} %"]
        row += [name, len(results), mean_text([r["greedy_mean"] for r in results], digits),
                mean_text([r["online_mean"] for r in results], digits)]
        if domain in (CARTPOLE, NOISY_CARTPOLE):
            row.append(mean_text([r["online_last_10pct"] for r in results], digits))
            row.append(f"{sum(r['greedy_solved'] for r in results)}/{len(results[0]['greedy_returns']) * len(results)}")
        if domain == NONMARKOV:
            row.append(f"{sum(r['greedy_mean'] == 1.0 for r in results)}/{len(results)}")
        row += [f"{np.mean([r['segment_length'] for r in results]):.1f}" if "segment_length" in results[0] else "-",
                f"{np.mean([r['cpu_s'] for r in results]):.0f}"]
        rows.append(row)
    header = ([] if next(iter(groups))[0] is None else ["noise model", "level"]) + ["learner", "seeds", greedy_name, online_name]
    cartpole_columns = ["on-line, last 10 % of episodes", "greedy episodes at 500"]
    header += {CARTPOLE: cartpole_columns, NOISY_CARTPOLE: cartpole_columns,
               NONMARKOV: ["runs ending optimal"]}.get(domain, [])
    header += ["mean segment at the end (steps)", "CPU s per run"]
    return markdown_table(header, rows)


def settings_of(name: str) -> str:
    """``"SB3 defaults"`` of ``"CTraceDQN (SB3 defaults, cuts judged when training)"``."""
    return name[name.index("(") + 1:].split(",")[0].rstrip(")")


def dqn_baselines(groups: dict[tuple, list[dict[str, Any]]], where: tuple | None, settings: str) -> list[str]:
    """The DQN learners (1-step and n-step) that ran with ``settings`` in cell ``where``."""
    return [name for w, name in groups if w == where and is_dqn(name) and settings_of(name) == settings]


def differences(groups: dict[tuple, list[dict[str, Any]]], digits: int) -> list[list[Any]]:
    """Rows ``trace learner - DQN`` (and ``- DQN n=k`` where it ran) with the same settings, in the
    same cell: greedy and on-line."""
    rows = []
    for (where, name), group in groups.items():
        if is_dqn(name):
            continue
        for baseline in dqn_baselines(groups, where, settings_of(name)):
            row = [] if where is None else [where[0] if where[1] else "(none)", f"{100 * where[1]:g} %"]
            row.append(f"{name} − {baseline}")
            theirs = results_of(groups[(where, baseline)])
            for measure in ("greedy_mean", "online_mean"):
                row.append(comparison_text([r[measure] for r in results_of(group)], [r[measure] for r in theirs], digits))
            rows.append(row)
    return rows


def difference_table(groups: dict[tuple, list[dict[str, Any]]], domain: str, digits: int) -> str:
    greedy_name, online_name = MEASURE_NAMES[domain]
    header = ([] if next(iter(groups))[0] is None else ["noise model", "level"]) + [
        "difference (Welch 95 %): verdict on 'ahead'", greedy_name, online_name]
    rows = differences(groups, digits)
    return markdown_table(header, rows) if rows else ""


def pooled_noise_rows(records: list[dict[str, Any]], digits: int) -> list[list[Any]]:
    """Per settings, the trace learners against DQN over every noisy cell at once (level > 0),
    paired by cell and seed: the mean difference and, for each learner, the greedy return the
    noise cost it (level 0 minus the noisy cell, same seed); Student-t intervals over the pairs."""
    by_run = {(learner(r["key"]), cell(r["key"]), r["key"]["seed"]): r["result"] for r in records
              if r["key"]["domain"] == NOISY_CARTPOLE}
    rows = []
    for name in dict.fromkeys(n for n, _, _ in by_run):
        if is_dqn(name):
            continue
        baseline = f"DQN ({settings_of(name)})"
        pairs = [(where, seed) for n, where, seed in by_run if n == name and where[1] > 0
                 and (baseline, where, seed) in by_run
                 and all((who, (NOISE_MODELS_AT_ZERO, 0.0), seed) in by_run for who in (name, baseline))]
        if len(pairs) < 2:
            continue

        def values(who: str, measure: str) -> np.ndarray:
            return np.array([by_run[(who, where, seed)][measure] for where, seed in pairs])

        def lost(who: str) -> np.ndarray:
            zero = np.array([by_run[(who, (NOISE_MODELS_AT_ZERO, 0.0), seed)]["greedy_mean"] for _, seed in pairs])
            return zero - values(who, "greedy_mean")

        row = [f"{name} − {baseline}", len(pairs), seeds_text([{"key": {"seed": seed}} for _, seed in pairs])]
        for difference in (values(name, "greedy_mean") - values(baseline, "greedy_mean"),
                           values(name, "online_mean") - values(baseline, "online_mean"),
                           lost(baseline) - lost(name)):
            interval = mean_interval(difference)
            verdict = judge(interval, above=0.0)
            row.append(f"{interval.estimate:+.{digits}f} ± {(interval.high - interval.low) / 2:.{digits}f}: {verdict.verdict}")
        row += [format_ci(lost(baseline), digits), format_ci(lost(name), digits)]
        rows.append(row)
    return rows


def pooled_noise_table(records: list[dict[str, Any]], digits: int) -> str:
    header = ["paired difference over the noisy cells", "pairs (cell, seed)", "seeds", "greedy return", "on-line return",
              "noise costs DQN more than the trace learner", "lost to noise: DQN", "lost to noise: trace learner"]
    rows = pooled_noise_rows(records, digits)
    return markdown_table(header, rows) if rows else ""


def noise_cost_rows(records: list[dict[str, Any]], digits: int) -> list[list[Any]]:
    """Per learner at rl-zoo3's CartPole-v1 settings or SB3's defaults: the greedy return over every
    noiseless seed (the CartPole-v1 runs of the same protocol, the same env step for step as the
    noiseless cell) minus the greedy return over every noisy run (both models, 4 and 8 %), with
    the seed sets named."""
    rows = []
    noisy_by_learner: dict[str, list[dict[str, Any]]] = {}
    for record in records:
        where = cell(record["key"])
        if record["key"]["domain"] == NOISY_CARTPOLE and where[1] > 0:
            noisy_by_learner.setdefault(learner(record["key"]), []).append(record)
    noiseless: dict[str, list[dict[str, Any]]] = {}
    for record in records:
        key = record["key"]
        if key["domain"] == CARTPOLE and key["settings"]["hyper"] != "tuned":
            noiseless.setdefault(learner(key), []).append(record)
    for name, noisy in noisy_by_learner.items():
        if name not in noiseless:
            continue
        clean = [r["result"]["greedy_mean"] for r in noiseless[name]]
        dirty = [r["result"]["greedy_mean"] for r in noisy]
        interval = difference_interval(clean, dirty)
        rows.append([name, f"{format_ci(clean, digits)} (seeds {seeds_text(noiseless[name])})",
                     f"{format_ci(dirty, digits)} ({len(noisy)} runs: {len({cell(r['key']) for r in noisy})} cells, "
                     f"seeds {seeds_text(noisy)})",
                     f"{interval.estimate:.{digits}f} ± {(interval.high - interval.low) / 2:.{digits}f}"
                     if not interval.undecided else f"{interval.estimate:.{digits}f}"])
    return rows


def noise_cost_table(records: list[dict[str, Any]], digits: int) -> str:
    header = ["learner", "greedy return without noise", "greedy return with noise", "lost to noise (Welch 95 %)"]
    rows = noise_cost_rows(records, digits)
    return markdown_table(header, rows) if rows else ""
