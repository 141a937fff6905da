"""The P-Trace bookkeeping of Pendrith & Ryan (1996), Fig. 1, shared by P-, Q- and C-Trace.

Per (state, action) pair ``p = s * n_actions + a`` visited in the current segment, environment ``e``
keeps one *slot* holding ``Sum``, ``x``, ``rho``, ``StepCount`` and ``VisitCount``; ``clock`` is the
GlobalClock (steps in the episode). Only the active pairs (``VisitCount > 0``) have a slot, in the
order of their first visit, so work happens only at visits, non-zero rewards, non-policy actions
and episode ends, and costs O(active pairs); so does the memory.

What the bookkeeping computes: for a pair visited n times in a pure segment, ``flush`` leaves
``Q <- (1-beta)^n Q + sum_i beta (1-beta)^(n-i) y_i``, i.e. ``Q <- (1-beta) Q + beta y_i`` applied
once per visit in visit order, ``y_i`` the discounted return from the i-th visit to the end of the
segment (docs/algorithms.md, "P-Trace").

**Interpretation (learning-rate schedules):** beta is read from the schedule when a segment starts
(the trace set is empty) and held for the whole segment, so the identity above holds exactly for
every segment even while an SB3 schedule changes ``learning_rate``.

Layout. A :class:`TraceSet` holds three arrays, first axis = environment (:class:`TraceArrays`):

- ``slots`` (n_envs, capacity), a record array of :data:`SLOT`: the slots of the active pairs,
  ``slots[e, :n_active]``;
- ``envs`` (n_envs,), a record array of :data:`ENV`: ``n_active``, ``clock``, the segment's ``beta``
  and the hash of the index;
- ``cells`` (n_envs, n_cells): the index from pair to slot, open addressing with linear probing;
  a cell holds ``slot + 1`` or 0 (empty). A segment's end empties every cell it filled at once, so
  no deletion markers are needed. With ``n_pairs <= n_cells`` the hash is the identity (no probing).

Tables of up to :data:`INITIAL_CAPACITY` pairs get a slot for every pair from the start; larger
ones start with that many and double (up to ``n_pairs``) when a segment fills them: the memory is
O(pairs active at once), not O(n_states * n_actions).

Speed. The rules take the three arrays (:class:`TraceArrays`) and are compiled without numba's
reference counting (``_nrt=False``: nothing in them allocates, none returns an array), which
otherwise costs an atomic increment and decrement per array per call: measured, three quarters of
C-Trace's step in the compiled runner. The class's ``step_function`` (NRT-free too) first makes
room for the step's visit (:func:`trace_arrays_with_room`, which reads the arrays from the holder
without counting, and grows them in the one function compiled with NRT), then calls the rule.
"""

from __future__ import annotations

from collections import namedtuple

import numba
import numpy as np
from numba.core import cgutils, types
from numba.core.runtime.nrtdynmod import _meminfo_struct_type
from numba.experimental import structref
from numba.extending import intrinsic

from sb3_traces.common.action_selection import row_max
from sb3_traces.common.memory import check_allocation

CONTINUING = 0
TERMINATED = 1
TRUNCATED = 2

#: one slot: the pair, its index cell, and Fig. 1's StepCount, VisitCount, Sum, x, rho
SLOT = np.dtype(
    [("pair", np.int64), ("cell", np.int64), ("step_count", np.int64), ("visit_count", np.int64),
     ("sum", np.float64), ("x", np.float64), ("rho", np.float64)]
)
#: one environment: active slots, GlobalClock, the segment's beta, the index's hash (multiplier, shift), pairs
ENV = np.dtype(
    [("n_active", np.int64), ("clock", np.int64), ("beta", np.float64),
     ("hash_multiplier", np.int64), ("hash_shift", np.int64), ("n_pairs", np.int64)]
)
#: slots allocated at the start (every pair of a table up to this size: such a set never grows)
INITIAL_CAPACITY = 4096
#: Fibonacci hashing's multiplier 2^64 / golden ratio, as a signed 64-bit integer
_GOLDEN = np.int64(-7046029254386353131)

TraceArrays = namedtuple("TraceArrays", "slots envs cells")
TraceArrays.__doc__ = "The three arrays of a trace set (what the rules read); see the module docstring."


