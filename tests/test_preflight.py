"""Pre-run checks: the trajectory size estimate bounds the real file, and refusals come first."""

import os

import pytest

from physherd.errors import ConfigError
from physherd.preflight import check_disk, check_run, run_memory
from physherd.runner import run_to_folder
from physherd.scenario import Scenario


@pytest.mark.parametrize(
    "m, n, duration, every, float32",
    [
        (20, 4, 20.0, 1, False),
        (120, 6, 8.0, 1, False),
        (60, 3, 20.0, 5, True),
        (1, 1, 4.0, 1, False),
    ],
)
def test_trajectory_estimate_bounds_the_file(tmp_path, m, n, duration, every, float32):
    s = Scenario(duration=duration, backend="kinematic").replace({"herd.count": m, "herders.count": n})
    run_to_folder(s, tmp_path, record_every=every, float32=float32)
    actual = os.path.getsize(tmp_path / "trajectory.npz")
    _, estimate = run_memory(s, True, every, float32)
    assert actual <= estimate <= 1.5 * actual


def test_refusals_happen_before_the_folder_is_touched(tmp_path):
    s = Scenario(duration=0.4, backend="kinematic")
    with pytest.raises(ConfigError, match="record_every"):
        run_to_folder(s, tmp_path / "new", record_every=0)
    assert not (tmp_path / "new").exists()
    check_run(s)  # a small run passes
    check_disk(tmp_path, s)
    check_disk(tmp_path, s.replace({"herd.count": 10**6, "duration": 400.0}), trajectory=False)
