"""What importing physherd loads, and its import graph.

The core (scenario, simulation, controllers) loads no rendering, plotting,
control-design or compiler library: each is imported where it is used.  The
checks run in a fresh interpreter, since this one has loaded everything.
"""

from __future__ import annotations

import graphlib
import json
import subprocess
import sys

import grimp
import pytest

#: Libraries the core must not load: rendering (OpenCV, PyAV, matplotlib),
#: python-control (the gains command) and numba (the compiled interactions).
HEAVY = ("cv2", "matplotlib", "av", "numba", "control")


def _loaded_after(code: str) -> dict[str, bool]:
    """Which of HEAVY (and numpy, scikit-learn) a fresh interpreter has loaded after ``code``."""
    names = (*HEAVY, "numpy", "sklearn")
    probe = f"{code}\nimport json, sys\nprint(json.dumps({{m: m in sys.modules for m in {names!r}}}))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    loaded: dict[str, bool] = json.loads(out.stdout.strip().splitlines()[-1])
    return loaded


@pytest.mark.parametrize(
    "code",
    [
        "import physherd",
        "from physherd import Scenario, Simulation",
        "from physherd import load_run",
        "import controllers; controllers.CONTROLLERS.names()",
    ],
)
def test_the_core_loads_no_heavy_library(code):
    loaded = _loaded_after(code)
    assert [m for m in HEAVY if loaded[m]] == []


def test_import_physherd_loads_no_numerical_library():
    # the console script and `python -m physherd` import the package first
    assert _loaded_after("import physherd") == dict.fromkeys((*HEAVY, "numpy", "sklearn"), False)


def test_version_loads_no_numerical_library():
    loaded = _loaded_after("from physherd.cli import main\nassert main(['--version']) == 0")
    assert not any(loaded.values())


def test_a_kinematic_run_loads_neither_rendering_nor_scikit_learn(tmp_path):
    code = (
        "from physherd.cli import main\n"
        f"assert main(['run', '--backend', 'kinematic', '--duration', '0.04', '--out', {str(tmp_path)!r}, "
        "'--quiet']) == 0"
    )
    loaded = _loaded_after(code)
    assert (tmp_path / "metrics.json").is_file()
    assert [m for m in (*HEAVY, "sklearn") if loaded[m]] == []


def test_lazy_names_are_the_exported_ones():
    import controllers
    import physherd
    import physherd.render

    assert set(physherd._LAZY) | {
        "ConfigError",
        "NonFiniteStateError",
        "PhysherdError",
        "__version__",
    } == set(physherd.__all__)
    assert set(physherd.render._EXPORTS) == set(physherd.render.__all__)
    assert set(controllers._EXPORTS) == set(controllers.__all__)
    for package in (physherd, physherd.render, controllers):
        for name in package.__all__:
            assert getattr(package, name) is not None
        with pytest.raises(AttributeError, match="no attribute 'missing'"):
            package.missing  # noqa: B018


def _import_graph() -> dict[str, set[str]]:
    """Module -> the modules it imports when run (``if TYPE_CHECKING:`` imports left out)."""
    graph = grimp.build_graph("physherd", "controllers", exclude_type_checking_imports=True)
    return {m: graph.find_modules_directly_imported_by(m) for m in graph.modules}


def test_the_import_graph_has_no_cycle():
    graph = _import_graph()
    assert "physherd.scenario" in graph["physherd.simulation"]  # the graph is the real one
    try:
        order = list(graphlib.TopologicalSorter(graph).static_order())
    except graphlib.CycleError as exc:
        pytest.fail(f"import cycle: {' -> '.join(exc.args[1])}")
    assert order.index("physherd.errors") < order.index("physherd.scenario")


def test_the_cycle_check_finds_a_cycle():
    graph = _import_graph()
    graph["physherd.errors"] = graph["physherd.errors"] | {"physherd.scenario"}  # a cycle through scenario
    with pytest.raises(graphlib.CycleError):
        list(graphlib.TopologicalSorter(graph).static_order())


def test_rendering_a_saved_run_loads_no_scipy(tmp_path):
    # the models, the controllers and the worlds are registered without scipy (a hull and a k-d
    # tree import it where they are built), so `physherd render` starts without it
    from physherd.runner import run_to_folder
    from physherd.scenario import Scenario

    run_to_folder(Scenario().replace({"duration": 0.2, "backend": "kinematic"}), tmp_path)
    code = (
        "import sys\n"
        "from physherd.cli import main\n"
        f"assert main(['render', {str(tmp_path)!r}, '--stills', {str(tmp_path / 's')!r}, '--at', '0.5']) == 0\n"
        "print(sorted(m for m in sys.modules if m.startswith('scipy')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert (tmp_path / "s_050.png").is_file()
    assert out.stdout.strip().splitlines()[-1] == "[]"
