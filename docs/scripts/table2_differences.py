"""The cells of a Table 2 grid whose colour differs from the paper's (docs/table2.md).

Usage: python docs/scripts/table2_differences.py DIR
Prints a markdown table from ``physherd table DIR --format csv``.
"""

from __future__ import annotations

import csv
import io
import subprocess
import sys


def main(folder: str) -> None:
    out = subprocess.run(
        [sys.executable, "-m", "physherd", "table", folder, "--format", "csv"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    dot = {"green": "🟢", "yellow": "🟡", "red": "🔴"}
    print("| herd | m | n | seeds | physherd: mean L_mu \\| L_sigma | seeds g/y/r | paper |")
    print("|---|---:|---:|---:|---|---|---|")
    for r in csv.DictReader(io.StringIO(out)):
        if r["agrees"] == "true":
            continue
        print(
            f"| {r['model']} | {r['m']} | {r['n']} | {r['seeds']} | "
            f"{dot[r['colour']]} {float(r['L_mu_mean']):.3g} \\| {float(r['L_sigma_mean']):.3g} | "
            f"{r['green_seeds']}/{r['yellow_seeds']}/{r['red_seeds']} | "
            f"{dot[r['paper_colour']]} {float(r['paper_L_mu']):.3g} \\| {float(r['paper_L_sigma']):.3g} |"
        )


if __name__ == "__main__":
    main(sys.argv[1])
