#!/usr/bin/env bash
# Installs the Debian packages the project builds, tests and runs with.
# Idempotent and quiet when everything is already there.
set -euo pipefail

packages=(
  build-essential cmake
  libeigen3-dev libcgal-dev libosd-dev libmetis-dev
  libsuitesparse-dev  # CHOLMOD, for benchmarks/solver_comparison_benchmark alone
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
  python3-scipy  # the evidence's search for the best interpolation scheme (evidence/interpolation_bound.py)
  googletest libgtest-dev libbenchmark-dev
  clang libclang-rt-dev llvm
  blender xvfb xauth patchelf
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "Installing missing Debian packages: ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
