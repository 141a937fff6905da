"""The tutorial's showcase does what the tutorial says: ``sb3-traces train ctrace NonMarkov-v0
--timesteps 20000 --seed 1`` ends at the optimum, whose greedy return is 1 from either start."""

from __future__ import annotations

import pytest

from sb3_traces import CTrace
from sb3_traces.cli import main
from sb3_traces.envs.nonmarkov import A, B, C, D

SHOWN = "sb3-traces train ctrace NonMarkov-v0 --timesteps 20000 --seed 1 --tensorboard-log runs"


@pytest.mark.slow
def test_the_shown_seed_finds_the_non_markov_optimum(tmp_path, monkeypatch):
    from tests.docs.test_readme import REPO

    assert SHOWN in (REPO / "docs/tutorials.md").read_text()
    monkeypatch.chdir(tmp_path)
    assert main(["train", "ctrace", "NonMarkov-v0", "--timesteps", "20000", "--seed", "1", "-v", "0",
                 "--no-progress-bar"]) == 0
    model = CTrace.load(tmp_path / "ctrace_NonMarkov-v0.zip")
    greedy = {state: int(model.predict(state, deterministic=True)[0]) for state in (A, B, C, D)}
    assert (greedy[A], greedy[B]) == (0, 1) and greedy[C] == 0 and greedy[D] == 0  # A->C->+1, B->D->+1
