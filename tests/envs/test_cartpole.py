"""Noisy cart-pole: gymnasium-exact physics, the noise models' scales, BOXES, options."""

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.classic_control.cartpole import CartPoleEnv

import sb3_traces  # noqa: F401
from sb3_traces.envs.cartpole import (
    STATE_SD,
    NoisyCartPoleBoxesEnv,
    NoisyCartPoleEnv,
    cartpole_box,
    cartpole_box_unchecked,
    cartpole_params,
    cartpole_physics,
)
from sb3_traces.envs.cartpole.measure_state_sd import measure_state_sd


def test_matches_gymnasium_cartpole_step_for_step():
    reference, env = CartPoleEnv(), NoisyCartPoleEnv(noise_level=0.0)
    rng = np.random.default_rng(0)
    steps = 0
    for episode in range(100):
        ref_obs, _ = reference.reset(seed=episode)
        obs, _ = env.reset(options={"state": reference.state})
        np.testing.assert_array_equal(obs, ref_obs)
        terminated = False
        while not terminated:
            action = int(rng.integers(2))
            ref_obs, _, ref_terminated, _, _ = reference.step(action)
            obs, reward, terminated, truncated, info = env.step(action)
            steps += 1
            np.testing.assert_array_equal(env.state, reference.state)  # bit for bit
            np.testing.assert_array_equal(obs, ref_obs)
            assert terminated == ref_terminated and not truncated
            assert reward == (-1.0 if terminated else 0.0)
    assert steps > 1000


def test_gymnasium_match_includes_noise_switched_on_at_level_zero():
    """Level 0 means no noise even with both switches on (and 8 draws per step are still made)."""
    a = NoisyCartPoleEnv(noise_model="normalised", noise_level=0.0, sensor_noise=True, disturbance=True)
    b = CartPoleEnv()
    b.reset(seed=3)
    a.reset(seed=3, options={"state": b.state})
    terminated = False
    while not terminated:
        obs_a, _, terminated, *_ = a.step(1)
        obs_b, *_ = b.step(1)
        np.testing.assert_array_equal(obs_a, obs_b)


def disturbance_ratios(noise_model, level, state, n=10_000):
    """(disturbed next state - noiseless next state) / expected scale, over n draws."""
    env = NoisyCartPoleEnv(noise_model=noise_model, noise_level=level, sensor_noise=False)
    env.reset(seed=1)
    clean = cartpole_physics(np.asarray(state, float), 1, env.params)
    scale = level * (np.abs(clean) if noise_model == "proportional" else STATE_SD)
    ratios = np.empty((n, 4))
    for i in range(n):
        env.reset(options={"state": state})
        env.step(1)
        ratios[i] = (env.state - clean) / scale
    return ratios


STATE = [0.5, -0.3, 0.05, 0.4]


@pytest.mark.parametrize("noise_model", ["proportional", "normalised"])
@pytest.mark.parametrize("level", [0.01, 0.08])
def test_disturbance_scale(noise_model, level):
    ratios = disturbance_ratios(noise_model, level, STATE)
    # sd of the sample sd is ~ 1/sqrt(2n) = 0.7 %; 3 % leaves no room for a wrong model
    np.testing.assert_allclose(ratios.std(axis=0), 1.0, rtol=0.03)
    np.testing.assert_allclose(ratios.mean(axis=0), 0.0, atol=0.03)


def test_proportional_noise_vanishes_where_the_variable_is_zero():
    env = NoisyCartPoleEnv(noise_model="proportional", noise_level=0.08, sensor_noise=True)
    env.reset(seed=0, options={"state": [0.0, 0.0, 0.0, 0.0]})
    # from rest with a push only x_dot and theta_dot become non-zero after one step; x, theta = 0
    obs, *_ = env.step(1)
    assert obs[0] == 0.0 and obs[2] == 0.0 and env.state[0] == 0.0 and env.state[2] == 0.0
    assert obs[1] != 0.0 and obs[3] != 0.0


@pytest.mark.parametrize("noise_model", ["proportional", "normalised"])
def test_sensor_noise_scale_and_true_state_untouched(noise_model):
    level = 0.05
    noisy = NoisyCartPoleEnv(noise_model=noise_model, noise_level=level, sensor_noise=True, disturbance=False)
    clean = NoisyCartPoleEnv(noise_level=0.0)
    noisy.reset(seed=7, options={"state": STATE})
    clean.reset(seed=7, options={"state": STATE})
    ratios = []
    for step in range(3000):
        action = step % 2
        obs, _, terminated, _, info = noisy.step(action)
        clean.step(action)
        np.testing.assert_array_equal(noisy.state, clean.state)  # the true state is untouched
        np.testing.assert_array_equal(info["state"], noisy.state)
        scale = level * (np.abs(noisy.state) if noise_model == "proportional" else STATE_SD)
        ratios.append((obs.astype(np.float64) - noisy.state) / scale)
        if terminated:
            noisy.reset(options={"state": STATE})
            clean.reset(options={"state": STATE})
    # float32 rounding of the observation adds ~1e-7 relative error: negligible at this scale
    np.testing.assert_allclose(np.std(ratios, axis=0), 1.0, rtol=0.05)


