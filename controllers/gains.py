"""Gain analysis of Implicit Control's F and H (Eq. 10).

* :func:`stability_condition` checks the paper's condition: the block matrix
  ``[[-F, 0.5 I], [0.5 I, -H]]`` is negative definite, under which the
  closed loop of Eq. 9 is globally asymptotically stable.  Pure numpy, cheap.
* :func:`analyse_gains` adds the desired closed loop's step-response figures
  with python-control: the controlled evaders' target dynamics
  ``xdot = -F (x - x*)`` (the herd centroid's, once h = 0), the decay of h
  under ``hdot = -H h``, and the cascade ``edot = -F e + h`` driven by an
  initial h; plus the poles of their forward-Euler discretisation with the
  control period T, which the continuous condition does not see.

``import control`` takes about 1.5 s, so it happens inside
:func:`analyse_gains` only, never on the simulation's start-up path.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .registry import ParameterError

__all__ = ["StabilityReport", "stability_condition", "check_gains", "analyse_gains"]


@dataclass(frozen=True)
class StabilityReport:
    """The paper's stability condition for one choice of F and H.

    Attributes
    ----------
    stable : bool
        Whether ``[[-F, 0.5 I], [0.5 I, -H]]`` is negative definite.
    eigenvalues : ndarray
        Eigenvalues of that symmetric block matrix (all < 0 when stable).
    margin : float
        ``-max(eigenvalues)``: positive when the condition holds.
    """

    stable: bool
    eigenvalues: np.ndarray
    margin: float


def _as_matrix(g: Any) -> np.ndarray:
    a = np.asarray(g, dtype=float)
    return a * np.eye(2) if a.ndim == 0 else a


def stability_condition(F: Any, H: Any) -> StabilityReport:
    """Check the paper's condition on F and H (after Eq. 10).

    Parameters
    ----------
    F, H : float or ndarray, shape (k, k)
        Gains; a scalar means that multiple of the identity (per evader, 2 x 2).

    Returns
    -------
    StabilityReport

    Raises
    ------
    ParameterError
        If F and H are not scalars or square matrices of the same size.
    """
    f, h = _as_matrix(F), _as_matrix(H)
    if f.shape != h.shape or f.ndim != 2 or f.shape[0] != f.shape[1]:
        raise ParameterError("F and H must be scalars or square matrices of the same size")
    eye = np.eye(f.shape[0])
    block = np.block([[-f, 0.5 * eye], [0.5 * eye, -h]])
    # eigenvalues scale with the matrix: scaling to unit size avoids overflow for huge gains
    scale = float(np.abs(block).max())
    unit = block / scale
    eig = scale * np.linalg.eigvalsh(0.5 * (unit + unit.T))
    return StabilityReport(stable=bool(np.all(eig < 0)), eigenvalues=eig, margin=float(-eig.max()))


def check_gains(F: float, H: float) -> None:
    """Raise :class:`~controllers.registry.ParameterError` if F and H break the condition."""
    rep = stability_condition(F, H)
    if not rep.stable:
        raise ParameterError(
            f"gains F={F:g}, H={H:g} break the stability condition of Eq. 10: "
            f"[[-F, 0.5I], [0.5I, -H]] must be negative definite (needs F*H > 0.25; "
            f"largest eigenvalue {rep.eigenvalues.max():.4g})"
        )


def _cascade(control: Any, F: float, H: float) -> dict[str, float]:
    """Peak and settling time of e in ``e' = -F e + h, h' = -H h`` after a unit initial h."""
    cascade = control.ss([[-F, 1.0], [0.0, -H]], [[0.0], [0.0]], [[1.0, 0.0]], [[0.0]])
    horizon = 10.0 * max(1.0 / F, 1.0 / H)
    t = np.linspace(0.0, horizon, 20001)
    resp = control.initial_response(cascade, T=t, X0=[0.0, 1.0])
    e = np.squeeze(resp.outputs)
    peak = float(e.max())
    settled = np.flatnonzero(np.abs(e) > 0.02 * peak)
    return {
        "peak": peak,
        "peak_time": float(t[np.argmax(e)]),
        "settling_time": float(t[settled[-1]]) if len(settled) else 0.0,
    }


def analyse_gains(F: float, H: float, dt: float | None = None) -> dict[str, Any]:
    """The stability condition plus step-response figures of the desired loop.

    Parameters
    ----------
    F, H : float
        Isotropic gains (1/s).
    dt : float, optional
        Control period T [s]; adds the forward-Euler poles ``1 - F T`` and
        ``1 - H T`` and whether they lie inside the unit circle.

    Returns
    -------
    dict
        ``condition`` (stable, eigenvalues, margin), ``centroid`` and ``h``
        (rise time, settling time, overshoot of the unit step of
        ``F/(s+F)`` and ``H/(s+H)``), ``cascade`` (peak and settling time of
        e after a unit initial h), and ``discrete`` when ``dt`` is given.
        Times in seconds.
    """
    import control

    rep = stability_condition(F, H)
    out: dict[str, Any] = {
        "F": F,
        "H": H,
        "condition": {
            "stable": rep.stable,
            "eigenvalues": rep.eigenvalues.tolist(),
            "margin": rep.margin,
        },
    }
    for name, k in (("centroid", F), ("h", H)):
        sys = control.ss([[-k]], [[k]], [[1.0]], [[0.0]])
        info = control.step_info(sys)
        out[name] = {
            "time_constant": 1.0 / k,
            "rise_time": float(info["RiseTime"]),
            "settling_time": float(info["SettlingTime"]),
            "overshoot_percent": float(info["Overshoot"]),
        }
    out["cascade"] = _cascade(control, F, H)
    if dt is not None:
        poles = {"F": 1.0 - F * dt, "H": 1.0 - H * dt}
        out["discrete"] = {
            "dt": dt,
            "poles": poles,
            "stable": bool(all(abs(p) < 1.0 for p in poles.values())),
            "marginal": bool(any(np.isclose(abs(p), 1.0) for p in poles.values())),
        }
    return out
