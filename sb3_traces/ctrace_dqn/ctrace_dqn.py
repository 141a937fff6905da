"""C-Trace with a neural network: SB3's DQN regressing on corrected truncated returns (Pendrith &
Ryan 1996, Sec. 4, eqs. 10-11) instead of 1-step targets."""

from __future__ import annotations

from typing import Any, ClassVar, TypeVar

import gymnasium as gym
import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3 import DQN
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.type_aliases import GymEnv, Schedule
from stable_baselines3.dqn.policies import CnnPolicy, DQNPolicy, MlpPolicy
from torch.nn import functional as F

from sb3_traces.common.docstrings import complete_parameters, constructor_parameters, parameter_texts
from sb3_traces.common.saved_by import check_saved_by
from sb3_traces.ctrace_dqn.segment_buffer import SegmentReplayBuffer, SegmentSamples, check_horizon

SelfCTraceDQN = TypeVar("SelfCTraceDQN", bound="CTraceDQN")

#: where the policy actions that cut segments are judged
CUT_RULES = ("acting", "training")


class CTraceDQN(DQN):
    """C-Trace with SB3's DQN Q-network: each sampled step regresses on its corrected truncated return

    ``y_t = r_t + gamma r_{t+1} + ... + gamma^{n-1} r_{t+n-1} + gamma^n max_b Q_target(s_{t+n}, b)``

    with the segment ``t .. t+n-1`` as long as the actions after ``t`` are policy actions (the greedy
    action, ties to the lowest index): it ends before the next non-policy action, at the episode's
    end (no bootstrap after a termination; after a truncation from the final observation), after
    ``horizon`` steps, or at the newest stored step (:mod:`sb3_traces.ctrace_dqn.segments`). With
    ``horizon=1`` this is DQN exactly. Experimentation insensitive like the tabular rule: an
    exploratory action never feeds a return taken before it.

    Paper: https://dl.acm.org/doi/10.5555/3091696.3091749 (Sec. 4; the rule with a network is ours:
    ``docs/deep_ctrace.md``)

    Usage::

        from sb3_traces import CTraceDQN
        model = CTraceDQN("MlpPolicy", "CartPole-v1", tensorboard_log="runs", verbose=1).learn(50_000)

    DQN's ``n_steps`` and ``optimize_memory_usage`` are not taken: segments replace n-step returns
    and need every step's next observation. The parameters this class does not document itself are
    DQN's, with SB3's text (appended by ``__init_subclass__``).

    :param replay_buffer_class: a :class:`~sb3_traces.ctrace_dqn.segment_buffer.SegmentReplayBuffer`
        subclass, or None (default) for that class (it stores the policy-action flags and samples
        segments)
    :param replay_buffer_kwargs: keyword arguments of the buffer (``gamma`` and ``horizon`` are set
        from this model's)
    :param gamma: the discount of the returns and of the bootstrap at the cut
    :param horizon: the longest segment in steps; None (default) for unbounded segments, as the
        tabular C-Trace
    :param cut_rule: where the policy actions are judged. ``"acting"`` (default): the action was
        the online network's greedy action when it was taken, a flag stored with the step (the
        tabular rule, which judges on Q at that moment). ``"training"``: it is the current online
        network's greedy action for the stored observation, re-judged at every gradient step, as
        Watkins' Q(lambda) cuts its trace (one forward pass per judged step; costs more).
    """

    name: ClassVar[str] = "ctrace_dqn"
    policy_aliases: ClassVar[dict[str, type[DQNPolicy]]] = {"MlpPolicy": MlpPolicy, "CnnPolicy": CnnPolicy}
    replay_buffer: SegmentReplayBuffer
    #: False: P-Trace's pure returns (a segment counts only if it ends with a termination)
    bootstraps: ClassVar[bool] = True

    def __init_subclass__(cls, **kwargs: Any) -> None:
        """Append the ``:param:`` entries a subclass's docstring leaves out: this class's, then DQN's."""
        super().__init_subclass__(**kwargs)
        if cls.__doc__ is not None:
            cls.__doc__ = complete_parameters(cls.__doc__, constructor_parameters(cls), _parameter_texts())

    def __init__(
        self,
        policy: str | type[DQNPolicy],
        env: GymEnv | str,
        learning_rate: float | Schedule = 1e-4,
        buffer_size: int = 1_000_000,
        learning_starts: int = 100,
        batch_size: int = 32,
        tau: float = 1.0,
        gamma: float = 0.99,
        train_freq: int | tuple[int, str] = 4,
        gradient_steps: int = 1,
        replay_buffer_class: type[SegmentReplayBuffer] | None = None,
        replay_buffer_kwargs: dict[str, Any] | None = None,
        horizon: int | None = None,
        cut_rule: str = "acting",
        target_update_interval: int = 10000,
        exploration_fraction: float = 0.1,
        exploration_initial_eps: float = 1.0,
        exploration_final_eps: float = 0.05,
        max_grad_norm: float = 10,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ) -> None:
        name = type(self).__name__
        check_horizon(horizon)
        if not self.bootstraps and horizon is not None:
            raise ValueError(f"{name} learns from pure returns, which a horizon would cut without a bootstrap: use horizon=None")
        if cut_rule not in CUT_RULES:
            raise ValueError(f"{name}: cut_rule must be one of {CUT_RULES}, got {cut_rule!r}")
        if replay_buffer_class is not None and not issubclass(replay_buffer_class, SegmentReplayBuffer):
            raise ValueError(
                f"{name} needs a SegmentReplayBuffer (it stores the policy-action flags and samples segments); "
                f"got {replay_buffer_class.__name__}: leave replay_buffer_class=None"
            )
        self.horizon = horizon
        self.cut_rule = cut_rule
        self.algorithm_name = name
        self._policy_actions: np.ndarray | None = None
        super().__init__(
            policy, env, learning_rate=learning_rate, buffer_size=buffer_size, learning_starts=learning_starts,
            batch_size=batch_size, tau=tau, gamma=gamma, train_freq=train_freq, gradient_steps=gradient_steps,
            replay_buffer_class=replay_buffer_class, replay_buffer_kwargs=replay_buffer_kwargs,
            target_update_interval=target_update_interval, exploration_fraction=exploration_fraction,
            exploration_initial_eps=exploration_initial_eps, exploration_final_eps=exploration_final_eps,
            max_grad_norm=max_grad_norm, stats_window_size=stats_window_size, tensorboard_log=tensorboard_log,
            policy_kwargs=policy_kwargs, verbose=verbose, seed=seed, device=device, _init_setup_model=False,
        )
        if _init_setup_model:
            self._setup_model()

    def _setup_model(self) -> None:
        if isinstance(self.observation_space, spaces.Dict):
            raise ValueError(
                f"{type(self).__name__} does not support Dict observations (no segment buffer for them): flatten them "
                "first, e.g. with gymnasium.wrappers.FlattenObservation"
            )
        if self.replay_buffer_class is None:
            self.replay_buffer_class = SegmentReplayBuffer
        self.replay_buffer_kwargs = {**self.replay_buffer_kwargs, "gamma": self.gamma, "horizon": self.horizon}
        super()._setup_model()

    # ------------------------------------------------------------------ acting
    def _sample_action(self, learning_starts: int, action_noise: Any = None, n_envs: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """DQN's epsilon-greedy action, and whether it is the policy action (the online network's
        greedy action for this observation now), kept for the buffer."""
        action, buffer_action = super()._sample_action(learning_starts, action_noise, n_envs)
        greedy, _ = self.policy.predict(self._last_obs, deterministic=True)
        self._policy_actions = np.asarray(buffer_action).reshape(n_envs) == np.asarray(greedy).reshape(n_envs)
        return action, buffer_action

    def _store_transition(self, replay_buffer: ReplayBuffer, buffer_action, new_obs, reward, dones, infos) -> None:
        super()._store_transition(replay_buffer, buffer_action, new_obs, reward, dones, infos)
        replay_buffer.mark_newest_policy_actions(self._policy_actions)

    # ------------------------------------------------------------------ learning
    def _greedy_actions(self, observations: th.Tensor) -> th.Tensor:
        """The current online network's greedy actions (ties to the lowest index: ``argmax``)."""
        self.policy.set_training_mode(False)
        with th.no_grad():
            actions = self.q_net._predict(observations)
        self.policy.set_training_mode(True)
        return actions

    def regression_targets(self, samples: SegmentSamples) -> th.Tensor:
        """``R + (1 - terminated) gamma^n max_b Q_target(s_{t+n}, b)`` of each sample (eqs. 10-11)."""
        with th.no_grad():
            next_q_values, _ = self.q_net_target(samples.next_observations).max(dim=1)
            next_q_values = next_q_values.reshape(-1, 1)
            return samples.rewards + (1 - samples.dones) * samples.discounts * next_q_values

    def _loss_weights(self, samples: SegmentSamples) -> th.Tensor | None:
        """Per-sample weights of the loss; None: every sample counts."""
        return None

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        """DQN's update with each sample's target the corrected truncated return of its segment."""
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        greedy = self._greedy_actions if self.cut_rule == "training" else None
        losses, lengths, used = [], [], []
        for _ in range(gradient_steps):
            samples = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env, greedy=greedy)
            target_q_values = self.regression_targets(samples)
            current_q_values = th.gather(self.q_net(samples.observations), dim=1, index=samples.actions.long())
            weights = self._loss_weights(samples)
            lengths.append(samples.lengths.float().mean().item())
            if weights is None:
                loss = F.smooth_l1_loss(current_q_values, target_q_values)
            else:
                used.append(weights.mean().item())
                if weights.sum() == 0:
                    continue
                per_sample = F.smooth_l1_loss(current_q_values, target_q_values, reduction="none")
                loss = (per_sample * weights).sum() / weights.sum()
            losses.append(loss.item())
            self.policy.optimizer.zero_grad()
            loss.backward()
            th.nn.utils.clip_grad_norm_(self.policy.parameters(), self.max_grad_norm)
            self.policy.optimizer.step()
        self._n_updates += len(losses)  # PTraceDQN skips a batch without a single pure return
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        if losses:
            self.logger.record("train/loss", np.mean(losses))
        self.logger.record("train/segment_length", np.mean(lengths))
        if used:
            self.logger.record("train/used_fraction", np.mean(used))

    # ------------------------------------------------------------------ saving
    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "_policy_actions"]

    @classmethod
    def load(cls: type[SelfCTraceDQN], path: Any, env: GymEnv | None = None, device: th.device | str = "auto", **kwargs: Any) -> SelfCTraceDQN:
        """SB3's ``load``, refusing a file saved by a different algorithm (with a message saying which)
        before anything in it is unpickled (:func:`~sb3_traces.common.saved_by.check_saved_by`);
        ``env`` may be an env id, as in the constructor and the tabular learners' ``load``."""
        check_saved_by(cls, path)
        if isinstance(env, str):  # SB3's load needs an Env
            env = gym.make(env)
        return super().load(path, env=env, device=device, **kwargs)


def _parameter_texts() -> dict[str, str]:
    """Every constructor parameter's ``:param:`` text: CTraceDQN's own where it has one, else DQN's."""
    return {**parameter_texts(DQN.__doc__), **parameter_texts(CTraceDQN.__doc__)}


CTraceDQN.__doc__ = complete_parameters(CTraceDQN.__doc__, constructor_parameters(CTraceDQN), _parameter_texts())
