"""Scale-free defaults of the Q-table learners: a temperature relative to the table's action gaps
and optimistic initial values bounded by the rewards seen.

**Our choices** (the paper gives a temperature only for the non-Markov problem, T = 1, and no
initial values). A Boltzmann temperature is in reward units: scaling every reward by ``c`` is
exactly dividing T by ``c``, so no single number serves a task whose Q gaps are 0.01 (the
cart-pole with -1 at failure) and one whose gaps are 100 (the hexapod, ~60 mickeys a step). And
``Q = 0`` at the start is pessimistic where nearly every movement earns reward: the first action
tried in a state then looks best for good. Both defaults are invariant to the reward's scale, and
both are applied to every Q-table learner alike:

- ``temperature="auto"``: ``T = relative_temperature * g``, ``g`` = the mean, over the states whose
  actions are not all tied, of ``max_a Q(s, a) - min_a Q(s, a)`` (:func:`mean_action_gap`),
  refreshed at the start of ``learn()`` and every :func:`refresh_interval` steps. Two actions
  whose values differ by ``k g`` are then chosen in the odds ``exp(k / ratio)`` to 1, whatever the
  reward's scale: states whose gap is below the mean explore more, the others less. While every
  state is tied, any T gives uniform choices, and T = 1 is used.
- ``q_init="optimistic"``: every entry that has never been updated holds ``U = max(0, G)``, ``G``
  the largest discounted run of rewards seen so far: for each env ``g_t = r_t + gamma g_{t-1}``
  (``g = 0`` before an episode's first reward), ``G = max_t g_t`` (:func:`discounted_run`;
  ``U = 0`` before any reward). ``U`` is what the best stretch of experience so far was worth, so an
  untried action looks as good as anything seen and gets tried. When ``G`` grows, the entries
  still holding the old ``U`` are raised to the new one (:func:`raise_bound`). On a task with
  rewards <= 0 (the cart-pole's -1 at failure, a cost per step) ``U = 0``, as optimistic as ever;
  on the hexapod it reaches about 500-800 in 20,000 steps at gamma 0.9, by learner. ``U`` never
  exceeds the bound on any discounted return of the rewards seen, ``max(0, r_max) / (1 - gamma)`` (about 2,000 on the
  hexapod, set by single steps of ~200 mickeys): that bound, our first rule, was some three times
  what a walking policy is worth there, and the one-step learners spent their 20,000 steps
  unlearning it. With a single action (a prediction problem) there is nothing to explore:
  entries start at 0.

A plain number keeps its plain meaning (the paper's absolute T; a fixed initial value), and the
compiled runner, which runs the experiments, takes plain numbers only.
"""

from __future__ import annotations

import numba

from sb3_traces.common.validation import check_q_init, check_temperature

AUTO = "auto"
OPTIMISTIC = "optimistic"
#: default of ``relative_temperature``: T as a fraction of the mean action gap
RELATIVE_TEMPERATURE = 0.1
#: the temperature used while every state's actions are tied (any T > 0 gives uniform choices)
TIED_TEMPERATURE = 1.0
MIN_REFRESH_STEPS = 100


@numba.njit(cache=True)
def mean_action_gap(q) -> float:
    """Mean of ``max_a Q(s, a) - min_a Q(s, a)`` over the states whose actions are not all tied
    (0.0 when every state is tied)."""
    total = 0.0
    count = 0
    for s in range(q.shape[0]):
        low = q[s, 0]
        high = q[s, 0]
        for a in range(1, q.shape[1]):
            value = q[s, a]
            if value < low:
                low = value
            elif value > high:
                high = value
        if high > low:
            total += high - low
            count += 1
    return total / count if count else 0.0


def _names_a_mode(value) -> bool:
    """A string that is not a number: meant as a named mode (a numeric string gets the numeric
    validators' hint to convert it)."""
    if not isinstance(value, str):
        return False
    try:
        float(value)
    except ValueError:
        return True
    return False


def check_temperature_setting(temperature, algorithm: str) -> None:
    """``"auto"``, or a number or schedule that :func:`check_temperature` accepts."""
    if _names_a_mode(temperature) and temperature != AUTO:
        raise ValueError(
            f"{algorithm}: temperature must be {AUTO!r} (relative to the table's action gaps, the default) or a "
            f"number > 0 in reward units (or a schedule), got {temperature!r}."
        )
    if temperature != AUTO:
        check_temperature(temperature, algorithm)


def resolve_q_init(q_init, algorithm: str) -> float | str:
    """``"optimistic"``, or ``q_init`` checked as a finite number."""
    if _names_a_mode(q_init):
        if q_init != OPTIMISTIC:
            raise ValueError(
                f"{algorithm}: q_init must be {OPTIMISTIC!r} (the default: the entries never updated hold the largest "
                f"discounted run of rewards seen, at least 0) or a finite number, got {q_init!r}."
            )
        return q_init
    return check_q_init(q_init, algorithm)


def auto_temperature(q, ratio: float) -> float:
    """``ratio * mean_action_gap(q)``, or :data:`TIED_TEMPERATURE` while every state is tied."""
    gap = mean_action_gap(q)
    return ratio * gap if gap > 0.0 else TIED_TEMPERATURE


def refresh_interval(n_states: int) -> int:
    """Steps between two refreshes of the automatic temperature: the gap statistic reads the whole
    table, so large tables refresh less often (at most about 10 table rows read per step)."""
    return max(MIN_REFRESH_STEPS, n_states // 10)


def discounted_run(previous: float, reward: float, gamma: float) -> float:
    """``reward + gamma * previous``: the discounted run of rewards ending at this step, read
    backwards (``previous`` is 0 at an episode's start). Its largest value is the optimistic start."""
    return reward + gamma * previous


def optimistic_bound(best_run: float) -> float:
    """``max(0, G)``, ``G`` the largest discounted run of rewards seen (:func:`discounted_run`)."""
    return max(0.0, float(best_run))


@numba.njit(cache=True)
def raise_bound(q, old_bound, new_bound) -> int:
    """Raise every entry still holding ``old_bound`` (never updated since it was set) to
    ``new_bound``; returns how many. An updated entry that landed exactly on the old bound is raised
    too: it already stood at the most optimistic value the rewards allowed."""
    raised = 0
    for s in range(q.shape[0]):
        for a in range(q.shape[1]):
            if q[s, a] == old_bound:
                q[s, a] = new_bound
                raised += 1
    return raised
