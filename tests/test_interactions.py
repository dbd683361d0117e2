"""Backends of the evader-evader repulsion (herd.interactions): accuracy, dispatch, errors.

The reference is the exact numpy pair sum; it is checked here against a
direct double loop in Python on a small herd, so that every backend is
compared with the formula and not only with other code of the project.
"""

import json

import numpy as np
import pytest

from physherd.cli import main
from physherd.errors import ConfigError
from physherd.evaders import build_herd
from physherd.evaders import interaction as ia
from physherd.scenario import HerdSpec, Scenario

pytest.importorskip("numba")
pytest.importorskip("pyfmmlib")

FAST = ("compiled", "fmm")

#: The documented accuracy of each fast backend against the exact numpy sum, relative in the
#: max norm (README, docs/performance.md): compiled 1e-14, FMM 1e-8.
TOL = {"compiled": 1e-14, "fmm": 1e-8}

#: The FMM's documented worst error of one evader's sum relative to that evader's own sum.
FMM_PER_EVADER = 3e-8


def _direct(x, gain, eps):
    """g_j sum_{k != j} (x_j - x_k) / max(|x_j - x_k|^2, eps^2), pair by pair."""
    out = np.zeros_like(x)
    for j in range(len(x)):
        for k in range(len(x)):
            d = x[j] - x[k]
            out[j] += d / max(float(d @ d), eps * eps)
    return out * gain[:, None]


def _herd(m, seed):
    rng = np.random.default_rng(seed)
    return rng.normal(0.0, 10.0 * np.sqrt(m / 50.0), (m, 2)), rng.uniform(0.01, 0.04, m)


def _rel(a, b):
    return np.abs(a - b).max() / np.abs(b).max()


def test_numpy_sum_is_the_formula():
    x, g = _herd(37, 1)
    x[5] = x[6]  # coincident pair: contributes nothing
    x[7] = x[8] + [4e-4, 0.0]  # closer than min_distance: clamped
    np.testing.assert_allclose(
        ia.interaction_velocity(x, g, 1e-3), _direct(x, g, 1e-3), rtol=1e-13, atol=1e-15
    )


@pytest.mark.parametrize("backend", FAST)
@pytest.mark.parametrize("m", [1000, 10000])
def test_backend_matches_exact_sum_to_its_documented_accuracy(backend, m):
    x, g = _herd(m, m)
    exact = ia.interaction_velocity(x, g, 1e-3)
    got = ia.repulsion_velocity(x, g, 1e-3, None, backend)
    assert _rel(got, exact) <= TOL[backend]
    if backend == "fmm":  # per evader, relative to its own sum: a looser, separately stated bound
        err = np.linalg.norm(got - exact, axis=1) / np.linalg.norm(exact, axis=1)
        assert err.max() <= FMM_PER_EVADER


@pytest.mark.parametrize("backend", FAST)
def test_backend_targets_clamp_and_coincident_points(backend):
    x, g = _herd(203, 3)
    x[10] = x[11]
    x[12] = x[13] + [0.0, 5e-4]
    exact = _direct(x, g, 1e-3)
    got = ia.repulsion_velocity(x, g, 1e-3, None, backend)
    assert np.isfinite(got).all()
    assert _rel(got, exact) <= TOL[backend]
    idx = np.array([12, 0, 11, 202])
    assert _rel(ia.repulsion_velocity(x, g, 1e-3, idx, backend), exact[idx]) <= TOL[backend]


@pytest.mark.parametrize("backend", FAST)
def test_backend_is_deterministic(backend):
    x, g = _herd(1501, 4)
    a = ia.repulsion_velocity(x, g, 1e-3, None, backend)
    b = ia.repulsion_velocity(x.copy(), g.copy(), 1e-3, None, backend)
    assert np.array_equal(a, b)


@pytest.mark.parametrize("backend", FAST)
def test_tiny_herds(backend):
    for m in (1, 2, 3, 5):
        x, g = _herd(m, m)
        np.testing.assert_allclose(
            ia.repulsion_velocity(x, g, 1e-3, None, backend),
            _direct(x, g, 1e-3),
            rtol=TOL[backend],
            atol=1e-15,
        )


def test_auto_is_numpy_up_to_the_threshold_then_fast():
    assert ia.resolve_interactions("auto", 300) == "numpy"
    assert ia.resolve_interactions("auto", ia.AUTO_NUMPY_MAX) == "numpy"
    assert ia.resolve_interactions("auto", ia.AUTO_NUMPY_MAX + 1) == "compiled"
    assert ia.resolve_interactions("auto", ia.AUTO_FMM_MIN) == "fmm"
    assert ia.resolve_interactions("numpy", 10**6) == "numpy"


def test_missing_package_one_line_error_and_auto_fallback(monkeypatch):
    monkeypatch.setattr(ia, "_installed", lambda package: False)
    for name, package in (("compiled", "numba"), ("fmm", "pyfmmlib")):
        with pytest.raises(ConfigError, match=f"needs {package}: pip install") as err:
            ia.resolve_interactions(name, 50)
        assert "\n" not in str(err.value)
    assert ia.resolve_interactions("auto", 50000) == "numpy"
    monkeypatch.setattr(ia, "_installed", lambda package: package == "pyfmmlib")
    assert ia.resolve_interactions("auto", 5000) == "fmm"


