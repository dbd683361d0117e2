"""A kinematic world that starts from given positions (degenerate herds for the tests)."""

import numpy as np

from physherd.worlds.kinematic import KinematicWorld


class PlacedWorld(KinematicWorld):
    """KinematicWorld whose reset puts evaders and herders at fixed positions.

    Parameters
    ----------
    scenario : Scenario
        The run (its counts must match the positions).
    evaders : array_like, shape (m, 2)
    herders : array_like, shape (n, 2)
    """

    def __init__(self, scenario, evaders, herders):
        super().__init__(scenario)
        self.start = (np.array(evaders, dtype=float), np.array(herders, dtype=float))

    def reset(self, evaders, herders, herd, rng):
        super().reset(self.start[0], self.start[1], herd, rng)
