"""The ``sb3-traces`` command: train, replay, benchmark, and run the hardware emulator.

::

    sb3-traces train ctrace Hexapod-v0 --timesteps 20000 --tensorboard-log runs
    sb3-traces train dqn NonMarkov-v0 --timesteps 20000 --hyperparams learning_starts=100
    sb3-traces enjoy ctrace_Hexapod-v0.zip Hexapod-v0 --record walk.gif
    sb3-traces bench                      # lists the benchmark scripts
    sb3-traces emulator --help            # the servo-board emulator's own options

Every algorithm of ``sb3_traces.ALGOS`` trains by name, SB3's too. A training run logs the
domain's own learning curve and (tabular learners) Q-table histograms to TensorBoard
(:func:`sb3_traces.callbacks.env_metric_callbacks`). Mistakes a user can make (unknown algorithm
or env id, a bad hyper-parameter, a missing file) print one line saying what to do and exit with
status 2; nothing is trained or written then. A learner that refuses a running env's data (a NaN
reward, BOXES given a success signal) stops the run with one line and status 1, saving nothing.

Entry points of other parts, loaded only when their sub-command runs:

- ``bench NAME``: ``benchmarks/NAME.py`` (``--dir``, else in the working directory, else beside
  the package in a source checkout) should define ``main(argv: list[str] | None) -> int | None``.
  If it defines no ``main``, it runs as a script (``__main__``, ``sys.argv`` = the arguments).
  The benchmarks are not part of the installed package (a wheel has only ``sb3_traces``): without
  a checkout, ``bench`` says in one line how to get one.
- ``emulator``: ``sb3_traces.hardware.serve_pty.main(argv: list[str] | None) -> int | None``.
"""

from __future__ import annotations

import argparse
import ast
import importlib.util
import sys
from pathlib import Path
from typing import Any, Sequence

#: help text of each sub-command (also its ``--help`` description)
DESCRIPTIONS = {
    "train": "Train an algorithm (ours or SB3's, by name) on a registered env and save the model.",
    "enjoy": "Run a saved model on an env, print each episode's return, optionally record a GIF or video.",
    "bench": "Run one of the benchmark scripts of a source checkout (benchmarks/NAME.py); without NAME, list them.",
    "emulator": "Serve the emulated hexapod servo board and mouse on pseudo-terminals; options are its own.",
}

EPILOG = """examples:
  sb3-traces train ctrace Hexapod-v0 --timesteps 20000 --tensorboard-log runs
  sb3-traces train ppo NonMarkov-v0 --timesteps 20000
  sb3-traces enjoy ctrace_Hexapod-v0.zip Hexapod-v0 --record walk.gif
  sb3-traces bench
  tensorboard --logdir runs

`sb3-traces COMMAND --help` explains each command's options."""


#: ``log_interval`` that never dumps per episode (the CLI logs every N steps instead)
NO_EPISODE_LOGS = 10**12


class UserError(Exception):
    """A mistake in what the user asked for; the message says what to do instead (exit status 2)."""


class TrainingError(Exception):
    """A learner refused the data of a run that had started, e.g. BOXES given a success signal
    (exit status 1; nothing is saved)."""


# --------------------------------------------------------------------------- checks
def check_env_id(env_id: str) -> str:
    """``env_id`` if gymnasium knows it (after ``import sb3_traces`` registered ours), else a
    :class:`UserError` suggesting close ids and listing this package's envs."""
    from sb3_traces.envs.registration import check_env_id as check_registered

    try:
        return check_registered(env_id)
    except ValueError as error:
        raise UserError(str(error)) from None


def resolve_algorithm(name: str) -> type:
    """The class registered as ``name`` in ``sb3_traces.ALGOS``, else a :class:`UserError` listing them."""
    from sb3_traces.registry import get_algorithm

    try:
        return get_algorithm(name)
    except ValueError as error:
        raise UserError(str(error)) from None


