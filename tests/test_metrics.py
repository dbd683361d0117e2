"""Eq. 14 metrics and Definition 1's colours."""

import numpy as np
import pytest

from physherd.metrics import MetricsAccumulator, classify
from physherd.paper import TABLE2
from physherd.scenario import MetricsSpec


def test_cutoffs_reproduce_every_colour_of_table2():
    cells = [(v, model) for model, t in TABLE2.items() for v in t.values()]
    assert len(cells) == 60
    for (mu, sigma, colour), _ in cells:
        assert classify(mu, sigma) == colour


def test_metrics_on_a_synthetic_trajectory():
    acc = MetricsAccumulator(MetricsSpec(escape_radius=5.0), (1.0, 2.0))
    ref = np.array([1.0, -1.0])
    base = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 4.0], [2.0, 4.0]])  # spread (1, 4)
    v = np.zeros((4, 2))
    for k, t in enumerate([0.0, 1.0, 1.5, 2.0, 3.0]):
        shift = np.array([k, 0.0])
        acc.update(t, base + shift + ref, ref, v, np.array([[0.0, 3.0]]))
    r = acc.result()
    # centroid offset from x* is (1, 2) + (k, 0) for k = 1, 2, 3 in the window
    assert r["window_samples"] == 3
    assert r["L_mu"] == pytest.approx(np.hypot(3.0, 2.0))
    assert r["L_sigma"] == pytest.approx(np.hypot(1.0, 4.0))
    assert r["L_mu_paper"] == pytest.approx(r["L_mu"] / 10)
    assert r["L_sigma_paper"] == pytest.approx(r["L_sigma"] / 100)
    assert r["max_herder_speed"] == 3.0 and r["escaped"] == 0


def test_escape_count_uses_final_state():
    acc = MetricsAccumulator(MetricsSpec(escape_radius=10.0), (0.0, 1.0))
    x = np.zeros((10, 2))
    x[0] = [100.0, 0.0]
    acc.update(1.0, x, np.zeros(2), np.zeros((10, 2)), np.zeros((1, 2)))
    assert acc.result()["escaped"] == 1
