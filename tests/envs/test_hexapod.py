"""Hexapod simulator: each pure part against known values, and the walking behaviours."""

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor

import sb3_traces  # noqa: F401
from sb3_traces.envs.hexapod import (
    body_displacement,
    contact_fraction,
    decode_box,
    draw_noise,
    encode_box,
    hexapod_params,
    hexapod_step,
    mouse_counts,
    reflex_targets,
    servo_step,
)
from sb3_traces.envs.hexapod.constants import (
    ALPHA_EDGES,
    BETA_EDGES,
    BODY_NOISE_SIZE,
    P_CONTROL_PERIOD,
    P_COUNTS_PER_MM,
    P_DRIFT,
    P_STRIDE_MM,
    SERVO_NOISE_SIZE,
    TRIGGER_A,
    TRIGGER_B,
    TRIGGER_BOTH,
    TRIGGER_NEITHER,
)
from sb3_traces.envs.hexapod.env import HexapodEnv
from sb3_traces.envs.hexapod_gait import AlternatingTripodGait, alternating_tripod_gait

NO_SERVO_NOISE = np.zeros(SERVO_NOISE_SIZE)
NO_BODY_NOISE = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1.0])  # the uniform 1.0: no dropout
NOISE_FREE = hexapod_params(slip_mean=0.0)
DOWN, UP = 0.0, 1.0


# --- (1) reflexes --------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "beta, triggered, expected",
    [
        (DOWN, True, (0.3, 1.0)),  # triggered, feet down: lift, alpha held
        (UP, True, (1.0, 1.0)),  # triggered, lifted: swing forward
        (UP, False, (0.3, 0.0)),  # untriggered, lifted: drop, alpha held
        (DOWN, False, (-1.0, 0.0)),  # untriggered, feet down: swing backward
    ],
)
def test_reflexes(beta, triggered, expected):
    params = hexapod_params()
    for action, (trig_a, trig_b) in {0: (1, 1), 1: (1, 0), 2: (0, 1), 3: (0, 0)}.items():
        joints = np.array([0.3, beta, 0.3, beta])
        targets = reflex_targets(joints, action, params)
        if trig_a == triggered:
            assert tuple(targets[:2]) == expected
        if trig_b == triggered:
            assert tuple(targets[2:]) == expected


def test_reflex_lifted_threshold_and_bad_action():
    params = hexapod_params()
    assert reflex_targets(np.array([0, 0.49, 0, 0.51]), TRIGGER_NEITHER, params)[[0, 2]].tolist() == [-1.0, 0.0]
    with pytest.raises(ValueError, match="0, 1, 2 or 3"):
        reflex_targets(np.zeros(4), 4, params)


# --- servos --------------------------------------------------------------------------------------
def test_servo_moves_at_limited_speed_and_stops_at_target():
    params = hexapod_params()
    period = params[P_CONTROL_PERIOD]
    after = servo_step(np.array([-1.0, 0.0, 0.0, 1.0]), np.array([1.0, 1.0, 0.1, 0.0]), NO_SERVO_NOISE, params)
    np.testing.assert_allclose(after, [0.0, 0.6, 0.1, 0.4], atol=1e-12)  # alpha 1/period, beta 0.6/period
    assert np.isclose(period, 0.36)
    slow = servo_step(np.zeros(4), np.ones(4), NO_SERVO_NOISE, hexapod_params(control_period=0.18))
    np.testing.assert_allclose(slow, [0.5, 0.3, 0.5, 0.3], atol=1e-12)


def test_servo_positions_stay_in_limits_under_noise():
    params = hexapod_params()
    rng = np.random.default_rng(0)
    for _ in range(500):
        joints = rng.uniform([-1, 0, -1, 0], [1, 1, 1, 1])
        after = servo_step(joints, np.array([1, 1, -1, 0.0]), 5 * rng.standard_normal(8), params)
        assert np.all(after[[0, 2]] >= -1) and np.all(after[[0, 2]] <= 1)
        assert np.all(after[[1, 3]] >= 0) and np.all(after[[1, 3]] <= 1)


