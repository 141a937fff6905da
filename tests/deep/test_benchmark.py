"""``benchmarks/deep_ctrace/`` end to end on a tiny grid (every domain's measures, the report and its
figures, the save/load check, resuming), the grids, and the analysis on hand-made records."""

from __future__ import annotations

import importlib.util
import json
import math
from datetime import datetime, timedelta
from pathlib import Path

import pytest

from benchmarks.deep_ctrace import __main__ as cli
from benchmarks.deep_ctrace import protocol, run
from benchmarks.deep_ctrace.analysis import (
    ahead,
    best_n_step,
    comparison_rows,
    differences,
    grouped,
    noise_cost_rows,
    pooled_noise_rows,
)
from benchmarks.deep_ctrace.protocol import (
    ACROBOT,
    CARTPOLE,
    CTRACE,
    CTRACE_SB3,
    DQN,
    DQN_SB3,
    HEXAPOD,
    LUNARLANDER,
    MATCHED_N,
    MOUNTAINCAR,
    NOISY_CARTPOLE,
    NONMARKOV,
    PTRACE,
    PTRACE_SB3,
    SUITE,
    dqn_n,
    make_keys,
)
from benchmarks.common.experiment_cli import SweepOptions
from sb3_traces.ctrace_dqn.zoo_settings import RL_ZOO_DQN
from sb3_traces.sweep import run_id

COMMITTED = Path(__file__).resolve().parents[2] / "benchmarks" / "results" / "deep_ctrace" / "results.jsonl"

TINY = {
    "steps": {CARTPOLE: 400, LUNARLANDER: 200, NOISY_CARTPOLE: 300, NONMARKOV: 200, HEXAPOD: 1_000},
    "grid": [(CARTPOLE, [DQN, dqn_n(3), dqn_n(10), CTRACE, PTRACE], range(2)), (LUNARLANDER, [DQN, CTRACE], range(1)),
             (NONMARKOV, [DQN_SB3, PTRACE_SB3], range(1)), (HEXAPOD, [CTRACE_SB3], range(1)),
             (NOISY_CARTPOLE, [CTRACE_SB3], range(1))],
    "noise_levels": (0.0, 0.08),
}


@pytest.fixture
def tiny_scale(monkeypatch):
    monkeypatch.setitem(protocol.SCALES, "quick", TINY)
    monkeypatch.setattr(run, "EVAL_EPISODES", 2)


def test_tiny_grid_end_to_end(tmp_path, tiny_scale):
    serial = SweepOptions(workers=1, progress_bar=False)
    records = cli.run("quick", tmp_path, serial)
    assert len(records) == 10 + 2 + 2 + 1 + 3 == len((tmp_path / "results.jsonl").read_text().splitlines())
    report = (tmp_path / "report.md").read_text()
    for title in ("## The answer: greedy return", "## CartPole-v1", "## LunarLander-v3", "Noisy pole-and-cart",
                  "Non-Markov", "Hexapod"):
        assert title in report
    assert "CTraceDQN − best n-step DQN of the measure" in report and "10/10 models" in report
    for figure in ("cartpole_v1.png", "lunarlander_v3.png", "noisy_cartpole_noise.png", "noisy_cartpole_curves.png",
                   "nonmarkov.png", "hexapod.png"):
        assert (tmp_path / figure).read_bytes()[:4] == b"\x89PNG"
    episodic = [r["result"] for r in records if r["key"]["domain"] in (CARTPOLE, LUNARLANDER)]
    assert all(len(r["curve"]) == protocol.CURVE_BINS and len(r["greedy_returns"]) == 2 for r in episodic)
    assert all(r["determinism"]["deterministic_algorithms"] and r["determinism"]["torch_threads"] == 1 for r in episodic)
    nonmarkov = [r["result"] for r in records if r["key"]["domain"] == NONMARKOV]
    assert all(len(r["greedy_policy"]) == 4 and len(r["curve"]) == 1 for r in nonmarkov)
    assert cli.run("quick", tmp_path, serial) == records  # resumed: nothing rerun
    (tmp_path / "report.md").unlink()
    cli.main(["--scale", "quick", "--out", str(tmp_path), "--report-only", "--no-progress"])  # records alone
    assert (tmp_path / "report.md").read_text() == report


