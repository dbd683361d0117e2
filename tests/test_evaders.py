"""Evader models (Eq. 3, NOTES §2): values against a loop reference, analytic Jacobians
against central finite differences."""

import numpy as np
import pytest

from physherd.evaders import interaction_jacobian

from .conftest import make_herd, random_state

MODELS = ["inverse", "exponential", "mix"]


def loop_reference(herd, x, u):
    """f(x, u) written pair by pair, straight from NOTES §2."""
    m = len(x)
    out = np.zeros((m, 2))
    for j in range(m):
        p = {k: v[j] for k, v in herd.params.items()}
        ds = [x[j] - ui for ui in u]
        if herd.model_ids[j] == 0:
            for d in ds:
                out[j] += p["theta"] * d / np.linalg.norm(d) ** 3
        else:
            c = p["theta"] if min(np.linalg.norm(d) for d in ds) < p["tau"] else p["beta"] * p["theta"]
            for d in ds:
                out[j] += c * d * np.exp(-(np.linalg.norm(d) ** 2) / p["sigma"] ** 2)
        for k in range(m):
            if k != j:
                d = x[j] - x[k]
                out[j] += herd.gain[j] * d / np.linalg.norm(d) ** 2
    return out


@pytest.mark.parametrize("model", MODELS)
def test_velocity_matches_pairwise_definition(model, rng):
    herd = make_herd(model, 40, spread=0.3)
    x, u = random_state(rng, 40, 5)
    np.testing.assert_allclose(herd.velocity(x, u), loop_reference(herd, x, u), rtol=1e-12, atol=1e-14)


def test_blocked_interaction_equals_unblocked(rng):
    herd = make_herd("inverse", 300)
    x, _ = random_state(rng, 300, 1)
    from physherd.evaders import interaction_velocity

    full = interaction_velocity(x, herd.gain, 1e-3, block_pairs=10**9)
    small = interaction_velocity(x, herd.gain, 1e-3, block_pairs=1000)
    np.testing.assert_allclose(small, full, rtol=1e-13, atol=1e-16)


def test_mixed_herd_is_seeded_bernoulli():
    a = make_herd("mix", 1000, seed=3).model_ids
    b = make_herd("mix", 1000, seed=3).model_ids
    c = make_herd("mix", 1000, seed=4).model_ids
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert 0.45 < a.mean() < 0.55
    assert set(np.unique(a)) == {0, 1}


def _fd_jac(fun, z, eps=1e-6):
    cols = []
    for i in range(len(z)):
        dz = np.zeros_like(z)
        dz[i] = eps * max(1.0, abs(z[i]))
        cols.append((fun(z + dz) - fun(z - dz)) / (2 * dz[i]))
    return np.column_stack(cols)


