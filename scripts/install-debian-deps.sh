#!/usr/bin/env bash
# Installs the Debian packages the C++ core builds against, if any is missing.
# Needs root (or sudo). Safe to run again: it does nothing when all are present.
set -euo pipefail
packages=(build-essential libeigen3-dev liborocos-kdl-dev liburdfdom-dev libkdl-parser-dev
          libgtest-dev libbenchmark-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "Debian packages: all present"
  exit 0
fi
echo "Debian packages: installing ${missing[*]}"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
