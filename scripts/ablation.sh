#!/usr/bin/env bash
# The paper's ablation tables on the simulated Total Capture-like data: installs what is
# missing and builds the CLI (scripts/common.sh), then runs scripts/ablation.py with the
# arguments given here (e.g. --frames-step 10; see scripts/ablation.py --help).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
cd "$ORPOSE_ROOT"
orpose_install_dependencies
orpose_build --target orpose
exec "$PYTHON" scripts/ablation.py --orpose "$BUILD_DIR/bin/orpose" "$@"
