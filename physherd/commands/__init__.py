"""Subcommands of the ``physherd`` command line, one module each."""