# --- (3) encoding --------------------------------------------------------------------------------
def brute_force_box(joints, trig_a, trig_b):
    ranges = [sum(v >= e for e in edges) for v, edges in zip(joints, [ALPHA_EDGES, BETA_EDGES] * 2)]
    digits = [*ranges, int(trig_a), int(trig_b)]
    radices = [4, 4, 4, 4, 2, 2]
    box = 0
    for digit, radix in zip(digits, radices):
        box = box * radix + digit
    return box


def test_encoding_is_a_bijection_on_range_representatives():
    alpha_mids = [-0.75, -0.25, 0.25, 0.75]
    beta_mids = [0.1, 0.4, 0.6, 0.9]
    boxes = set()
    for a_a in alpha_mids:
        for b_a in beta_mids:
            for a_b in alpha_mids:
                for b_b in beta_mids:
                    for t_a in (False, True):
                        for t_b in (False, True):
                            joints = np.array([a_a, b_a, a_b, b_b])
                            box = encode_box(joints, t_a, t_b)
                            assert box == brute_force_box(joints, t_a, t_b)
                            parts = decode_box(box)
                            assert list(parts[4:]) == [t_a, t_b]
                            boxes.add(box)
    assert boxes == set(range(1024))


def test_encoding_edges_and_random_states():
    assert encode_box(np.array([0.0, 0.5, -0.5, 0.75]), False, True) == brute_force_box([0.0, 0.5, -0.5, 0.75], 0, 1)
    assert encode_box(np.array([-1.0, 0.0, -1.0, 0.0]), False, False) == 0
    assert encode_box(np.array([1.0, 1.0, 1.0, 1.0]), True, True) == 1023
    rng = np.random.default_rng(1)
    for joints in rng.uniform([-1, 0, -1, 0], [1, 1, 1, 1], size=(2000, 4)):
        assert encode_box(joints, True, False) == brute_force_box(joints, True, False)
    with pytest.raises(ValueError, match="0..1023"):
        decode_box(1024)


# --- (2) mechanics and mouse ---------------------------------------------------------------------
def test_contact_fraction():
    assert contact_fraction(0.0, 0.1, 0.15) == 1.0
    assert contact_fraction(0.5, 1.0, 0.15) == 0.0
    assert np.isclose(contact_fraction(0.0, 0.6, 0.15), 0.25)  # lifts off a quarter through
    assert np.isclose(contact_fraction(0.4, 0.0, 0.15), 0.375)  # touches down 5/8 through


def move(before, after, params=NOISE_FREE):
    """Noise-free body motion for joints ``before`` -> ``after`` ([alpha_A, beta_A, alpha_B, beta_B])."""
    return body_displacement(np.array(before, float), np.array(after, float), NO_BODY_NOISE, params)


def test_one_planted_tripod_pushes_the_body_and_yaws_it():
    stride, drift = NOISE_FREE[P_STRIDE_MM], NOISE_FREE[P_DRIFT]
    # A planted and sweeping back one unit, B in the air
    forward, lateral = move([0.5, 0, 0, 1], [-0.5, 0, 1, 1])
    assert np.isclose(forward, stride) and np.isclose(lateral, drift * stride)
    # the mirror tripod yaws the other way
    forward, lateral = move([0, 1, 0.5, 0], [1, 1, -0.5, 0])
    assert np.isclose(forward, stride) and np.isclose(lateral, -drift * stride)