@numba.njit(cache=True)
def index_geometry(n_pairs, capacity):
    """(n_cells, hash multiplier, hash shift) of the index for ``capacity`` slots over ``n_pairs``:
    a power of two >= 2 * capacity cells; the identity hash when every pair has a cell, else
    Fibonacci hashing (the top bits of ``pair * 2^64 / golden ratio``)."""
    n_cells, bits = 2, 1
    while n_cells < 2 * capacity:
        if bits == 62:  # 2^62 cells: no machine holds them (and the doubling would overflow)
            raise MemoryError("trace set: an index of more than 2^62 cells was asked for")
        n_cells *= 2
        bits += 1
    if n_pairs <= n_cells:
        return n_cells, np.int64(1), np.int64(0)
    return n_cells, _GOLDEN, np.int64(64 - bits)


def _empty_arrays(n_envs: int, n_pairs: int, capacity: int) -> TraceArrays:
    n_cells, multiplier, shift = index_geometry(n_pairs, capacity)
    envs = np.zeros(n_envs, dtype=ENV)
    envs["hash_multiplier"] = multiplier
    envs["hash_shift"] = shift
    envs["n_pairs"] = n_pairs
    return TraceArrays(np.zeros((n_envs, capacity), dtype=SLOT), envs, np.zeros((n_envs, n_cells), dtype=np.int64))


def trace_set_bytes(n_envs: int, n_pairs: int, capacity: int | None = None) -> int:
    """Bytes a new trace set takes (it grows only as a segment's active pairs outgrow it)."""
    capacity = min(n_pairs, INITIAL_CAPACITY if capacity is None else max(int(capacity), 1))
    n_cells = index_geometry(n_pairs, capacity)[0]
    return n_envs * (capacity * SLOT.itemsize + n_cells * 8 + ENV.itemsize)


# ------------------------------------------------------------------ the trace set (a mutable holder)
@structref.register
class TraceSetType(types.StructRef):
    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class TraceSet(structref.StructRefProxy):
    """Trace sets of ``n_envs`` environments over ``n_pairs`` pairs (see the module docstring).

    A mutable holder of the :class:`TraceArrays`, so that compiled code can grow them. From Python:
    ``clock``, ``n_active`` (arrays over envs), ``capacity``, ``n_pairs``, ``arrays``.
    """

    def __new__(cls, n_envs: int, n_pairs: int, capacity: int | None = None):
        capacity = min(int(n_pairs), INITIAL_CAPACITY if capacity is None else max(int(capacity), 1))
        return _new_trace_set(_empty_arrays(int(n_envs), int(n_pairs), capacity), int(n_pairs))

    def __reduce__(self):
        return _trace_set_from_arrays, (tuple(self.arrays), self.n_pairs)

    @property
    def arrays(self) -> TraceArrays:
        return _trace_set_arrays(self)

    @property
    def n_pairs(self) -> int:
        return _trace_set_n_pairs(self)

    @property
    def clock(self) -> np.ndarray:
        """GlobalClock of every env."""
        return self.arrays.envs["clock"]

    @property
    def n_active(self) -> np.ndarray:
        """Active pairs of every env."""
        return self.arrays.envs["n_active"]

    @property
    def capacity(self) -> int:
        """Slots per env (grows as needed, up to ``n_pairs``)."""
        return self.arrays.slots.shape[1]


structref.define_constructor(TraceSet, TraceSetType, ["arrays", "n_pairs"])
structref.define_boxing(TraceSetType, TraceSet)


@numba.njit(cache=True)
def _new_trace_set(arrays, n_pairs):
    return TraceSet(arrays, n_pairs)


@numba.njit(cache=True)
def _trace_set_arrays(traces):
    return traces.arrays


@numba.njit(cache=True)
def _trace_set_n_pairs(traces):
    return traces.n_pairs


def _trace_set_from_arrays(arrays: tuple, n_pairs: int) -> TraceSet:
    return _new_trace_set(TraceArrays(*(np.array(a) for a in arrays)), int(n_pairs))


