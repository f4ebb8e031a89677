#!/usr/bin/env bash
# Set-up from nothing on Debian 12: the Debian packages the C++ core builds
# against (only those missing), then the Python package with what the README's
# two commands need: the "all" extra (figures, progress bars, Ray) for
# reproduce, the "test" extra (pytest, hypothesis, pybind11-stubgen, gymnasium,
# pettingzoo, mujoco, example-robot-data) for the tests. Safe to run again; the C++
# build is cached in build/.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
bash scripts/install-debian-deps.sh
# CMake and Ninja come from PyPI (Debian 12's CMake is older than the build needs).
"$PYTHON" -m pip install --quiet --upgrade cmake ninja
"$PYTHON" -m pip install --quiet ".[all,test]"
echo "marl_ik_cpp $("$PYTHON" -c 'import marl_ik_cpp; print(marl_ik_cpp.__version__)') installed; marl_ik is $(command -v marl_ik)"
