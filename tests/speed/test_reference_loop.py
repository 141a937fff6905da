"""The throughput benchmark's hand-written loop does the runner's work: same trials, same table."""

from __future__ import annotations

import pytest

from benchmarks.throughput.reference_loop import check_same_work
from sb3_traces.runner import run_cartpole


@pytest.mark.parametrize("noise_level", [0.0, 0.03, 0.08])
def test_the_hand_loop_reproduces_the_runners_q_learning(noise_level):
    run = run_cartpole("qlearning", seed=2, noise_level=noise_level, temperature=0.05, max_total_steps=20_000,
                       max_trials=10**9, criterion=10**12, max_episode_steps=10**12)
    assert run.trials > 20
    check_same_work(run)


def test_the_check_fails_on_other_work():
    run = run_cartpole("qlearning", seed=2, noise_level=0.03, temperature=0.05, max_total_steps=5_000,
                       max_trials=10**9, criterion=10**12, max_episode_steps=10**12)
    run.settings["noise_level"] = 0.0  # the hand loop then skips the draws the runner made
    with pytest.raises(AssertionError, match="runner's work"):
        check_same_work(run)


@pytest.mark.slow
def test_the_throughput_benchmark_writes_its_report(tmp_path):
    from benchmarks.throughput import measure as throughput

    result = throughput.main(["--scale", "quick", "--out", str(tmp_path)])
    text = (tmp_path / "throughput.md").read_text()
    assert "x hand loop" in text and "worker-hours" in text and result["scale"] == "quick"
    assert (tmp_path / "throughput.png").stat().st_size > 0
