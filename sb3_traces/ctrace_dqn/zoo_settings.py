"""rl-zoo3 entries of the deep trace learners (``ctrace_dqn``, ``ptrace_dqn``): env id -> run length,
hyper-parameters and callbacks. Data only; :mod:`sb3_traces.zoo.hyperparams.ctrace_dqn` turns it into
rl-zoo3's table, and the benchmarks read the same settings from here.
"""

from __future__ import annotations

from typing import Any

_CALLBACKS = "sb3_traces.callbacks"

#: rl-zoo3's DQN hyper-parameters for CartPole-v1 (rl-zoo3 2.x ``hyperparams/dqn.yml``; "Almost Tuned")
RL_ZOO_DQN_CARTPOLE: dict[str, Any] = {
    "learning_rate": 2.3e-3,
    "batch_size": 64,
    "buffer_size": 100_000,
    "learning_starts": 1_000,
    "gamma": 0.99,
    "target_update_interval": 10,
    "train_freq": 256,
    "gradient_steps": 128,
    "exploration_fraction": 0.16,
    "exploration_final_eps": 0.04,
    "policy_kwargs": {"net_arch": [256, 256]},
}

#: env id -> rl-zoo3 entry (run length, hyper-parameters, callbacks)
ENTRIES: dict[str, dict[str, Any]] = {
    "CartPole-v1": {"n_timesteps": 50_000, **RL_ZOO_DQN_CARTPOLE, "callback": [f"{_CALLBACKS}.TrialLengthCallback"]},
    "NoisyCartPole-v0": {"n_timesteps": 50_000, **RL_ZOO_DQN_CARTPOLE, "callback": [f"{_CALLBACKS}.TrialLengthCallback"]},
    "NonMarkov-v0": {"n_timesteps": 20_000, **RL_ZOO_DQN_CARTPOLE, "callback": [f"{_CALLBACKS}.PayoffPerTrialCallback"]},
    "HexapodContinuous-v0": {"n_timesteps": 20_000, **RL_ZOO_DQN_CARTPOLE, "callback": [f"{_CALLBACKS}.MickeysCallback"]},
    "default": {"n_timesteps": 100_000},
}
