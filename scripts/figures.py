#!/usr/bin/env python3
"""The README's solver figures: runs `orpose run` for each experiment config given (or the
default sets below), reads its metrics.json and prints one Markdown MPJPE table per set, a row
per run with its time per frame.

  scripts/figures.py                 # every set (datasets made with `orpose synth` when absent)
  scripts/figures.py --set-name psm  # one set
  scripts/figures.py --reuse         # reuse runs whose metrics.json exists

Standard library only; run with Debian's python3 (PYTHON=${PYTHON:-/usr/bin/python3}).
"""

import argparse
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
GROUPS = ["Hip", "Knee", "Ankle", "Shoulder", "Elbow", "Wrist", "Mean (Six)", "Others",
          "Mean (All)"]
DATASETS = {
    "data/tc_like.h5": "configs/sim/totalcapture_like.yaml",
    "data/tc_like_ideal.h5": "configs/sim/totalcapture_like_ideal_imu.yaml",
}
SETS = {
    "psm": [
        ("triangulate", "tc_triangulate"),
        ("psm, honest", "tc_psm"),
        ("orpsm (simulated IMUs), honest", "tc_orpsm"),
        ("psm, reference", "tc_psm_reference"),
        ("orpsm (simulated IMUs), reference", "tc_orpsm_reference"),
        ("triangulate (ideal-IMU dataset)", "tc_triangulate_ideal"),
        ("psm (ideal-IMU dataset), honest", "tc_psm_ideal"),
        ("orpsm (ideal IMUs), honest", "tc_orpsm_ideal"),
        ("psm (ideal-IMU dataset), reference", "tc_psm_ideal_reference"),
        ("orpsm (ideal IMUs), reference", "tc_orpsm_ideal_reference"),
    ],
    "refine": [
        ("orpsm", "tc_orpsm"),
        ("triangulate → ceres_refine (heatmap term)", "tc_triangulate_refine"),
        ("orpsm → ceres_refine (heatmap term)", "tc_orpsm_refine"),
        ("orpsm → ceres_refine (keypoint term)", "tc_orpsm_refine_keypoint"),
        ("orpsm → sequence_refine", "tc_orpsm_sequence"),
    ],
}


def run(orpose, config, reuse):
    out = os.path.join("results", config)
    metrics = os.path.join(out, "metrics.json")
    if not (reuse and os.path.exists(metrics)):
        subprocess.run([orpose, "run", "--config", f"configs/experiments/{config}.yaml",
                        "--out", out], check=True, stdout=subprocess.DEVNULL)
    with open(metrics) as f:
        return json.load(f)


def cell(value):
    return "–" if value is None else f"{value:.1f}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--orpose", default=os.path.join(ROOT, "build", "bin", "orpose"))
    parser.add_argument("--set-name", choices=sorted(SETS), action="append")
    parser.add_argument("--reuse", action="store_true")
    args = parser.parse_args()
    os.chdir(ROOT)
    for dataset, sim_config in DATASETS.items():
        if not os.path.exists(dataset):
            os.makedirs("data", exist_ok=True)
            subprocess.run([args.orpose, "synth", "--config", sim_config, "--out", dataset],
                           check=True, stdout=subprocess.DEVNULL)
    for name in args.set_name or sorted(SETS):
        print(f"\n### MPJPE (mm), set `{name}`\n")
        print("| run | " + " | ".join(GROUPS) + " | ms/frame |")
        print("|---" * (len(GROUPS) + 2) + "|")
        for label, config in SETS[name]:
            metrics = run(args.orpose, config, args.reuse)
            times = metrics["time_ms_per_frame"]
            row = [cell(metrics["mpjpe_mm"][g]) for g in GROUPS]
            print(f"| {label} | " + " | ".join(row) + f" | {times['total']:.2f} |")
            sys.stdout.flush()


if __name__ == "__main__":
    main()
