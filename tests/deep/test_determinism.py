"""A deep run repeats bit for bit on one machine: twice in one process, and in a fresh process.

(Across machines it need not: the float sums of a network's forward and backward passes depend on
the CPU's vector instructions, which differ between machines.)"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest
import torch

from benchmarks.deep_ctrace.protocol import CARTPOLE, CTRACE, DQN, hyperparameters
from benchmarks.deep_ctrace.run import run_deep_ctrace

STEPS = 1_200  # past rl-zoo3's learning_starts (1,000) and one 128-step training round


def tiny_key(learner: tuple, seed: int = 3) -> dict:
    algorithm, label, extra = learner
    kwargs = {**hyperparameters(label, CARTPOLE, STEPS), **extra, "train_freq": 64, "gradient_steps": 16}
    return {"algorithm": algorithm, "domain": CARTPOLE, "seed": seed,
            "settings": {"steps": STEPS, "hyper": label, "kwargs": kwargs, "env": {}}}


def without_cpu_time(result: dict) -> dict:
    return {name: value for name, value in result.items() if name != "cpu_s"}


@pytest.fixture
def restores_torch_settings():
    threads, deterministic = torch.get_num_threads(), torch.are_deterministic_algorithms_enabled()
    yield
    torch.set_num_threads(threads)
    torch.use_deterministic_algorithms(deterministic)


@pytest.mark.parametrize("learner", [DQN, CTRACE], ids=["dqn", "ctrace_dqn"])
def test_one_seed_twice_in_one_process_and_in_another_is_identical(learner, restores_torch_settings, tmp_path):
    key = tiny_key(learner)
    first, second = run_deep_ctrace(key), run_deep_ctrace(key)
    code = f"""
        import json, sys
        from benchmarks.deep_ctrace.run import run_deep_ctrace
        json.dump(run_deep_ctrace(json.loads(sys.argv[1])), sys.stdout)
        """
    other = subprocess.run([sys.executable, "-c", textwrap.dedent(code), json.dumps(key)], capture_output=True,
                           text=True, check=True, timeout=600)
    third = json.loads(other.stdout)
    assert without_cpu_time(first) == without_cpu_time(second) == without_cpu_time(third)
    assert first["curve"] != run_deep_ctrace(tiny_key(learner, seed=4))["curve"]  # the seed matters: not vacuous


def test_each_result_records_what_its_determinism_rests_on(restores_torch_settings):
    determinism = run_deep_ctrace(tiny_key(DQN))["determinism"]
    assert determinism["torch"] == torch.__version__ and determinism["torch_threads"] == 1
    assert determinism["deterministic_algorithms"] is True
    assert {"stable_baselines3", "numpy", "gymnasium", "machine"} <= set(determinism)
