"""An emulator served on real pseudo-terminals from a thread of the test process, so a test can
drive it over a real tty (or from another process) and still read what the board saw."""

import contextlib
import os
import threading
import time

from sb3_traces.hardware.serve_pty import serve

START_TIMEOUT_S = 60.0  # warm_up loads the emulator's compiled functions first


@contextlib.contextmanager
def served(emulator, directory):
    """Serve ``emulator``; yields the board and mouse links (paths of symlinks to the ttys)."""
    board, mouse = str(directory / "board"), str(directory / "mouse")
    stop = threading.Event()
    thread = threading.Thread(target=serve, args=(emulator, board, mouse), kwargs={"stop": stop}, daemon=True)
    thread.start()
    deadline = time.monotonic() + START_TIMEOUT_S
    while not (os.path.lexists(board) and os.path.lexists(mouse)):
        assert thread.is_alive() and time.monotonic() < deadline, "the pty server did not start"
        time.sleep(0.01)
    try:
        yield board, mouse
    finally:
        stop.set()
        thread.join(10)