def parse_key_values(pairs: Sequence[str] | None, what: str) -> dict[str, Any]:
    """``["temperature=0.5", "exploration=epsilon_greedy"]`` -> ``{"temperature": 0.5, ...}``
    (values read as Python literals, else kept as strings)."""
    result: dict[str, Any] = {}
    for pair in pairs or []:
        key, sep, text = pair.partition("=")
        if not sep or not key:
            raise UserError(f"{what} must be given as key=value (e.g. temperature=0.5), got {pair!r}")
        try:
            result[key] = ast.literal_eval(text)
        except (ValueError, SyntaxError):
            result[key] = text
    return result


def _env_slug(env_id: str) -> str:
    return env_id.replace("/", "-")


def env_factory(args: argparse.Namespace, env_id: str, **extra_kwargs: Any) -> Any:
    """A function making one env: ``gym.make(env_id, **--env-kwargs)``, wrapped in
    ``DiscretizeObservation`` with ``--discretize`` (for a Box observation in front of a table).
    The first env is made at once, so a bad keyword or bin count is a :class:`UserError` here."""
    import gymnasium as gym

    env_kwargs = {**parse_key_values(args.env_kwargs, "--env-kwargs"), **extra_kwargs}

    def make() -> gym.Env:
        env = gym.make(env_id, **env_kwargs)
        if args.discretize is not None:
            from sb3_traces.envs import DiscretizeObservation

            env = DiscretizeObservation(env, bins=args.discretize, low=args.discretize_low, high=args.discretize_high)
        return env

    try:
        first = make()
    except (TypeError, ValueError) as error:
        given = f" --discretize {args.discretize}" if args.discretize is not None else ""
        raise UserError(f"cannot make {env_id} with env kwargs {env_kwargs}{given}: {error}") from None
    made = [first]

    def factory() -> gym.Env:
        return made.pop() if made else make()

    return factory


