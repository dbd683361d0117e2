"""Gain analysis (stability condition after Eq. 10, python-control step figures)."""

import numpy as np
import pytest

from controllers.gains import analyse_gains, check_gains, stability_condition
from controllers.registry import ParameterError
from physherd.errors import ConfigError
from physherd.scenario import Scenario
from physherd.simulation import Simulation


@pytest.mark.parametrize(
    "F, H, stable",
    [
        (0.25, 50, True),
        (1.0, 0.3, True),
        (0.25, 0.9, False),
        (0.5, 0.5, False),
        (2.0, 0.2, True),
        (0.1, 2.4, False),
    ],
)
def test_condition_is_F_times_H_above_a_quarter(F, H, stable):
    assert stability_condition(F, H).stable is stable
    assert (F * H > 0.25) is stable


def test_check_gains_refuses_unstable():
    check_gains(0.25, 50.0)
    with pytest.raises(ParameterError, match="stability condition"):
        check_gains(0.25, 0.5)


def test_simulation_refuses_unstable_gains_like_the_cli():
    s = Scenario(duration=1.0).replace({"controller.H": 1.0})
    with pytest.raises(ConfigError, match="break the stability condition of Eq. 10"):
        Simulation(s)


def test_step_figures_match_first_order_theory():
    a = analyse_gains(0.25, 50.0, dt=0.04)
    # first order k/(s+k): rise (10-90%) = ln 9 / k, settling (2%) = ln 50 / k
    assert a["centroid"]["rise_time"] == pytest.approx(np.log(9) / 0.25, rel=0.03)
    assert a["centroid"]["settling_time"] == pytest.approx(np.log(50) / 0.25, rel=0.03)
    assert a["h"]["settling_time"] == pytest.approx(np.log(50) / 50, rel=0.03)
    assert a["discrete"]["poles"]["H"] == pytest.approx(-1.0)
    assert a["discrete"]["marginal"] and not a["discrete"]["stable"]


