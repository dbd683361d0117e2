"""A run with no instant in its metrics window has an undefined class, and the table says so.

Definition 1 colours a run by L_mu and L_sigma averaged over the window; a run
interrupted before the window opens has neither, so its class is undefined:
``null`` in metrics.json, "undefined" in the summary, left out of the table.
"""

import json

from physherd.cli import main
from physherd.commands.run import summary
from physherd.metrics import classify
from physherd.runner import run_to_folder
from physherd.scenario import Scenario


def _stop_after(periods):
    calls = {"n": 0}

    def should_stop():
        calls["n"] += 1
        return "SIGINT" if calls["n"] > periods else False

    return should_stop


def test_classify_of_undefined_metrics_is_undefined():
    assert classify(float("nan"), 0.1) is None and classify(0.1, float("nan")) is None
    assert classify(float("inf"), 0.1) == "red" and classify(0.1, float("inf")) == "yellow"
    assert classify(0.1, 0.1) == "green"


def test_run_interrupted_before_its_window_and_the_table_warning(tmp_path, capsys):
    s = Scenario().replace({"backend": "kinematic", "duration": 40.0, "herd.count": 20})
    early = run_to_folder(s, tmp_path / "sweep" / "early", should_stop=_stop_after(25))
    assert not early.complete and early.metrics["window_samples"] == 0
    saved = json.loads((tmp_path / "sweep" / "early" / "metrics.json").read_text())
    assert saved["success"] is None and saved["L_mu"] is None and saved["L_sigma_paper"] is None
    text = summary(early.metrics, s, tmp_path / "sweep" / "early")
    assert "class   = undefined" in text and "L_mu    = undefined" in text
    # a window that holds no instant (16.02-16.032 s between samples 0.04 s apart)
    odd = run_to_folder(s.replace({"metrics.window": [0.4005, 0.4008]}), tmp_path / "odd")
    assert odd.complete and odd.metrics["success"] is None
    # the table: the 40 s run is shown and warned about, the early one left out
    done = run_to_folder(s, tmp_path / "sweep" / "whole")
    assert done.complete and done.metrics["success"] in ("green", "yellow", "red")
    capsys.readouterr()
    assert main(["table", str(tmp_path / "sweep")]) == 0
    out, err = capsys.readouterr()
    assert "inverse" in out.lower()
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    warning = lines[0]
    assert warning.startswith("physherd table: warning: 1 metrics.json left out (first: ")
    assert "early/metrics.json: an incomplete run" in warning
    assert "1 of 1 runs do not last the paper's 400 s (1 of 40 s)" in warning
    assert "1 runs end before the reference's switch to its moving phase" in warning
    assert "not comparable with the paper's values" in warning
