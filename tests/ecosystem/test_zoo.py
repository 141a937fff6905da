"""rl-zoo3 integration: train/enjoy/optimize through rl-zoo3's own scripts, and the shipped defaults.

Anything that imports rl-zoo3 runs in a subprocess: importing it replaces gymnasium's TimeLimit for
the whole process, which must not leak into the rest of the test session.
"""

from __future__ import annotations

import importlib
import importlib.util
import json
import subprocess
import sys
import textwrap

import gymnasium as gym
import numpy as np
import pytest

from sb3_traces.registry import TABULAR_ALGOS
from sb3_traces.zoo import _option_value, with_our_defaults
from sb3_traces.zoo.hyperparams import for_algorithm, module_name
from sb3_traces.zoo.samplers import SAMPLERS, convert_tabular_params
from tests.ecosystem.events import load_run, scalars

# find_spec, not importorskip: importing rl-zoo3 here would patch TimeLimit for the whole session
if importlib.util.find_spec("rl_zoo3") is None:
    pytest.skip("rl-zoo3 is not installed (pip install 'sb3-traces[zoo]')", allow_module_level=True)
optuna = pytest.importorskip("optuna")


def _zoo(code: str, cwd, timeout: int = 300) -> subprocess.CompletedProcess:
    """Run ``code`` (which may call ``sb3_traces.zoo.main``) in a fresh interpreter."""
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], cwd=cwd, capture_output=True, text=True, timeout=timeout
    )


