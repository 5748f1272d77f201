#!/usr/bin/env bash
# Speed of the database-level synthetic generator (`colmap synthesize_scene
# --scene_type database`) at the sizes the first-order mapper benchmark uses
# (scripts/benchmark/first_order_mapper_benchmark.sh: synth80, synth300, synth1000).
#   BUILD_DIR=build-foo scripts/benchmark/synthetic_database.sh [synth80 synth300 synth1000]
# Prints one TSV line per scene: wall seconds, images, pairs, matches, database MiB.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
OUT_DIR="${OUT_DIR:-$ROOT/bench_out/synthetic_database}"
OURS="${COLMAP_FRONTEND:-$BUILD_DIR/bin/colmap}"
[[ -x "$OURS" ]] || { echo "build bin/colmap in $BUILD_DIR first" >&2; exit 2; }
SCENES=("$@")
[[ ${#SCENES[@]} -gt 0 ]] || SCENES=(synth80 synth300 synth1000)
echo "# $(date -u +%FT%TZ) $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), OMP_NUM_THREADS=${OMP_NUM_THREADS:-all}"
printf "scene\tseconds\timages\tpairs\tmatches\tdb_MiB\n"
for scene in "${SCENES[@]}"; do
  case "$scene" in
    synth80)   args=(--SyntheticDatabase.num_images 80 --SyntheticDatabase.seed 0) ;;
    synth300)  args=(--SyntheticDatabase.num_images 300 --SyntheticDatabase.num_points 30000
                     --SyntheticDatabase.keep_probability 0.1 --SyntheticDatabase.seed 1) ;;
    synth1000) args=(--SyntheticDatabase.num_images 1000 --SyntheticDatabase.num_points 60000
                     --SyntheticDatabase.keep_probability 0.1 --SyntheticDatabase.max_num_neighbors 40
                     --SyntheticDatabase.seed 2) ;;
    *) echo "unknown scene $scene" >&2; exit 2 ;;
  esac
  work="$OUT_DIR/$scene"; rm -rf "$work"; mkdir -p "$work"
  start=$(date +%s.%N)
  "$OURS" synthesize_scene --scene_type database --output_path "$work" "${args[@]}" > "$work/synth.log" 2>&1
  end=$(date +%s.%N)
  line=$(grep "^Synthetic database:" "$work/synth.log")
  images=$(sed -n 's/^Synthetic database: \([0-9]*\) images.*/\1/p' <<<"$line")
  pairs=$(sed -n 's/.* \([0-9]*\) verified pairs.*/\1/p' <<<"$line")
  matches=$(sed -n 's/.* \([0-9]*\) matches.*/\1/p' <<<"$line")
  mib=$(du -m "$work/database.db" | cut -f1)
  printf "%s\t%.1f\t%s\t%s\t%s\t%s\n" "$scene" "$(echo "$end - $start" | bc)" "$images" "$pairs" "$matches" "$mib"
done
