#!/usr/bin/env bash
# valgrind memcheck of short runs of the marl_ik executable (docs/reliability.md):
# a Baxter solve (URDF parsing, kdl_parser, the learner), a planar solve, a
# 2-thread planar sweep (solve_many, the CSV reader and the atomic file
# write), a solve on a URDF file, and two error exits (a malformed URDF, a
# bad CSV). Every run must end with zero memcheck errors: invalid reads or
# writes, uninitialised values, bad frees, and definite or possible leaks.
# The build is build/valgrind (RelWithDebInfo: the code CI ships, with line
# numbers). Every step is bounded by `timeout`. Environment: JOBS (default 2),
# MARL_IK_CMAKE_ARGS (extra CMake arguments, split at spaces).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${JOBS:-2}
read -r -a extra_cmake <<< "${MARL_IK_CMAKE_ARGS:-}"
generator=()
if command -v ninja >/dev/null; then generator=(-G Ninja); fi

source .ci/lib.sh  # bounded SECONDS COMMAND... (the cd above put us at the repository root)

if ! command -v valgrind >/dev/null; then
  echo "valgrind.sh: installing Debian's valgrind"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends valgrind
fi

start=$SECONDS
dir=build/valgrind
bounded 300 cmake -S . -B "$dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DMARL_IK_BUILD_TESTS=OFF -DMARL_IK_BUILD_PYTHON=OFF -DMARL_IK_BUILD_APPS=ON "${extra_cmake[@]}"
bounded 600 cmake --build "$dir" -j "$jobs" --target marl_ik
exe="$dir/marl_ik"

# Inputs for the runs below.
printf 'x,y\n0.5,0.3\n-0.4,0.6\n0.0,-0.8\n0.7,0.1\n' > "$dir/targets.csv"
printf 'x,y\n0.5,0.3\n0.4,abc\n' > "$dir/bad_targets.csv"
cp tests/fuzz/corpus/urdf/planar_2dof.urdf "$dir/arm.urdf"
printf '<robot name="broken"><link name="base"/><joint name="j" type="revolute">\n' > "$dir/broken.urdf"

# memcheck EXPECTED_EXIT NAME ARGS...: `marl_ik ARGS` under memcheck exits with
# EXPECTED_EXIT and memcheck reports "ERROR SUMMARY: 0 errors". Memcheck's own
# exit code for errors is 99, not 1: marl_ik itself exits with 1 on an internal
# error and with 2 on bad input, and the log must tell the three apart.
# --errors-for-leak-kinds=definite,possible (the default, spelt out) makes a
# leak an error; "still reachable" blocks (static data freed by the OS at
# exit) are not errors. No suppressions are used.
memcheck() {
  local expected=$1 name=$2 rc=0
  shift 2
  echo "== memcheck: $name"
  bounded 600 valgrind --tool=memcheck --error-exitcode=99 --leak-check=full \
    --errors-for-leak-kinds=definite,possible --show-leak-kinds=definite,possible \
    --track-origins=yes --num-callers=30 --log-file="$dir/memcheck-$name.log" \
    "$exe" "$@" || rc=$?
  grep -E "ERROR SUMMARY|definitely lost|possibly lost" "$dir/memcheck-$name.log" || true
  if [ "$rc" -ne "$expected" ] || ! grep -q "ERROR SUMMARY: 0 errors" "$dir/memcheck-$name.log"; then
    echo "valgrind.sh: '$name' exited with $rc, expected $expected (99: memcheck errors)" >&2
    cat "$dir/memcheck-$name.log" >&2
    return 1
  fi
}

memcheck 0 solve-baxter solve --robot baxter --target 0.6 0.5 0.2 --episodes 5
memcheck 0 solve-planar solve --robot planar --target 0.5 0.3 --episodes 20 --json
memcheck 0 sweep-planar sweep --robot planar --targets "$dir/targets.csv" --out "$dir/sweep_out.csv" \
  --threads 2 --episodes 10
memcheck 0 solve-urdf solve --robot "$dir/arm.urdf" --base base --tip tip --target 0.3 0.2 0 --episodes 5
memcheck 2 error-broken-urdf solve --robot "$dir/broken.urdf" --base base --tip tip --target 0.3 0.2 0
memcheck 2 error-bad-csv sweep --robot planar --targets "$dir/bad_targets.csv" --out "$dir/never.csv"

echo "valgrind.sh: all runs clean in $((SECONDS - start))s"
