"""Compile one whole-run loop per learner, cached on disk across processes.

A runner loop is written once, as plain Python, calling the learner through two global names,
``learner_step`` (an algorithm's ``step_function``) and ``learner_act`` (its ``act_function``).
:func:`bind_learner` makes a copy of that function with those names bound to a learner's compiled
functions and compiles the copy with ``numba.njit(cache=True)``.

Why not pass the two functions as arguments (numba first-class functions)? Measured with numba
0.68: a ``@njit(cache=True)`` function that takes a dispatcher argument is recompiled in every new
process (numba keys the cache on the dispatcher object's identity), and a dispatcher passed on
from compiled code becomes an indirect call through a C wrapper (about 2x slower per step). Bound
as globals, the learner's calls are direct calls LLVM can inline, and the compiled loop is cached
like any other kernel.

Each copy gets its own qualified name, so its own cache file, tagged with the learner's
functions, and is marked as depending on the package (``compile_cache``): its cache follows an
edit anywhere in the package, even when the loop itself lives outside it (``benchmarks/``).
"""

from __future__ import annotations

import hashlib
import re
import types
from typing import Callable

import numba

from sb3_traces.compile_cache import DEPENDS_ON_PACKAGE

_compiled: dict[tuple[Callable, Callable, Callable], Callable] = {}


def _dispatcher_name(function: Callable, role: str) -> str:
    """The function's module and name, and for one defined outside the package a hash of its code
    (the package's sources stamp the cache; a learner written elsewhere, in a test or a benchmark,
    must not run its cached old code after an edit)."""
    py_func = getattr(function, "py_func", None)
    if py_func is None:
        raise TypeError(
            f"the learner's {role} must be a numba-compiled function (@numba.njit), got {function!r}"
        )
    name = re.sub(r"\W", "_", f"{py_func.__module__}_{py_func.__qualname__}")
    if not py_func.__module__.startswith("sb3_traces."):
        code = py_func.__code__
        name += "_" + hashlib.sha1(code.co_code + repr(code.co_consts).encode()).hexdigest()[:8]
    return name


def bind_learner(
    loop: Callable, step_function: Callable | None, act_function: Callable, **constants: bool | int
) -> Callable:
    """The compiled ``loop`` with ``learner_step = step_function`` and ``learner_act = act_function``.

    :param loop: a plain Python function written against the two global names
    :param step_function: compiled ``step(table, state, e, s, a, is_policy, r, outcome, s_next,
        beta, gamma) -> updates``, or None for a loop that only acts (it then stays unbound)
    :param act_function: compiled ``act(table, s, mode, temperature, epsilon, u) -> (action, is_policy)``
    :param constants: further globals of ``loop`` to bind, compile-time constants (numba prunes
        ``if constant:`` branches, so a branch may use what only some learners have)
    :return: a ``numba.njit(cache=True)`` dispatcher, the same object for the same arguments
    """
    key = (loop, step_function, act_function, tuple(sorted(constants.items())))
    if key not in _compiled:
        tag = _dispatcher_name(act_function, "act_function")
        if step_function is not None:
            tag = f"{_dispatcher_name(step_function, 'step_function')}__{tag}"
        tag += "".join(f"__{name}_{int(value)}" for name, value in sorted(constants.items()))
        namespace = dict(loop.__globals__)
        namespace.update(learner_act=act_function, **constants)
        if step_function is not None:
            namespace["learner_step"] = step_function
        copy = types.FunctionType(loop.__code__, namespace, loop.__name__, loop.__defaults__, loop.__closure__)
        copy.__qualname__ = f"{loop.__qualname__}__{tag}"
        setattr(copy, DEPENDS_ON_PACKAGE, True)
        copy.__module__ = loop.__module__
        copy.__doc__ = loop.__doc__
        _compiled[key] = numba.njit(cache=True)(copy)
    return _compiled[key]


def unbound_learner(*args):
    """Placeholder for ``learner_step`` / ``learner_act`` in an unbound loop."""
    raise RuntimeError("a runner loop must be compiled with bind_learner(loop, step_function, act_function)")
