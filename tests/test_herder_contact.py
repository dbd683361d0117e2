"""docs/scripts/herder_contact.py's figures on a trajectory small enough to count by hand."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "docs" / "scripts" / "herder_contact.py"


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
