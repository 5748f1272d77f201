#!/usr/bin/env bash
# Installs every build, test and runtime dependency: Debian 12's packages, and
# the npm packages of report.html's splat viewer (pinned, integrity-checked).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build git pkg-config ca-certificates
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

# The report's splat viewer (colmap_ext/exe/report_viewer): Spark and three.js, bundled at build
# time by esbuild, and playwright-core, which drives Debian's chromium in the viewer's test.
# `npm ci` installs exactly package-lock.json's versions and checks each tarball against its
# sha512 integrity there; no package's install script runs.
if ! command -v npm >/dev/null; then
  echo "== install_deps: apt-get install nodejs npm"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends nodejs npm >/dev/null
fi
VIEWER_DIR="$(cd "$(dirname "$0")/.." && pwd)/colmap_ext/exe/report_viewer"
echo "== install_deps: npm ci ($VIEWER_DIR)"
npm ci --prefix "$VIEWER_DIR" --ignore-scripts --no-audit --no-fund --loglevel=error
echo "== install_deps: done"
