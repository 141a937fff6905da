"""The practical limit of the compiled runner: cart-pole and 1-step Q-learning written by hand in
one compiled loop, no framework (no parameter array, no function boundaries, no learner state).

It does the necessary work of ``run_cartpole("qlearning", ...)`` on model 1 (proportional noise),
and no more: gymnasium CartPole's Euler step with pole.c's constants as literals, the disturbance
and the sensor reading drawn only when the noise is on (8 standard normals a step, 4 a reset, as
the environment draws them), the 162 BOXES, Boltzmann over the 2 actions (one ``exp``: the larger
value's weight is 1) and the 1-step Q-learning update, one uniform per step. Written with the
runner's arithmetic in the runner's order and fed the same generators, it gives the runner's trials
and table bit for bit (``benchmarks/throughput.py`` checks this before timing it), so the two
loops demonstrably do the same work.
"""

from __future__ import annotations

import math

import numba
import numpy as np

_THETA_LIMIT = 12 * 2 * math.pi / 360
_START_BOX = 1 + 3 + 27 + 54  # the box of the zero state


@numba.njit(cache=True)
def _box(x, x_dot, theta, theta_dot):
    """pole.c's get_box without the failure test."""
    box = 0 if x < -0.8 else (1 if x < 0.8 else 2)
    box += 0 if x_dot < -0.5 else (3 if x_dot < 0.5 else 6)
    if theta < -0.1047192:
        pass
    elif theta < -0.0174532:
        box += 9
    elif theta < 0.0:
        box += 18
    elif theta < 0.0174532:
        box += 27
    elif theta < 0.1047192:
        box += 36
    else:
        box += 45
    box += 0 if theta_dot < -0.87266 else (54 if theta_dot < 0.87266 else 108)
    return box


@numba.njit(cache=True)
def hand_written_q_learning(q, steps, sigma, temperature, beta, gamma, learner_rng, env_rng):
    """``steps`` steps of 1-step Q-learning on the 162-box cart-pole (model 1 noise at level
    ``sigma`` on both the state and the reading; none at 0); ``q`` is updated in place.
    Returns the number of failures (trials ended)."""
    noisy = sigma != 0.0
    x = x_dot = theta = theta_dot = 0.0
    s = _START_BOX
    if noisy:  # the reset's sensor reading of the zero state: 4 draws, no change
        for _ in range(4):
            env_rng.standard_normal()
    failures = 0
    for _ in range(steps):
        q0, q1 = q[s, 0], q[s, 1]
        q_max = q0 if q0 >= q1 else q1
        w0 = 1.0 if q0 == q_max else np.exp((q0 - q_max) / temperature)
        w1 = 1.0 if q1 == q_max else np.exp((q1 - q_max) / temperature)
        threshold = learner_rng.random() * (w0 + w1)
        a = 0 if w0 > threshold else (1 if w0 + w1 > threshold else (0 if q0 >= q1 else 1))
        force = 10.0 if a == 1 else -10.0
        costheta, sintheta = math.cos(theta), math.sin(theta)
        temp = (force + 0.05 * (theta_dot * theta_dot) * sintheta) / 1.1
        thetaacc = (9.8 * sintheta - costheta * temp) / (0.5 * (4.0 / 3.0 - 0.1 * (costheta * costheta) / 1.1))
        xacc = temp - 0.05 * thetaacc * costheta / 1.1
        x, x_dot, theta, theta_dot = x + 0.02 * x_dot, x_dot + 0.02 * xacc, theta + 0.02 * theta_dot, theta_dot + 0.02 * thetaacc
        if noisy:
            x = x + sigma * abs(x) * env_rng.standard_normal()
            x_dot = x_dot + sigma * abs(x_dot) * env_rng.standard_normal()
            theta = theta + sigma * abs(theta) * env_rng.standard_normal()
            theta_dot = theta_dot + sigma * abs(theta_dot) * env_rng.standard_normal()
            box = _box(
                x + sigma * abs(x) * env_rng.standard_normal(), x_dot + sigma * abs(x_dot) * env_rng.standard_normal(),
                theta + sigma * abs(theta) * env_rng.standard_normal(),
                theta_dot + sigma * abs(theta_dot) * env_rng.standard_normal(),
            )
        else:
            box = _box(x, x_dot, theta, theta_dot)
        failed = x < -2.4 or x > 2.4 or theta < -_THETA_LIMIT or theta > _THETA_LIMIT
        if failed:
            target = -1.0
        else:
            n0, n1 = q[box, 0], q[box, 1]
            target = 0.0 + gamma * (n0 if n0 >= n1 else n1)
        q[s, a] = (1.0 - beta) * q[s, a] + beta * target
        s = box
        if failed:
            failures += 1
            x = x_dot = theta = theta_dot = 0.0
            s = _START_BOX
            if noisy:
                for _ in range(4):
                    env_rng.standard_normal()
    return failures


def check_same_work(run) -> None:
    """Raise AssertionError unless the hand loop, fed the generators ``run_cartpole`` used (the model's
    learner generator for ``run.seed``, ``default_rng(run.seed)``), reproduces ``run``: a QLearning
    run on model 1 with both noise switches on, no criterion or time limit reached."""
    from sb3_traces import QLearning

    settings = run.settings
    assert run.algorithm == "QLearning" and settings["noise_model"] == "proportional"
    assert settings["sensor_noise"] and settings["disturbance"] and run.trials_to_criterion is None
    learner_rng = QLearning("NoisyCartPoleBoxes-v0", seed=run.seed)._rng
    q = np.zeros((162, 2))
    failures = hand_written_q_learning(
        q, run.steps, settings["noise_level"], settings["temperature"], settings["learning_rate"], settings["gamma"],
        learner_rng, np.random.default_rng(run.seed),
    )
    assert failures == run.trials and np.array_equal(q, run.table), "the hand loop does not do the runner's work"
