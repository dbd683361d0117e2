"""Implicit Control (Eqs. 6-10)."""

import numpy as np
import pytest

from controllers.geometry import saturate
from controllers.implicit import ImplicitController

from .conftest import make_herd


def test_saturate_clamps_norm_and_keeps_direction():
    v = np.array([[3.0, 4.0], [0.3, 0.4], [0.0, 0.0]])
    s = saturate(v, 1.0)
    np.testing.assert_allclose(np.linalg.norm(s, axis=1), [1.0, 0.5, 0.0])
    np.testing.assert_allclose(s[0], [0.6, 0.8])


def _setup(seed=0, model="inverse"):
    rng = np.random.default_rng(seed)
    herd = make_herd(model, 30, seed=seed)
    x = rng.normal([20, 0], 5, (30, 2))
    ang = np.linspace(0, 2 * np.pi, 4, endpoint=False)
    u = np.array([20, 0]) + 30 * np.column_stack([np.cos(ang), np.sin(ang)])
    return herd, x, u


@pytest.mark.parametrize("model", ["inverse", "exponential"])
def test_unsaturated_command_imposes_desired_h_dynamics(model):
    """With p <= n and large v_max, J_x f + J_u udot = -H h up to the damping (Eq. 7)."""
    herd, x, u = _setup(model=model)
    e = np.array([0, 5, 9])
    ctl = ImplicitController(F=0.25, H=50.0, damping=1e-9, v_max=1e9)
    ref = np.array([-35.0, -35.0])
    udot = ctl.velocity(herd, x, u, e, ref, np.zeros(2))
    f, dfdx, ju, _ = herd.controlled_dynamics(x, u, e)
    jx = dfdx + 0.25 * np.eye(6)
    hdot = jx @ f + ju @ udot.reshape(-1)
    np.testing.assert_allclose(hdot, -50.0 * ctl.h_, rtol=1e-5, atol=1e-8)


def test_h_definition():
    herd, x, u = _setup()
    e = np.array([1, 2])
    ctl = ImplicitController()
    ref, vref = np.array([-35.0, -35.0]), np.array([-0.2, 0.3])
    ctl.velocity(herd, x, u, e, ref, vref)
    f, *_ = herd.controlled_dynamics(x, u, e)
    expected = f + 0.25 * (x[e].reshape(-1) - np.tile(ref, 2)) - np.tile(vref, 2)
    np.testing.assert_allclose(ctl.h_, expected)


def test_command_is_saturated_at_v_max():
    herd, x, u = _setup()
    v = ImplicitController(v_max=4.0).velocity(
        herd, x, u, np.array([0, 1, 2, 3]), np.array([-35.0, -35.0]), np.zeros(2)
    )
    assert np.all(np.linalg.norm(v, axis=1) <= 4.0 + 1e-12)


def test_feedforward_changes_command_only_with_moving_reference():
    herd, x, u = _setup()
    e = np.array([0, 1])
    ref = np.array([-35.0, -35.0])
    a = ImplicitController(v_max=1e9).velocity(herd, x, u, e, ref, np.zeros(2), np.zeros(2))
    b = ImplicitController(v_max=1e9, feedforward=True).velocity(herd, x, u, e, ref, np.zeros(2), np.zeros(2))
    np.testing.assert_array_equal(a, b)
    c = ImplicitController(v_max=1e9, feedforward=True).velocity(
        herd, x, u, e, ref, np.array([-0.2, 0.5]), np.array([0.0, 0.1])
    )
    d = ImplicitController(v_max=1e9).velocity(
        herd, x, u, e, ref, np.array([-0.2, 0.5]), np.array([0.0, 0.1])
    )
    assert not np.allclose(c, d)


def test_far_herders_give_finite_commands():
    """The damped inverse keeps udot finite when herders are out of the Exponential range."""
    herd, x, _ = _setup(model="exponential")
    u = np.array([[5000.0, 0.0], [-5000.0, 0.0], [0.0, 5000.0]])
    v = ImplicitController().velocity(herd, x, u, np.array([0, 1, 2]), np.array([-35.0, -35.0]), np.zeros(2))
    assert np.isfinite(v).all()
