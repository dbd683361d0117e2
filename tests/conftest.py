import numpy as np
import pytest

from physherd.evaders import build_herd
from physherd.scenario import HerdSpec, Scenario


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


@pytest.fixture(scope="module")
def packed_run(tmp_path_factory):
    """A saved 60 s kinematic run whose herd packs within a few metres while the herders stay about 20 m away."""
    from physherd.render import load_run
    from physherd.runner import run_to_folder

    out = tmp_path_factory.mktemp("packed")
    s = Scenario().replace({"herd.count": 50, "herders.count": 4, "duration": 60.0, "backend": "kinematic"})
    run_to_folder(s, out, record_every=5)
    return load_run(out)


@pytest.fixture
def kmeans_calls(monkeypatch):
    """A KMeans registered as ``"probe"`` for the test: Lloyd's, recording (points, k, n_init) per call."""
    from controllers.kmeans import KMEANS, lloyd_kmeans

    calls = []

    def probe(pts, k, n_init, seed):
        calls.append((len(pts), k, n_init))
        return lloyd_kmeans(pts, k, n_init, seed)

    monkeypatch.setitem(KMEANS._entries, "probe", probe)
    return calls
