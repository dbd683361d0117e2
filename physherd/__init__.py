"""physherd: multi-robot implicit control of massive herds.

Implements Sebastián, Montijano and Sagüés, "Multi-robot Implicit Control of
Massive Herds" (ROBOT 2022): Implicit Control plus the dynamic assignment of
Algorithm 1, against a physically simulated herd on pymunk (the default
backend) or the paper's exact kinematic world.  Everything is in SI units.

>>> from physherd import Scenario, Simulation
>>> result = Simulation(Scenario(duration=4.0)).run()
>>> sorted(result.metrics)[:2]
['L_mu', 'L_mu_paper']
"""

from typing import Any

from .errors import ConfigError, NonFiniteStateError, PhysherdError
from .scenario import Scenario, load_scenario

__version__ = "0.1.0"

__all__ = ["Scenario", "load_scenario", "Simulation", "RunResult", "ConfigError",
           "NonFiniteStateError", "PhysherdError", "__version__"]


def __getattr__(name: str) -> Any:
    # Simulation pulls in the controllers package, which itself imports
    # physherd's evader models: load it on first use so that either package
    # can be imported first.
    if name in ("Simulation", "RunResult"):
        from . import simulation

        return getattr(simulation, name)
    raise AttributeError(f"module 'physherd' has no attribute {name!r}")
