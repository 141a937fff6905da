"""The hexapod as an MJCF model, generated from ``constants.PARAMETERS`` (one source of numbers).

- **Body**: a box on a free joint, its mass the frame, the six alpha servos and the electronics.
- **Legs**: one body per leg at its hip, with two hinges: ``alpha`` about the vertical (swing;
  positive = foot forward on both sides) then ``beta`` about the body's long axis (lift; positive
  = foot up). A capsule from the hip to the foot (no collisions) and a foot sphere that touches
  the floor with ``foot_friction``. Joint stops 5 degrees beyond the commanded range.
- **Servos**: a ``position`` actuator per joint, gain ``stall_torque / proportional_band``,
  force limited to ``+-stall_torque``; the joint's damping ``stall_torque / no_load_speed`` makes
  the motor's linear torque-speed line (60 degrees in 0.2 s unloaded, slower under load), its
  ``armature`` the gear train's reflected rotor, its ``frictionloss`` the gears' dry friction.
  The dead band and the board's speed limit are what the controller commands each pulse frame
  (``robot.PhysicsHexapod``), not actuator parameters.
- **Mouse**: a site ``cradle`` behind the body at floor height when the robot stands (read by the
  controller; its drag is applied there as an external force, so it has no geometry).

The integrator is ``implicitfast`` (the servo damping is stiff against the legs' small inertia).
"""

from __future__ import annotations

import math

from sb3_traces.envs.hexapod_physics.constants import ALPHA_RANGE_DEG, BETA_RANGE_DEG, LEGS

#: joint stops beyond the commanded range (degrees)
STOP_MARGIN_DEG = 5.0


def standing_height(params: dict[str, float]) -> float:
    """Height of the body's centre (and hips) above the floor with all feet down, unloaded."""
    return params["leg_drop"] + params["foot_radius"]


def leg_name(index: int) -> str:
    tripod, side, _ = LEGS[index]
    return f"leg{index}_{tripod}_{'left' if side > 0 else 'right'}"


def hexapod_mjcf(params: dict[str, float]) -> str:
    """Return the MJCF text of the robot for the parameters ``params`` (``constants.physics_params``)."""
    p = params
    height = standing_height(p)
    kp = p["stall_torque"] / math.radians(p["proportional_band_deg"])
    damping = p["stall_torque"] / p["no_load_speed"]
    # leg inertia: the beta servo near the hip plus the leg, as a point mass a third of the way out
    arm = p["leg_reach"] / 3.0
    leg_inertia = p["leg_mass"] * arm * arm
    legs, actuators = [], []
    for index, (_, side, along) in enumerate(LEGS):
        name = leg_name(index)
        foot = f"0 {side * p['leg_reach']:.6f} {-p['leg_drop']:.6f}"
        legs.append(f"""
      <body name="{name}" pos="{along:.6f} {side * p['body_half_width']:.6f} 0">
        <inertial pos="0 {side * arm:.6f} {-p['leg_drop'] / 3.0:.6f}" mass="{p['leg_mass']:.6f}"
                  diaginertia="{leg_inertia:.3e} {leg_inertia:.3e} {leg_inertia:.3e}"/>
        <joint name="{name}_alpha" type="hinge" axis="0 0 {-side}" class="servo"
               range="{-(ALPHA_RANGE_DEG + STOP_MARGIN_DEG):.3f} {ALPHA_RANGE_DEG + STOP_MARGIN_DEG:.3f}"/>
        <joint name="{name}_beta" type="hinge" axis="{side} 0 0" class="servo"
               range="{-STOP_MARGIN_DEG - 10.0:.3f} {BETA_RANGE_DEG + STOP_MARGIN_DEG:.3f}"/>
        <geom type="capsule" fromto="0 0 0 {foot}" size="0.004" contype="0" conaffinity="0" mass="0"
              rgba="{'0.25 0.35 0.8 1' if LEGS[index][0] == 'A' else '0.9 0.5 0.15 1'}"/>
        <geom name="{name}_foot" type="sphere" pos="{foot}" size="{p['foot_radius']:.6f}" mass="0"
              friction="{p['foot_friction']:.6f} 0.005 0.0001" rgba="0.1 0.1 0.1 1"/>
      </body>""")
        for joint in ("alpha", "beta"):
            actuators.append(f'    <position name="{name}_{joint}" joint="{name}_{joint}" kp="{kp:.6f}" '
                             f'forcelimited="true" forcerange="{-p["stall_torque"]:.6f} {p["stall_torque"]:.6f}"/>')
    cradle_x = -(p["body_half_length"] + p["cradle_offset"])
    return f"""<mujoco model="hexapod">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="{p['timestep']:.6g}" integrator="implicitfast" gravity="0 0 -9.81"/>
  <visual><global offwidth="640" offheight="480"/></visual>
  <default>
    <geom contype="2" conaffinity="1" condim="3"/>
    <default class="servo">
      <joint damping="{damping:.6f}" armature="{p['armature']:.3e}" frictionloss="{p['gear_friction']:.6f}"/>
    </default>
  </default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.78" rgb2="0.68 0.68 0.64"
             width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="20 20"/>
  </asset>
  <worldbody>
    <light pos="0 0 1.5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="2 2 0.1" material="floor" contype="1" conaffinity="2"
          friction="1 0.005 0.0001"/>
    <body name="torso" pos="0 0 {height + 0.002:.6f}">
      <camera name="follow" mode="trackcom" pos="-0.25 -0.35 0.25" xyaxes="0.8 -0.6 0 0.3 0.4 0.87"/>
      <freejoint name="root"/>
      <geom name="belly" type="box" size="{p['body_half_length']:.6f} {p['body_half_width']:.6f} {p['body_half_height']:.6f}"
            mass="{p['body_mass']:.6f}" friction="{p['belly_friction']:.6f} 0.005 0.0001" rgba="0.55 0.55 0.55 1"/>
      <site name="cradle" pos="{cradle_x:.6f} 0 {-height:.6f}" size="0.006" rgba="0.9 0.1 0.1 1"/>{''.join(legs)}
    </body>
  </worldbody>
  <actuator>
{chr(10).join(actuators)}
  </actuator>
</mujoco>
"""
