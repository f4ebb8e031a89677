# Shared by the .ci/ check scripts; source it, do not run it.

# bounded SECONDS COMMAND...: runs COMMAND, killed after SECONDS; says so if it timed out.
bounded() {
  local seconds=$1 rc=0
  shift
  echo "+ [at most ${seconds}s] $*"
  timeout --kill-after=10 "$seconds" "$@" || rc=$?
  if [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ]; then
    echo "$(basename "$0"): timed out after ${seconds}s: $*" >&2
  fi
  return "$rc"
}
