"""Developer tools run with ``python -m physherd.tools.<name>``.

* :mod:`physherd.tools.badinput` — the catalogue of bad inputs physherd is
  tested against, and how to run one.
* :mod:`physherd.tools.reliability_table` — writes ``docs/reliability.md``
  from that catalogue, with the messages the code really prints.
"""

__all__: list[str] = []
