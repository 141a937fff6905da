"""``bind``: compiled functions, bools, ints and floats bound into a loop factory by name."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from sb3_traces.compiled.binding import bind


@numba.njit
def double(x):
    return 2.0 * x


@numba.njit
def halve(x):
    return 0.5 * x


def scaled_sum(transform, flag, count, scale):
    """A loop factory of one compiled function and three constants."""

    def loop(values):
        total = 0.0
        for i in range(min(count, values.shape[0])):
            total += transform(values[i]) * scale
        if flag:
            total = -total
        return total

    return loop


def test_every_kind_of_value_is_bound_and_each_binding_is_compiled_once():
    values = np.arange(5.0)
    first = bind(scaled_sum, transform=double, flag=False, count=3, scale=1.5)
    assert first(values) == 2.0 * (0 + 1 + 2) * 1.5
    assert bind(scaled_sum, transform=halve, flag=True, count=5, scale=2.0)(values) == -(0.5 * 10.0 * 2.0)
    assert bind(scaled_sum, transform=double, flag=False, count=3, scale=1.5) is first


def test_a_pruned_branch_may_use_what_the_other_binding_lacks():
    """``if flag:`` on a bound bool is pruned at compile time: the branch never taken is not typed."""

    def factory(has_extra):
        def loop(x):
            if has_extra:
                return x.extra  # an attribute a float does not have
            return x + 1.0

        return loop

    assert bind(factory, has_extra=False)(1.0) == 2.0


@pytest.mark.parametrize("value, message", [
    (lambda x: x, "must itself be compiled"),
    (np.zeros(3), "pass anything else .* as an argument, got ndarray"),
    ("boltzmann", "got str"),
])
def test_what_cannot_be_bound_is_refused_naming_the_fix(value, message):
    with pytest.raises(TypeError, match=message):
        bind(scaled_sum, transform=value, flag=False, count=1, scale=1.0)
