#!/usr/bin/env bash
# Installs the dependencies, builds, and runs every test (CTest). GPU tests skip
# themselves without a device; tests on ../shared/data skip when it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh
echo "== test: ctest"
cd "${BUILD_DIR:-build}"
ctest --output-on-failure -j"${JOBS:-2}" --timeout 1500
