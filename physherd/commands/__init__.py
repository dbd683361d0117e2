"""Subcommands of the ``physherd`` command line, one module each."""

__all__: list[str] = []
