"""The default-exploration rules' bookkeeping: a learner's choice, its bootstrap stability, a
continuing task's declared level, the edge check."""

from __future__ import annotations

import pytest

from benchmarks.defaults.exploration import (
    LEARNING_RATES,
    TASKS,
    chosen_learning_rates,
    clearly_better,
    default_ratio,
    chosen_ratios,
    choice_shares,
    declared_level,
    on_the_edge,
    rule_tasks,
)

CARTPOLE, NONMARKOV, HEXAPOD = "NoisyCartPoleBoxes-v0", "NonMarkov-v0", "Hexapod-v0"


def record(name: str, task: str, ratio: float, seed: int, success: bool, gamma: float | None = None,
           online: float = 0.0) -> dict:
    bar = TASKS[task]["success"]
    return {"key": {"algorithm": name, "domain": task, "seed": seed,
                    "settings": {"relative_temperature": ratio, "gamma": TASKS[task]["discount"] if gamma is None else gamma,
                                 "hyper": {}, "steps": 1}},
            "result": {"score": bar if success else bar * 0.5, "online_reward_per_step": online}}


def test_a_learners_own_default_is_chosen_on_the_tasks_that_declare_no_level():
    assert rule_tasks("ctrace") == [CARTPOLE, NONMARKOV]  # the hexapod, continuing, declares its own
    assert rule_tasks("ptrace") == [CARTPOLE, NONMARKOV]
    records = [record("ctrace", CARTPOLE, 0.01, s, True) for s in range(3)]
    records += [record("ctrace", CARTPOLE, 0.1, s, s < 2) for s in range(3)]
    records += [record("ctrace", HEXAPOD, 0.1, s, True) for s in range(3)]  # not counted
    assert chosen_ratios(records)["ctrace"] == (0.01, 3)


def test_the_choice_gives_no_task_up_for_more_successes_on_another():
    # 0.2: 4 + 0 successes; 0.02: 2 + 1. The worst task decides: 0.02
    records = [record("ptrace", CARTPOLE, 0.2, s, True) for s in range(4)]
    records += [record("ptrace", NONMARKOV, 0.2, s, False) for s in range(4)]
    records += [record("ptrace", CARTPOLE, 0.02, s, s < 2) for s in range(4)]
    records += [record("ptrace", NONMARKOV, 0.02, s, s < 1) for s in range(4)]
    assert chosen_ratios(records)["ptrace"] == (0.02, 3)
    # a task no ratio solves (1-step QL's TD fixed point) leaves the choice to the other task
    records = [record("qlearning", NONMARKOV, ratio, s, False) for ratio in (0.01, 0.2) for s in range(4)]
    records += [record("qlearning", CARTPOLE, 0.01, s, s < 3) for s in range(4)]
    records += [record("qlearning", CARTPOLE, 0.2, s, s < 1) for s in range(4)]
    assert chosen_ratios(records)["qlearning"] == (0.01, 3)


def test_the_choice_breaks_ties_to_the_larger_ratio_and_counts_the_declared_discount_only():
    records = [record("ctrace", CARTPOLE, 0.01, s, s < 2) for s in range(3)]
    records += [record("ctrace", CARTPOLE, 0.1, s, s < 2) for s in range(3)]
    assert chosen_ratios(records)["ctrace"] == (0.1, 2)  # 2 = 2: the larger ratio
    records += [record("ctrace", CARTPOLE, 0.01, 9 + s, True, gamma=0.9) for s in range(3)]
    assert chosen_ratios(records)["ctrace"] == (0.1, 2)


def test_a_continuing_tasks_level_is_the_largest_ratio_every_learner_walks_on_at_95_percent():
    online = {"ctrace": {0.05: 40.0, 0.2: 39.0, 0.5: 30.0}, "qlearning": {0.05: 38.0, 0.2: 38.5, 0.5: 37.0}}
    records = [record(name, HEXAPOD, ratio, s, True, online=value)
               for name, by in online.items() for ratio, value in by.items() for s in range(2)]
    # 0.5: C-Trace at 75 % of its best; 0.2: both at >= 97.5 %
    assert declared_level(records, HEXAPOD) == 0.2
    records = [r for r in records if r["key"]["algorithm"] == "qlearning"]
    assert declared_level(records, HEXAPOD) == 0.5  # QL alone: 37 / 38.5 = 96 %


