#!/usr/bin/env bash
# One GPU-machine call: the CUDA parity tests, a short lego sanity run, then the
# issue's fountain-P11 run (COLMAP model undistorted to PINHOLE 1536x1023, cap 1M,
# held-out 0000 and 0008), each under a wall-clock guard so the call ends in time.
# Usage (device tool, .device_bundle carried):
#   scripts/benchmark/gs_train_device_run.sh LEGO_ITERS FOUNTAIN_ITERS FOUNTAIN_TIMEOUT_S
set -uo pipefail
lego_iters="${1:-3000}"
fountain_iters="${2:-30000}"
fountain_timeout="${3:-380}"
out="${OUT:-/tmp/gs_device_out}"
bundle="$(pwd)/.device_bundle"
source "$bundle/env.sh"
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$out/device.txt"
for t in "$bundle"/bin/test_cuda_*; do
  "$t" --gtest_brief=1 >"$out/$(basename "$t").log" 2>&1; echo "$(basename "$t"): rc=$?"
  grep -E "PASSED|FAILED|SKIPPED" "$out/$(basename "$t").log" | head -5
done
train() {  # name timeout images model flags...
  local name="$1" limit="$2" images="$3" model="$4"; shift 4
  local t0=$(date +%s.%N)
  timeout "$limit" colmap gs_train --image_path "$images" --input_path "$model" --output_path "/tmp/gs_$name" \
    --GsTrain.device cuda --GsTrain.checkpoint_every 0 "$@" >"$out/gs_train_$name.log" 2>&1
  local rc=$? t1=$(date +%s.%N)
  echo "gs_train $name: rc=$rc wall=$(awk "BEGIN {printf \"%.1f\", $t1 - $t0}") s"
  grep -E "training \[" "$out/gs_train_$name.log" | tail -n 3
  grep -E "gs_train done" "$out/gs_train_$name.log" | sed 's/.*\] //'
  [[ -f /tmp/gs_$name/metrics.json ]] && cp /tmp/gs_$name/metrics.json "$out/metrics_$name.json" \
    && grep -E '"(iterations|num_gaussians|train_seconds|iterations_per_second|peak_gpu_memory_bytes|mean_psnr|mean_ssim)"' /tmp/gs_$name/metrics.json
}
train lego 150 "$bundle/data/lego/images" "$bundle/data/lego/sparse" --GsTrain.iterations "$lego_iters" \
  --GsTrain.downscale 2 --GsTrain.background white --GsTrain.eval 1 --GsTrain.cap_max 300000 --GsTrain.save_renders 0
train fountain "$fountain_timeout" "$bundle/data/fountain/images" "$bundle/data/fountain/sparse" \
  --GsTrain.iterations "$fountain_iters" --GsTrain.cap_max 1000000 --GsTrain.eval 1
[[ -d /tmp/gs_fountain/renders ]] && ls /tmp/gs_fountain/renders && cp /tmp/gs_fountain/renders/*.png "$out/" 2>/dev/null
exit 0
