"""Streaming trajectories to disk: the same trajectory.npz, no [K, m, 2] array in memory."""

import numpy as np
import pytest

from physherd.cli import main
from physherd.runner import run_to_folder
from physherd.scenario import HerderSpec, HerdSpec, Scenario
from physherd.streaming import StreamingRecorder


def small(duration=3.0):
    return Scenario(
        duration=duration, seed=2, herd=HerdSpec(model="mix", count=25), herders=HerderSpec(count=3)
    )


@pytest.mark.parametrize("record_every,float32", [(1, False), (4, True)])
def test_streamed_npz_equals_in_memory(tmp_path, record_every, float32):
    a = run_to_folder(small(), tmp_path / "mem", record_every=record_every, float32=float32)
    b = run_to_folder(small(), tmp_path / "str", record_every=record_every, float32=float32, stream=True)
    assert a.metrics["L_mu"] == b.metrics["L_mu"]
    with (
        np.load(tmp_path / "mem" / "trajectory.npz") as za,
        np.load(tmp_path / "str" / "trajectory.npz") as zb,
    ):
        assert za.files == zb.files
        for key in za.files:
            assert za[key].dtype == zb[key].dtype and za[key].shape == zb[key].shape, key
            np.testing.assert_array_equal(za[key], zb[key], err_msg=key)
    assert sorted(p.name for p in (tmp_path / "str").iterdir()) == [
        "metrics.json",
        "trajectory.npz",
    ]


def test_streaming_recorder_keeps_no_evader_array(tmp_path):
    rec = StreamingRecorder(tmp_path / "trajectory.npz", 100, 5000, 4, np.zeros(5000))
    assert rec.evaders.nbytes == 0
    assert not any(tmp_path.iterdir())  # the spool has no name: a killed run leaves nothing
    rec.close()
    rec.close()
    assert not any(tmp_path.iterdir())


def test_stopped_run_streams_what_it_has(tmp_path):
    def stopper():
        calls = {"n": 0}

        def stop():
            calls["n"] += 1
            return calls["n"] > 10

        return stop

    a = run_to_folder(small(), tmp_path / "mem", should_stop=stopper())
    b = run_to_folder(small(), tmp_path / "str", stream=True, should_stop=stopper())
    assert not a.complete and not b.complete
    with (
        np.load(tmp_path / "mem" / "trajectory.npz") as za,
        np.load(tmp_path / "str" / "trajectory.npz") as zb,
    ):
        assert 0 < len(zb["t"]) < small().steps and not bool(zb["complete"])
        for key in za.files:
            np.testing.assert_array_equal(za[key], zb[key], err_msg=key)


def test_cli_stream_flag(tmp_path):
    out = tmp_path / "r"
    assert (
        main(
            [
                "run",
                "--evaders",
                "15",
                "--herders",
                "3",
                "--duration",
                "1",
                "--stream",
                "--quiet",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    with np.load(out / "trajectory.npz") as z:
        assert z["evaders"].shape == (26, 15, 2)


def test_streamed_evaders_entry_is_byte_identical(tmp_path):
    import zipfile

    run_to_folder(small(1.0), tmp_path / "mem")
    run_to_folder(small(1.0), tmp_path / "str", stream=True)
    with (
        zipfile.ZipFile(tmp_path / "mem" / "trajectory.npz") as a,
        zipfile.ZipFile(tmp_path / "str" / "trajectory.npz") as b,
    ):
        assert a.read("evaders.npy") == b.read("evaders.npy")
