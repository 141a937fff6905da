"""TensorBoard views of a run in each domain's own terms (docs/experiments.md), plus the Q-table.

SB3 logs ``rollout/ep_rew_mean``; the paper measures other things, and these callbacks put them on
TensorBoard next to SB3's scalars:

========================  ===============================  =============================================
domain                    callback                         scalars
========================  ===============================  =============================================
pole-and-cart (domain 1)  :class:`TrialLengthCallback`     ``cartpole/trial_length`` (steps balanced)
non-Markov (domain 2)     :class:`PayoffPerTrialCallback`  ``nonmarkov/payoff_per_trial``,
                                                           ``nonmarkov/mean_payoff_so_far``
hexapod (domain 3)        :class:`MickeysCallback`         ``hexapod/mickeys_per_100_steps``
any tabular learner       :class:`QTableHistogramCallback` ``q_table/values``, ``q_table/action_<a>``
========================  ===============================  =============================================

Each reads what it needs from the training loop's ``locals`` (``dones``, ``rewards``, ``infos``),
which every SB3 algorithm and ours hand to ``callback.update_locals`` each step, so they work with
DQN or PPO as well as with C-Trace. :func:`env_metric_callbacks` picks the right ones for an env id.

Each domain callback also writes a layout for TensorBoard's "Custom Scalars" tab (category
``sb3-traces``): the payoff chart overlays the per-window and the running mean.

Points go straight to the run's TensorBoard writer (SB3's "directly accessing the summary writer"
pattern) at ``step = model.num_timesteps``, one point per trial or window, so a curve is not
thinned to SB3's dump interval; the same values are averaged into the other outputs (stdout, csv)
with ``logger.record_mean`` at SB3's usual dumps. Without ``tensorboard_log`` only the latter.

Usage::

    from sb3_traces import CTrace
    from sb3_traces.callbacks import MickeysCallback, QTableHistogramCallback
    model = CTrace("Hexapod-v0", tensorboard_log="runs")
    model.learn(20_000, callback=[MickeysCallback(), QTableHistogramCallback(every_n_steps=2_000)])
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import TensorBoardOutputFormat

from sb3_traces.envs.registration import NAMESPACE
from sb3_traces.recommended import RECOMMENDED


class DomainMetricCallback(BaseCallback):
    """Base of the domain callbacks: finds the TensorBoard writer and writes one scalar point.

    :param verbose: 0 silent, 1 print each point
    """

    #: the category of the Custom Scalars layout
    LAYOUT_CATEGORY = "sb3-traces"

    def __init__(self, verbose: int = 0) -> None:
        super().__init__(verbose)
        self._writer: Any = None

    def charts(self) -> dict[str, list[str]]:
        """Chart title -> the scalar tags it overlays (the Custom Scalars layout)."""
        raise NotImplementedError

    def _on_training_start(self) -> None:
        self._writer = tensorboard_writer(self.logger)
        if self._writer is not None:
            layout = {title: ["Multiline", tags] for title, tags in self.charts().items()}
            self._writer.add_custom_scalars({self.LAYOUT_CATEGORY: layout})
        self._reset_counters(self.training_env.num_envs)

    def _reset_counters(self, n_envs: int) -> None:
        """Allocate the per-env accumulators (called at the start of every ``learn``)."""

    def write_scalar(self, key: str, value: float) -> None:
        """One point of ``key`` at the current timestep in TensorBoard, and into SB3's dump means."""
        if self._writer is not None:
            self._writer.add_scalar(key, value, self.num_timesteps)
        self.logger.record_mean(key, value, exclude="tensorboard")
        if self.verbose >= 1:
            print(f"{key} = {value:g} at timestep {self.num_timesteps}")

    def _step_locals(self) -> tuple[np.ndarray, np.ndarray, list[dict]]:
        """``(dones, rewards, infos)`` of the step just taken, as the training loop named them."""
        try:
            return np.asarray(self.locals["dones"]), np.asarray(self.locals["rewards"]), self.locals["infos"]
        except KeyError as missing:
            raise KeyError(
                f"{type(self).__name__} reads {missing} from the training loop's locals; this algorithm's "
                "loop does not provide it (SB3's algorithms and sb3_traces' do)."
            ) from None

    def _on_training_end(self) -> None:
        if self._writer is not None:
            self._writer.flush()


