#!/usr/bin/env python3
"""The paper's ablation (Tables 1 and 2 of Zhang et al., CVPR 2020) on our simulated data.

Runs the paper's rows (RUNS below: the configs/experiments/ablation_*.yaml configs) as one
`orpose sweep` on the Total Capture-like dataset (made with `orpose synth` when absent), reads
each run's metrics.json and solver_summary.json and writes the two tables, ours beside the
paper's, as Markdown to results/ablation.md (and prints them). The sweep skips runs whose
outputs are complete and match their config, so a second call only rebuilds the tables.

  scripts/ablation.py                       # every frame
  scripts/ablation.py --frames-step 10      # every 10th frame (quicker)
  scripts/ablation.py --set fusion.stride=2 # extra overrides (the SN rows have no fusion)

Standard library only; run with Debian's python3 (PYTHON=${PYTHON:-/usr/bin/python3}).
"""

import argparse
import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

GROUPS = ["Hip", "Knee", "Ankle", "Shoulder", "Elbow", "Wrist", "Mean (Six)", "Others",
          "Mean (All)"]
THRESHOLDS = ["1/2", "1/6", "1/12"]

# Table 1 of the paper: PCKh@t on Total Capture, per group.
PAPER_PCKH = {
    "SN": {
        "1/2": [99.3, 98.3, 98.5, 98.4, 96.2, 95.3, 97.7, 99.5, 98.1],
        "1/6": [97.5, 92.3, 92.5, 78.3, 80.8, 80.0, 86.9, 95.4, 89.1],
        "1/12": [87.6, 67.0, 68.6, 47.4, 50.0, 49.3, 61.7, 78.1, 65.8],
    },
    "ORN same-view": {
        "1/2": [99.4, 99.0, 98.8, 98.5, 97.7, 96.7, 98.3, 99.5, 98.6],
        "1/6": [97.2, 94.0, 93.3, 78.1, 83.5, 82.0, 88.0, 95.4, 89.9],
        "1/12": [81.2, 70.1, 68.0, 43.9, 51.6, 50.1, 60.8, 78.1, 65.2],
    },
    "ORN cross-view": {
        "1/2": [99.6, 99.2, 99.0, 98.9, 98.0, 97.4, 98.7, 99.5, 98.9],
        "1/6": [97.7, 94.8, 94.2, 81.1, 84.7, 83.6, 89.3, 95.4, 90.9],
        "1/12": [85.3, 71.6, 70.6, 47.7, 53.2, 51.9, 63.4, 78.1, 67.1],
    },
}

# Table 2 of the paper: MPJPE (mm) on Total Capture, per group.
PAPER_MPJPE = {
    "SN + PSM": [17.2, 35.7, 41.2, 50.5, 54.8, 56.8, 37.1, 20.3, 28.3],
    "ORN + PSM": [17.4, 29.9, 35.2, 49.6, 44.2, 45.1, 32.8, 20.4, 25.4],
    "SN + ORPSM": [18.3, 25.8, 34.0, 44.8, 44.2, 49.8, 32.1, 19.9, 25.5],
    "ORN + ORPSM": [18.5, 24.2, 30.1, 44.8, 40.7, 43.4, 30.2, 19.8, 24.6],
    "ORN + ORPSM → ceres_refine": None,
}

# name: (config, uses ORN fusion)
RUNS = {
    "sn_psm": ("configs/experiments/ablation_sn_psm.yaml", False),
    "sn_orpsm": ("configs/experiments/ablation_sn_orpsm.yaml", False),
    "orn_same": ("configs/experiments/ablation_orn_same.yaml", True),
    "orn_psm": ("configs/experiments/ablation_orn_psm.yaml", True),
    "orn_orpsm": ("configs/experiments/ablation_orn_orpsm.yaml", True),
}


def fail(message):
    print(f"ablation.py: {message}", file=sys.stderr)
    sys.exit(2)


def run(command):
    print("+ " + " ".join(command), flush=True)
    completed = subprocess.run(command, cwd=ROOT)
    if completed.returncode != 0:
        fail(f"command failed with exit code {completed.returncode}: {' '.join(command)}")


def read_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError) as error:
        fail(f"cannot read {path}: {error}")


def table_row(table, what):
    """A metrics.json group table (keyed by the nine groups) as a list; None for null."""
    if not isinstance(table, dict):
        fail(f"{what}: expected an object keyed by the groups, found {type(table).__name__}")
    missing = [g for g in GROUPS if g not in table]
    if missing:
        fail(f"{what}: missing groups {missing}")
    return [table[g] for g in GROUPS]


def fmt(value):
    return "–" if value is None else f"{value:.1f}"


