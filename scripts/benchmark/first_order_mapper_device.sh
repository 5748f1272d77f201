#!/usr/bin/env bash
# CPU vs CUDA timing of `colmap first_order_mapper` (the per-pair reductions of relative
# translations and epipolar adjustment, colmap_ext/global_sfm/pair_reductions.h) on the
# synthetic synth300 database, plus the CPU-vs-CUDA parity test. Two halves:
#
#   host:   scripts/benchmark/first_order_mapper_device.sh prepare [BUILD_DIR (default build-sfm-cuda)]
#           packs bin/colmap and the parity test of a -DSALIENTGS_CUDA=ON build, with their
#           shared libraries, into BUILD_DIR/sfm_device_bundle (git-ignored; a few tens of MiB).
#           The 206 MiB database is NOT carried: the device generates it.
#   device: scripts/benchmark/first_order_mapper_device.sh run [BUNDLE (default build-sfm-cuda/sfm_device_bundle)] [SCENE]
#           (from the repo root, the bundle carried) generates SCENE (synth300 default, or synth80 /
#           synth1000) with `colmap synthesize_scene --scene_type database`, runs the parity test,
#           then the mapper with --FirstOrderMapper.device cpu and cuda (THREADS, default 16, CPU
#           threads for both), and writes $OUT/summary.tsv (wall and CPU seconds, the stage times of
#           relative translations and epipolar adjustment, pose accuracy) and the logs.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
mode="${1:-}"

scene_args() {  # the recipes of first_order_mapper_benchmark.sh
  case "$1" in
    synth80)   echo --SyntheticDatabase.num_images 80 --SyntheticDatabase.seed 0 ;;
    synth300)  echo --SyntheticDatabase.num_images 300 --SyntheticDatabase.num_points 30000 \
                    --SyntheticDatabase.keep_probability 0.1 --SyntheticDatabase.seed 1 ;;
    synth1000) echo --SyntheticDatabase.num_images 1000 --SyntheticDatabase.num_points 60000 \
                    --SyntheticDatabase.keep_probability 0.1 --SyntheticDatabase.max_num_neighbors 40 \
                    --SyntheticDatabase.seed 2 ;;
    *) echo "unknown scene $1" >&2; return 2 ;;
  esac
}

if [[ "$mode" == prepare ]]; then
  set -e
  build="${2:-$root/build-sfm-cuda}"
  for bin in "$build/bin/colmap" "$build/tests/test_global_sfm_pair_reductions_gpu_test"; do
    [[ -x "$bin" ]] || { echo "build $bin first (cmake -DSALIENTGS_CUDA=ON, targets colmap_frontend" \
                             "test_global_sfm_pair_reductions_gpu_test)" >&2; exit 2; }
  done
  "$root/scripts/make_device_bundle.sh" -o "$build/sfm_device_bundle" "$build/bin/colmap" \
    "$build/tests/test_global_sfm_pair_reductions_gpu_test"
  du -sh "$build/sfm_device_bundle"
  exit 0
fi

if [[ "$mode" != run ]]; then
  sed -n '2,15p' "$0"
  exit 2
fi
bundle="${2:-$root/build-sfm-cuda/sfm_device_bundle}"
scene="${3:-synth300}"
out="${OUT:-/tmp/fom_device_out}"
threads="${THREADS:-16}"
work="/tmp/fom_device_$scene"
mkdir -p "$out" "$work"
# shellcheck source=/dev/null
source "$bundle/env.sh"
colmap="$bundle/bin/colmap"
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$out/device.txt"
echo "$(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$out/device.txt"

status=0
"$bundle/bin/test_global_sfm_pair_reductions_gpu_test" > "$out/parity_test.log" 2>&1 || status=1
tail -n 8 "$out/parity_test.log"

# shellcheck disable=SC2046
[[ -f "$work/database.db" ]] || "$colmap" synthesize_scene --scene_type database --output_path "$work" \
  $(scene_args "$scene") > "$out/synth.log" 2>&1 || { echo "synthesize_scene failed" >&2; tail "$out/synth.log"; exit 1; }
ls -la "$work/database.db" | tee -a "$out/device.txt"

stage_seconds() { sed -n "s/.*Stage $2 done in \([0-9.e-]*\) s.*/\1/p" "$1" | head -1; }
printf "scene\tdevice\trc\twall_s\tcpu_s\trelative_translations_s\tepipolar_adjustment_s\tbundle_adjustment_s\ttotal_s\tmedian_rot_deg\tauc1\n" > "$out/summary.tsv"
for device in cpu cuda cpu cuda; do  # twice each: the first run also warms the page cache / driver
  model="$work/model_$device"
  rm -rf "$model"
  mkdir -p "$model"
  log="$out/mapper_${device}.log"
  t0=$(date +%s.%N)
  timer=()
  [[ -x /usr/bin/time ]] && timer=(/usr/bin/time -o "$log.cpu" -f "%U %S")  # CPU seconds where available
  "${timer[@]}" "$colmap" first_order_mapper --FirstOrderMapper.device "$device" \
    --database_path "$work/database.db" --output_path "$model" --FirstOrderMapper.num_threads "$threads" > "$log" 2>&1
  rc=$?
  t1=$(date +%s.%N)
  (( rc == 0 )) || status=1
  cpu=$(tail -n 1 "$log.cpu" 2>/dev/null | awk 'NF == 2 {printf "%.1f", $1 + $2}')
  [[ -n "$cpu" ]] || cpu=-
  ev=$("$colmap" evaluate_poses --model_path "$model/0" --gt_path "$work/gt" 2>/dev/null)
  rot=$(sed -n 's/.*"median_rotation_error_deg": *\([-0-9.e+]*\).*/\1/p' <<< "$ev")
  auc1=$(sed -n 's/.*"auc1": *\([-0-9.e+]*\).*/\1/p' <<< "$ev")
  total=$(sed -n 's/.*first_order_mapper summary:.*total \([0-9.]*\) s.*/\1/p' "$log" | head -1)
  printf "%s\t%s\t%s\t%.1f\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n" "$scene" "$device" "$rc" "$(awk "BEGIN {print $t1 - $t0}")" "$cpu" \
    "$(stage_seconds "$log" "relative translations")" "$(stage_seconds "$log" "epipolar adjustment")" \
    "$(stage_seconds "$log" "bundle adjustment")" "$total" "$rot" "$auc1" | tee -a "$out/summary.tsv"
  grep -m1 "Per-pair reductions on" "$log"
done
exit $status
