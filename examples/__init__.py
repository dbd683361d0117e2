"""Runnable studies: ``python -m examples.NAME`` from the repository root."""
