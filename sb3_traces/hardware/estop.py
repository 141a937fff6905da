"""Software e-stop on Ctrl-C, SIGTERM, SIGHUP and at interpreter exit, for every live hardware env.

Exceptions inside the env's own methods e-stop there; an unhandled exception anywhere else
(a learner or callback bug) ends the interpreter, and the exit hook sends the robots home.

While at least one env is open, SIGINT (Ctrl-C), SIGTERM (``kill``, ``systemctl stop``, a job
scheduler, a container stop) and SIGHUP (a closed terminal) first send every open robot home,
then do what they did before: the previous handler runs (Ctrl-C normally raises
``KeyboardInterrupt``), or, where the previous disposition was the default, the signal is
delivered again with it and ends the process as that signal does. A signal that was ignored
stays ignored. When the last env closes, the previous handlers are put back. SIGKILL cannot
be caught: only the board's own Serial timeout sends the servos home after it.
"""

from __future__ import annotations

import atexit
import logging
import os
import signal
import threading
import weakref
from typing import Any

logger = logging.getLogger(__name__)
#: The signals that e-stop; SIGHUP does not exist on Windows.
STOP_SIGNALS = tuple(getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name))
_live: "weakref.WeakSet[Any]" = weakref.WeakSet()
_previous: dict[int, Any] = {}  # signal -> the handler it had before ours
_exit_hook_installed = False


def stop_all() -> None:
    """Call ``emergency_stop()`` on every registered env, never raising."""
    for env in list(_live):
        try:
            env.emergency_stop()
        except Exception:  # an e-stop must reach every robot
            logger.exception("e-stop of %r failed", env)


def _on_signal(signum: int, frame: Any) -> None:
    stop_all()
    previous = _previous.get(signum, signal.SIG_DFL)
    if callable(previous):
        previous(signum, frame)
    elif signum == signal.SIGINT:
        raise KeyboardInterrupt
    else:  # the default action (terminate): restore it and let the signal do it
        restore_handlers()
        os.kill(os.getpid(), signum)


def install_handlers() -> None:
    """Put :func:`_on_signal` in front of every stop signal's handler (main thread only, once)."""
    if _previous or threading.current_thread() is not threading.main_thread():
        return
    for signum in STOP_SIGNALS:
        previous = signal.getsignal(signum)
        if previous is signal.SIG_IGN or previous is None:  # ignored (or set outside Python): leave it
            continue
        _previous[signum] = previous
        signal.signal(signum, _on_signal)


def restore_handlers() -> None:
    """Give every stop signal back the handler it had before :func:`install_handlers`."""
    if threading.current_thread() is not threading.main_thread():
        return
    while _previous:
        signum, previous = _previous.popitem()
        if signal.getsignal(signum) is _on_signal:  # someone else's later handler stays
            signal.signal(signum, previous)


def register(env: Any) -> None:
    """Track ``env`` (weakly); installs the signal handlers and the exit hook while any is open."""
    global _exit_hook_installed
    _live.add(env)
    install_handlers()
    if not _exit_hook_installed:
        atexit.register(stop_all)
        _exit_hook_installed = True


def unregister(env: Any) -> None:
    """Stop tracking ``env``; the last one closed restores the previous signal handlers."""
    _live.discard(env)
    if not _live:
        restore_handlers()
