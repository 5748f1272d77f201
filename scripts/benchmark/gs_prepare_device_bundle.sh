#!/usr/bin/env bash
# Host half of the gs_train GPU benchmark: bundles the CUDA test binaries and the `colmap`
# front-end of a CUDA build with the scenes it trains on (lego at 100 views, fountain-P11 with
# its GT poses; both PINHOLE, points3D empty -> the trainer's random init) into .device_bundle.
# Usage: scripts/benchmark/gs_prepare_device_bundle.sh [BUILD_DIR (default build-cuda)]
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$root/build-cuda}"
data="${SALIENTGS_SHARED_DATA:-$root/../shared/data}"
stage="$(mktemp -d)"
trap 'rm -rf "$stage"' EXIT
bins=("$build"/tests/test_cuda_*)
[[ -x "$build/bin/colmap" ]] && bins+=("$build/bin/colmap")
data_args=()
for scene in nerf-synthetic-lego:lego fountain-P11:fountain; do
  src="$data/${scene%%:*}"
  dst="$stage/${scene#*:}"
  [[ -d "$src/images" ]] || continue
  mkdir -p "$dst/sparse"
  cp -r "$src/images" "$dst/images"
  cp "$src/gt/cameras.txt" "$src/gt/images.txt" "$src/gt/points3D.txt" "$dst/sparse/"
  data_args+=(-d "$dst:${scene#*:}")
done
"$root/scripts/make_device_bundle.sh" -o "$root/.device_bundle" "${data_args[@]}" "${bins[@]}"
