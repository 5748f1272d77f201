#!/usr/bin/env bash
# fv_mst_matcher retrieval time (sampling + PCA + GMM + Fisher vectors + k-NN +
# spanning tree, no COLMAP matching) vs the number of images N, on synthetic
# SIFT descriptors (1000 x 128 per image, 10 images per synthetic place).
# Prints one JSON line per N (wall seconds per step and process CPU seconds).
#   BUILD=build-foo NS="250 500 1000" scripts/benchmark/fv_mst_retrieval.sh [--FvMstMatching.* ...]
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD=${BUILD:-build}
NS=${NS:-"250 500 1000 2000 4000"}
cmake --build "$BUILD" --target fv_mst_benchmark -j2 >/dev/null
echo "# machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for n in $NS; do
  GLOG_minloglevel=1 "$BUILD/bin/fv_mst_benchmark" --num_images "$n" --descriptors 1000 "$@" 2>/dev/null | tail -1
done
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
