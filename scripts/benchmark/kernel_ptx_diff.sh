#!/usr/bin/env bash
# Compares the PTX of one CUDA source at an older commit and in the working tree, registers and
# labels renamed, and prints ptxas's register and shared-memory use of each: a refactor of a kernel
# that leaves its PTX unchanged leaves its speed unchanged, which a CPU-only machine can show.
# Usage: scripts/benchmark/kernel_ptx_diff.sh BUILD_DIR (a CUDA build) OLD_COMMIT cuda/raster/X.cu...
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="$(cd "$1" && pwd)"
old="$2"
shift 2
nvcc="${CUDACXX:-/usr/local/cuda/bin/nvcc}"
ptxas="$(dirname "$nvcc")/ptxas"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
normalise() {
  grep -E "^\s+[a-z@]" "$1" | grep -vE "^\s+(\.loc|\.file|//)" |
    sed -E 's/%[a-z]+[0-9]+/%R/g; s/\$L__BB[0-9_]+/L/g; s/_Z[A-Za-z0-9_]+/SYM/g'
}
for src in "$@"; do
  name="$(basename "$src" .cu)"
  git -C "$root" show "$old:$src" >"$work/old_$name.cu"
  for version in old new; do
    file="$root/$src"
    [[ "$version" == old ]] && file="$work/old_$name.cu"
    # The library's include paths; the repository root first, so the old file's includes resolve.
    (cd "$build/cuda" && "$nvcc" --options-file CMakeFiles/gs_cuda_raster.dir/includes_CUDA.rsp -I"$root" \
      -O3 -DNDEBUG -arch=sm_90 --expt-relaxed-constexpr -std=c++17 -x cu -ptx "$file" -o "$work/$version.ptx")
    normalise "$work/$version.ptx" >"$work/$version.norm"
    echo "$name ($version): $(wc -l <"$work/$version.norm") PTX instructions," \
      "$("$ptxas" -arch=sm_90 -v "$work/$version.ptx" -o /dev/null 2>&1 | grep -oE 'Used [0-9]+ registers.*' | head -1)"
  done
  echo "$name: $(diff "$work/old.norm" "$work/new.norm" | grep -c '^[<>]' || true) lines differ"
done
