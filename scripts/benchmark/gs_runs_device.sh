#!/usr/bin/env bash
# GPU-machine side of the gs_train benchmarks (ablation, pose accuracy, end to end): runs the
# CUDA tests of the bundle, then every line of a runs file through `colmap gs_train`, each under
# a wall-clock guard, and leaves per run in $OUT/<name>/: metrics.json, the log's tail, the refined
# model's cameras.bin and poses.txt (name, qvec, tvec; the points are the input's) and, when the
# model's scene folder holds a gt/ model, the input's and the refined model's pose accuracy
# (poses_input.json, poses_refined.json), appended run by run to $OUT/runs.tar.
# Runs file lines:  NAME|IMAGES (relative to the bundle's data/)|MODEL (same)|TIMEOUT_S|FLAGS...
# Usage (device tool, .device_bundle carried):
#   [PARALLEL=N] scripts/benchmark/gs_runs_device.sh RUNS_FILE [SKIP_TESTS=0|1] [DEADLINE_S=560]
# COLMAP_BIN (default: the bundle's colmap) trains with another build, e.g. to time two builds
# of the kernels on one machine. A run's guard is its own limit or the time left before DEADLINE_S (the device tool stops a call
# at 600 s), whichever is less; a run with less than MIN_RUN_S (150) left is skipped and listed. PARALLEL (default 1) runs that
# many trainings at once on the one GPU (small scenes leave most of it idle); their timings are
# then not those of a lone run.
set -uo pipefail
runs="$1"
skip_tests="${2:-0}"
deadline="${3:-560}"
start=$(date +%s)
out="${OUT:-/tmp/gs_runs_out}"
mkdir -p "$out"
bundle="$(pwd)/.device_bundle"
# shellcheck source=/dev/null
source "$bundle/env.sh"
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$out/device.txt"
if [[ "$skip_tests" != 1 ]]; then
  for t in "$bundle"/bin/test_*; do
    [[ -x "$t" ]] || continue
    name="$(basename "$t")"
    "$t" --gtest_brief=1 >"$out/$name.log" 2>&1
    # --gtest_brief prints only failures: the counts come from the closing lines.
    echo "$name: rc=$? $(grep -oE '^\[  PASSED  \] [0-9]+' "$out/$name.log" | grep -oE '[0-9]+$' || echo 0) passed," \
      "$(grep -oE '^\[  SKIPPED \] [0-9]+' "$out/$name.log" | grep -oE '[0-9]+$' || echo 0) skipped"
    grep -E "FAILED|Failure" "$out/$name.log" | head -5
  done
fi
parallel="${PARALLEL:-1}"
run_one() {
  local name=$1 images=$2 model=$3 limit=$4 flags=$5
  local dst="/tmp/gs_run_$name"
  rm -rf "$dst"
  mkdir -p "$out/$name"
  local t0 t1 rc
  t0=$(date +%s.%N)
  # shellcheck disable=SC2086
  timeout "$limit" "${COLMAP_BIN:-colmap}" gs_train --image_path "$bundle/data/$images" --input_path "$bundle/data/$model" \
    --output_path "$dst" --GsTrain.device cuda --GsTrain.checkpoint_every 0 --GsTrain.save_renders 0 \
    $flags >"$dst.log" 2>&1
  rc=$?
  t1=$(date +%s.%N)
  tr '\r' '\n' <"$dst.log" | grep -vE "^training \[" | tail -n 30 >"$out/$name/log_tail.txt"
  grep -E "importance pass at" "$dst.log" >"$out/$name/importance.txt"
  for f in metrics.json training_log.csv sparse/0/cameras.bin; do
    [[ -f "$dst/$f" ]] && cp "$dst/$f" "$out/$name/"
  done
  # The refined poses without images.bin's 2D points (MBs per model: the call's files come back
  # 16 MiB at most), and their accuracy when the model's folder holds a gt/ model.
  [[ -f "$dst/sparse/0/images.bin" ]] && python3 "$(dirname "$0")/colmap_poses.py" \
    "$dst/sparse/0/images.bin" >"$out/$name/poses.txt"
  local gt="$bundle/data/${model%/*}/gt"
  if [[ -d "$gt" && -f "$dst/sparse/0/images.bin" ]]; then
    colmap evaluate_poses --model_path "$bundle/data/$model" --gt_path "$gt" >"$out/$name/poses_input.json" 2>/dev/null
    colmap evaluate_poses --model_path "$dst/sparse/0" --gt_path "$gt" >"$out/$name/poses_refined.json" 2>/dev/null
  fi
  # One archive, grown run by run: the device tool returns only a handful of files per call, and
  # whatever is there when a call is cut short still comes back.
  (cd "$out" && flock .tar.lock tar rf runs.tar "$name" && rm -rf "$name")
  rm -rf "$dst" "$dst.log"
  echo "$name: rc=$rc wall=$(awk "BEGIN {printf \"%.1f\", $t1 - $t0}") s $(tar xOf "$out/runs.tar" "$name/metrics.json" 2>/dev/null | grep -oE '"(mean_psnr|mean_psnr_pose_fit|train_seconds)": [0-9.a-z]+' | tr '\n' ' ')"
}
while IFS='|' read -r name images model limit flags; do
  [[ -z "$name" || "$name" == \#* ]] && continue
  while (($(jobs -rp | wc -l) >= parallel)); do wait -n; done
  # A run gets the time left before the deadline, up to its own limit, and starts only when that
  # is at least MIN_RUN_S: a training cut short by its guard returns nothing.
  left=$((deadline - ($(date +%s) - start)))
  ((left < limit)) && limit=$left
  if ((limit < ${MIN_RUN_S:-150})); then
    echo "$name: skipped (deadline)"
    continue
  fi
  run_one "$name" "$images" "$model" "$limit" "$flags" &
done <"$bundle/$runs"
wait
exit 0
