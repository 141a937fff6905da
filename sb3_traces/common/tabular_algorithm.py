"""The tabular algorithm base: SB3's ``BaseAlgorithm`` machinery around a compiled per-step rule.

Subclasses name their compiled step function (``step_function``); this class runs the
environment, draws the exploration noise, applies the rule to every env of the vectorised step,
and keeps every SB3 behaviour: callbacks (``on_step`` may stop training), the episode-info buffer,
``dump_logs``/``log_interval``, progress bar, learning-rate schedules,
``learn(reset_num_timesteps=False)``, save/load, ``predict`` and seeding.
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any, Callable, ClassVar, TypeVar

import gymnasium as gym
import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback, ConvertCallback
from stable_baselines3.common.env_util import is_wrapped
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule
from stable_baselines3.common.utils import FloatSchedule, safe_mean
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.common.vec_env.patch_gym import _patch_env

from sb3_traces.common.action_selection import EXPLORATION_MODES, q_table_act
from sb3_traces.common import log_schedule, scale_free
from sb3_traces.common.task_declarations import declared_discount, declared_relative_temperature
from sb3_traces.common.docstrings import (
    complete_parameters, constructor_parameters, documented_parameters, parameter_texts,
)
from sb3_traces.common.exploration_monitor import ExplorationMonitor
from sb3_traces.common.lean_vec_env import LeanVecEnv, is_own_env
from sb3_traces.common.loaded_model import check_loaded_model
from sb3_traces.common.observation import WholeNumberObservations, check_action_space
from sb3_traces.common.saved_by import check_saved_by
from sb3_traces.common.traces import TERMINATED, TRUNCATED, allocate_traces, trace_active_pairs
from sb3_traces.common.validation import (
    check_epsilon,
    check_gamma,
    epsilon_value,
    learning_rate_value,
    temperature_value,
    check_learning_rate,
    check_relative_temperature,
    check_rewards,
    check_total_timesteps,
)
from sb3_traces.compiled.learn_loop import (
    ACTIONS, ACTIVE_SUM, INVALID_STEP, LOG_COUNTERS, N_COUNTERS, NON_POLICY, UPDATES, LearnLoop,
    compiled_act_batch, compiled_step_batch, no_active_pairs,
)

SelfTabular = TypeVar("SelfTabular", bound="TabularAlgorithm")

_DEEP_POLICY_NAMES = ("MlpPolicy", "CnnPolicy", "MultiInputPolicy")
_INT64 = np.dtype(np.int64)


def _environment_first(env: Any, policy: Any, aliases: dict[str, type]) -> tuple[Any, Any]:
    """Accept ``Algo(env)`` (ours) and SB3's positional habit ``Algo("TabularQPolicy", env)``."""
    policy_like = (isinstance(env, str) and env in aliases) or (isinstance(env, type) and issubclass(env, BasePolicy))
    if policy_like:
        return policy, env
    if isinstance(env, str) and env in _DEEP_POLICY_NAMES:
        raise TypeError(
            f"{env!r} is a deep-RL policy name; tabular learners take the environment first, e.g. "
            f"CTrace('NonMarkov-v0') or CTrace(env=..., policy='TabularQPolicy')."
        )
    return env, policy