def test_two_tripods_share_the_push_and_swing_legs_push_nothing():
    both = move([0.5, 0, 0.5, 0], [-0.5, 0, -0.5, 0])
    np.testing.assert_allclose(both, (NOISE_FREE[P_STRIDE_MM], 0.0), atol=1e-12)
    dragging = move([0.5, 0, 0.0, 0], [-0.5, 0, 0.0, 0])
    assert np.isclose(dragging[0], NOISE_FREE[P_STRIDE_MM] / 2)
    in_air = move([0.5, 1, 0.5, 1], [-0.5, 1, -0.5, 1])
    assert in_air == (0.0, 0.0)
    slipping = move([0.5, 0, 0, 1], [-0.5, 0, 0, 1], hexapod_params(slip_mean=0.25))
    assert np.isclose(slipping[0], 0.75 * NOISE_FREE[P_STRIDE_MM])


def test_mouse_quantisation_keeps_the_remainder_and_dropouts_lose_motion():
    params = hexapod_params(mouse_sd_counts=0.0)
    cpm = params[P_COUNTS_PER_MM]
    rng = np.random.default_rng(0)
    moves = rng.uniform(-3, 5, size=500)
    residual = (0.0, 0.0)
    total = 0
    for move in moves:
        f, l_, *residual = mouse_counts(move, 0.0, *residual, NO_BODY_NOISE, params)
        total += f
        assert l_ == 0 and 0.0 <= residual[0] < 1.0
    assert abs(total + residual[0] - moves.sum() * cpm) < 1e-6  # no count lost or invented
    dropped = mouse_counts(10.0, 10.0, 0.3, 0.4, np.array([0, 0, 0, 0, 0, 0.5]), hexapod_params(dropout_prob=0.6))
    assert dropped == (0, 0, 0.3, 0.4)


# --- the environment -----------------------------------------------------------------------------
def run(policy, seed=0, steps=1000, **env_kwargs):
    env = HexapodEnv(**env_kwargs)
    obs, _ = env.reset(seed=seed)
    forward, lateral, observations = [], [], [obs]
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        assert not terminated and not truncated  # continuing; only the TimeLimit truncates
        assert reward == info["forward_mickeys"] - abs(info["lateral_mickeys"])
        forward.append(info["forward_mickeys"])
        lateral.append(info["lateral_mickeys"])
        observations.append(obs)
    return np.array(forward), np.array(lateral), observations


def single_tripod_a(obs):
    """Walk with tripod A alone: trigger A until it is lifted and forward, then let it stance."""
    r_alpha_a, r_beta_a, *_, trig_a, _ = decode_box(obs)
    if trig_a:
        return TRIGGER_NEITHER if (r_alpha_a == 3 and r_beta_a >= 2) else TRIGGER_A
    return TRIGGER_A if (r_alpha_a == 0 and r_beta_a == 0) else TRIGGER_NEITHER


@pytest.mark.parametrize("seed", [0, 1])
def test_gait_walks_forward_and_doing_nothing_does_not(seed):
    gait_forward, gait_lateral, _ = run(alternating_tripod_gait, seed)
    idle_forward, _, _ = run(lambda obs: TRIGGER_NEITHER, seed)
    per_100 = gait_forward.sum() / 10
    assert per_100 > 5000  # ~7400 mickeys per 100 steps: ~37 mm a step
    assert abs(gait_lateral.sum()) < 0.02 * gait_forward.sum()  # the tripods' yaws cancel
    # doing nothing: one settling stroke at most, then only sensor noise
    assert abs(idle_forward[10:].sum()) < 0.01 * gait_forward.sum()
    # triggering both lifts everything: the robot sits on its belly
    both_forward, _, _ = run(lambda obs: TRIGGER_BOTH, seed)
    assert abs(both_forward[10:].sum()) < 0.01 * gait_forward.sum()


def test_one_tripod_alone_drifts_sideways():
    gait_forward, gait_lateral, _ = run(alternating_tripod_gait)
    forward, lateral, _ = run(single_tripod_a)
    assert forward.sum() > 0.1 * gait_forward.sum()  # it does move forward, slowly
    assert lateral.sum() > 0.05 * forward.sum()  # tripod A yaws to the right (+)
    assert lateral.sum() > 5 * abs(gait_lateral.sum())
    forward_b, lateral_b, _ = run(single_tripod_b)
    assert forward_b.sum() > 0.1 * gait_forward.sum()
    assert lateral_b.sum() < -0.05 * forward_b.sum()  # tripod B to the left


