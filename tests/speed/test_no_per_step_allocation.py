"""The compiled runner allocates nothing per step: numba's allocation count of a whole run does
not grow with its length (counted by numba's NRT statistics, enabled in a fresh process).

One known exception: numba's ``Generator.integers`` allocates on every call, and the non-Markov
runner draws the start state (A or B) with it once per trial, as the env does; that one is allowed.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

WORKLOAD = textwrap.dedent(
    """
    import json
    from numba.core.runtime import rtsys
    from sb3_traces import BOXES
    from sb3_traces.registry import TABULAR_ALGOS
    from sb3_traces.runner import run_cartpole, run_nonmarkov

    limits = dict(noise_level=0.03, max_trials=10**6, criterion=10**9, max_episode_steps=10**9, temperature=0.05)
    counts = {}

    def allocations(run, *args, **kwargs):
        before = rtsys.get_allocation_stats().alloc
        run(*args, **kwargs)
        return rtsys.get_allocation_stats().alloc - before

    for name in TABULAR_ALGOS:
        run_cartpole(name, 0, max_total_steps=10, **limits)
        counts[f"cartpole/{name}"] = [allocations(run_cartpole, name, 0, max_total_steps=n, **limits) for n in (500, 20_000)]
        if not issubclass(TABULAR_ALGOS[name], BOXES):  # (BOXES refuses the non-Markov problem's rewards)
            run_nonmarkov(name, 0, trials=5)
            counts[f"nonmarkov/{name}"] = [allocations(run_nonmarkov, name, 0, trials=n) for n in (100, 5_000)]
    print(json.dumps(counts))
    """
)


def test_allocations_do_not_grow_with_the_run_length():
    env = dict(os.environ, NUMBA_NRT_STATS="1")
    result = subprocess.run([sys.executable, "-c", WORKLOAD], capture_output=True, text=True, timeout=900, check=True, env=env)
    counts = json.loads(result.stdout.strip().splitlines()[-1])
    assert counts, "nothing was measured"
    allowed = {run: (5_000 - 100 if run.startswith("nonmarkov/") else 0) for run in counts}
    growing = {run: (short, long) for run, (short, long) in counts.items() if long - short != allowed[run]}
    assert not growing, f"allocations grow with the run (short run, long run): {growing}"
