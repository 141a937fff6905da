"""Every command in the README and docs/tutorials.md runs as written, from a fresh copy of the
repository: each fenced ``bash`` block's commands in order (a block's later commands may use what
its earlier ones wrote), each ``python`` block as a script, in a folder holding the project's files
(those git tracks, as a clone has them, from the working tree).

What is not run as written is listed below with the reason, never dropped silently: set-up steps
the test's own environment already did (a new venv, pip installs), commands that need a robot or
never exit, and shortened versions of runs that take minutes. A listed entry that no longer occurs
in the docs fails the test, so the lists follow the docs. Running the commands is slow (compilation
in a fresh copy included); ``test_every_command_is_run_or_listed`` is not.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
DOCUMENTS = ("README.md", "docs/tutorials.md")
TIMEOUT_S = 1_200

#: `&&` segments that set up what the test's environment already has (this venv, with the package
#: and every extra installed): dropped from the command they begin, the rest of which runs
SETUP = {
    "python3 -m venv .venv": "creates a new venv: the test runs in one that has the package (.ci/run does the rest)",
    ". .venv/bin/activate": "activates that venv",
    "pip install torch==2.13.0": "installs into the new venv (this one has torch)",
    "pip install -e .": "installs into the new venv (this one has the package)",
    'pip install -e ".[test]"': "installs into the new venv (this one has the test extras)",
    'pip install -e ".[zoo]"': "installs the zoo extra, which the test extra includes",
}
#: commands not run, and why
SKIP = {
    'python -m pytest -m "not slow" -n auto -q': "the test suite itself (it includes this test)",
    "tensorboard --logdir runs": "a server that runs until stopped",
    "python -m sb3_traces.zoo train --algo ctrace --env HexapodSerial-v0 --eval-freq -1 --env-kwargs "
    "port:\"'/dev/ttyACM0'\" calibration:\"'hexapod.json'\" mouse:\"'evdev:/dev/input/event5'\"": "needs the robot",
}
#: python blocks not run (identified by a line they contain), and why
SKIP_PYTHON = {
    'port="/dev/ttyACM0"': "drives the real robot (a servo board on /dev/ttyACM0 and a mouse)",
}
#: commands run in a shorter form: (the shorter command, why)
SHORTER = {
    "sb3-traces train dqn NonMarkov-v0 -n 20000 --hyperparams learning_starts=100": (
        "sb3-traces train dqn NonMarkov-v0 -n 2000 --hyperparams learning_starts=100",
        "20,000 DQN steps take over two minutes; 2,000 run the same path",
    ),
}
#: commands that serve until stopped: started in the background, the block's later commands run
#: against them, then they are stopped; each must print this line first
SERVERS = {"sb3-traces emulator": "ready"}
#: commands that use a server the docs start in another block ("in another terminal"): the prefix
#: of such a command -> the prefix of the server's command in the same document, started first
USES_SERVER = {"sb3-traces train ctrace HexapodSerial-v0": "sb3-traces emulator"}


@dataclass
class Block:
    document: str
    line: int
    language: str
    text: str

    @property
    def name(self) -> str:
        return f"{self.document}:{self.line}"


def blocks(document: str) -> list[Block]:
    """The fenced blocks of ``document`` (fences may be indented, as inside a list item)."""
    found, lines = [], (REPO / document).read_text().splitlines()
    i = 0
    while i < len(lines):
        opening = re.match(r"^(\s*)```(\w+)\s*$", lines[i])
        if opening:
            indent, language, start = len(opening.group(1)), opening.group(2), i + 1
            i += 1
            while not re.match(r"^\s*```\s*$", lines[i]):
                i += 1
            found.append(Block(document, start, language, "\n".join(line[indent:] for line in lines[start:i])))
        i += 1
    return found


def commands(block: Block) -> list[str]:
    """The shell commands of a bash block: continuation lines joined, comments dropped."""
    joined = block.text.replace("\\\n", " ")
    result = []
    for line in joined.splitlines():
        line = re.sub(r"(^|\s+)#.*$", "", line).strip()
        if line:
            result.append(" ".join(line.split()))
    return result


def planned(command: str) -> tuple[str | None, list[str]]:
    """``(what runs, notes)`` for one documented command: set-up segments dropped, a skipped or
    shortened command replaced; None when nothing is left to run."""
    segments = [segment.strip() for segment in command.split(" && ")]
    notes = [f"set-up {s!r}: {SETUP[s]}" for s in segments if s in SETUP]
    rest = " && ".join(s for s in segments if s not in SETUP)
    if not rest:
        return None, notes
    if rest in SKIP:
        return None, [*notes, f"skipped {rest!r}: {SKIP[rest]}"]
    if rest in SHORTER:
        shorter, why = SHORTER[rest]
        return shorter, [*notes, f"shortened {rest!r}: {why}"]
    return rest, notes


def all_blocks() -> list[Block]:
    return [block for document in DOCUMENTS for block in blocks(document)]


def test_every_command_is_run_or_listed():
    """Each block is a kind the test runs, writes or leaves alone on purpose, and every entry of the
    lists above still occurs in the docs."""
    documented = []
    for block in all_blocks():
        assert block.language in ("bash", "python", "text", "yaml"), f"{block.name}: unknown block {block.language!r}"
        if block.language == "yaml":
            assert re.match(r"# [\w.-]+\.ya?ml\n", block.text), f"{block.name}: a yaml block starts with '# FILE.yml'"
        if block.language == "bash":
            for command in commands(block):
                documented += [command, *command.split(" && ")]
    text = "\n".join(b.text for b in all_blocks())
    for entry in [*SETUP, *SKIP, *SHORTER]:
        assert entry in documented, f"listed but no longer in the docs: {entry!r}"
    for marker in SKIP_PYTHON:
        assert marker in text, f"listed but no longer in the docs: {marker!r}"
    for prefix, server in USES_SERVER.items():
        assert any(c.startswith(prefix) for c in documented), f"listed but no longer in the docs: {prefix!r}"
        assert server in SERVERS and any(c.startswith(server) for c in documented)


@pytest.fixture(scope="session")
def fresh_copy(tmp_path_factory) -> Path:
    """The project's files as a fresh clone would have them (git's tracked and unignored files, from
    the working tree), and each ``# FILE.yml`` block of the docs written as FILE."""
    listed = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"], cwd=REPO,
                            capture_output=True, text=True)
    if listed.returncode != 0:
        pytest.skip("not a git checkout")
    root = tmp_path_factory.mktemp("clone")
    for name in listed.stdout.splitlines():
        source = REPO / name
        if source.is_file():
            (root / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, root / name)
    for block in all_blocks():
        if block.language == "yaml":
            (root / block.text.splitlines()[0][2:].strip()).write_text(block.text)
    return root


