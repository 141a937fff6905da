"""The hexapod simulator (docs/experiments.md, domain 3), split into pure compiled parts.

- ``constants``: model constants with their physical reasoning, ``hexapod_params``, ``draw_noise``.
- ``reflexes``: (joints, action) -> servo targets for tripods A and B (host side on hardware).
- ``servos``: rate-limited servo motion over one control period (emulator side).
- ``mechanics``: joint motion -> body displacement -> mouse mickeys (emulator side).
- ``encoding``: joints + trigger flags -> box 0..1023 (host side).
- ``simulator``: one full step composed from the above.
- ``env``: the gymnasium environments ``Hexapod-v0`` and ``HexapodContinuous-v0``.
"""

from sb3_traces.envs.hexapod.constants import draw_noise, hexapod_params
from sb3_traces.envs.hexapod.encoding import decode_box, encode_box
from sb3_traces.envs.hexapod.mechanics import body_displacement, contact_fraction, mouse_counts
from sb3_traces.envs.hexapod.reflexes import action_triggers, reflex_targets
from sb3_traces.envs.hexapod.servos import servo_step
from sb3_traces.envs.hexapod.simulator import hexapod_step

__all__ = [
    "action_triggers",
    "body_displacement",
    "contact_fraction",
    "decode_box",
    "draw_noise",
    "encode_box",
    "hexapod_params",
    "hexapod_step",
    "mouse_counts",
    "reflex_targets",
    "servo_step",
]
