"""Short step-capped cart-pole runs are continued to a larger step cap (``benchmarks.cartpole``)."""

from __future__ import annotations

import numpy as np

from benchmarks.cartpole import protocol as cartpole
from sb3_traces.runner import run_cartpole

CONTINUATION = {"bound_factor": 100, "max_steps": 1_000}


def record(name, seed, trials, stopped_by, level=0.0, max_steps=100):
    censored = stopped_by != "criterion"
    settings = {"reading": "literal", "env": {"noise_model": "proportional", "noise_level": level},
                "max_trials": 10_000, "max_steps": max_steps, "hyper": {}}
    return {"key": {"algorithm": name, "domain": cartpole.DOMAIN, "seed": seed, "settings": settings},
            "result": {"censored": censored, "stopped_by": stopped_by, "trials": trials,
                       "trials_to_criterion": None if censored else trials}}


def test_the_fastest_median_ignores_a_censored_median():
    runs = [record("ahc", s, 5, "max_total_steps") for s in range(3)]  # censored median: a bound only
    runs += [record("qlearning", s, t, "criterion") for s, t in enumerate((3, 4, 9))]
    runs += [record("ctrace", 0, 2, "criterion", level=0.04)]  # not at zero noise
    assert cartpole.fastest_median(runs) == (4, "qlearning")


def test_only_short_step_capped_runs_are_continued_and_the_continuation_replaces_them():
    fastest = 4.0  # bound_factor 100: runs with fewer than 400 trials are too short
    runs = [record("qlearning", 0, 399, "max_total_steps", level=0.08),   # continued
            record("qlearning", 1, 400, "max_total_steps", level=0.08),   # bound high enough
            record("qlearning", 2, 50, "max_trials", level=0.08),         # the trial cap stopped it
            record("qlearning", 3, 30, "criterion", level=0.08)]          # learnt
    keys = cartpole.continuation_keys(runs, fastest, CONTINUATION)
    assert [k["seed"] for k in keys] == [0] and keys[0]["settings"]["max_steps"] == 1_000
    continued = {"key": keys[0], "result": {"censored": False, "stopped_by": "criterion", "trials": 2_500,
                                            "trials_to_criterion": 2_500}}
    assert cartpole.continuation_keys([continued], fastest, CONTINUATION) == []  # never continued twice
    kept = cartpole.latest([*runs, continued])
    assert [r["key"]["seed"] for r in kept] == [1, 2, 3, 0] and kept[-1] is continued


def test_a_continuation_is_the_same_run_with_a_larger_step_cap():
    short = run_cartpole("qlearning", seed=3, noise_level=0.08, temperature=0.005, max_total_steps=3_000)
    longer = run_cartpole("qlearning", seed=3, noise_level=0.08, temperature=0.005, max_total_steps=30_000)
    assert short.stopped_by == "max_total_steps" and longer.trials > short.trials
    np.testing.assert_array_equal(longer.trial_lengths[: short.trials], short.trial_lengths)


def test_the_report_counts_the_continued_runs_first_legs_as_work_done(tmp_path):
    import json

    from benchmarks.cartpole.report import superseded
    from sb3_traces.sweep import run_id

    def written(run, elapsed_s):  # as the sweep writes a record: with its run's id
        return {"id": run_id(run["key"]), **run, "elapsed_s": elapsed_s}

    first_leg = written(record("qlearning", 0, 399, "max_total_steps", level=0.08), 7.0)
    other = written(record("qlearning", 1, 400, "max_total_steps", level=0.08), 3.0)
    continued = written(record("qlearning", 0, 2_500, "criterion", level=0.08, max_steps=1_000), 70.0)
    (tmp_path / "results.jsonl").write_text("".join(json.dumps(r) + "\n" for r in (first_leg, other, continued)))
    kept = cartpole.latest([first_leg, other, continued])
    assert superseded(tmp_path, kept, []) == [first_leg]
    assert superseded(tmp_path, [first_leg, other], []) == []  # nothing continued