class TabularAlgorithm(BaseAlgorithm):
    """Base of the tabular value learners (one shared table, one trace set per environment).

    Each subclass's docstring documents its own parameters; the entries below are appended to it
    for every parameter it leaves undocumented (``__init_subclass__``), so ``help(CTrace)`` lists
    them all. The exact update rules: ``docs/algorithms.md``.

    :param env: the environment (an id such as ``"Hexapod-v0"``, an Env or a VecEnv); comes first
    :param policy: the policy class or alias; the tabular Q-table by default
    :param learning_rate: beta in (0, 1], a float or a schedule of the remaining progress (None: the
        algorithm's own ``default_learning_rate``, chosen by the rule of docs/algorithms.md, "Defaults")
    :param gamma: discount factor in [0, 1); None (default): the one the env declares for its task
        (``metadata["discount"]``: 0.9 on the hexapod), else 0.99 (``sb3_traces/common/task_declarations.py``)
    :param temperature: Boltzmann temperature: ``"auto"`` (default: ``relative_temperature`` times
        the table's mean action gap, so it follows the reward's scale; see
        ``sb3_traces/common/scale_free.py``), or T > 0 in reward units (a float or a schedule; the
        paper's T)
    :param exploration: ``"boltzmann"`` (default, as in the paper) or ``"epsilon_greedy"``
    :param epsilon: exploration probability for ``"epsilon_greedy"`` (a float or a schedule)
    :param q_init: initial value of the table: ``"optimistic"`` (default: every entry never updated
        holds the largest discounted run of rewards seen so far, at least 0), or a number
    :param relative_temperature: with ``temperature="auto"``, T as a fraction of the mean action gap
        (None: the one the env declares for its task, ``metadata["relative_temperature"]``: 0.1 on
        the hexapod, else the algorithm's own ``default_relative_temperature``)
    :param log_interval: default number of episodes between two log dumps (``learn`` can override)
    :param policy_kwargs: extra keyword arguments of the policy
    :param stats_window_size: episodes averaged for ``rollout/ep_rew_mean`` and ``ep_len_mean``
    :param tensorboard_log: directory of TensorBoard logs (None: no logging)
    :param verbose: 0 silent, 1 training information
    :param seed: seed of every random draw (env, exploration): same seed, same table
    :param device: ignored beyond ``"cpu"``: tables live in main memory
    :param monitor_wrapper: wrap a single env in SB3's ``Monitor`` (needed for ``ep_rew_mean``)
    :param _init_setup_model: build the table now (SB3's ``load`` passes False)
    """

    #: the name ``ALGOS``, the command line and rl-zoo3 know the learner by (``sb3_traces/registry.py``)
    name: ClassVar[str]
    #: the policies the learner accepts by name, its default first (SB3's convention: each learner
    #: names its own, so this base sits below ``sb3_traces/policies/``)
    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {}
    policy: BasePolicy
    #: the compiled per-env step rule ``step(table, state, e, s, a, is_policy, r, outcome, s_next, beta,
    #: gamma, behaviour) -> updates``: ``table`` is ``policy.learning_table``, ``state`` the learner
    #: state, ``behaviour`` the policy that chose ``a`` (``compiled/behaviour.py``)
    step_function: ClassVar[Callable]
    #: the compiled ``act(table, s, mode, temperature, epsilon, u) -> (action, is_policy)``
    act_function: ClassVar[Callable] = q_table_act
    #: whether the learner state is a P-Trace trace set (``common/traces.py``): P-, Q- and C-Trace
    uses_traces: ClassVar[bool] = False
    #: ``relative_temperature`` when none is given and the env declares none
    #: (``sb3_traces/common/scale_free.py``: chosen per algorithm by one rule, docs/algorithms.md)
    default_relative_temperature: ClassVar[float] = scale_free.RELATIVE_TEMPERATURE
    #: ``learning_rate`` when none is given: the paper's learning factor unless the rule of
    #: docs/algorithms.md, "Defaults" (``benchmarks/defaults/exploration.py``) chose another
    default_learning_rate: ClassVar[float] = 0.5
    #: parameters of this base class that a subclass accepts (through ``**kwargs``) but does not use;
    #: its docstring leaves them out
    ignored_parameters: ClassVar[tuple[str, ...]] = ()

    def __init_subclass__(cls, **kwargs: Any) -> None:
        """Append the base class's ``:param:`` entries that the subclass's docstring leaves out (a
        subclass that documents ``kwargs`` itself, or has no docstring, is left as it is)."""
        super().__init_subclass__(**kwargs)
        if cls.__doc__ is None:
            return
        base_init = None if "kwargs" in documented_parameters(cls.__doc__) else TabularAlgorithm.__init__
        names = constructor_parameters(cls, base_init, cls.ignored_parameters)
        cls.__doc__ = complete_parameters(cls.__doc__, names, parameter_texts(TabularAlgorithm.__doc__))

    def __init__(
        self,
        env: GymEnv | str | None = None,
        policy: str | type[BasePolicy] = "TabularQPolicy",
        learning_rate: float | Schedule | None = None,
        gamma: float | None = None,
        temperature: float | Schedule | str = scale_free.AUTO,
        exploration: str = "boltzmann",
        epsilon: float | Schedule = 0.1,
        q_init: float | str = scale_free.OPTIMISTIC,
        relative_temperature: float | None = None,
        log_interval: int = 100,
        policy_kwargs: dict[str, Any] | None = None,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "cpu",
        monitor_wrapper: bool = True,
        _init_setup_model: bool = True,
    ) -> None:
        env, policy = _environment_first(env, policy, self.policy_aliases)
        name = type(self).__name__
        if learning_rate is None:
            learning_rate = self.default_learning_rate
        check_learning_rate(learning_rate, name)
        if gamma is not None:
            check_gamma(gamma, name)
        if exploration not in EXPLORATION_MODES or exploration == "greedy":
            raise ValueError(f"{name}: exploration must be 'boltzmann' or 'epsilon_greedy', got {exploration!r}")
        scale_free.check_temperature_setting(temperature, name)
        check_epsilon(epsilon, name)
        q_init = scale_free.resolve_q_init(q_init, name)
        if env is not None and not isinstance(env, str) and hasattr(env, "action_space"):
            check_action_space(env.action_space, name)
        super().__init__(
            policy=policy,
            env=env,
            learning_rate=learning_rate,
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            device="cpu",
            support_multi_env=True,
            monitor_wrapper=monitor_wrapper,
            seed=seed,
        )
        self.gamma = declared_discount(self.env) if gamma is None else float(gamma)
        self.temperature = temperature
        self.exploration = exploration
        self.epsilon = epsilon
        self.q_init = q_init
        if relative_temperature is None:
            relative_temperature = declared_relative_temperature(self.env, self.default_relative_temperature)
        check_relative_temperature(relative_temperature, name)
        self.relative_temperature = float(relative_temperature)
        self._best_run = 0.0  # the largest discounted run of rewards seen (saved with the model): the optimistic start
        self.log_interval = int(log_interval)
        self.algorithm_name = name
        if _init_setup_model:
            self._setup_model()

    # ------------------------------------------------------------------ set-up
    def _setup_model(self) -> None:
        """Build the table (policy), the schedules, the generator and the trace sets."""
        name = type(self).__name__
        check_action_space(self.action_space, name)
        self._setup_lr_schedule()
        self._setup_exploration_schedules()
        self.set_random_seed(self.seed)
        learner_seed, policy_seed = np.random.SeedSequence(self.seed).spawn(2)
        self._rng = np.random.default_rng(learner_seed)
        self._policy_seed = int(policy_seed.generate_state(1)[0])
        self.policy = self._build_policy()
        self._reset_learner_state()

    def _build_policy(self) -> BasePolicy:
        """The policy holding the table(s); subclasses with other tables (AHC, BOXES) override this.

        It must offer ``encoder``, ``act(states, deterministic, uniforms)`` and ``learning_table``.
        """
        return self.policy_class(
            self.observation_space,
            self.action_space,
            self.lr_schedule,
            temperature=self._temperature_at(1.0),
            exploration=self.exploration,
            epsilon=float(self._epsilon_schedule(1.0)),
            q_init=self.initial_value,
            seed=self._policy_seed,
            **self.policy_kwargs,
        )

    def _setup_exploration_schedules(self) -> None:
        auto = isinstance(self.temperature, str)
        self._temperature_schedule = None if auto else FloatSchedule(self.temperature)
        self._epsilon_schedule = FloatSchedule(self.epsilon)

    def _temperature_at(self, progress_remaining: float) -> float:
        """The schedule's (or the constant's) T; with ``temperature="auto"`` the current table's
        (before there is a table: the tied table's)."""
        if self._temperature_schedule is None:
            if getattr(self, "policy", None) is None:
                return scale_free.TIED_TEMPERATURE
            return scale_free.auto_temperature(self.q_table, self.relative_temperature)
        return temperature_value(float(self._temperature_schedule(progress_remaining)), progress_remaining,
                                 type(self).__name__)

    @property
    def initial_value(self) -> float:
        """The value of a table entry never updated: ``q_init``, or the optimistic start
        ``max(0, G)``, ``G`` the largest discounted run of rewards seen so far (with a single action,
        a prediction problem, there is nothing to explore and entries start at 0)."""
        if self.q_init == scale_free.OPTIMISTIC:
            if self.action_space.n < 2:
                return 0.0
            return scale_free.optimistic_bound(self._best_run)
        return self.q_init

    def _raise_optimistic_bound(self, table: np.ndarray, best_run: float) -> None:
        """A discounted run of rewards above every earlier one raises the entries never updated."""
        old = self.initial_value
        self._best_run = best_run
        scale_free.raise_bound(table, old, self.initial_value)

    @property
    def _exploration_monitor(self) -> ExplorationMonitor:
        """The model's monitor of degenerate exploration (made on first use, not saved)."""
        if getattr(self, "_monitor", None) is None:
            self._monitor = ExplorationMonitor(type(self).__name__, self.action_space.n, bool(self.uses_traces))
        return self._monitor

    def _exploration_text(self) -> str:
        if self.exploration == "epsilon_greedy":
            return f"epsilon-greedy, epsilon {self.policy.epsilon:g}"
        automatic = " (temperature='auto')" if self._temperature_schedule is None else ""
        return f"Boltzmann, T {self.policy.temperature:.3g}{automatic}"

    def _allocate_learner_state(self, n_envs: int) -> Any:
        """Per-env working memory of the rule, first axis = env: the trace sets of P-, Q- and C-Trace
        (``common/traces.py``: O(active pairs), growing as needed), an empty one for 1-step
        Q-learning. Subclasses override it (a namedtuple of arrays); an allocation that would not
        fit in memory raises MemoryError here, at construction."""
        return allocate_traces(n_envs, self.policy.q_table.size if self.uses_traces else 0)

    def _reset_learner_state(self) -> None:
        n_envs = self.n_envs if getattr(self, "n_envs", None) else 1
        self._learner_state = self._allocate_learner_state(n_envs)
        self._stats = np.zeros(N_COUNTERS)  # since the last log dump, and since the monitor's window began
        self._reward_runs = np.zeros(n_envs)  # per env, the discounted run of rewards so far this episode
        self._n_updates = 0

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "_learner_state", "_stats", "_monitor", "_reward_runs"]

    def set_env(self, env: GymEnv, force_reset: bool = True) -> None:
        """Replace the environment; the trace sets start empty for the new env(s)."""
        super().set_env(env, force_reset)
        self._reset_learner_state()

    @property
    def q_table(self) -> np.ndarray:
        """The learnt table Q, a numpy array (n_states, n_actions) sharing memory with the model."""
        return self.policy.q_table

    @classmethod
    def load(cls: type[SelfTabular], path: Any, env: GymEnv | None = None, device: Any = "auto", **kwargs: Any) -> SelfTabular:
        """SB3's ``load``, refusing a file saved by a different algorithm (with a message saying which)
        before anything in it is unpickled; ``env`` may be an env id as in the constructor.

        A model file is code: as with SB3 (its "save format" guide), the archive's ``data`` entry
        holds cloudpickled objects (the spaces, schedules, the policy class) that run when they are
        loaded. Load only files you trust. The algorithm is read first from that entry's plain JSON
        (the ``algorithm_name`` string, which is never pickled), so a file from another algorithm, or
        not from this package, is refused without unpickling any of it.
        """
        check_saved_by(cls, path)
        if isinstance(env, str):  # an env id, as the constructor takes (SB3's load needs an Env)
            env = gym.make(env)
        model = super().load(path, env=env, device="cpu", **kwargs)
        check_loaded_model(model, path, overridden=kwargs.get("custom_objects") or ())
        return model

    # ------------------------------------------------------------------ learning
    def _setup_learn(self, total_timesteps, callback=None, reset_num_timesteps=True, tb_log_name="run", progress_bar=False):
        env_will_reset = reset_num_timesteps or self._last_obs is None
        result = super()._setup_learn(total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar)
        if env_will_reset:
            self._reset_learner_state()
        return result

    def learn(
        self: SelfTabular,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int | None = None,
        tb_log_name: str | None = None,
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfTabular:
        """Run the environment(s) for ``total_timesteps`` steps, updating the table every step.

        :param total_timesteps: number of environment steps (summed over envs)
        :param callback: SB3 callback(s), called after every step; returning False stops training
        :param log_interval: episodes between log dumps (None: the model's ``log_interval``; 0: never);
            with long episodes a dump at least every ten times as many steps (``common/log_schedule.py``)
        :param tb_log_name: TensorBoard run name (default: the algorithm's name)
        :param reset_num_timesteps: start counting (and the episodes) afresh
        :param progress_bar: show a tqdm/rich progress bar
        """
        if self.env is None:
            raise ValueError(
                f"{type(self).__name__} has no environment: pass env= to {type(self).__name__}.load(...) or call set_env(env)."
            )
        total_timesteps = check_total_timesteps(total_timesteps, type(self).__name__)
        log_interval = self.log_interval if log_interval is None else log_interval
        scale_free.check_temperature_setting(self.temperature, type(self).__name__)
        check_epsilon(self.epsilon, type(self).__name__)
        self._setup_exploration_schedules()
        total_timesteps, callback = self._setup_learn(
            total_timesteps, callback, reset_num_timesteps, tb_log_name or type(self).__name__, progress_bar
        )
        callback.on_training_start(locals(), globals())
        callback.on_rollout_start()
        self._run(total_timesteps, callback, log_interval)
        callback.on_rollout_end()
        callback.on_training_end()
        return self

    @staticmethod
    def _wrap_env(env: GymEnv, verbose: int = 0, monitor_wrapper: bool = True) -> VecEnv:
        """SB3's wrapping, except that one of this package's own envs goes into a
        :class:`~sb3_traces.common.lean_vec_env.LeanVecEnv` (DummyVecEnv without the per-step deep
        copies) instead of a ``DummyVecEnv``; Monitor and every check as in SB3."""
        if not isinstance(env, VecEnv) and is_own_env(env):
            env = _patch_env(env)
            if monitor_wrapper and not is_wrapped(env, Monitor):
                if verbose >= 1:
                    print("Wrapping the env with a `Monitor` wrapper")
                env = Monitor(env)
            env = LeanVecEnv([lambda: env])
        elif not isinstance(env, VecEnv) and isinstance(env.observation_space, (spaces.Discrete, spaces.MultiDiscrete)):
            env = WholeNumberObservations(env)  # before the VecEnv's integer buffer truncates 2.7 to 2
        return BaseAlgorithm._wrap_env(env, verbose, monitor_wrapper)

    def _run(self, total_timesteps: int, callback: BaseCallback, log_interval: int) -> None:
        """The step loop: select, step the env, check, update the table, callbacks and logs.

        Per step two compiled calls (the class's ``act_function`` and ``step_function`` over the
        envs, ``compiled/learn_loop.py``), no torch, no ``policy.predict``: the table is the policy's
        ``learning_table`` (a numpy view of its parameter). Bad data (a non-finite reward, an
        observation outside the space, a schedule's value out of range) raises the validators'
        errors before the table is touched. Without a callback (``callback=None``, no progress bar)
        SB3's per-step callback calls are skipped: they would call nothing. The scale-free defaults
        (``common/scale_free.py``) act here: the automatic temperature is refreshed every
        ``refresh_interval`` steps, and a discounted run of rewards above every earlier one raises
        the optimistic start before the step's update. Each part is a method below.
        """
        env, encoder, n_envs = self.env, self.policy.encoder, self.env.num_envs
        table = self.policy.learning_table
        calls_back = not (type(callback) is ConvertCallback and callback.callback is None)
        scheduled = callable(self.temperature) or callable(self.epsilon)
        constant_beta = None if callable(self.learning_rate) else float(self.lr_schedule(1.0))
        auto_temperature, optimistic, monitor = self._scale_free_parts(table)
        refresh_every, next_refresh = scale_free.refresh_interval(encoder.n_states), self.num_timesteps
        # Discrete observations from a VecEnv buffer are the table rows (range-checked in the
        # compiled step); anything else goes through the encoder.
        discrete = isinstance(self.observation_space, spaces.Discrete) and int(self.observation_space.start) == 0
        loop = self._open_learn_loop(table, monitor)
        loop_actions, all_continuing = loop.actions, np.zeros(n_envs, dtype=np.int8)
        run = float(self._reward_runs[0])  # with one env, the episode's discounted run as a float
        act_envs, step_entries = compiled_act_batch(self.act_function, loop), {}  # step entry per reward dtype
        reward_dtype = step_envs = None
        dump_every = log_schedule.steps_between_dumps(log_interval)
        next_dump = self.num_timesteps + dump_every
        self._set_exploration(self._current_progress_remaining, with_temperature=True)
        while self.num_timesteps < total_timesteps:
            if scheduled:
                self._set_exploration(self._current_progress_remaining, with_temperature=not auto_temperature)
            if auto_temperature and self.num_timesteps >= next_refresh:
                self.policy.temperature = scale_free.auto_temperature(table, self.relative_temperature)
                next_refresh = self.num_timesteps + refresh_every
            act_envs(loop, self.policy.temperature, self.policy.epsilon)
            actions = loop_actions.copy()
            new_obs, rewards, dones, infos = env.step(actions)
            if discrete and new_obs.dtype is _INT64 and new_obs.ndim == 1:
                new_states = new_obs
            else:
                new_states = encoder.to_index(new_obs)
            outcomes, next_states = all_continuing, new_states
            any_done = bool(dones[0]) if n_envs == 1 else bool(dones.any())  # .any() costs ~1 us
            if any_done:
                outcomes, next_states, new_states = self._episode_ends(new_obs, dones, infos)
            if rewards.dtype is not reward_dtype:  # the first step (a VecEnv keeps its reward dtype)
                rewards, step_envs = self._step_entry(step_entries, loop, rewards, outcomes, next_states, new_states)
                reward_dtype = rewards.dtype
            if optimistic:
                run = self._track_best_run(table, run, rewards, dones, any_done)
            beta = constant_beta if constant_beta is not None else self._scheduled_learning_rate()
            updates = step_envs(loop, rewards, outcomes, next_states, new_states, beta,
                                self.policy.temperature, self.policy.epsilon)
            if updates == INVALID_STEP:
                self._refuse_step(rewards, new_obs, next_states)
            self._n_updates += updates
            self.num_timesteps += n_envs
            # SB3's _update_current_progress_remaining, inline
            self._current_progress_remaining = 1.0 - float(self.num_timesteps) / float(total_timesteps)
            self._last_obs = new_obs
            self._last_episode_starts = dones
            if monitor is not None and monitor.window_complete(self._stats, any_done):
                monitor.check(self._stats, self._exploration_text(), self.logger)
            if calls_back:
                callback.update_locals(locals())
                if not callback.on_step():
                    break
            if any_done and self._count_episodes(infos, dones, log_interval):
                next_dump = self.num_timesteps + dump_every
            if dump_every and self.num_timesteps >= next_dump:  # long episodes: by steps
                self.dump_logs()
                next_dump = self.num_timesteps + dump_every
        if n_envs == 1:
            self._reward_runs[0] = run  # the episode's run goes on in a later learn(reset_num_timesteps=False)

    # the parts of _run, in the order a step uses them
    def _scale_free_parts(self, table: Any) -> tuple[bool, bool, ExplorationMonitor | None]:
        """``(automatic temperature, optimistic start, exploration monitor or None)`` for this
        learn(): the scale-free defaults act on a Q table (AHC's and BOXES' tables have no
        temperature or q_init to set)."""
        q_table_learner = isinstance(table, np.ndarray)
        auto_temperature = q_table_learner and self._temperature_schedule is None
        optimistic = q_table_learner and self.q_init == scale_free.OPTIMISTIC and self.action_space.n > 1
        return auto_temperature, optimistic, self._exploration_monitor if q_table_learner else None

    def _open_learn_loop(self, table: Any, monitor: ExplorationMonitor | None) -> LearnLoop:
        """What the compiled calls of this learn() read and write, from the current observations."""
        loop = LearnLoop(table, self._learner_state, self._rng, self.policy.encoder.to_index(self._last_obs),
                         self._stats, self.policy.encoder.n_states, EXPLORATION_MODES[self.exploration], self.gamma)
        if monitor is not None:
            monitor.start_window(self._stats)
        return loop

    def _set_exploration(self, progress: float, with_temperature: bool) -> None:
        """The policy's T (when ``with_temperature``) and epsilon at ``progress``: a schedule's
        value is checked where it is used (a schedule is only sampled at construction)."""
        if with_temperature:
            self.policy.temperature = self._temperature_at(progress)
        epsilon = float(self._epsilon_schedule(progress))
        if callable(self.epsilon):
            epsilon_value(epsilon, progress, type(self).__name__)
        self.policy.epsilon = epsilon

    def _scheduled_learning_rate(self) -> float:
        """beta from the learning-rate schedule at the current progress, checked."""
        progress = self._current_progress_remaining
        return learning_rate_value(float(self.lr_schedule(progress)), progress, type(self).__name__)

    def _episode_ends(self, new_obs: np.ndarray, dones: np.ndarray, infos: list[dict]):
        """``(outcomes, next_states, new_states)`` of a step where an episode ended: TRUNCATED at a
        time limit, else TERMINATED; an ended env's next state is its final observation, its new
        state the reset observation (checked by the encoder before the next act)."""
        encoder = self.policy.encoder
        new_states = encoder.to_index(new_obs)
        outcomes, next_states = np.zeros(dones.shape[0], dtype=np.int8), new_states.copy()
        for i in np.flatnonzero(dones):
            info = infos[i]
            outcomes[i] = TRUNCATED if info.get("TimeLimit.truncated", False) else TERMINATED
            if "terminal_observation" in info:
                next_states[i] = encoder.to_index(info["terminal_observation"])[0]
        return outcomes, next_states, new_states

    def _step_entry(self, entries: dict, loop: LearnLoop, rewards, outcomes, next_states, new_states):
        """``(rewards, entry)``: the rewards as float32 or float64, and the compiled step batch for
        their dtype (compiled on the first step with it, kept in ``entries``)."""
        if rewards.dtype not in (np.float32, np.float64):
            rewards = rewards.astype(np.float64)
        if rewards.dtype not in entries:
            active_pairs = trace_active_pairs if self.uses_traces else no_active_pairs
            entries[rewards.dtype] = compiled_step_batch(
                self.step_function, active_pairs, loop, rewards, outcomes, next_states, new_states
            )
        return rewards, entries[rewards.dtype]

    def _track_best_run(self, table: np.ndarray, run: float, rewards: np.ndarray, dones: np.ndarray,
                        any_done: bool) -> float:
        """The optimistic start's bookkeeping: extend each env's discounted run of rewards (one env:
        ``run``, returned; several: ``_reward_runs``), restart it where an episode ended, and raise
        the bound when a run beats every earlier one."""
        if dones.shape[0] == 1:
            run = best = scale_free.discounted_run(run, float(rewards[0]), self.gamma)
            if any_done:
                run = 0.0  # the next reward starts the episode's run
        else:
            runs = self._reward_runs
            runs[:] = scale_free.discounted_run(runs, rewards, self.gamma)
            best = float(runs.max())
            if any_done:
                runs[dones] = 0.0
        if best > self._best_run and math.isfinite(best):  # a non-finite reward is refused by the step
            self._raise_optimistic_bound(table, best)
        return run

    def _refuse_step(self, rewards: np.ndarray, new_obs: np.ndarray, next_states: np.ndarray) -> None:
        """The compiled step refused the step's data: raise the validators' error naming it."""
        name = type(self).__name__
        check_rewards(rewards, self.num_timesteps, name)
        self.policy.encoder.to_index(new_obs)
        raise RuntimeError(f"{name}: invalid step data the validators did not name (states {next_states})")

    def _count_episodes(self, infos: list[dict], dones: np.ndarray, log_interval: int) -> bool:
        """SB3's episode-info buffer and episode count; a log dump every ``log_interval`` episodes
        (:mod:`sb3_traces.common.log_schedule`). Returns whether it dumped."""
        self._update_info_buffer(infos, dones)
        episodes_before = self._episode_num
        self._episode_num += int(dones.sum())
        if log_schedule.episodes_due(log_interval, episodes_before, self._episode_num):
            self.dump_logs()
            return True
        return False

    def dump_logs(self) -> None:
        """SB3's rollout/time keys plus what shows a trace learner at work (share of non-policy
        actions, mean active trace length, table entries updated, mean |Q|)."""
        time_elapsed = max((time.time_ns() - self.start_time) / 1e9, sys.float_info.epsilon)
        fps = int((self.num_timesteps - self._num_timesteps_at_start) / time_elapsed)
        log, stats = self.logger.record, self._stats
        log("time/episodes", self._episode_num, exclude="tensorboard")
        if self.ep_info_buffer:
            log("rollout/ep_rew_mean", safe_mean([info["r"] for info in self.ep_info_buffer]))
            log("rollout/ep_len_mean", safe_mean([info["l"] for info in self.ep_info_buffer]))
        if self.ep_success_buffer:
            log("rollout/success_rate", safe_mean(self.ep_success_buffer))
        log("time/fps", fps)
        log("time/time_elapsed", int(time_elapsed), exclude="tensorboard")
        log("time/total_timesteps", self.num_timesteps, exclude="tensorboard")
        log("train/learning_rate", float(self.lr_schedule(self._current_progress_remaining)))
        log("train/temperature", self.policy.temperature)
        if self.q_init == scale_free.OPTIMISTIC and isinstance(self.policy.learning_table, np.ndarray):
            log("train/optimistic_bound", self.initial_value)
        log("train/n_updates", self._n_updates)
        log("train/mean_abs_q", float(np.abs(self.q_table).mean()))
        if stats[ACTIONS]:
            log("trace/non_policy_share", float(stats[NON_POLICY] / stats[ACTIONS]))
            log("trace/updates_per_step", float(stats[UPDATES] / stats[ACTIONS]))
            if self.uses_traces:
                log("trace/mean_active_pairs", float(stats[ACTIVE_SUM] / stats[ACTIONS]))
        stats[:LOG_COUNTERS] = 0.0
        self.logger.dump(step=self.num_timesteps)
