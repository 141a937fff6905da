"""The physics hexapod's analysis: references, each run's measures, the paper's claims per cell.

The same measures and thresholds as ``Hexapod-v0``'s experiment (``hexapod_criteria``: a run is
comparable to the gait once its greedy policy walks 90 % of the deterministic gait and its
on-line performance holds 90 % of the gait under the same exploration), each claim judged by the
one verdict rule (``benchmarks.common.verdicts.judge``) on its 95 % interval:

Each learner runs at its own rule cell; the claims compare the two:

1. **C-Trace learns faster than 1-step QL**: on-line forward mickeys per 100 steps over the
   first 10,000 steps (the whole run where it is shorter), C-Trace - QL above 0 (Welch interval).
2. **C-Trace is comparable to the gait in about 5,000 steps**: the share of C-Trace runs
   comparable by step 7,500 (5,000 + 50 %) above one half (Student-t interval of the 0/1 share).
3. **1-step QL is much less successful**: on-line over the whole run, C-Trace - QL above 10 % of
   the deterministic gait.
"""

from __future__ import annotations

from collections import defaultdict
from typing import Any

import numpy as np

from benchmarks.common.verdicts import AGREES, Verdict, difference_interval, judge, mean_interval
from benchmarks.hexapod.analysis import ABOUT_5000, FIRST_HOUR_STEPS, LEARNERS, MUCH
from benchmarks.hexapod.criteria import COMPARABLE_SHARE, comparable_step, first_greedy_step, first_held_step
from benchmarks.hexapod.rollouts import WINDOW
from benchmarks.hexapod.rule import setting_of


def reference_levels(references: list[dict[str, Any]]) -> dict[str, Any]:
    """Mean on-line forward mickeys per 100 steps of each reference (``gait_boltzmann`` per (T, gamma))."""
    plain: dict[str, list[float]] = defaultdict(list)
    matched: dict[tuple[float, float], list[float]] = defaultdict(list)
    for record in references:
        name, settings = record["key"]["algorithm"], record["key"]["settings"]
        if name == "gait_boltzmann":
            matched[(settings["temperature"], settings["gamma"])].append(record["result"]["online_mean"])
        else:
            plain[name].append(record["result"]["online_mean"])
    return {"plain": {k: v for k, v in plain.items()}, "matched": {k: v for k, v in matched.items()}}


def run_measures(record: dict[str, Any], gait: float, levels: dict[str, Any]) -> dict[str, Any]:
    """On-line means and the comparable step (None: never) of one learner run, against the gait
    and the gait under the run's own (T, gamma)."""
    result, settings = record["result"], record["key"]["settings"]
    _, temperature, gamma = setting_of(record)
    matched = levels["matched"].get((temperature, gamma))
    curve = np.asarray(result["curve"])
    first_hour = curve[: FIRST_HOUR_STEPS // WINDOW]
    online_step = first_held_step(curve, COMPARABLE_SHARE * float(np.mean(matched))) if matched else None
    greedy_step = first_greedy_step(settings["checkpoints"], result["greedy"], COMPARABLE_SHARE * gait)
    return {"online_first_hour": float(first_hour.mean()), "online_whole": float(curve.mean()),
            "greedy_last": float(result["greedy"][-1]),
            "greedy_by_step": {int(c): float(v) for c, v in zip(settings["checkpoints"], result["greedy"])},
            "comparable_step": comparable_step(online_step, greedy_step),
            "non_policy_share": result["non_policy_share"], "cell": setting_of(record)}


def rule_claims(grid: list[dict[str, Any]], levels: dict[str, Any]) -> dict[str, Any] | None:
    """Each learner at its own rule cell: measures and the three claims' verdicts (None: no runs)."""
    gait = float(np.mean(levels["plain"]["gait"]))
    runs = {name: [run_measures(r, gait, levels) for r in grid if r["key"]["algorithm"] == name] for name in LEARNERS}
    if not all(runs.values()):
        return None
    ctrace, ql = runs["ctrace"], runs["qlearning"]
    by_end = {name: [r["comparable_step"] is not None and r["comparable_step"] <= ABOUT_5000 for r in runs[name]]
              for name in LEARNERS}
    about_5000 = judge(mean_interval([float(x) for x in by_end["ctrace"]]), above=0.5)
    run_end = min(len(r["result"]["curve"]) for r in grid) * WINDOW
    if run_end < ABOUT_5000 and about_5000.verdict != AGREES:  # runs stop before the claim's threshold
        about_5000 = judge(about_5000.interval, above=0.5,
                           cannot=f"the runs end at {run_end:,} steps, before the {ABOUT_5000:,} threshold")
    claims = {
        "faster": judge(difference_interval([r["online_first_hour"] for r in ctrace],
                                            [r["online_first_hour"] for r in ql]), above=0.0),
        "about_5000": about_5000,
        "much_less": judge(difference_interval([r["online_whole"] for r in ctrace], [r["online_whole"] for r in ql]),
                           above=MUCH * gait),
    }
    return {"runs": runs, "claims": claims, "by_7500": {name: int(sum(v)) for name, v in by_end.items()}}


def verdict_text(verdict: Verdict, digits: int = 0) -> str:
    """``"disagrees (-507 [-6,359 to 5,344])"``: the verdict and its interval (``digits`` decimals)."""
    interval = verdict.interval
    return f"{verdict} ({interval.text(digits)})" if interval is not None and not interval.undecided else str(verdict)
