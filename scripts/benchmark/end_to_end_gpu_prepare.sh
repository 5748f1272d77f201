#!/usr/bin/env bash
# Device bundle for the GPU half of the end-to-end benchmark: the `colmap` front-end of a CUDA
# build (and the mapper's GPU parity test) with the models packed by end_to_end_bundle.sh, plus
# runs_e2e.txt for scripts/benchmark/gs_runs_device.sh: per scene COLMAP's model with poses frozen
# and ours with joint pose refinement, then extra seeds of full vs vanilla MCMC on fountain-P11.
# Reduced schedule as the issue-6 ablation (10K iterations, refine_stop 8K, first importance pass
# at 1K, cap 0.5M). Usage: scripts/benchmark/end_to_end_gpu_prepare.sh BUILD_DIR
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="$1"
src="${BUNDLE:-$root/.device_bundle_e2e}"
args=()
for s in fountain-P11 Herz-Jesus-P8 entry-P10; do
  for c in colmap ours; do args+=(-d "$src/$s/$c:${s}_$c"); done
done
[[ -d "$src/lego/colmap" ]] && args+=(-d "$src/lego/colmap:lego_colmap")
[[ -d "$src/lego/ours" ]] && args+=(-d "$src/lego/ours:lego_ours")
BUNDLE_LIMIT_MIB="${BUNDLE_LIMIT_MIB:-62}" "$root/scripts/make_device_bundle.sh" -o "$root/.device_bundle" "${args[@]}" \
  "$build/bin/colmap" "$build/tests/test_global_sfm_pair_reductions_gpu_test"
sched="--GsTrain.eval 1 --GsTrain.iterations 10000 --GsTrain.refine_stop 8000 --GsTrain.pose_warmup 1000 --GsTrain.cap_max 500000"
vanilla="--GsTrain.importance_guidance 0 --GsTrain.pose_opt 0"
{
  for s in fountain-P11 Herz-Jesus-P8 entry-P10; do
    echo "e2e_${s}_colmap_frozen|${s}_colmap/images|${s}_colmap/sparse|120|$sched --GsTrain.pose_opt 0"
    echo "e2e_${s}_ours|${s}_ours/images|${s}_ours/sparse|120|$sched"
  done
  echo "e2e_lego_colmap_frozen|lego_colmap/images|lego_colmap/sparse|120|$sched --GsTrain.pose_opt 0 --GsTrain.background white"
  [[ -d "$src/lego/ours" ]] && echo "e2e_lego_ours|lego_ours/images|lego_ours/sparse|120|$sched --GsTrain.background white"
  echo "seed0_vanilla_500000|fountain-P11_ours/images|fountain-P11_ours/sparse|120|$sched --GsTrain.seed 0 $vanilla"
  for seed in 1 2; do
    echo "seed${seed}_full_500000|fountain-P11_ours/images|fountain-P11_ours/sparse|120|$sched --GsTrain.seed $seed"
    echo "seed${seed}_vanilla_500000|fountain-P11_ours/images|fountain-P11_ours/sparse|120|$sched --GsTrain.seed $seed $vanilla"
  done
} >"$root/.device_bundle/runs_e2e.txt"
du -sh "$root/.device_bundle"
