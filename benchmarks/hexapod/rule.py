"""The hexapod's exploration rule: q_init, temperature and gamma for both learners by one rule.

The paper gives none of the three (docs/experiments.md, domain 3), so they are chosen, for C-Trace and
1-step Q-learning alike, from one grid on tuning seeds disjoint from the reported seeds, by the
score the paper plots: the mean on-line forward mickeys per 100 steps over the whole run.

- q_init is given as a multiple ``m`` of ``REWARD_UNIT / (1 - gamma)``, the discounted value of
  walking at the gait's reward per step (~62 mickeys), so that "optimistic" means the same at
  every gamma (``m = 1``: about the gait's own value; ``m = 0``: the library's 0).
- T is in reward units (scaling the reward by c equals dividing T by c); the report also gives
  it relative to the gait's reward per step.

Two rules, both applied to both learners alike:

- **per-learner** (the project's rule, as ``exploration_rule``): each learner gets the grid cell
  with its best tuning score; ties go to more exploration (larger T, then larger q_init).
- **shared**: the one cell that serves both learners best, the largest ``min`` over the learners
  of ``score / best score of that learner`` (a setting a library default could take).
"""

from __future__ import annotations

from collections import defaultdict
from typing import Any, Callable

import numpy as np

#: the gait's mean reward per step (61.8 measured: 74.1 forward less 12.3 lateral), in mickeys
REWARD_UNIT = 62.0

Setting = tuple[float, float, float]  # (q_init multiple, temperature, gamma)


def q_init_for(multiple: float, gamma: float) -> float:
    """The initial Q of every entry: ``multiple * REWARD_UNIT / (1 - gamma)``."""
    return float(multiple) * REWARD_UNIT / (1.0 - float(gamma))


def setting_of(record: dict[str, Any]) -> Setting:
    """``(q_init multiple, temperature, gamma)`` of a learner's run record."""
    settings = record["key"]["settings"]
    return (float(settings["q_init_multiple"]), float(settings["hyper"]["temperature"]),
            float(settings["hyper"]["gamma"]))


def setting_label(setting: Setting) -> str:
    """``"m 1, T 30, gamma 0.9"``."""
    multiple, temperature, gamma = setting
    return f"m {multiple:g}, T {temperature:g}, γ {gamma:g}"


def tuning_scores(records: list[dict[str, Any]], score: Callable[[dict[str, Any]], float]
                  ) -> dict[str, dict[Setting, float]]:
    """Mean score per learner and setting over the tuning seeds."""
    grouped: dict[str, dict[Setting, list[float]]] = defaultdict(lambda: defaultdict(list))
    for record in records:
        grouped[record["key"]["algorithm"]][setting_of(record)].append(score(record))
    return {name: {s: float(np.mean(v)) for s, v in sorted(by_setting.items())} for name, by_setting in grouped.items()}


def _more_exploration(setting: Setting) -> tuple[float, float]:
    return setting[1], setting[0]


def per_learner_rule(scores: dict[str, dict[Setting, float]]) -> dict[str, Setting]:
    """Each learner's best setting (ties: larger T, then larger q_init)."""
    return {name: max(by_setting, key=lambda s: (by_setting[s], *_more_exploration(s)))
            for name, by_setting in scores.items()}


def shared_rule(scores: dict[str, dict[Setting, float]]) -> tuple[Setting, float]:
    """``(setting, worst relative score)``: the setting tried for every learner that maximises the
    smallest ``score / best score`` over the learners (ties as :func:`per_learner_rule`)."""
    common = set.intersection(*(set(by_setting) for by_setting in scores.values()))
    if not common:
        raise ValueError("the learners share no tuning setting: run the same grid for each")
    best = {name: max(by_setting.values()) for name, by_setting in scores.items()}
    if min(best.values()) <= 0.0:
        raise ValueError(f"relative scores need positive best scores, got {best}")

    def worst(setting: Setting) -> float:
        return min(scores[name][setting] / best[name] for name in scores)

    chosen = max(common, key=lambda s: (worst(s), *_more_exploration(s)))
    return chosen, worst(chosen)
