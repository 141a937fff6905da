"""Which class saved a model file: this package's algorithms record it, and refuse another's file.

A model file is code: as with SB3 (its "save format" guide), the archive's ``data`` entry holds
cloudpickled objects that run when they are loaded. The algorithm is read first from that
entry's plain JSON (the ``algorithm_name`` string, which is never pickled), so a file from
another algorithm, or not from this package, is refused without unpickling any of it.
"""

from __future__ import annotations

import json
import pathlib
import zipfile
from typing import Any


def read_saved_by(path: Any) -> tuple[str | None, dict[str, Any]]:
    """``(algorithm_name or None, the data entry's JSON)`` of the model file ``path`` (a path, with
    or without ``.zip`` as SB3's ``open_path`` takes it, or a file object, which is rewound);
    nothing is unpickled. A ValueError says so if ``path`` is not a saved model."""
    file = path
    if isinstance(path, (str, pathlib.Path)):  # SB3's open_path: the path as given, else with .zip
        file = pathlib.Path(path)
        if not file.exists() and pathlib.Path(f"{file}.zip").exists():
            file = pathlib.Path(f"{file}.zip")
    try:
        with zipfile.ZipFile(file) as archive:
            if "data" not in archive.namelist():  # a truncated model can still end in a zip: torch's entries
                raise zipfile.BadZipFile("no 'data' entry")
            damaged_entry = archive.testzip()
            if damaged_entry is not None:
                raise zipfile.BadZipFile(f"its entry {damaged_entry!r} fails its CRC check")
            data = json.loads(archive.read("data"))
    except (zipfile.BadZipFile, EOFError) as error:
        raise ValueError(
            f"{path} is a damaged file or not a saved model ({error}): not a complete zip archive of a model, "
            "as a copy or download cut short leaves it. Copy or save it again") from error
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise ValueError(f"{path} is not a saved model: its data entry is not JSON ({error})") from error
    finally:
        if hasattr(path, "seek"):
            path.seek(0)
    data = data if isinstance(data, dict) else {}
    saved_by = data.get("algorithm_name") if isinstance(data.get("algorithm_name"), str) else None
    return saved_by, data


def check_saved_by(cls: type, path: Any) -> None:
    """Raise a ValueError saying which algorithm saved ``path`` (its ``algorithm_name``, or none:
    not from sb3_traces) unless it is ``cls``; nothing is unpickled (:func:`read_saved_by`)."""
    saved_by, data = read_saved_by(path)
    if saved_by != cls.__name__:
        policy = data.get("policy_class")  # only the JSON summary SB3 writes beside the pickle
        policy = policy.get("__module__", "?") if isinstance(policy, dict) else policy
        origin = saved_by or f"a model that is not from sb3_traces (policy from {policy})"
        hint = f"load it with {saved_by}.load(...)" if saved_by else "load it with the class that saved it"
        raise ValueError(f"{path} was saved by {origin}, not by {cls.__name__}: {hint}.")
