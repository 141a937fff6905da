"""The deep trace learners through rl-zoo3 (shipped settings, DQN's optuna space) and the CLI.

rl-zoo3 runs in a subprocess: importing it patches gymnasium's TimeLimit for the whole process."""

from __future__ import annotations

import importlib
import importlib.util
import subprocess
import sys
import textwrap

import gymnasium as gym
import pytest

from sb3_traces import CTraceDQN, PTraceDQN
from sb3_traces.cli import main as cli_main
from sb3_traces.registry import DEEP_TRACE_ALGOS
from sb3_traces.zoo import with_our_defaults
from sb3_traces.zoo.hyperparams import module_name
from sb3_traces.ctrace_dqn.zoo_settings import RL_ZOO_DQN

needs_zoo = pytest.mark.skipif(importlib.util.find_spec("rl_zoo3") is None, reason="rl-zoo3 is not installed")


def _zoo(code: str, cwd) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], cwd=cwd, capture_output=True, text=True, timeout=300)


@needs_zoo
def test_zoo_trains_with_the_shipped_settings_and_enjoy_loads_the_model(tmp_path):
    result = _zoo(
        """
        from sb3_traces.zoo import main
        assert main(["train", "--algo", "ctrace_dqn", "--env", "CartPole-v1", "-n", "600", "--seed", "0",
                     "--eval-freq", "-1", "--verbose", "0", "-params", "gradient_steps:4", "learning_starts:100"]) == 0
        assert main(["enjoy", "--algo", "ctrace_dqn", "--env", "CartPole-v1", "--no-render", "-n", "200"]) == 0
        """,
        tmp_path,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    assert "Loading hyperparameters from: sb3_traces.zoo.hyperparams.ctrace_dqn" in result.stdout
    model = CTraceDQN.load(tmp_path / "logs" / "ctrace_dqn" / "CartPole-v1_1" / "CartPole-v1.zip")
    assert model.num_timesteps == 768  # three rollouts of train_freq = 256 steps
    assert (model.lr_schedule(1.0), model.train_freq.frequency, model.target_update_interval) == (2.3e-3, 256, 10)
    assert model.policy.net_arch == [256, 256]


@needs_zoo
def test_zoo_trains_lunar_lander_with_rl_zoo3s_own_dqn_settings(tmp_path):
    result = _zoo(
        """
        from sb3_traces.zoo import main
        assert main(["train", "--algo", "ctrace_dqn", "--env", "LunarLander-v3", "-n", "64", "--seed", "0",
                     "--eval-freq", "-1", "--verbose", "0"]) == 0
        """,
        tmp_path,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    model = CTraceDQN.load(tmp_path / "logs" / "ctrace_dqn" / "LunarLander-v3_1" / "LunarLander-v3.zip")
    tuned = RL_ZOO_DQN["LunarLander-v3"]
    assert (model.num_timesteps, model.lr_schedule(1.0), model.batch_size, model.gradient_steps) == (
        64, tuned["learning_rate"], tuned["batch_size"], tuned["gradient_steps"])
    assert (model.target_update_interval, model.exploration_final_eps, model.policy.net_arch) == (
        tuned["target_update_interval"], tuned["exploration_final_eps"], [256, 256])


@needs_zoo
def test_one_short_optimize_trial_searches_dqns_space(tmp_path):
    result = _zoo(
        """
        from sb3_traces.zoo import main
        assert main(["train", "--algo", "ctrace_dqn", "--env", "CartPole-v1", "-n", "300", "-optimize",
                     "--n-trials", "1", "--n-evaluations", "1", "--eval-episodes", "2", "--no-optim-plots",
                     "--seed", "0", "--verbose", "0"]) == 0
        """,
        tmp_path,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    reports = list((tmp_path / "logs" / "ctrace_dqn").glob("report_CartPole-v1_1-trials-300-*.csv"))
    assert len(reports) == 1 and "params_target_update_interval" in reports[0].read_text().splitlines()[0]


@pytest.mark.parametrize("algo", sorted(DEEP_TRACE_ALGOS))
def test_every_shipped_entry_builds_its_model(algo):
    module = importlib.import_module(module_name(algo))
    for env_id in module.hyperparams:
        if env_id == "default" or "/" in env_id:
            continue
        entry = module.hyperparams[env_id]  # a fresh copy
        entry.pop("n_timesteps"), entry.pop("callback", None)
        batch_size = entry["batch_size"]
        model = DEEP_TRACE_ALGOS[algo](env=gym.make(env_id), seed=0, device="cpu", **entry)
        assert model.batch_size == batch_size
    assert "HexapodContinuous-v0" not in module.hyperparams or algo == "ctrace_dqn"


def test_zoo_gets_our_conf_file():
    assert with_our_defaults("train", ["--algo", "ctrace_dqn"])[-2:] == ["--conf-file", "sb3_traces.zoo.hyperparams.ctrace_dqn"]


def test_cli_trains_saves_and_enjoys_without_naming_the_algorithm(tmp_path, capsys):
    path = str(tmp_path / "model")
    assert cli_main(["train", "ctrace_dqn", "CartPole-v1", "--timesteps", "400", "--seed", "0", "--save", path,
                     "--hyperparams", "learning_starts=100", "horizon=8", "--verbose", "0"]) == 0
    model = CTraceDQN.load(path)
    assert model.horizon == 8 and model.learning_starts == 100  # --hyperparams over the shipped settings
    assert (model.lr_schedule(1.0), model.train_freq.frequency, model.policy.net_arch) == (2.3e-3, 256, [256, 256])
    assert cli_main(["enjoy", path + ".zip", "CartPole-v1", "--episodes", "1"]) == 0
    assert "episode 1: return" in capsys.readouterr().out


def test_cli_runs_the_zoo_entry_and_its_length(monkeypatch):
    """With no --timesteps, ``sb3-traces train`` runs what rl-zoo3 would: the entry's settings and
    run length (the default entry, SB3's DQN defaults, for an env without one)."""
    from sb3_traces.zoo.hyperparams import deep_settings

    runs = []
    monkeypatch.setattr(CTraceDQN, "learn", lambda self, total, **kwargs: runs.append((total, self.batch_size)) or self)
    monkeypatch.setattr(CTraceDQN, "save", lambda self, path: None)
    assert cli_main(["train", "ctrace_dqn", "CartPole-v1", "--verbose", "0", "--no-progress-bar"]) == 0
    assert cli_main(["train", "ctrace_dqn", "MountainCar-v0", "--verbose", "0", "--no-progress-bar"]) == 0
    assert cli_main(["train", "ctrace_dqn", "FrozenLake-v1", "--verbose", "0", "--no-progress-bar"]) == 0
    assert runs == [(50_000, 64), (120_000, 128), (100_000, 32)]
    assert deep_settings("ptrace_dqn", "sb3_traces/NonMarkov-v0") == deep_settings("ptrace_dqn", "NonMarkov-v0")
    with pytest.raises(ValueError, match="not a deep trace learner"):
        deep_settings("ctrace", "NonMarkov-v0")


def test_cli_names_the_fix_for_a_bad_hyperparameter(capsys):
    assert cli_main(["train", "ptrace_dqn", "CartPole-v1", "--hyperparams", "horizon=5"]) == 2
    assert "use horizon=None" in capsys.readouterr().err
    assert PTraceDQN is DEEP_TRACE_ALGOS["ptrace_dqn"]
