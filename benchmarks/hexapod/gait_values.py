"""The hand-crafted gait's own action values, for the exploration-matched reference.

A learner explores by Boltzmann selection over its Q values, so its on-line performance is capped
below the deterministic gait's even when its greedy policy is the gait. The fair on-line reference
is the gait run under the same exploration: Boltzmann at the learner's T over the gait's own
values ``Q^gait(box, a)`` (take ``a``, then follow the gait) at the learner's gamma.

``Q^gait`` is computed in the box MDP estimated from the simulator (our choice; the boxes are
nearly Markov, see ``hexapod_markov``): transition counts and mean rewards per (box, action) from
two long trajectories (the gait with a quarter of its actions replaced by random ones, which tries
every action around the gait's cycle, and random actions, which reach the rest), then
``V = (I - gamma P_gait)^-1 R_gait`` and ``Q = R + gamma P V``. Pairs never seen in the data get
``Q = 0`` (below every walking value: the reference then avoids them).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from benchmarks.hexapod.rollouts import GAIT_TABLE, Trajectory, epsilon_policy, random_policy, roll_out
from sb3_traces.envs.hexapod.constants import N_ACTIONS, N_BOXES

#: share of the gait's actions replaced by random ones in the model data
MODEL_DATA_EPSILON = 0.25


def box_model(trajectories: list[Trajectory], n_boxes: int = N_BOXES, n_actions: int = N_ACTIONS):
    """``(R, P, counts)``: mean reward ``R[s, a]``, transition probabilities ``P[s, a, s']`` and
    visit counts of each (box, action) in the trajectories (zeros where never seen)."""
    counts = np.zeros((n_boxes, n_actions))
    reward_sum = np.zeros((n_boxes, n_actions))
    transitions = np.zeros((n_boxes * n_actions, n_boxes))
    for trajectory in trajectories:
        s, a, s_next = trajectory.boxes[:-1], trajectory.actions, trajectory.boxes[1:]
        np.add.at(counts, (s, a), 1.0)
        np.add.at(reward_sum, (s, a), trajectory.rewards)
        np.add.at(transitions, (s * n_actions + a, s_next), 1.0)
    seen = np.maximum(counts, 1.0)
    return reward_sum / seen, (transitions / seen.reshape(-1, 1)).reshape(n_boxes, n_actions, n_boxes), counts


def policy_q_values(rewards: np.ndarray, transitions: np.ndarray, table: np.ndarray, gamma: float) -> np.ndarray:
    """``Q^pi(s, a) = R(s, a) + gamma sum_s' P(s' | s, a) V^pi(s')`` of the deterministic policy
    ``table`` in the model ``(R, P)``, with ``V^pi = (I - gamma P_pi)^-1 R_pi`` solved exactly."""
    states = np.arange(rewards.shape[0])
    p_pi, r_pi = transitions[states, table], rewards[states, table]
    values = np.linalg.solve(np.eye(states.size) - gamma * p_pi, r_pi)
    return rewards + gamma * transitions @ values


@lru_cache(maxsize=None)
def gait_values(gamma: float, model_steps: int, seed: int, params: tuple[tuple[str, float], ...] = ()) -> np.ndarray:
    """``Q^gait`` at ``gamma`` in the box model from ``model_steps`` steps of each data trajectory
    (``params``: the simulator's constant overrides, as sorted ``(name, value)`` pairs)."""
    env_kwargs = {"params": dict(params)} if params else {}
    data = [roll_out(epsilon_policy(GAIT_TABLE, MODEL_DATA_EPSILON), model_steps, seed, env_kwargs=env_kwargs),
            roll_out(random_policy, model_steps, seed + 1, env_kwargs=env_kwargs)]
    rewards, transitions, _ = box_model(data)
    return policy_q_values(rewards, transitions, GAIT_TABLE, gamma)
