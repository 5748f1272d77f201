#!/usr/bin/env bash
# Installs, builds, renders a synthetic scene with known cameras and runs the
# whole pipeline (`colmap salientgs`) on it, then compares the recovered poses
# with the ground truth, and checks the report's splat viewer in headless Chromium.
# With a folder argument, runs on that folder instead.
#   scripts/demo.sh [IMAGE_FOLDER]      (output in demo_out/, override with DEMO_OUT)
# DEMO_ITERATIONS sets the training iterations (default 1000; CPU training is slow, the GPU is used when present).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
scripts/install_deps.sh
scripts/build.sh
COLMAP="$ROOT/${BUILD_DIR:-build}/bin/colmap"
OUT=${DEMO_OUT:-$ROOT/demo_out}
mkdir -p "$OUT"

step() { echo; echo "== demo: $*"; }

if [ $# -ge 1 ]; then
  IMAGES=$(cd "$1" && pwd)
  GT=""
else
  step "rendering a synthetic scene with known cameras into $OUT/scene (colmap synthesize_scene)"
  "$COLMAP" synthesize_scene --output_path "$OUT/scene" --SyntheticScene.num_views 12 \
    --SyntheticScene.width 480 --SyntheticScene.height 360
  IMAGES="$OUT/scene/images"
  GT="$OUT/scene/gt"
fi
echo "images: $IMAGES ($(ls "$IMAGES" | wc -l) files)"

step "the whole pipeline: colmap salientgs (feature_extractor, fv_mst_matcher, first_order_mapper, gs_train)"
"$COLMAP" salientgs --image_path "$IMAGES" --workspace_path "$OUT/workspace" \
  --SiftExtraction.num_threads 2 --GsTrain.iterations "${DEMO_ITERATIONS:-1000}" --GsTrain.downscale 2 \
  ${GT:+--gt_path "$GT"}

if [ -n "$GT" ]; then
  step "recovered poses vs the ground truth (colmap evaluate_poses: Sim3 alignment, errors in degrees)"
  "$COLMAP" evaluate_poses --model_path "$OUT/workspace/sparse/0" --gt_path "$GT"
fi

step "report.html in headless Chromium (file://, software WebGL): the viewer shows the scene, turns on a drag"
SALIENTGS_VIEWER_NODE_MODULES="$ROOT/colmap_ext/exe/report_viewer/node_modules" \
  node tests/colmap_ext/exe/report_browser_check.js "$OUT/workspace/report.html" "$OUT/report.png"
echo "screenshot: $OUT/report.png"

step "done"
echo "workspace: $OUT/workspace (database.db, sparse/0, gs/point_cloud.ply, report.html, report_files/)"
