#!/usr/bin/env bash
# Runs a small sharded sweep through a real one-node Slurm cluster (scripts/slurm_local.sh)
# and checks that it equals the same sweep run locally: every run's predictions, and the
# comparison table but for its time column. Called by scripts/test.sh; skips (exit 0) with a
# message when not root or when Slurm is not installed. Needs build/bin/orpose.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
ORPOSE="$BUILD_DIR/bin/orpose"
PYTHON="${PYTHON:-/usr/bin/python3}"

if [ "$(id -u)" -ne 0 ]; then
  echo "test_slurm.sh: skipped: starting a local Slurm cluster needs root"
  exit 0
fi
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  echo "test_slurm.sh: skipped: slurm-wlm and munge are not installed"
  exit 0
fi
[ -x "$ORPOSE" ] || { echo "test_slurm.sh: no $ORPOSE; build first" >&2; exit 1; }

WORK="$(mktemp -d /tmp/orpose-slurm-test.XXXXXX)"
export ORPOSE_SLURM_DIR="$WORK/cluster"
cleanup() { "$ROOT/scripts/slurm_local.sh" stop || true; rm -rf "$WORK"; }
trap cleanup EXIT
eval "$("$ROOT/scripts/slurm_local.sh" start)"

cd "$ROOT"
"$ORPOSE" synth --config configs/sim/builtin.yaml --out "$WORK/builtin.h5" >/dev/null
SWEEP=(--config configs/experiments/demo.yaml --grid 'pipeline[1].bins=[8,12]'
       --set 'frames={count: 24}' --data "$WORK/builtin.h5")
"$ORPOSE" sweep "${SWEEP[@]}" --out "$WORK/local" --threads 1 2>/dev/null
"$ORPOSE" sweep "${SWEEP[@]}" --out "$WORK/slurm" --emit slurm --shards 2 --slurm_cpus 1 \
  --slurm_time 0:10:00
sbatch --quiet "$WORK/slurm/slurm/sweep.sbatch"
for _ in $(seq 600); do  # up to 5 minutes
  if [ -f "$WORK/slurm/sweep.csv" ] && [ -z "$(squeue -h)" ]; then break; fi
  sleep 0.5
done
if [ ! -f "$WORK/slurm/sweep.csv" ]; then
  echo "test_slurm.sh: FAILED: no sweep.csv from the Slurm jobs; logs:" >&2
  tail -n 20 "$WORK"/slurm/slurm/logs/* >&2 || true
  exit 1
fi
"$PYTHON" - "$WORK/local" "$WORK/slurm" <<'PY'
import csv, glob, os, sys
import h5py, numpy as np
local, slurm = sys.argv[1], sys.argv[2]
def table(d):
    with open(os.path.join(d, "sweep.csv")) as f:
        return [{k: v for k, v in row.items() if k != "ms/frame"} for row in csv.DictReader(f)]
assert table(local) == table(slurm), "sweep.csv differs (besides ms/frame)"
runs = sorted(glob.glob(os.path.join(local, "demo", "*")))
assert len(runs) == 2, runs
for run in runs:
    other = os.path.join(slurm, "demo", os.path.basename(run))
    with h5py.File(os.path.join(run, "predictions.h5")) as a, \
         h5py.File(os.path.join(other, "predictions.h5")) as b:
        for key in ("joints_mm", "confidence", "frames/frame_index"):
            assert np.array_equal(a[key][()], b[key][()], equal_nan=True), (run, key)
print(f"test_slurm.sh: OK: the sweep through Slurm ({len(runs)} runs x 2 shards, merged) "
      "equals the local sweep")
PY
