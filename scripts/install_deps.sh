#!/usr/bin/env bash
# Installs every build, test and runtime dependency from Debian 12's packages.
set -euo pipefail

PACKAGES=(
  build-essential cmake git pkg-config ca-certificates
  colmap
  libeigen3-dev libceres-dev libfaiss-dev
  libboost-graph-dev libboost-program-options-dev
  libsqlite3-dev libvlfeat-dev libstb-dev
  libgoogle-glog-dev libgflags-dev libgtest-dev libgmock-dev
  libjpeg-dev libpng-dev nlohmann-json3-dev
  python3 python3-numpy
  imagemagick
  chromium
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install_deps.sh: run as root or install sudo" >&2; exit 1; }
  SUDO=sudo
fi

echo "== install_deps: apt-get update"
$SUDO apt-get update -qq
echo "== install_deps: apt-get install ${#PACKAGES[@]} packages"
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${PACKAGES[@]}" >/dev/null
echo "== install_deps: done"
