"""Properties of the pure dynamics over arbitrary inputs (hypothesis)."""

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from sb3_traces.envs.cartpole import cartpole_params, cartpole_physics, cartpole_step
from sb3_traces.envs.hexapod import encode_box, hexapod_params, hexapod_step
from sb3_traces.envs.hexapod.mechanics import whole_counts

unit = st.floats(0.0, 1.0)
signed_unit = st.floats(-1.0, 1.0)
normals = st.lists(st.floats(-6.0, 6.0), min_size=13, max_size=13)


@given(st.floats(allow_nan=False, allow_infinity=False, min_value=-1e15, max_value=1e15))
@example(-1e-17)
@example(-9.46e-250)
@example(-5e-324)
@example(-0.0)
@example(0.0)
@example(-1.0)
def test_mouse_remainder_is_in_unit_interval_and_adds_up(counts):
    whole, remainder = whole_counts(counts)
    assert isinstance(whole, int)
    assert 0.0 <= remainder < 1.0
    assert not np.signbit(remainder)
    assert abs((whole + remainder) - counts) <= 1e-9 * max(1.0, abs(counts))


@settings(max_examples=300, deadline=None)
@given(signed_unit, unit, signed_unit, unit, st.integers(0, 3), normals, st.floats(0.0, 0.999), unit, unit)
# a tiny negative body draw: the lateral count used to be -1 with a remainder of exactly 1.0
@example(0.0, 0.0, 0.0, 0.0, 3, [0.0] * 10 + [-1e-17, 0.0, 0.0], 0.5, 0.0, 0.0)
@example(0.0, 0.0, 0.0, 0.0, 3, [0.0] * 10 + [-9.46e-250, -1e-17, -1e-17], 0.5, 0.0, 0.0)
def test_hexapod_step_stays_in_range(alpha_a, beta_a, alpha_b, beta_b, action, draws, uniform, res_f, res_l):
    joints = np.array([alpha_a, beta_a, alpha_b, beta_b])
    residual = np.array([min(res_f, 0.999), min(res_l, 0.999)])
    servo, body = np.array(draws[:8]), np.array([*draws[8:], uniform])
    after, forward_mm, lateral_mm, forward, lateral, residual_after = hexapod_step(
        joints, action, residual, servo, body, hexapod_params()
    )
    assert np.all(after[[0, 2]] >= -1.0) and np.all(after[[0, 2]] <= 1.0)
    assert np.all(after[[1, 3]] >= 0.0) and np.all(after[[1, 3]] <= 1.0)
    assert np.isfinite(forward_mm) and np.isfinite(lateral_mm)
    # one period moves the body at most two full strides (alpha travel is at most ~2 units)
    assert abs(forward_mm) <= 2 * 25.0 * 2.0
    assert np.all(residual_after >= 0.0) and np.all(residual_after < 1.0)
    assert isinstance(forward, int) and isinstance(lateral, int)
    assert 0 <= encode_box(after, True, False) < 1024


finite_state = st.lists(st.floats(-3.0, 3.0), min_size=4, max_size=4)


@settings(max_examples=300, deadline=None)
@given(finite_state, st.integers(0, 1), st.lists(st.floats(-6.0, 6.0), min_size=4, max_size=4))
def test_zero_level_means_no_disturbance(state, action, draws):
    for model in ("proportional", "normalised"):
        params = cartpole_params(model, 0.0)
        state_array = np.array(state)
        next_state, failed = cartpole_step(state_array, action, params, np.array(draws))
        np.testing.assert_array_equal(next_state, cartpole_physics(state_array, action, params))
        assert failed == (abs(next_state[0]) > 2.4 or abs(next_state[2]) > 12 * 2 * np.pi / 360)


@settings(max_examples=300, deadline=None)
@given(finite_state, st.integers(0, 1), st.lists(st.floats(-6.0, 6.0), min_size=4, max_size=4))
def test_proportional_disturbance_is_bounded_by_the_value(state, action, draws):
    level = 0.08
    params = cartpole_params("proportional", level)
    clean = cartpole_physics(np.array(state), action, params)
    noisy, _ = cartpole_step(np.array(state), action, params, np.array(draws))
    np.testing.assert_allclose(np.abs(noisy - clean), level * np.abs(clean) * np.abs(draws), rtol=1e-9, atol=1e-15)