@pytest.mark.parametrize(
    "missing, value, needle",
    [(True, "fmm", "needs pyfmmlib"), (False, "gpu", "herd.interactions")],
    ids=["missing-package", "unknown-backend"],
)
def test_cli_bad_backend_exits_2_before_writing(missing, value, needle, monkeypatch, tmp_path, capsys):
    if missing:
        monkeypatch.setattr(ia, "_installed", lambda package: False)
    code = main(
        [
            "run",
            "--evaders",
            "5",
            "--duration",
            "0.4",
            "--out",
            str(tmp_path / "r"),
            "--set",
            f"herd.interactions={value}",
        ]
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and needle in err[0]
    assert not (tmp_path / "r").exists()


def test_herd_spec_validates_the_backend():
    assert HerdSpec().interactions == "auto"
    with pytest.raises(ConfigError, match="herd.interactions"):
        HerdSpec(interactions="gpu")


def test_auto_herd_of_300_is_bit_for_bit_numpy():
    herd = build_herd(HerdSpec(count=300, model="mix", spread=0.2), np.random.default_rng(0))
    assert herd.interactions == "numpy"
    x, _ = _herd(300, 9)
    assert np.array_equal(herd.interaction(x), ia.interaction_velocity(x, herd.gain, 1e-3))


def test_metrics_record_the_backend_that_ran(tmp_path, capsys):
    for backend, expect in (("auto", "numpy"), ("compiled", "compiled")):
        out = tmp_path / backend
        code = main(
            [
                "run",
                "--evaders",
                "12",
                "--herders",
                "3",
                "--backend",
                "kinematic",
                "--duration",
                "0.4",
                "--no-trajectory",
                "--quiet",
                "--out",
                str(out),
                "--set",
                f"herd.interactions={backend}",
            ]
        )
        assert code == 0
        metrics = json.loads((out / "metrics.json").read_text())
        assert metrics["interactions"] == expect
        assert metrics["scenario"]["herd"]["interactions"] == backend


def test_scenario_round_trip_keeps_the_backend():
    s = Scenario.from_dict({"herd": {"interactions": "fmm"}})
    assert Scenario.from_dict(s.to_dict()).herd.interactions == "fmm"


@pytest.mark.parametrize("m", [2, 7, 9, 150, 301, 1000])
def test_pair_kernel_is_the_numpy_sum_bit_for_bit(m):
    """The compiled kernel of the "numpy" backend: the same bytes (signed zeros too) as numpy's sum,
    and numpy's sum is the formula (test_numpy_sum_is_the_formula)."""
    from physherd.evaders.pairsum_kernel import pair_sums

    x, g = _herd(m, m)
    x[0] = x[1]  # coincident pair
    g[1] = -g[1]  # a negative gain
    if m > 3:
        x[2] = x[3] + [4e-4, 0.0]  # clamped pair
    want = ia.interaction_velocity(x, g, 1e-3)
    if m == 2:  # both sums are +0: the negative gain makes evader 1's -0
        assert np.signbit(want[1]).all() and not np.signbit(want[0]).any()
    got = ia.repulsion_velocity(x, g, 1e-3, kernel=True)
    assert got.tobytes() == want.tobytes() == pair_sums(x, g, 1e-3).tobytes()
    if m <= 9:
        np.testing.assert_allclose(got, _direct(x, g, 1e-3), rtol=1e-13, atol=1e-15)


def test_pair_kernel_only_where_it_pays():
    from physherd.evaders.interaction import kernel_pays
    from physherd.evaders.pairsum import SYMMETRIC_MAX

    assert kernel_pays(300, 10_000) and kernel_pays(200, 10_000) and kernel_pays(1000, 500)
    assert not kernel_pays(50, 10_000)  # the README's run: numba is never imported
    assert not kernel_pays(150, 10_000)  # would save about what loading the kernel costs
    assert not kernel_pays(300, 1_000)  # a 40 s run
    assert not kernel_pays(SYMMETRIC_MAX + 1, 10**9)  # beyond the one-table size
    long = Scenario().replace({"herd.count": 300, "backend": "kinematic"})  # 400 s
    from physherd.simulation import initial_state

    assert initial_state(long, np.random.default_rng(0))[2].pair_kernel
    short = long.replace({"duration": 40.0})
    assert not initial_state(short, np.random.default_rng(0))[2].pair_kernel


@pytest.mark.parametrize("backend", ["kinematic", "physics"])
def test_a_run_with_the_pair_kernel_is_the_run_without(backend, monkeypatch, tmp_path):
    """Whole runs, every recorded array byte for byte and every metric, kernel forced on and off."""
    from physherd.evaders import interaction
    from physherd.runner import run_to_folder

    s = Scenario().replace(
        {"herd.count": 160, "herd.model": "mix", "herders.count": 4, "backend": backend, "duration": 3.0}
    )
    from physherd.evaders import pairsum_kernel

    calls = []
    compiled = pairsum_kernel.pair_sums
    monkeypatch.setattr(pairsum_kernel, "pair_sums", lambda *a: calls.append(1) or compiled(*a))
    runs = []
    for visits, name in ((0.0, "on"), (float("inf"), "off")):
        monkeypatch.setattr(interaction, "KERNEL_PAIR_VISITS", visits)
        calls.clear()
        run_to_folder(s, tmp_path / name)
        assert len(calls) == (s.steps if name == "on" else 0)
        data = np.load(tmp_path / name / "trajectory.npz")
        metrics = json.loads((tmp_path / name / "metrics.json").read_text())
        metrics.pop("wall_seconds")
        runs.append(({k: data[k].tobytes() for k in data.files}, metrics))
    assert runs[0] == runs[1]
