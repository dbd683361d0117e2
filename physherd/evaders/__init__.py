"""Evader behaviour models (Eq. 3 and NOTES §2), vectorised over the herd."""

from .base import HerderRepulsion
from .exponential import Exponential
from .herd import MODELS, Herd, build_herd
from .interaction import interaction_jacobian, interaction_velocity
from .inverse import Inverse

__all__ = ["HerderRepulsion", "Inverse", "Exponential", "MODELS", "Herd", "build_herd",
           "interaction_velocity", "interaction_jacobian"]
