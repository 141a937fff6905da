"""Each experiment's quick scale runs end to end (as the README's main job does), and what its files
say is what the learners give: the raw results equal runs made here directly for the same seeds
(the compiled runner, or ``learn()``), the report's numbers are those results, the exploration rule
chose what the tuning runs say, and rerunning finds every run done and does nothing twice.
No learning outcome is written into these tests: only agreement between two ways of getting it."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

from benchmarks.cartpole import protocol as cartpole
from benchmarks.cartpole import run as cartpole_run
from benchmarks.cartpole.analysis import censored_median
from benchmarks.cartpole.claims import display
from benchmarks.common.experiment_cli import SweepOptions
from benchmarks.common.stats import format_ci
from benchmarks.hexapod import protocol as hexapod
from benchmarks.hexapod import run as hexapod_run
from benchmarks.hexapod.rollouts import WINDOW
from benchmarks.nonmarkov import protocol as nonmarkov
from benchmarks.nonmarkov import run as nonmarkov_run
from benchmarks.nonmarkov.reference import PAYOFF_RANGE, deterministic, memoryless_payoff
from sb3_traces.registry import ALGOS
from sb3_traces.runner import cartpole_robustness, run_cartpole, run_nonmarkov

SERIAL = SweepOptions(workers=1, progress_bar=False)  # in-process: no pool start-up in the test


def _lines(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


def _is_png(path):
    return path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _table_row(report: str, first_cell: str, after: str = "") -> list[str]:
    """The cells of the first Markdown table row starting with ``first_cell`` (after the text ``after``)."""
    for line in report[report.index(after):].splitlines():
        if line.startswith(f"| {first_cell} |"):
            return [cell.strip() for cell in line.strip("|").split("|")]
    raise AssertionError(f"no row {first_cell!r} in the report")


def _first_greedy(table: np.ndarray) -> str:
    return "".join(str(int(np.flatnonzero(row == row.max())[0])) for row in table)


def test_nonmarkov_quick(tmp_path):
    records = nonmarkov_run.run("quick", tmp_path, SERIAL)
    keys, _ = nonmarkov.make_keys("quick")
    assert len(records) == len(keys) == len(_lines(tmp_path / "results.jsonl"))
    report = (tmp_path / "report.md").read_text()
    assert "| random policy | -0.2750 |" in report and "| optimal policy (history-aware) | 1.0000 |" in report
    assert _is_png(tmp_path / "payoff_curves.png")
    payoffs = {}  # (algorithm, seed) -> mean payoff
    for record in records:
        name, seed, result = record["key"]["algorithm"], record["key"]["seed"], record["result"]
        settings = record["key"]["settings"]
        if name in nonmarkov.TABULAR:  # the same run in the compiled runner
            run = run_nonmarkov(name, seed, trials=settings["trials"], **settings["hyper"])
            # the runner sums the rewards as the learner sees them, rounded to float32 (-0.1 is
            # -0.10000000149...), the benchmark as the env gives them: equal to ~1e-9
            assert result["mean_payoff"] == pytest.approx(run.mean_payoff, rel=0, abs=1e-6)
            blocks = run.payoffs.reshape(-1, nonmarkov.BLOCK).mean(axis=1)
            assert result["curve"] == [round(float(b), 4) for b in blocks]
            if isinstance(run.table, np.ndarray):  # a Q-table: the greedy policy is its first maximal action
                assert result["greedy_policy"] == _first_greedy(run.table)
        else:  # SB3's: the fields of one run agree with each other
            assert np.mean(result["curve"]) == pytest.approx(result["mean_payoff"], abs=5e-5)
        assert result["greedy_payoff"] == memoryless_payoff(deterministic(tuple(map(int, result["greedy_policy"]))))
        payoffs[(name, seed)] = result["mean_payoff"]
    names = list(dict.fromkeys(name for name, _ in payoffs))
    seeds = sorted({seed for _, seed in payoffs})
    for seed in seeds:
        assert _table_row(report, str(seed)) == [str(seed), *[f"{payoffs[(n, seed)]:.3f}" for n in names]]
    ci_row = _table_row(report, "**mean ± 95 % CI**")
    # an interval past what a payoff can take (e.g. "0.485 ± 1.493" for a payoff in [-2, 1]) is clipped to it
    assert ci_row[1:] == [format_ci([payoffs[(n, s)] for s in seeds], within=PAYOFF_RANGE) for n in names]
    assert nonmarkov_run.run("quick", tmp_path, SERIAL) == records  # resumed: nothing rerun


class ForwardCounts(gym.Wrapper):
    def __init__(self, env):
        super().__init__(env)
        self.counts = []

    def step(self, action):
        out = self.env.step(action)
        self.counts.append(out[4]["forward_mickeys"])
        return out


def _windows(counts, steps):
    return np.asarray(counts[:steps], dtype=float).reshape(-1, WINDOW).sum(axis=1).tolist()


def _chosen_temperatures(tuning, score, lower_is_better=False):
    """Per learner, the tried T with the best mean score over its tuning runs (ties: the larger T)."""
    by = {}
    for record in tuning:
        temperature = record["key"]["settings"]["hyper"]["temperature"]
        by.setdefault(record["key"]["algorithm"], {}).setdefault(temperature, []).append(score(record))
    sign = -1.0 if lower_is_better else 1.0
    return {name: max(scores, key=lambda t: (sign * np.mean(scores[t]), t)) for name, scores in by.items()}


def test_hexapod_quick(tmp_path):
    records = hexapod_run.run("quick", tmp_path, SERIAL)
    report = (tmp_path / "report.md").read_text()
    assert "The gait under exploration" in report and "## The paper's claims" in report
    assert "How non-Markov are the boxes?" in report and "SB3 deep baselines" in report
    for figure in ("forward_mickeys.png", "sensitivity_online.png", "sensitivity_greedy.png"):
        assert _is_png(tmp_path / figure)
    by_name = {}
    for record in records:
        by_name.setdefault(record["key"]["algorithm"], []).append(record)
    gait, random = by_name["gait"], by_name["random"]
    assert min(g["result"]["online_mean"] for g in gait) > max(r["result"]["online_mean"] for r in random)
    steps = hexapod.SCALES["quick"]["steps"]
    learners = by_name["ctrace"] + by_name["qlearning"]
    assert sorted({round(r["key"]["settings"]["hyper"]["q_init"], 6) for r in learners}) == [0.0, 620.0]  # in every record
    assert {r["key"]["settings"]["protocol"] for r in learners} == {"continuing", "truncated"}
    for record in learners + gait + random + by_name["gait_boltzmann"]:
        assert len(record["result"]["curve"]) == steps // WINDOW
    assert all(len(r["result"]["greedy"]) == len(r["key"]["settings"]["checkpoints"]) for r in learners)
    assert {"markov", "dqn", "ppo", "best_box"} <= set(by_name)
    for record in (by_name["ctrace"][0], by_name["qlearning"][0]):  # again, here, directly through learn()
        settings = record["key"]["settings"]
        limit = {"max_episode_steps": -1} if settings["protocol"] == "continuing" else {}
        env = ForwardCounts(gym.make("Hexapod-v0", **limit, **settings["env"]))
        learner = ALGOS[record["key"]["algorithm"]]
        learner(env, seed=record["key"]["seed"], exploration="boltzmann", **settings["hyper"]).learn(steps)
        assert record["result"]["curve"] == _windows(env.counts, steps), record["key"]
        assert record["result"]["online_mean"] == np.mean(record["result"]["curve"])
    assert hexapod_run.run("quick", tmp_path, SERIAL) == records  # resumed: nothing rerun


def test_cartpole_quick(tmp_path):
    records = cartpole_run.run("quick", tmp_path, SERIAL)
    report = (tmp_path / "report.md").read_text()
    assert "### literal, model 1" in report and "### literal, model 2" in report and "chosen T" in report
    for figure in ("learning_time", "robustness", "readings_learning_time", "readings_robustness"):
        assert _is_png(tmp_path / f"{figure}.png")
    names = {r["key"]["algorithm"] for r in records}
    assert {"boxes_sl", "boxes", "ahc", "qlearning", "ptrace", "qtrace", "ctrace", "dqn"} <= names
    for record in records:
        result, key = record["result"], record["key"]
        assert result["censored"] == (result["trials_to_criterion"] is None) == (result["stopped_by"] != "criterion")
        assert result["stopped_by"] in ("criterion", "max_trials", "max_total_steps")
        assert 0 <= result["robustness"] <= cartpole.RESTARTS and (result["robustness"] == 0 or not result["censored"])
        if key["domain"] == cartpole.DOMAIN:
            caps = key["settings"]
            assert {"learning_rate", "gamma", "q_init", "temperature"} <= set(caps["hyper"])  # every setting explicit
            assert result["steps"] <= caps["max_steps"] and result["trials"] <= caps["max_trials"]
            if result["stopped_by"] == "max_trials":
                assert result["trials"] == caps["max_trials"]
            if result["stopped_by"] == "max_total_steps":
                assert result["steps"] == caps["max_steps"]
    # the exploration rule chose what the tuning runs say (lowest median; ties: the larger T)
    tuning = _lines(tmp_path / "tuning.jsonl")
    by = {}
    for record in tuning:
        by.setdefault(record["key"]["algorithm"], {}).setdefault(
            record["key"]["settings"]["hyper"]["temperature"], []).append(cartpole.tuning_score(record))
    chosen = {name: min(scores, key=lambda t: (np.median(scores[t]), -t)) for name, scores in by.items()}
    primary = _lines(tmp_path / "results.jsonl")  # the literal reading from random starts, at the chosen T
    assert {r["key"]["settings"]["reading"] for r in primary} == {"literal"}
    assert {r["key"]["settings"]["env"]["start_state"] for r in primary} == {"random"}
    for record in primary:
        name = record["key"]["algorithm"]
        assert record["key"]["settings"]["hyper"]["temperature"] == chosen.get(name, cartpole.UNUSED_TEMPERATURE)
    # one noisy cell of every tabular learner again, here, straight through the compiled runner
    level = cartpole.SCALES["quick"]["levels"]["proportional"][-1]
    header = _table_row(report, "noise", after="### literal, model 1")
    time_row = _table_row(report, f"{level:.1%}", after="### literal, model 1")
    for name in cartpole.LEARNERS:
        cell = [r for r in primary if r["key"]["algorithm"] == name
                and r["key"]["settings"]["env"]["noise_model"] == "proportional"
                and r["key"]["settings"]["env"]["noise_level"] == level]
        assert sorted(r["key"]["seed"] for r in cell) == list(cartpole.SCALES["quick"]["seeds"]), name
        for record in cell:
            s, seed = record["key"]["settings"], record["key"]["seed"]
            noise = {k: v for k, v in s["env"].items() if k != "start_state"}
            run = run_cartpole(name, seed, **noise, start_state="random", criterion=cartpole.CRITERION,
                               max_trials=s["max_trials"], max_total_steps=s["max_steps"], **s["hyper"])
            robustness = 0 if run.censored else cartpole_robustness(
                run, name, cartpole.ROBUSTNESS_SEED + seed, **noise, restarts=cartpole.RESTARTS,
                criterion=cartpole.CRITERION)
            direct = {"trials_to_criterion": run.trials_to_criterion, "censored": run.censored,
                      "stopped_by": run.stopped_by, "trials": run.trials, "steps": run.steps, "robustness": robustness}
            assert {k: v for k, v in record["result"].items() if k != "cpu_s"} == direct, f"{name} seed {seed}"
        assert time_row[header.index(display(name))] == censored_median([r["result"] for r in cell]).text()
    # the readings differ only in the noise: at 0 % each variant run equals its primary twin
    check = next(line for line in report.splitlines() if line.startswith("Check: at 0 %"))
    same, compared = (int(w) for w in check.split("reading is the same task; ")[1].split(" variant")[0].split(" of "))
    assert compared > 0 and same == compared
    assert cartpole_run.run("quick", tmp_path, SERIAL) == records  # resumed: nothing rerun


@pytest.mark.slow
def test_reproduce_quick_writes_the_summary(tmp_path):
    from benchmarks import reproduce

    reproduce.main(["--scale", "quick", "--out", str(tmp_path), "--workers", "1", "--no-progress"])
    report = (tmp_path / "REPORT.md").read_text()
    assert all(f"## {n}." in report for n in (1, 2, 3, 4))
    assert report.split("\n\n")[1].startswith("**Quick scale: a check that the pipeline runs, not evidence.**")
    assert report.count("| claim | measured | verdict |") == 1 and "| claim | reading, model |" not in report
    assert "m the initial Q as a multiple of r / (1 - γ)" in report  # the hexapod's settings, defined
    files = {path: path.read_bytes() for path in tmp_path.rglob("*.jsonl")}

    # --only with --report-only: nothing runs, the other experiments' records still make the summary
    reproduce.main(["--scale", "quick", "--out", str(tmp_path), "--only", "nonmarkov", "--report-only", "--no-progress"])
    again = (tmp_path / "REPORT.md").read_text()
    assert {path: path.read_bytes() for path in tmp_path.rglob("*.jsonl")} == files
    assert again.splitlines()[3:] == report.splitlines()[3:]  # all but the header's date and timing