def _environment(root: Path) -> dict[str, str]:
    """This venv first on PATH (``python``, ``pip``, ``sb3-traces``), the copy's package imported."""
    return {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
            "PYTHONPATH": str(root), "MPLBACKEND": "Agg"}


def _in_test_folder(command: str, root: Path) -> str:
    """Paths under /tmp (the emulator's links) moved into the copy, so parallel runs do not collide."""
    return command.replace("/tmp/", f"{root}/tmp/")


def _run(command: str, root: Path, block: Block) -> None:
    result = subprocess.run(["bash", "-c", command], cwd=root, env=_environment(root), capture_output=True,
                            text=True, timeout=TIMEOUT_S)
    assert result.returncode == 0, (
        f"{block.name}: `{command}` exited {result.returncode}\n--- stdout\n{result.stdout[-3000:]}\n"
        f"--- stderr\n{result.stderr[-3000:]}")


def _start_server(command: str, root: Path, ready: str) -> subprocess.Popen:
    server = subprocess.Popen(["bash", "-c", f"exec {command}"], cwd=root, env=_environment(root),
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    deadline, output = time.monotonic() + 300, []
    while time.monotonic() < deadline:
        line = server.stdout.readline()
        if not line and server.poll() is not None:
            break
        output.append(line)
        if line.strip() == ready:
            return server
    _stop(server)
    raise AssertionError(f"`{command}` did not print {ready!r}:\n{''.join(output)[-3000:]}")


def _stop(server: subprocess.Popen) -> None:
    if server.poll() is None:
        os.killpg(server.pid, signal.SIGTERM)  # its own session: the server and nothing else
        try:
            server.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(server.pid, signal.SIGKILL)
            server.wait()


RUNNABLE = [b for b in all_blocks() if b.language in ("bash", "python")]


@pytest.mark.slow
@pytest.mark.parametrize("block", RUNNABLE, ids=[b.name for b in RUNNABLE])
def test_the_documented_commands_run(block, fresh_copy):
    if block.language == "python":
        for marker, reason in SKIP_PYTHON.items():
            if marker in block.text:
                pytest.skip(reason)
        script = fresh_copy / f"block_{Path(block.document).stem}_{block.line}.py"
        script.write_text(block.text)
        _run(f"python {script.name}", fresh_copy, block)
        return
    (fresh_copy / "tmp").mkdir(exist_ok=True)
    servers, ran = [], 0
    try:
        for documented in commands(block):
            command, _ = planned(documented)
            if command is None:
                continue
            command = _in_test_folder(command, fresh_copy)
            for prefix, server in USES_SERVER.items():
                if command.startswith(prefix) and not servers:
                    started = next(c for b in blocks(block.document) if b.language == "bash" for c in commands(b)
                                   if c.startswith(server))
                    servers.append(_start_server(_in_test_folder(started, fresh_copy), fresh_copy, SERVERS[server]))
            ready = next((line for prefix, line in SERVERS.items() if command.startswith(prefix)), None)
            if ready:
                servers.append(_start_server(command, fresh_copy, ready))
            else:
                _run(command, fresh_copy, block)
            ran += 1
    finally:
        for server in servers:
            _stop(server)
    if not ran:
        pytest.skip("; ".join(note for c in commands(block) for note in planned(c)[1]))
