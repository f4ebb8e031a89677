#!/usr/bin/env bash
# The README's test command: the size limits (scripts/check_size.py: files under
# 500 lines, functions under 80), set up, then every test, ctest (C++) and pytest (Python).
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
JOBS=${JOBS:-2}
"$PYTHON" scripts/check_size.py
bash scripts/setup.sh
cmake -S . -B build/ctest -G Ninja -DCMAKE_BUILD_TYPE=Release -DMARL_IK_BUILD_TESTS=ON
cmake --build build/ctest -j "$JOBS"
ctest --test-dir build/ctest --output-on-failure -j "$JOBS"
"$PYTHON" -m pytest -q
