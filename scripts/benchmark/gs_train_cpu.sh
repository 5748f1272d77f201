#!/usr/bin/env bash
# CPU-backend smoke benchmark of `colmap gs_train` on the NeRF-synthetic lego views
# (GT poses, no points: random init), downscaled 8x to 100x100, white background,
# every 8th view held out. Writes OUT/metrics.json and OUT/gs_train.log.
# Usage: scripts/benchmark/gs_train_cpu.sh [BUILD_DIR] [ITERATIONS] [OUT]
set -euo pipefail
build="${1:-build}"
iterations="${2:-1500}"
out="${3:-bench_out/gs_train_cpu}"
data="${SALIENTGS_SHARED_DATA:-$(cd "$(dirname "$0")/../.." && pwd)/../shared/data}"
lego="$data/nerf-synthetic-lego"
[[ -d "$lego" ]] || { echo "no $lego (set SALIENTGS_SHARED_DATA)"; exit 2; }
mkdir -p "$out"
/usr/bin/time -v "$build/bin/colmap" gs_train --image_path "$lego/images" --input_path "$lego/gt" \
  --output_path "$out/lego" --GsTrain.device cpu --GsTrain.downscale 8 --GsTrain.eval 1 \
  --GsTrain.background white --GsTrain.iterations "$iterations" --GsTrain.cap_max 20000 \
  --GsTrain.random_init_count 10000 2>&1 | tee "$out/gs_train.log" | grep -v '^training \['
cp "$out/lego/metrics.json" "$out/metrics.json"
grep -E '"(mean_psnr|mean_ssim|iterations_per_second|num_gaussians)"' "$out/metrics.json"