class TrialLengthCallback(DomainMetricCallback):
    """Pole-and-cart's learning curve: the length of each trial in steps (docs/experiments.md, section 1:
    learning ends with a trial that balances 10,000 steps).

    :param key: the scalar's name
    :param window: trials averaged into one point (1: every trial is a point)
    :param verbose: 0 silent, 1 print each point
    """

    def __init__(self, key: str = "cartpole/trial_length", window: int = 1, verbose: int = 0) -> None:
        super().__init__(verbose)
        self.key, self.window = key, _positive_int(window, "window")
        self._finished: list[int] = []

    def charts(self) -> dict[str, list[str]]:
        return {"trial length (steps balanced)": [self.key]}

    def _reset_counters(self, n_envs: int) -> None:
        self._steps = np.zeros(n_envs, dtype=np.int64)
        self._finished = []

    def _on_step(self) -> bool:
        dones, _, _ = self._step_locals()
        self._steps += 1
        for env_index in np.flatnonzero(dones):
            self._finished.append(int(self._steps[env_index]))
            self._steps[env_index] = 0
            if len(self._finished) == self.window:
                self.write_scalar(self.key, float(np.mean(self._finished)))
                self._finished = []
        return True


class PayoffPerTrialCallback(DomainMetricCallback):
    """The non-Markov problem's measure: payoff (summed reward) per trial (docs/experiments.md, section 2).

    Writes the mean payoff of each ``window`` trials, and the running mean over every trial since
    training started, which at 10,000 trials is the protocol's number (learning included).

    :param key: the per-window scalar's name; the running mean is ``<prefix>/mean_payoff_so_far``
    :param window: trials averaged into one point
    :param verbose: 0 silent, 1 print each point
    """

    def __init__(self, key: str = "nonmarkov/payoff_per_trial", window: int = 100, verbose: int = 0) -> None:
        super().__init__(verbose)
        self.key, self.window = key, _positive_int(window, "window")
        self.running_key = f"{key.rsplit('/', 1)[0]}/mean_payoff_so_far" if "/" in key else "mean_payoff_so_far"
        self.n_trials, self.total_payoff = 0, 0.0

    def charts(self) -> dict[str, list[str]]:
        return {"payoff per trial": [self.key, self.running_key]}

    def _reset_counters(self, n_envs: int) -> None:
        self._payoff = np.zeros(n_envs, dtype=np.float64)
        self._window_payoffs: list[float] = []
        self.n_trials, self.total_payoff = 0, 0.0

    def _on_step(self) -> bool:
        dones, rewards, _ = self._step_locals()
        self._payoff += rewards
        for env_index in np.flatnonzero(dones):
            payoff = float(self._payoff[env_index])
            self._payoff[env_index] = 0.0
            self._window_payoffs.append(payoff)
            self.n_trials += 1
            self.total_payoff += payoff
            if len(self._window_payoffs) == self.window:
                self.write_scalar(self.key, float(np.mean(self._window_payoffs)))
                self.write_scalar(self.running_key, self.total_payoff / self.n_trials)
                self._window_payoffs = []
        return True


class MickeysCallback(DomainMetricCallback):
    """The hexapod's performance: nett forward mouse motion in mickeys per 100 steps (docs/experiments.md,
    section 3), summed from ``info["forward_mickeys"]`` over consecutive windows of each env's steps.

    A window runs across episode boundaries: the task is continuing and the time limit only cuts it
    for reporting. A step of ``HexapodSerial-v0`` that lost the link (``info["link_lost"]``, no
    mickeys reported, reward 0) counts as a step without motion, so a pulled cable never stops
    training. With several envs each has its own window; windows ending on the same step are
    averaged into one point.

    :param key: the scalar's name
    :param window: steps per window; the value is rescaled to mickeys per 100 steps
    :param info_key: the info entry holding the step's forward mickeys
    :param verbose: 0 silent, 1 print each point
    """

    def __init__(
        self,
        key: str = "hexapod/mickeys_per_100_steps",
        window: int = 100,
        info_key: str = "forward_mickeys",
        verbose: int = 0,
    ) -> None:
        super().__init__(verbose)
        self.key, self.window, self.info_key = key, _positive_int(window, "window"), info_key

    def charts(self) -> dict[str, list[str]]:
        return {"forward mickeys per 100 steps": [self.key]}

    def _reset_counters(self, n_envs: int) -> None:
        self._mickeys = np.zeros(n_envs, dtype=np.float64)
        self._steps = np.zeros(n_envs, dtype=np.int64)

    def _on_step(self) -> bool:
        _, _, infos = self._step_locals()
        for env_index, info in enumerate(infos):
            if self.info_key in info:
                self._mickeys[env_index] += info[self.info_key]
            elif not info.get("link_lost", False):
                raise KeyError(
                    f"MickeysCallback needs info[{self.info_key!r}] from the env (Hexapod-v0, "
                    f"HexapodContinuous-v0 and HexapodSerial-v0 provide it); got keys {sorted(info)}."
                )
        self._steps += 1
        complete = self._steps >= self.window
        if complete.any():
            per_100 = self._mickeys[complete] * (100.0 / self.window)
            self.write_scalar(self.key, float(per_100.mean()))
            self._mickeys[complete] = 0.0
            self._steps[complete] = 0
        return True


