"""The append-only JSONL results file of a sweep: one line per finished run, flushed and fsynced.

A line is ``{"id", "key", "result", "elapsed_s", "finished_at"}``. Writers take an exclusive lock on
the file and write a run only if its id is not there yet, so two sweeps writing into one file (at
the same time or one after the other) never duplicate a run; readers take a shared lock.

Damage: the one tolerated flaw is a last line without its newline, left by a sweep killed while
writing it. Reading skips it with a warning, the next write cuts it off, and its run is redone.
Any other line that is not a record stops reading with :class:`ResultsFileDamaged`, which names the
file and the line, and says what to do.
"""

from __future__ import annotations

import json
import os
import time
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

from sb3_traces.sweep.grid import canonical_json

try:
    import fcntl
except ImportError:  # not POSIX: a lock file next to the results file
    fcntl = None  # type: ignore[assignment]


class ResultsFileDamaged(ValueError):
    """A line of a results file (other than a cut-off last line) is not a record."""


class ResultsFileNotWritable(OSError):
    """The results file cannot be appended to (a read-only folder, no permission, not a folder)."""


@contextmanager
def _locked(handle: IO[bytes], path: Path, exclusive: bool) -> Iterator[None]:
    """Hold an advisory lock on the open results file (``flock``; elsewhere ``<path>.lock``)."""
    if fcntl is not None:
        fcntl.flock(handle.fileno(), fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH)
        try:
            yield
        finally:
            fcntl.flock(handle.fileno(), fcntl.LOCK_UN)
        return
    lock = path.with_name(path.name + ".lock")
    while True:
        try:
            os.close(os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
            break
        except FileExistsError:
            time.sleep(0.01)
    try:
        yield
    finally:
        lock.unlink()


class ResultsFile:
    """Finished runs of a sweep, stored as JSON lines at ``path`` (parent folders are created).

    The object remembers how far it has read, so :meth:`refresh` and :meth:`append` parse only what
    was written since (by this process or another one).

    :param path: the ``.jsonl`` file
    """

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        self._forget()

    def _forget(self) -> None:
        self._offset = 0  # bytes of complete lines parsed so far
        self._lines = 0
        self._records: list[dict[str, Any]] = []
        self._by_id: dict[str, dict[str, Any]] = {}

    def _damaged(self, line_number: int, line: bytes, problem: str) -> ResultsFileDamaged:
        excerpt = line[:80].decode("utf-8", "replace") + ("..." if len(line) > 80 else "")
        return ResultsFileDamaged(
            f"{self.path}, line {line_number}: {problem} ({excerpt!r}). A results file holds one JSON record "
            "per line and this line is damaged (a hand edit, a disk fault, or a writer that took no lock). "
            "Fix the line, or delete it (its run is then redone), or move the file away to start afresh; "
            "the sweep will not resume from a damaged file, so that no result is lost or mixed up silently."
        )

    def _catch_up(self, handle: IO[bytes]) -> bool:
        """Parse the complete lines written since the last look. Returns whether a partial last
        line (no newline) follows them."""
        size = os.fstat(handle.fileno()).st_size
        if size < self._offset:  # the file was replaced or cut: start again
            self._forget()
        handle.seek(self._offset)
        data = handle.read(size - self._offset)
        complete = data.rfind(b"\n") + 1
        for line in data[:complete].split(b"\n")[:-1]:
            self._lines += 1
            if not line.strip():
                continue
            try:
                record = json.loads(line)
            except (UnicodeDecodeError, ValueError) as error:
                raise self._damaged(self._lines, line, f"not JSON ({error})") from None
            if not (isinstance(record, dict) and isinstance(record.get("id"), str)):
                raise self._damaged(self._lines, line, "not a record with an 'id'")
            self._records.append(record)
            self._by_id.setdefault(record["id"], record)
        self._offset += complete
        return complete < len(data)

    def refresh(self, warn: bool = False) -> dict[str, dict[str, Any]]:
        """Read what was appended since the last look; returns every record so far by id (the
        first record of an id, if an old file holds it twice)."""
        if self.path.exists():
            with self.path.open("rb") as handle, _locked(handle, self.path, exclusive=False):
                partial = self._catch_up(handle)
            if partial and warn:
                warnings.warn(
                    f"{self.path}, line {self._lines + 1}: no newline at the end of the file (a sweep was killed "
                    "while writing it); that line is ignored, cut off at the next write, and its run is redone.",
                    stacklevel=3,
                )
        return self._by_id

    def read(self) -> list[dict[str, Any]]:
        """Every complete record, in the order written, read afresh from the start (a partial last
        line is skipped with a warning; a damaged line raises :class:`ResultsFileDamaged`)."""
        self._forget()
        self.refresh(warn=True)
        return list(self._records)

    def finished_ids(self) -> set[str]:
        """Ids of the runs already in the file."""
        return {record["id"] for record in self.read()}

    def check_writable(self) -> None:
        """Open the file for appending (creating it and its folders) and close it again, so a sweep
        fails before its first run, not after it, when its results could not be kept."""
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with self.path.open("ab"):
                pass
        except OSError as error:
            raise ResultsFileNotWritable(
                f"cannot write the results file {self.path} ({error.strerror or error}): no run was started. Give a "
                "results path in a folder you can write, or make this one writable"
            ) from error

    def append(self, record: dict[str, Any]) -> dict[str, Any]:
        """Write one record as one line, then flush and fsync so a kill cannot lose it, unless a
        record with its id is in the file already (another sweep wrote it): then nothing is
        written and that record is returned. Returns the record the file holds for the id."""
        line = (canonical_json(record) + "\n").encode()
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with self.path.open("a+b") as handle, _locked(handle, self.path, exclusive=True):
            if self._catch_up(handle):
                handle.truncate(self._offset)  # a killed writer's partial line: nobody else writes now
            if record["id"] in self._by_id:
                return self._by_id[record["id"]]
            handle.write(line)
            handle.flush()
            os.fsync(handle.fileno())
            self._offset += len(line)
            self._lines += 1
            stored = json.loads(line)  # as a reader will see it (tuples become lists, ...)
            self._records.append(stored)
            self._by_id[stored["id"]] = stored
        return stored