def _draws(seed, n_steps):
    """The env's normals after a zero-start reset: 4 sensor draws, then 8 a step (4 disturbance, 4 sensor)."""
    rng = np.random.default_rng(seed)
    rng.standard_normal(4)
    return [rng.standard_normal(8) for _ in range(n_steps)]


def test_disturbance_every_kth_step_by_hand():
    """Interval 3: steps 3 and 6 of a trial carry sigma |v'| n (n: that step's first 4 draws),
    the others are the noiseless physics; a reset restarts the count."""
    level, seed = 0.05, 11
    env = NoisyCartPoleEnv(noise_level=level, sensor_noise=False, disturbance_interval=3)
    env.reset(seed=seed, options={"state": STATE})
    state = np.array(STATE)
    for step, draws in enumerate(_draws(seed, 7), start=1):
        action = step % 2
        env.step(action)
        clean = cartpole_physics(state, action, env.params)
        expected = clean + level * np.abs(clean) * draws[:4] if step % 3 == 0 else clean
        np.testing.assert_array_equal(env.state, expected)
        state = expected
    env.reset(options={"state": STATE})
    env.step(0)
    np.testing.assert_array_equal(env.state, cartpole_physics(np.array(STATE), 0, env.params))


def test_the_draws_do_not_depend_on_the_interval():
    """Common random numbers: until its first disturbed step, a k = 10 trial is the sensor-only trial,
    observations included."""
    every_10th = NoisyCartPoleEnv(noise_level=0.08, disturbance_interval=10)
    sensor_only = NoisyCartPoleEnv(noise_level=0.08, disturbance=False)
    for env in (every_10th, sensor_only):
        env.reset(seed=2, options={"state": STATE})
    for step in range(1, 11):
        obs_k, *_ = every_10th.step(step % 2)
        obs_s, *_ = sensor_only.step(step % 2)
        assert np.array_equal(every_10th.state, sensor_only.state) == (step < 10)
        if step < 10:
            np.testing.assert_array_equal(obs_k, obs_s)


def test_disturbance_on_the_increment_by_hand():
    """Target "increment": v' = v + dv + sigma |dv| n, with dv the Euler step's change."""
    level, seed = 0.08, 4
    env = NoisyCartPoleEnv(noise_level=level, sensor_noise=False, disturbance_target="increment")
    env.reset(seed=seed, options={"state": STATE})
    env.step(1)
    clean = cartpole_physics(np.array(STATE), 1, env.params)
    np.testing.assert_array_equal(env.state, clean + level * np.abs(clean - np.array(STATE)) * _draws(seed, 1)[0][:4])


def test_disturbance_off_and_sensor_off_is_noiseless():
    env = NoisyCartPoleEnv(noise_level=0.08, sensor_noise=False, disturbance=False)
    reference = CartPoleEnv()
    reference.reset(seed=0)
    env.reset(seed=5, options={"state": reference.state})
    for step in range(20):
        obs, *_ = env.step(step % 2)
        ref_obs, *_ = reference.step(step % 2)
        np.testing.assert_array_equal(obs, ref_obs)


def pole_c_get_box(x, x_dot, theta, theta_dot):
    """Transcription of Sutton's pole.c get_box, the reference."""
    one_degree, six_degrees, twelve_degrees, fifty_degrees = 0.0174532, 0.1047192, 0.2094384, 0.87266
    if x < -2.4 or x > 2.4 or theta < -twelve_degrees or theta > twelve_degrees:
        return -1
    box = 0 if x < -0.8 else 1 if x < 0.8 else 2
    box += 0 if x_dot < -0.5 else 3 if x_dot < 0.5 else 6
    if theta < -six_degrees:
        pass
    elif theta < -one_degree:
        box += 9
    elif theta < 0:
        box += 18
    elif theta < one_degree:
        box += 27
    elif theta < six_degrees:
        box += 36
    else:
        box += 45
    box += 0 if theta_dot < -fifty_degrees else 54 if theta_dot < fifty_degrees else 108
    return box


