#!/usr/bin/env bash
# Benchmark of `colmap first_order_mapper` against `colmap mapper` (COLMAP 3.8)
# on the same databases, back to back on the same machine (issue 4).
#
# Usage: scripts/benchmark/first_order_mapper_benchmark.sh [SCENE ...]
#   SCENE: synth80 synth300 synth1000 fountain-P11 Herz-Jesus-P8 entry-P10
#          (default: synth80 synth300 fountain-P11 Herz-Jesus-P8 entry-P10)
# Environment:
#   BUILD_DIR    our build folder (default build); needs bin/colmap (its evaluate_poses command scores the poses)
#   OUT_DIR      results and work folders (default bench_out/first_order_mapper)
#   THREADS      threads for both mappers (default 2)
#   RUN_COLMAP   1 = also run `colmap mapper` (default 1); COLMAP_MAX_IMAGES skips it above N images (default 300)
#   MAX_IMAGE_SIZE  SIFT resolution for the real scenes (default 1536 = the prepared size)
# Output: OUT_DIR/results.tsv (one line per scene and mapper: wall seconds and the CPU seconds
# user+sys of the mapper process, the less noisy number on a shared machine) and the logs.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
OUT_DIR="${OUT_DIR:-$ROOT/bench_out/first_order_mapper}"
THREADS="${THREADS:-2}"
RUN_COLMAP="${RUN_COLMAP:-1}"
COLMAP_MAX_IMAGES="${COLMAP_MAX_IMAGES:-300}"
MAX_IMAGE_SIZE="${MAX_IMAGE_SIZE:-1536}"
SHARED_DATA="${SALIENTGS_SHARED_DATA:-$ROOT/../shared/data}"
OURS="$BUILD_DIR/bin/colmap"
EVAL="$OURS evaluate_poses"
REAL_COLMAP="${SALIENTGS_COLMAP_EXE:-/usr/bin/colmap}"
[[ -x "$OURS" ]] || { echo "build bin/colmap in $BUILD_DIR first" >&2; exit 2; }
[[ -x "$REAL_COLMAP" ]] || { echo "COLMAP not found at $REAL_COLMAP" >&2; exit 2; }
SCENES=("$@")
[[ ${#SCENES[@]} -gt 0 ]] || SCENES=(synth80 synth300 fountain-P11 Herz-Jesus-P8 entry-P10)
mkdir -p "$OUT_DIR"
RESULTS="$OUT_DIR/results.tsv"
[[ -f "$RESULTS" ]] || printf "scene\tmapper\timages\tregistered\tseconds\tcpu_seconds\tmedian_rot_deg\tmedian_rel_center\tauc1\tauc3\tauc5\tpoints\tmachine\n" > "$RESULTS"
MACHINE="$(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores"

# seconds of a command, its output to a log
# wall seconds of a command (its output to a log; user+sys CPU seconds to log.cpu)
timed() {
  local log=$1; shift; local t0=$EPOCHREALTIME
  /usr/bin/time -o "$log.cpu" -f "%U %S" "$@" > "$log" 2>&1 || echo "exit code $?" >> "$log"
  python3 -c "print($EPOCHREALTIME - $t0)"
}
cpu_of() { python3 -c "import sys; u, s = open('$1.cpu').read().split()[-2:]; print(round(float(u) + float(s), 1))" 2>/dev/null || echo nan; }
json_field() { sed -n "s/.*\"$2\": *\([-0-9.e+naif]*\).*/\1/p" <<< "$1"; }

record() {  # scene mapper images seconds cpu_seconds model_dir gt_dir
  local scene=$1 mapper=$2 images=$3 seconds=$4 cpu=$5 model=$6 gt=$7 ev points
  if [[ -f "$model/images.bin" ]]; then
    ev="$($EVAL --model_path "$model" --gt_path "$gt")"
    points=$(python3 -c "import struct;print(struct.unpack('<Q',open('$model/points3D.bin','rb').read(8))[0])")
  else
    ev='{"num_registered": 0}'; points=0
  fi
  printf "%s\t%s\t%s\t%s\t%.1f\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n" "$scene" "$mapper" "$images" "$(json_field "$ev" num_registered)" \
    "$seconds" "$cpu" "$(json_field "$ev" median_rotation_error_deg)" "$(json_field "$ev" median_relative_center_error)" \
    "$(json_field "$ev" auc1)" "$(json_field "$ev" auc3)" "$(json_field "$ev" auc5)" "$points" "$MACHINE" | tee -a "$RESULTS"
}

run_mappers() {  # scene work_dir images gt_dir
  local scene=$1 work=$2 images=$3 gt=$4 s
  rm -rf "$work/ours" "$work/colmap"; mkdir -p "$work/ours" "$work/colmap"
  s=$(timed "$work/ours.log" "$OURS" first_order_mapper --database_path "$work/database.db" \
        --image_path "$work/images" --output_path "$work/ours" --FirstOrderMapper.num_threads "$THREADS")
  record "$scene" first_order_mapper "$images" "$s" "$(cpu_of "$work/ours.log")" "$work/ours/0" "$gt"
  if [[ "$RUN_COLMAP" == 1 && "$images" -le "$COLMAP_MAX_IMAGES" ]]; then
    cp "$work/database.db" "$work/colmap.db"  # COLMAP upgrades the file it opens
    s=$(timed "$work/colmap.log" "$REAL_COLMAP" mapper --database_path "$work/colmap.db" --image_path "$work/images" \
          --output_path "$work/colmap" --Mapper.num_threads "$THREADS")
    # COLMAP may split the scene into several models; the largest is evaluated.
    local best="" n=0 m
    for m in "$work"/colmap/*/; do
      [[ -f "$m/images.bin" ]] || continue
      local k; k=$(python3 -c "import struct;print(struct.unpack('<Q',open('$m/images.bin','rb').read(8))[0])")
      if (( k > n )); then n=$k; best=$m; fi
    done
    record "$scene" colmap_mapper "$images" "$s" "$(cpu_of "$work/colmap.log")" "${best:-$work/colmap/none}" "$gt"
  fi
}

for scene in "${SCENES[@]}"; do
  work="$OUT_DIR/$scene"; mkdir -p "$work"
  case "$scene" in
    synth80)   args=(--SyntheticDatabase.num_images 80 --SyntheticDatabase.seed 0) ;;
    synth300)  args=(--SyntheticDatabase.num_images 300 --SyntheticDatabase.num_points 30000
                     --SyntheticDatabase.keep_probability 0.1 --SyntheticDatabase.seed 1) ;;
    synth1000) args=(--SyntheticDatabase.num_images 1000 --SyntheticDatabase.num_points 60000
                     --SyntheticDatabase.keep_probability 0.1 --SyntheticDatabase.max_num_neighbors 40
                     --SyntheticDatabase.seed 2) ;;
    *) args=() ;;
  esac
  if [[ "$scene" == synth* ]]; then
    [[ -f "$work/database.db" ]] || "$OURS" synthesize_scene --scene_type database --output_path "$work" "${args[@]}" > "$work/synth.log" 2>&1
    mkdir -p "$work/images"
    n=$(sed -n 's/.*"\?num_images"\? *[:=] *\([0-9]*\).*/\1/p' "$work/project.ini" | head -1)
    run_mappers "$scene" "$work" "${n:-0}" "$work/gt"
  else
    src="$SHARED_DATA/$scene"
    [[ -d "$src/images" ]] || { echo "skipping $scene: $src is absent" >&2; continue; }
    rm -f "$work/images"; ln -s "$src/images" "$work/images"
    if [[ ! -f "$work/database.db" ]]; then
      "$REAL_COLMAP" feature_extractor --database_path "$work/database.db" --image_path "$src/images" \
        --ImageReader.single_camera 1 --SiftExtraction.use_gpu 0 --SiftExtraction.num_threads "$THREADS" \
        --SiftExtraction.max_image_size "$MAX_IMAGE_SIZE" > "$work/extract.log" 2>&1
      "$REAL_COLMAP" exhaustive_matcher --database_path "$work/database.db" --SiftMatching.use_gpu 0 \
        --SiftMatching.num_threads "$THREADS" > "$work/match.log" 2>&1
    fi
    run_mappers "$scene" "$work" "$(ls "$src/images" | wc -l)" "$src/gt"
  fi
done
echo "results: $RESULTS"