def test_a_filtered_run_runs_only_its_keys_and_reports_every_recorded_run_of_the_scale(tmp_path, tiny_scale,
                                                                                        monkeypatch):
    ran, reported = [], []
    monkeypatch.setattr(cli, "run_deep_ctrace", lambda key: ran.append(key) or {"steps": key["settings"]["steps"]})
    monkeypatch.setattr(cli, "write_report", lambda records, scale, out: reported.append(records))
    serial = SweepOptions(workers=1, progress_bar=False)
    cli.run("quick", tmp_path, serial, [LUNARLANDER], ["CTraceDQN"])
    assert [(key["domain"], key["algorithm"], key["seed"]) for key in ran] == [(LUNARLANDER, "ctrace_dqn", 0)]
    cli.run("quick", tmp_path, serial, [CARTPOLE], ["DQN n=3", "PTraceDQN"])
    assert [(key["algorithm"], key["seed"]) for key in ran[1:]] == [("dqn", 0), ("ptrace_dqn", 0), ("dqn", 1),
                                                                   ("ptrace_dqn", 1)]
    assert all(key["settings"]["kwargs"]["n_steps"] == 3 for key in ran[1:] if key["algorithm"] == "dqn")
    order = [run_id(key) for key in make_keys("quick")]
    assert [record["id"] for record in reported[-1]] == sorted(map(run_id, ran), key=order.index)
    cli.run("quick", tmp_path, serial, [LUNARLANDER], ["CTraceDQN"])  # resumed: nothing rerun
    assert len(ran) == 5


@pytest.mark.parametrize("option, name, held", [("--domain", "Acrobot-v1", "'LunarLander-v3'"),
                                                ("--learner", "DQN n=4", "'DQN n=10'")])
def test_a_filter_outside_the_scale_names_what_it_holds_and_writes_nothing(tmp_path, tiny_scale, capsys, option,
                                                                           name, held):
    with pytest.raises(SystemExit):
        cli.main(["--scale", "quick", "--out", str(tmp_path / "out"), option, name, "--no-progress"])
    error = capsys.readouterr().err
    assert f"{option} {name!r} is not in this scale" in error and held in error
    assert not (tmp_path / "out").exists()


def test_binned_curve_means_the_episodes_ending_in_each_bin():
    assert run.binned_curve([2, 3, 5, 10], [2.0, 3.0, 5.0, 10.0], steps=20, bins=4) == [2.5, 5.0, None, 10.0]


def test_area_under_the_curve_scores_each_step_with_its_episode():
    assert run.area_under_curve([1, 3], [10.0, 2.0]) == (10.0 + 3 * 2.0) / 4


def test_level_zero_runs_once():
    cells = protocol.noise_settings((0.0, 0.04))
    assert cells == [{"noise_model": "proportional", "noise_level": 0.0}, {"noise_model": "proportional", "noise_level": 0.04},
                     {"noise_model": "normalised", "noise_level": 0.04}]


def test_the_suite_runs_each_domain_at_its_tuned_settings_and_length():
    for key in make_keys("full"):
        if key["settings"]["hyper"] == "tuned":
            entry = RL_ZOO_DQN[key["domain"]]
            assert key["settings"]["steps"] == entry["n_timesteps"]
            assert {k: v for k, v in key["settings"]["kwargs"].items() if k != "n_steps"} == \
                {k: v for k, v in entry.items() if k != "n_timesteps"}


