"""Where the runs of a sweep execute: a local process pool (default) or a Ray cluster.

Both yield ``(index, result, elapsed_s)`` as each run finishes, in completion order, with a bounded
number of runs in flight; a key that ``skip(index)`` says another sweep has finished meanwhile is
yielded as ``(index, None, 0.0)`` without running. When a run fails, the runs already under way
still finish and are yielded before :class:`RunFailed` is raised. The run function must be
importable by name (a module-level function), as pickling to a worker requires.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any

RunFunction = Callable[[dict[str, Any]], dict[str, Any]]


def timed_call(run_function: RunFunction, key: dict[str, Any]) -> tuple[dict[str, Any], float]:
    """Run one key and measure its wall-clock time (in the worker)."""
    start = time.perf_counter()
    result = run_function(key)
    if not isinstance(result, dict):
        raise TypeError(f"a run function must return a dict of JSON-able results, got {type(result).__name__}")
    return result, time.perf_counter() - start


class RunFailed(RuntimeError):
    """A run raised: the message names the run; finished runs are already saved."""


def _failed(key: dict[str, Any], error: BaseException, others: int = 0) -> RunFailed:
    more = f"; {others} more run{'s' if others > 1 else ''} failed as well" if others else ""
    return RunFailed(
        f"run {key} failed with {type(error).__name__}: {error}{more} (finished runs are saved, those still "
        "running when it failed included; rerun to resume)"
    )


def windowed_results(
    keys: Sequence[dict[str, Any]],
    window: int,
    submit: Callable[[dict[str, Any]], Any],
    wait_any: Callable[[list[Any]], Iterable[Any]],
    fetch: Callable[[Any], tuple[dict[str, Any], float]],
    cancel_queued: Callable[[Any], bool],
    cancel: Callable[[Any], Any],
    skip: Callable[[int], bool] = lambda index: False,
) -> Iterator[tuple[int, dict | None, float]]:
    """Keep at most ``window`` runs in flight on a backend and yield each as it finishes.

    A key for which ``skip(index)`` is true when its turn comes (another sweep has finished it) is
    not run: it is yielded at once as ``(index, None, 0.0)``.

    After the first failure no new run is submitted and queued runs that have not started are
    dropped (``cancel_queued`` returns True for those), but runs already under way still finish and
    are yielded; then :class:`RunFailed` names the first failure. ``cancel`` stops what is left if
    the consumer stops early (an interrupt).
    """
    pending: dict[Any, int] = {}
    failures: list[tuple[int, BaseException]] = []
    next_index = 0
    try:
        while pending or (not failures and next_index < len(keys)):
            while not failures and next_index < len(keys) and len(pending) < window:
                index, next_index = next_index, next_index + 1
                if skip(index):
                    yield index, None, 0.0
                else:
                    pending[submit(keys[index])] = index
            if not pending:
                continue
            for handle in wait_any(list(pending)):
                index = pending.pop(handle)
                try:
                    result, elapsed = fetch(handle)
                except Exception as error:
                    if not failures:
                        for queued in [h for h in pending if cancel_queued(h)]:
                            del pending[queued]
                    failures.append((index, error))
                    continue
                yield index, result, elapsed
    finally:
        for handle in pending:
            cancel(handle)
    if failures:
        index, error = failures[0]
        raise _failed(keys[index], error, len(failures) - 1) from error


def serial_results(
    run_function: RunFunction, keys: Sequence[dict[str, Any]], skip: Callable[[int], bool] = lambda index: False
) -> Iterator[tuple[int, dict | None, float]]:
    """Run every key in this process, one after the other (``max_workers=1``; easy to debug)."""
    for index, key in enumerate(keys):
        if skip(index):
            yield index, None, 0.0
            continue
        try:
            result, elapsed = timed_call(run_function, key)
        except Exception as error:
            raise _failed(key, error) from error
        yield index, result, elapsed


#: How often a pool worker checks that the sweep that started it is still alive, seconds.
PARENT_POLL_S = 1.0
#: Linux's ``prctl`` option that delivers a signal to a process when its parent dies.
PR_SET_PDEATHSIG = 1


def _die_with_parent(parent_pid: int) -> None:
    """Pool worker initializer: end this worker when the sweep process dies, even by SIGKILL
    (which runs no clean-up in the sweep). On Linux the kernel sends SIGKILL at the parent's death
    (``prctl(PR_SET_PDEATHSIG)``); everywhere a daemon thread also checks the parent's pid."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # no prctl: the thread below still acts
            pass
    if os.getppid() != parent_pid:  # the parent died before the kernel was asked
        os._exit(1)

    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(PARENT_POLL_S)
        os._exit(1)  # orphaned: the sweep is gone, nobody will read this run's result

    threading.Thread(target=watch, name="sweep-parent-watch", daemon=True).start()


