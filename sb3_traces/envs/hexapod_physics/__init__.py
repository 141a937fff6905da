"""The hexapod of domain 3 on MuJoCo: a rigid-body robot behind the kinematic model's controller.

- ``constants``: the model's constants with their physical reasoning, ``physics_params``.
- ``model``: the MJCF text generated from them.
- ``robot``: the board (speed-limited commands), the servos (dead band, strength noise) and the
  dragged mouse over one control period, on MuJoCo.
- ``env``: the gymnasium environments ``HexapodPhysics-v0`` and ``HexapodPhysicsContinuous-v0``.

With no display, ``MUJOCO_GL=egl`` is set here (before MuJoCo is first imported) so that
``render_mode="rgb_array"`` renders off-screen; set ``MUJOCO_GL`` yourself to choose another.
"""

import os

if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"
