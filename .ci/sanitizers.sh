#!/usr/bin/env bash
# Sanitizer builds of the C++ tests (docs/reliability.md):
#  1. build/asan: every C++ test (GoogleTest suites, the marl_ik command-line
#     tests, the fuzz corpus replays) built by gcc with AddressSanitizer (with
#     LeakSanitizer) and UndefinedBehaviorSanitizer, any report fatal, run by ctest;
#  2. build/tsan: a ThreadSanitizer build of the suites that start threads
#     (TSAN_TESTS: solve_many, solve_sequence, reach batches, the busy-solver
#     checks, the command line), run once: first the threaded solver tests by
#     name (solve_many, stop flag set from another thread), then those suites
#     whole, then an 8-thread `marl_ik sweep`. The other suites start no thread:
#     TSan has nothing to see there, and building them took as long again.
# Every step is bounded by `timeout`. Environment: JOBS (default 2),
# MARL_IK_CMAKE_ARGS (extra CMake arguments, split at spaces).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
jobs=${JOBS:-2}
read -r -a extra_cmake <<< "${MARL_IK_CMAKE_ARGS:-}"
generator=()
if command -v ninja >/dev/null; then generator=(-G Ninja); fi

source .ci/lib.sh  # bounded SECONDS COMMAND... (the cd above put us at the repository root)

# configure DIR FLAGS [CMAKE ARGS...]: a Debug build with asserts on (Eigen's
# index checks included), -O1 so that the sanitized tests stay fast.
configure() {
  local dir=$1 flags=$2
  shift 2
  bounded 300 cmake -S . -B "$dir" "${generator[@]}" \
    -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" \
    -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" \
    -DCMAKE_SHARED_LINKER_FLAGS="$flags" \
    -DMARL_IK_BUILD_PYTHON=OFF -DMARL_IK_BUILD_APPS=ON "$@" "${extra_cmake[@]}"
}

start=$SECONDS

# --- 1. AddressSanitizer + UndefinedBehaviorSanitizer, all C++ tests ---------
echo "== ASan + UBSan: build/asan"
configure build/asan "-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all" \
  -DMARL_IK_BUILD_TESTS=ON
export ASAN_OPTIONS="detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
bounded 900 cmake --build build/asan -j "$jobs"
failed=()
if bounded 600 ctest --test-dir build/asan --output-on-failure -j "$jobs" --timeout 300; then
  echo "== ASan + UBSan: passed ($((SECONDS - start))s so far)"
else
  echo "== ASan + UBSan: FAILED; the reports are above ($((SECONDS - start))s so far)" >&2
  failed+=("ASan+UBSan")
fi
unset ASAN_OPTIONS UBSAN_OPTIONS

# --- 2. ThreadSanitizer: the C++ tests once, and an 8-thread sweep -----------
echo "== TSan: build/tsan"
configure build/tsan "-fsanitize=thread" -DMARL_IK_BUILD_TESTS=ON
# The test suites whose code or tests start threads (grep -l 'std::thread\|solve_many\|threads'
# tests/cpp/*.cpp; cpp/src: solver.cpp, sequence.cpp, reach_task.cpp).
TSAN_TESTS=(test_solver test_solver_file test_reach_task test_task test_continuum test_cli)
bounded 900 cmake --build build/tsan -j "$jobs" --target marl_ik "${TSAN_TESTS[@]}"
# KDL, urdfdom and console_bridge are Debian's uninstrumented builds. Every
# suppression in .ci/tsan.supp must be documented there and in docs/reliability.md.
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:report_signal_unsafe=1:suppressions=$root/.ci/tsan.supp"
# First the tests that start threads (solve_many on 1, 2 and 0 = all cores,
# a stop flag set from another thread), by name so that the log shows them;
# then the TSAN_TESTS suites whole and the command-line checks (cli_*: the
# 2-thread `marl_ik sweep` among them).
tsan_ok=1
bounded 600 build/tsan/tests/cpp/test_solver --gtest_filter='*SolveMany*:*Thread*:*thread*:*StopFlag*' ||
  tsan_ok=0
for suite in "${TSAN_TESTS[@]}"; do
  (cd build/tsan/tests/cpp && bounded 600 "./$suite" --gtest_brief=1) || tsan_ok=0  # where ctest runs it
done
bounded 300 ctest --test-dir build/tsan --output-on-failure -j "$jobs" --timeout 300 -R '^cli_' || tsan_ok=0
# solve_many through the executable: 8 workers sharing one Robot and Solver.
targets=build/tsan/tsan_targets.csv
{
  echo "x,y"
  for i in $(seq 0 15); do echo "0.$((i % 8 + 1)),-0.$((15 - i % 9))"; done
} > "$targets"
bounded 300 build/tsan/marl_ik sweep --robot planar --targets "$targets" \
  --out build/tsan/tsan_sweep.csv --threads 8 --episodes 100 || tsan_ok=0
unset TSAN_OPTIONS
if [ "$tsan_ok" -eq 1 ]; then
  echo "== TSan: passed"
else
  echo "== TSan: FAILED; the reports are above" >&2
  failed+=("TSan")
fi

if [ "${#failed[@]}" -ne 0 ]; then
  echo "sanitizers.sh: FAILED: ${failed[*]} ($((SECONDS - start))s)" >&2
  exit 1
fi
echo "sanitizers.sh: all passed in $((SECONDS - start))s"
