#!/usr/bin/env bash
# Configures and builds SalientGS into build/ (override with BUILD_DIR).
# CUDA is used when nvcc is found (SALIENTGS_CUDA=AUTO); extra CMake flags via CMAKE_ARGS.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-2}
if [ -z "${CMAKE_CUDA_COMPILER:-}" ] && ! command -v nvcc >/dev/null && [ -x /usr/local/cuda/bin/nvcc ]; then
  export PATH=/usr/local/cuda/bin:$PATH
fi
echo "== build: configure ($BUILD_DIR)"
mkdir -p "$BUILD_DIR"
# Ninja when installed (install_deps.sh installs it): it schedules the whole graph at once, where
# make waits target by target. A build folder keeps the generator it was configured with.
GENERATOR_ARGS=()
if [ ! -f "$BUILD_DIR/CMakeCache.txt" ] && command -v ninja >/dev/null; then
  GENERATOR_ARGS=(-G Ninja)
fi
# shellcheck disable=SC2086
cmake -S . -B "$BUILD_DIR" "${GENERATOR_ARGS[@]}" -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-} >"$BUILD_DIR/configure.log" 2>&1 \
  || { cat "$BUILD_DIR/configure.log"; exit 1; }
grep -E "SalientGS:" "$BUILD_DIR/configure.log" || true
echo "== build: compile with -j$JOBS"
cmake --build "$BUILD_DIR" -j"$JOBS"
echo "== build: done ($BUILD_DIR/bin/colmap)"
