"""The MuJoCo hexapod: the model, the kinematic model's controller on it, the references, the errors."""

import gymnasium as gym
import numpy as np
import pytest

import sb3_traces  # noqa: F401  (registers the envs)
from sb3_traces import CTrace
from sb3_traces.envs.hexapod.encoding import encode_box
from sb3_traces.envs.hexapod.env import hexapod_reward
from sb3_traces.envs.hexapod.reflexes import action_triggers
from sb3_traces.envs.hexapod_gait import alternating_tripod_gait
from sb3_traces.envs.hexapod_physics import env as physics_env
from sb3_traces.envs.hexapod_physics.constants import PARAMETERS, physics_params
from sb3_traces.envs.hexapod_physics.env import OBSERVATION_SIZE, HexapodPhysicsEnv
from sb3_traces.envs.hexapod_physics.robot import PhysicsHexapod

from benchmarks.hexapod_physics.references import forward_per_100, gait_cycle, reversed_gait_forward

TRIGGER_NEITHER = 3


def test_model_loads_and_steps():
    env = gym.make("HexapodPhysics-v0")
    obs, info = env.reset(seed=1)
    assert env.observation_space == gym.spaces.Discrete(1024) and env.action_space == gym.spaces.Discrete(4)
    for action in (1, 2, 0, 3):
        obs, reward, terminated, truncated, info = env.step(action)
        assert env.observation_space.contains(obs) and not terminated and not truncated
        assert set(info) >= {"forward_mickeys", "lateral_mickeys", "forward_mm", "lateral_mm", "dropout_frames"}
    robot = env.unwrapped.robot
    assert robot.model.nu == 12 and robot.model.njnt == 13  # 12 servo hinges and the free body
    assert np.isclose(robot.model.opt.timestep, PARAMETERS["timestep"][0])


def test_the_gait_walks_forward_and_its_reverse_backward():
    gait = forward_per_100(alternating_tripod_gait, 120, seed=0)
    assert gait > 10_000  # ~20 mm a step: a 50 mm stroke each half cycle of three steps
    cycle = gait_cycle(seed=0)
    assert cycle.shape == (6, 4)  # the gait's commanded positions repeat every six steps
    assert reversed_gait_forward(120, seed=0) < -0.8 * gait


def test_trigger_neither_stands_still_after_its_first_stroke():
    moved = forward_per_100(lambda obs: TRIGGER_NEITHER, 60, seed=0)
    assert abs(moved) < 30  # the mouse's count noise only: a walking step is ~150 mickeys


def _seeded_run(seed):
    env = gym.make("HexapodPhysicsContinuous-v0")
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(0)
    out = [obs]
    for _ in range(25):
        obs, reward, _, _, info = env.step(int(rng.integers(4)))
        out += [obs, np.array([reward, info["forward_mm"], info["lateral_mm"]])]
    return np.concatenate(out), env.unwrapped.robot.data.qpos.copy()


def test_a_seeded_run_repeats_bit_for_bit():
    (first, qpos_first), (second, qpos_second) = _seeded_run(3), _seeded_run(3)
    assert first.shape[0] > OBSERVATION_SIZE * 25
    np.testing.assert_array_equal(first, second)
    np.testing.assert_array_equal(qpos_first, qpos_second)


def test_the_seed_sets_the_noise():
    """Not vacuous: another seed draws other servo strengths and mouse noise, so another run."""
    (first, qpos_first), (other, qpos_other) = _seeded_run(3), _seeded_run(4)
    assert not np.array_equal(first, other) and not np.array_equal(qpos_first, qpos_other)


def test_observation_and_reward_are_the_kinematic_models_own_functions():
    assert physics_env.encode_box is encode_box and physics_env.hexapod_reward is hexapod_reward
    env = HexapodPhysicsEnv(lateral_penalty=0.5, reward_scale=2.0)
    obs, _ = env.reset(seed=0)
    rng = np.random.default_rng(1)
    for _ in range(20):
        action = int(rng.integers(4))
        obs, reward, _, _, info = env.step(action)
        assert obs == encode_box(env.joints, *action_triggers(action))
        assert reward == hexapod_reward(info["forward_mickeys"], info["lateral_mickeys"], 2.0, 0.5)


def test_box_twin_gives_proprioception():
    env = gym.make("HexapodPhysicsContinuous-v0")
    obs, _ = env.reset(seed=0)
    assert obs.shape == (OBSERVATION_SIZE,) and obs.dtype == np.float32
    np.testing.assert_allclose(obs[24:27], [0.0, 0.0, 1.0], atol=0.05)  # standing level
    obs, *_ = env.step(1)
    assert obs[-2:].tolist() == [1.0, 0.0]  # the trigger bits: A only


@pytest.mark.parametrize("params, message", [
    ({"timestp": 0.001}, "Unknown HexapodPhysics parameter 'timestp'; valid names: control_period"),
    ({"timestep": -0.001}, "'timestep' must be finite and > 0"),
    ({"timestep": 0.003}, "must divide 'pulse_frame'"),
    ({"control_period": 0.37}, "whole number of pulse frames"),
    ({"foot_friction": float("nan")}, "'foot_friction' must be finite and >= 0"),
])
def test_bad_parameters_get_a_clear_error(params, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        gym.make("HexapodPhysics-v0", params=params)
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        physics_params(**params)


def test_bad_env_arguments_get_a_clear_error():
    with pytest.raises(ValueError, match="noise_scale must be finite and >= 0"):
        PhysicsHexapod(noise_scale=-1.0)
    with pytest.raises(ValueError, match="render_mode must be None or 'rgb_array'"):
        HexapodPhysicsEnv(render_mode="human")
    env = HexapodPhysicsEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="must be 0, 1, 2 or 3"):
        env.step(4)


def test_halving_the_time_step_keeps_the_gaits_score():
    coarse = forward_per_100(alternating_tripod_gait, 60, seed=0)
    fine = forward_per_100(alternating_tripod_gait, 60, seed=0, params={"timestep": PARAMETERS["timestep"][0] / 2})
    assert abs(fine - coarse) < 0.05 * coarse


def test_render_frame():
    env = HexapodPhysicsEnv(render_mode="rgb_array")
    env.reset(seed=0)
    try:
        frame = env.render()
    except Exception as exc:  # no OpenGL (EGL or OSMesa) on this machine
        pytest.skip(f"no off-screen OpenGL for MuJoCo here: {type(exc).__name__}: {exc}")
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    assert frame.std() > 10  # a scene, not a blank image
    env.step(1)
    assert not np.array_equal(env.render(), frame)  # the legs moved
    env.close()


@pytest.mark.slow
def test_ctrace_learns_to_walk_on_it():
    model = CTrace("HexapodPhysics-v0", seed=0, exploration="boltzmann", temperature=30.0, q_init=600.0,
                   learning_rate=0.5, gamma=0.9)
    greedy = lambda obs: int(model.predict(obs, deterministic=True)[0])  # noqa: E731
    before = forward_per_100(greedy, 100, seed=0)
    model.learn(3_000)
    after = forward_per_100(greedy, 100, seed=0)
    assert after > before + 3_000
