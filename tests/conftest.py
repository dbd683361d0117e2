import numpy as np
import pytest

from physherd.evaders import build_herd
from physherd.scenario import HerdSpec


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


def make_herd(model: str, m: int, seed: int = 0, **kw):
    return build_herd(HerdSpec(model=model, count=m, **kw), np.random.default_rng(seed))


def random_state(rng, m, n, scale=15.0):
    """Evaders and herders spread out so that no pair is near-coincident."""
    x = rng.normal(0.0, scale, (m, 2))
    u = rng.normal(0.0, scale * 1.5, (n, 2))
    return x, u