def test_a_choice_every_seed_agrees_on_is_made_in_every_resample():
    records = [record("qlearning", CARTPOLE, ratio, s, ratio == 0.05) for ratio in (0.01, 0.05, 0.2) for s in range(6)]
    assert choice_shares(records, resamples=200)["qlearning"] == {0.01: 0.0, 0.05: 1.0, 0.2: 0.0}


def test_a_choice_one_seed_makes_is_not_made_in_every_resample():
    # only seed 0 succeeds, at 0.01; a resample without seed 0 ties everywhere and picks 0.2
    records = [record("ptrace", CARTPOLE, ratio, s, ratio == 0.01 and s == 0)
               for ratio in (0.01, 0.2) for s in range(5)]
    shares = choice_shares(records, resamples=2_000)
    # P(seed 0 absent from 5 draws) = (4/5)^5 = 0.328
    assert shares["ptrace"][0.2] == pytest.approx(0.328, abs=0.04)
    assert shares["ptrace"][0.01] == pytest.approx(1 - 0.328, abs=0.04)


def test_choices_on_the_grids_edge_are_named():
    chosen = {"ctrace": (0.1, 8), "ptrace": (0.002, 5), "q_lambda": (0.5, 9)}
    assert on_the_edge(chosen, [0.002, 0.1, 0.5]) == ["ptrace", "q_lambda"]
    assert on_the_edge({"ctrace": (0.1, 8)}, [0.002, 0.1, 0.5]) == []


def test_the_learning_rate_is_chosen_by_the_same_rule_at_the_ratio_the_learner_takes_on_each_task():
    def run(task, rate, seed, success, ratio=None):
        r = record("ptrace", task, default_ratio("ptrace", task) if ratio is None else ratio, seed, success)
        r["key"]["settings"]["hyper"] = {"learning_rate": rate}
        return r

    # 0.05: both tasks 2/2; 0.5: the cart-pole 2/2, the non-Markov problem 0/2
    records = [run(task, rate, s, rate == 0.05 or task == CARTPOLE) for task in (CARTPOLE, NONMARKOV)
               for rate in LEARNING_RATES for s in range(2)]
    assert chosen_learning_rates(records)["ptrace"] == (0.05, 4)
    # runs at another ratio do not count
    records += [run(NONMARKOV, 0.5, 9 + s, True, ratio=default_ratio("ptrace", NONMARKOV) * 2) for s in range(9)]
    assert chosen_learning_rates(records)["ptrace"] == (0.05, 4)


def test_a_learner_leaves_its_current_rate_only_for_a_clearly_better_worst_task():
    assert clearly_better(16, 20, 8, 20)  # z = 2.58
    assert not clearly_better(19, 20, 15, 20)  # z = 1.77: not at a two-sided 5 %
    assert not clearly_better(2, 20, 1, 20)
    assert not clearly_better(20, 20, 20, 20)  # no spread

    def run(rate, seed, success):
        r = record("qtrace", CARTPOLE, default_ratio("qtrace", CARTPOLE), seed, success)
        r["key"]["settings"]["hyper"] = {"learning_rate": rate}
        return r

    # only the cart-pole has runs here; 0.1 beats the current 0.5 by 2 of 20: kept at 0.5
    records = [run(rate, s, s < {0.1: 12, 0.5: 10}.get(rate, 0)) for rate in LEARNING_RATES for s in range(20)]
    assert chosen_learning_rates(records)["qtrace"][0] == 0.5
    records = [run(rate, s, s < {0.1: 19, 0.5: 8}.get(rate, 0)) for rate in LEARNING_RATES for s in range(20)]
    assert chosen_learning_rates(records)["qtrace"][0] == 0.1
