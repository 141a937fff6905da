"""The compiled cart-pole runner: a learner and the noisy pole-and-cart stepped together for a
whole run (docs/experiments.md, "Noisy pole-and-cart"), and the frozen-policy robustness test.

The loop calls the same compiled pieces as the SB3 path, in the same order and with the same
random draws: ``cartpole_step_into`` / ``cartpole_observe_into`` (the allocation-free forms of the
env's ``cartpole_step`` / ``cartpole_observe``) and ``cartpole_box_unchecked`` from
``sb3_traces.envs.cartpole``, and the algorithm's ``act_function`` / ``step_function``. With the
same seed, ``run_cartpole`` and ``Algo("NoisyCartPoleBoxes-v0", seed=seed).learn(n)`` give the
same table (tests/speed/test_equivalence.py):

- learner draws: one uniform per step from ``model._rng`` (the generator the SB3 loop uses);
- env draws: ``numpy.random.default_rng(seed)``, the generator gymnasium makes for
  ``env.reset(seed=seed)``: per reset 4 uniforms (``start_state="random"`` only) then, with the
  noise on, 4 normals (sensor), per step 8 normals with the noise on (4 disturbance, 4 sensor) and
  none without, as ``NoisyCartPoleEnv``;
- a trial ends at failure (terminated, r = -1) or at ``max_episode_steps`` (truncated, the
  registered ``TimeLimit``); the next trial starts with a reset.

Both generators are numpy ``Generator`` objects that numba drives in place, bit-identical to numpy.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numba
import numpy as np

from sb3_traces.common.action_selection import GREEDY
from sb3_traces.common.traces import CONTINUING, TERMINATED, TRUNCATED
from sb3_traces.compiled.behaviour import Behaviour
from sb3_traces.compiled.binding import bind
from sb3_traces.envs.cartpole.boxes import cartpole_box_unchecked
from sb3_traces.envs.cartpole.dynamics import (
    NOISE_DRAWS_PER_STEP,
    cartpole_draws_noise,
    cartpole_next_step_disturbed,
    cartpole_observe_into,
    cartpole_params,
    cartpole_start_trial,
    cartpole_step_into,
)
from sb3_traces.envs.cartpole.env import MAX_EPISODE_STEPS, RANDOM_START_HALF_WIDTH
from sb3_traces.runner.learner import copy_table, make_learner, resolve_algorithm

CARTPOLE_ENV_ID = "NoisyCartPoleBoxes-v0"
#: reward modes of ``NoisyCartPoleEnv`` (its ``reward_mode``)
FAILURE, SURVIVAL = 0, 1
_REWARD_MODES = {"failure": FAILURE, "survival": SURVIVAL}
#: what ended a learning run (``CartPoleRun.stopped_by``), as the compiled loop reports it
STOP_CAUSES = ("criterion", "max_trials", "max_total_steps")
_CRITERION, _MAX_TRIALS, _MAX_TOTAL_STEPS = range(3)


@numba.njit(cache=True, _nrt=False)
def cartpole_reset(env_rng, random_start, params, state, noise, observed):
    """``NoisyCartPoleEnv.reset`` into ``state``: zeros or 4 uniform draws in +-0.05, then, with the
    noise on, 4 sensor draws (into ``noise[4:]``); the trial's step counter to 0; returns the
    observed box."""
    cartpole_start_trial(params)
    for i in range(4):
        state[i] = env_rng.uniform(-RANDOM_START_HALF_WIDTH, RANDOM_START_HALF_WIDTH) if random_start else 0.0
    if cartpole_draws_noise(params):
        for i in range(4, NOISE_DRAWS_PER_STEP):
            noise[i] = env_rng.standard_normal()
    cartpole_observe_into(state, params, noise[4:], observed)
    return cartpole_box_unchecked(observed)


@numba.njit(cache=True, _nrt=False)
def cartpole_env_step(state, action, params, env_rng, noise, observed):
    """``NoisyCartPoleEnv.step`` for the BOXES observation, in place (``state`` becomes the next true
    state): with the noise on, 8 normal draws into ``noise`` (4 disturbance, then 4 sensor, the
    env's order), none without; the disturbance on the steps its interval falls on (counted in
    ``params``); returns ``(box, failed)``. No allocation, no reference counting."""
    if cartpole_draws_noise(params):
        for i in range(NOISE_DRAWS_PER_STEP):
            noise[i] = env_rng.standard_normal()
    disturb = cartpole_next_step_disturbed(params)
    failed = cartpole_step_into(state, action, params, noise[:4], state, disturb)
    cartpole_observe_into(state, params, noise[4:], observed)
    return cartpole_box_unchecked(observed), failed


def cartpole_learning_loop(learner_step, learner_act):
    """The learning run's loop for one learner (its compiled ``step_function`` and ``act_function``)."""

    def learn_until_criterion(
        table, learner_state, params, random_start, reward_mode, mode, temperature, epsilon, beta, gamma,
        max_episode_steps, criterion, max_trials, max_total_steps, learner_rng, env_rng, trial_lengths,
    ):
        """Learn until one trial lasts ``criterion`` steps, ``max_trials`` trials or ``max_total_steps``.

        Returns ``(criterion_trial or -1, total_steps, trials, updates, non_policy_actions, stop)``
        with ``stop`` the index in ``STOP_CAUSES`` of what ended the run; ``trial_lengths[i]`` is the
        length of trial ``i``.
        """
        behaviour = Behaviour(mode, temperature, epsilon)
        state, noise, observed = np.zeros(4), np.zeros(NOISE_DRAWS_PER_STEP), np.zeros(4)
        s = cartpole_reset(env_rng, random_start, params, state, noise, observed)
        steps = 0
        trials = 0
        updates = 0
        non_policy = 0
        criterion_trial = -1
        stop = _MAX_TOTAL_STEPS
        t = 0
        while steps < max_total_steps:
            a, is_policy = learner_act(table, s, mode, temperature, epsilon, learner_rng.random())
            if not is_policy:
                non_policy += 1
            s_next, failed = cartpole_env_step(state, a, params, env_rng, noise, observed)
            t += 1
            steps += 1
            r = 1.0 if reward_mode == SURVIVAL else (-1.0 if failed else 0.0)
            outcome = CONTINUING
            if failed:
                outcome = TERMINATED
            elif t >= max_episode_steps:
                outcome = TRUNCATED
            updates += learner_step(table, learner_state, 0, s, a, is_policy, r, outcome, s_next, beta, gamma, behaviour)
            s = s_next
            if outcome != CONTINUING or t >= criterion:
                trial_lengths[trials] = t
                trials += 1
                if t >= criterion:
                    criterion_trial = trials
                    stop = _CRITERION
                    break
                if trials >= max_trials:
                    stop = _MAX_TRIALS
                    break
                s = cartpole_reset(env_rng, random_start, params, state, noise, observed)
                t = 0
        return criterion_trial, steps, trials, updates, non_policy, stop

    return learn_until_criterion


