#!/usr/bin/env bash
# The README's main job: set up, then reproduce the paper on the planar arm and
# the Baxter. Writes results/report.md and its figures. Extra arguments go to
# `python -m marl_ik_cpp reproduce` (e.g. --quick, --backend ray).
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
bash scripts/setup.sh
"$PYTHON" -m marl_ik_cpp reproduce --out results "$@"
echo "report: $(pwd)/results/report.md"
