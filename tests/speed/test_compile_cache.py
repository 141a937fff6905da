"""Compiled kernels are cached on disk: a fresh process loads them instead of compiling.

The workload (runner and SB3 path) runs in two fresh subprocesses; the second must report cache
hits and not a single cache miss for any numba dispatcher of the package, including the runner
loops and SB3 batches that ``bind`` compiles per learner.
"""

from __future__ import annotations

import json
import pathlib
import subprocess
import sys
import textwrap

WORKLOAD = textwrap.dedent(
    """
    import json, sys
    import numba
    from numba.core.registry import CPUDispatcher
    import sb3_traces
    from sb3_traces import CTrace, QLearning
    from sb3_traces.runner import cartpole_robustness, run_cartpole
    from sb3_traces.compiled.binding import bound_loops

    run = run_cartpole("ctrace", seed=0, temperature=0.05, max_total_steps=500)
    cartpole_robustness(run, "ctrace", seed=1, restarts=2, criterion=50)
    CTrace("NoisyCartPoleBoxes-v0", seed=0, temperature=0.05).learn(200)
    QLearning("NonMarkov-v0", seed=0).learn(50)

    dispatchers = {}
    for name, module in list(sys.modules.items()):
        if name.startswith("sb3_traces"):
            for attr, value in vars(module).items():
                if isinstance(value, CPUDispatcher):
                    dispatchers[f"{name}.{attr}"] = value
    for value in bound_loops():
        dispatchers[value.py_func.__qualname__] = value
    hits = {name: sum(d.stats.cache_hits.values()) for name, d in dispatchers.items()}
    misses = {name: sum(d.stats.cache_misses.values()) for name, d in dispatchers.items()}
    print(json.dumps({"hits": hits, "misses": misses}))
    """
)


def _run_workload() -> dict:
    result = subprocess.run([sys.executable, "-c", WORKLOAD], capture_output=True, text=True, timeout=600, check=True)
    return json.loads(result.stdout.strip().splitlines()[-1])


def test_second_fresh_process_compiles_nothing():
    _run_workload()  # compiles whatever the on-disk cache lacks
    second = _run_workload()
    recompiled = {name: n for name, n in second["misses"].items() if n}
    assert not recompiled, f"compiled again in a fresh process (not cached): {recompiled}"
    bound = [name for name in second["hits"] if "__" in name and second["hits"][name]]
    assert any(name.startswith("cartpole_learning_loop__") for name in bound), second["hits"]
    assert any(name.startswith("step_batch__") for name in bound), second["hits"]


EDIT_PROBE = textwrap.dedent(
    """
    import numpy as np
    import sb3_traces
    from sb3_traces.common.traces import CONTINUING
    from sb3_traces.qlearning.kernel import q_learning_update

    assert sb3_traces.__file__.startswith({root!r}), sb3_traces.__file__
    q = np.zeros((2, 2))
    q_learning_update(q, 0, 0, 1.0, CONTINUING, 1, 0.5, 0.9)
    print(q[0, 0])
    """
)


def test_an_edit_to_a_helper_in_another_file_recompiles_its_callers(tmp_path):
    """``q_learning_update`` (qlearning/kernel.py) calls ``row_max`` (common/action_selection.py):
    after ``row_max`` changes, a fresh process must run the new code, not the cached caller."""
    import shutil

    import sb3_traces

    root = tmp_path / "copy"
    shutil.copytree(pathlib.Path(sb3_traces.__file__).parent, root / "sb3_traces",
                    ignore=shutil.ignore_patterns("__pycache__"))

    def probe() -> float:
        script = EDIT_PROBE.format(root=str(root))
        result = subprocess.run([sys.executable, "-c", script], cwd=root, capture_output=True, text=True,
                                timeout=600, check=True)
        return float(result.stdout.strip().splitlines()[-1])

    assert probe() == 0.5  # 0.5 * (1 + 0.9 * max(0, 0)), compiled and cached
    assert probe() == 0.5  # loaded from the cache
    helper = root / "sb3_traces" / "common" / "action_selection.py"
    source = helper.read_text()
    edited = source.replace("    best = q_row[0]\n", "    best = q_row[0] + 10.0\n", 1)
    assert edited != source
    helper.write_text(edited)
    assert probe() == 0.5 * (1.0 + 0.9 * 10.0)


def test_an_index_naming_a_type_that_no_longer_exists_is_a_cache_miss(tmp_path):
    """An index written before an edit can name a type since removed (the old trace namedtuple):
    numba unpickles it before comparing the source stamp and raised; now it is a miss."""
    import pickle
    import types

    import numba
    import pytest
    from numba.core import caching

    from sb3_traces.compiled.cache import TolerantIndexDataCacheFile

    module = types.ModuleType("vanishing_types")
    sys.modules["vanishing_types"] = module
    gone = type("Gone", (), {"__module__": "vanishing_types"})
    module.Gone = gone
    payload = pickle.dumps(("stamp", {(gone,): "f.1.nbc"}))
    del module.Gone
    with open(tmp_path / "f.nbi", "wb") as index:
        pickle.dump(numba.__version__, index, protocol=-1)
        index.write(payload)
    original = TolerantIndexDataCacheFile.__bases__[0]  # numba's own
    with pytest.raises(AttributeError):
        original(str(tmp_path), "f", "stamp")._load_index()
    assert TolerantIndexDataCacheFile(str(tmp_path), "f", "stamp")._load_index() == {}
    assert caching.IndexDataCacheFile is TolerantIndexDataCacheFile, "installed by sb3_traces"
