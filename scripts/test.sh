#!/usr/bin/env bash
# The README's test command: set up, then every test, ctest (C++) and pytest (Python).
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
JOBS=${JOBS:-2}
bash scripts/setup.sh
cmake -S . -B build/ctest -G Ninja -DCMAKE_BUILD_TYPE=Release -DMARL_IK_BUILD_TESTS=ON
cmake --build build/ctest -j "$JOBS"
ctest --test-dir build/ctest --output-on-failure -j "$JOBS"
"$PYTHON" -m pytest -q
