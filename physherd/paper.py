"""The paper's published results: Table 2 of Sebastián, Montijano and Sagüés (2022).

``TABLE2[model][(m, n)] = (L_mu, L_sigma, colour)`` in the paper's units
(10 m and (10 m)^2, NOTES §1), for m in 10..300 evaders and n in 3..6 herders.
"""

from __future__ import annotations

__all__ = ["TABLE2", "TABLE2_EVADERS", "TABLE2_HERDERS"]

TABLE2_EVADERS = (10, 50, 100, 200, 300)
TABLE2_HERDERS = (3, 4, 5, 6)

_G, _Y, _R = "green", "yellow", "red"

# rows m = 10, 50, 100, 200, 300; columns n = 3, 4, 5, 6
_INVERSE = [
    [
        (4.83e-1, 4.18e-1, _G),
        (1.12e-3, 1.46e-3, _G),
        (3.96e-4, 1.31e-3, _G),
        (9.82e-4, 1.14e-3, _G),
    ],
    [
        (3.27e-1, 6.88e-1, _G),
        (3.11e-4, 1.16e-2, _G),
        (9.75e-4, 1.10e-2, _G),
        (1.29e-3, 1.08e-2, _G),
    ],
    [(5.17e-1, 1.52e0, _Y), (7.54e-3, 2.38e-2, _G), (3.64e-4, 2.32e-2, _G), (1.10e-3, 2.28e-2, _G)],
    [(1.52e0, 4.54e0, _R), (4.48e-1, 4.34e0, _Y), (6.57e-4, 4.76e-2, _G), (7.28e-4, 4.71e-2, _G)],
    [(1.77e0, 7.00e0, _R), (1.00e0, 3.90e0, _R), (2.25e-2, 7.10e-2, _G), (6.87e-4, 7.23e-2, _G)],
]
_EXPONENTIAL = [
    [
        (4.75e-5, 2.26e-3, _G),
        (1.16e-3, 1.68e-3, _G),
        (2.94e-4, 1.38e-3, _G),
        (8.54e-6, 1.35e-3, _G),
    ],
    [
        (6.43e-4, 1.32e-2, _G),
        (1.06e-3, 1.11e-2, _G),
        (1.24e-3, 1.10e-2, _G),
        (5.01e-5, 1.09e-2, _G),
    ],
    [(4.59e0, 3.10e0, _R), (2.54e0, 3.44e0, _R), (7.15e-5, 2.28e-2, _G), (2.18e-4, 2.29e-2, _G)],
    [(3.72e0, 6.56e0, _R), (1.24e-3, 1.10e-2, _G), (3.47e-4, 4.67e-2, _G), (6.21e-4, 4.68e-2, _G)],
    [(7.42e0, 1.15e1, _R), (7.39e0, 1.02e1, _R), (4.76e0, 1.19e1, _R), (2.34e-4, 7.10e-2, _G)],
]
_MIX = [
    [
        (2.47e-2, 8.03e-3, _G),
        (7.38e-2, 5.28e-2, _G),
        (6.51e-3, 2.83e-3, _G),
        (1.73e-3, 2.87e-3, _G),
    ],
    [(1.84e-1, 1.87e0, _Y), (1.31e-1, 7.53e-1, _G), (8.57e-3, 1.82e-2, _G), (2.92e-3, 1.52e-2, _G)],
    [(8.78e-1, 2.39e0, _R), (3.88e-2, 7.52e-2, _G), (2.13e-2, 3.37e-2, _G), (1.46e-4, 2.38e-2, _G)],
    [(2.84e0, 5.47e0, _R), (9.86e-3, 8.04e-2, _G), (2.40e-2, 6.95e-2, _G), (6.17e-4, 4.82e-2, _G)],
    [(4.43e0, 1.40e1, _R), (1.09e0, 9.81e0, _R), (7.92e-4, 7.28e-2, _G), (6.95e-3, 9.72e-2, _G)],
]


def _grid(rows: list) -> dict[tuple[int, int], tuple[float, float, str]]:
    return {(m, n): rows[i][j] for i, m in enumerate(TABLE2_EVADERS) for j, n in enumerate(TABLE2_HERDERS)}


#: Table 2 by herd type, then (m, n): (L_mu [10 m], L_sigma [(10 m)^2], colour).
TABLE2: dict[str, dict[tuple[int, int], tuple[float, float, str]]] = {
    "inverse": _grid(_INVERSE),
    "exponential": _grid(_EXPONENTIAL),
    "mix": _grid(_MIX),
}
