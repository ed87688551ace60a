#!/usr/bin/env bash
# Installs every Debian bookworm package hmcl needs to build, test and run its demo.
# Idempotent and non-interactive; run as root (or with sudo available).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev
  libmrpt-poses-dev libmrpt-bayes-dev libmrpt-maps-dev libmrpt-slam-dev libmrpt-containers-dev
  libpcl-dev mpi-default-dev
  libceres-dev
  liburdfdom-dev
  liblcm-dev liblcm-bin liblcm-java libjchart2d-java libglib2.0-dev default-jdk-headless
  liboctomap-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev libcli11-dev
  gnuplot-nox
  iproute2
  clang-14 libclang-rt-14-dev libomp-14-dev   # scripts/fuzz.sh: libFuzzer with ASan+UBSan
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install_deps: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
