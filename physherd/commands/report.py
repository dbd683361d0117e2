"""``physherd report``: one self-contained HTML page for a run or a sweep folder."""

from __future__ import annotations

import argparse

__all__ = ["register", "cmd_report"]


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``report`` subcommand to ``sub``."""
    p = sub.add_parser(
        "report",
        help="one HTML page for a run or a sweep folder",
        description="Write one self-contained HTML page: for a run folder "
        "('physherd run --out DIR') its scenario, metrics beside "
        "the paper's, figures, chi(t) and L_mu(t) plots and video; "
        "for a sweep folder the coloured Table 2, each cell "
        "linking its runs.",
    )
    p.add_argument("dir", metavar="DIR", help="run folder or sweep folder")
    p.add_argument("--out", metavar="FILE.html", help="page to write (default DIR/report.html)")
    p.add_argument(
        "--video",
        metavar="PATH.mp4",
        help="the run's video (default: the .mp4 file in DIR, if any); embedded "
        "up to 4 MiB, linked by a relative path above",
    )
    p.set_defaults(func=cmd_report)


def cmd_report(args: argparse.Namespace) -> int:
    """Write the page of ``args.dir``; returns the exit code."""
    from ..report import write_report

    page = write_report(args.dir, args.out, args.video)
    print(f"wrote {page}")
    return 0