# --------------------------------------------------------------------------- train
def train(args: argparse.Namespace) -> int:
    """``sb3-traces train ALGO ENV``: build, learn with the domain callbacks, save."""
    from stable_baselines3.common.env_util import make_vec_env

    from sb3_traces.callbacks import env_metric_callbacks
    from sb3_traces.recommended import recommendation
    from sb3_traces.registry import DEEP_TRACE_ALGOS, TABULAR_ALGOS
    from sb3_traces.zoo.hyperparams import deep_settings

    algorithm = resolve_algorithm(args.algo)
    env_id = check_env_id(args.env)
    tabular = algorithm in TABULAR_ALGOS.values()
    recommended = recommendation(env_id)
    n_timesteps, shipped = recommended.n_timesteps, recommended.hyperparams if tabular else {}
    if algorithm in DEEP_TRACE_ALGOS.values():  # the settings rl-zoo3 gets (DQN's tuned ones on the cart-poles)
        n_timesteps, shipped = deep_settings(args.algo.lower(), env_id)
    hyperparams = {**shipped, **parse_key_values(args.hyperparams, "--hyperparams")}
    if args.timesteps is None:
        args.timesteps = n_timesteps
    if args.timesteps < 1:
        raise UserError(f"--timesteps must be a positive number of steps, got {args.timesteps}")
    if args.n_envs < 1:
        raise UserError(f"--n-envs must be at least 1, got {args.n_envs}")
    if args.log_every_steps is not None and args.log_every_steps < 1:
        raise UserError(f"--log-every-steps must be at least 1, got {args.log_every_steps}")
    make_env = env_factory(args, env_id)
    # one env: a plain Env, so the algorithm wraps it as it would its own (ours: the lean VecEnv)
    env = make_env() if args.n_envs == 1 else make_vec_env(make_env, n_envs=args.n_envs, seed=args.seed)
    common = dict(seed=args.seed, tensorboard_log=args.tensorboard_log, verbose=args.verbose, **hyperparams)
    try:
        if tabular:
            model = algorithm(env, **common)
        else:
            model = algorithm(args.policy, env, **common)
    except (TypeError, ValueError, AssertionError) as error:  # SB3 asserts its supported spaces
        env.close()
        hint = " (on the command line: --discretize BINS)" if "DiscretizeObservation" in str(error) else ""
        raise UserError(f"cannot build {algorithm.__name__} on {env_id}: {error}{hint}") from None
    callbacks = env_metric_callbacks(
        env_id, model_has_q_table=hasattr(model, "q_table"), q_histogram_every=args.q_histogram_every
    )
    # a log table every N steps (ten per run by default) rather than one every few episodes: on
    # the non-Markov problem's 2-step trials per-episode logs would be thousands of tables
    log_every = args.log_every_steps or max(1, args.timesteps // 10)
    from stable_baselines3.common.callbacks import LogEveryNTimesteps

    callbacks.append(LogEveryNTimesteps(log_every))
    learn_kwargs: dict[str, Any] = {"log_interval": NO_EPISODE_LOGS if args.log_interval is None else args.log_interval}
    if args.verbose:
        settings = ", ".join(f"{k}={v!r}" for k, v in sorted(hyperparams.items())) or "the class defaults"
        print(f"training {algorithm.__name__} on {env_id} for {args.timesteps:,} steps with {settings}; "
              f"a log table every {log_every:,} steps")
    try:
        model.learn(
            args.timesteps,
            callback=callbacks,
            tb_log_name=args.tb_log_name or f"{algorithm.__name__}_{_env_slug(env_id)}",
            progress_bar=not args.no_progress_bar,
            **learn_kwargs,
        )
    except ValueError as error:  # the learners' checks (a NaN reward, BOXES given a success signal, ...)
        model.get_env().close()
        raise TrainingError(f"training {algorithm.__name__} on {env_id} stopped after {model.num_timesteps} steps: {error}") from None
    save_path = args.save or f"{args.algo.lower()}_{_env_slug(env_id)}"
    model.save(save_path)
    model.get_env().close()
    print(f"trained {algorithm.__name__} on {env_id} for {model.num_timesteps} steps; saved to {_zip(save_path)}")
    if args.tensorboard_log:
        print(f"watch it with: tensorboard --logdir {args.tensorboard_log}")
    return 0


def _zip(path: str) -> str:
    return path if path.endswith(".zip") else f"{path}.zip"


# --------------------------------------------------------------------------- enjoy
def load_model(path: str, algo: str | None) -> Any:
    """Load a saved model; the algorithm is read from the file for ours (without unpickling
    anything: :func:`~sb3_traces.common.saved_by.read_saved_by`), else given by ``algo``."""
    from sb3_traces.common.saved_by import read_saved_by
    from sb3_traces.registry import DEEP_TRACE_ALGOS, TABULAR_ALGOS

    file = Path(path)
    if not file.is_file() and Path(_zip(path)).is_file():
        file = Path(_zip(path))
    if not file.is_file():
        raise UserError(f"no saved model at {path} (train one with: sb3-traces train ALGO ENV --save {path})")
    if algo is not None:
        algorithm = resolve_algorithm(algo)
    else:
        try:
            saved_by, _ = read_saved_by(file)
        except ValueError as error:
            raise UserError(str(error)) from None
        by_class_name = {cls.__name__: cls for cls in (*TABULAR_ALGOS.values(), *DEEP_TRACE_ALGOS.values())}
        if saved_by not in by_class_name:
            from sb3_traces.registry import ALGOS

            raise UserError(
                f"{file} was not saved by one of sb3_traces' learners, so its algorithm is not "
                f"recorded in it: pass --algo (one of {', '.join(sorted(ALGOS))})"
            )
        algorithm = by_class_name[saved_by]
    try:
        return algorithm.load(file, device="cpu")
    except (ValueError, KeyError) as error:
        raise UserError(f"cannot load {file} as {algorithm.__name__}: {error}") from None


def enjoy(args: argparse.Namespace) -> int:
    """``sb3-traces enjoy MODEL ENV``: run episodes, print returns, optionally record frames."""
    env_id = check_env_id(args.env)
    if args.episodes < 1 or args.max_steps < 1:
        raise UserError(f"--episodes and --max-steps must be at least 1, got {args.episodes} and {args.max_steps}")
    recorder = animation_writer(args.record) if args.record else None
    model = load_model(args.model, args.algo)
    render = {}
    if args.record:
        render_modes = _render_modes(env_id)
        if "rgb_array" not in render_modes:
            raise UserError(f"{env_id} cannot render to an image (its render modes: {render_modes or 'none'}); drop --record")
        render = {"render_mode": "rgb_array"}
    env = env_factory(args, env_id, **render)()
    if env.observation_space != model.observation_space or env.action_space != model.action_space:
        env.close()
        raise UserError(
            f"{args.model} was trained on observations {model.observation_space} and actions {model.action_space}; "
            f"{env_id} has {env.observation_space} and {env.action_space}: enjoy it on the env (and --discretize) it was trained with"
        )
    frames: list[Any] = []
    for episode in range(args.episodes):
        obs, _ = env.reset(seed=None if args.seed is None else args.seed + episode)
        total, length, mickeys, done = 0.0, 0, 0.0, False
        if recorder:
            frames.append(env.render())
        while not done and length < args.max_steps:
            action, _ = model.predict(obs, deterministic=not args.stochastic)
            obs, reward, terminated, truncated, info = env.step(action)
            total, length, done = total + float(reward), length + 1, terminated or truncated
            mickeys += info.get("forward_mickeys", 0)
            if recorder:
                frames.append(env.render())
        extra = f", {100.0 * mickeys / length:.1f} mickeys per 100 steps" if "forward_mickeys" in info else ""
        print(f"episode {episode + 1}: return {total:g}, length {length}{extra}")
    env.close()
    if recorder:
        fps = args.fps or env.metadata.get("render_fps") or 30
        recorder(frames, args.record, int(fps))
        print(f"wrote {len(frames)} frames to {args.record}")
    return 0


def _render_modes(env_id: str) -> list[str]:
    """The render modes an env class declares (its ``metadata``), without building it."""
    import gymnasium as gym
    from gymnasium.envs.registration import load_env_creator

    entry_point = gym.spec(env_id).entry_point
    creator = load_env_creator(entry_point) if isinstance(entry_point, str) else entry_point
    return list(getattr(creator, "metadata", {}).get("render_modes", []))


def animation_writer(path: str) -> Any:
    """A function ``write(frames, path, fps)`` for ``path``'s format (``.gif``, ``.mp4``), checked
    before any episode runs so a missing writer fails fast."""
    suffix = Path(path).suffix.lower()
    if suffix == ".gif":
        return write_gif
    if suffix in (".mp4", ".webm", ".avi"):
        try:
            import imageio  # noqa: F401
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise UserError(f"writing {suffix} needs imageio and imageio-ffmpeg: pip install imageio imageio-ffmpeg") from None
        return write_video
    raise UserError(f"--record must end in .gif or .mp4 (got {path!r})")


def write_gif(frames: Sequence[Any], path: str, fps: int) -> None:
    """Write RGB frames as a looping GIF: with imageio if installed, else matplotlib's Pillow writer."""
    import numpy as np

    try:
        import imageio.v3 as iio
    except ImportError:
        iio = None
    if iio is not None:
        iio.imwrite(path, np.stack(frames), duration=1000.0 / fps, loop=0)
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import ArtistAnimation, PillowWriter

    height, width = np.asarray(frames[0]).shape[:2]
    figure = plt.figure(figsize=(width / 100, height / 100), dpi=100)
    axes = figure.add_axes((0, 0, 1, 1))
    axes.set_axis_off()
    artists = [[axes.imshow(frame, animated=True)] for frame in frames]
    ArtistAnimation(figure, artists, interval=1000.0 / fps).save(path, writer=PillowWriter(fps=fps))
    plt.close(figure)


def write_video(frames: Sequence[Any], path: str, fps: int) -> None:
    """Write RGB frames as a video with imageio's ffmpeg writer."""
    import imageio

    imageio.mimwrite(path, list(frames), fps=fps, macro_block_size=1)


# --------------------------------------------------------------------------- bench / emulator
#: a file every benchmarks folder of this project has (a folder named ``benchmarks`` beside an
#: installed package may be another project's)
BENCHMARKS_MARKER = "reproduce.py"


def benchmarks_dir(explicit: str | None) -> Path:
    """Where the benchmark scripts are: ``--dir``, else ``./benchmarks``, else the source checkout's
    (beside the package). An installed wheel has none: the error says how to get a checkout."""
    if explicit:
        if Path(explicit).is_dir():
            return Path(explicit)
        raise UserError(f"--dir {explicit}: no such folder")
    candidates = [Path.cwd() / "benchmarks", Path(__file__).resolve().parents[1] / "benchmarks"]
    for candidate in candidates:
        if (candidate / BENCHMARKS_MARKER).is_file():
            return candidate
    raise UserError(
        "the benchmarks are not installed with the package: clone the sb3-traces repository"
        f"{_source_url()} and run `sb3-traces bench` (or `python -m benchmarks.NAME`) in the checkout, or pass --dir PATH"
    )


def _source_url() -> str:
    """`` (URL)`` of the package's source repository, if its metadata names one, else ``""``."""
    from importlib import metadata

    try:
        urls = metadata.metadata("sb3-traces").get_all("Project-URL") or []
    except metadata.PackageNotFoundError:
        return ""
    for entry in urls:
        label, _, url = entry.partition(",")
        if label.strip().lower() in ("source", "repository", "homepage"):
            return f" ({url.strip()})"
    return ""


def _scripts(folder: Path) -> dict[str, Path]:
    """The runnable scripts of ``folder``: modules defining ``main`` or a ``__main__`` block (not the
    helper modules they share), and packages with a ``__main__.py`` (by their ``__init__.py``)."""
    scripts = {}
    for path in sorted(folder.glob("*.py")):
        source = path.read_text()
        if not path.stem.startswith("_") and (_defines_main(path) or "__main__" in source):
            scripts[path.stem] = path
    for path in sorted(folder.glob("*/__main__.py")):
        if not path.parent.name.startswith("_") and (path.parent / "__init__.py").is_file():
            scripts[path.parent.name] = path.parent / "__init__.py"
    return dict(sorted(scripts.items()))


def _description(path: Path) -> str:
    """The first sentence of the script's module docstring (``common/docstrings.py``)."""
    from sb3_traces.common.docstrings import first_sentence

    try:
        return first_sentence(ast.get_docstring(ast.parse(path.read_text())))
    except SyntaxError:
        return ""


def _defines_main(path: Path) -> bool:
    tree = ast.parse(path.read_text())
    return any(isinstance(node, ast.FunctionDef) and node.name == "main" for node in tree.body)


def bench(args: argparse.Namespace) -> int:
    """``sb3-traces bench [NAME] [ARGS...]``: list the scripts, or run ``NAME`` with ``ARGS``: its
    ``main(ARGS)`` if it defines one, else the script itself as ``__main__`` (``sys.argv`` = ARGS)."""
    import runpy

    folder = benchmarks_dir(args.dir)
    scripts = _scripts(folder)
    if args.name is None:
        if not scripts:
            print(f"no benchmark scripts in {folder}")
        for name, path in scripts.items():
            print(f"{name:24s} {_description(path)}")
        return 0
    if args.name not in scripts:
        raise UserError(f"no benchmark {args.name!r} in {folder}; available: {', '.join(scripts) or 'none'}")
    path = scripts[args.name]
    sys.path.insert(0, str(folder.parent))  # so that ``from benchmarks.common.stats import ...`` works
    saved_argv = sys.argv
    try:
        if path.name == "__init__.py":  # a package: its ``__main__.py``, as ``python -m`` runs it
            sys.argv = [str(path.parent), *args.args]
            runpy.run_path(str(path.parent), run_name="__main__")
            return 0
        if _defines_main(path):
            spec = importlib.util.spec_from_file_location(f"{folder.name}.{args.name}", path)
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
            return int(module.main(list(args.args)) or 0)
        sys.argv = [str(path), *args.args]
        runpy.run_path(str(path), run_name="__main__")
        return 0
    finally:
        sys.argv = saved_argv
        sys.path.remove(str(folder.parent))


#: ``module:function`` of the emulator's command line, called as ``function(argv)``
EMULATOR_ENTRY = "sb3_traces.hardware.serve_pty:main"


def emulator(args: argparse.Namespace) -> int:
    """``sb3-traces emulator [ARGS...]``: hand the arguments to the emulator's command line
    (:data:`EMULATOR_ENTRY`: serve the emulated board and mouse on pseudo-terminals)."""
    import importlib

    module_name, function_name = EMULATOR_ENTRY.split(":")
    try:
        entry = getattr(importlib.import_module(module_name), function_name)
    except (ImportError, AttributeError) as error:
        raise UserError(
            f"the hardware emulator's command line {EMULATOR_ENTRY} is not available ({error}); "
            "use sb3_traces.hardware.emulator.HexapodEmulator from Python"
        ) from None
    saved_argv, sys.argv = sys.argv, ["sb3-traces emulator", *args.args]  # its --help names this command
    try:
        return int(entry(list(args.args)) or 0)
    finally:
        sys.argv = saved_argv


# --------------------------------------------------------------------------- parser
class AlgorithmNames:
    """The names ``train`` takes, as its help shows them: read from the registry only when the help
    is printed (the registry imports torch and SB3, which ``sb3-traces --help`` does without)."""

    def __str__(self) -> str:
        from sb3_traces.registry import DEEP_TRACE_ALGOS, SB3_ALGOS, TABULAR_ALGOS

        return f"{', '.join([*TABULAR_ALGOS, *DEEP_TRACE_ALGOS])}, or SB3's {', '.join(SB3_ALGOS)}"


def build_parser() -> argparse.ArgumentParser:
    """The ``sb3-traces`` argument parser (one sub-parser per command)."""
    parser = argparse.ArgumentParser(
        prog="sb3-traces",
        description="Actual-return RL (P-Trace, Q-Trace, C-Trace; Pendrith & Ryan 1996) for Stable-Baselines3.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", title="commands")

    env_options = argparse.ArgumentParser(add_help=False)
    env_options.add_argument("--env-kwargs", nargs="+", metavar="KEY=VALUE", help="env constructor keywords, e.g. noise_level=0.04")
    env_options.add_argument(
        "--discretize", type=int, default=None, metavar="BINS",
        help="bin a Box observation into BINS per dimension (sb3_traces.envs.DiscretizeObservation), for tabular learners",
    )
    env_options.add_argument("--discretize-low", type=float, nargs="+", default=None, metavar="LOW", help="lower bin edges (needed where the Box is unbounded)")
    env_options.add_argument("--discretize-high", type=float, nargs="+", default=None, metavar="HIGH", help="upper bin edges (needed where the Box is unbounded)")

    p = commands.add_parser("train", help=DESCRIPTIONS["train"], description=DESCRIPTIONS["train"], parents=[env_options])
    algo = p.add_argument("algo", metavar="ALGO", help="algorithm name: %(known)s")
    algo.known = AlgorithmNames()
    p.add_argument("env", metavar="ENV", help="gymnasium env id, e.g. Hexapod-v0, NonMarkov-v0, NoisyCartPoleBoxes-v0")
    p.add_argument(
        "-n", "--timesteps", type=int, default=None,
        help="environment steps to train (default: the env's recommended run, sb3_traces.recommended, or for the deep trace learners their rl-zoo3 entry's; else 20000)",
    )
    p.add_argument("--seed", type=int, default=None, help="seed of the env and the learner (default: random)")
    p.add_argument("--tensorboard-log", metavar="DIR", default=None, help="write TensorBoard event files under DIR")
    p.add_argument("--tb-log-name", default=None, help="TensorBoard run name (default: <Algorithm>_<ENV>)")
    p.add_argument("--save", metavar="PATH", default=None, help="where to save the model (default: ./<algo>_<ENV>.zip)")
    p.add_argument("--n-envs", type=int, default=1, help="parallel envs (tabular: one shared table, one trace set each)")
    p.add_argument(
        "--hyperparams", nargs="+", metavar="KEY=VALUE",
        help="constructor keywords, e.g. temperature=0.5 gamma=0.9 (over the env's recommended settings; for the deep trace learners over their rl-zoo3 entry's)",
    )
    p.add_argument("--policy", default="MlpPolicy", help="policy of SB3's algorithms (tabular learners use their table)")
    p.add_argument(
        "--log-interval", type=int, default=None,
        help="also dump the logs every this many episodes (SB3's own unit; default: never, see --log-every-steps)",
    )
    p.add_argument(
        "--log-every-steps", type=int, default=None, metavar="N",
        help="print (and log) a table every N steps (default: ten tables per run)",
    )
    p.add_argument("--q-histogram-every", type=int, default=1_000, help="steps between Q-table histograms (tabular)")
    p.add_argument("--no-progress-bar", action="store_true", help="hide the progress bar")
    p.add_argument("-v", "--verbose", type=int, default=1, help="0 silent, 1 training tables (default 1)")
    p.set_defaults(run=train)

    p = commands.add_parser("enjoy", help=DESCRIPTIONS["enjoy"], description=DESCRIPTIONS["enjoy"], parents=[env_options])
    p.add_argument("model", metavar="MODEL", help="a model saved by `sb3-traces train` or model.save(...)")
    p.add_argument("env", metavar="ENV", help="the env id to run it on")
    p.add_argument("--algo", default=None, help="the model's algorithm (read from the file for sb3_traces' learners)")
    p.add_argument("--episodes", type=int, default=3, help="episodes to run (default 3)")
    p.add_argument("--max-steps", type=int, default=10_000, help="cap on each episode's steps (default 10000)")
    p.add_argument("--stochastic", action="store_true", help="sample actions instead of the greedy ones")
    p.add_argument("--record", metavar="PATH", default=None, help="write the frames to PATH (.gif, or .mp4 with imageio-ffmpeg)")
    p.add_argument("--fps", type=int, default=None, help="frames per second of the recording (default: the env's)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode (default 0)")
    p.set_defaults(run=enjoy)

    p = commands.add_parser("bench", help=DESCRIPTIONS["bench"], description=DESCRIPTIONS["bench"])
    p.add_argument("name", metavar="NAME", nargs="?", default=None, help="benchmark script name (omit to list them)")
    p.add_argument("args", metavar="ARGS", nargs=argparse.REMAINDER, help="arguments for the script")
    p.add_argument("--dir", default=None, help="folder of the benchmark scripts (default: ./benchmarks)")
    p.set_defaults(run=bench)

    p = commands.add_parser(
        "emulator", help=DESCRIPTIONS["emulator"], description=DESCRIPTIONS["emulator"], add_help=False
    )
    p.add_argument("args", metavar="ARGS", nargs=argparse.REMAINDER, help="arguments for the emulator (try --help)")
    p.set_defaults(run=emulator)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``sb3-traces`` console script; returns the exit status."""
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["emulator"]:  # every later argument, --help included, is the emulator's own
        args = argparse.Namespace(command="emulator", args=argv[1:], run=emulator)
    else:
        args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return args.run(args)
    except UserError as error:
        print(f"sb3-traces {args.command}: error: {error}", file=sys.stderr)
        return 2
    except TrainingError as error:
        print(f"sb3-traces {args.command}: error: {error}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