def test_paper_grid_runs_the_suite_first_every_learner_seed_by_seed():
    keys = make_keys("paper")
    suite = [k for k in keys if k["settings"]["hyper"] == "tuned"]
    assert keys[:len(suite)] == suite
    learners = [(k["domain"], k["algorithm"], k["settings"]["kwargs"].get("n_steps", 1), k["seed"]) for k in suite]
    assert learners == [(domain, algorithm, n, seed) for domain, seeds in ((CARTPOLE, protocol.PAPER_SEEDS),
                                                                           (MOUNTAINCAR, protocol.PAPER_SEEDS_OTHER),
                                                                           (ACROBOT, protocol.PAPER_SEEDS_OTHER),
                                                                           (LUNARLANDER, protocol.PAPER_SEEDS_OTHER))
                        for seed in range(seeds)
                        for algorithm, n in (("dqn", 1), ("dqn", 3), ("dqn", 10), ("dqn", MATCHED_N[domain].n),
                                             ("ctrace_dqn", 1), ("ptrace_dqn", 1))]
    assert protocol.PAPER_SEEDS >= 10 and protocol.PAPER_SEEDS_OTHER >= 5
    assert len({run_id(k) for k in keys}) == len(keys)


def test_paper_grid_runs_n_step_dqn_on_the_nonmarkov_problem_at_both_settings():
    keys = [k for k in make_keys("paper") if k["domain"] == NONMARKOV and k["settings"]["kwargs"].get("n_steps")]
    assert sorted((k["settings"]["hyper"], k["settings"]["kwargs"]["n_steps"], k["seed"]) for k in keys) == \
        [(hyper, 3, seed) for hyper in ("sb3", "zoo") for seed in range(10)]


def test_paper_grid_keeps_every_committed_run():
    """The runs already recorded are the grid's own (same keys): a resumed sweep skips them."""
    committed = {json.loads(line)["id"] for line in COMMITTED.read_text().splitlines()}
    assert committed <= {run_id(k) for k in make_keys("paper")}


def test_full_grid_has_every_learner_on_every_suite_domain_with_ten_seeds():
    keys = [k for k in make_keys("full") if k["settings"]["hyper"] == "tuned"]
    for domain in SUITE:
        mine = [k for k in keys if k["domain"] == domain]
        assert {k["algorithm"] for k in mine} == {"dqn", "ctrace_dqn", "ptrace_dqn"}
        assert {k["settings"]["kwargs"].get("n_steps", 1) for k in mine} >= {1, 3, 10}
        assert {k["seed"] for k in mine} == set(range(10))


@pytest.mark.skipif(importlib.util.find_spec("rl_zoo3") is None, reason="rl-zoo3 is not installed")
def test_tuned_settings_are_rl_zoo3s_own():
    """Read from the installed package's file without importing rl-zoo3 (which patches gymnasium)."""
    import yaml

    folder = Path(importlib.util.find_spec("rl_zoo3").submodule_search_locations[0])
    table = yaml.safe_load((folder / "hyperparams" / "dqn.yml").read_text())
    for domain, entry in RL_ZOO_DQN.items():
        theirs = dict(table[domain])
        theirs.pop("policy")
        theirs["policy_kwargs"] = eval(theirs["policy_kwargs"], {"dict": dict})  # rl-zoo3's own way of reading it
        assert entry == theirs, domain


def _committed() -> list[dict]:
    if not COMMITTED.exists():
        pytest.skip("no committed results")
    return [json.loads(line) for line in COMMITTED.read_text().splitlines()]


def test_matched_n_is_ctrace_dqns_measured_mean_segment():
    """CartPole-v1's n: the first protocol's CTraceDQN runs at the same settings (rl-zoo3's
    CartPole-v1 entry), cuts judged when acting."""
    records = _committed()
    lengths = [r["result"]["segment_length"] for r in records if r["key"]["domain"] == CARTPOLE
               and r["key"]["algorithm"] == "ctrace_dqn" and r["key"]["settings"]["hyper"] == "zoo"
               and not r["key"]["settings"]["kwargs"].get("cut_rule")]
    assert len(lengths) == 10 and round(sum(lengths) / len(lengths)) == MATCHED_N[CARTPOLE].n == 39


