#!/usr/bin/env bash
# The "ours_first_order" column for the issue-6 pose benchmark: our mapper WITHOUT its final
# bundle adjustment (--FirstOrderMapper.skip_bundle_adjustment 1, the FastMap-like first-order
# solution: principal point at the image centre, focal length and k1 from the epipolar stages) on
# the database that end_to_end.sh's ours column matched, then COLMAP's image_undistorter, into
# OUT_DIR/SCENE/ours_first_order/{sparse,undistorted}. end_to_end_bundle.sh packs it with
# COLUMNS=ours_first_order.
# Usage: scripts/benchmark/first_order_column.sh BUILD_DIR SCENE...
# Environment: OUT_DIR (end_to_end.sh's, default bench_out/end_to_end), SHARED_DATA (default ../shared/data).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="$1"
shift
OUT_DIR="${OUT_DIR:-$ROOT/bench_out/end_to_end}"
SHARED_DATA="${SHARED_DATA:-$ROOT/../shared/data}"
REAL_COLMAP="${SALIENTGS_COLMAP_EXE:-/usr/bin/colmap}"
for scene in "$@"; do
  case "$scene" in
    fountain-P11|Herz-Jesus-P8|entry-P10) images="$SHARED_DATA/$scene/images" ;;
    *) echo "first_order_column.sh: $scene is not a Strecha scene (fountain-P11, Herz-Jesus-P8, entry-P10)" >&2; exit 2 ;;
  esac
  db="$OUT_DIR/$scene/ours/database.db"
  [[ -f "$db" ]] || { echo "first_order_column.sh: no $db (run end_to_end.sh run $scene ours first)" >&2; exit 2; }
  ws="$OUT_DIR/$scene/ours_first_order"
  rm -rf "$ws"
  mkdir -p "$ws/sparse"
  "$build/bin/colmap" first_order_mapper --database_path "$db" --image_path "$images" --output_path "$ws/sparse" \
    --FirstOrderMapper.skip_bundle_adjustment 1 >"$ws/first_order_mapper.log" 2>&1
  "$REAL_COLMAP" image_undistorter --image_path "$images" --input_path "$ws/sparse/0" \
    --output_path "$ws/undistorted" --output_type COLMAP >"$ws/image_undistorter.log" 2>&1
  echo "$scene: $(grep -c . "$ws/first_order_mapper.log") log lines, model in $ws/undistorted"
done
