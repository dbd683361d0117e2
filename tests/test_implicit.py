"""Implicit Control (Eqs. 6-10)."""

import numpy as np
import pytest

from controllers.geometry import saturate, unit_rows
from controllers.implicit import ImplicitController

from .conftest import make_herd


def test_saturate_clamps_norm_and_keeps_direction():
    v = np.array([[3.0, 4.0], [0.3, 0.4], [0.0, 0.0]])
    s = saturate(v, 1.0)
    np.testing.assert_allclose(np.linalg.norm(s, axis=1), [1.0, 0.5, 0.0])
    np.testing.assert_allclose(s[0], [0.6, 0.8])


def test_unit_rows_gives_no_direction_at_or_under_eps():
    v = np.array([[3.0, 4.0], [0.5, 0.0], [0.0, 0.0]])
    np.testing.assert_array_equal(unit_rows(v, eps=0.5), [[0.6, 0.8], [0.0, 0.0], [0.0, 0.0]])
    np.testing.assert_array_equal(unit_rows(v), [[0.6, 0.8], [1.0, 0.0], [0.0, 0.0]])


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


class _LinearHerd:
    """A hand-made EvaderModel: fixed f_E, Jacobians and drift (Eq. 9's terms), whatever the state.

    ``model`` is required (as in :class:`~controllers.interface.EvaderModel`), and recorded.
    """

    def __init__(self, f, dfdx, ju, drift):
        self.terms = tuple(np.asarray(a, dtype=float) for a in (f, dfdx, ju, drift))
        self.models = []

    def controlled_dynamics(self, x, u, controlled, model):
        self.models.append(model)
        return tuple(a.copy() for a in self.terms)


# one controlled evader at x_E = (4, 0), x* = 0; f_E = (1, 0), df_E/dx_E = 0, drift (0.5, 0);
# J_u = [I, 5 I] for two herders.  With F = 1/4, H = 2, lambda = 1 and xdot* = 0 (Eqs. 6-8):
#   h   = f + F (x_E - x*) - xdot*            = (1, 0) + (1, 0)              = (2, 0)
#   rhs = -H h - (df/dx + F I) f - drift       = (-4, 0) - (0.25, 0) - (0.5, 0) = (-4.75, 0)
# herder 0 alone (J_u = I): udot = J^T (J J^T + lambda I)^-1 rhs = rhs / 2  = (-2.375, 0)
# both herders: J J^T = 26 I, udot_i = J_i^T rhs / 27: (-4.75, 0) / 27 and 5 (-4.75, 0) / 27
_X = np.array([[4.0, 0.0], [50.0, 50.0]])
_U = np.array([[10.0, 0.0], [-10.0, 0.0]])


def _linear_herd():
    return _LinearHerd([1.0, 0.0], np.zeros((2, 2)), np.hstack([np.eye(2), 5 * np.eye(2)]), [0.5, 0.0])


def test_one_controlled_evader_gets_the_damped_least_squares_command_worked_by_hand():
    herd = _linear_herd()
    ctl = ImplicitController(F=0.25, H=2.0, damping=1.0, v_max=1e9, model="full")
    v = ctl.velocity(herd, _X, _U, np.array([0]), np.zeros(2), np.zeros(2))
    assert herd.models == ["full"]  # the controller's model of f_E is the one asked for
    np.testing.assert_allclose(ctl.h_, [2.0, 0.0], rtol=1e-15)
    np.testing.assert_allclose(v, [[-4.75 / 27, 0.0], [-5 * 4.75 / 27, 0.0]], rtol=1e-14)


def test_only_the_active_herders_solve_and_the_others_get_zero():
    ctl = ImplicitController(F=0.25, H=2.0, damping=1.0, v_max=1e9)
    v = ctl.velocity(
        _linear_herd(), _X, _U, np.array([0]), np.zeros(2), np.zeros(2), active=np.array([True, False])
    )
    np.testing.assert_allclose(v, [[-2.375, 0.0], [0.0, 0.0]], rtol=1e-15)
    # no herder active, or no evader controlled: every herder stands still
    none = ctl.velocity(
        _linear_herd(), _X, _U, np.array([0]), np.zeros(2), np.zeros(2), active=np.array([False, False])
    )
    np.testing.assert_array_equal(none, np.zeros((2, 2)))
    idle = ctl.velocity(_linear_herd(), _X, _U, np.array([], dtype=int), np.zeros(2), np.zeros(2))
    assert idle.shape == (2, 2) and not idle.any()


def test_feedforward_adds_the_references_derivative_worked_by_hand():
    # xdot* = (0.4, 0): h = (2, 0) - (0.4, 0) = (1.6, 0); rhs = -2 h - (0.25, 0) - (0.5, 0) = (-3.95, 0)
    # feedforward adds F xdot* + xddot* = (0.1, 0) + xddot*: with xddot* = (0, 0.8), rhs = (-3.85, 0.8);
    # herder 0 alone: udot = rhs / 2
    vref, acc = np.array([0.4, 0.0]), np.array([0.0, 0.8])
    active = np.array([True, False])
    on = ImplicitController(F=0.25, H=2.0, damping=1.0, v_max=1e9, feedforward=True)
    v = on.velocity(_linear_herd(), _X, _U, np.array([0]), np.zeros(2), vref, acc, active=active)
    np.testing.assert_allclose(v[0], [-1.925, 0.4], rtol=1e-14)
    # no xddot* given: F xdot* only
    v = on.velocity(_linear_herd(), _X, _U, np.array([0]), np.zeros(2), vref, None, active=active)
    np.testing.assert_allclose(v[0], [-1.925, 0.0], rtol=1e-14)
    off = ImplicitController(F=0.25, H=2.0, damping=1.0, v_max=1e9)
    v = off.velocity(_linear_herd(), _X, _U, np.array([0]), np.zeros(2), vref, acc, active=active)
    np.testing.assert_allclose(v[0], [-3.95 / 2, 0.0], rtol=1e-14)


def test_the_defaults_are_the_scenarios_and_the_papers():
    from physherd import Scenario

    ctl, s = ImplicitController(), Scenario()
    assert (ctl.F, ctl.H, ctl.damping) == (0.25, 50.0, 1e-3)  # Eq. 10's F and H, the authors' lambda
    assert (ctl.F, ctl.H, ctl.damping, ctl.model, ctl.feedforward) == (
        s.controller.F,
        s.controller.H,
        s.controller.damping,
        s.controller.model,
        s.controller.feedforward,
    )
    assert ctl.v_max == s.herders.v_max == 4.0
