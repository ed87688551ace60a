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
  python3-venv chromium
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
else
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "install_deps: installing ${#missing[@]} packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# hmcl-view's Python venv (.venv/, pinned PyPI packages from apps/hmcl-view/requirements.txt).
# Optional: when it cannot be made, the C++ build and tests still run and the viewer tests skip.
# Idempotent: a stamp holding the requirements' checksum skips pip when nothing changed.
# HMCL_VIEWER_VENV=skip leaves it out (scripts/demo.sh: the demo does not need the viewer).
install_viewer_venv() {
  local root venv requirements stamp sum
  root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  venv="${HMCL_VENV:-$root/.venv}"
  if [ "${HMCL_VIEWER_VENV:-}" = skip ]; then
    echo "install_deps: viewer venv $venv skipped (HMCL_VIEWER_VENV=skip); hmcl-view needs it: bash scripts/install_deps.sh"
    return 0
  fi
  requirements="$root/apps/hmcl-view/requirements.txt"
  stamp="$venv/.hmcl-requirements.sha256"
  sum="$(sha256sum "$requirements" | cut -d' ' -f1)"
  if ! { [ -x "$venv/bin/python" ] && [ "$(cat "$stamp" 2>/dev/null)" = "$sum" ]; }; then
    echo "install_deps: making the viewer venv $venv (pinned packages, about 1 GB)"
    if /usr/bin/python3 -m venv "$venv" && "$venv/bin/pip" install -q --disable-pip-version-check -r "$requirements"; then
      echo "$sum" >"$stamp"
    else
      echo "install_deps: WARNING: the viewer venv could not be made; hmcl-view and its tests are unavailable" >&2
      return 0
    fi
  else
    echo "install_deps: viewer venv $venv up to date"
  fi
  # Rerun's viewer sends anonymous usage data unless opted out; a robot's tools should not.
  "$venv/bin/rerun" analytics disable >/dev/null 2>&1 || true
}
install_viewer_venv || true