class QTableHistogramCallback(BaseCallback):
    """The learnt table as TensorBoard histograms every ``every_n_steps`` calls (and at the end):
    ``q_table/values`` (all entries) and ``q_table/action_<a>`` (one column per action, at most
    ``max_actions`` of them).

    :param every_n_steps: callback calls (vectorised steps) between two histograms
    :param max_actions: per-action histograms only for tables with at most this many actions
    :param verbose: 0 silent
    """

    def __init__(self, every_n_steps: int = 1_000, max_actions: int = 8, verbose: int = 0) -> None:
        super().__init__(verbose)
        self.every_n_steps = _positive_int(every_n_steps, "every_n_steps")
        self.max_actions = int(max_actions)
        self._writer: Any = None

    def _on_training_start(self) -> None:
        if not hasattr(self.model, "q_table"):
            raise TypeError(
                f"QTableHistogramCallback needs a model with a q_table (QLearning, PTrace, QTrace, CTrace); "
                f"{type(self.model).__name__} has none: leave this callback out for it."
            )
        self._writer = tensorboard_writer(self.logger)

    def _on_step(self) -> bool:
        if self.n_calls % self.every_n_steps == 0:
            self.write_histograms()
        return True

    def _on_training_end(self) -> None:
        self.write_histograms()

    def write_histograms(self) -> None:
        """Write the table's histograms now (nothing without a TensorBoard log)."""
        if self._writer is None:
            return
        table = np.asarray(self.model.q_table, dtype=np.float64)
        step = self.model.num_timesteps
        self._writer.add_histogram("q_table/values", table.ravel(), step)
        if table.shape[1] <= self.max_actions:
            for action in range(table.shape[1]):
                self._writer.add_histogram(f"q_table/action_{action}", table[:, action], step)
        self._writer.flush()


def tensorboard_writer(logger: Any) -> Any:
    """The ``SummaryWriter`` of an SB3 logger's TensorBoard output, or None when it has none."""
    for output in getattr(logger, "output_formats", []):
        if isinstance(output, TensorBoardOutputFormat):
            return output.writer
    return None


#: env id (without the ``sb3_traces/`` namespace) -> the callback class showing its learning curve:
#: this package's envs as :mod:`sb3_traces.recommended` names them, and gymnasium's CartPole
DOMAIN_CALLBACKS: dict[str, type[DomainMetricCallback]] = {
    **{env_id: globals()[r.domain_callback] for env_id, r in RECOMMENDED.items() if r.domain_callback},
    "CartPole-v1": TrialLengthCallback,
}


def env_metric_callbacks(env_id: str, model_has_q_table: bool = False, q_histogram_every: int = 1_000) -> list[BaseCallback]:
    """The callbacks that show a run on ``env_id`` in its domain's terms (none for other envs), and
    the Q-table histograms for a tabular model.

    :param env_id: a gymnasium id, bare (``"Hexapod-v0"``) or namespaced (``"sb3_traces/Hexapod-v0"``)
    :param model_has_q_table: add :class:`QTableHistogramCallback`
    :param q_histogram_every: steps between two Q-table histograms
    """
    callbacks: list[BaseCallback] = []
    bare_id = env_id.removeprefix(f"{NAMESPACE}/")
    if bare_id in DOMAIN_CALLBACKS:
        callbacks.append(DOMAIN_CALLBACKS[bare_id]())
    if model_has_q_table:
        callbacks.append(QTableHistogramCallback(every_n_steps=q_histogram_every))
    return callbacks


def _positive_int(value: int, name: str) -> int:
    if int(value) != value or value < 1:
        raise ValueError(f"{name} must be a positive integer, got {value!r}")
    return int(value)
