"""Fuzzing the untrusted inputs with hypothesis: scenario files, ``--set`` values, saved runs.

Whatever the input, the outcome is a valid result or a ConfigError with a one-line
message: never another exception, a hang or a partial object.  The default suite
runs a bounded number of examples (derandomised, so CI is repeatable); the slow
suite (``python -m pytest -m slow tests/test_fuzz.py``) runs many more, random.
"""

import io
import zipfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from physherd.cli import build_parser
from physherd.commands.run import scenario_from_args
from physherd.errors import ConfigError
from physherd.render.instant import SavedRun, load_run
from physherd.scenario import Scenario, load_scenario
from tests.badinput_catalogue import _saved_run, npy_with_header

QUICK = settings(
    max_examples=60,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
MANY = settings(
    max_examples=3000,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

KEYS = sorted(
    [
        "seed",
        "duration",
        "dt",
        "backend",
        "herd.count",
        "herd.mean",
        "herd.std",
        "herd.model",
        "herders.count",
        "herders.radius",
        "reference.position",
        "controller.F",
        "controller.H",
        "metrics.window",
        "physics.substeps",
        "physics.walls",
        "physics.arena",
        "robot.model",
        "controller.kind",
    ]
)
SCALARS = (
    st.none()
    | st.booleans()
    | st.integers()
    | st.floats()
    | st.integers(min_value=-(10**500), max_value=10**500)
    | st.text(max_size=20)
)
VALUES = st.recursive(
    SCALARS,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=20,
)
TOML_TEXT = st.lists(
    st.sampled_from(
        [
            "[herd]\n",
            "[physics]\n",
            "count = ",
            "mean = [",
            "]",
            "{",
            "}",
            "1",
            "1e400",
            "1" + "0" * 400,
            "nan",
            '"x"',
            ",",
            "\n",
            "= ",
            "seed = ",
            "[",
            "a.b.c = 1\n",
            '"herd.count" = 3\n',
            "\ufeff",
            "\x00",
            "#",
            "'''",
            "walls = [[[0,0],[1,1]]]\n",
        ]
    ),
    max_size=40,
).map("".join)


def _valid_or_config_error(make):
    try:
        result = make()
    except ConfigError as exc:
        assert "\n" not in str(exc).strip(), str(exc)
        return None
    return result


def _check_scenario_text(tmp_path: Path, text: str | bytes) -> None:
    path = tmp_path / "s.toml"
    path.write_bytes(text if isinstance(text, bytes) else text.encode("utf-8", "surrogatepass"))
    s = _valid_or_config_error(lambda: load_scenario(path))
    assert s is None or isinstance(s, Scenario)


def _check_tree(data) -> None:
    s = _valid_or_config_error(lambda: Scenario.from_dict(data))
    assert s is None or s == Scenario.from_dict(s.to_dict())  # a valid result round-trips


def _check_set(key: str, value: str) -> None:
    args = build_parser().parse_args(["run", f"--set={key}={value}"])
    s = _valid_or_config_error(lambda: scenario_from_args(args))
    assert s is None or isinstance(s, Scenario)


def _check_saved(tmp_path: Path, data: bytes) -> None:
    (tmp_path / "trajectory.npz").write_bytes(data)
    run = _valid_or_config_error(lambda: load_run(tmp_path))
    if run is not None:  # a damage the loader accepts must leave a usable run
        assert isinstance(run, SavedRun)
        for k in range(len(run)):
            run.instant(k)


def _damaged(draw_ops, data: bytes) -> bytes:
    out = bytearray(data)
    for op, where, byte in draw_ops:
        i = where % max(len(out), 1)
        if op == "flip" and out:
            out[i] ^= byte or 1
        elif op == "cut":
            del out[i:]
        elif op == "insert":
            out[i:i] = bytes([byte])
    return bytes(out)


OPS = st.lists(
    st.tuples(st.sampled_from(["flip", "cut", "insert"]), st.integers(0, 2**31), st.integers(0, 255)),
    min_size=1,
    max_size=4,
)


def _member_swaps(data: bytes, name: str, payload: bytes) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(io.BytesIO(data)) as zi, zipfile.ZipFile(buf, "w") as zo:
        for info in zi.infolist():
            zo.writestr(info.filename, payload if info.filename == name else zi.read(info))
    return buf.getvalue()


MEMBERS = st.sampled_from(
    [
        "t.npy",
        "evaders.npy",
        "herders.npy",
        "scenario.npy",
        "controlled.npy",
        "hull_offsets.npy",
        "centres.npy",
        "evader_models.npy",
    ]
)


def _fuzz(quick_or_many):
    """The four fuzz tests under one hypothesis setting."""

    @quick_or_many
    @given(text=st.one_of(TOML_TEXT, st.text(max_size=200), st.binary(max_size=200)))
    def scenario_file(tmp_path, text):
        _check_scenario_text(tmp_path, text)

    @quick_or_many
    @given(
        data=st.one_of(
            st.dictionaries(st.sampled_from(KEYS + ["herd", "physics", "x"]), VALUES, max_size=5),
            VALUES,
        )
    )
    def scenario_tree(data):
        _check_tree(data)

    @quick_or_many
    @given(
        key=st.sampled_from(KEYS) | st.text(max_size=12),
        value=st.one_of(
            st.text(max_size=60),
            st.sampled_from(
                [
                    "1" + "0" * 400,
                    "[" * 50 + "]" * 50,
                    "{a=1}",
                    "[1,2]",
                    "inf",
                    "-0",
                    "1e-400",
                    "true",
                    "'x'",
                    "[[[0,0],[1,1]]]",
                    "3\nseed=4",
                ]
            ),
        ),
    )
    def set_value(key, value):
        _check_set(key, value)

    @quick_or_many
    @given(ops=OPS, member=MEMBERS, payload=st.binary(max_size=300), swap=st.booleans())
    @example(ops=[("flip", 7214, 0)], member="t.npy", payload=b"", swap=False)  # found by the slow run
    def saved_run(tmp_path, ops, member, payload, swap):
        data = _saved_run()[0]
        _check_saved(tmp_path, _member_swaps(data, member, payload) if swap else _damaged(ops, data))

    return scenario_file, scenario_tree, set_value, saved_run


_QUICK = _fuzz(QUICK)
_MANY = _fuzz(MANY)


def test_fuzz_scenario_file(tmp_path):
    _QUICK[0](tmp_path)


def test_fuzz_scenario_tree():
    _QUICK[1]()


def test_fuzz_set_value():
    _QUICK[2]()


def test_fuzz_saved_run(tmp_path):
    _QUICK[3](tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("which", range(4), ids=["scenario_file", "scenario_tree", "set_value", "saved_run"])
def test_fuzz_many(which, tmp_path):
    fn = _MANY[which]
    fn(tmp_path) if which in (0, 3) else fn()


@pytest.mark.parametrize(
    "header",
    [
        "{'descr': '<f8', 'fortran_order': False, 'shape': (3,",  # unclosed: tokenize's TokenError
        "3\n  4\n 5",  # a dedent to no earlier indent: IndentationError
        "{'descr': '<f8', 'fortran_order': False, 'shape': (3L,), }",  # Python 2's long: a warning
        "(" * 150 + ")" * 150,  # nested deeper than the parser takes
    ],
)
def test_a_mangled_npy_header_is_a_config_error(tmp_path, header):
    """numpy retries a header ast refuses through tokenize, which raises (or warns) otherwise."""
    data = _member_swaps(_saved_run()[0], "t.npy", npy_with_header(header))
    (tmp_path / "trajectory.npz").write_bytes(data)
    with pytest.raises(ConfigError, match="t.npy is damaged"):
        load_run(tmp_path)
