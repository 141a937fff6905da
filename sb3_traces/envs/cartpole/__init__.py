"""The noisy pole-and-cart (docs/experiments.md, "Noisy pole-and-cart"), as pure compiled parts and gymnasium envs.

- ``dynamics``: gymnasium-exact physics, the two noise models, ``cartpole_step``, ``cartpole_observe``.
- ``boxes``: pole.c's 162 BOXES (``cartpole_box``).
- ``state_sd``: model 2's measured ``STATE_SD``; ``measure_state_sd`` re-measures it.
- ``env``: ``NoisyCartPoleEnv`` and ``NoisyCartPoleBoxesEnv``.
"""

from sb3_traces.envs.cartpole.boxes import cartpole_box, cartpole_box_unchecked
from sb3_traces.envs.cartpole.dynamics import (
    cartpole_failed,
    cartpole_observe,
    cartpole_params,
    cartpole_physics,
    cartpole_step,
    noise_scales,
)
from sb3_traces.envs.cartpole.env import NoisyCartPoleBoxesEnv, NoisyCartPoleEnv
from sb3_traces.envs.cartpole.state_sd import STATE_SD

__all__ = [
    "STATE_SD",
    "NoisyCartPoleBoxesEnv",
    "NoisyCartPoleEnv",
    "cartpole_box",
    "cartpole_box_unchecked",
    "cartpole_failed",
    "cartpole_observe",
    "cartpole_params",
    "cartpole_physics",
    "cartpole_step",
    "noise_scales",
]
