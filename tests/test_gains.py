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
