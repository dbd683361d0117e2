"""Scripts of docs/scripts: herder_contact.py's figures on a trajectory small enough to count by
hand, and vmas_compare.py's one line where VMAS is not installed."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

SCRIPTS = Path(__file__).resolve().parents[1] / "docs" / "scripts"
SCRIPT = SCRIPTS / "herder_contact.py"


@pytest.fixture(scope="module")
def herder_contact():
    spec = importlib.util.spec_from_file_location("herder_contact", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.herder_contact


def test_pushing_share_counts_targets_and_changes(tmp_path, herder_contact):
    # two herders, three targets, instants t = 0, 1, 2 (the last one past SECONDS = 1.5)
    t = np.array([0.0, 1.0, 2.0])
    herders = np.array([[[0.0, 0.0], [10.0, 0.0]], [[3.0, 4.0], [10.0, 0.0]], [[9.0, 9.0], [9.0, 9.0]]])
    evaders = np.array(
        [
            [[1.0, 0.0], [10.0, 2.0], [20.0, 0.0]],  # herder 0 is 1 m from target 0, herder 1 2 m from 1
            [[3.0, 4.0], [10.0, 3.0], [0.0, 0.0]],  # herder 0 on target 0, herder 1 3 m from target 1
            [[9.0, 9.0], [9.0, 9.0], [9.0, 9.0]],
        ]
    )
    controlled = np.array([[0, 1], [0, 1], [2, 2]], dtype=np.int32)
    np.savez(
        tmp_path / "trajectory.npz",
        t=t,
        herders=herders,
        evaders=evaders,
        controlled=controlled,
        reference=np.zeros((3, 2)),
    )
    f = herder_contact(tmp_path, 1.5)
    assert f["pushing_share"] == 3 / 4  # (0,0), (0,1), (1,0) within 2.5 m; (1,1) at 3 m
    assert f["targets_pushed"] == (2 + 1) / 2  # t=0: targets 0 and 1; t=1: target 0 only
    assert f["switches_per_second"] == 0.0
    assert f["path_per_herder"] == (5.0 + 0.0) / 2  # herder 0 moves (0,0) -> (3,4)
    assert f["chi_end"] == 2 / 3  # at t = 1: targets 0 (5 m) and 2 (0 m) within 5 m of x* = 0
    assert f["still_share"] == 1 / 2  # of the two (herder, interval) pairs, herder 1 stays at (10, 0)
    assert f["outside_share"] == 0.0


def test_figures_without_one_target_per_herder_and_outside_the_square(tmp_path, herder_contact):
    # one herder at 30 m (outside the 50 m square) then at 0 m; two acted-on evaders per herder
    np.savez(
        tmp_path / "trajectory.npz",
        t=np.array([0.0, 2.0]),
        herders=np.array([[[30.0, 0.0]], [[0.0, 0.0]]]),
        evaders=np.array([[[1.0, 0.0]], [[1.0, 0.0]]]),
        controlled=np.array([[0, 0], [0, 0]], dtype=np.int32),
        reference=np.zeros((2, 2)),
    )
    f = herder_contact(tmp_path, 5.0)
    assert np.isnan(f["pushing_share"]) and np.isnan(f["switches_per_second"])
    assert f["outside_share"] == 1 / 2 and f["still_share"] == 0.0  # 15 m/s between the instants
    assert f["targets_pushed"] == 1 / 2 and f["path_per_herder"] == 30.0


def test_vmas_compare_says_in_one_line_that_vmas_is_missing():
    # whether or not VMAS is installed here, the script runs in a process where it cannot be imported
    block = "import runpy, sys; sys.modules['vmas'] = None; sys.argv = sys.argv[1:]; runpy.run_path(sys.argv[0], run_name='__main__')"
    r = subprocess.run(
        [sys.executable, "-c", block, str(SCRIPTS / "vmas_compare.py"), "--envs", "2"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and r.stdout == ""
    assert len(r.stderr.strip().splitlines()) == 1 and "VMAS is not installed" in r.stderr


def test_held_spread_fits_a_power_law_of_the_held_runs(tmp_path):
    """capacity_paper_herds.py's held-herd fit on runs with L_sigma = 1e-3 M^1.5 exactly."""
    spec = importlib.util.spec_from_file_location("capacity_paper_herds", SCRIPTS / "capacity_paper_herds.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)

    def run(m, sigma, escaped=0, mu=0.01):
        return {
            "scenario": {"herd": {"count": m}},
            "L_sigma_paper": sigma,
            "L_mu_paper": mu,
            "escaped": escaped,
        }

    class Search:  # the one attribute held_spread reads
        cells = {(m, 3): [run(m, 1e-3 * m**1.5), run(m, 1e-3 * m**1.5)] for m in (50, 100, 400)}

    # not held (an escape, or off the reference), or below M = 50: left out of the fit
    Search.cells[(100, 4)] = [run(100, 50.0, escaped=1), run(100, 50.0, mu=0.7), run(10, 5.0)]
    out = module.held_spread({"a": Search()}, tmp_path / "spread.png")
    assert out["q"] == pytest.approx(1.5) and out["k"] == pytest.approx(1e-3)
    assert out["cutoff_evaders"] == pytest.approx(1e3 ** (1 / 1.5))  # 1e-3 M^1.5 = 1 at M = 100
    assert out["held_runs_by_evaders"][10] == [5.0, 5.0, 1]
    assert (tmp_path / "spread.png").stat().st_size > 0
