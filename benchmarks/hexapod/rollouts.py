"""Running fixed policies on the hexapod: the experiment's protocols, references and data.

One environment factory for every run of the experiment (``make_env``: the continuing protocol of
the paper's robot, or the 1,000-step truncated variant), one rollout loop for every policy that
does not learn (the hand-crafted gait, random actions, a box lookup table, Boltzmann exploration
over a fixed table of values), and the per-window metric of the paper's figure 5.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import gymnasium as gym
import numpy as np

from sb3_traces.common.action_selection import boltzmann_action
from sb3_traces.envs.hexapod.constants import N_ACTIONS, N_BOXES
from sb3_traces.envs.hexapod.encoding import decode_box
from sb3_traces.envs.hexapod_gait import gait_action

ENV_ID = "Hexapod-v0"
WINDOW = 100  # steps per performance window (the paper's unit)
#: the paper's robot ran without resets; gymnasium keeps the registered TimeLimit for
#: ``max_episode_steps=None`` and drops it only for -1
PROTOCOLS = {"continuing": -1, "truncated": None}

#: ``policy(box, rng) -> action``
Policy = Callable[[int, np.random.Generator], int]


def make_env(protocol: str = "continuing", env_id: str = ENV_ID, **env_kwargs: Any) -> gym.Env:
    """``Hexapod-v0`` without its TimeLimit (``"continuing"``, as the paper's robot walked) or with
    the registered 1,000-step TimeLimit (``"truncated"``: the legs reset to a neutral stance every
    1,000 steps and learners see a truncation)."""
    if protocol not in PROTOCOLS:
        raise ValueError(f"protocol must be one of {sorted(PROTOCOLS)}, got {protocol!r}")
    limit = PROTOCOLS[protocol]
    return gym.make(env_id, **({} if limit is None else {"max_episode_steps": limit}), **env_kwargs)


class ForwardMickeys(gym.Wrapper):
    """Keeps the mouse's forward count of every step (``info["forward_mickeys"]``) and the boxes seen."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.counts: list[int] = []
        self.boxes: set[int] = set()

    def step(self, action):
        observation, reward, terminated, truncated, info = self.env.step(action)
        self.counts.append(info["forward_mickeys"])
        if isinstance(observation, (int, np.integer)):
            self.boxes.add(int(observation))
        return observation, reward, terminated, truncated, info


def per_window(counts: list[int] | np.ndarray, steps: int) -> np.ndarray:
    """Nett forward mickeys in each complete 100-step window of the first ``steps`` steps."""
    data = np.asarray(counts[:steps], dtype=float)
    return data[: data.size // WINDOW * WINDOW].reshape(-1, WINDOW).sum(axis=1)


@dataclass
class Trajectory:
    """One rollout: ``boxes[t]`` the box action ``actions[t]`` was chosen in (one more box at the
    end), its ``rewards[t]`` and ``forward[t]`` mickeys, and ``joints[t]`` after the step."""

    boxes: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    forward: np.ndarray
    joints: np.ndarray


def roll_out(policy: Policy, steps: int, seed: int, protocol: str = "continuing",
             env_kwargs: dict[str, Any] | None = None) -> Trajectory:
    """Run ``policy`` for ``steps`` steps from ``env.reset(seed=seed)``, resetting at episode ends
    (only under the truncated protocol); the policy draws from ``default_rng(seed)``."""
    env = make_env(protocol, **(env_kwargs or {}))
    rng = np.random.default_rng(seed)
    box, _ = env.reset(seed=seed)
    boxes, actions, rewards, forward = [box], [], [], []
    joints = np.empty((steps, 4))
    unwrapped = env.unwrapped
    for t in range(steps):
        action = policy(box, rng)
        box, reward, terminated, truncated, info = env.step(action)
        actions.append(action)
        rewards.append(reward)
        forward.append(info["forward_mickeys"])
        joints[t] = unwrapped.joints
        if terminated or truncated:
            box, _ = env.reset()
        boxes.append(box)
    return Trajectory(np.array(boxes), np.array(actions), np.array(rewards), np.array(forward), joints)


#: the hand-crafted gait as a lookup table over the 1,024 boxes (it reads nothing but the box)
GAIT_TABLE = np.array([gait_action(decode_box(box)) for box in range(N_BOXES)], dtype=np.int64)


def table_policy(table: np.ndarray) -> Policy:
    """The deterministic box policy ``action = table[box]``."""
    return lambda box, rng: int(table[box])


def random_policy(box: int, rng: np.random.Generator) -> int:
    """Uniformly random actions."""
    return int(rng.integers(N_ACTIONS))


def epsilon_policy(table: np.ndarray, epsilon: float) -> Policy:
    """``table[box]``, replaced by a uniformly random action with probability ``epsilon``."""
    return lambda box, rng: int(rng.integers(N_ACTIONS)) if rng.random() < epsilon else int(table[box])


def boltzmann_policy(q: np.ndarray, temperature: float) -> Policy:
    """Boltzmann exploration at ``temperature`` over the fixed values ``q`` (the learners' own
    selector, ``action_selection.boltzmann_action``)."""
    return lambda box, rng: int(boltzmann_action(q[box], temperature, rng.random()))


def policy_string(table: np.ndarray) -> str:
    """A box policy as 1,024 digits (for results files)."""
    return "".join(str(int(a)) for a in table)


def policy_from_string(text: str) -> np.ndarray:
    """Inverse of :func:`policy_string`."""
    if len(text) != N_BOXES or set(text) - set("0123"):
        raise ValueError(f"a hexapod box policy is {N_BOXES} digits 0-3, got {len(text)} characters")
    return np.array([int(c) for c in text], dtype=np.int64)
