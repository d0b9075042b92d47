#!/usr/bin/env bash
# Installs what Glossa needs on Debian 12, then configures and builds it (Release) in build/release.
# As root it installs missing Debian packages itself; otherwise it prints the exact apt-get line and stops.
# Sourced by quickstart.sh and test.sh; can also be run alone. Environment:
#   GLOSSA_BUILD_DIR   build folder (default build/release)
#   GLOSSA_CMAKE_ARGS  extra arguments for cmake's configure step
set -euo pipefail

GLOSSA_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# libopenblas0-serial becomes the system libblas.so.3 (Debian alternatives): CHOLMOD's supernodal kernels
# are dense BLAS calls, 4-5x faster than with the reference BLAS; the serial build because threads do not pay
# for blocks this small (the pthread build took 11 ms per tongue factorisation against 7-10 ms serial).
GLOSSA_PACKAGES=(g++ make cmake pkg-config libeigen3-dev libsuitesparse-dev libopenblas0-serial libceres-dev
  libfcl-dev libccd-dev libsndfile1-dev libgtest-dev libgmock-dev libbenchmark-dev clang-format)

glossa_install_packages() {
  local missing=()
  for p in "${GLOSSA_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  if [ "$(id -u)" -ne 0 ]; then
    echo "Glossa needs these Debian packages, which are not installed:" >&2
    echo "  sudo apt-get update && sudo apt-get install -y ${missing[*]}" >&2
    echo "Run that (or run this script as root), then run this command again." >&2
    exit 1
  fi
  echo "== installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

# glossa_build DIR [cmake args...]: configure (once) and build everything in DIR.
glossa_build() {
  local dir=$1; shift
  cmake -S "$GLOSSA_ROOT" -B "$dir" -DCMAKE_BUILD_TYPE=Release "$@" ${GLOSSA_CMAKE_ARGS:-}
  cmake --build "$dir" --parallel "$(nproc)"
}

if [ "${BASH_SOURCE[0]}" = "$0" ]; then
  glossa_install_packages
  glossa_build "${GLOSSA_BUILD_DIR:-$GLOSSA_ROOT/build/release}"
fi
