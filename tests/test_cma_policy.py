"""examples/cma_policy.py: the ring policy's command by hand, and a whole tiny training run."""

from __future__ import annotations

import json

import numpy as np

from examples.cma_policy import HI, LO, decode, main, ring_velocity


def _obs(herder, centroid, spread=(0.0, 0.0), reference_velocity=(0.0, 0.0)):
    return {
        "herders": np.array([[herder]], dtype=float),
        "centroid": np.array([centroid], dtype=float),
        "spread": np.array([spread], dtype=float),
        "reference_velocity": np.array([reference_velocity], dtype=float),
    }


def test_ring_policy_goes_to_its_bearing_on_the_ring():
    # centroid 10 m east of x*: psi = 0; the herder 5 m north of it has phi = pi/2
    obs = _obs((10.0, 5.0), (10.0, 0.0))
    theta = np.array([[1.0, 2.0, 0.0, 1.0, 0.0, 0.0]])  # a = 1: keep the bearing; R = 2 m; k = 1/s
    assert np.allclose(ring_velocity(obs, theta, 4.0)[0, 0], [0.0, -3.0])  # to (10, 2)
    theta[0, 0] = 0.0  # a = 0: every herder behind the herd, at (12, 0); (2, -5) clipped at 4
    assert np.allclose(ring_velocity(obs, theta, 4.0)[0, 0], [2.0, -4.0])


def test_ring_shift_spread_and_feedforward():
    # spread (3, 1) m^2: s = 2 m; R = 1 + 0.5 s = 2 m; the ring's centre 3 m beyond c, at (13, 0)
    obs = _obs((13.0, 5.0), (10.0, 0.0), spread=(3.0, 1.0), reference_velocity=(0.5, 0.0))
    theta = np.array([[1.0, 1.0, 0.5, 1.0, 3.0, 2.0]])
    assert np.allclose(ring_velocity(obs, theta, 10.0)[0, 0], [1.0, -3.0])  # (0, -3) + 2 * (0.5, 0)


def test_decode_maps_onto_the_bounds():
    assert np.allclose(decode(np.zeros((1, 6)))[0], (LO + HI) / 2)
    assert np.all(decode(np.full((1, 6), 50.0)) <= HI) and np.all(decode(np.full((1, 6), -50.0)) >= LO)


def test_a_tiny_training_run_is_reproducible(tmp_path, capsys):
    args = ["--generations", "2", "--popsize", "2", "--train", "1", "--test", "1", "--duration", "1"]
    main([*args, "--curve", str(tmp_path / "a.png")])
    first = capsys.readouterr().out
    main([*args, "--curve", str(tmp_path / "b.png")])
    assert capsys.readouterr().out.splitlines()[-2:] == first.splitlines()[-2:]  # the held-out rows
    a, b = (json.loads((tmp_path / f"{n}.json").read_text()) for n in "ab")
    assert a["theta"] == b["theta"] and [c["best"] for c in a["curve"]] == [c["best"] for c in b["curve"]]
    assert (tmp_path / "a.png").stat().st_size > 5_000