def cartpole_frozen_loop(learner_act):
    """The robustness test's loop for one learner's compiled ``act_function`` (no learning)."""

    def greedy_restarts(table, params, restarts, criterion, env_rng, balanced_steps):
        """Greedy policy, no learning: ``restarts`` trials from random small starts (+-0.05) of at
        most ``criterion`` steps; ``balanced_steps[i]`` = steps trial ``i`` lasted. Returns how many
        lasted ``criterion`` steps."""
        state, noise, observed = np.zeros(4), np.zeros(NOISE_DRAWS_PER_STEP), np.zeros(4)
        score = 0
        for i in range(restarts):
            s = cartpole_reset(env_rng, True, params, state, noise, observed)
            t = 0
            while t < criterion:
                a, _ = learner_act(table, s, GREEDY, 1.0, 0.0, 0.5)
                s, failed = cartpole_env_step(state, a, params, env_rng, noise, observed)
                t += 1
                if failed:
                    break
            balanced_steps[i] = t
            if t >= criterion:
                score += 1
        return score

    return greedy_restarts


@dataclass
class CartPoleRun:
    """One learning run on the noisy cart-pole.

    :param algorithm: the algorithm's class name
    :param seed: the run's seed
    :param trials_to_criterion: trials up to and including the first that lasted ``criterion``
        steps, or None when the run was censored (``max_trials`` or ``max_total_steps`` hit first)
    :param steps: environment steps of the whole run
    :param trials: trials started and finished
    :param stopped_by: what ended the run: ``"criterion"``, or the cap that censored it
        (``"max_trials"`` or ``"max_total_steps"``)
    :param trial_lengths: steps of each trial
    :param table: the learnt table (a copy of the model's ``learning_table``: an array, or a
        namedtuple of arrays for AHC and BOXES)
    :param updates: table entries updated
    :param non_policy_actions: exploratory (non-policy) actions taken
    :param settings: the run's settings (noise, learning parameters, limits)
    """

    algorithm: str
    seed: int
    trials_to_criterion: int | None
    steps: int
    trials: int
    stopped_by: str
    trial_lengths: np.ndarray = field(repr=False)
    table: np.ndarray = field(repr=False)
    updates: int
    non_policy_actions: int
    settings: dict[str, Any]

    @property
    def censored(self) -> bool:
        """True when the run stopped before any trial reached the criterion."""
        return self.trials_to_criterion is None

    def summary(self) -> dict[str, Any]:
        """JSON-friendly metrics (no arrays)."""
        return {
            "algorithm": self.algorithm,
            "seed": self.seed,
            "trials_to_criterion": self.trials_to_criterion,
            "censored": self.censored,
            "steps": self.steps,
            "trials": self.trials,
            "stopped_by": self.stopped_by,
            "updates": self.updates,
            "non_policy_actions": self.non_policy_actions,
            **self.settings,
        }


