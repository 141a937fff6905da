"""rl-zoo3 integration (optional extra ``zoo``): train, tune and replay our algorithms with rl-zoo3.

::

    python -m sb3_traces.zoo train --algo ctrace --env Hexapod-v0 -n 20000
    python -m sb3_traces.zoo train --algo ctrace --env NonMarkov-v0 -n 5000 -optimize --n-trials 20
    python -m sb3_traces.zoo enjoy --algo ctrace --env Hexapod-v0 --no-render -n 1000

:func:`register_with_zoo` adds every learner of ``sb3_traces.registry.LEARNERS`` to rl-zoo3's
``ALGOS``: the tabular ones with their optuna samplers (:mod:`sb3_traces.zoo.samplers`, read off each
class) in its ``HYPERPARAMS_SAMPLER``/``HYPERPARAMS_CONVERTER``, the deep trace learners
(``ctrace_dqn``, ``ptrace_dqn``) with DQN's sampler (they take every DQN hyper-parameter; their
``normalize``, ``frame_stack`` and replay buffer work as DQN's); :func:`main` then runs rl-zoo3's
own ``train`` or ``enjoy`` with every rl-zoo3 option. For our algorithms it supplies two defaults
rl-zoo3 cannot know: ``--conf-file sb3_traces.zoo.hyperparams.<algo>`` (settings per env, see
:mod:`sb3_traces.zoo.hyperparams`) and, for ``enjoy``, ``--folder logs`` (where ``train`` saved,
instead of rl-zoo3's hub download folder). Anything you pass yourself wins.

Nothing here imports rl-zoo3 until :func:`register_with_zoo` runs: importing rl-zoo3 replaces
gymnasium's ``TimeLimit`` with its patched version for the whole process (``rl_zoo3.gym_patches``),
so it stays out of ``import sb3_traces``.

What rl-zoo3's ExperimentManager assumes, and how our learners meet it: it builds
``ALGOS[algo](env=VecEnv, tensorboard_log=..., seed=..., verbose=..., device=..., **hyperparams)``
(our classes take that keyword form; ``device`` is ignored: tables live in main memory); it turns
``learning_rate`` into a schedule (a constant one from a number; avoid ``lin_<x>``: it ends at
beta = 0, outside (0, 1]); ``normalize`` and ``frame_stack`` must stay unset (a normalised or
stacked observation is not a table row); there is no replay buffer to save; evaluation and
optuna's pruning use SB3's ``EvalCallback``, i.e. greedy ``predict``.
"""

from __future__ import annotations

import sys
from types import ModuleType
from typing import Callable, Sequence

from sb3_traces.envs.registration import check_env_id
from sb3_traces.registry import DEEP_TRACE_ALGOS, TABULAR_ALGOS
from sb3_traces.zoo.hyperparams import OUR_ALGOS, module_name
from sb3_traces.zoo.samplers import SAMPLERS, convert_tabular_params

#: rl-zoo3 scripts this wrapper runs
COMMANDS = ("train", "enjoy")

USAGE = f"""usage: python -m sb3_traces.zoo {{train,enjoy}} [rl-zoo3 options]

Runs rl-zoo3's own train/enjoy with sb3_traces' tabular algorithms ({', '.join(TABULAR_ALGOS)})
and deep ones ({', '.join(DEEP_TRACE_ALGOS)}) added beside rl-zoo3's. Examples:
  python -m sb3_traces.zoo train --algo ctrace --env Hexapod-v0 -n 20000
  python -m sb3_traces.zoo train --algo ctrace --env NonMarkov-v0 -n 5000 -optimize --n-trials 10
  python -m sb3_traces.zoo enjoy --algo ctrace --env Hexapod-v0 --no-render -n 1000
  python -m sb3_traces.zoo train --algo ctrace_dqn --env CartPole-v1
`python -m sb3_traces.zoo train --help` lists every rl-zoo3 option."""


def register_with_zoo() -> ModuleType:
    """Import rl-zoo3 and add our algorithms and their samplers to its registries (idempotent).

    :return: the ``rl_zoo3`` module
    :raises ImportError: rl-zoo3 or optuna is missing, naming the extra to install
    """
    try:
        import rl_zoo3
        import rl_zoo3.hyperparams_opt as zoo_hyperparams
    except ImportError as error:
        raise ImportError(
            f"the rl-zoo3 integration needs rl-zoo3 and optuna ({error}): pip install 'sb3-traces[zoo]'"
        ) from error
    rl_zoo3.utils.ALGOS.update(OUR_ALGOS)
    for name, sampler in SAMPLERS.items():
        zoo_hyperparams.HYPERPARAMS_SAMPLER[name] = sampler
        zoo_hyperparams.HYPERPARAMS_CONVERTER[name] = convert_tabular_params
    for name in DEEP_TRACE_ALGOS:
        zoo_hyperparams.HYPERPARAMS_SAMPLER[name] = zoo_hyperparams.HYPERPARAMS_SAMPLER["dqn"]
        zoo_hyperparams.HYPERPARAMS_CONVERTER[name] = zoo_hyperparams.HYPERPARAMS_CONVERTER["dqn"]
    return rl_zoo3


def _option_value(args: Sequence[str], *names: str) -> str | None:
    """The value of the last ``--name value`` / ``--name=value`` among ``args``, or None."""
    value = None
    for index, arg in enumerate(args):
        for name in names:
            if arg == name and index + 1 < len(args):
                value = args[index + 1]
            elif arg.startswith(name + "="):
                value = arg[len(name) + 1 :]
    return value


def with_our_defaults(command: str, args: Sequence[str]) -> list[str]:
    """``args`` plus the defaults rl-zoo3 lacks for our algorithms (see the module docstring)."""
    args = list(args)
    algo = _option_value(args, "--algo")
    if algo not in OUR_ALGOS:
        return args
    if command == "train" and _option_value(args, "-conf", "--conf-file") is None:
        args += ["--conf-file", module_name(algo)]
    if command == "enjoy" and _option_value(args, "-f", "--folder") is None:
        args += ["--folder", "logs"]
    return args


def _zoo_script(command: str) -> Callable[[], None]:
    if command == "train":
        from rl_zoo3.train import train

        return train
    from rl_zoo3.enjoy import enjoy

    return enjoy


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``python -m sb3_traces.zoo``: ``train`` or ``enjoy`` with rl-zoo3's options.

    :param argv: the arguments after the program name (default: ``sys.argv[1:]``)
    :return: the exit status (rl-zoo3's argparse exits with 2 on a bad option, e.g. an unknown
        ``--algo``, listing the valid ones)
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(USAGE)
        return 0
    command, args = argv[0], argv[1:]
    if command not in COMMANDS:
        print(f"error: unknown command {command!r}; use one of: {', '.join(COMMANDS)}\n\n{USAGE}", file=sys.stderr)
        return 2
    try:
        register_with_zoo()
        env_id = _option_value(args, "--env")
        if env_id is not None:
            check_env_id(env_id)
    except (ImportError, ValueError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    saved_argv = sys.argv
    sys.argv = [f"{__name__} {command}", *with_our_defaults(command, args)]
    try:
        _zoo_script(command)()
    except SystemExit as exit_:
        return exit_.code if isinstance(exit_.code, int) else (0 if exit_.code is None else 1)
    finally:
        sys.argv = saved_argv
    return 0
