"""Map a Discrete or MultiDiscrete observation to a row of the table (a whole number, never a truncated float)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

#: this package's Box-observation envs -> the registered env observing the same task as a table row
TABULAR_FORMS = {
    "HexapodContinuous-v0": "Hexapod-v0",
    "HexapodPhysicsContinuous-v0": "HexapodPhysics-v0",
    "NoisyCartPole-v0": "NoisyCartPoleBoxes-v0",  # the 162 BOXES of pole.c
    "PuddleWorld-v0": "PuddleWorldGrid-v0",
}

BOX_HINT = (
    "Tabular learners need a Discrete or MultiDiscrete observation space. Discretise a Box "
    "observation with sb3_traces.envs.DiscretizeObservation(env, bins=...), or use the tabular form "
    "of this package's envs: "
    + ", ".join(f"'{table}' for '{box}'" for box, table in TABULAR_FORMS.items())
    + " (the pole-and-cart's gives the 162 BOXES of pole.c)."
)


def check_whole_numbers(observations: np.ndarray, observation_space: spaces.Space) -> None:
    """Refuse an observation that is not a whole number (2.7, NaN) instead of truncating it to a
    table row: a continuous value needs a discretising wrapper in front of the table."""
    obs = np.asarray(observations)
    if obs.dtype.kind in "iub":
        return
    if obs.dtype.kind != "f" or not np.all(np.isfinite(obs)) or np.any(obs != np.floor(obs)):
        raise ValueError(
            f"observation {observations!r} is not a whole number, so it is no state of {observation_space} (it would be "
            "truncated to another state's row). An env with continuous observations needs a discretising wrapper "
            "in front of the table: sb3_traces.envs.DiscretizeObservation(env, bins=...), with a Box observation "
            "space."
        )


class WholeNumberObservations(gym.ObservationWrapper):
    """Checks every observation of a Discrete or MultiDiscrete env with :func:`check_whole_numbers`
    before a VecEnv's integer buffer would truncate it (wrapped around envs from outside the package)."""

    def observation(self, observation):
        check_whole_numbers(observation, self.observation_space)
        return observation


def check_action_space(action_space: spaces.Space, algorithm: str) -> int:
    """Return the number of actions, or raise a TypeError that names the fix."""
    if not isinstance(action_space, spaces.Discrete):
        raise TypeError(
            f"{algorithm} needs a Discrete action space, got {action_space}. Tabular learners pick one "
            "of finitely many actions; for a continuous action space use SB3's SAC/TD3/PPO, or wrap the "
            "env with gymnasium.wrappers.DiscretizeAction (gymnasium >= 1.1)."
        )
    return int(action_space.n)


class TabularObservation:
    """Turn observations into table rows: ``Discrete(n)`` -> ``obs - start``; ``MultiDiscrete(nvec)``
    -> the row-major flat index over ``nvec`` (``np.ravel_multi_index``).

    :param observation_space: the environment's observation space
    :param algorithm: name used in error messages
    """

    def __init__(self, observation_space: spaces.Space, algorithm: str = "This algorithm") -> None:
        if isinstance(observation_space, spaces.Discrete):
            self.n_states = int(observation_space.n)
            self._start = int(observation_space.start)
            self._nvec = None
        elif isinstance(observation_space, spaces.MultiDiscrete):
            start = np.asarray(getattr(observation_space, "start", 0), dtype=np.int64).reshape(-1)
            self._start_vec = start if np.any(start != 0) else None
            self._nvec = np.asarray(observation_space.nvec, dtype=np.int64).reshape(-1)
            self.n_states = int(np.prod(self._nvec))
        elif isinstance(observation_space, spaces.Box):
            raise TypeError(f"{algorithm} got a Box observation space {observation_space}. {BOX_HINT}")
        else:
            raise TypeError(f"{algorithm} got an unsupported observation space {observation_space}. {BOX_HINT}")
        self.observation_space = observation_space

    @property
    def single_ndim(self) -> int:
        """Number of dimensions of one (unbatched) observation."""
        return 0 if self._nvec is None else 1

    def to_index(self, observations: np.ndarray) -> np.ndarray:
        """Table rows (int64, shape ``(n,)``) of a batch of observations; raises on out-of-range input."""
        obs = np.asarray(observations)
        check_whole_numbers(obs, self.observation_space)
        if self._nvec is None:
            index = obs.reshape(-1).astype(np.int64, copy=False) - self._start
            if index.size and (index.min() < 0 or index.max() >= self.n_states):
                raise ValueError(
                    f"observation {obs} is outside the observation space {self.observation_space}"
                )
            return index
        obs = obs.reshape(-1, self._nvec.size).astype(np.int64, copy=False)
        if self._start_vec is not None:
            obs = obs - self._start_vec
        if obs.size and (np.any(obs < 0) or np.any(obs >= self._nvec)):
            raise ValueError(f"observation {observations} is outside the observation space {self.observation_space}")
        return np.ravel_multi_index(obs.T, self._nvec).astype(np.int64, copy=False)