def allocate_traces(n_envs: int, n_pairs: int, capacity: int | None = None) -> TraceSet:
    """Empty trace sets for ``n_envs`` environments over ``n_pairs`` (state, action) pairs, with
    ``capacity`` slots per env to start with (default :data:`INITIAL_CAPACITY`, at most ``n_pairs``);
    MemoryError, with the size, if they would not fit (``common/memory.py``)."""
    check_allocation(trace_set_bytes(n_envs, n_pairs, capacity), f"trace sets of {n_envs} env(s)")
    return TraceSet(n_envs, n_pairs, capacity)


@numba.njit(cache=True)
def _grown(tr, n_pairs):
    """The arrays with twice the slots (at most ``n_pairs``), every env's index rebuilt."""
    n_envs, capacity = tr.slots.shape
    new_capacity = min(2 * capacity, n_pairs)
    n_cells, multiplier, shift = index_geometry(n_pairs, new_capacity)
    slots = np.zeros((n_envs, new_capacity), dtype=tr.slots.dtype)
    slots[:, :capacity] = tr.slots
    envs = tr.envs.copy()
    cells = np.zeros((n_envs, n_cells), dtype=np.int64)
    grown = TraceArrays(slots, envs, cells)
    for e in range(n_envs):
        envs[e].hash_multiplier = multiplier
        envs[e].hash_shift = shift
        for i in range(envs[e].n_active):
            cell = _find_cell(grown, e, slots[e, i].pair)
            cells[e, cell] = i + 1
            slots[e, i].cell = cell
    return grown


@numba.njit(cache=True, _nrt=True)
def _grow(traces):
    traces.arrays = _grown(traces.arrays, traces.n_pairs)


@intrinsic
def _borrowed_arrays(typingctx, traces_type):
    """``traces.arrays`` without reference counting, for functions compiled with ``_nrt=False``
    only (numba's own field read increments the count and needs NRT): the structref's payload is
    ``meminfo->data``, as numba's ``NRT_MemInfo_data_fast`` reads it."""

    def codegen(context, builder, signature, args):
        meminfo = cgutils.create_struct_proxy(traces_type)(context, builder, value=args[0]).meminfo
        info = builder.bitcast(meminfo, _meminfo_struct_type.as_pointer())
        data_type = traces_type.get_data_type()
        data_pointer = builder.bitcast(
            builder.load(cgutils.gep(builder, info, 0, 3)),
            context.data_model_manager[data_type].get_value_type().as_pointer(),
        )
        return cgutils.create_struct_proxy(data_type)(context, builder, ref=data_pointer).arrays

    return traces_type.field_dict["arrays"](traces_type), codegen


@numba.njit(cache=True, _nrt=False)
def trace_arrays_with_room(traces, e):
    """The arrays of ``traces`` with a free slot in env ``e`` (grown if its slots are all in use):
    what a step function passes to its rule, which visits at most one new pair. For step functions
    compiled with ``_nrt=False`` (the arrays are borrowed from ``traces``, which the caller holds)."""
    tr = _borrowed_arrays(traces)
    if tr.envs[e].n_active == tr.slots.shape[1] < tr.envs[e].n_pairs:  # (all pairs active: any visit is a revisit)
        _grow(traces)
        tr = _borrowed_arrays(traces)
    return tr


@numba.njit(cache=True)
def trace_active_pairs(traces, e):
    """Active pairs of env ``e`` (the length of its traces)."""
    return traces.arrays.envs[e].n_active


# ------------------------------------------------------------------ Fig. 1 on the arrays
@numba.njit(cache=True, _nrt=False)
def _find_cell(tr, e, pair):
    """The index cell of ``pair`` in env ``e``: the one holding its slot, or the empty cell where
    it goes (linear probing from its hash)."""
    env = tr.envs[e]
    mask = tr.cells.shape[1] - 1
    cell = ((pair * env.hash_multiplier) >> env.hash_shift) & mask
    for _ in range(mask + 1):  # at most every cell once: the index keeps half its cells empty
        k = tr.cells[e, cell]
        if k == 0 or tr.slots[e, k - 1].pair == pair:
            return cell
        cell = (cell + 1) & mask
    raise RuntimeError(
        "trace index corrupt: every cell is taken and none holds the pair (the index is sized to stay "
        "at least half empty; the trace set was modified outside common/traces.py)"
    )


