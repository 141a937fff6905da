"""The ``sb3-traces`` command: train writes the domain scalars, enjoy replays and records, errors
are one line in user terms with exit status 2."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image

from sb3_traces import CTrace
from sb3_traces.cli import main
from tests.ecosystem.events import custom_scalar_charts, load_run, scalars
from tests.ecosystem.tiny_envs import register_test_envs


def gif_length_in_frames(path, fps: int) -> float:
    """Total display time of a GIF in frames of 1/fps s (Pillow merges identical consecutive frames
    into one longer frame, so counting images would undercount)."""
    image = Image.open(path)
    total_ms = 0.0
    for index in range(image.n_frames):
        image.seek(index)
        total_ms += image.info["duration"]
    return total_ms * fps / 1000.0


def _run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


@pytest.fixture(scope="module")
def ctrace_nonmarkov(tmp_path_factory):
    """``sb3-traces train ctrace NonMarkov-v0 --timesteps 2000 --tensorboard-log DIR``, run once."""
    root = tmp_path_factory.mktemp("train")
    argv = ["train", "ctrace", "NonMarkov-v0", "--timesteps", "2000", "--tensorboard-log", str(root / "tb"),
            "--save", str(root / "model"), "--seed", "0", "-v", "0", "--q-histogram-every", "500"]
    assert main(argv) == 0
    return root


def test_train_writes_the_custom_scalars_and_q_histograms(ctrace_nonmarkov):
    run = load_run(ctrace_nonmarkov / "tb")
    payoff = scalars(run, "nonmarkov/payoff_per_trial")
    running = scalars(run, "nonmarkov/mean_payoff_so_far")
    # 2000 steps = 1000 two-step trials = 10 windows of 100 trials
    assert [step for step, _ in payoff] == [200 * (i + 1) for i in range(10)]
    assert all(-2.0 <= value <= 1.0 for _, value in payoff + running)
    assert running[-1][1] == pytest.approx(sum(value for _, value in payoff) / len(payoff), abs=1e-6)
    assert [event.step for event in run.Histograms("q_table/values")] == [500, 1000, 1500, 2000, 2000]
    assert "rollout/ep_rew_mean" in run.Tags()["scalars"]  # SB3's own scalars still there
    assert custom_scalar_charts(run) == {
        "sb3-traces": {"payoff per trial": ["nonmarkov/payoff_per_trial", "nonmarkov/mean_payoff_so_far"]}
    }


def test_train_saves_a_model_that_loads(ctrace_nonmarkov):
    model = CTrace.load(ctrace_nonmarkov / "model.zip")
    assert model.q_table.shape == (4, 2)
    assert model.num_timesteps == 2000


def test_enjoy_reads_the_algorithm_from_the_file(ctrace_nonmarkov, capsys):
    status, out, _ = _run(capsys, "enjoy", str(ctrace_nonmarkov / "model"), "NonMarkov-v0", "--episodes", "4")
    assert status == 0
    assert [line.split(":")[0] for line in out.splitlines()] == [f"episode {i}" for i in range(1, 5)]
    assert all("length 2" in line for line in out.splitlines())


def test_enjoy_records_a_gif_frame_per_step(ctrace_nonmarkov, capsys, tmp_path):
    gif = tmp_path / "run.gif"
    status, out, _ = _run(capsys, "enjoy", str(ctrace_nonmarkov / "model.zip"), "NonMarkov-v0", "--episodes", "2", "--record", str(gif))
    assert status == 0
    assert "wrote 6 frames" in out  # reset + 2 steps, twice
    assert gif_length_in_frames(gif, fps=2) == pytest.approx(6)  # NonMarkov-v0 renders at 2 fps


def test_enjoy_gif_falls_back_to_matplotlib_without_imageio(ctrace_nonmarkov, capsys, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "imageio.v3", None)  # `import imageio.v3` now raises ImportError
    gif = tmp_path / "fallback.gif"
    status, _, _ = _run(capsys, "enjoy", str(ctrace_nonmarkov / "model.zip"), "NonMarkov-v0", "--episodes", "1", "--record", str(gif))
    assert status == 0
    assert gif_length_in_frames(gif, fps=2) == pytest.approx(3)


def test_enjoy_on_the_hexapod_reports_mickeys_and_records(tmp_path, capsys):
    assert main(["train", "qlearning", "Hexapod-v0", "-n", "200", "--save", str(tmp_path / "hex"), "-v", "0"]) == 0
    capsys.readouterr()
    status, out, _ = _run(capsys, "enjoy", str(tmp_path / "hex"), "Hexapod-v0", "--episodes", "1", "--max-steps", "5",
                          "--record", str(tmp_path / "hex.gif"))
    assert status == 0
    assert "length 5" in out and "mickeys per 100 steps" in out
    assert gif_length_in_frames(tmp_path / "hex.gif", fps=3) == pytest.approx(6, abs=0.1)  # 3 fps: 333 ms


def test_log_every_steps_dumps_sb3_logs_within_long_episodes(tmp_path):
    """The hexapod's 1000-step episodes would leave SB3's episode-counted dumps empty in a short run."""
    argv = ["train", "ctrace", "Hexapod-v0", "-n", "600", "--log-every-steps", "200", "--tensorboard-log",
            str(tmp_path / "tb"), "--save", str(tmp_path / "m"), "-v", "0"]
    assert main(argv) == 0
    assert [step for step, _ in scalars(load_run(tmp_path / "tb"), "trace/non_policy_share")] == [200, 400, 600]


def test_train_an_sb3_algorithm_by_name_with_the_same_scalars(tmp_path, capsys):
    argv = ["train", "ppo", "NonMarkov-v0", "-n", "400", "--tensorboard-log", str(tmp_path / "tb"), "--save",
            str(tmp_path / "ppo"), "-v", "0", "--hyperparams", "n_steps=200", "batch_size=100", "n_epochs=1"]
    status, out, _ = _run(capsys, *argv)
    assert status == 0 and "trained PPO on NonMarkov-v0" in out
    assert [step for step, _ in scalars(load_run(tmp_path / "tb"), "nonmarkov/payoff_per_trial")] == [200, 400]
    # an SB3 model does not record its algorithm: enjoy asks for it, then runs
    status, _, err = _run(capsys, "enjoy", str(tmp_path / "ppo"), "NonMarkov-v0")
    assert status == 2 and "pass --algo" in err
    assert _run(capsys, "enjoy", str(tmp_path / "ppo"), "NonMarkov-v0", "--algo", "ppo", "--episodes", "1")[0] == 0


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["train", "ctrac", "NonMarkov-v0"], "unknown algorithm 'ctrac'; known: a2c, "),
        (["train", "ctrace", "NonMarkof-v0"], "unknown env id 'NonMarkof-v0'. Did you mean NonMarkov-v0"),
        (["train", "ctrace", "NonMarkov-v0", "--hyperparams", "temperature=-1"], "temperature must be > 0"),
        (["train", "ctrace", "NonMarkov-v0", "--hyperparams", "temprature=1"], "unexpected keyword argument 'temprature'"),
        (["train", "ctrace", "NonMarkov-v0", "--hyperparams", "temperature"], "key=value"),
        (["train", "ctrace", "PuddleWorld-v0"], "DiscretizeObservation(env, bins=...), or use the tabular form of this package's envs: 'Hexapod-v0' for 'HexapodContinuous-v0', 'HexapodPhysics-v0' for 'HexapodPhysicsContinuous-v0', 'NoisyCartPoleBoxes-v0' for 'NoisyCartPole-v0', 'PuddleWorldGrid-v0' for 'PuddleWorld-v0' (the pole-and-cart's gives the 162 BOXES of pole.c). (on the command line: --discretize BINS)"),
        (["train", "ctrace", "NoisyCartPole-v0", "--discretize", "6"], "infinite low bound; pass low=..."),
        (["train", "sac", "NonMarkov-v0"], "cannot build SAC on NonMarkov-v0"),
        (["train", "ctrace", "NoisyCartPoleBoxes-v0", "--env-kwargs", "reward_mode='never'"], "reward_mode must be"),
        (["train", "ctrace", "NonMarkov-v0", "--env-kwargs", "foo=1"], "unexpected keyword argument 'foo'"),
        (["train", "ctrace", "NonMarkov-v0", "--timesteps", "0"], "--timesteps must be a positive"),
        (["train", "ctrace", "NonMarkov-v0", "--log-every-steps", "0"], "--log-every-steps must be at least 1"),
        (["enjoy", "no_such_model.zip", "NonMarkov-v0"], "no saved model at no_such_model.zip"),
        (["enjoy", "m.zip", "NonMarkov-v0", "--record", "run.png"], "--record must end in .gif or .mp4"),
        (["enjoy", "m.zip", "Nope-v0"], "unknown env id 'Nope-v0'"),
        (["bench", "no_such_benchmark"], "no benchmark 'no_such_benchmark'"),
    ],
)
def test_user_errors_are_one_line_and_exit_2(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # nothing may be written, and ./benchmarks is absent
    Path("benchmarks").mkdir()
    status, _, err = _run(capsys, *argv)
    assert status == 2
    assert message in err
    assert len(err.strip().splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["benchmarks"]
    if "unknown algorithm" in message:
        assert all(name in err for name in ("ctrace", "ptrace", "qtrace", "qlearning", "dqn", "ppo"))


def test_discretize_puts_a_box_env_in_front_of_a_table(tmp_path, capsys):
    argv = ["train", "ctrace", "PuddleWorld-v0", "-n", "300", "--discretize", "5", "--save", str(tmp_path / "puddle"), "-v", "0"]
    assert main(argv) == 0
    assert CTrace.load(tmp_path / "puddle.zip").q_table.shape == (25, 4)  # 5 x 5 bins, 4 actions
    capsys.readouterr()
    status, out, _ = _run(capsys, "enjoy", str(tmp_path / "puddle"), "PuddleWorld-v0", "--discretize", "5", "--max-steps", "20")
    assert status == 0 and out.count("episode") == 3
    status, _, err = _run(capsys, "enjoy", str(tmp_path / "puddle"), "PuddleWorld-v0")  # without the same bins
    assert status == 2 and "trained on observations Discrete(25)" in err


def test_discretize_with_edges_for_an_unbounded_box(tmp_path):
    argv = ["train", "qlearning", "NoisyCartPole-v0", "-n", "200", "--discretize", "3", "--discretize-low", "-2.4", "-3", "-0.21", "-3",
            "--discretize-high", "2.4", "3", "0.21", "3", "--save", str(tmp_path / "cp"), "-v", "0"]
    assert main(argv) == 0
    from sb3_traces import QLearning

    assert QLearning.load(tmp_path / "cp.zip").q_table.shape == (81, 2)


def test_enjoy_on_another_env_than_the_model_s_is_refused(ctrace_nonmarkov, capsys):
    status, _, err = _run(capsys, "enjoy", str(ctrace_nonmarkov / "model"), "Hexapod-v0")
    assert status == 2 and "trained on observations Discrete(4)" in err and "Hexapod-v0 has Discrete(1024)" in err


def test_a_learner_refusing_the_env_s_data_stops_with_one_line_and_status_1(tmp_path, capsys):
    status, _, err = _run(capsys, "train", "boxes", "NonMarkov-v0", "-n", "100", "--save", str(tmp_path / "b"), "-v", "0")
    assert status == 1
    assert "training BOXES on NonMarkov-v0 stopped after" in err and "BOXES cannot learn from" in err
    assert not (tmp_path / "b.zip").exists()


def test_enjoy_record_needs_an_env_that_renders(ctrace_nonmarkov, capsys, tmp_path):
    register_test_envs()
    status, _, err = _run(capsys, "enjoy", str(ctrace_nonmarkov / "model"), "EcoNoRender-v0", "--record", str(tmp_path / "x.gif"))
    assert status == 2 and "cannot render to an image" in err


def test_the_console_script_exits_non_zero_on_an_unknown_algorithm():
    script = Path(sys.executable).with_name("sb3-traces")
    command = [str(script)] if script.exists() else [sys.executable, "-m", "sb3_traces.cli"]
    result = subprocess.run([*command, "train", "nope", "NonMarkov-v0"], capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert "unknown algorithm 'nope'" in result.stderr and "ctrace" in result.stderr


@pytest.mark.parametrize("command", ["train", "enjoy", "bench"])
def test_help_explains_each_command(command, capsys):
    with pytest.raises(SystemExit) as exit_:
        main([command, "--help"])
    assert exit_.value.code == 0
    assert command in capsys.readouterr().out


def test_top_level_help_lists_every_command(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    assert all(name in out for name in ("train", "enjoy", "bench", "emulator"))


def test_no_command_prints_help_and_exits_2(capsys):
    assert main([]) == 2
    assert "commands" in capsys.readouterr().out


def test_bench_lists_and_runs_scripts(tmp_path, capsys):
    folder = tmp_path / "benchmarks"
    folder.mkdir()
    (folder / "with_main.py").write_text('"""Has a main."""\ndef main(argv):\n    print("main got", argv)\n    return 3\n')
    (folder / "plain.py").write_text('"""A plain script."""\nimport sys\nif __name__ == "__main__":\n    print("argv", sys.argv[1:])\n')
    (folder / "_helper.py").write_text("def main(argv):\n    pass\n")
    (folder / "shared_module.py").write_text('"""Imported by the scripts, not one itself."""\nX = 1\n')
    status, out, _ = _run(capsys, "bench", "--dir", str(folder))
    assert status == 0
    assert [line.split()[0] for line in out.splitlines()] == ["plain", "with_main"]
    assert "Has a main." in out
    status, out, _ = _run(capsys, "bench", "--dir", str(folder), "with_main", "--runs", "2")
    assert (status, out.strip()) == (3, "main got ['--runs', '2']")
    status, out, _ = _run(capsys, "bench", "--dir", str(folder), "plain", "-x")
    assert (status, out.strip()) == (0, "argv ['-x']")
    package = folder / "experiment"
    package.mkdir()
    (package / "__init__.py").write_text('"""An experiment package."""\n')
    (package / "__main__.py").write_text('import sys\nprint("package argv", sys.argv[1:])\n')
    status, out, _ = _run(capsys, "bench", "--dir", str(folder))
    assert [line.split()[0] for line in out.splitlines()] == ["experiment", "plain", "with_main"]
    assert "An experiment package." in out
    status, out, _ = _run(capsys, "bench", "--dir", str(folder), "experiment", "--runs", "2")
    assert (status, out.strip()) == (0, "package argv ['--runs', '2']")


def test_emulator_passes_every_argument_to_its_command_line(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["emulator", "--help"])
    assert exit_.value.code == 0
    assert "usage: sb3-traces emulator" in capsys.readouterr().out


def test_enjoy_records_an_mp4_video(ctrace_nonmarkov, capsys, tmp_path):
    imageio = pytest.importorskip("imageio")
    pytest.importorskip("imageio_ffmpeg")
    video = tmp_path / "run.mp4"
    status, out, _ = _run(capsys, "enjoy", str(ctrace_nonmarkov / "model"), "NonMarkov-v0", "--episodes", "2", "--record", str(video), "--fps", "4")
    assert status == 0 and "wrote 6 frames" in out
    reader = imageio.get_reader(video)
    assert reader.count_frames() == 6 and reader.get_meta_data()["fps"] == 4


@pytest.mark.parametrize("env_id", ["NonMarkov-v0", "Hexapod-v0"])
def test_train_gives_the_python_api_s_table_for_the_same_settings(tmp_path, env_id):
    """`sb3-traces train ctrace ENV --seed 4 -n 3000` and `CTrace(ENV, seed=4).learn(3000)`: the same
    defaults (the env's discount, the scale-free exploration), the same table."""
    argv = ["train", "ctrace", env_id, "-n", "3000", "--seed", "4", "--save", str(tmp_path / "m"), "-v", "0",
            "--no-progress-bar"]
    assert main(argv) == 0
    trained = CTrace.load(tmp_path / "m.zip")
    api = CTrace(env_id, seed=4).learn(3000)
    assert trained.gamma == api.gamma
    assert (trained.q_table == api.q_table).all()
    assert trained.q_table.any()


def test_train_prints_a_table_every_tenth_of_the_run_not_every_few_episodes(tmp_path, capsys):
    status, out, _ = _run(capsys, "train", "ctrace", "NonMarkov-v0", "-n", "4000", "--save", str(tmp_path / "m"),
                          "--no-progress-bar")
    assert status == 0
    assert out.count("total_timesteps") == 10  # 2,000 two-step trials: per-episode logs would be 20 tables
    assert "training CTrace on NonMarkov-v0 for 4,000 steps with the class defaults" in out