def markdown_row(cells):
    return "| " + " | ".join(cells) + " |"


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--orpose", default=os.path.join(ROOT, "build", "bin", "orpose"))
    parser.add_argument("--data", default="data/tc_like.h5")
    parser.add_argument("--sim-config", default="configs/sim/totalcapture_like.yaml")
    parser.add_argument("--frames-step", type=int, default=1)
    parser.add_argument("--frames-count", type=int, default=-1)
    parser.add_argument("--results", default="results/ablation",
                        help="directory of the runs (one sub-directory each)")
    parser.add_argument("--out", default="results/ablation.md")
    parser.add_argument("--threads", type=int, default=0, help="per run; 0: every core")
    parser.add_argument("--set", action="append", default=[], dest="orn_overrides",
                        help="extra --set for every run, e.g. fusion.stride=2 (fusion options "
                             "do nothing in the SN rows, whose fusion is none)")
    args = parser.parse_args()
    if args.frames_step < 1:
        fail(f"--frames-step: expected an integer >= 1, found {args.frames_step}")

    orpose = args.orpose
    if not (os.path.isfile(orpose) and os.access(orpose, os.X_OK)):
        fail(f"no orpose binary at {orpose}; build it first (cmake --build build --target orpose)")
    data = args.data if os.path.isabs(args.data) else os.path.join(ROOT, args.data)
    if not os.path.exists(data):
        os.makedirs(os.path.dirname(data), exist_ok=True)
        run([orpose, "synth", "--config", args.sim_config, "--out", args.data])

    command = [orpose, "sweep"]
    for config, _ in RUNS.values():
        command += ["--config", config]
    command += ["--set", f"dataset={args.data}",
                "--set", f"frames.step={args.frames_step}",
                "--set", f"frames.count={args.frames_count}",
                "--out", args.results, "--threads", str(args.threads)]
    for override in args.orn_overrides:
        command += ["--set", override]
    started = time.time()
    run(command)
    print(f"  sweep: {time.time() - started:.0f} s", flush=True)
    metrics, summaries = {}, {}
    for name, (config, _) in RUNS.items():
        # orpose sweep writes each config's run (no grid) into <results>/<config name>/base.
        out_dir = os.path.join(args.results, os.path.splitext(os.path.basename(config))[0], "base")
        metrics[name] = read_json(os.path.join(ROOT, out_dir, "metrics.json"))
        summaries[name] = read_json(os.path.join(ROOT, out_dir, "solver_summary.json"))

    def stage_mpjpe(run_name, stage):
        for entry in summaries[run_name].get("stages", []):
            if entry.get("stage") == stage:
                return table_row(entry.get("mpjpe_mm"), f"{run_name}/solver_summary.json {stage}")
        fail(f"{run_name}/solver_summary.json: no stage '{stage}'")

    def last_mpjpe(run_name):
        return table_row(metrics[run_name]["mpjpe_mm"], f"{run_name}/metrics.json mpjpe_mm")

    def pckh(run_name, threshold):
        return table_row(metrics[run_name]["pckh"][threshold],
                         f"{run_name}/metrics.json pckh {threshold}")

    frames = metrics["sn_psm"].get("frames")
    lines = []
    lines.append("# The paper's ablation on the simulated Total Capture-like data")
    lines.append("")
    lines.append(f"Dataset `{args.data}` (`{args.sim_config}`), {frames} frames "
                 f"(every {args.frames_step}. frame), written by `scripts/ablation.py`. "
                 "\"ours\" rows are measured here; \"paper\" rows are Zhang et al. (CVPR 2020) on "
                 "the real Total Capture (ResNet-50 SimpleNet heatmaps, trained ORN).")
    if args.orn_overrides:
        lines.append("")
        lines.append("Runs with overrides: " + ", ".join(f"`{o}`" for o in args.orn_overrides))
    lines.append("")
    lines.append("## Table 1: 2D PCKh@t (%) of the heatmaps entering the solvers")
    lines.append("")
    lines.append(markdown_row(["Method", "PCKh@", *GROUPS, "source"]))
    lines.append("|" + "---|" * (len(GROUPS) + 3))
    table1_runs = [("SN", "sn_psm"), ("ORN same-view", "orn_same"), ("ORN cross-view", "orn_psm")]
    for threshold in THRESHOLDS:
        for label, run_name in table1_runs:
            lines.append(markdown_row([label, threshold,
                                       *[fmt(v) for v in pckh(run_name, threshold)], "ours"]))
            lines.append(markdown_row([label, threshold,
                                       *[fmt(v) for v in PAPER_PCKH[label][threshold]], "paper"]))
    lines.append("")
    lines.append("## Table 2: 3D MPJPE (mm)")
    lines.append("")
    lines.append(markdown_row(["2D + 3D", *GROUPS, "source"]))
    lines.append("|" + "---|" * (len(GROUPS) + 2))
    table2 = [
        ("SN + PSM", last_mpjpe("sn_psm")),
        ("ORN + PSM", last_mpjpe("orn_psm")),
        ("SN + ORPSM", last_mpjpe("sn_orpsm")),
        ("ORN + ORPSM", stage_mpjpe("orn_orpsm", "orpsm")),
        ("ORN + ORPSM → ceres_refine", last_mpjpe("orn_orpsm")),
    ]
    for label, row in table2:
        lines.append(markdown_row([label, *[fmt(v) for v in row], "ours"]))
        paper = PAPER_MPJPE[label]
        lines.append(markdown_row([label, *([fmt(v) for v in paper] if paper else
                                            ["–"] * len(GROUPS)), "paper"]))
    lines.append("")
    lines.append("## Time per frame (ms, this machine)")
    lines.append("")
    lines.append(markdown_row(["run", "fusion", "stages", "total"]))
    lines.append("|---|---|---|---|")
    for name in RUNS:
        times = metrics[name].get("time_ms_per_frame", {})
        stages = ", ".join(f"{k} {v:.1f}" for k, v in times.items()
                           if k not in ("read", "fusion", "total") and v is not None)
        lines.append(markdown_row([name, fmt(times.get("fusion")), stages, fmt(times.get("total"))]))
    text = "\n".join(lines) + "\n"

    out = args.out if os.path.isabs(args.out) else os.path.join(ROOT, args.out)
    os.makedirs(os.path.dirname(out), exist_ok=True)
    temporary = out + f".tmp-{os.getpid()}"
    with open(temporary, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(temporary, out)
    print(text)
    print(f"written to {args.out}")


if __name__ == "__main__":
    main()
