"""Reference points of the non-Markov problem, derived by exact enumeration (docs/experiments.md, section 2).

All payoffs are expected rewards per trial, computed from ``sb3_traces.envs.nonmarkov.REWARDS``:

- ``random_payoff``: both actions equally likely everywhere.
- ``optimal_payoff``: the best over every history-dependent deterministic policy (the action in C
  or D may depend on the unobserved previous state): 2^2 x 2^4 = 64 policies.
- ``best_memoryless_payoff``: the best over the 2^4 policies of the observed state only. It equals
  the optimum (A->C, B->D, then action 0): the *policy* needs no memory; the *values* of C and D do.
- ``td_fixed_point``: what a 1-step TD learner (Q-learning) settles on. Its targets for A and B
  are the same (``gamma max Q(next)``), so Q(A, .) = Q(B, .), any selection rule that reads only
  the Q row picks the same action distribution in A and B, C and D are entered from A and from B
  equally often, and Q(C, a), Q(D, a) converge to the plain average over both predecessors. The
  greedy policy of that unique fixed point is the best a Markov (TD) learner can settle on.
- ``ptrace_fixed_point``: the same analysis for an actual-return learner (P-Trace): Q(A, a) and
  Q(B, a) are the actual returns of the greedy continuation, which differ between A and B, so C
  and D can be entered from A and B in different proportions. **Interpretation**: expected-update
  fixed points, found by damped iteration. There are two: started from Q = 0 it lands on the TD
  learner's (C and D entered equally, greedy payoff 0); started from the optimal policy's values
  it stays at one whose greedy policy is optimal. Which one a run reaches depends on its history.
"""

from __future__ import annotations

import itertools

import numpy as np

from sb3_traces.envs.nonmarkov import A, B, C, D, REWARDS

STARTS = (A, B)

#: the lowest and highest payoff one trial can have (a mean payoff cannot leave it)
PAYOFF_RANGE = (float(REWARDS.min()), float(REWARDS.max()))


def _next_state(action: int) -> int:
    return C if action == 0 else D


def expected_payoff(first: np.ndarray, second: np.ndarray) -> float:
    """Expected reward of a trial for action probabilities ``first[s, a]`` in A/B and
    ``second[previous, s - C, a]`` in C/D given the previous state."""
    total = 0.0
    for start in STARTS:
        for a in (0, 1):
            middle = _next_state(a)
            for b in (0, 1):
                total += 0.5 * first[start, a] * second[start, middle - C, b] * REWARDS[start, middle - C, b]
    return float(total)


def memoryless_payoff(probabilities: np.ndarray) -> float:
    """Expected payoff of a policy of the observed state: ``probabilities[s, a]`` for s in A..D."""
    second = np.stack([probabilities[C:D + 1]] * 2)
    return expected_payoff(probabilities, second)


def deterministic(actions: tuple[int, ...]) -> np.ndarray:
    """One-hot action probabilities, one row per entry of ``actions``."""
    return np.eye(2)[list(actions)]


def random_payoff() -> float:
    return memoryless_payoff(np.full((4, 2), 0.5))


def optimal_payoff() -> float:
    best = -np.inf
    for first_actions in itertools.product((0, 1), repeat=2):
        for second_actions in itertools.product((0, 1), repeat=4):
            first = np.zeros((4, 2))
            first[:2] = deterministic(first_actions)
            second = deterministic(second_actions).reshape(2, 2, 2)
            best = max(best, expected_payoff(first, second))
    return float(best)


def best_memoryless_payoff() -> tuple[float, tuple[int, ...]]:
    """The best policy of the observed state and its payoff."""
    return max((memoryless_payoff(deterministic(p)), p) for p in itertools.product((0, 1), repeat=4))


def boltzmann(q: np.ndarray, temperature: float) -> np.ndarray:
    """Row-wise Boltzmann probabilities (max subtracted)."""
    weights = np.exp((q - q.max(axis=1, keepdims=True)) / temperature)
    return weights / weights.sum(axis=1, keepdims=True)