def test_train_saves_a_ctrace_model_and_enjoy_loads_it(tmp_path):
    result = _zoo(
        """
        from sb3_traces.zoo import main
        assert main(["train", "--algo", "ctrace", "--env", "Hexapod-v0", "-n", "3000", "--seed", "0",
                     "-tb", "tb", "--eval-freq", "-1", "--verbose", "0"]) == 0
        assert main(["enjoy", "--algo", "ctrace", "--env", "Hexapod-v0", "--no-render", "-n", "1000"]) == 0
        """,
        tmp_path,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    assert "Loading hyperparameters from: sb3_traces.zoo.hyperparams.ctrace" in result.stdout
    model_path = tmp_path / "logs" / "ctrace" / "Hexapod-v0_1" / "Hexapod-v0.zip"
    assert f"Loading {model_path.relative_to(tmp_path)}" in result.stdout  # enjoy found train's model
    assert "Episode Reward" in result.stdout  # enjoy ran the 1000-step (time-limited) episode

    from sb3_traces import CTrace

    model = CTrace.load(model_path)
    assert model.num_timesteps == 3000
    # the shipped settings are the class defaults: the env's declared discount, the scale-free exploration
    assert (model.gamma, model.temperature, model.q_init) == (0.9, "auto", "optimistic")
    assert np.any(model.q_table != model.initial_value)
    # the shipped settings put the hexapod's own curve on TensorBoard
    points = scalars(load_run(tmp_path / "tb"), "hexapod/mickeys_per_100_steps")
    assert [step for step, _ in points] == [100 * (i + 1) for i in range(30)]


def test_one_short_optimize_trial_runs(tmp_path):
    result = _zoo(
        """
        from sb3_traces.zoo import main
        assert main(["train", "--algo", "ctrace", "--env", "NonMarkov-v0", "-n", "1000", "-optimize",
                     "--n-trials", "1", "--n-evaluations", "1", "--eval-episodes", "10", "--no-optim-plots",
                     "--seed", "0", "--verbose", "0"]) == 0
        """,
        tmp_path,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    assert "Trial 0 finished with value" in result.stderr + result.stdout
    reports = list((tmp_path / "logs" / "ctrace").glob("report_NonMarkov-v0_1-trials-1000-*.csv"))
    assert len(reports) == 1
    header = reports[0].read_text().splitlines()[0]
    assert {"params_learning_rate", "params_one_minus_gamma", "params_relative_temperature"} <= set(header.split(","))


ERROR_CASES = [
    (["train", "--algo", "ctrac", "--env", "NonMarkov-v0"], "invalid choice: 'ctrac'"),
    (["train", "--algo", "ctrace", "--env", "NonMarkof-v0"], "Did you mean NonMarkov-v0"),
    (["fly"], "unknown command 'fly'; use one of: train, enjoy"),
]


def test_unknown_algorithm_env_or_command_exit_2_with_a_message(tmp_path):
    result = _zoo(
        f"""
        import contextlib, io, json
        from sb3_traces.zoo import main
        outcomes = []
        for args, _ in {ERROR_CASES!r}:
            err = io.StringIO()
            with contextlib.redirect_stderr(err):
                status = main(args)
            outcomes.append((status, err.getvalue()))
        print(json.dumps(outcomes))
        """,
        tmp_path,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    outcomes = json.loads(result.stdout.strip().splitlines()[-1])
    for (args, message), (status, err) in zip(ERROR_CASES, outcomes):
        assert status == 2, (args, err)
        assert message in err
    assert "'ctrace'" in outcomes[0][1] and "'ppo'" in outcomes[0][1]  # rl-zoo3's choices include ours
    assert not (tmp_path / "logs").exists()


# ----------------------------------------------------------------------------- no rl-zoo3 import below
def test_our_defaults_are_added_only_when_missing():
    assert with_our_defaults("train", ["--algo", "ctrace"]) == ["--algo", "ctrace", "--conf-file", "sb3_traces.zoo.hyperparams.ctrace"]
    assert with_our_defaults("train", ["--algo=qtrace", "-conf", "mine.yml"]) == ["--algo=qtrace", "-conf", "mine.yml"]
    assert with_our_defaults("train", ["--algo", "ppo"]) == ["--algo", "ppo"]
    assert with_our_defaults("enjoy", ["--algo", "ptrace"]) == ["--algo", "ptrace", "--folder", "logs"]
    assert with_our_defaults("enjoy", ["--algo", "ptrace", "-f", "runs"]) == ["--algo", "ptrace", "-f", "runs"]
    assert _option_value(["--env", "A", "--env=B"], "--env") == "B"


@pytest.mark.parametrize("algo", sorted(TABULAR_ALGOS))
def test_every_tabular_algorithm_has_a_hyperparams_module_and_a_sampler(algo):
    module = importlib.import_module(module_name(algo))
    envs = {"NoisyCartPoleBoxes-v0", "default"} if algo in ("boxes", "boxes_sl") else {"Hexapod-v0", "NonMarkov-v0", "default"}
    assert set(module.hyperparams) >= envs | {f"sb3_traces/{env_id}" for env_id in envs - {"default"}}
    assert algo in SAMPLERS


def test_no_shipped_hyperparams_for_other_algorithms():
    with pytest.raises(ValueError, match="no shipped rl-zoo3 hyper-parameters for 'ppo'; known: ahc, boxes, boxes_sl, ctrace"):
        module_name("ppo")


def test_this_test_process_never_imports_rl_zoo3():
    assert "rl_zoo3" not in sys.modules


def test_hyperparams_hand_out_fresh_copies():
    """rl-zoo3 deletes keys from the entry it reads; a second read must still see them."""
    table = for_algorithm("ctrace")
    entry = table["Hexapod-v0"]
    del entry["n_timesteps"], entry["callback"]
    assert {"n_timesteps", "callback"} <= set(table["Hexapod-v0"])


def _envs_of(algo: str) -> list[str]:
    return [env_id for env_id in for_algorithm(algo) if "/" not in env_id and env_id != "default"]


# every env (with C-Trace) and every algorithm (on its first env): entries are built the same way
# for every algorithm, from its own defaults plus the env's run and exploration settings
SHIPPED_ENTRIES = sorted({("ctrace", env_id) for env_id in _envs_of("ctrace")} | {(a, _envs_of(a)[0]) for a in TABULAR_ALGOS})


@pytest.mark.parametrize(("algo", "env_id"), SHIPPED_ENTRIES)
def test_every_shipped_entry_builds_its_model_and_callbacks(algo, env_id):
    entry = for_algorithm(algo)[env_id]
    entry.pop("n_timesteps")
    callbacks = []
    for spec in entry.pop("callback"):
        name, kwargs = next(iter(spec.items())) if isinstance(spec, dict) else (spec, {})
        module, _, class_name = name.rpartition(".")
        callbacks.append(getattr(importlib.import_module(module), class_name)(**kwargs))
    env = gym.make(env_id, **_emulated_port(env_id))
    model = TABULAR_ALGOS[algo](env, seed=0, **entry)
    model.learn(20, callback=callbacks)
    assert model.num_timesteps == 20


def _emulated_port(env_id: str) -> dict:
    """``HexapodSerial-v0`` needs a board: the in-process emulator, plugged in as ``hexapod://zoo-test``."""
    if env_id != "HexapodSerial-v0":
        return {}
    from sb3_traces.hardware.emulator import HexapodEmulator
    from sb3_traces.hardware.urlhandler.protocol_hexapod import plug

    plug("zoo-test", HexapodEmulator(time_scale=50.0, seed=0))
    return {"port": "hexapod://zoo-test", "mouse": "hexapod://zoo-test/mouse", "control_period": 0.001}


def test_sampler_gives_constructor_keywords():
    trial = optuna.trial.FixedTrial({"learning_rate": 0.3, "one_minus_gamma": 0.01, "relative_temperature": 0.2})
    params = SAMPLERS["ctrace"](trial, n_actions=0, n_envs=1, additional_args={})
    assert params == {"learning_rate": 0.3, "gamma": pytest.approx(0.99), "relative_temperature": 0.2}
    assert convert_tabular_params({"one_minus_gamma": 0.1, "temperature": 1.0}) == {"gamma": pytest.approx(0.9), "temperature": 1.0}


@pytest.mark.parametrize("algo", sorted(SAMPLERS))
def test_sampled_values_at_the_range_ends_are_accepted_by_the_constructor(algo):
    """A TPE/random sampler can reach either end of each range; both must pass the constructor's checks."""
    env_id = next(env_id for env_id in for_algorithm(algo) if "/" not in env_id and env_id != "default")
    for end in ("low", "high"):
        study = optuna.create_study(sampler=_RangeEndSampler(end))
        params = SAMPLERS[algo](study.ask(), 0, 1, {})
        model = TABULAR_ALGOS[algo](env_id, seed=0, **params)
        model.learn(10)


class _RangeEndSampler(optuna.samplers.BaseSampler):
    """Suggests the low (or high) end of every float range; the high end of a range is open in
    optuna, so it suggests the largest float below it."""

    def __init__(self, end: str) -> None:
        self.end = end

    def infer_relative_search_space(self, study, trial):
        return {}

    def sample_relative(self, study, trial, search_space):
        return {}

    def sample_independent(self, study, trial, param_name, distribution):
        return distribution.low if self.end == "low" else distribution.high


def test_the_shipped_table_hands_out_copies_however_it_is_read():
    table = for_algorithm("ctrace")
    for entry in [table["Hexapod-v0"], table.get("Hexapod-v0"), dict(table.items())["Hexapod-v0"],
                  next(iter(table.values()))]:
        entry.clear()  # rl-zoo3 deletes keys of the entry it reads
    assert table["Hexapod-v0"]["n_timesteps"] > 0 and all(table.values())
