"""controllers.qhull: Qhull for Eq. 11 without importing scipy.spatial, and the usual import otherwise.

Each check runs in a fresh interpreter, since this one may have imported
scipy.spatial already (which makes :func:`qhull_module` take the usual path).
"""

from __future__ import annotations

import subprocess
import sys
import textwrap


def _run_fresh(code: str) -> None:
    """Run ``code`` in a new interpreter; its asserts are the test."""
    subprocess.run([sys.executable, "-c", textwrap.dedent(code)], check=True, capture_output=True, text=True)


def test_a_kinematic_run_uses_qhull_without_scipy_spatial(tmp_path):
    _run_fresh(f"""
        import sys
        from physherd.cli import main
        assert main(['run', '--backend', 'kinematic', '--duration', '0.2', '--out', {str(tmp_path)!r}, '--quiet']) == 0
        assert 'scipy.spatial._qhull' in sys.modules
        for name in ('scipy.spatial', 'scipy.sparse', 'scipy.special'):
            assert name not in sys.modules, name
    """)
    assert (tmp_path / "metrics.json").is_file()


def test_a_later_scipy_spatial_import_reuses_the_loaded_extension():
    # the hull of a square with a point inside and one on an edge: the four corners,
    # counter-clockwise (worked by hand), then ConvexHull's own answer, order included
    _run_fresh("""
        import sys
        import numpy as np
        from controllers.assignment import convex_hull_vertices, qhull_vertices_2d
        x = np.array([[0., 0.], [2., 0.], [2., 2.], [0., 2.], [1., 1.], [1., 0.]])
        hull = list(convex_hull_vertices(x))
        assert sorted(hull) == [0, 1, 2, 3]
        k = hull.index(0)
        assert hull[k:] + hull[:k] == [0, 1, 2, 3]
        loaded = sys.modules['scipy.spatial._qhull']
        import scipy.linalg, scipy.spatial
        from scipy.spatial import ConvexHull, Delaunay, QhullError
        from scipy.spatial import _qhull
        assert _qhull is loaded and QhullError is loaded.QhullError
        pts = np.random.default_rng(4).normal(size=(200, 2))
        assert np.array_equal(qhull_vertices_2d(pts), ConvexHull(pts).vertices)
        assert Delaunay(x[:4]).simplices.shape == (2, 3)
        assert np.allclose(scipy.linalg.solve(2 * np.eye(2), [2., 4.]), [1., 2.])
        try:
            qhull_vertices_2d(np.array([[0., 0.], [1., 1.], [2., 2.]]))
        except QhullError:
            pass
        else:
            raise AssertionError('collinear points gave a hull')
    """)


def test_the_usual_import_when_scipy_spatial_is_loaded_or_loading_fails():
    _run_fresh("""
        import sys
        import scipy.spatial
        from controllers import qhull
        assert qhull.qhull_module() is scipy.spatial._qhull
    """)
    _run_fresh("""
        import sys
        from controllers import qhull
        def broken():
            raise ImportError('another layout')
        qhull._load_direct = broken
        module = qhull.qhull_module()
        assert 'scipy.spatial' in sys.modules and module is sys.modules['scipy.spatial._qhull']
        assert qhull.qhull_module() is module
    """)


def test_in_process_the_module_is_scipys_and_a_missing_file_is_an_import_error(tmp_path):
    # in this interpreter scipy.spatial may be loaded already: either way the module is scipy's own
    import pytest

    from controllers import qhull

    module = qhull.qhull_module()
    assert module is sys.modules["scipy.spatial._qhull"] is qhull._imported() is qhull._load_direct()
    assert hasattr(module, "_Qhull") and issubclass(module.QhullError, RuntimeError)
    before = set(sys.modules)
    with pytest.raises(ImportError, match="no compiled scipy.spatial._nothing in"):
        qhull._load_extension("scipy.spatial._nothing", tmp_path)
    assert set(sys.modules) == before
