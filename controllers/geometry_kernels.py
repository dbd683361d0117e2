"""Compiled one-row versions of :mod:`controllers.geometry`, for the compiled episodes' kernels.

Each function does numpy's arithmetic of its counterpart operation for
operation, so a kernel that calls it gives the same bits.  This module needs
numba; it is imported only by the kernels (never by ``import controllers``).
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["saturate_row"]


@njit(cache=True)
def saturate_row(vx: float, vy: float, v_max: float) -> tuple[float, float]:
    """:func:`controllers.geometry.saturate` of one row: ``v min(1, v_max / |v|)``.

    Parameters
    ----------
    vx, vy : float
        The row [m/s].
    v_max : float
        Speed limit [m/s].
    """
    speed = math.sqrt(vx * vx + vy * vy)
    scale = v_max / speed if speed > v_max else 1.0
    return vx * scale, vy * scale
