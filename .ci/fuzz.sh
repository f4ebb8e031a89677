#!/usr/bin/env bash
# libFuzzer runs of the fuzz targets in tests/fuzz (docs/reliability.md):
#   fuzz_urdf  Robot::from_urdf_string on arbitrary URDF text
#   fuzz_cli   the marl_ik argument parser, robot specs and the target-file reader
#   fuzz_solver  the solver-file loader (Solver::from_json, what Solver::load parses)
# Built by Debian's clang in build/fuzz, the core included (a clang-built copy
# of marl_ik_core), with -fsanitize=fuzzer,address,undefined. Each target runs
# for FUZZ_SECONDS (default and CI maximum 60) from the seed corpus in
# tests/fuzz/corpus/<target>/; new inputs go to build/fuzz/work/<target>/, any
# finding to build/fuzz/findings/. Exits non-zero if either target finds
# anything (crash, sanitizer report, leak, timeout > 5 s per input, out of memory).
# Environment: JOBS (default 2), FUZZ_SECONDS, MARL_IK_CMAKE_ARGS (extra CMake
# arguments, split at spaces).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
jobs=${JOBS:-2}
seconds=${FUZZ_SECONDS:-60}
read -r -a extra_cmake <<< "${MARL_IK_CMAKE_ARGS:-}"
generator=()
if command -v ninja >/dev/null; then generator=(-G Ninja); fi

source .ci/lib.sh  # bounded SECONDS COMMAND... (the cd above put us at the repository root)

apt_install() {
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "fuzz.sh: installing Debian's $*"
  [ -n "${apt_updated:-}" ] || { $sudo apt-get update -qq; apt_updated=1; }
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "$@"
}

# --- Debian's clang and its sanitizer/libFuzzer runtimes ---------------------
# Debian 12 ships clang 14; the runtimes (libclang_rt.fuzzer, .asan, ...) are in
# libclang-rt-<major>-dev, which clang only recommends.
if ! command -v clang++ >/dev/null; then apt_install clang; fi
clang_major=$(clang++ -dumpversion | cut -d. -f1)
fuzzer_rt="$(clang++ -print-resource-dir)/lib/linux/libclang_rt.fuzzer-x86_64.a"
if [ ! -f "$fuzzer_rt" ]; then apt_install "libclang-rt-${clang_major}-dev"; fi
clang++ --version | head -n 1

# --- build ---------------------------------------------------------------------
start=$SECONDS
dir=build/fuzz
san="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all"
# fuzzer-no-link: the core gets libFuzzer's coverage instrumentation too; only
# the fuzz_* programs link libFuzzer's main (tests/fuzz/CMakeLists.txt).
bounded 300 cmake -S . -B "$dir" "${generator[@]}" \
  -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" \
  -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link $san" -DCMAKE_EXE_LINKER_FLAGS="$san" \
  -DMARL_IK_BUILD_TESTS=OFF -DMARL_IK_BUILD_PYTHON=OFF -DMARL_IK_BUILD_APPS=OFF \
  -DMARL_IK_BUILD_FUZZERS=ON "${extra_cmake[@]}"
bounded 900 cmake --build "$dir" -j "$jobs" --target fuzz_urdf fuzz_cli fuzz_solver
echo "fuzz.sh: built in $((SECONDS - start))s"

# --- run -----------------------------------------------------------------------
export ASAN_OPTIONS="detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
failed=()
for target in urdf cli solver; do
  work="$dir/work/$target"
  findings="$dir/findings"
  mkdir -p "$work" "$findings"
  lsan=""
  # urdfdom's leak on looped URDFs, and only that: tests/fuzz/lsan.supp.
  [ "$target" != urdf ] || lsan="suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0"
  echo "== fuzz_$target: ${seconds}s"
  rc=0
  # libFuzzer adds new inputs to the first folder ($work) and only reads the seeds.
  LSAN_OPTIONS="$lsan" bounded $((seconds + 120)) "$dir/tests/fuzz/fuzz_$target" \
    -max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 -max_len=8192 \
    -dict="tests/fuzz/$target.dict" -artifact_prefix="$findings/$target-" \
    -print_final_stats=1 -close_fd_mask=1 \
    "$work" "tests/fuzz/corpus/$target" > "$dir/fuzz_$target.log" 2>&1 || rc=$?
  grep -E "^(INFO: Seed|INFO: seed corpus|Done|#[0-9]+.*DONE)|stat::number_of_executed_units|stat::new_units_added|stat::peak_rss_mb|ERROR|SUMMARY|Test unit written" \
    "$dir/fuzz_$target.log" || true
  if [ "$rc" -ne 0 ]; then
    echo "fuzz.sh: fuzz_$target found something (exit $rc); the log is $dir/fuzz_$target.log:" >&2
    tail -n 60 "$dir/fuzz_$target.log" >&2
    echo "fuzz.sh: save the input under tests/fuzz/regressions/$target/ (see its README.md)" >&2
    failed+=("fuzz_$target")
  fi
done

echo "fuzz.sh: done in $((SECONDS - start))s"
if [ "${#failed[@]}" -ne 0 ]; then
  echo "fuzz.sh: findings in ${failed[*]}; inputs in $dir/findings/" >&2
  exit 1
fi
echo "fuzz.sh: no finding"
