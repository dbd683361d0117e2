"""physherd bench: output structure and that its loop is Simulation.run's (never its times)."""

import json

import numpy as np
import pytest

from physherd.bench import STAGES, TimedHerd, _Loop, bench
from physherd.cli import main
from physherd.recorder import Recorder
from physherd.scenario import HerderSpec, HerdSpec, Scenario
from physherd.simulation import Simulation

RESULT_KEYS = {
    "backend",
    "evaders",
    "herders",
    "model",
    "controller",
    "kmeans",
    "steps",
    "warmup",
    "median_step_ms",
    "mean_step_ms",
    "median_step_cpu_ms",
    "p10_step_ms",
    "p90_step_ms",
    "stages_ms",
    "stage_share",
    "steps_per_second",
    "realtime_factor",
    "peak_traced_bytes",
    "max_rss_bytes",
}


def small(m=30, n=3, **kw):
    return Scenario(duration=2.0, herd=HerdSpec(model="mix", count=m), herders=HerderSpec(count=n), **kw)


def test_bench_json_structure(capsys):
    code = main(
        [
            "bench",
            "--backend",
            "kinematic",
            "--evaders",
            "12,20",
            "--herders",
            "3",
            "--steps",
            "4",
            "--warmup",
            "2",
            "--json",
        ]
    )
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert {"machine", "backend", "steps", "warmup", "threads", "memory", "results"} <= set(out)
    assert out["threads"] == 1 and out["backend"] == "kinematic"
    assert {"cpus", "load_before", "load_after", "python", "numpy"} <= set(out["machine"])
    assert [(r["evaders"], r["herders"]) for r in out["results"]] == [(12, 3), (20, 3)]
    for r in out["results"]:
        assert RESULT_KEYS <= set(r)
        ran = set(STAGES) - {"regroup"}  # no regrouping in the default scenario
        assert set(r["stages_ms"]) == ran and set(r["stage_share"]) == ran
        assert all(v >= 0 for v in r["stages_ms"].values())
        assert sum(r["stage_share"].values()) == pytest.approx(1.0)
        assert r["steps"] == 4 and r["peak_traced_bytes"] > 0 and r["max_rss_bytes"] > 0


def test_bench_table_lists_every_size(capsys):
    assert main(["bench", "--evaders", "10", "--herders", "2,3", "--steps", "2", "--warmup", "0"]) == 0
    lines = capsys.readouterr().out.splitlines()
    rows = [ln.split() for ln in lines if ln.strip() and ln.split()[0] == "10"]
    assert [r[1] for r in rows] == ["2", "3"] and all(len(r) == 5 + len(STAGES) - 1 + 3 for r in rows)
    assert all(r[-1] == "numpy" for r in rows)  # the repulsion backend that ran


@pytest.mark.parametrize(
    "argv",
    [
        ["--evaders", "0"],
        ["--evaders", "a,b"],
        ["--steps", "0"],
        ["--herders", "-1"],
        ["--record-every", "0"],
        ["--set", "herd.std=-1"],
        ["--batch", "0"],
    ],
)
def test_bench_bad_input_exits_2(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        code = main(["bench", *argv])
        raise SystemExit(code)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "error" in err[0]


def test_bench_loop_reproduces_simulation_run():
    s = small()
    loop = _Loop(s, s.steps + 1, 1, np.float64)
    for _ in range(s.steps):
        loop.step()
    sim = Simulation(s)
    rec = Recorder(s.steps, s.herd.count, s.herders.count, np.zeros(s.herd.count))
    sim.run(recorder=rec)
    ref = rec.arrays()
    got = loop.recorder.arrays()
    for key in ("evaders", "herders", "herder_velocity", "controlled", "centres"):
        np.testing.assert_array_equal(got[key], ref[key][: s.steps], err_msg=key)
    np.testing.assert_array_equal(loop.sim.observation.evaders, ref["evaders"][s.steps])


def test_bench_times_the_scenarios_controller_stages(capsys):
    """Regrouping is part of the loop bench times (the same Simulation.step)."""
    r = bench(small().replace({"controller.regroup_radius": 50.0}), steps=3, warmup=1)
    assert list(r["stages_ms"]) == list(STAGES) and r["stages_ms"]["regroup"] > 0


def test_timed_herd_delegates_and_accumulates():
    sim = Simulation(small())
    sim.reset()
    timed = TimedHerd(sim.herd)
    x, u = sim.world.evaders, sim.world.herders
    np.testing.assert_array_equal(timed.velocity(x, u), sim.herd.velocity(x, u))
    assert timed.size == sim.herd.size and timed.gain is sim.herd.gain
    assert timed.elapsed > 0
    assert timed.take() > 0 and timed.elapsed == 0.0


def test_bench_function_settings():
    r = bench(small(m=15), steps=3, warmup=1, record_every=2, float32=True, memory_steps=2)
    assert r["evaders"] == 15 and r["steps"] == 3 and r["warmup"] == 1
    assert r["p10_step_ms"] <= r["median_step_ms"] <= r["p90_step_ms"]


def test_bench_batch_json_holds_its_rates_and_their_ratios(capsys):
    # physherd bench --batch: the four rates of one case, its ratios and the load, as JSON
    assert main(["bench", "--batch", "2", "--evaders", "5", "--herders", "2", "--steps", "1", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert (r["herds"], r["evaders"], r["herders"]) == (2, 5, 2)
    assert all(r[k] > 0 for k in ("random", "sync", "expert", "loop"))
    assert r["random_vs_sync"] == r["random"] / r["sync"] and r["expert_vs_loop"] == r["expert"] / r["loop"]
    assert {"load_before", "load_after"} <= set(r["machine"])
