#!/usr/bin/env python3
"""Grouped bars of MPJPE per joint group, one bar per run of a sweep (`orpose sweep`).

  /usr/bin/python3 scripts/sweep_plot.py results/sweep/sweep.csv results/sweep/sweep.png

Debian's python3 with matplotlib.
"""

import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

GROUPS = ["Hip", "Knee", "Ankle", "Shoulder", "Elbow", "Wrist", "Mean (Six)", "Others",
          "Mean (All)"]


def main():
    if len(sys.argv) != 3:
        print("usage: sweep_plot.py SWEEP.csv OUT.png", file=sys.stderr)
        sys.exit(2)
    try:
        with open(sys.argv[1], newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except OSError as error:
        print(f"sweep_plot.py: {error}", file=sys.stderr)
        sys.exit(2)
    if not rows or any(f"MPJPE {g}" not in rows[0] for g in GROUPS):
        print(f"sweep_plot.py: {sys.argv[1]}: not a sweep.csv", file=sys.stderr)
        sys.exit(2)
    width = 0.8 / len(rows)
    figure, axes = plt.subplots(figsize=(max(8, 1.2 * len(GROUPS)), 4.5))
    for i, row in enumerate(rows):
        values = [float(row[f"MPJPE {g}"]) if row[f"MPJPE {g}"] else float("nan") for g in GROUPS]
        axes.bar([g + (i - (len(rows) - 1) / 2) * width for g in range(len(GROUPS))], values,
                 width, label=row["run"])
    axes.set_xticks(range(len(GROUPS)))
    axes.set_xticklabels(GROUPS)
    axes.set_ylabel("MPJPE (mm)")
    axes.legend(fontsize="small")
    figure.tight_layout()
    figure.savefig(sys.argv[2], dpi=120)


if __name__ == "__main__":
    main()