@numba.njit(cache=True, _nrt=False)
def trace_zero(tr, e):
    """Trace zeroing: ``VisitCount <- 0`` for every active pair (the segment is over)."""
    env = tr.envs[e]
    for i in range(env.n_active):
        tr.cells[e, tr.slots[e, i].cell] = 0
    env.n_active = 0


@numba.njit(cache=True, _nrt=False)
def trace_end_episode(tr, e):
    """Drop the traces and restart the GlobalClock for the next episode."""
    trace_zero(tr, e)
    tr.envs[e].clock = 0


@numba.njit(cache=True, _nrt=False)
def trace_visit(tr, e, pair, beta, gamma):
    """Fig. 1, the visit of ``pair`` at GlobalClock: first visit resets Sum and x, a later visit folds
    the return since the previous visit into Sum and discounts x by gamma^k."""
    env = tr.envs[e]
    if env.n_active == 0:
        env.beta = beta  # a new segment takes up the current learning rate
    b = env.beta
    cell = _find_cell(tr, e, pair)
    k = tr.cells[e, cell]
    if k == 0:  # first visit in the segment: a new slot
        if env.n_active == tr.slots.shape[1]:
            raise RuntimeError("trace set full: call the step function, which makes room (trace_arrays_with_room)")
        env.n_active += 1
        k = env.n_active
        tr.cells[e, cell] = k
        slot = tr.slots[e, k - 1]
        slot.pair = pair
        slot.cell = cell
        slot.visit_count = 0
        slot.sum = 0.0
        slot.x = b
    else:
        slot = tr.slots[e, k - 1]
        slot.sum = (1.0 - b) * slot.sum + slot.x * slot.rho
        slot.x = (1.0 - b) * slot.x * gamma ** (env.clock - slot.step_count) + b
    slot.rho = 0.0
    slot.visit_count += 1
    slot.step_count = env.clock


@numba.njit(cache=True, _nrt=False)
def trace_add_return(tr, e, value, gamma):
    """``rho(i,j) += gamma^(GlobalClock - StepCount(i,j)) value`` for every active pair: a reward
    received now (Fig. 1), or C-Trace's truncated-return correction (eqs. 10-11)."""
    env = tr.envs[e]
    clock = env.clock
    for i in range(env.n_active):
        slot = tr.slots[e, i]
        slot.rho += gamma ** (clock - slot.step_count) * value


@numba.njit(cache=True, _nrt=False)
def trace_flush(q, tr, e):
    """Fold each active pair's last return into Sum and apply ``Q <- (1-beta)^n Q + Sum``.

    Returns the number of table entries updated. The traces stay allocated: callers zero them.
    """
    n_actions = q.shape[1]
    env = tr.envs[e]
    b = env.beta
    for i in range(env.n_active):
        slot = tr.slots[e, i]
        s = slot.pair // n_actions
        a = slot.pair - s * n_actions
        total = (1.0 - b) * slot.sum + slot.x * slot.rho
        slot.sum = total
        q[s, a] = (1.0 - b) ** slot.visit_count * q[s, a] + total
    return env.n_active


@numba.njit(cache=True, _nrt=False)
def trace_record_step(tr, e, pair, r, beta, gamma):
    """Fig. 1's work for one step: the visit of ``pair``, the reward ``r`` added to every active
    return (only when non-zero), then ``GlobalClock += 1``."""
    trace_visit(tr, e, pair, beta, gamma)
    if r != 0.0:
        trace_add_return(tr, e, r, gamma)
    tr.envs[e].clock += 1


@numba.njit(cache=True, _nrt=False)
def trace_terminal_update(q, tr, e):
    """At termination: ``Sum <- (1-beta) Sum + x rho; Q <- (1-beta)^n Q + Sum`` for every active
    pair, then a fresh episode. Returns the number of table entries updated."""
    updates = trace_flush(q, tr, e)
    trace_end_episode(tr, e)
    return updates


@numba.njit(cache=True, _nrt=False)
def corrected_truncated_return_update(q, tr, e, state, gamma):
    """C-Trace's CTR update (eqs. 10-11): add ``gamma^k max_b Q(state, b)`` to every active return,
    with ``state`` the state the non-policy action is chosen in (or the final observation at a
    truncation), then flush. ``c`` uses Q before this update."""
    c = row_max(q[state])
    trace_add_return(tr, e, c, gamma)
    return trace_flush(q, tr, e)