@pytest.mark.parametrize("domain, n", [(MOUNTAINCAR, 17), (ACROBOT, 12), (LUNARLANDER, 13)])
def test_matched_n_is_this_suites_own_ctrace_dqn_mean_segment(domain, n):
    """MountainCar-v0, Acrobot-v1 and LunarLander-v3 had no earlier runs: the n of each is the mean
    over the suite's own CTraceDQN runs there, every one of which finished before the first run of that n."""
    records = [r for r in _committed() if r["key"]["domain"] == domain]
    ctrace = [r for r in records if r["key"]["algorithm"] == "ctrace_dqn"]
    matched = [r for r in records if r["key"]["settings"]["kwargs"].get("n_steps") == MATCHED_N[domain].n]
    lengths = [r["result"]["segment_length"] for r in ctrace]
    assert len(lengths) == protocol.PAPER_SEEDS_OTHER and round(sum(lengths) / len(lengths)) == MATCHED_N[domain].n == n

    def finished(record):
        return datetime.fromisoformat(record["finished_at"].replace("Z", "+00:00"))

    started = [finished(r) - timedelta(seconds=r["elapsed_s"]) for r in matched]
    assert matched and max(map(finished, ctrace)) < min(started)


def test_the_committed_paper_grid_is_complete():
    finished = {r["id"] for r in _committed()}
    missing = [k for k in make_keys("paper") if run_id(k) not in finished]
    assert not missing, f"{len(missing)} runs of the paper grid are not in the results, e.g. {missing[0]}"


# --------------------------------------------------------------------------- the analysis, hand-made records
def _record(algorithm, domain, seed, result, hyper="tuned", kwargs=None, env=None):
    key = {"algorithm": algorithm, "domain": domain, "seed": seed,
           "settings": {"steps": 10, "hyper": hyper, "kwargs": kwargs or {}, "env": env or {}}}
    return {"key": key, "result": result, "elapsed_s": 1.0}


def test_ahead_follows_the_one_rule():
    assert ahead([10.0, 11.0, 12.0], [1.0, 2.0, 3.0]).verdict == "agrees"
    assert ahead([1.0, 2.0, 3.0], [10.0, 11.0, 12.0]).verdict == "disagrees"
    assert ahead([1.0, 5.0, 9.0], [2.0, 4.0, 8.0]).verdict == "not separable"
    assert ahead([500.0] * 3, [500.0] * 3).verdict == "cannot be judged"  # nothing to separate: every run the same
    assert ahead([1.0], [2.0, 3.0]).verdict == "cannot be judged"  # too few seeds


def test_ctrace_is_compared_with_dqn_each_n_step_and_the_best_n_step_of_each_measure():
    def result(greedy, auc):
        return {"greedy_mean": greedy, "online_mean": greedy, "auc": auc}

    groups = {
        (None, "DQN"): [_record("dqn", CARTPOLE, s, result(100.0 + s, 50.0 + s)) for s in range(3)],
        (None, "DQN n=3"): [_record("dqn", CARTPOLE, s, result(300.0 + s, 60.0 + s)) for s in range(3)],
        (None, "DQN n=10"): [_record("dqn", CARTPOLE, s, result(200.0 + s, 90.0 + s)) for s in range(3)],
        (None, "CTraceDQN"): [_record("ctrace_dqn", CARTPOLE, s, result(250.0 + s, 100.0 + s)) for s in range(3)],
    }
    assert best_n_step(groups, "greedy_mean") == "DQN n=3" and best_n_step(groups, "auc") == "DQN n=10"
    rows = comparison_rows(groups, "CTraceDQN", digits=1)
    assert [row[0] for row in rows] == ["CTraceDQN − DQN", "CTraceDQN − DQN n=3", "CTraceDQN − DQN n=10",
                                        "CTraceDQN − best n-step DQN of the measure"]
    greedy, _, auc = rows[-1][1:]
    assert greedy.startswith("-50.0 ± ") and greedy.endswith("disagrees (DQN n=3)")
    assert auc.startswith("+10.0 ± ") and auc.endswith("agrees (DQN n=10)")


