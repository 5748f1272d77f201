#!/usr/bin/env bash
# Device bundle and runs files for the paper-parity benchmark of gs_train (issue 15: the salient
# half as the released reference computes it): the `colmap` front-end and the CUDA tests of a
# CUDA build, and the scenes they train on, into .device_bundle (the device tool's 64 MiB carry):
#   chair, ship (../shared/data/nerf-synthetic-*-400: 100 views, 400x400, GT poses, no points:
#                the trainer's random init; white background), lego (800x800, the same) when
#                LEGO=1, and the Strecha models of end_to_end_bundle.sh (our mapper with its BA,
#                column ours, and without it, ours_first_order, 768x512) when STRECHA=1;
# and the runs files for scripts/benchmark/gs_runs_device.sh (PARALLEL=4), each at most one call:
#   runs_synth.txt  full vs vanilla MCMC (importance off, poses as in full) on chair and ship at
#                   0.5M, seeds 0 and 1;
#   runs_ablate.txt the ablations at 0.5M, seed 0;
#   runs_synth2.txt the same at 1.5M (seed 0), the ablations' seed 1, the blend-weight attribution;
#   runs_real.txt   the Strecha first-order models: full, vanilla, frozen poses, no BA loss, and the
#                   reference protocol's alternatives (fixed points, l2, per-view Adam, fit after);
#   runs_lego.txt   lego full vs vanilla at 0.5M, seeds 0 and 1.
# The schedule is the paper's: 30K iterations, first importance pass at 3K, then every 500, K = 10.
# Usage: [LEGO=1] [STRECHA=1] scripts/benchmark/salient_gpu_prepare.sh BUILD_DIR
# Then on the device, one call per split file: scripts/benchmark/gs_runs_device.sh runs_synth_00.txt; here:
#   scripts/benchmark/salient_table.py OUT_DIR (the fetched files, runs.tar unpacked).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="$1"
data="${SALIENTGS_SHARED_DATA:-$root/../shared/data}"
e2e="${E2E_BUNDLE:-$root/.device_bundle_e2e}"
stage="$(mktemp -d)"
trap 'rm -rf "$stage"' EXIT
args=()
synthetic=(nerf-synthetic-chair-400:chair nerf-synthetic-ship-400:ship)
[[ "${LEGO:-0}" == 1 ]] && synthetic+=(nerf-synthetic-lego:lego)
for spec in "${synthetic[@]}"; do
  src="$data/${spec%%:*}"
  dst="$stage/${spec#*:}"
  [[ -d "$src/images" ]] || { echo "salient_gpu_prepare.sh: no $src/images" >&2; exit 2; }
  mkdir -p "$dst/sparse"
  cp -r "$src/images" "$dst/images"
  cp "$src/gt/cameras.txt" "$src/gt/images.txt" "$src/gt/points3D.txt" "$dst/sparse/"
  cp -r "$src/gt" "$dst/gt"
  args+=(-d "$dst:${spec#*:}")
done
strecha=()
if [[ "${STRECHA:-0}" == 1 ]]; then
  for s in fountain-P11 Herz-Jesus-P8 entry-P10; do
    for c in ours_first_order ours; do
      [[ -d "$e2e/$s/$c/sparse" ]] || { echo "salient_gpu_prepare.sh: no $e2e/$s/$c (end_to_end_bundle.sh)" >&2; exit 2; }
      rm -rf "$e2e/$s/$c/gt"
      cp -r "$data/$s/gt" "$e2e/$s/$c/gt"
      args+=(-d "$e2e/$s/$c:${s}_$c")
    done
    strecha+=("$s")
  done
fi
for b in "$build/bin/colmap" "$build"/tests/test_cuda_*; do strip -o "$stage/$(basename "$b")" "$b"; done
cp "$build/bin/colmap.salientgs" "$stage/" 2>/dev/null || true
BUNDLE_LIMIT_MIB="${BUNDLE_LIMIT_MIB:-62}" "$root/scripts/make_device_bundle.sh" -o "$root/.device_bundle" \
  "${args[@]}" "$stage/colmap" "$stage"/test_cuda_*
