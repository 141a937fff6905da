"""rl-zoo3 hyper-parameters of ``ctrace_dqn`` (``--conf-file sb3_traces.zoo.hyperparams.ctrace_dqn``).

The network, optimiser, buffer, exploration and update schedule are DQN's, so that the regression
target is the only difference from DQN (:mod:`sb3_traces.ctrace_dqn.zoo_settings`):

- ``CartPole-v1``, ``Acrobot-v1``, ``LunarLander-v3``, ``MountainCar-v0``: rl-zoo3's tuned DQN
  entry for that env (from its ``hyperparams/dqn.yml``, run length included), not re-tuned for C-Trace;
- ``NoisyCartPole-v0``: rl-zoo3's CartPole-v1 settings; the noisy pole-and-cart has the same
  observation and, with ``reward_mode="survival"``, the same reward (pass
  ``--env-kwargs reward_mode:"'survival'" max_episode_steps:500`` for CartPole-v1's episodes);
- ``NonMarkov-v0``, ``HexapodContinuous-v0``: the same settings, with the run lengths of this
  package's benchmarks (10,000 trials; 20,000 steps);
- anything else (``default``): SB3's DQN defaults, 100,000 steps.

The domain callbacks put each run's learning curve on TensorBoard in the domain's own terms
(:mod:`sb3_traces.callbacks`). ``benchmarks/deep_ctrace/`` measures these settings against DQN.
"""

from __future__ import annotations

from typing import Any

from sb3_traces.ctrace_dqn.zoo_settings import ENTRIES, RL_ZOO_DQN, RL_ZOO_DQN_CARTPOLE  # noqa: F401 (re-exported)
from sb3_traces.envs.registration import NAMESPACE
from sb3_traces.zoo.hyperparams import FreshCopies


def table(entries: dict[str, dict[str, Any]]) -> FreshCopies:
    """rl-zoo3's ``hyperparams`` from ``entries``: each of this package's env ids bare and namespaced
    (gymnasium's own bare), ``MlpPolicy`` unless an entry names another policy."""
    hyperparams = FreshCopies()
    for env_id, entry in entries.items():
        hyperparams[env_id] = {"policy": "MlpPolicy", **entry}
        if env_id != "default" and env_id not in RL_ZOO_DQN:  # gymnasium's own envs have no namespace
            hyperparams[f"{NAMESPACE}/{env_id}"] = hyperparams[env_id]
    return hyperparams


hyperparams = table(ENTRIES)
