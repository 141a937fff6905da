"""``run_sweep``: run a grid of run keys, appending each result as it finishes, resumable.

On start it reads the results file and skips every run whose id is already there, so a killed
sweep, rerun with the same grid, does only the missing runs: finished runs are neither lost nor
duplicated. Before each run starts it looks again, and each write checks the id under a lock, so
two sweeps of one grid into one file share the work and never write a run twice. A run that fails
stops the sweep once the runs under way have finished and been saved. A results file that cannot
be written stops it before the first run. A tqdm bar counts runs (finished ones included).
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from typing import Any

from tqdm.auto import tqdm

from sb3_traces.sweep.backends import RunFunction, local_pool_results, ray_results, serial_results
from sb3_traces.sweep.grid import canonical_json, run_id
from sb3_traces.sweep.results_file import ResultsFile

BACKENDS = ("local", "ray")


def run_sweep(
    run_function: RunFunction,
    keys: Sequence[dict[str, Any]],
    results_path: str | os.PathLike,
    backend: str = "local",
    max_workers: int = 2,
    ray_address: str | None = None,
    ray_init_kwargs: dict[str, Any] | None = None,
    progress_bar: bool = True,
    description: str | None = None,
    run_missing: bool = True,
) -> list[dict[str, Any]]:
    """Run every key not yet in ``results_path`` and return the records of all ``keys`` (in key order).

    :param run_function: a module-level function ``key -> dict`` of JSON-able results
    :param keys: the run keys (see :func:`~sb3_traces.sweep.grid.make_grid`)
    :param results_path: the JSONL file; records of finished runs are appended as they finish
    :param backend: ``"local"`` (a process pool; ``max_workers=1`` runs in this process) or ``"ray"``
    :param max_workers: processes of the local pool
    :param ray_address: Ray cluster address (``None``: start a local instance; ``"auto"``: the running one)
    :param ray_init_kwargs: extra arguments of ``ray.init`` (e.g. ``num_cpus``)
    :param progress_bar: show a tqdm bar over runs
    :param description: the bar's label
    :param run_missing: ``False`` runs nothing and returns the records of the keys already in the
        file, in key order (a report from what has run)
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if max_workers < 1:
        raise ValueError(f"max_workers must be >= 1, got {max_workers}")
    if not callable(run_function):
        raise TypeError(f"run_function must be a function key -> dict, got {run_function!r}")
    keys = [dict(k) for k in keys]
    ids = [run_id(k) for k in keys]
    if len(set(ids)) != len(ids):
        raise ValueError("keys contain the same run twice; make_grid() builds a grid without repeats")
    results = ResultsFile(results_path)
    done = {record["id"]: record for record in results.read() if record["id"] in set(ids)}
    if not run_missing:
        return [done[i] for i in ids if i in done]
    todo = [k for k, i in zip(keys, ids) if i not in done]
    todo_ids = [i for i in ids if i not in done]
    if todo:
        results.check_writable()

    def finished_elsewhere(index: int) -> bool:
        """Whether another sweep into the same file has finished this run since we started."""
        return todo_ids[index] in results.refresh()

    bar = tqdm(total=len(keys), initial=len(keys) - len(todo), desc=description, unit="run", disable=not progress_bar)
    try:
        if not todo:
            stream = iter(())
        elif backend == "ray":
            stream = ray_results(run_function, todo, ray_address, ray_init_kwargs, skip=finished_elsewhere)
        elif max_workers == 1:
            stream = serial_results(run_function, todo, skip=finished_elsewhere)
        else:
            stream = local_pool_results(run_function, todo, max_workers, skip=finished_elsewhere)
        for index, result, elapsed in stream:
            key, key_id = todo[index], todo_ids[index]
            if result is None:  # finished by another sweep into the same file
                done[key_id] = results.refresh()[key_id]
                bar.update(1)
                continue
            canonical_json(result)
            record = {
                "id": key_id,
                "key": key,
                "result": result,
                "elapsed_s": round(elapsed, 4),
                "finished_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            }
            done[key_id] = results.append(record)  # the other sweep's record if it wrote this run first
            bar.update(1)
    finally:
        bar.close()
    return [done[i] for i in ids]
