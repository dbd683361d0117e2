"""Exceptions raised by physherd's Python API.

Every problem with user input (a scenario, a CLI flag, a file) raises
:class:`ConfigError`; the command-line interface turns it into one line on
stderr and exit code 2.  A run whose state stops being finite raises
:class:`NonFiniteStateError` after the data gathered so far has been saved.
"""

from __future__ import annotations

__all__ = ["PhysherdError", "ConfigError", "NonFiniteStateError"]


class PhysherdError(Exception):
    """Base class of every exception physherd raises on purpose."""


class ConfigError(PhysherdError, ValueError):
    """A parameter, scenario file, path or command-line value is invalid.

    The message is a single line that names the offending parameter and,
    where it helps, the valid values.
    """


class NonFiniteStateError(PhysherdError, FloatingPointError):
    """The simulated state (positions or velocities) stopped being finite."""