def greedy_actions(q: np.ndarray) -> tuple[int, ...]:
    """First maximising action per state (as ``greedy_action``)."""
    return tuple(int(np.argmax(row)) for row in q)


def _averaged_terminal_values(q: np.ndarray, probabilities: np.ndarray) -> None:
    """Q(C, a), Q(D, a): rewards averaged over the predecessors in the proportion they enter."""
    for middle, action_in in ((C, 0), (D, 1)):
        weights = np.array([0.5 * probabilities[s, action_in] for s in STARTS])
        weights = np.full(2, 0.5) if weights.sum() == 0 else weights / weights.sum()
        q[middle] = weights @ REWARDS[:, middle - C, :]


def td_fixed_point(temperature: float, gamma: float, iterations: int = 200) -> np.ndarray:
    """Expected-update fixed point of 1-step Q-learning under Boltzmann selection at ``temperature``."""
    q = np.zeros((4, 2))
    for _ in range(iterations):
        _averaged_terminal_values(q, boltzmann(q, temperature))
        for s in STARTS:
            q[s] = [gamma * q[_next_state(a)].max() for a in (0, 1)]
    return q


def optimal_policy_values(gamma: float) -> np.ndarray:
    """Q of the optimal policy A->C, B->D, action 0 in C and D, as a learner entering C only from A
    and D only from B would see it."""
    q = np.zeros((4, 2))
    q[A] = [gamma * REWARDS[A, 0, 0], gamma * REWARDS[A, 1, 0]]
    q[B] = [gamma * REWARDS[B, 0, 0], gamma * REWARDS[B, 1, 0]]
    q[C] = REWARDS[A, 0]
    q[D] = REWARDS[B, 1]
    return q


def ptrace_fixed_point(
    temperature: float, gamma: float, start: np.ndarray | None = None, iterations: int = 2000, damping: float = 0.1
) -> np.ndarray:
    """Expected-update fixed point of P-Trace (pure actual returns of the greedy continuation),
    iterated from ``start`` (default Q = 0)."""
    q = np.zeros((4, 2)) if start is None else np.array(start, dtype=float)
    for _ in range(iterations):
        target = q.copy()
        _averaged_terminal_values(target, boltzmann(q, temperature))
        for s in STARTS:
            target[s] = [gamma * REWARDS[s, _next_state(a) - C, int(np.argmax(q[_next_state(a)]))] for a in (0, 1)]
        q += damping * (target - q)
    return q


def reference_points(temperature: float = 1.0, gamma: float = 0.99) -> dict[str, float]:
    """Every reference payoff of the report, by name."""
    td_q = td_fixed_point(temperature, gamma)
    p_q = ptrace_fixed_point(temperature, gamma)
    p_good = ptrace_fixed_point(temperature, gamma, start=optimal_policy_values(gamma))
    best_memoryless, best_policy = best_memoryless_payoff()
    return {
        "random": random_payoff(),
        "optimal": optimal_payoff(),
        "best_memoryless": best_memoryless,
        "best_memoryless_policy": "".join(map(str, best_policy)),
        "td_greedy": memoryless_payoff(deterministic(greedy_actions(td_q))),
        "td_greedy_policy": "".join(map(str, greedy_actions(td_q))),
        "td_behaviour": memoryless_payoff(boltzmann(td_q, temperature)),
        "ptrace_from_zero_greedy": memoryless_payoff(deterministic(greedy_actions(p_q))),
        "ptrace_from_zero_behaviour": memoryless_payoff(boltzmann(p_q, temperature)),
        "ptrace_good_greedy": memoryless_payoff(deterministic(greedy_actions(p_good))),
        "ptrace_good_behaviour": memoryless_payoff(boltzmann(p_good, temperature)),
    }


if __name__ == "__main__":
    for name, value in reference_points().items():
        print(f"{name:>24}: {value}")
