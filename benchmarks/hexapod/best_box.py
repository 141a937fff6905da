"""The best box policy found: a local search over lookup tables box -> action.

A reference line beside the gait: is any policy over the 1,024 boxes faster than the hand-crafted
gait? Found by hill climbing (first improvement) from several starts (the gait's own table and the
greedy tables of the fastest learner runs): in the boxes the current policy visits most, try each
other action and keep a change that raises the mean forward mickeys per 100 steps by more than
0.1 %, over a few evaluation seeds with common random numbers (the same seeds for every
candidate). The winner is then evaluated afresh on the reported seeds as the ``best_box``
reference, so its search noise does not flatter it.
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.hexapod.rollouts import per_window, policy_from_string, policy_string, roll_out, table_policy
from sb3_traces.envs.hexapod.constants import N_ACTIONS

#: relative gain a change must bring to be kept
MIN_GAIN = 1e-3


def evaluate_table(table: np.ndarray, seeds, steps: int, env_kwargs: dict[str, Any] | None = None
                   ) -> tuple[float, Counter]:
    """``(mean forward mickeys per 100 steps, visits per box)`` of the lookup table over ``seeds``
    (``env_kwargs``: ``roll_out``'s env options, e.g. another ``env_id``)."""
    scores, visits = [], Counter()
    for seed in seeds:
        trajectory = roll_out(table_policy(table), steps, int(seed), env_kwargs=env_kwargs)
        scores.append(per_window(trajectory.forward, steps).mean())
        visits.update(trajectory.boxes[:-1].tolist())
    return float(np.mean(scores)), visits


def hill_climb(start: np.ndarray, seeds, steps: int, passes: int, boxes: int,
               env_kwargs: dict[str, Any] | None = None) -> dict[str, Any]:
    """First-improvement hill climbing from ``start`` (module docstring)."""
    table = np.array(start, dtype=np.int64)
    score, visits = evaluate_table(table, seeds, steps, env_kwargs)
    start_score, changes = score, []
    for _ in range(passes):
        improved = False
        for box, _ in visits.most_common(boxes):
            for action in range(N_ACTIONS):
                if action == table[box]:
                    continue
                candidate = table.copy()
                candidate[box] = action
                candidate_score, candidate_visits = evaluate_table(candidate, seeds, steps, env_kwargs)
                if candidate_score > score * (1.0 + MIN_GAIN):
                    table, score, visits, improved = candidate, candidate_score, candidate_visits, True
                    changes.append({"box": int(box), "action": action, "score": candidate_score})
        if not improved:
            break
    return {"policy": policy_string(table), "score": score, "start_score": start_score, "changes": changes}


def find_best_box_policy(path: Path, starts: list[np.ndarray], config: dict[str, Any],
                         env_kwargs: dict[str, Any] | None = None) -> dict[str, Any]:
    """The best of the hill climbs from ``starts``, cached in ``path`` (JSON) for these starts and
    this search configuration; ``{"policy", "score", "start", "searches"}``."""
    request = {"starts": [policy_string(s) for s in starts], "config": {k: list(v) if isinstance(v, tuple) else v
                                                                        for k, v in config.items()}}
    if env_kwargs:
        request["env"] = env_kwargs
    if path.exists():
        cached = json.loads(path.read_text())
        if cached.get("request") == request:
            return cached
    searches = [hill_climb(policy_from_string(text), config["seeds"], config["steps"], config["passes"],
                           config["boxes"], env_kwargs) for text in request["starts"]]
    best = max(range(len(searches)), key=lambda i: searches[i]["score"])
    result = {"policy": searches[best]["policy"], "score": searches[best]["score"], "start": best,
              "searches": searches, "request": request}
    path.write_text(json.dumps(result, indent=1) + "\n")
    return result
