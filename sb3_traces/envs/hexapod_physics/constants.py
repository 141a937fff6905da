"""Constants of the MuJoCo hexapod, each with the physical reasoning behind it (domain 3).

The robot is the kinematic simulator's (``sb3_traces.envs.hexapod``): six legs in two tripods
(A = left-front, right-middle, left-rear; B = the mirror image), each leg an alpha hinge (vertical
axis: horizontal swing, +-25 degrees at alpha = +-1) and a beta hinge (horizontal axis along the
body: vertical lift, 0 to 30 degrees at beta = 0..1). Where that simulator has a value (the
control period, the board's speed limits, the hip-to-foot reach behind ``stride_mm``, the mouse's
resolution and count noise, the servo speed spread) it is imported, not repeated. Everything a
rigid-body engine needs beyond it (masses, servo torque and gains, friction, the mouse's cradle)
is here, with its reason. SI units (metres, kilograms, seconds, radians) unless a name says so.

These values were fixed from the reasoning below and the gait references alone (the gait walks
forward, "trigger neither" stands, the time step is converged), before any learner was run on the
model, and are not tuned to any learner's results.
"""

from __future__ import annotations

import math

from sb3_traces.envs.hexapod.constants import PARAMETERS as KINEMATIC_PARAMETERS

_KINEMATIC = {name: value for name, (_, value, _) in KINEMATIC_PARAMETERS.items()}

#: Degrees of hip swing at alpha = +-1 and of lift at beta = 1 (the kinematic model's joint units).
ALPHA_RANGE_DEG = 25.0
BETA_RANGE_DEG = 30.0

#: Hips 70 mm apart along each side. A tripod (two feet on one side 140 mm apart, one on the other)
#: then holds the body's centre ~10 mm inside its support triangle even at the end of a stance
#: stroke, which moves the feet 25 mm along the body: statically stable walking, as a hexapod's
#: alternating tripod gait is meant to be (40 mm, as the kinematic model draws it, tips over).
HIP_SPACING = 0.07
#: (tripod, side, hip position along the body in m): side +1 = left (+y), -1 = right.
LEGS = (("A", 1, HIP_SPACING), ("B", -1, HIP_SPACING), ("B", 1, 0.0), ("A", -1, 0.0), ("A", 1, -HIP_SPACING),
        ("B", -1, -HIP_SPACING))

#: Default value and physical reasoning of every model parameter (name -> (value, reason)).
PARAMETERS: dict[str, tuple[float, str]] = {
    # --- what the controller does (shared with the kinematic model) -----------------------------
    "control_period": (_KINEMATIC["control_period"], "seconds per action, the paper's ~0.36 s (kinematic model)."),
    "alpha_speed": (
        _KINEMATIC["alpha_speed"],
        "normalised alpha units/s of the board's speed limit on the commanded alpha (kinematic model: a full "
        "back-to-front swing in about two periods). The board ramps the command; the servo follows it.",
    ),
    "beta_speed": (
        _KINEMATIC["beta_speed"],
        "normalised beta units/s of the board's speed limit on the commanded beta (kinematic model).",
    ),
    "lifted_beta": (
        _KINEMATIC["lifted_beta"],
        "the reflexes call a tripod lifted when its commanded beta is above this (kinematic model).",
    ),
    "pulse_frame": (
        0.02,
        "seconds between servo pulses: a hobby servo is refreshed at 50 Hz, so the board's ramped command "
        "and each servo's dead-band decision change once per 20 ms frame (18 frames a control period).",
    ),
    "timestep": (
        0.005,
        "physics time step (s), 4 per pulse frame: the longest that divides the frame with the gait's score "
        "converged (halving it changes the gait's mickeys per 100 steps by well under 5 %; "
        "benchmarks/hexapod_physics/references.py) and the contacts stable (MuJoCo's default contact time "
        "constant, 0.02 s, is four steps).",
    ),
    # --- bodies -----------------------------------------------------------------------------------
    "body_mass": (
        0.50,
        "kg: frame and deck ~0.15, the six alpha servos mounted on it (~40 g each, a standard hobby servo) "
        "~0.24, electronics and wiring ~0.11.",
    ),
    "leg_mass": (
        0.05,
        "kg per leg: the beta servo it carries (~40 g) and a 60 mm aluminium/plastic leg (~10 g).",
    ),
    "body_half_length": (0.085, "m: a 170 mm body carrying three hips a side 70 mm apart (HIP_SPACING)."),
    "body_half_width": (0.025, "m: a 50 mm wide deck between the two rows of alpha servos."),
    "body_half_height": (0.012, "m: a 24 mm deep body (servo height)."),
    "leg_reach": (
        0.06,
        "m, hip to foot in the floor plane: the kinematic model's 60 mm (60 mm x sin 25 deg ~ its 25 mm of "
        "stride per alpha unit).",
    ),
    "leg_drop": (
        0.04,
        "m, hip above foot with the leg down (beta = 0): the belly then clears the floor by ~26 mm, and a 30 "
        "degree lift raises the foot ~35 mm.",
    ),
    "foot_radius": (0.006, "m: a rubber foot tip."),
    # --- hobby servos (a standard analog servo, e.g. 3 kg cm, 0.2 s / 60 deg at 4.8 V) -----------
    "stall_torque": (
        0.30,
        "N m: a standard hobby servo's ~3 kg cm; the position actuator's force limit.",
    ),
    "no_load_speed": (
        math.radians(60.0) / 0.2,
        "rad/s: 60 degrees in 0.2 s unloaded. With joint damping stall_torque / no_load_speed the motor has the "
        "DC motor's linear torque-speed line: it turns at this speed unloaded and slower under load.",
    ),
    "proportional_band_deg": (
        4.0,
        "degrees of position error at which an analog servo's amplifier reaches full drive: the actuator's "
        "position gain is stall_torque over this. A loaded leg lags its command by load / gain.",
    ),
    "dead_band_deg": (
        0.5,
        "degrees: a hobby servo ignores errors below ~5 us of pulse width (~0.5 deg). Applied per pulse frame: "
        "a servo within it of its command is not driven for that frame (its command is set to where it is).",
    ),
    "armature": (
        1e-3,
        "kg m^2 reflected at the output shaft: rotor ~1.6e-8 kg m^2 through a ~250:1 gear train. With the motor's "
        "damping it gives a ~17 ms spin-up, about the one pulse frame a real servo takes to get going.",
    ),
    "gear_friction": (
        0.02,
        "N m of dry friction in the gear train (~7 % of stall): an undriven servo holds small loads.",
    ),
    "servo_strength_sd": (
        _KINEMATIC["servo_speed_sd"],
        "relative sd, drawn per servo and control period, of its torque and speed (both scale with the supply "
        "voltage: battery sag, load, friction; the kinematic model's servo speed spread).",
    ),
    # --- contacts ---------------------------------------------------------------------------------
    "foot_friction": (
        0.8,
        "sliding friction of a rubber foot tip on a smooth floor; a loaded tripod pushing alone grips, two "
        "tripods fighting each other slip.",
    ),
    "belly_friction": (0.3, "sliding friction of the plastic belly on the floor (the robot rests on it with all feet up)."),
    # --- the dragged mouse ------------------------------------------------------------------------
    "cradle_offset": (
        0.03,
        "m behind the body's rear edge: the mouse's ball, held in a cradle hinged to the body, touches the floor "
        "there; the mouse reads that point's floor-plane motion in the body frame.",
    ),
    "cradle_travel": (
        0.003,
        "m the cradle lets the mouse ride up: the ball stays on the floor while the cradle point is at most this "
        "high above the floor (its height when standing is 0); higher, the ball leaves the floor and the "
        "motion is lost (a dropout).",
    ),
    "mouse_drag": (
        0.15,
        "N of drag the mouse puts on the cradle point against its floor motion: a ~0.1 kg mouse pressed by its "
        "cradle spring, sliding on its skids (friction ~0.15 of ~1 N).",
    ),
    "counts_per_mm": (_KINEMATIC["counts_per_mm"], "mouse resolution, 200 counts per inch (kinematic model)."),
    "mouse_sd_counts": (
        _KINEMATIC["mouse_sd_counts"],
        "sd of the mouse's count error per axis and control period (ball skid; kinematic model).",
    ),
}

