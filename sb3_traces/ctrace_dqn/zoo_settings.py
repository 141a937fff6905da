"""rl-zoo3 entries of the deep trace learners (``ctrace_dqn``, ``ptrace_dqn``): env id -> run length,
hyper-parameters and callbacks. Data only; :mod:`sb3_traces.zoo.hyperparams.ctrace_dqn` turns it into
rl-zoo3's table, and the benchmarks read the same settings from here.
"""

from __future__ import annotations

from typing import Any

_CALLBACKS = "sb3_traces.callbacks"

#: where the tuned DQN settings below come from (a test compares them with the installed file)
RL_ZOO_SOURCE = "rl-zoo3 2.9.2, rl_zoo3/hyperparams/dqn.yml"

#: rl-zoo3's tuned DQN entries (run length and hyper-parameters) for the classic-control and Box2D
#: envs, as its ``dqn.yml`` gives them; the trace learners run them unchanged (not re-tuned)
RL_ZOO_DQN: dict[str, dict[str, Any]] = {
    "CartPole-v1": {
        "n_timesteps": 50_000, "learning_rate": 2.3e-3, "batch_size": 64, "buffer_size": 100_000,
        "learning_starts": 1_000, "gamma": 0.99, "target_update_interval": 10, "train_freq": 256,
        "gradient_steps": 128, "exploration_fraction": 0.16, "exploration_final_eps": 0.04,
        "policy_kwargs": {"net_arch": [256, 256]},
    },
    "Acrobot-v1": {
        "n_timesteps": 100_000, "learning_rate": 6.3e-4, "batch_size": 128, "buffer_size": 50_000,
        "learning_starts": 0, "gamma": 0.99, "target_update_interval": 250, "train_freq": 4,
        "gradient_steps": -1, "exploration_fraction": 0.12, "exploration_final_eps": 0.1,
        "policy_kwargs": {"net_arch": [256, 256]},
    },
    "LunarLander-v3": {
        "n_timesteps": 100_000, "learning_rate": 6.3e-4, "batch_size": 128, "buffer_size": 50_000,
        "learning_starts": 0, "gamma": 0.99, "target_update_interval": 250, "train_freq": 4,
        "gradient_steps": -1, "exploration_fraction": 0.12, "exploration_final_eps": 0.1,
        "policy_kwargs": {"net_arch": [256, 256]},
    },
    "MountainCar-v0": {
        "n_timesteps": 120_000, "learning_rate": 4e-3, "batch_size": 128, "buffer_size": 10_000,
        "learning_starts": 1_000, "gamma": 0.98, "target_update_interval": 600, "train_freq": 16,
        "gradient_steps": 8, "exploration_fraction": 0.2, "exploration_final_eps": 0.07,
        "policy_kwargs": {"net_arch": [256, 256]},
    },
}

#: rl-zoo3's DQN hyper-parameters for CartPole-v1 (without the run length): the settings of this
#: package's own domains too (the cart-pole's observation and reward, or close to them)
RL_ZOO_DQN_CARTPOLE: dict[str, Any] = {k: v for k, v in RL_ZOO_DQN["CartPole-v1"].items() if k != "n_timesteps"}

#: env id -> rl-zoo3 entry (run length, hyper-parameters, callbacks)
ENTRIES: dict[str, dict[str, Any]] = {
    "CartPole-v1": {**RL_ZOO_DQN["CartPole-v1"], "callback": [f"{_CALLBACKS}.TrialLengthCallback"]},
    "Acrobot-v1": {**RL_ZOO_DQN["Acrobot-v1"]},
    "LunarLander-v3": {**RL_ZOO_DQN["LunarLander-v3"]},
    "MountainCar-v0": {**RL_ZOO_DQN["MountainCar-v0"]},
    "NoisyCartPole-v0": {"n_timesteps": 50_000, **RL_ZOO_DQN_CARTPOLE, "callback": [f"{_CALLBACKS}.TrialLengthCallback"]},
    "NonMarkov-v0": {"n_timesteps": 20_000, **RL_ZOO_DQN_CARTPOLE, "callback": [f"{_CALLBACKS}.PayoffPerTrialCallback"]},
    "HexapodContinuous-v0": {"n_timesteps": 20_000, **RL_ZOO_DQN_CARTPOLE, "callback": [f"{_CALLBACKS}.MickeysCallback"]},
    "default": {"n_timesteps": 100_000},
}
