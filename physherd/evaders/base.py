"""The interface of an evader behaviour model's herder repulsion f_j^h (Eq. 3).

A model sees, for k evaders and n herders, the relative positions
``d[j, i] = x_j - u_i`` (shape (k, n, 2)), their squared norms ``r2`` (already
clamped below by the herd's ``min_distance**2``), and the per-evader
parameters it declares; it returns the repulsion velocity of each evader and
the gradient ``dv_j / dd_ij`` used by Implicit Control's Jacobians.  All of it
is vectorised over evaders and herders.
"""

from __future__ import annotations

from typing import ClassVar, Mapping

import numpy as np

__all__ = ["HerderRepulsion", "outer"]


def outer(d: np.ndarray) -> np.ndarray:
    """Batched outer products d d^T, shape (..., 2, 2)."""
    return d[..., :, None] * d[..., None, :]


class HerderRepulsion:
    """Base class of a herder-repulsion model.

    Subclasses set :attr:`name`, :attr:`model_id`, :attr:`parameters` (the
    per-evader parameter names they read) and implement :meth:`velocity` and
    :meth:`gradient`.
    """

    name: ClassVar[str]
    model_id: ClassVar[int]
    parameters: ClassVar[tuple[str, ...]]

    def velocity(self, d: np.ndarray, r2: np.ndarray, p: Mapping[str, np.ndarray]) -> np.ndarray:
        """Repulsion velocity f_j^h of each evader [m/s].

        Parameters
        ----------
        d : ndarray, shape (k, n, 2)
            ``x_j - u_i`` [m].
        r2 : ndarray, shape (k, n)
            Clamped squared distances [m^2].
        p : mapping of str to ndarray, shape (k,)
            Per-evader parameters.

        Returns
        -------
        ndarray, shape (k, 2)
        """
        raise NotImplementedError

    def gradient(self, d: np.ndarray, r2: np.ndarray, p: Mapping[str, np.ndarray],
                 clamped: np.ndarray) -> np.ndarray:
        """Gradient ``dv_j / dd_ij`` of :meth:`velocity`, shape (k, n, 2, 2).

        Pairs flagged in ``clamped`` (closer than the herd's minimum distance)
        get a zero gradient: the clamped term is treated as constant there.
        """
        raise NotImplementedError
