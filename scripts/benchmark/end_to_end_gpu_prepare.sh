#!/usr/bin/env bash
# Device bundle for the GPU half of the end-to-end benchmark: the `colmap` front-end of a CUDA
# build (and the mapper's GPU parity test) with the models packed by end_to_end_bundle.sh (each
# with its scene's gt/ model beside it, so that gs_runs_device.sh scores the input and refined
# poses), plus two runs files for scripts/benchmark/gs_runs_device.sh, one device call each:
#   runs_e2e.txt: per scene COLMAP's model with poses frozen and ours with joint pose refinement
#                 (issue 7's PSNR comparison; ours' pose accuracy before/after is issue 6's);
#   runs_caps.txt: full vs vanilla MCMC on fountain-P11 and on lego (when packed) at caps
#                 0.25M / 0.5M / 1M, and a second seed of entry-P10's two columns;
#   runs_pose.txt: issue 6's pose accuracy with intrinsics refinement (--GsTrain.intrinsics_opt 1,
#                 with and without the BA term), on the first-order models (first_order_column.sh,
#                 column ours_first_order) and on ours, then pose-only joint training of the
#                 first-order models as the reference.
# Reduced schedule as the issue-6 ablation (10K iterations, refine_stop 8K, first importance pass
# at 1K; cap 0.5M unless the line says).
# Usage: [SCENES="fountain-P11 lego"] [COLUMNS="colmap ours"] scripts/benchmark/end_to_end_gpu_prepare.sh BUILD_DIR
# (PACK="fountain-P11/ours_first_order entry-P10/ours ...": exactly these scene/column models,
# instead of SCENES x COLUMNS; COLUMNS: which columns of each scene are packed, default
# "colmap ours"; SCENES:
# the scenes packed, default all four; the bundle holds at most 64 MiB, so two calls may
# need two bundles; runs whose models are not packed are left out of the runs files).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="$1"
src="${BUNDLE:-$root/.device_bundle_e2e}"
args=()
gt_of() { case "$1" in lego) echo "$root/../shared/data/nerf-synthetic-lego/gt" ;; *) echo "$root/../shared/data/$1/gt" ;; esac; }
scenes=(${SCENES:-fountain-P11 Herz-Jesus-P8 entry-P10 lego})
packed() { [[ -d "$root/.device_bundle/data/$1" ]]; }
models=(${PACK:-})
if [[ ${#models[@]} -eq 0 ]]; then
  for s in "${scenes[@]}"; do
    for c in ${COLUMNS:-colmap ours}; do models+=("$s/$c"); done
  done
fi
for m in "${models[@]}"; do
  s=${m%%/*}; c=${m#*/}
  [[ -d "$src/$s/$c" ]] || { [[ -n "${PACK:-}" ]] && { echo "no $src/$s/$c" >&2; exit 2; }; continue; }
  rm -rf "$src/$s/$c/gt"
  cp -r "$(gt_of "$s")" "$src/$s/$c/gt"
  args+=(-d "$src/$s/$c:${s}_$c")
done
BUNDLE_LIMIT_MIB="${BUNDLE_LIMIT_MIB:-62}" "$root/scripts/make_device_bundle.sh" -o "$root/.device_bundle" "${args[@]}" \
  "$build/bin/colmap" "$build/tests/test_global_sfm_pair_reductions_gpu_test" "$build/tests/test_cuda_cuda_backend_test" \
  "$build/tests/test_cuda_kernel_parity_test" "$build/tests/test_cuda_device_test"
sched="--GsTrain.eval 1 --GsTrain.iterations 10000 --GsTrain.refine_stop 8000 --GsTrain.pose_warmup 1000"
vanilla="--GsTrain.importance_guidance 0 --GsTrain.pose_opt 0"
{
  for s in fountain-P11 Herz-Jesus-P8 entry-P10 lego; do
    bg=""; [[ $s == lego ]] && bg="--GsTrain.background white"
    packed "${s}_ours" && echo "e2e_${s}_ours|${s}_ours/images|${s}_ours/sparse|100|$sched --GsTrain.cap_max 500000 $bg"
    packed "${s}_colmap" && echo "e2e_${s}_colmap_frozen|${s}_colmap/images|${s}_colmap/sparse|100|$sched --GsTrain.cap_max 500000 --GsTrain.pose_opt 0 $bg"
  done
} >"$root/.device_bundle/runs_e2e.txt"
{
  for cap in 250000 500000 1000000; do
    packed fountain-P11_ours || break
    echo "cap_full_$cap|fountain-P11_ours/images|fountain-P11_ours/sparse|100|$sched --GsTrain.cap_max $cap --GsTrain.seed 0"
    echo "cap_vanilla_$cap|fountain-P11_ours/images|fountain-P11_ours/sparse|100|$sched --GsTrain.cap_max $cap --GsTrain.seed 0 $vanilla"
  done
  # lego (13 held-out views: less noise than Strecha's two): full at 0.5M is runs_e2e's e2e_lego_ours.
  for cap in 250000 500000 1000000; do
    packed lego_ours || break
    bg="--GsTrain.background white"
    [[ $cap != 500000 ]] && echo "cap_full_lego_$cap|lego_ours/images|lego_ours/sparse|100|$sched --GsTrain.cap_max $cap $bg"
    echo "cap_vanilla_lego_$cap|lego_ours/images|lego_ours/sparse|100|$sched --GsTrain.cap_max $cap $bg $vanilla"
  done
  packed entry-P10_ours && echo "seed1_entry-P10_ours|entry-P10_ours/images|entry-P10_ours/sparse|100|$sched --GsTrain.cap_max 500000 --GsTrain.seed 1"
  packed entry-P10_colmap && echo "seed1_entry-P10_colmap_frozen|entry-P10_colmap/images|entry-P10_colmap/sparse|100|$sched --GsTrain.cap_max 500000 --GsTrain.seed 1 --GsTrain.pose_opt 0"
} >"$root/.device_bundle/runs_caps.txt"
{
  intr="--GsTrain.intrinsics_opt 1"
  for s in fountain-P11 Herz-Jesus-P8 entry-P10; do
    packed "${s}_ours_first_order" && echo "fo_intr_${s}|${s}_ours_first_order/images|${s}_ours_first_order/sparse|100|$sched --GsTrain.cap_max 500000 $intr"
  done
  for s in fountain-P11 Herz-Jesus-P8 entry-P10; do
    packed "${s}_ours_first_order" && echo "fo_intr_photo_${s}|${s}_ours_first_order/images|${s}_ours_first_order/sparse|100|$sched --GsTrain.cap_max 500000 $intr --GsTrain.ba_loss 0"
  done
  for s in fountain-P11 Herz-Jesus-P8 entry-P10; do
    packed "${s}_ours" && echo "ba_intr_${s}|${s}_ours/images|${s}_ours/sparse|100|$sched --GsTrain.cap_max 500000 $intr"
  done
  for s in fountain-P11 Herz-Jesus-P8 entry-P10; do
    packed "${s}_ours_first_order" && echo "fo_pose_${s}|${s}_ours_first_order/images|${s}_ours_first_order/sparse|100|$sched --GsTrain.cap_max 500000"
  done
} >"$root/.device_bundle/runs_pose.txt"
du -sh "$root/.device_bundle"
