#!/usr/bin/env bash
# Installs, builds, renders a synthetic scene with known cameras and runs every
# pipeline stage on it, printing what it does. With a folder argument, runs on
# that folder of photos instead.
#   scripts/demo.sh [IMAGE_FOLDER]      (output in demo_out/, override with DEMO_OUT)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
scripts/install_deps.sh
scripts/build.sh
COLMAP="$ROOT/${BUILD_DIR:-build}/bin/colmap"
OUT=${DEMO_OUT:-$ROOT/demo_out}
mkdir -p "$OUT"
WS="$OUT/workspace"
rm -rf "$WS"
mkdir -p "$WS"

step() { echo; echo "== demo: $*"; }
# Runs one of our commands; exit code 2 means "registered, not built yet".
ours() {
  set +e
  "$COLMAP" "$@"
  local rc=$?
  set -e
  return $rc
}

if [ $# -ge 1 ]; then
  IMAGES=$(cd "$1" && pwd)
  GT=""
else
  step "rendering the synthetic scene into $OUT/scene (colmap synthesize_scene)"
  "$COLMAP" synthesize_scene --output_path "$OUT/scene"
  IMAGES="$OUT/scene/images"
  GT="$OUT/scene/gt"
fi
echo "images: $IMAGES ($(ls "$IMAGES" | wc -l) files)"

step "SIFT features (COLMAP feature_extractor, CPU)"
"$COLMAP" feature_extractor --database_path "$WS/database.db" --image_path "$IMAGES" \
  --ImageReader.single_camera 1 --SiftExtraction.use_gpu 0 --SiftExtraction.num_threads 2 >"$WS/feature_extractor.log" 2>&1 \
  || { tail -20 "$WS/feature_extractor.log"; exit 1; }
echo "log: $WS/feature_extractor.log"

step "pair selection + verification (colmap fv_mst_matcher)"
rc=0; ours fv_mst_matcher --database_path "$WS/database.db" || rc=$?
if [ $rc -eq 2 ]; then
  echo "fv_mst_matcher is not built yet: using COLMAP's exhaustive_matcher instead"
  "$COLMAP" exhaustive_matcher --database_path "$WS/database.db" --SiftMatching.use_gpu 0 >"$WS/matcher.log" 2>&1
elif [ $rc -ne 0 ]; then exit $rc; fi

step "global SfM (colmap first_order_mapper)"
mkdir -p "$WS/sparse"
rc=0; ours first_order_mapper --database_path "$WS/database.db" --image_path "$IMAGES" --output_path "$WS/sparse" || rc=$?
if [ $rc -eq 2 ]; then
  echo "first_order_mapper is not built yet: using COLMAP's mapper instead"
  "$COLMAP" mapper --database_path "$WS/database.db" --image_path "$IMAGES" --output_path "$WS/sparse" >"$WS/mapper.log" 2>&1
elif [ $rc -ne 0 ]; then exit $rc; fi
"$COLMAP" model_analyzer --path "$WS/sparse/0" 2>&1 | sed -n 's/^.*\] //p' | grep -E "Registered|Points|Mean reprojection" || true

step "Gaussian splatting (colmap gs_train)"
rc=0; ours gs_train --image_path "$IMAGES" --input_path "$WS/sparse/0" --output_path "$WS/gs" \
  --GsTrain.iterations "${DEMO_ITERATIONS:-2000}" --GsTrain.eval 1 || rc=$?
if [ $rc -eq 2 ]; then
  echo "gs_train is not built yet: skipped"
elif [ $rc -ne 0 ]; then exit $rc; fi

step "done: outputs in $WS"
ls "$WS"