def test_boxes_match_pole_c():
    rng = np.random.default_rng(0)
    states = rng.uniform([-3, -1.5, -0.25, -2], [3, 1.5, 0.25, 2], size=(20_000, 4))
    edges = [[-0.8, 0.8, 2.4], [-0.5, 0.5], [-0.1047192, -0.0174532, 0.0, 0.0174532, 0.1047192], [-0.87266, 0.87266]]
    on_edges = np.array([[e, v, t, w] for e in edges[0] for v in edges[1] for t in edges[2] for w in edges[3]])
    seen = set()
    for state in np.vstack([states, on_edges]):
        expected = pole_c_get_box(*state)
        assert cartpole_box(state) == expected
        if expected >= 0:
            assert cartpole_box_unchecked(state) == expected
            seen.add(expected)
    assert seen == set(range(162))
    assert cartpole_box(np.zeros(4)) == 1 + 3 + 27 + 54


def test_boxes_env_observes_the_noisy_state_and_ends_in_a_valid_box():
    env = NoisyCartPoleBoxesEnv(noise_level=0.08)
    assert env.observation_space == gym.spaces.Discrete(162)
    obs, _ = env.reset(seed=0)
    assert obs == 85
    terminated = False
    while not terminated:
        obs, reward, terminated, _, info = env.step(1)  # always push right: fails quickly
        assert env.observation_space.contains(obs)
    assert reward == -1.0 and cartpole_box(info["state"]) == -1
    # pushed right, the pole falls left: the outermost theta range on the negative side
    assert (obs % 54) // 9 == 0


def test_start_states_and_reward_modes():
    zero = NoisyCartPoleEnv()
    obs, _ = zero.reset(seed=0)
    np.testing.assert_array_equal(obs, np.zeros(4, np.float32))
    random_start = NoisyCartPoleEnv(start_state="random")
    first, _ = random_start.reset(seed=0)
    again, _ = random_start.reset(seed=0)
    np.testing.assert_array_equal(first, again)
    assert np.all(np.abs(first) <= 0.05) and np.any(first != 0.0)
    survival = NoisyCartPoleEnv(reward_mode="survival")
    survival.reset(seed=0)
    rewards = []
    terminated = False
    while not terminated:
        _, reward, terminated, _, _ = survival.step(0)
        rewards.append(reward)
    assert set(rewards) == {1.0}


def test_paper_noise_levels_and_defaults_registered():
    env = gym.make("NoisyCartPole-v0", noise_model="normalised", noise_level=0.03, start_state="random")
    assert env.unwrapped.noise_level == 0.03 and env.unwrapped.noise_model == "normalised"


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(noise_model="gaussian"), "noise_model must be 'proportional'"),
        (dict(noise_level=3.0), "noise_level is a fraction"),
        (dict(noise_level=-0.01), "noise_level is a fraction"),
        (dict(reward_mode="dense"), "reward_mode must be"),
        (dict(start_state="upright"), "start_state must be"),
        (dict(disturbance_interval=0), "disturbance_interval is a whole number"),
        (dict(disturbance_interval=2.5), "disturbance_interval is a whole number"),
        (dict(disturbance_interval=True), "disturbance_interval is a whole number"),
        (dict(disturbance_target="velocity"), "disturbance_target must be"),
        (dict(noise_model="normalised", disturbance_target="increment"), "use noise_model='proportional'"),
    ],
)
def test_bad_arguments(kwargs, message):
    with pytest.raises(ValueError, match=message):
        NoisyCartPoleEnv(**kwargs)


def test_bad_action_and_bad_state_option():
    env = NoisyCartPoleEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="0 \\(left\\) or 1 \\(right\\)"):
        env.step(2)
    with pytest.raises(ValueError, match="options\\['state'\\]"):
        env.reset(options={"state": [0.0, 0.0]})


def test_shipped_sd_reproduces_exactly():
    sd, balanced = measure_state_sd()
    assert balanced == 100
    np.testing.assert_allclose(sd, STATE_SD, rtol=1e-4)


def test_params_are_numba_friendly_and_validated():
    params = cartpole_params("normalised", 0.02, True, False)
    assert params.dtype == np.float64 and params.ndim == 1
    with pytest.raises(ValueError, match="state_sd"):
        cartpole_params(state_sd=[1.0, 2.0])
    assert math.isclose(params[7], 12 * 2 * math.pi / 360)


@pytest.mark.parametrize("env_id", ["NoisyCartPole-v0", "NoisyCartPoleBoxes-v0"])
def test_rgb_array_render(env_id):
    env = gym.make(env_id, render_mode="rgb_array", noise_level=0.05)
    env.reset(seed=0)
    env.step(1)
    image = env.render()
    assert image.shape == (400, 600, 3) and image.dtype == np.uint8
    env.close()