#: parameters that must be > 0 (the others must be >= 0)
POSITIVE = ("control_period", "alpha_speed", "beta_speed", "pulse_frame", "timestep", "body_mass", "leg_mass",
            "body_half_length", "body_half_width", "body_half_height", "leg_reach", "leg_drop", "foot_radius",
            "stall_torque", "no_load_speed", "proportional_band_deg", "armature", "counts_per_mm")


def physics_params(**overrides: float) -> dict[str, float]:
    """Return the model's parameters, defaults from :data:`PARAMETERS` with ``overrides``.

    :param overrides: parameter name -> value, e.g. ``physics_params(timestep=0.001)``.
    :raises ValueError: on an unknown name (the message lists the valid ones) or a bad value.
    """
    params = {name: value for name, (value, _) in PARAMETERS.items()}
    for name, value in overrides.items():
        if name not in PARAMETERS:
            raise ValueError(f"Unknown HexapodPhysics parameter {name!r}; valid names: {', '.join(PARAMETERS)}")
        value = float(value)
        if not math.isfinite(value) or value < 0.0 or (value == 0.0 and name in POSITIVE):
            bound = "> 0" if name in POSITIVE else ">= 0"
            raise ValueError(f"HexapodPhysics parameter {name!r} must be finite and {bound}, got {value}")
        params[name] = value
    frames = params["control_period"] / params["pulse_frame"]
    if abs(frames - round(frames)) > 1e-9 or round(frames) < 1:
        raise ValueError(f"HexapodPhysics 'control_period' ({params['control_period']} s) must be a whole number "
                         f"of pulse frames ('pulse_frame' = {params['pulse_frame']} s)")
    substeps = params["pulse_frame"] / params["timestep"]
    if abs(substeps - round(substeps)) > 1e-6 or round(substeps) < 1:
        raise ValueError(f"HexapodPhysics 'timestep' ({params['timestep']} s) must divide 'pulse_frame' "
                         f"({params['pulse_frame']} s) a whole number of times, e.g. 0.002 or 0.001")
    return params


def frames_per_period(params: dict[str, float]) -> int:
    """Pulse frames in one control period (18 by default)."""
    return round(params["control_period"] / params["pulse_frame"])


def substeps_per_frame(params: dict[str, float]) -> int:
    """Physics steps in one pulse frame (10 by default)."""
    return round(params["pulse_frame"] / params["timestep"])
