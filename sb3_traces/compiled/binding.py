"""Bind compiled functions and constants into a loop by name, and compile the loop once per binding.

A loop that calls a learner (or a domain) is written once, as a *loop factory*: a plain Python
function whose parameters are the names the loop uses, returning the loop itself (a closure
over them)::

    def nonmarkov_loop(learner_step, learner_act):
        def loop(table, learner_state, ...):
            a, is_policy = learner_act(table, s, mode, temperature, epsilon, u)
            ...
        return loop

    loop = bind(nonmarkov_loop, learner_step=cls.step_function, learner_act=cls.act_function)

:func:`bind` calls the factory with the given values and compiles what it returns with numba.
Each bound value is a compile-time constant of the loop: a compiled function is a direct call
LLVM can inline, and ``if flag:`` on a bound bool is pruned, so a branch may use what only some
learners have. A reader's go-to-definition of ``learner_step`` lands on the factory's parameter.

Why not pass the functions as arguments (numba's first-class functions)? Measured with numba 0.68
on C-Trace's step over 2M transitions: a cached loop taking the learner as a dispatcher argument
missed the cache in a second fresh process and compiled again (its signature names the
dispatcher objects, which a new process does not have), where the bound loop loaded from it; and
it ran at 0.90-0.93x the bound loop's speed.

The compiled loop is cached on disk like any other kernel: its entry is keyed on everything it
compiles in (``cache.content_key``: the loop's code, and for every bound function defined outside
the package its code and what it calls), and stamped with the package's sources
(``cache.DEPENDS_ON_PACKAGE``), so neither an edit to the package nor one to a user's learner or
its helpers can leave old code running. A binding that cannot be keyed is compiled in memory only.
"""

from __future__ import annotations

import hashlib
from typing import Any, Callable

import numba

from sb3_traces.compiled.cache import DEPENDS_ON_PACKAGE, BoundCache, content_key, key_outside_dispatchers

_bound: dict[tuple, Callable] = {}


def _check(factory: Callable, values: dict[str, Any]) -> None:
    for name, value in values.items():
        if callable(value) and not hasattr(value, "py_func"):
            raise TypeError(
                f"bind({factory.__name__}, {name}=...): a function bound into a compiled loop must itself be "
                f"compiled (decorate it with @numba.njit), got {value!r}"
            )
        if not callable(value) and not isinstance(value, (bool, int, float)):
            raise TypeError(
                f"bind({factory.__name__}, {name}=...): bind compiled functions, bools, ints and floats; pass "
                f"anything else (an array, a string) to the loop as an argument, got {type(value).__name__}"
            )


def _name_tag(factory: Callable, values: dict[str, Any]) -> str:
    """A short hash of the factory's and the values' names: one cache file per binding, the same
    across edits (the index inside tells the contents apart)."""
    names = [f"{factory.__module__}.{factory.__qualname__}"]
    for name, value in sorted(values.items()):
        function = getattr(value, "py_func", value)
        described = f"{function.__module__}.{function.__qualname__}" if callable(value) else repr(value)
        names.append(f"{name}={type(value).__name__}:{described}")
    return hashlib.sha1("\n".join(names).encode()).hexdigest()[:12]


def bind(factory: Callable[..., Callable], /, **values: Any) -> Callable:
    """The compiled loop ``factory(**values)``, the same object for the same factory and values.

    :param factory: a loop factory (see the module docstring): its parameters name what is bound
    :param values: the value of each parameter: a numba-compiled function, a bool, an int or a float
    :return: a numba dispatcher, cached on disk
    """
    _check(factory, values)
    key = (factory, tuple(sorted((name, type(value), value) for name, value in values.items())))
    if key not in _bound:
        loop = factory(**values)
        key_outside_dispatchers(loop)
        bound_key = content_key(loop)
        tag = _name_tag(factory, values)
        loop.__qualname__ = f"{factory.__qualname__}__{tag}"  # its own cache file and symbol names
        loop.__doc__ = loop.__doc__ or factory.__doc__
        setattr(loop, DEPENDS_ON_PACKAGE, True)
        dispatcher = numba.njit(loop)
        if bound_key is not None:
            dispatcher._cache = BoundCache(loop, bound_key)  # what numba.njit(cache=True) installs, keyed
        _bound[key] = dispatcher
    return _bound[key]


def bound_loops() -> list[Callable]:
    """Every loop :func:`bind` has compiled in this process (for tests of the cache)."""
    return list(_bound.values())