def _noise(noise_model, noise_level, sensor_noise, disturbance, disturbance_interval, disturbance_target):
    """``(the env's noise keyword arguments, the parameter array)``, validated by ``cartpole_params``
    (the env's own check)."""
    params = cartpole_params(noise_model, noise_level, disturbance, sensor_noise,
                             disturbance_interval=disturbance_interval, disturbance_target=disturbance_target)
    kwargs = dict(
        noise_model=noise_model, noise_level=float(noise_level), sensor_noise=bool(sensor_noise),
        disturbance=bool(disturbance), disturbance_interval=int(disturbance_interval),
        disturbance_target=disturbance_target,
    )
    return kwargs, params


def run_cartpole(
    algorithm: Any,
    seed: int,
    noise_model: str = "proportional",
    noise_level: float = 0.0,
    sensor_noise: bool = True,
    disturbance: bool = True,
    disturbance_interval: int = 1,
    disturbance_target: str = "state",
    learning_rate: float = 0.5,
    gamma: float | None = None,
    temperature: float | None = None,
    max_trials: int = 10_000,
    criterion: int = 10_000,
    max_total_steps: int = 50_000_000,
    max_episode_steps: int | None = None,
    start_state: str = "zero",
    reward_mode: str = "failure",
    **algorithm_kwargs: Any,
) -> CartPoleRun:
    """Learn the noisy 162-box cart-pole in one compiled loop until a trial balances ``criterion`` steps.

    The same run as ``Algo("NoisyCartPoleBoxes-v0", seed=seed, ...).learn(...)`` stopped at the
    criterion, with the table allocated by the algorithm class itself.

    :param algorithm: a name of ``sb3_traces.ALGOS`` (``"ctrace"``) or a tabular algorithm class
    :param seed: seed of every draw (learner and env)
    :param noise_model: ``"proportional"`` (model 1) or ``"normalised"`` (model 2)
    :param noise_level: sigma as a fraction (0.0-0.08 in the paper)
    :param sensor_noise: perturb what the learner observes
    :param disturbance: perturb the true state (every ``disturbance_interval``-th step)
    :param disturbance_interval: k >= 1: the disturbance acts on steps k, 2k, ... of a trial (1: every step)
    :param disturbance_target: ``"state"`` (``sigma |v|``) or ``"increment"`` (``sigma |dv|``, model 1)
    :param learning_rate: beta, a constant (schedules are for the SB3 path)
    :param gamma: discount (None: the class default)
    :param temperature: Boltzmann temperature (None: the class default)
    :param max_trials: censoring cap on trials
    :param criterion: steps one trial must balance (the paper: 10,000 = 200 s)
    :param max_total_steps: censoring cap on environment steps
    :param max_episode_steps: time limit of a trial (truncation); None: ``max(criterion, 10_000)``
        as registered (so a trial is cut exactly where the criterion is met)
    :param start_state: ``"zero"`` (pole.c) or ``"random"`` (+-0.05 per variable)
    :param reward_mode: ``"failure"`` (r = -1 at failure, the paper's) or ``"survival"`` (+1 per step)
    :param algorithm_kwargs: further constructor arguments of the algorithm
    """
    noise, params = _noise(noise_model, noise_level, sensor_noise, disturbance, disturbance_interval, disturbance_target)
    if reward_mode not in _REWARD_MODES:
        raise ValueError(f"reward_mode must be 'failure' or 'survival', got {reward_mode!r}")
    env_kwargs = dict(noise, reward_mode=reward_mode)
    if start_state not in ("zero", "random"):
        raise ValueError(f"start_state must be 'zero' or 'random', got {start_state!r}")
    max_episode_steps = max(criterion, MAX_EPISODE_STEPS) if max_episode_steps is None else int(max_episode_steps)
    for name, value in (("criterion", criterion), ("max_trials", max_trials), ("max_total_steps", max_total_steps),
                        ("max_episode_steps", max_episode_steps)):
        if int(value) < 1:
            raise ValueError(f"{name} must be >= 1, got {value}")
    if criterion > max_episode_steps:
        raise ValueError(
            f"criterion ({criterion}) exceeds max_episode_steps ({max_episode_steps}): no trial could reach it; "
            f"raise max_episode_steps or leave it None"
        )
    setup = make_learner(
        algorithm, CARTPOLE_ENV_ID, seed, dict(env_kwargs, start_state=start_state),
        learning_rate=learning_rate, gamma=gamma, temperature=temperature, **algorithm_kwargs,
    )
    loop = bind(cartpole_learning_loop, learner_step=setup.step_function, learner_act=setup.act_function)
    trial_lengths = np.zeros(int(max_trials), dtype=np.int64)
    criterion_trial, steps, trials, updates, non_policy, stop = loop(
        setup.table, setup.learner_state, params, start_state == "random", _REWARD_MODES[reward_mode],
        int(setup.mode), setup.temperature, setup.epsilon, setup.beta, setup.gamma,
        max_episode_steps, int(criterion), int(max_trials), int(max_total_steps),
        setup.learner_rng, np.random.default_rng(seed), trial_lengths,
    )
    settings = dict(
        env_kwargs, start_state=start_state, learning_rate=setup.beta, gamma=setup.gamma,
        temperature=setup.temperature, criterion=int(criterion), max_trials=int(max_trials),
        max_total_steps=int(max_total_steps), max_episode_steps=max_episode_steps,
    )
    return CartPoleRun(
        algorithm=setup.name, seed=seed, trials_to_criterion=None if criterion_trial < 0 else int(criterion_trial),
        steps=int(steps), trials=int(trials), stopped_by=STOP_CAUSES[stop],
        trial_lengths=trial_lengths[:trials].copy(),
        table=copy_table(setup.table), updates=int(updates), non_policy_actions=int(non_policy), settings=settings,
    )


