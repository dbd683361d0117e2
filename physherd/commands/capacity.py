"""``physherd capacity``: the smallest team of herders per herd size (herdability frontier)."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from ..errors import ConfigError
from ..registry import CONTROLLERS

__all__ = ["register", "cmd_capacity", "capacity_meta"]


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``physherd capacity`` to the subcommands."""
    p = sub.add_parser(
        "capacity",
        help="find the smallest number of herders per herd size (herdability frontier)",
        description="For each M in --evaders, find the smallest N in --herders whose cell (the runs of "
        "every seed) meets --criterion on the seeds' mean, by a search that visits few cells "
        "(--grid: every cell). One folder per run under DIR/runs (finished runs are never redone: "
        "an interrupted search resumes); DIR/frontier.json and .csv, fit.json (N = a sqrt(M) + b "
        "with a bootstrap interval over seeds, and N = c M^p), cells.json and capacity.png.",
    )
    p.add_argument(
        "--scenario",
        required=True,
        metavar="FILE.toml",
        help="base scenario (with a goal, unless --criterion green)",
    )
    p.add_argument("--controller", choices=CONTROLLERS.names(), help="controller (default: the scenario's)")
    p.add_argument("--evaders", required=True, metavar="LIST", help="herd sizes M, e.g. 16,64,144")
    p.add_argument("--herders", required=True, metavar="LO-HI", help="range of team sizes N, e.g. 2-25")
    p.add_argument("--seeds", default="1-50", metavar="LIST", help="seeds (default 1-50, the benchmark's)")
    p.add_argument(
        "--criterion",
        default="chi_best>=0.99",
        metavar="C",
        help="all-in, green (Definition 1) or NAME>=X, NAME one of chi_best, chi_final, chi_mean "
        "(default chi_best>=0.99, the benchmark's 0.99 contour)",
    )
    p.add_argument("--out", required=True, metavar="DIR", help="capacity folder")
    p.add_argument("--grid", action="store_true", help="run every cell of the grid (every seed)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a scenario key")
    p.add_argument("--jobs", "-j", type=int, default=1, metavar="J", help="worker processes (default 1)")
    p.add_argument("--executor", choices=("local", "dask"), default="local", help="local processes or Dask")
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler address")
    p.add_argument("--reference", metavar="A,B", help="draw the reference line N = A sqrt(M) + B")
    p.add_argument("--resamples", type=int, default=1000, metavar="K", help="bootstrap resamples (1000)")
    p.add_argument("--quiet", action="store_true", help="no per-cell lines")
    p.set_defaults(func=cmd_capacity)


def _reference(text: str | None) -> tuple[float, float] | None:
    if text is None:
        return None
    try:
        a, b = (float(v) for v in text.split(","))
    except ValueError:
        raise ConfigError(f"--reference must be A,B (N = A sqrt(M) + B), got {text!r}") from None
    return a, b


def _base(args: argparse.Namespace, needs_goal: bool = True) -> Any:
    """The base scenario: the file, --controller, --set; refused without a goal if ``needs_goal``.

    ``needs_goal`` is the criterion's :attr:`~physherd.capacity.Criterion.needs_goal`.
    """
    from ..parsing import loads_toml, read_regular_file
    from ..scenario import load_scenario
    from .run import parse_set_value

    raw = loads_toml(read_regular_file(args.scenario, "scenario").decode("utf-8", "replace"), args.scenario)
    overrides: dict[str, Any] = {}
    if args.controller:
        overrides["controller.kind"] = args.controller
    for item in args.set:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ConfigError(f"--set expects KEY=VALUE, got {item!r}")
        overrides[key.strip()] = parse_set_value(value.strip(), key.strip())
    has_goal = "goal_radius" in raw.get("metrics", {}) or "metrics.goal_radius" in overrides
    base = load_scenario(args.scenario)
    if needs_goal and not has_goal:
        raise ConfigError(
            f"{args.scenario} has no goal, which --criterion {args.criterion} measures: "
            "set metrics.goal_radius (and reference.position)"
        )
    return base.replace(overrides) if overrides else base


def capacity_meta(args: argparse.Namespace, base: Any, seeds: list[int]) -> dict[str, Any]:
    """What the capacity folder records of its search."""
    return {
        "scenario": str(args.scenario),
        "set": list(args.set),
        "controller": base.controller.kind,
        "model": base.herd.model,
        "backend": base.backend,
        "criterion": args.criterion,
        "herders_range": args.herders,
        "seeds": seeds,
        "grid": bool(args.grid),
        "reference": _reference(args.reference),
        "goal_radius": base.metrics.goal_radius,
        "horizon_seconds": base.duration,
        "dt": base.dt,
    }


def cmd_capacity(args: argparse.Namespace) -> int:
    """Run ``physherd capacity``; returns the exit code (bad input raises ConfigError)."""
    from ..capacity import (
        CapacitySearch,
        bootstrap_fit,
        cell_table,
        parse_criterion,
        parse_range,
        write_outputs,
    )
    from ..capacity_plot import capacity_figure
    from ..io import ensure_dir
    from ..sweep import parse_ints, parse_seeds

    criterion = parse_criterion(args.criterion)
    herders = parse_range(args.herders)
    evaders = parse_ints(args.evaders, "--evaders", minimum=1)
    seeds = parse_seeds(args.seeds)
    reference = _reference(args.reference)
    if args.jobs < 1:
        raise ConfigError(f"--jobs must be >= 1, got {args.jobs}")
    base = _base(args, needs_goal=criterion.needs_goal)
    say = (lambda text: None) if args.quiet else (lambda text: print(text, flush=True))
    search = CapacitySearch(
        base,
        evaders,
        herders,
        seeds,
        criterion,
        ensure_dir(args.out),
        args.jobs,
        args.executor,
        args.scheduler,
        say,
    )
    start = time.monotonic()
    try:
        rows = search.frontier(grid=args.grid)
    finally:
        search.close()
    fit = bootstrap_fit(search, rows, resamples=args.resamples)
    meta = capacity_meta(args, base, seeds)
    meta["wall_seconds"] = time.monotonic() - start
    write_outputs(search, rows, fit, meta)
    title = f"{base.controller.kind} on {Path(args.scenario).stem} ({len(seeds)} seeds, {criterion.text})"
    capacity_figure(
        Path(args.out) / "capacity.png",
        cell_table(search),
        rows,
        fit,
        title,
        f"mean {criterion.metric} over seeds",
        reference,
    )
    _print_summary(rows, fit)
    print(
        f"physherd capacity: {len(search.cells)} cells in {meta['wall_seconds']:.1f} s; {args.out}/frontier.json"
    )
    return 0


def _print_summary(rows: list[dict[str, Any]], fit: dict[str, Any]) -> None:
    """The frontier and its fits on standard output."""
    for r in rows:
        print(f"M = {r['evaders']}: N = {r['herders'] if r['herders'] is not None else 'none in range'}")
    if "sqrt" in fit:
        q = fit["sqrt"]
        ci = q.get("a_interval")
        print(
            f"fit: N = {q['a']:.3f} sqrt(M) + {q['b']:.3f}"
            + (f" (a in [{ci[0]:.3f}, {ci[1]:.3f}])" if ci else "")
        )
        print(f"power law: N = {fit['power']['c']:.3f} M^{fit['power']['p']:.3f}")
