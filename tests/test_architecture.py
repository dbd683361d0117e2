"""The architecture's promises: one-way imports, one run loop, the library keeps its own rules."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import physherd
from controllers import CONTROLLERS, Command, Controller
from controllers.herding import HerdingController
from physherd import ConfigError, Scenario, Simulation
from physherd.recorder import Recorder
from physherd.registry import EVADER_MODELS, ROBOTS, WORLDS, section_parameters


def test_controllers_imports_nothing_from_physherd():
    code = (
        "import sys, controllers, controllers.gains, controllers.interface; "
        "print(sorted(m for m in sys.modules if m.startswith('physherd')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_public_api():
    for name in (
        "Scenario",
        "Simulation",
        "run_scenario",
        "run_to_folder",
        "load_run",
        "ConfigError",
        "load_scenario",
    ):
        assert name in physherd.__all__ and hasattr(physherd, name)


def test_one_registry_per_kind_holds_the_built_ins():
    assert set(EVADER_MODELS.names()) >= {"inverse", "exponential"}
    assert set(WORLDS.names()) >= {"physics", "kinematic"}
    assert set(ROBOTS.names()) >= {"holonomic", "unicycle"}
    assert "implicit" in CONTROLLERS and isinstance(HerdingController(), Controller)
    # the scenario's keys come from the components' declarations
    assert section_parameters("herd")["inverse_theta"][1].unit == "m^3/s"
    assert section_parameters("controller")["F"][0] == "implicit"
    assert section_parameters("robot")["omega_max"][0] == "unicycle"


def _short(**overrides):
    s = Scenario(duration=2.0, backend="kinematic").replace(
        {"herd.count": 25, "herders.count": 3, "herd.model": "mix", **overrides}
    )
    return s


def test_run_is_step_repeated_bit_for_bit():
    s = _short()
    rec = Recorder(s.steps, s.herd.count, s.herders.count, np.zeros(s.herd.count))
    ran = Simulation(s).run(recorder=rec)
    sim = Simulation(s)
    obs = [sim.reset()]
    while not sim.done:
        obs.append(sim.step())
    assert sim.step_count == s.steps
    np.testing.assert_array_equal(np.array([o.evaders for o in obs]), rec.arrays()["evaders"])
    stepped = sim.metrics()
    for key in ("L_mu", "L_sigma", "escaped", "success", "steps", "complete"):
        assert stepped[key] == ran.metrics[key], key


def test_step_takes_a_command_and_the_loop_ends():
    s = _short()
    a, b = Simulation(s), Simulation(s)
    a.reset()
    b.reset()
    for _ in range(5):
        cmd = b.act()  # the controller's command, passed in explicitly
        np.testing.assert_array_equal(a.step().evaders, b.step(cmd).evaders)
    b.step(Command(velocity=np.zeros((3, 2))))
    while not b.done:
        b.step()
    with pytest.raises(ConfigError, match="call reset"):
        b.step()


def test_a_controller_instance_can_be_given():
    class Still:
        """Herders that stand still."""

        def reset(self, scenario, rng, model):
            self.n = scenario.herders.count

        def act(self, observation):
            return Command(velocity=np.zeros((self.n, 2)))

    sim = Simulation(_short(), controller=Still())
    start = sim.reset().herders
    while not sim.done:
        sim.step()
    np.testing.assert_array_equal(sim.observation.herders, start)
    assert sim.metrics()["complete"]


def test_the_gain_condition_is_checked_by_the_library():
    with pytest.raises(ConfigError, match="stability condition"):
        Simulation(Scenario().replace({"controller.H": 1.0}))


def test_reset_sets_no_process_wide_thread_limit():
    code = (
        "from threadpoolctl import threadpool_info; "
        "from physherd import Scenario, Simulation; "
        "before = [p['num_threads'] for p in threadpool_info()]; "
        "Simulation(Scenario(duration=0.4, backend='kinematic')).reset(); "
        "print(before == [p['num_threads'] for p in threadpool_info()])"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "True"
