#!/usr/bin/env bash
# Installs what Tandem needs on Debian 12, idempotently: the Debian packages for building and
# running, and a Python virtual environment in .venv: with --tools the packages of the tools in
# tools/ (requirements-tools.txt: LCM's Python bindings, numpy, matplotlib, Pinocchio, PyYAML),
# with --test those and the test-only ones (requirements-test.txt). --fuzz adds clang, libFuzzer
# and clang's sanitizer runtimes (the fuzz preset, scripts/fuzz.sh) and makes no venv; gcc's ASan,
# UBSan and TSan runtimes (the debug and tsan presets) come with build-essential.
# Usage: scripts/setup.sh [--tools | --test | --fuzz]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
mode=${1:-}
if [[ $# -gt 1 || ! $mode =~ ^(|--tools|--test|--fuzz)$ ]]; then
  echo "usage: scripts/setup.sh [--tools | --test | --fuzz]" >&2
  exit 2
fi

packages=(build-essential cmake ninja-build pkg-config git
  libeigen3-dev liburdfdom-dev liburdfdom-tools libconsole-bridge-dev
  coinor-libipopt-dev libopenblas-dev libsundials-dev liblcm-dev liblcm-bin libglib2.0-dev
  liboctomap-dev libdynamicedt3d-dev libyaml-cpp-dev libssl-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-venv python3-yaml iproute2 util-linux clang-format)
# clang's OpenMP (libomp) because SUNDIALS' CMake package asks for OpenMP.
if [[ $mode == --fuzz ]]; then
  packages+=(clang libfuzzer-14-dev libclang-rt-14-dev libomp-14-dev)
fi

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

if [[ $mode =~ ^(--tools|--test)$ ]]; then
  venv="$root/.venv"
  stamp="$venv/.requirements"
  # The stamp holds the requirements installed: the tools' alone, or the tools' and the tests'. A
  # test venv has all the tools need; a tools-only venv is completed when --test is asked.
  tools=$(cat "$root/scripts/requirements-tools.txt")
  tests=$(cat "$root/scripts/requirements-tools.txt" "$root/scripts/requirements-test.txt")
  if [[ $mode == --test ]]; then
    requirements="$root/scripts/requirements-test.txt" wanted=$tests
  else
    requirements="$root/scripts/requirements-tools.txt" wanted=$tools
  fi
  installed=$(cat "$stamp" 2>/dev/null || true)
  if [[ ! -x $venv/bin/python ]] ||
    { [[ $installed != "$wanted" ]] && [[ $mode == --test || $installed != "$tests" ]]; }; then
    echo "setup: preparing $venv ($mode)"
    python3 -m venv "$venv"
    "$venv/bin/pip" install -q --disable-pip-version-check -r "$requirements"
    printf '%s' "$wanted" >"$stamp"
  fi
fi