def _noisy(algorithm, level, model, seed, greedy):
    return _record(algorithm, NOISY_CARTPOLE, seed, {"greedy_mean": greedy, "online_mean": greedy / 2}, hyper="zoo",
                   env={"noise_model": model, "noise_level": level})


def test_pooled_noise_rows_pair_cells_and_seeds():
    """DQN loses 300 of its noiseless 500 in every noisy run, CTraceDQN 100 of its 500; the row
    pairs the 2 noisy cells x 2 seeds and says so."""
    records = []
    for seed in (0, 1):
        for algorithm, noisy in (("dqn", 200.0 + seed), ("ctrace_dqn", 400.0 - seed)):
            records.append(_noisy(algorithm, 0.0, "proportional", seed, 500.0))
            records += [_noisy(algorithm, 0.08, model, seed, noisy) for model in ("proportional", "normalised")]
    (row,) = pooled_noise_rows(records, digits=1)
    assert row[:3] == ["CTraceDQN (rl-zoo3 CartPole) − DQN (rl-zoo3 CartPole)", 4, "0-1"]
    assert row[3].startswith("+199.0 ± ") and row[4].startswith("+99.5 ± ") and row[5].startswith("+199.0 ± ")
    assert row[5].endswith("agrees") and row[6].startswith("299.5 ± ") and row[7].startswith("100.5 ± ")


def test_noise_cost_takes_every_noiseless_seed_and_names_the_seed_sets():
    """Noiseless DQN: 500 on seeds 0-3, 100 on seeds 4-9 (mean 260); noisy: 200 on seeds 0-3 in two
    cells. Against seeds 0-3 alone the cost would read 300; over every seed it is 60."""
    records = [_record("dqn", CARTPOLE, s, {"greedy_mean": 500.0 if s < 4 else 100.0}, hyper="zoo") for s in range(10)]
    records += [_noisy("dqn", 0.08, model, s, 200.0) for model in ("proportional", "normalised") for s in range(4)]
    (row,) = noise_cost_rows(records, digits=1)
    assert row[0] == "DQN (rl-zoo3 CartPole)" and "(seeds 0-9)" in row[1] and "8 runs: 2 cells, seeds 0-3" in row[2]
    assert row[3].startswith("60.0 ± ") and not math.isnan(float(row[3].split(" ± ")[1]))


def test_trace_learners_are_compared_with_every_dqn_of_their_settings():
    """On the non-Markov problem: CTraceDQN against 1-step and 3-step DQN at the same settings,
    never against a DQN of the other settings."""
    def run(algorithm, hyper, value, n=None):
        return [_record(algorithm, NONMARKOV, s, {"greedy_mean": value + s, "online_mean": value + s}, hyper=hyper,
                        kwargs={"n_steps": n} if n else None) for s in range(3)]

    records = [*run("dqn", "zoo", 0.0), *run("dqn", "zoo", 10.0, n=3), *run("ctrace_dqn", "zoo", 5.0),
               *run("dqn", "sb3", 100.0)]
    groups = grouped(records, NONMARKOV)
    rows = differences(groups, digits=1)
    assert [row[0] for row in rows] == ["CTraceDQN (rl-zoo3 CartPole) − DQN (rl-zoo3 CartPole)",
                                        "CTraceDQN (rl-zoo3 CartPole) − DQN n=3 (rl-zoo3 CartPole)"]
    assert rows[0][1].startswith("+5.0 ± ") and rows[1][1].startswith("-5.0 ± ") and rows[1][1].endswith("disagrees")
