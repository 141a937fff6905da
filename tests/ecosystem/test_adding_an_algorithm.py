"""Adding an algorithm is a folder of its own plus one line in ``sb3_traces/registry.py``'s
``LEARNERS`` (docs/design.md, "Adding an algorithm"): done here to a copy of the package, after
which the new learner is in ``ALGOS``, the package's exports, the command line's names and help,
and rl-zoo3's algorithms, hyper-parameter tables and samplers."""

from __future__ import annotations

import difflib
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

#: the tiny algorithm: 1-step Q-learning's rule under a name of its own
TINY_ALGORITHM = '''
"""One-step Q-learning under another name: the smallest algorithm a folder can hold."""

from typing import ClassVar

from sb3_traces.common.tabular_algorithm import TabularAlgorithm
from sb3_traces.policies.q_table import TabularQPolicy
from sb3_traces.qlearning.kernel import q_learning_step


class OneStepQ(TabularAlgorithm):
    """Watkins' 1-step Q-learning, again.

    Paper: Watkins (1989), "Learning from delayed rewards"
    """

    name: ClassVar[str] = "one_step_q"
    policy_aliases: ClassVar = {"TabularQPolicy": TabularQPolicy}
    step_function: ClassVar = q_learning_step
'''

#: what the copy must show, run in a fresh interpreter on the copy
CHECKS = textwrap.dedent('''
    import contextlib, importlib, io
    import sb3_traces
    from sb3_traces import ALGOS, OneStepQ
    from sb3_traces.cli import build_parser, resolve_algorithm
    from sb3_traces.registry import TABULAR_ALGOS
    from sb3_traces.zoo import register_with_zoo, with_our_defaults
    from sb3_traces.zoo.samplers import SAMPLERS, searched_parameters

    assert OneStepQ.__module__ == "sb3_traces.one_step_q", OneStepQ.__module__
    assert ALGOS["one_step_q"] is TABULAR_ALGOS["one_step_q"] is OneStepQ
    assert resolve_algorithm("one_step_q") is OneStepQ
    help_text = io.StringIO()
    with contextlib.redirect_stdout(help_text), contextlib.suppress(SystemExit):
        build_parser().parse_args(["train", "--help"])
    assert "one_step_q" in help_text.getvalue(), help_text.getvalue()
    assert with_our_defaults("train", ["--algo", "one_step_q"])[-1] == "sb3_traces.zoo.hyperparams.one_step_q"
    table = importlib.import_module("sb3_traces.zoo.hyperparams.one_step_q").hyperparams
    assert table["NonMarkov-v0"]["policy"] == "TabularQPolicy" and "sb3_traces/NonMarkov-v0" in table
    assert searched_parameters(OneStepQ) == ["gamma", "learning_rate", "relative_temperature"]
    rl_zoo3 = register_with_zoo()
    assert rl_zoo3.utils.ALGOS["one_step_q"] is OneStepQ
    assert rl_zoo3.hyperparams_opt.HYPERPARAMS_SAMPLER["one_step_q"] is SAMPLERS["one_step_q"]
    print("added")
''')


def test_an_algorithm_is_its_folder_plus_one_line_in_the_registry(tmp_path):
    package = tmp_path / "sb3_traces"
    shutil.copytree(ROOT / "sb3_traces", package, ignore=shutil.ignore_patterns("__pycache__"))
    (package / "one_step_q").mkdir()
    (package / "one_step_q" / "__init__.py").write_text(TINY_ALGORITHM)
    registry = package / "registry.py"
    before = registry.read_text()
    marker = "LEARNERS: tuple[str, ...] = (\n"
    assert marker in before
    registry.write_text(before.replace(marker, marker + '    "sb3_traces.one_step_q:OneStepQ",\n', 1))

    changed = [line for line in difflib.ndiff(before.splitlines(), registry.read_text().splitlines()) if line[:1] in "+-"]
    assert changed == ['+     "sb3_traces.one_step_q:OneStepQ",']
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}
    result = subprocess.run([sys.executable, "-c", CHECKS], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.strip().endswith("added")
