#!/usr/bin/env bash
# The reliability checks of docs/reliability.md, in order: sanitizers.sh
# (ASan + UBSan, then TSan), valgrind.sh (memcheck), fuzz.sh (libFuzzer, 60 s a
# target). Runs all three even if one fails, then exits non-zero if any
# failed. Each check bounds its own steps; this script bounds each check as a
# whole too (20 + 10 + 15 minutes at most), so that a run stays far inside CI's
# 90 minutes; from clean on 2 cores the three take about 8 minutes.
# Environment: JOBS, FUZZ_SECONDS and MARL_IK_CMAKE_ARGS pass through.
set -euo pipefail
cd "$(dirname "$0")/.."

start=$SECONDS
declare -A limits=([sanitizers]=1200 [valgrind]=600 [fuzz]=900)
failed=()
for check in sanitizers valgrind fuzz; do
  began=$SECONDS
  echo "=== checks.sh: $check.sh"
  rc=0
  timeout --kill-after=30 "${limits[$check]}" bash ".ci/$check.sh" || rc=$?
  if [ "$rc" -eq 0 ]; then
    echo "=== checks.sh: $check.sh passed in $((SECONDS - began))s"
  else
    [ "$rc" -ne 124 ] || echo "checks.sh: $check.sh timed out after ${limits[$check]}s" >&2
    echo "=== checks.sh: $check.sh FAILED (exit $rc) in $((SECONDS - began))s" >&2
    failed+=("$check.sh")
  fi
done
if [ "${#failed[@]}" -ne 0 ]; then
  echo "=== checks.sh: failed: ${failed[*]}; total $((SECONDS - start))s" >&2
  exit 1
fi
echo "=== checks.sh: all checks passed in $((SECONDS - start))s"