def cartpole_robustness(
    run_or_table: CartPoleRun | np.ndarray,
    algorithm: Any,
    seed: int,
    noise_model: str = "proportional",
    noise_level: float = 0.0,
    sensor_noise: bool = True,
    disturbance: bool = True,
    disturbance_interval: int = 1,
    disturbance_target: str = "state",
    restarts: int = 20,
    criterion: int = 10_000,
) -> int:
    """Robustness score (docs/experiments.md): with learning frozen and the greedy policy, restart
    ``restarts`` times from random small initial states (uniform +-0.05 per variable); count the
    restarts that balance ``criterion`` steps.

    :param run_or_table: a :class:`CartPoleRun` or a learnt table (the algorithm's ``learning_table``:
        an array, or a namedtuple of arrays for AHC and BOXES); it is not modified
    :param algorithm: the algorithm (name or class) whose ``act_function`` reads the table
    :param seed: seed of the restarts' draws (use a seed different from the learning run's)
    :param noise_model, noise_level, sensor_noise, disturbance, disturbance_interval, disturbance_target:
        the env's noise, as in :func:`run_cartpole`
    :return: the score, 0..``restarts``
    """
    table = run_or_table.table if isinstance(run_or_table, CartPoleRun) else run_or_table
    if restarts < 1 or criterion < 1:
        raise ValueError(f"restarts and criterion must be >= 1, got {restarts} and {criterion}")
    cls = resolve_algorithm(algorithm)
    loop = bind(cartpole_frozen_loop, learner_act=cls.act_function)
    _, params = _noise(noise_model, noise_level, sensor_noise, disturbance, disturbance_interval, disturbance_target)
    balanced = np.zeros(int(restarts), dtype=np.int64)
    return int(loop(copy_table(table), params, int(restarts), int(criterion), np.random.default_rng(seed), balanced))
