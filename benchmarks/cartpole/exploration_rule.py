"""The one exploration rule of every experiment that the paper leaves without a temperature.

Rule (one documented rule applied to every algorithm alike, docs/experiments.md):
each algorithm gets, from the same temperature grid, the temperature with the best tuning score
(mean, or another statistic such as the median, over tuning seeds that are disjoint from the reported seeds; ties: the larger temperature,
i.e. more exploration. The choice is made once, in the easiest setting (cart-pole: zero noise),
and kept fixed for every other setting; the report prints the grid, the scores and the choice.
"""

from __future__ import annotations

from collections import defaultdict
from typing import Any, Callable

import numpy as np


def choose_temperatures(
    records: list[dict[str, Any]],
    score: Callable[[dict[str, Any]], float],
    higher_is_better: bool = True,
    statistic: Callable[[list[float]], float] = np.mean,
) -> tuple[dict[str, float], dict[str, dict[float, float]]]:
    """``(chosen T per algorithm, statistic of the scores per algorithm and T)`` from tuning runs.

    :param records: sweep records whose ``key["settings"]["hyper"]["temperature"]`` is the tried T
    :param score: a record's score (e.g. mean forward mickeys, or minus the trials to criterion)
    :param higher_is_better: whether a larger score is better
    :param statistic: how the tuning seeds' scores of one (algorithm, T) are summarised
    """
    scores: dict[str, dict[float, list[float]]] = defaultdict(lambda: defaultdict(list))
    for record in records:
        temperature = float(record["key"]["settings"]["hyper"]["temperature"])
        scores[record["key"]["algorithm"]][temperature].append(score(record))
    means = {name: {t: float(statistic(v)) for t, v in sorted(by_t.items())} for name, by_t in scores.items()}
    sign = 1.0 if higher_is_better else -1.0
    chosen = {name: max(by_t, key=lambda t: (sign * by_t[t], t)) for name, by_t in means.items()}
    return chosen, means


def choice_stability(
    records: list[dict[str, Any]],
    score: Callable[[dict[str, Any]], float],
    higher_is_better: bool = True,
    statistic: Callable[[list[float]], float] = np.mean,
    resamples: int = 1000,
    seed: int = 0,
) -> dict[str, dict[float, float]]:
    """How stable the rule's choice is: the share of bootstrap resamples of the tuning seeds in which
    the rule (:func:`choose_temperatures`, same tie-break) picks each T, per algorithm. A resample
    draws seeds with replacement, the same seeds for every T (a seed's runs share its draws).

    :param records: the tuning records (each with ``key["seed"]``)
    :param score, higher_is_better, statistic: as :func:`choose_temperatures`
    :param resamples: bootstrap resamples
    :param seed: seed of the resampling
    """
    by_seed: dict[str, dict[float, dict[int, float]]] = defaultdict(lambda: defaultdict(dict))
    for record in records:
        temperature = float(record["key"]["settings"]["hyper"]["temperature"])
        by_seed[record["key"]["algorithm"]][temperature][int(record["key"]["seed"])] = score(record)
    rng = np.random.default_rng(seed)
    sign = 1.0 if higher_is_better else -1.0
    shares: dict[str, dict[float, float]] = {}
    for name, by_t in by_seed.items():
        seeds = sorted(set.intersection(*(set(v) for v in by_t.values())))
        counts = dict.fromkeys(sorted(by_t), 0)
        for _ in range(resamples):
            drawn = rng.choice(seeds, size=len(seeds))
            value = {t: float(statistic([by_t[t][s] for s in drawn])) for t in by_t}
            counts[max(value, key=lambda t: (sign * value[t], t))] += 1
        shares[name] = {t: c / resamples for t, c in counts.items()}
    return shares