def mirror(box):
    """The same box with the tripods' digits swapped (A <-> B)."""
    r_alpha_a, r_beta_a, r_alpha_b, r_beta_b, trig_a, trig_b = decode_box(box)
    return ((((r_alpha_b * 4 + r_beta_b) * 4 + r_alpha_a) * 4 + r_beta_a) * 2 + trig_b) * 2 + trig_a


def single_tripod_b(obs):
    return TRIGGER_B if single_tripod_a(mirror(obs)) == TRIGGER_A else TRIGGER_NEITHER


def test_same_seed_same_trajectory_and_seeds_differ():
    first = run(lambda o: (o * 7) % 4, seed=3, steps=300)
    again = run(lambda o: (o * 7) % 4, seed=3, steps=300)
    other = run(lambda o: (o * 7) % 4, seed=4, steps=300)
    np.testing.assert_array_equal(first[0], again[0])
    np.testing.assert_array_equal(first[1], again[1])
    assert first[2] == again[2]
    assert not np.array_equal(first[0], other[0])


def test_noise_free_robot_repeats_its_stride():
    """With noise_scale=0 the gait settles into a fixed cycle: every cycle moves the body equally."""
    env = HexapodEnv(noise_scale=0.0)
    obs, _ = env.reset(seed=0)
    actions, forward_mm = [], []
    for _ in range(60):
        action = alternating_tripod_gait(obs)
        obs, _, _, _, info = env.step(action)
        actions.append(action)
        forward_mm.append(info["forward_mm"])
    cycle = 6  # 3 steps per tripod once settled
    assert actions[-cycle:] == actions[-2 * cycle : -cycle]
    np.testing.assert_allclose(forward_mm[-cycle:], forward_mm[-2 * cycle : -cycle], atol=1e-9)


def test_evaluate_policy_runs_the_reference_gait_on_both_observations():
    for env_id in ("Hexapod-v0", "HexapodContinuous-v0"):
        env = Monitor(gym.make(env_id, max_episode_steps=200))
        mean_reward, _ = evaluate_policy(alternating_tripod_gait, env, n_eval_episodes=2)
        assert mean_reward > 2 * 5000
    assert isinstance(alternating_tripod_gait, AlternatingTripodGait)


def test_gait_accepts_batches_and_rejects_other_observations():
    boxes = np.array([0, 1023, 5])
    actions, state = alternating_tripod_gait.predict(boxes)
    assert actions.shape == (3,) and state is None
    continuous = np.array([[0.0, 0.0, 0.0, 0.0, 0.0, 0.0]], np.float32)
    assert alternating_tripod_gait.predict(continuous)[0].tolist() == [TRIGGER_A]
    with pytest.raises(ValueError, match="box indices or continuous observations"):
        alternating_tripod_gait.predict(np.zeros(3, np.float32))


def test_continuous_observation_matches_the_box():
    env = HexapodEnv(continuous_observation=True)
    obs, _ = env.reset(seed=0)
    for action in [1, 1, 2, 2, 0, 3]:
        obs, *_ = env.step(action)
        assert env.observation_space.contains(obs)
        box = encode_box(obs[:4].astype(np.float64), obs[4] > 0.5, obs[5] > 0.5)
        assert box == encode_box(env.joints, *env.triggers)