def _rel(a, b):
    return np.linalg.norm(a - b) / np.linalg.norm(b)


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_herder_gradient_matches_finite_differences(model, seed):
    rng = np.random.default_rng(seed)
    herd = make_herd(model, 12, seed=seed, spread=0.2)
    x, u = random_state(rng, 12, 4)
    # keep the Exponential gain's alertness switch away from the perturbation
    idx = np.arange(12)
    _, g = herd.herder_gradient(x, u, idx)
    dx = g.sum(axis=1)  # df_j/dx_j
    for j in range(12):
        fx = lambda z: herd.herder_velocity(np.vstack([x[:j], z[None], x[j + 1 :]]), u)[j]
        assert _rel(dx[j], _fd_jac(fx, x[j].copy())) < 1e-6
    fu = lambda z: herd.herder_velocity(x, z.reshape(-1, 2)).reshape(-1)
    ju = np.zeros((24, 8))
    for j in range(12):
        for i in range(4):
            ju[2 * j : 2 * j + 2, 2 * i : 2 * i + 2] = -g[j, i]
    assert _rel(ju, _fd_jac(fu, u.reshape(-1).copy())) < 1e-6


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_interaction_jacobian_matches_finite_differences(seed):
    rng = np.random.default_rng(seed)
    herd = make_herd("inverse", 20, seed=seed, spread=0.5)
    x, _ = random_state(rng, 20, 1)
    e = np.array([3, 7, 11])
    v, self_block, cross = interaction_jacobian(x[e], herd.gain[e], x, e, 1e-3)
    np.testing.assert_allclose(v, herd.interaction(x, e), rtol=1e-12)

    def fe(z):
        xx = x.copy()
        xx[e] = z.reshape(-1, 2)
        return herd.interaction(xx, e).reshape(-1)

    dense = np.zeros((6, 6))
    for a in range(3):
        for b in range(3):
            dense[2 * a : 2 * a + 2, 2 * b : 2 * b + 2] = cross[a, e[b]]
        dense[2 * a : 2 * a + 2, 2 * a : 2 * a + 2] += self_block[a]
    assert _rel(dense, _fd_jac(fe, x[e].reshape(-1).copy())) < 1e-6


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("controller_model", ["reduced", "full"])
def test_implicit_jacobians_match_finite_differences(model, controller_model):
    rng = np.random.default_rng(7)
    herd = make_herd(model, 30, seed=7)
    x, u = random_state(rng, 30, 4)
    e = np.array([2, 9, 17, 25])
    f, dfdx, dfdu, drift = herd.controlled_dynamics(x, u, e, controller_model)

    def f_e(xe, uu):
        xx = x.copy()
        xx[e] = xe.reshape(-1, 2)
        uu = uu.reshape(-1, 2)
        if controller_model == "reduced":
            sub = herd.__class__(
                herd.model_ids[e],
                {k: v[e] for k, v in herd.params.items()},
                herd.gain[e],
                herd.min_distance,
            )
            return sub.velocity(xx[e], uu).reshape(-1)
        return herd.velocity(xx, uu)[e].reshape(-1)

    np.testing.assert_allclose(f, f_e(x[e].reshape(-1), u.reshape(-1)), rtol=1e-12)
    assert _rel(dfdx, _fd_jac(lambda z: f_e(z, u.reshape(-1)), x[e].reshape(-1).copy())) < 1e-6
    assert _rel(dfdu, _fd_jac(lambda z: f_e(x[e].reshape(-1), z), u.reshape(-1).copy())) < 1e-6
    if controller_model == "full":
        # drift = sum over uncontrolled k of df_E/dx_k f_k: a directional derivative
        fall = herd.velocity(x, u)
        fall[e] = 0.0
        eps = 1e-6
        xp, xm = x + eps * fall, x - eps * fall
        fd = (herd.velocity(xp, u)[e] - herd.velocity(xm, u)[e]).reshape(-1) / (2 * eps)
        # the herder term does not depend on other evaders; df/dx_E is zero along fall[e] = 0
        assert _rel(drift, fd) < 1e-6
    else:
        assert not drift.any()


def test_coincident_points_stay_finite():
    herd = make_herd("mix", 6, seed=1)
    x = np.zeros((6, 2))
    u = np.zeros((3, 2))
    v = herd.velocity(x, u)
    assert np.isfinite(v).all()
    f, dfdx, dfdu, _ = herd.controlled_dynamics(x, u, np.array([0, 1]), "full")
    assert np.isfinite(f).all() and np.isfinite(dfdx).all() and np.isfinite(dfdu).all()


def test_interaction_independent_of_block_size_beyond_8192_sources():
    # numpy sums a lone row of > 8192 values in another order: blocks never hold one row
    from physherd.evaders import interaction_velocity

    rng = np.random.default_rng(3)
    m = 8200
    x = rng.normal(0.0, 30.0, (m, 2))
    g = np.full(m, 0.024)
    targets = np.arange(0, m, 410)  # 20 targets
    ref = interaction_velocity(x, g, 1e-3, targets, block_pairs=10**9)
    for pairs in (1, 3 * m, 7 * m):
        np.testing.assert_array_equal(interaction_velocity(x, g, 1e-3, targets, block_pairs=pairs), ref)
    np.testing.assert_array_equal(interaction_velocity(x, g, 1e-3)[targets], ref)
