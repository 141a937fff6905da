"""The sweep runner: stable ids, append-as-you-go, resume after a kill, local pool and Ray; runs
under way when one fails are saved; two sweeps into one file never write a run twice; a damaged
results file stops the resume with its file and line."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from sb3_traces.sweep import ResultsFile, RunFailed, make_grid, run_id, run_sweep, settings_product
from sb3_traces.sweep import results_file
from sb3_traces.sweep.results_file import ResultsFileDamaged, ResultsFileNotWritable, fcntl
from tests.experiments.sweep_functions import counted_run, failing_run, handshake_run, square_run

REPO = Path(__file__).resolve().parents[2]


def test_run_id_is_stable_and_order_free():
    a = {"algorithm": "ctrace", "domain": "NonMarkov-v0", "settings": {"x": 1, "y": 2}, "seed": 0}
    b = {"seed": 0, "settings": {"y": 2, "x": 1}, "domain": "NonMarkov-v0", "algorithm": "ctrace"}
    assert run_id(a) == run_id(b)
    assert run_id(a) != run_id({**a, "seed": 1})
    assert len(run_id(a)) == 16


def test_make_grid_is_the_full_product():
    keys = make_grid(["p", "q"], ["d"], range(3), {"noise": [0.0, 0.01], "model": [1, 2]})
    assert len(keys) == 2 * 1 * 4 * 3
    assert settings_product({"a": [1, 2], "b": [3]}) == [{"a": 1, "b": 3}, {"a": 2, "b": 3}]
    assert keys[0] == {"algorithm": "p", "domain": "d", "settings": {"noise": 0.0, "model": 1}, "seed": 0}


def test_bad_grids_are_refused():
    with pytest.raises(ValueError, match="repeats a run"):
        make_grid(["p"], ["d"], [0, 0])
    with pytest.raises(TypeError, match="lists of names"):
        make_grid("ctrace", ["d"], [0])
    with pytest.raises(TypeError, match="JSON-serialisable"):
        make_grid(["p"], ["d"], [0], [{"x": object()}])
    with pytest.raises(ValueError, match="backend must be"):
        run_sweep(square_run, [], "x.jsonl", backend="slurm")


def test_partial_last_line_is_ignored_then_cut(tmp_path):
    results = ResultsFile(tmp_path / "r.jsonl")
    results.append({"id": "a", "result": 1})
    with results.path.open("a") as handle:
        handle.write('{"id": "b", "res')  # a kill in the middle of a write
    with pytest.warns(UserWarning, match=r"r.jsonl, line 2: no newline .* its run is redone"):
        assert [r["id"] for r in results.read()] == ["a"]
    results.append({"id": "c", "result": 3})
    assert [r["id"] for r in results.read()] == ["a", "c"]
    assert results.path.read_text().count("\n") == 2


def test_serial_sweep_gives_known_answers_and_resumes_without_rerunning(tmp_path):
    path = tmp_path / "r.jsonl"
    keys = make_grid(["a"], ["d"], range(5))
    first = run_sweep(square_run, keys[:3], path, max_workers=1, progress_bar=False)
    assert [r["result"]["square"] for r in first] == [0, 1, 4]
    records = run_sweep(square_run, keys, path, max_workers=1, progress_bar=False)
    assert [r["result"]["square"] for r in records] == [0, 1, 4, 9, 16]
    assert records[:3] == first  # same records (same finish time): not run again
    lines = path.read_text().splitlines()
    assert len(lines) == 5 and len({json.loads(line)["id"] for line in lines}) == 5


def test_report_only_runs_nothing_and_returns_what_has_run(tmp_path):
    path = tmp_path / "r.jsonl"
    keys = make_grid(["a"], ["d"], range(5))
    first = run_sweep(square_run, [keys[3], keys[1]], path, max_workers=1, progress_bar=False)
    records = run_sweep(failing_run, keys, path, max_workers=1, progress_bar=False, run_missing=False)
    assert records == [first[1], first[0]]  # key order, nothing run (failing_run would raise on seed 3)
    assert len(path.read_text().splitlines()) == 2


def test_report_only_flag_reaches_the_sweep():
    from benchmarks.common.experiment_cli import parse_arguments

    assert parse_arguments("nonmarkov", ["--report-only"])[2].report_only
    assert not parse_arguments("nonmarkov", [])[2].report_only


def test_local_pool_uses_worker_processes(tmp_path):
    keys = make_grid(["a"], ["d"], range(6))
    records = run_sweep(square_run, keys, tmp_path / "r.jsonl", max_workers=2, progress_bar=False)
    assert [r["result"]["square"] for r in records] == [s * s for s in range(6)]
    assert os.getpid() not in {r["result"]["pid"] for r in records}
    assert [r["key"] for r in records] == keys


def test_a_failing_run_names_itself_and_keeps_the_finished_ones(tmp_path):
    path = tmp_path / "r.jsonl"
    keys = make_grid(["a"], ["d"], range(5))
    with pytest.raises(RunFailed, match="'seed': 3.*ArithmeticError: seed 3 is unlucky"):
        run_sweep(failing_run, keys, path, max_workers=1, progress_bar=False)
    assert [r["key"]["seed"] for r in ResultsFile(path).read()] == [0, 1, 2]


SWEEP_SCRIPT = """
import sys
from sb3_traces.sweep import make_grid, run_sweep
from tests.experiments.sweep_functions import square_run
keys = make_grid(["a"], ["d"], range(12), [{"sleep": 0.3}])
run_sweep(square_run, keys, sys.argv[1], max_workers=2, progress_bar=False)
"""


def test_killed_sweep_resumes_keeping_finished_runs_without_duplicates(tmp_path):
    path = tmp_path / "r.jsonl"
    process = subprocess.Popen(
        [sys.executable, "-c", SWEEP_SCRIPT, str(path)], cwd=REPO, start_new_session=True,
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 120
        while len(ResultsFile(path).read()) < 3:
            assert process.poll() is None, "the sweep ended before it could be killed"
            assert time.monotonic() < deadline, "the sweep wrote no results"
            time.sleep(0.05)
    finally:
        os.killpg(process.pid, signal.SIGKILL)  # the sweep and its pool workers
        process.wait()
    before = ResultsFile(path).read()
    assert 3 <= len(before) < 12
    keys = make_grid(["a"], ["d"], range(12), [{"sleep": 0.3}])
    records = run_sweep(square_run, keys, path, max_workers=2, progress_bar=False)
    after = ResultsFile(path).read()
    assert [r["result"]["square"] for r in records] == [s * s for s in range(12)]
    assert len(after) == 12 and len({r["id"] for r in after}) == 12
    assert after[: len(before)] == before  # finished runs kept as they were


@pytest.fixture(scope="module")
def local_ray():
    """One local Ray instance (2 CPUs) for the Ray tests of this module (run_sweep joins it)."""
    ray = pytest.importorskip("ray", reason='the Ray path needs the ray extra: pip install "ray[default]"')
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def test_ray_backend_runs_a_small_grid_on_a_local_instance(tmp_path, local_ray):
    keys = make_grid(["a", "b"], ["d"], range(3))
    records = run_sweep(square_run, keys, tmp_path / "r.jsonl", backend="ray", progress_bar=False)
    assert [r["result"]["square"] for r in records] == [0, 1, 4] * 2
    assert len(ResultsFile(tmp_path / "r.jsonl").read()) == 6


# ---------------------------------------------------------------- a failure keeps the runs under way
@pytest.mark.parametrize("backend", ["local", "ray"])
def test_runs_under_way_when_one_fails_are_saved(tmp_path, backend, request):
    """Seed 1 fails while seed 0 is running (a handshake through marker files); seed 0 finishes
    after the failure and must be saved (it was lost before). No run is submitted after the
    failure: only those already handed to the backend finish."""
    if backend == "ray":
        request.getfixturevalue("local_ray")
    path = tmp_path / "r.jsonl"
    keys = make_grid(["a"], ["d"], range(12), [{"dir": str(tmp_path)}])
    with pytest.raises(RunFailed, match="'seed': 1.*ArithmeticError: seed 1 is unlucky"):
        run_sweep(handshake_run, keys, path, backend=backend, max_workers=2, progress_bar=False)
    saved = {r["key"]["seed"]: r["result"]["square"] for r in ResultsFile(path).read()}
    assert 0 in saved and 1 not in saved
    assert all(square == seed**2 for seed, square in saved.items())
    if backend == "local":  # FIFO: seeds 0 and 1 run first, nothing is submitted after the failure
        assert len(saved) <= 4  # (the window: 2 x 2 workers)
    assert len(saved) < 11  # Ray may run the window in any order: at least the sweep stopped


# ---------------------------------------------------------------- two sweeps into one file
def test_a_second_writer_of_a_run_gets_the_first_record_and_writes_nothing(tmp_path):
    first, second = ResultsFile(tmp_path / "r.jsonl"), ResultsFile(tmp_path / "r.jsonl")
    assert second.read() == []
    first.append({"id": "x", "result": 1})
    assert second.append({"id": "x", "result": 2}) == {"id": "x", "result": 1}
    assert second.append({"id": "y", "result": 3}) == {"id": "y", "result": 3}
    assert [r["id"] for r in ResultsFile(tmp_path / "r.jsonl").read()] == ["x", "y"]


CONCURRENT_SCRIPT = """
import json, sys
from sb3_traces.sweep import make_grid, run_sweep
from tests.experiments.sweep_functions import square_run
keys = make_grid(["a"], ["d"], range(12), [{"sleep": 0.1}])
records = run_sweep(square_run, keys, sys.argv[1], max_workers=1, progress_bar=False)
print(json.dumps([r["result"]["square"] for r in records]))
"""


def test_two_sweeps_of_one_grid_at_once_write_each_run_once(tmp_path):
    """Two processes sweep the same grid into one file at the same time (in-process runs: the lock
    and the id check at write time are the same for every backend)."""
    path = tmp_path / "r.jsonl"
    sweeps = [
        subprocess.Popen([sys.executable, "-c", CONCURRENT_SCRIPT, str(path)], cwd=REPO,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for _ in range(2)
    ]
    outputs = [sweep.communicate(timeout=300) for sweep in sweeps]
    for sweep, (out, err) in zip(sweeps, outputs):
        assert sweep.returncode == 0, err
        assert json.loads(out) == [s * s for s in range(12)]
    lines = path.read_text().splitlines()
    assert len(lines) == 12 and len({json.loads(line)["id"] for line in lines}) == 12


# ---------------------------------------------------------------- a damaged file stops the resume
@pytest.mark.parametrize(
    "damage, problem",
    [('{"id": "b", "res\n', "not JSON"), ("[1, 2]\n", "not a record with an 'id'"), ("\x00" * 40 + "\n", "not JSON")],
)
def test_a_damaged_line_stops_the_resume_naming_file_and_line(tmp_path, damage, problem):
    path = tmp_path / "r.jsonl"
    keys = make_grid(["a"], ["d"], range(4))
    run_sweep(square_run, keys[:3], path, max_workers=1, progress_bar=False)
    lines = path.read_text().splitlines(keepends=True)
    path.write_text(lines[0] + damage + lines[2])  # line 2 damaged, line 3 intact
    with pytest.raises(ResultsFileDamaged, match=rf"r.jsonl, line 2: {problem}.*delete it \(its run is then redone\)"):
        run_sweep(square_run, keys, path, max_workers=1, progress_bar=False)
    assert path.read_text() == lines[0] + damage + lines[2]  # left as it was


# ---------------------------------------------------------------- resume, lock, unwritable file, orphans
def test_a_resumed_sweep_runs_only_the_missing_runs(tmp_path):
    log = tmp_path / "runs.log"
    keys = make_grid(["a"], ["d"], range(5), [{"log": str(log)}])
    run_sweep(counted_run, keys[:3], tmp_path / "r.jsonl", max_workers=1, progress_bar=False)
    run_sweep(counted_run, keys, tmp_path / "r.jsonl", max_workers=1, progress_bar=False)
    assert log.read_text().split() == ["0", "1", "2", "3", "4"]  # each run executed once


@pytest.mark.skipif(fcntl is None, reason="flock is POSIX's")
def test_a_record_is_written_under_an_exclusive_lock(tmp_path, monkeypatch):
    """While the writer syncs its line, nobody else may even take a shared (reader's) lock."""
    path = tmp_path / "r.jsonl"
    seen = []
    real_fsync = results_file.os.fsync

    def probing_fsync(fd):
        with open(path, "rb") as other:
            try:
                fcntl.flock(other.fileno(), fcntl.LOCK_SH | fcntl.LOCK_NB)
                fcntl.flock(other.fileno(), fcntl.LOCK_UN)
                seen.append("shared lock granted")
            except BlockingIOError:
                seen.append("blocked")
        real_fsync(fd)

    monkeypatch.setattr(results_file.os, "fsync", probing_fsync)
    ResultsFile(path).append({"id": "x", "result": 1})
    assert seen == ["blocked"]


@pytest.mark.parametrize("where", ["read-only folder", "under a file"])
def test_an_unwritable_results_file_fails_before_the_first_run(tmp_path, where):
    log = tmp_path / "runs.log"
    if where == "read-only folder":
        folder = tmp_path / "results"
        folder.mkdir()
        folder.chmod(0o555)
        if os.access(folder, os.W_OK):
            folder.chmod(0o755)
            pytest.skip("this user writes into read-only folders (root)")
        path = folder / "r.jsonl"
    else:
        (tmp_path / "a-file").write_text("")
        path = tmp_path / "a-file" / "r.jsonl"
    keys = make_grid(["a"], ["d"], range(3), [{"log": str(log)}])
    try:
        with pytest.raises(ResultsFileNotWritable, match=r"cannot write the results file .*r\.jsonl.*no run was started"):
            run_sweep(counted_run, keys, path, max_workers=1, progress_bar=False)
    finally:
        if where == "read-only folder":
            (tmp_path / "results").chmod(0o755)
    assert not log.exists()  # nothing ran


ORPHAN_SCRIPT = """
import sys
from sb3_traces.sweep import make_grid, run_sweep
from tests.experiments.sweep_functions import pid_then_sleep_run
keys = make_grid(["a"], ["d"], range(2), [{"dir": sys.argv[1]}])
run_sweep(pid_then_sleep_run, keys, sys.argv[1] + "/r.jsonl", max_workers=2, progress_bar=False)
"""


def _alive(pid: int) -> bool:
    """Running (a zombie that nobody reaps is dead)."""
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_pool_workers_die_when_the_sweep_is_killed(tmp_path):
    sweep = subprocess.Popen([sys.executable, "-c", ORPHAN_SCRIPT, str(tmp_path)], cwd=REPO,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    pid_files = [tmp_path / f"{seed}.pid" for seed in range(2)]
    workers = []
    try:
        deadline = time.monotonic() + 120
        while not all(f.exists() and f.read_text() for f in pid_files):
            assert sweep.poll() is None and time.monotonic() < deadline, "the workers never started"
            time.sleep(0.05)
        workers = [int(f.read_text()) for f in pid_files]
        assert all(_alive(pid) for pid in workers)
        sweep.kill()  # SIGKILL to the sweep alone: no clean-up runs in it
        sweep.wait()
        deadline = time.monotonic() + 30
        while any(_alive(pid) for pid in workers) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not any(_alive(pid) for pid in workers)  # long before their 60 s runs would end
    finally:
        for pid in workers:
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)
