#!/usr/bin/env bash
# GPU-machine half of the gs_train benchmark (run through the device tool from the repo root, with
# .device_bundle carried; build it first with scripts/benchmark/gs_prepare_device_bundle.sh).
#  1. the GPU parity tests (tests/cuda, CPU double vs CUDA), logs to $OUT;
#  2. timed `colmap gs_train` runs on the bundled scenes; metrics.json and the log to $OUT.
# Usage: scripts/benchmark/gs_train_device.sh [ITERATIONS] [CAP_MAX]
set -uo pipefail
iterations="${1:-3000}"
cap="${2:-300000}"
out="${OUT:-/tmp/gs_device_out}"
mkdir -p "$out"
bundle="$(pwd)/.device_bundle"
# shellcheck source=/dev/null
source "$bundle/env.sh"
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$out/device.txt"

status=0
for t in "$bundle"/bin/test_cuda_*; do
  [[ -x "$t" ]] || continue
  name="$(basename "$t")"
  if ! "$t" --gtest_brief=1 >"$out/$name.log" 2>&1; then status=1; fi
  tail -n 25 "$out/$name.log"
done

run_scene() {  # name image_dir model_dir extra flags...
  local name="$1" images="$2" model="$3"
  shift 3
  [[ -d "$images" ]] || return 0
  local dst="/tmp/gs_$name"
  rm -rf "$dst"
  local t0=$(date +%s.%N)
  colmap gs_train --image_path "$images" --input_path "$model" --output_path "$dst" \
    --GsTrain.device cuda --GsTrain.iterations "$iterations" --GsTrain.cap_max "$cap" \
    --GsTrain.checkpoint_every 0 --GsTrain.save_renders 0 "$@" >"$out/gs_train_$name.log" 2>&1
  local rc=$?
  local t1=$(date +%s.%N)
  echo "gs_train $name: rc=$rc wall=$(awk "BEGIN {printf \"%.1f\", $t1 - $t0}") s (iterations $iterations, cap $cap)" | tee -a "$out/summary.txt"
  tail -n 8 "$out/gs_train_$name.log"
  [[ -f "$dst/metrics.json" ]] && cp "$dst/metrics.json" "$out/metrics_$name.json" && cat "$dst/metrics.json"
  (( rc == 0 )) || status=1
}
if command -v colmap >/dev/null && [[ -d "$bundle/data" ]]; then
  run_scene lego "$bundle/data/lego/images" "$bundle/data/lego/sparse" --GsTrain.downscale 2 \
    --GsTrain.background white --GsTrain.eval 1
  run_scene fountain "$bundle/data/fountain/images" "$bundle/data/fountain/sparse" --GsTrain.downscale 1 \
    --GsTrain.eval 1
fi
exit $status
