#!/usr/bin/env bash
# Build-time benchmark (docs/benchmarks.md, "Build time"): a clean CPU-only Release build of a
# source tree with every target (tests included), then the rebuilds after touching one trainer
# source and one trainer header. Prints one line per step: seconds and what was rebuilt.
# Usage: scripts/benchmark/build_time.sh SRC_DIR BUILD_DIR [GENERATOR (default: the build
#        script's: Ninja when ninja is installed, else Unix Makefiles)] [JOBS (default 2)]
#        Extra CMake flags via CMAKE_ARGS (e.g. -DSALIENTGS_TEST_PCH=OFF).
set -euo pipefail
src="$(cd "$1" && pwd)"
build="$2"
generator="${3:-}"
jobs="${4:-2}"
if [[ -z "$generator" ]]; then
  if command -v ninja >/dev/null; then generator=Ninja; else generator="Unix Makefiles"; fi
fi
rm -rf "$build"
mkdir -p "$build"
echo "source $(git -C "$src" rev-parse --short HEAD 2>/dev/null || echo '?'), generator $generator ${CMAKE_ARGS:-}, -j$jobs, load $(cut -d' ' -f1-3 /proc/loadavg)"
t0=$(date +%s.%N)
# shellcheck disable=SC2086
cmake -S "$src" -B "$build" -G "$generator" -DCMAKE_BUILD_TYPE=Release -DSALIENTGS_CUDA=OFF ${CMAKE_ARGS:-} >"$build/configure.log"
t1=$(date +%s.%N)
cmake --build "$build" -j"$jobs" >"$build/build.log"
t2=$(date +%s.%N)
echo "configure $(awk "BEGIN {printf \"%.1f\", $t1 - $t0}") s, clean build $(awk "BEGIN {printf \"%.1f\", $t2 - $t1}") s"
rebuild() {
  touch "$src/$1"
  local a b
  a=$(date +%s.%N)
  cmake --build "$build" -j"$jobs" >"$build/rebuild.log"
  b=$(date +%s.%N)
  echo "touch $1: $(awk "BEGIN {printf \"%.1f\", $b - $a}") s," \
    "$(grep -cE 'Building (CXX|CUDA) object' "$build/rebuild.log") objects," \
    "$(grep -cE 'Linking CXX (executable|static library)' "$build/rebuild.log") links"
}
rebuild gs_trainer/render/cpu_backend.cc
rebuild gs_trainer/scene/training_scene.h