b="$root/.device_bundle"
sched="--GsTrain.eval 1 --GsTrain.iterations 30000"
white="--GsTrain.background white"
vanilla="--GsTrain.importance_guidance 0"
limit=560
line() {  # NAME SCENE MODEL_DIR FLAGS...
  local name=$1 scene=$2 model=$3
  shift 3
  echo "$name|$scene/images|$scene/$model|$limit|$sched $*"
}
synth_scenes=(chair ship)
{
  for seed in 0 1; do
    for s in "${synth_scenes[@]}"; do
      line "${s}__full__cap500k__s$seed" "$s" sparse $white --GsTrain.cap_max 500000 --GsTrain.seed $seed
      line "${s}__vanilla__cap500k__s$seed" "$s" sparse $white --GsTrain.cap_max 500000 --GsTrain.seed $seed $vanilla
    done
  done
} >"$b/runs_synth.txt"
{
  for s in "${synth_scenes[@]}"; do
    for ab in "no_guided_birth:--GsTrain.guided_birth 0" "no_guided_relocation:--GsTrain.guided_relocation 0" \
              "no_footprint_norm:--GsTrain.footprint_normalization 0" "frozen_poses:--GsTrain.pose_opt 0"; do
      line "${s}__${ab%%:*}__cap500k__s0" "$s" sparse $white --GsTrain.cap_max 500000 --GsTrain.seed 0 ${ab#*:}
    done
  done
} >"$b/runs_ablate.txt"
{
  for s in "${synth_scenes[@]}"; do
    line "${s}__full__cap1500k__s0" "$s" sparse $white --GsTrain.cap_max 1500000 --GsTrain.seed 0
    line "${s}__vanilla__cap1500k__s0" "$s" sparse $white --GsTrain.cap_max 1500000 --GsTrain.seed 0 $vanilla
  done
  for s in "${synth_scenes[@]}"; do
    for ab in "no_footprint_norm:--GsTrain.footprint_normalization 0" "no_guided_birth:--GsTrain.guided_birth 0" \
              "no_guided_relocation:--GsTrain.guided_relocation 0" \
              "blend_weight:--GsTrain.importance_attribution blend_weight"; do
      line "${s}__${ab%%:*}__cap500k__s1" "$s" sparse $white --GsTrain.cap_max 500000 --GsTrain.seed 1 ${ab#*:}
    done
  done
} >"$b/runs_synth2.txt"
{
  for s in "${strecha[@]}"; do
    m="${s}_ours_first_order"
    for seed in 0 1; do
      line "${s}-fo__full__cap500k__s$seed" "$m" sparse --GsTrain.cap_max 500000 --GsTrain.seed $seed
      line "${s}-fo__vanilla__cap500k__s$seed" "$m" sparse --GsTrain.cap_max 500000 --GsTrain.seed $seed $vanilla
    done
    line "${s}-fo__frozen_poses__cap500k__s0" "$m" sparse --GsTrain.cap_max 500000 --GsTrain.pose_opt 0
    line "${s}-fo__no_ba_loss__cap500k__s0" "$m" sparse --GsTrain.cap_max 500000 --GsTrain.ba_loss 0
  done
  for s in "${strecha[@]}"; do
    m="${s}_ours_first_order"
    line "${s}-fo__ba_fixed_l2__cap500k__s0" "$m" sparse --GsTrain.cap_max 500000 --GsTrain.ba_points fixed --GsTrain.ba_robust l2
    line "${s}-fo__per_view_after__cap500k__s0" "$m" sparse --GsTrain.cap_max 500000 --GsTrain.pose_optimizer per_view --GsTrain.test_pose_fit after --GsTrain.pose_gauge first_train
    line "${s}-ba__full__cap500k__s0" "${s}_ours" sparse --GsTrain.cap_max 500000
  done
} >"$b/runs_real.txt"
if [[ "${LEGO:-0}" == 1 ]]; then
  {
    for seed in 0 1; do
      line "lego__full__cap500k__s$seed" lego sparse $white --GsTrain.cap_max 500000 --GsTrain.seed $seed
      line "lego__vanilla__cap500k__s$seed" lego sparse $white --GsTrain.cap_max 500000 --GsTrain.seed $seed $vanilla
    done
  } >"$b/runs_lego.txt"
fi
# At 30K iterations and a 0.5M cap one call (10 minutes) holds two trainings on an H100
# (measured: four at once reached iteration 10,000 in 270 s, about 150 iterations/s in all), so each
# file is also split into
# calls of two (PARALLEL=2): runs_synth_00.txt, runs_synth_01.txt, ...
for f in "$b"/runs_*.txt; do
  case "$f" in *_[0-9][0-9].txt) continue ;; esac
  split -l 2 -d --additional-suffix=.txt "$f" "${f%.txt}_"
done
wc -l "$b"/runs_*.txt
du -sh "$b"
