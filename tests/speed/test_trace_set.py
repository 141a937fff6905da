"""The compact trace set: growing and hashing change nothing, memory follows the active pairs,
and the rules compiled without reference counting never hand an array back."""

from __future__ import annotations

import copy
import importlib
import pickle
import pkgutil

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba.core import types
from numba.core.registry import CPUDispatcher

import sb3_traces
from sb3_traces.common.traces import INITIAL_CAPACITY, allocate_traces, trace_set_bytes
from sb3_traces.ctrace.kernel import c_trace_step
from sb3_traces.ptrace.kernel import p_trace_step
from sb3_traces.qtrace.kernel import q_trace_step
from sb3_traces.compiled.behaviour import Behaviour

BEHAVIOUR = Behaviour(0, 1.0, 0.0)  # the rules under test ignore the behaviour policy

RULES = {"ptrace": p_trace_step, "ctrace": c_trace_step, "qtrace": q_trace_step}


@st.composite
def trajectories(draw):
    n_states = draw(st.integers(1, 6))
    n_actions = draw(st.integers(1, 3))
    n_envs = draw(st.integers(1, 3))
    step = st.tuples(
        st.integers(0, n_envs - 1),
        st.integers(0, n_states - 1),
        st.integers(0, n_actions - 1),
        st.booleans() | st.just(True),
        st.sampled_from([0.0, 1.0, -1.0, 0.5]),
        st.sampled_from([0, 0, 0, 0, 0, 1, 2]),
        st.integers(0, n_states - 1),
    )
    return n_states, n_actions, n_envs, draw(st.lists(step, min_size=1, max_size=60))


@pytest.mark.parametrize("rule", sorted(RULES))
@settings(max_examples=150, deadline=None)
@given(case=trajectories(), hashed=st.booleans())
def test_a_growing_hashed_trace_set_gives_the_same_table_bit_for_bit(rule, case, hashed):
    """One slot to start with (it doubles as a segment outgrows it) and, with ``hashed``, far more
    pairs than index cells (Fibonacci hashing with collisions) against a slot for every pair."""
    n_states, n_actions, n_envs, steps = case
    q_full, q_small = np.zeros((n_states, n_actions)), np.zeros((n_states, n_actions))
    full = allocate_traces(n_envs, q_full.size)
    small = allocate_traces(n_envs, 10**12 if hashed else q_full.size, capacity=1)
    assert small.capacity == 1
    most_active = 0
    for e, s, a, is_policy, r, outcome, s_next in steps:
        RULES[rule](q_full, full, e, s, a, is_policy, r, outcome, s_next, 0.5, 0.9, BEHAVIOUR)
        RULES[rule](q_small, small, e, s, a, is_policy, r, outcome, s_next, 0.5, 0.9, BEHAVIOUR)
        assert np.array_equal(q_small, q_full)
        assert np.array_equal(small.n_active, full.n_active) and np.array_equal(small.clock, full.clock)
        most_active = max(most_active, int(full.n_active.max()))
    assert small.capacity >= most_active and small.capacity <= max(1, 2 * most_active)


def test_memory_follows_the_active_pairs_not_the_table():
    """A Discrete(10**8) x 2 table: the old dense trace set reserved ~9.6 GB; this one a few hundred
    kB, and grows only as far as a segment's active pairs."""
    n_pairs = 2 * 10**8
    traces = allocate_traces(4, n_pairs)
    allocated = sum(array.nbytes for array in traces.arrays)
    assert allocated == trace_set_bytes(4, n_pairs) < 2_000_000
    assert traces.capacity == INITIAL_CAPACITY and traces.clock.shape == (4,)
    q = np.zeros((1000, 1))
    growing = allocate_traces(1, n_pairs, capacity=2)  # hashed: far more pairs than cells
    for s in range(0, 1000, 10):  # 100 distinct pairs in one segment
        p_trace_step(q, growing, 0, s, 0, True, 0.0, 0, 0, 0.5, 0.9, BEHAVIOUR)
    assert growing.n_active[0] == 100 and growing.capacity == 128
    p_trace_step(q, growing, 0, 990, 0, True, 1.0, 1, 0, 0.5, 0.9, BEHAVIOUR)  # terminal: every pair updated once
    assert np.count_nonzero(q) == 100


def test_a_trace_set_pickles_and_copies_with_its_contents():
    q = np.zeros((3, 2))
    traces = allocate_traces(2, q.size)
    c_trace_step(q, traces, 1, 2, 1, True, 0.0, 0, 0, 0.5, 0.9, BEHAVIOUR)
    for clone in (pickle.loads(pickle.dumps(traces)), copy.deepcopy(traces)):
        assert list(clone.n_active) == [0, 1] and list(clone.clock) == [0, 1]
        for a, b in zip(clone.arrays, traces.arrays):
            assert a.tobytes() == b.tobytes()


def _contains_array(numba_type) -> bool:
    if isinstance(numba_type, types.Array):
        return True
    return any(_contains_array(t) for t in getattr(numba_type, "types", ()))


#: NRT-less functions that hand arrays to NRT-less callers only (borrowed views)
BORROWING = {"trace_arrays_with_room"}


def test_no_function_compiled_without_reference_counting_returns_an_array():
    """An array returned from NRT-less code to NRT code would be released once too often."""
    from sb3_traces import BOXES
    from sb3_traces.registry import TABULAR_ALGOS
    from sb3_traces.runner import run_cartpole, run_nonmarkov

    for name in TABULAR_ALGOS:  # compile every learner's functions
        run_cartpole(name, 0, noise_level=0.03, max_total_steps=300, max_trials=10**6, temperature=0.05)
        if not issubclass(TABULAR_ALGOS[name], BOXES):  # (BOXES refuses the non-Markov problem's rewards)
            run_nonmarkov(name, 0, trials=20)
    checked = 0
    for module_info in pkgutil.walk_packages(sb3_traces.__path__, "sb3_traces."):
        if module_info.name.startswith(("sb3_traces.zoo", "sb3_traces.hardware")):
            continue
        module = importlib.import_module(module_info.name)
        for value in vars(module).values():
            if isinstance(value, CPUDispatcher) and value.targetoptions.get("_nrt") is False and value.__name__ not in BORROWING:
                for signature in value.nopython_signatures:
                    checked += 1
                    assert not _contains_array(signature.return_type), (value, signature)
    assert checked > 20, "the compiled functions were not found"


def test_a_probe_of_an_index_without_an_empty_cell_raises_instead_of_spinning():
    """Every cell taken by other pairs: the probe for a new pair visits each cell once, then
    raises (compiled code holds the GIL, so a loop that never ends could not be timed out)."""
    from sb3_traces.common.traces import _find_cell

    tr = allocate_traces(1, 4).arrays
    n_cells = tr.cells.shape[1]
    for cell in range(n_cells):  # a corrupt index: every cell points at slot 1, which holds pair 3
        tr.cells[0, cell] = 1
    tr.slots[0, 0]["pair"] = 3
    with pytest.raises(RuntimeError, match="trace index corrupt"):
        _find_cell(tr, 0, 0)
    assert _find_cell(tr, 0, 3) >= 0  # the pair that is there is still found