def test_step_composition_and_noise_layout():
    params = hexapod_params()
    servo, body = draw_noise(np.random.default_rng(0))
    assert servo.shape == (SERVO_NOISE_SIZE,) and body.shape == (BODY_NOISE_SIZE,)
    assert 0.0 <= body[-1] < 1.0
    assert draw_noise(np.random.default_rng(0), scale=0.0)[1][-1] == 1.0
    joints = np.array([0.0, 0.0, 0.0, 0.0])
    after, fwd_mm, lat_mm, fwd, lat, residual = hexapod_step(joints, TRIGGER_A, np.zeros(2), servo, body, params)
    expected_joints = servo_step(joints, reflex_targets(joints, TRIGGER_A, params), servo, params)
    np.testing.assert_array_equal(after, expected_joints)
    assert (fwd_mm, lat_mm) == body_displacement(joints, after, body, params)
    assert (fwd, lat, *residual) == mouse_counts(fwd_mm, lat_mm, 0.0, 0.0, body, params)


def test_render_and_bad_input():
    env = HexapodEnv(render_mode="rgb_array")
    env.reset(seed=0)
    env.step(TRIGGER_A)
    image = env.render()
    assert image.shape == (300, 400, 3) and image.dtype == np.uint8
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 3  # legs of both tripods are drawn
    with pytest.raises(ValueError, match="0, 1, 2 or 3"):
        env.step(7)
    with pytest.raises(ValueError, match="Unknown hexapod parameter 'strid'"):
        HexapodEnv(params={"strid": 3.0})
    with pytest.raises(ValueError, match="contact_beta"):
        hexapod_params(contact_beta=0.9)
    with pytest.raises(ValueError, match="render_mode"):
        HexapodEnv(render_mode="human")
    with pytest.raises(ValueError, match="noise_scale"):
        HexapodEnv(noise_scale=-1.0)


# --- (6) loaded servos (a labelled refinement) and the documented simulator facts ---------------
from sb3_traces.envs.hexapod.constants import LOADED_SERVOS, P_ALPHA_SPEED, P_START_LAG  # noqa: E402
from sb3_traces.envs.hexapod.servos import loaded_servo_step  # noqa: E402
from sb3_traces.envs.hexapod.simulator import loaded_hexapod_step  # noqa: E402


def test_loaded_servos_at_their_defaults_are_the_ideal_servos_bit_for_bit():
    rng = np.random.default_rng(5)
    params = hexapod_params()
    for _ in range(200):
        joints = np.array([rng.uniform(-1, 1), rng.uniform(0, 1), rng.uniform(-1, 1), rng.uniform(0, 1)])
        targets = np.array([rng.uniform(-1, 1), rng.uniform(0, 1), rng.uniform(-1, 1), rng.uniform(0, 1)])
        noise = rng.standard_normal(SERVO_NOISE_SIZE)
        moving = rng.integers(-1, 2, 4).astype(float)
        after, _ = loaded_servo_step(joints, targets, moving, noise, params)
        np.testing.assert_array_equal(after, servo_step(joints, targets, noise, params))
        body = np.append(rng.standard_normal(5), rng.random())
        action, residual = int(rng.integers(4)), rng.random(2)
        ideal = hexapod_step(joints, action, residual, noise, body, params)
        loaded = loaded_hexapod_step(joints, moving, action, residual, noise, body, params)
        np.testing.assert_array_equal(loaded[0], ideal[0])
        assert loaded[2:-1] == ideal[1:-1]
        np.testing.assert_array_equal(loaded[-1], ideal[-1])