def local_pool_results(
    run_function: RunFunction,
    keys: Sequence[dict[str, Any]],
    max_workers: int = 2,
    start_method: str = "spawn",
    skip: Callable[[int], bool] = lambda index: False,
) -> Iterator[tuple[int, dict | None, float]]:
    """Run the keys on a ``ProcessPoolExecutor``; at most ``2 * max_workers`` runs are queued at once.

    ``spawn`` workers start clean (no copy of the parent's torch / numba threads), and end when
    the sweep process dies, however it dies (:func:`_die_with_parent`).
    """
    context = multiprocessing.get_context(start_method)
    with ProcessPoolExecutor(max_workers=max_workers, mp_context=context, initializer=_die_with_parent,
                             initargs=(os.getpid(),)) as pool:
        yield from windowed_results(
            keys,
            2 * max_workers,
            submit=lambda key: pool.submit(timed_call, run_function, key),
            wait_any=lambda futures: wait(futures, return_when=FIRST_COMPLETED)[0],
            fetch=lambda future: future.result(),
            cancel_queued=lambda future: future.cancel(),  # True only for a run not started yet
            cancel=lambda future: future.cancel(),
            skip=skip,
        )


def _ray_result(ray: Any, ref: Any) -> tuple[dict[str, Any], float]:
    """``ray.get``, raising a failed task's own exception (Ray's wrapper, with the remote traceback,
    chained to it) so that the message names the run's error as the local pool does."""
    try:
        return ray.get(ref)
    except ray.exceptions.RayTaskError as error:
        if isinstance(error.cause, Exception):
            raise error.cause from error
        raise


def ray_results(
    run_function: RunFunction,
    keys: Sequence[dict[str, Any]],
    address: str | None = None,
    init_kwargs: dict[str, Any] | None = None,
    skip: Callable[[int], bool] = lambda index: False,
) -> Iterator[tuple[int, dict | None, float]]:
    """Run the keys as Ray tasks (one CPU each) on the cluster at ``address``.

    ``address=None`` starts (and afterwards stops) a local Ray instance; ``"auto"`` joins the
    running cluster. Needs the ``ray`` extra: ``pip install "sb3-traces[ray]"``. The run
    function is sent by reference: on a multi-machine cluster its module must be importable on
    every node (install the package there, or pass ``init_kwargs={"runtime_env": {"working_dir": "."}}``).
    """
    try:
        import ray
    except ImportError:
        raise ImportError('backend="ray" needs Ray: pip install "sb3-traces[ray]" (or "ray[default]")') from None
    started_here = not ray.is_initialized()
    if started_here:
        ray.init(address=address, **(init_kwargs or {}))
    try:
        remote_call = ray.remote(num_cpus=1)(timed_call)
        function_ref = ray.put(run_function)
        yield from windowed_results(
            keys,
            2 * max(1, int(ray.cluster_resources().get("CPU", 1))),
            submit=lambda key: remote_call.remote(function_ref, key),
            wait_any=lambda refs: ray.wait(refs, num_returns=1)[0],
            fetch=lambda ref: _ray_result(ray, ref),
            cancel_queued=lambda ref: False,  # Ray cannot tell queued from running: all of the window finish
            cancel=lambda ref: ray.cancel(ref, force=True),
            skip=skip,
        )
    finally:
        if started_here:
            ray.shutdown()
