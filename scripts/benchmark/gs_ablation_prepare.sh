#!/usr/bin/env bash
# Host half of the issue-6 GPU benchmarks: our first-order mapper on a Strecha scene's COLMAP
# database (SIFT + verification already in it), COLMAP's image_undistorter to PINHOLE, then a
# device bundle (.device_bundle) with the `colmap` front-end and the CUDA tests of a CUDA build,
# the undistorted scene(s) and two runs files for scripts/benchmark/gs_runs_device.sh:
#   runs_ablation.txt  fountain-P11: full vs vanilla MCMC at caps 0.25M / 0.5M / 1M
#   runs_switches.txt  fountain-P11 at 0.5M: each switch off in turn (+ frozen poses, photometric only)
#   runs_poses.txt     the full method at 0.5M on the other scenes given (pose accuracy vs gt/)
#   runs_fountain.txt  runs_ablation.txt then runs_switches.txt (one device call, deadline-guarded)
# Reduced schedule (GPU minutes are rationed): 10K iterations, refine_stop 8K, first importance
# pass at 1K, images undistorted at 768 px wide (COLMAP scales cameras and keypoints with them);
# every run uses the same schedule.
# Usage: scripts/benchmark/gs_ablation_prepare.sh BUILD_DIR SCENE:DATABASE [SCENE:DATABASE...]
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="$1"; shift
data="${SALIENTGS_SHARED_DATA:-$root/../shared/data}"
work="$root/bench_out/gs_ablation"
colmap="$build/bin/colmap"
real_colmap="${SALIENTGS_COLMAP_EXE:-/usr/bin/colmap}"
mkdir -p "$work"
data_args=()
for spec in "$@"; do
  scene="${spec%%:*}" db="${spec#*:}"
  dst="$work/$scene"
  rm -rf "$dst" && mkdir -p "$dst"
  "$colmap" first_order_mapper --database_path "$db" --image_path "$data/$scene/images" \
    --output_path "$dst/sparse_ours" >"$dst/mapper.log" 2>&1
  "$real_colmap" image_undistorter --image_path "$data/$scene/images" --input_path "$dst/sparse_ours/0" \
    --output_path "$dst/undistorted" --output_type COLMAP --max_image_size 768 >"$dst/undistort.log" 2>&1
  "$colmap" evaluate_poses --model_path "$dst/undistorted/sparse" --gt_path "$data/$scene/gt" \
    >"$dst/poses_initial.json" 2>/dev/null
  rm -rf "$dst/undistorted/stereo" "$dst/undistorted"/*.sh
  data_args+=(-d "$dst/undistorted:$scene")
done
"$root/scripts/make_device_bundle.sh" -o "$root/.device_bundle" "${data_args[@]}" "$colmap" "$build"/tests/test_cuda_*
sched="--GsTrain.eval 1 --GsTrain.iterations 10000 --GsTrain.refine_stop 8000 --GsTrain.pose_warmup 1000"
vanilla="--GsTrain.importance_guidance 0 --GsTrain.pose_opt 0"
f=fountain-P11
{
  for cap in 250000 500000 1000000; do
    echo "full_$cap|$f/images|$f/sparse|170|$sched --GsTrain.cap_max $cap"
    echo "vanilla_$cap|$f/images|$f/sparse|170|$sched --GsTrain.cap_max $cap $vanilla"
  done
} >"$root/.device_bundle/runs_ablation.txt"
{
  for sw in guided_birth guided_relocation footprint_normalization pose_opt ba_loss; do
    echo "no_${sw}_500000|$f/images|$f/sparse|170|$sched --GsTrain.cap_max 500000 --GsTrain.$sw 0"
  done
} >"$root/.device_bundle/runs_switches.txt"
{
  for spec in "$@"; do
    scene="${spec%%:*}"
    [[ "$scene" == "$f" ]] && continue
    echo "full_${scene}_500000|$scene/images|$scene/sparse|170|$sched --GsTrain.cap_max 500000"
  done
} >"$root/.device_bundle/runs_poses.txt"
cat "$root/.device_bundle/runs_ablation.txt" "$root/.device_bundle/runs_switches.txt" >"$root/.device_bundle/runs_fountain.txt"
du -sh "$root/.device_bundle"
