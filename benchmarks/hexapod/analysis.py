"""The hexapod experiment's analysis, shared by its report and ``reproduce.py``'s summary.

From the flat list of records that ``hexapod.run`` returns: which run belongs to which stage,
each run's measures against the references and the "comparable" threshold
(``hexapod_criteria``), and the paper's three hexapod claims judged in every cell of the grid:

1. **C-Trace learns faster than 1-step QL**: on-line forward mickeys per 100 steps over the
   first 10,000 steps (the paper's "first hour", its figure 5), C-Trace - QL claimed above 0;
2. **C-Trace converges to a policy comparable to the hand-crafted gait in about 5,000 steps**:
   the share of runs comparable by step 7,500 (5,000 + 50 %) claimed at least one half;
3. **1-step QL is much less successful**: on-line over the whole run, C-Trace - QL claimed above
   10 % of the gait ("much").

Each verdict is the one rule's (``benchmarks/common/verdicts.py``) on the 95 % interval of that
quantity: Welch's for the differences, Wilson's for the share.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from typing import Any

import numpy as np

from benchmarks.common.deep_baselines import DEEP_ALGOS
from benchmarks.common.stats import proportion_ci
from benchmarks.common.verdicts import Interval, difference_interval, judge
from benchmarks.hexapod.criteria import COMPARABLE_SHARE, comparable_step, first_greedy_step, first_held_step
from benchmarks.hexapod.rule import Setting, setting_of
from sb3_traces.sweep.grid import canonical_json

LEARNERS = ("ctrace", "qlearning")
TUNING_SEED_START = 100  # tuning seeds are 100, 101, ...; reported seeds 0-9
FIRST_HOUR_STEPS = 10_000
ABOUT_5000 = 7_500  # "about 5,000 steps": by 5,000 + 50 %
MUCH = 0.10  # "much less successful": a difference of at least 10 % of the gait


def stage_of(record: dict[str, Any]) -> str:
    """``tuning``, ``grid``, ``variant``, ``reference``, ``markov`` or ``deep``."""
    name, settings = record["key"]["algorithm"], record["key"]["settings"]
    if name == "markov":
        return "markov"
    if name in DEEP_ALGOS:
        return "deep"
    if name not in LEARNERS:
        return "reference"
    if record["key"]["seed"] >= TUNING_SEED_START:
        return "tuning"
    return "grid" if settings["protocol"] == "continuing" and not settings["env"] else "variant"


def split_records(records: list[dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    stages: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for record in records:
        stages[stage_of(record)].append(record)
    return stages


def env_label(record: dict[str, Any]) -> str:
    """The simulator variant of a run: ``"{}"`` for the default ``Hexapod-v0``, else its env options."""
    return canonical_json(record["key"]["settings"].get("env", {}))


@dataclass
class References:
    """Reference levels (mean on-line forward mickeys per 100 steps over seeds)."""

    gait: float
    gait_truncated: float
    random: float
    best_box: float | None
    matched: dict[tuple[float, float], float]  # (T, gamma) -> the gait under Boltzmann at T over its values

    @classmethod
    def from_records(cls, records: list[dict[str, Any]]) -> References:
        """The references of one simulator variant (records of one :func:`env_label`)."""
        groups: dict[Any, list[float]] = defaultdict(list)
        for record in records:
            name, settings = record["key"]["algorithm"], record["key"]["settings"]
            if name == "gait_boltzmann":
                label: Any = (float(settings["temperature"]), float(settings["gamma"]))
            else:
                label = name + ("_truncated" if settings["protocol"] == "truncated" else "")
            groups[label].append(record["result"]["online_mean"])
        mean = {label: float(np.mean(v)) for label, v in groups.items()}
        return cls(mean["gait"], mean.get("gait_truncated", mean["gait"]), mean["random"], mean.get("best_box"),
                   {label: v for label, v in mean.items() if isinstance(label, tuple)})


def references_by_variant(records: list[dict[str, Any]]) -> dict[str, References]:
    """:class:`References` per simulator variant (:func:`env_label`)."""
    grouped: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for record in records:
        grouped[env_label(record)].append(record)
    return {label: References.from_records(group) for label, group in grouped.items()}


@dataclass
class RunMeasures:
    """One learner run measured against the references."""

    first_hour: float
    online: float
    last: float
    greedy_5000: float | None
    greedy_final: float
    non_policy_share: float
    online_step: int | None
    greedy_step: int | None
    comparable: int | None


def measure_run(record: dict[str, Any], references: dict[str, References]) -> RunMeasures:
    """One run against the references of its own simulator variant (``references_by_variant``)."""
    references = references[env_label(record)]
    settings, result = record["key"]["settings"], record["result"]
    curve = result["curve"]
    _, temperature, gamma = setting_of(record)
    matched = references.matched.get((temperature, gamma), references.gait)
    online_step = first_held_step(curve, COMPARABLE_SHARE * matched)
    greedy_step = first_greedy_step(settings["checkpoints"], result["greedy"], COMPARABLE_SHARE * references.gait)
    at_5000 = dict(zip(settings["checkpoints"], result["greedy"])).get(5_000)
    return RunMeasures(float(np.mean(curve[: FIRST_HOUR_STEPS // 100])), result["online_mean"], float(np.mean(curve[-10:])),
                       at_5000, result["greedy"][-1], result["non_policy_share"], online_step, greedy_step,
                       comparable_step(online_step, greedy_step))


def cells(records: list[dict[str, Any]]) -> dict[tuple[str, Setting], list[dict[str, Any]]]:
    """Learner records grouped by (learner, setting)."""
    grouped: dict[tuple[str, Setting], list[dict[str, Any]]] = defaultdict(list)
    for record in records:
        grouped[(record["key"]["algorithm"], setting_of(record))].append(record)
    return grouped


def run_groups(stages: dict[str, list[dict[str, Any]]], variants: dict[str, dict[str, Any]]
               ) -> dict[str, dict[tuple[str, Setting], list[dict[str, Any]]]]:
    """The learner runs by protocol: ``"continuing"`` (the grid), ``"truncated"`` and each simulator
    variant by name (``variants``: name -> env options), each grouped by :func:`cells`."""
    labels = {canonical_json(env): name for name, env in variants.items()}
    groups = {"continuing": cells(stages.get("grid", []))}
    by_protocol: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for record in stages.get("variant", []):
        settings = record["key"]["settings"]
        by_protocol["truncated" if settings["protocol"] == "truncated" else labels[env_label(record)]].append(record)
    groups.update({name: cells(group) for name, group in by_protocol.items()})
    return groups


def _difference(a: list[float], b: list[float]) -> Interval:
    return difference_interval(a, b)


@dataclass
class CellClaims:
    """The three claims in one cell (C-Trace and QL at the same setting, or each at its own), each
    with its verdict by the one rule (``benchmarks/common/verdicts.py``).

    :param faster: C-Trace − QL, on-line over the first 10,000 steps (claimed above 0)
    :param comparable: "k/n by 7,500"; the share's Wilson interval is claimed above one half
    :param less_successful: C-Trace − QL, on-line over the whole run (claimed above ``MUCH`` of the gait)
    """

    faster: Interval
    faster_verdict: str
    comparable: str
    comparable_verdict: str
    less_successful: Interval
    less_verdict: str


def comparable_verdict(steps: list[int | None]) -> str:
    """Claim 2 from the runs' comparable steps (None: never comparable): the share comparable by
    7,500 steps (about 5,000) is at least one half, by its Wilson 95 % interval."""
    by_7500 = sum(s is not None and s <= ABOUT_5000 for s in steps)
    low, high = proportion_ci(by_7500, len(steps))
    return judge(Interval(by_7500 / len(steps), low, high), above=0.5).verdict


def judge_cell(ctrace: list[RunMeasures], qlearning: list[RunMeasures], gait: float) -> CellClaims:
    """The three claims of the module docstring for one pair of cells."""
    faster = _difference([m.first_hour for m in ctrace], [m.first_hour for m in qlearning])
    steps = [m.comparable for m in ctrace]
    less = _difference([m.online for m in ctrace], [m.online for m in qlearning])
    by_7500 = sum(s is not None and s <= ABOUT_5000 for s in steps)
    return CellClaims(faster, judge(faster, above=0.0).verdict, f"{by_7500}/{len(steps)} by 7,500",
                      comparable_verdict(steps), less, judge(less, above=MUCH * gait).verdict)
