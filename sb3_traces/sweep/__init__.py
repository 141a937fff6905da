"""The sweep runner: an (algorithm x domain x setting x seed) grid on a local process pool or a Ray
cluster, each finished run appended to a JSONL file at once, resumable after a kill (docs/design.md,
"The sweep runner").

Usage::

    from sb3_traces.sweep import make_grid, run_sweep
    keys = make_grid(["ctrace", "qlearning"], ["NonMarkov-v0"], seeds=range(10))
    records = run_sweep(my_module.run_one, keys, "results/nonmarkov.jsonl")            # local pool
    records = run_sweep(my_module.run_one, keys, "results/nonmarkov.jsonl", backend="ray",
                        ray_address="auto")                                             # Ray cluster
"""

from sb3_traces.sweep.backends import RunFailed
from sb3_traces.sweep.grid import make_grid, run_id, settings_product
from sb3_traces.sweep.results_file import ResultsFile
from sb3_traces.sweep.runner import BACKENDS, run_sweep

__all__ = ["BACKENDS", "ResultsFile", "RunFailed", "make_grid", "run_id", "run_sweep", "settings_product"]
