"""Set a learner up for the compiled runner with the algorithm class's own machinery.

The runner builds the SB3 model exactly as a user would (``Algo(env, seed=seed, ...)``) and takes
from it what the compiled loop needs: the compiled ``step_function`` and ``act_function``, the
table (``policy.learning_table``), the learner state from ``_allocate_learner_state``, the
exploration constants and the learner's generator (the one the SB3 loop draws its uniforms from).
Nothing is re-implemented here, so a new tabular algorithm works in the runner as soon as it
follows the step/act contract.
"""

from __future__ import annotations

from typing import Any, Callable, NamedTuple

import gymnasium as gym
import numpy as np

from sb3_traces.common.action_selection import BOLTZMANN, EXPLORATION_MODES


class LearnerSetup(NamedTuple):
    """What a compiled runner loop needs from one tabular algorithm instance."""

    name: str
    model: Any
    step_function: Callable
    act_function: Callable
    table: np.ndarray
    learner_state: Any
    mode: int
    temperature: float
    epsilon: float
    beta: float
    gamma: float
    learner_rng: np.random.Generator


def copy_table(table: Any) -> Any:
    """A C-contiguous copy of a ``learning_table``: an array or a namedtuple of arrays."""
    if isinstance(table, tuple):
        return type(table)(*(np.array(part, order="C") for part in table))
    return np.array(table, order="C")


def resolve_algorithm(algorithm: Any) -> type:
    """A tabular algorithm class from a name of ``sb3_traces.ALGOS`` or the class itself."""
    from sb3_traces.registry import ALGOS, TABULAR_ALGOS, get_algorithm

    cls = get_algorithm(algorithm) if isinstance(algorithm, str) else algorithm
    if not (isinstance(cls, type) and hasattr(cls, "step_function") and hasattr(cls, "act_function")):
        deep = sorted(set(ALGOS) - set(TABULAR_ALGOS))
        raise TypeError(
            f"the compiled runner takes a tabular algorithm (one of {sorted(TABULAR_ALGOS)}), got {algorithm!r}; "
            f"deep-RL algorithms ({', '.join(deep)}) run through their own learn()"
        )
    return cls


_EXAMPLES = {"temperature": 0.02, "q_init": 0.0}
#: the table's initial value in the compiled runner unless a run gives one
RUNNER_Q_INIT = 0.0


def _constant(value: Any, name: str, algorithm: str) -> float:
    if isinstance(value, str):
        raise ValueError(
            f"{algorithm}: the compiled runner needs a number for {name}, got {value!r} (which adapts during "
            f"{algorithm}.learn() only); pass the experiment's value, e.g. {name}={_EXAMPLES.get(name, 0.5)}"
        )
    if callable(value):
        raise ValueError(
            f"{algorithm}: the compiled runner needs a constant {name}, got a schedule; "
            f"use {algorithm}.learn() for schedules"
        )
    return float(value)


def make_learner(
    algorithm: Any,
    env_id: str,
    seed: int,
    env_kwargs: dict[str, Any] | None = None,
    **algorithm_kwargs: Any,
) -> LearnerSetup:
    """Build ``algorithm`` on ``gym.make(env_id, **env_kwargs)`` with ``seed`` and unpack it.

    Keyword arguments whose value is None are left to the class's defaults, except two the
    compiled loops need as numbers: ``q_init`` is 0.0 unless given (the loops keep a table's
    initial value fixed; they do not raise ``"optimistic"``'s bound), and a temperature must be
    given where the class's default is ``"auto"``.
    """
    cls = resolve_algorithm(algorithm)
    kwargs = {key: value for key, value in algorithm_kwargs.items() if value is not None}
    kwargs.setdefault("q_init", RUNNER_Q_INIT)
    model = cls(gym.make(env_id, **(env_kwargs or {})), seed=int(seed), **kwargs)
    name = cls.__name__
    if isinstance(getattr(model, "q_init", 0.0), str):
        _constant(model.q_init, "q_init", name)
    exploration = getattr(model, "exploration", "boltzmann")
    temperature = getattr(model, "temperature", 1.0)
    reads_temperature = (exploration == "boltzmann" and isinstance(model.policy.learning_table, np.ndarray)
                         and model.action_space.n > 1)
    if isinstance(temperature, str) and not reads_temperature:
        temperature = 1.0  # epsilon-greedy, AHC's actor, BOXES and a single action never read it
    return LearnerSetup(
        name=name,
        model=model,
        step_function=cls.step_function,
        act_function=cls.act_function,
        table=model.policy.learning_table,
        learner_state=model._learner_state,
        mode=EXPLORATION_MODES.get(exploration, BOLTZMANN),
        temperature=_constant(temperature, "temperature", name),
        epsilon=_constant(getattr(model, "epsilon", 0.0), "epsilon", name),
        beta=_constant(model.learning_rate, "learning_rate", name),
        gamma=float(model.gamma),
        learner_rng=model._rng,
    )
