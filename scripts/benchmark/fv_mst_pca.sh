#!/usr/bin/env bash
# Chooses FvMstMatching.pca_dims by measurement: retrieval precision (share of
# k-NN pairs inside one scene) and time on the real 40-image collection
# (fountain-P11 + Herz-Jesus-P8 + entry-P10 + sceaux-castle), whose features.db
# scripts/benchmark/fv_mst_real.py extract collection40 creates.
#   BUILD=build-foo scripts/benchmark/fv_mst_pca.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD=${BUILD:-build}
DB=${DB:-bench_out/fv_mst/collection40/features.db}
cmake --build "$BUILD" --target fv_mst_benchmark -j2 >/dev/null
echo "# load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for k in ${KS:-5 10}; do
  for d in ${PCA_DIMS:-0 32 64 96}; do
    GLOG_minloglevel=1 "$BUILD/bin/fv_mst_benchmark" --database_path "$DB" --FvMstMatching.pca_dims "$d" \
      --FvMstMatching.num_neighbors "$k" "$@" 2>/dev/null | tail -1
  done
done
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