def test_simulation_start_up_does_not_import_control():
    import subprocess
    import sys

    code = (
        "import sys; from physherd.simulation import Simulation; from physherd.scenario import Scenario;"
        "s = Simulation(Scenario(duration=0.2)); s.run(); print('control' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_cascade_peak_and_settling_follow_the_closed_form():
    F, H = 0.25, 50.0
    a = analyse_gains(F, H)
    # e' = -F e + h, h' = -H h, e(0) = 0, h(0) = 1: e(t) = (exp(-H t) - exp(-F t)) / (F - H),
    # peak where e' = 0: t* = ln(H / F) / (H - F), e(t*) from the same formula
    t_peak = np.log(H / F) / (H - F)
    peak = (np.exp(-H * t_peak) - np.exp(-F * t_peak)) / (F - H)
    step = 10.0 * max(1 / F, 1 / H) / 20000  # the response's time grid: 10 max(1/F, 1/H) in 20000 steps
    assert a["cascade"]["peak_time"] == pytest.approx(t_peak, abs=step)
    assert a["cascade"]["peak"] == pytest.approx(peak, rel=1e-4)
    # settled within 2 % of the peak: for t >> t*, e ~ exp(-F t) / (H - F) = 0.02 peak
    t_settle = -np.log(0.02 * peak * (H - F)) / F
    assert a["cascade"]["settling_time"] == pytest.approx(t_settle, abs=2 * step)
    # the same with the roles swapped (H the slow one): t* = ln(F / H) / (F - H) is symmetric in F and H
    b = analyse_gains(50.0, 0.25)
    assert b["cascade"]["peak_time"] == pytest.approx(t_peak, abs=step)


def test_gain_report_lists_the_condition_time_constants_and_discrete_poles():
    a = analyse_gains(2.0, 0.5, dt=0.1)
    assert (a["F"], a["H"]) == (2.0, 0.5)
    # scalar gains are F I and H I in the plane: [[-F I, 0.5 I], [0.5 I, -H I]] has the eigenvalues of
    # [[-2, 0.5], [0.5, -0.5]] twice, (-2.5 -+ sqrt(1.5^2 + 1)) / 2 = -2.1514 and -0.3486
    lo, hi = (-2.5 - np.sqrt(3.25)) / 2, (-2.5 + np.sqrt(3.25)) / 2
    assert a["condition"]["stable"] is True
    assert a["condition"]["eigenvalues"] == pytest.approx([lo, lo, hi, hi], abs=1e-12)
    assert a["condition"]["margin"] == pytest.approx(-hi, abs=1e-12)
    assert a["centroid"]["time_constant"] == 0.5 and a["h"]["time_constant"] == 2.0
    # first-order k/(s+k): no overshoot; rise (10-90 %) ln 9 / k, settling (2 %) ln 50 / k
    assert a["h"]["overshoot_percent"] == pytest.approx(0.0, abs=1e-9)
    assert a["centroid"]["overshoot_percent"] == pytest.approx(0.0, abs=1e-9)
    assert a["h"]["rise_time"] == pytest.approx(np.log(9) / 0.5, rel=0.03)
    # forward Euler: poles 1 - k T = 0.8 and 0.95, both inside the unit circle, neither on it
    assert a["discrete"] == {
        "dt": 0.1,
        "poles": {"F": pytest.approx(0.8), "H": pytest.approx(0.95)},
        "stable": True,
        "marginal": False,
    }
    assert "discrete" not in analyse_gains(2.0, 0.5)
    # T = 1.5: pole 1 - 2 * 1.5 = -2 outside (unstable, not marginal)
    d = analyse_gains(2.0, 0.5, dt=1.5)["discrete"]
    assert d["poles"]["F"] == pytest.approx(-2.0) and not d["stable"] and not d["marginal"]


def test_matrix_gains_are_checked_in_their_eigenbasis():
    # F = [[1, 0.2], [0.2, 1]] has eigenvalues 1.2 and 0.8 (eigenvectors (1, 1) and (1, -1)); with H = I the
    # block [[-F, 0.5 I], [0.5 I, -H]] splits into [[-f, 0.5], [0.5, -1]] for f = 1.2 and 0.8, whose
    # eigenvalues are (-(f + 1) -+ sqrt((f - 1)^2 + 1)) / 2
    rep = stability_condition(np.array([[1.0, 0.2], [0.2, 1.0]]), np.eye(2))
    expected = sorted((-(f + 1) + s * np.sqrt((f - 1) ** 2 + 1)) / 2 for f in (1.2, 0.8) for s in (-1, 1))
    assert rep.stable is True
    np.testing.assert_allclose(rep.eigenvalues, expected, rtol=1e-12)
    assert rep.margin == pytest.approx((1.8 - np.sqrt(1.04)) / 2, rel=1e-12)
    # F = [[0.3, 0.25], [0.25, 0.3]]: eigenvalues 0.55 and 0.05; 0.05 x 1 < 1/4 breaks the condition
    # although each diagonal entry alone (0.3 x 1) would meet it
    assert stability_condition(np.array([[0.3, 0.25], [0.25, 0.3]]), np.eye(2)).stable is False


@pytest.mark.parametrize(
    "F, H",
    [
        (np.eye(2), np.eye(3)),  # different sizes
        (np.ones((2, 3)), np.ones((2, 3))),  # the same shape, not square
        (np.ones(2), np.ones(2)),  # vectors
    ],
)
def test_gains_of_the_wrong_shape_are_refused(F, H):
    with pytest.raises(
        ParameterError, match=r"^F and H must be scalars or square matrices of the same size$"
    ):
        stability_condition(F, H)


@pytest.mark.parametrize("F, H", [(0.25, 50.0), (50.0, 0.25)])
def test_cascade_figures_are_points_of_its_time_grid(F, H):
    # e(t) = (exp(-H t) - exp(-F t)) / (F - H) sampled on 20001 points over 10 max(1/F, 1/H): the peak
    # time is one of the two grid points about t* = ln(H / F) / (H - F); the settling time is the last grid
    # point where |e| > 2 % of the peak
    c = analyse_gains(F, H)["cascade"]
    step = 10.0 * max(1 / F, 1 / H) / 20000

    def e(t):
        return (np.exp(-H * t) - np.exp(-F * t)) / (F - H)

    t_star = np.log(H / F) / (H - F)
    k = c["peak_time"] / step
    assert k == pytest.approx(round(k), abs=1e-6) and abs(c["peak_time"] - t_star) <= step
    k = c["settling_time"] / step
    assert k == pytest.approx(round(k), abs=1e-6)
    assert e(c["settling_time"]) > 0.02 * c["peak"] >= e(c["settling_time"] + step)
