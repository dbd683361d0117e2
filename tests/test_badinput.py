"""Every bad input gets one clear line and exit code 2 (CLI) or ConfigError (API).

The cases live in physherd.tools.badinput; docs/reliability.md is generated from
them and checked here to be current.
"""

from pathlib import Path

import pytest

from physherd.tools.badinput import CASES, FAULTS, run_case
from physherd.tools.reliability_table import COMMAND, collect, row

DOC = Path(__file__).resolve().parents[1] / "docs" / "reliability.md"


def test_catalogue_is_big_and_covers_every_kind():
    kinds = {c.kind for c in CASES}
    assert kinds == {"CLI flag", "scenario file", "Python API", "file system"}
    assert len(CASES) >= 30
    assert {c.fault for c in CASES if c.fault} == set(FAULTS)


@pytest.mark.parametrize("case", CASES, ids=[f"{i}-{c.call[:40]}" for i, c in enumerate(CASES, 1)])
def test_bad_input_gets_one_clear_line(case, tmp_path):
    outcome, message = run_case(case, tmp_path)
    assert "Traceback" not in message
    if case.api:
        assert outcome == "ConfigError", message
    else:
        assert outcome == case.code, message
    lines = message.strip().splitlines()
    assert len(lines) == 1, message
    assert case.expect in lines[0]


@pytest.mark.parametrize("fault", ["disk full at fsync", "disk full at write"])
def test_failed_write_leaves_no_partial_or_temporary_file(fault, tmp_path):
    case = next(c for c in CASES if c.fault == fault)
    outcome, message = run_case(case, tmp_path)
    assert outcome == 2 and "No space left on device" in message
    left = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert left == [], left  # neither trajectory.npz nor a .tmp file


def test_failed_write_keeps_the_previous_result(tmp_path):
    """A write that fails leaves the folder's earlier file intact (atomic replace)."""
    case = next(c for c in CASES if c.fault == "disk full at fsync")
    out = tmp_path / "out"
    out.mkdir()
    (out / "trajectory.npz").write_bytes(b"previous")
    outcome, _ = run_case(case, tmp_path)
    assert outcome == 2 and (out / "trajectory.npz").read_bytes() == b"previous"


def test_reliability_doc_is_current():
    text = DOC.read_text(encoding="utf-8")
    assert COMMAND in text
    stale = []
    for i, (case, outcome, message) in enumerate(collect(), 1):
        line = row(i, case, outcome, message)
        if case.volatile:
            line = line.split(" | ")[0] + " | "  # machine-specific figures: the row must exist
        if line not in text:
            stale.append(line)
    assert not stale, f"docs/reliability.md is stale; regenerate with `{COMMAND}`:\n" + "\n".join(stale)


def test_full_disk_for_the_trajectory_still_saves_the_metrics(tmp_path):
    import json

    case = next(c for c in CASES if c.fault == "disk full for the trajectory")
    outcome, message = run_case(case, tmp_path)
    assert outcome == 2 and "metrics.json was saved without it" in message
    out = tmp_path / "out"
    assert sorted(p.name for p in out.iterdir()) == ["metrics.json"]
    m = json.loads((out / "metrics.json").read_text())
    assert m["complete"] is True and "No space left on device" in m["trajectory_error"]
