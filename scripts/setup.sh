#!/usr/bin/env bash
# Installs what Tandem needs on Debian 12, idempotently: the Debian packages for building and
# running, and (with --test) a Python virtual environment in .venv with the test-only packages
# (Pinocchio as an independent reference, example-robot-data's URDFs, LCM's Python bindings).
# Usage: scripts/setup.sh [--test]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)

packages=(build-essential cmake ninja-build pkg-config git
  libeigen3-dev liburdfdom-dev liburdfdom-tools libconsole-bridge-dev
  coinor-libipopt-dev libsundials-dev liblcm-dev liblcm-bin libglib2.0-dev
  liboctomap-dev libdynamicedt3d-dev libyaml-cpp-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-venv iproute2 util-linux clang-format)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
fi

if [[ ${1:-} == --test ]]; then
  venv="$root/.venv"
  requirements="$root/scripts/requirements-test.txt"
  stamp="$venv/.requirements"
  if [[ ! -x $venv/bin/python ]] || ! cmp -s "$requirements" "$stamp"; then
    echo "setup: preparing $venv"
    python3 -m venv "$venv"
    "$venv/bin/pip" install -q --disable-pip-version-check -r "$requirements"
    cp "$requirements" "$stamp"
  fi
fi
