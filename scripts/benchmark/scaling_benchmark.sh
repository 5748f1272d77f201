#!/usr/bin/env bash
# The scaling curve (docs/benchmarks.md, "Scaling: SfM time against image count"): SfM time against
# the number of images on a generated survey scene (`colmap synthesize_scene --SyntheticScene.camera_path
# grid`: a field of textured boxes and cylinders that grows with N, photographed from a camera grid), from
# one SIFT database per N:
#   ours:   fv_mst_matcher (k = 20; our descriptor matcher, COLMAP's verification), first_order_mapper
#   colmap: COLMAP 3.8 exhaustive_matcher, mapper (up to COLMAP_MAX_N; above it the report extrapolates
#           COLMAP's measured growth, exhaustive matching quadratic in N, and marks it)
# Both columns start from a copy of the same feature_extractor database (COLMAP 3.8 SIFT, CPU).
#
# Usage: scripts/benchmark/scaling_benchmark.sh run [N ...]     default 100 250 500 1000
#        scripts/benchmark/scaling_benchmark.sh report          results.tsv, table.md, scaling.png in OUT_DIR
# Environment: BUILD_DIR (default build), OUT_DIR (default bench_out/scaling), COLMAP_MAX_N (default 250),
#   MAX_NUM_FEATURES (SIFT per image, default 2048, both columns), COLUMNS (default "ours colmap").
# Per stage it records wall and CPU seconds (user+sys of the command and its children), peak resident
# memory (the largest process), and the 1-minute load before and after (the development machine is
# shared); per column pairs matched and verified, images registered, and pose accuracy against gt/
# (`colmap evaluate_poses`). The plot needs Debian's python3-matplotlib.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
# shellcheck source=common.sh
source "$ROOT/scripts/benchmark/common.sh"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
OUT_DIR="${OUT_DIR:-$ROOT/bench_out/scaling}"
REAL_COLMAP="${SALIENTGS_COLMAP_EXE:-/usr/bin/colmap}"
OURS="$BUILD_DIR/bin/colmap"
COLMAP_MAX_N="${COLMAP_MAX_N:-250}"
MAX_NUM_FEATURES="${MAX_NUM_FEATURES:-2048}"
COLUMNS="${COLUMNS:-ours colmap}"
export QT_QPA_PLATFORM=offscreen
[[ -x "$REAL_COLMAP" ]] || { echo "scaling_benchmark.sh: COLMAP not found at $REAL_COLMAP" >&2; exit 2; }
[[ -x "$OURS" ]] || { echo "scaling_benchmark.sh: build $OURS first (scripts/build.sh)" >&2; exit 2; }

scene() {  # N: the generated scene and its SIFT database in OUT_DIR/grid<N>
  local n=$1 dir="$OUT_DIR/grid$1"
  if [[ ! -f "$dir/gt/images.txt" ]]; then
    mkdir -p "$dir"
    # One anti-aliasing sample per pixel: the renderer's cost is linear in it and SIFT does not need more.
    timed "$dir/stages.txt" synthesize_scene "$dir/synthesize_scene.log" "$OURS" synthesize_scene \
      --output_path "$dir" --SyntheticScene.camera_path grid --SyntheticScene.num_views "$n" \
      --SyntheticScene.samples_per_axis 1 --SyntheticScene.num_points $((200 * n))
  fi
  if [[ ! -f "$dir/sift.db" ]]; then
    rm -f "$dir/sift.db.tmp"
    timed "$dir/stages.txt" feature_extractor "$dir/feature_extractor.log" "$REAL_COLMAP" feature_extractor \
      --database_path "$dir/sift.db.tmp" --image_path "$dir/images" --ImageReader.single_camera 1 \
      --SiftExtraction.use_gpu 0 --SiftExtraction.max_num_features "$MAX_NUM_FEATURES"
    mv "$dir/sift.db.tmp" "$dir/sift.db"
  fi
}

run_ours() {
  local n=$1 dir="$OUT_DIR/grid$1" ws="$OUT_DIR/grid$1/ours"
  rm -rf "$ws"; mkdir -p "$ws/sparse"
  cp "$dir/sift.db" "$ws/database.db"
  timed "$ws/stages.txt" matcher "$ws/fv_mst_matcher.log" "$OURS" fv_mst_matcher --database_path "$ws/database.db" \
    --SiftMatching.use_gpu 0
  timed "$ws/stages.txt" mapper "$ws/first_order_mapper.log" "$OURS" first_order_mapper \
    --database_path "$ws/database.db" --image_path "$dir/images" --output_path "$ws/sparse"
  "$OURS" evaluate_poses --model_path "$ws/sparse/0" --gt_path "$dir/gt" >"$ws/poses.json"
}


run_colmap() {
  local n=$1 dir="$OUT_DIR/grid$1" ws="$OUT_DIR/grid$1/colmap"
  rm -rf "$ws"; mkdir -p "$ws/sparse"
  cp "$dir/sift.db" "$ws/database.db"
  timed "$ws/stages.txt" matcher "$ws/exhaustive_matcher.log" "$REAL_COLMAP" exhaustive_matcher \
    --database_path "$ws/database.db" --SiftMatching.use_gpu 0
  timed "$ws/stages.txt" mapper "$ws/mapper.log" "$REAL_COLMAP" mapper --database_path "$ws/database.db" \
    --image_path "$dir/images" --output_path "$ws/sparse"
  local model; model="$(largest_model "$ws/sparse")"
  [[ -n "$model" ]] && "$OURS" evaluate_poses --model_path "$model" --gt_path "$dir/gt" >"$ws/poses.json"
}

case "${1:-}" in
  run)
    shift
    sizes=("$@"); [[ ${#sizes[@]} -gt 0 ]] || sizes=(100 250 500 1000)
    for n in "${sizes[@]}"; do
      scene "$n"
      for c in $COLUMNS; do
        if [[ "$c" == colmap ]] && ((n > COLMAP_MAX_N)); then
          echo "grid$n: COLMAP skipped above COLMAP_MAX_N=$COLMAP_MAX_N (the report extrapolates)"; continue
        fi
        echo "== grid$n $c ($(date -u +%H:%M:%S), load $(load1))"
        "run_$c" "$n"
      done
    done ;;
  report)
    python3 "$ROOT/scripts/benchmark/scaling_report.py" "$OUT_DIR"
    /usr/bin/python3 "$ROOT/scripts/benchmark/scaling_plot.py" "$OUT_DIR/results.tsv" "$OUT_DIR/scaling.png" ;;
  *) sed -n 2,18p "$0"; exit 2 ;;
esac