def test_start_lag_costs_a_servo_starting_from_rest_or_reversing_but_not_one_still_turning():
    params = hexapod_params(start_lag=0.09, servo_position_sd=0.0)
    full = params[P_ALPHA_SPEED] * params[P_CONTROL_PERIOD]  # 1.0 normalised unit
    lag_share = 1.0 - params[P_START_LAG] / params[P_CONTROL_PERIOD]  # 0.75
    joints, targets = np.array([-1.0, 1.0, -1.0, 1.0]), np.array([1.0, 1.0, 1.0, 1.0])  # lifted, swinging forward
    at_rest, still_forward, reversing = (0.0, 0.0, 0.0, 0.0), (1.0, 0.0, 1.0, 0.0), (-1.0, 0.0, -1.0, 0.0)
    for moving, expected in ((at_rest, lag_share), (still_forward, 1.0), (reversing, lag_share)):
        after, still = loaded_servo_step(joints, targets, np.array(moving), NO_SERVO_NOISE, params)
        np.testing.assert_allclose(after[[0, 2]], -1.0 + full * expected)
        np.testing.assert_array_equal(still, [1.0, 0.0, 1.0, 0.0])  # short of the target, still turning
    after, still = loaded_servo_step(np.array([0.9, 1.0, 0.9, 1.0]), targets, np.zeros(4), NO_SERVO_NOISE, params)
    np.testing.assert_array_equal(after, targets)
    np.testing.assert_array_equal(still, np.zeros(4))  # reached: at rest next period


def test_stance_speed_slows_only_an_alpha_servo_pushing_with_its_feet_down():
    params = hexapod_params(stance_speed=0.5, servo_position_sd=0.0)
    joints = np.array([1.0, 0.0, 1.0, 1.0])  # A planted, B lifted
    targets = reflex_targets(joints, TRIGGER_B, params)  # A sweeps back on the ground, B swings forward
    after, _ = loaded_servo_step(joints, targets, np.array([-1.0, 0.0, 1.0, 0.0]), NO_SERVO_NOISE, params)
    assert after[0] == pytest.approx(1.0 - 0.5)  # half speed while pushing the body
    assert after[2] == 1.0  # B was already at the front: target reached


def test_loaded_servos_option_changes_the_robot_and_leaves_the_default_alone():
    default, loaded = HexapodEnv(), HexapodEnv(params=LOADED_SERVOS)
    assert not default.loaded_servos and loaded.loaded_servos
    for env in (default, loaded):
        env.reset(seed=4)
        for _ in range(30):
            env.step(alternating_tripod_gait(env._observation()))
    assert not np.array_equal(default.joints, loaded.joints)
    assert np.any(loaded.servos_moving != 0.0)
    loaded.reset(seed=4)
    np.testing.assert_array_equal(loaded.servos_moving, np.zeros(4))
    with pytest.raises(ValueError, match="stance_speed"):
        hexapod_params(stance_speed=0.0)
    with pytest.raises(ValueError, match="stance_speed"):
        hexapod_params(stance_speed=1.5)
    with pytest.raises(ValueError, match="start_lag"):
        hexapod_params(start_lag=0.36)


def _gait_rollout(steps, seed):
    env = HexapodEnv()
    obs, _ = env.reset(seed=seed)
    forward, rewards, alphas = [], [], []
    for _ in range(steps):
        obs, reward, _, _, info = env.step(alternating_tripod_gait(obs))
        forward.append(info["forward_mickeys"])
        rewards.append(reward)
        alphas += [env.joints[0], env.joints[2]]
    return np.array(forward), np.array(rewards), np.array(alphas)


def test_documented_facts_lateral_penalty_costs_the_gait_about_17_percent_and_mid_stroke_splits():
    forward, rewards, alphas = _gait_rollout(5_000, seed=2)
    assert 0.13 < 1.0 - rewards.mean() / forward.mean() < 0.20  # 74 forward, 62 earned a step
    mid = alphas[np.abs(alphas) < 0.5]
    assert 0.3 < (mid >= ALPHA_EDGES[1]).mean() < 0.7  # mid-stroke alphas fall on both sides of 0


def test_continuing_without_the_time_limit_needs_minus_one():
    assert isinstance(gym.make("Hexapod-v0", max_episode_steps=None), gym.wrappers.TimeLimit)  # gymnasium keeps it
    env = gym.make("Hexapod-v0", max_episode_steps=-1)
    env.reset(seed=0)
    assert not any(env.step(3)[3] for _ in range(1_200))  # never truncated
