#!/usr/bin/env bash
# Orbit benchmark (docs/benchmarks.md, "Orbit captures"): object-centric captures at 400 px plus the scenes
# whose accuracy must hold, ours (`colmap salientgs --skip_training 1`) against COLMAP 3.8 (feature_extractor +
# exhaustive_matcher + mapper), each scored with `colmap evaluate_poses` against gt/. A thin driver over
# end_to_end.sh (same stages, timing and report).
#
# Usage: scripts/benchmark/orbit_benchmark.sh run [SCENE ...] [-- COLUMN ...]   default: every scene, both columns
#        scripts/benchmark/orbit_benchmark.sh report                          table.md + results.tsv in OUT_DIR
#   SCENE: chair-400 ship-400 lego-400 (lego downscaled to 400x400 into OUT_DIR/data, gt/ scaled) lego (the
#          800 px photos, SIFT at 400 px as in end_to_end.sh) fountain-P11 Herz-Jesus-P8 entry-P10 mixed40
# Environment: BUILD_DIR (our build, default build), OUT_DIR (default bench_out/orbit), as end_to_end.sh.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
export OUT_DIR="${OUT_DIR:-$ROOT/bench_out/orbit}"
SCENES_ALL=(chair-400 ship-400 lego-400 lego fountain-P11 Herz-Jesus-P8 entry-P10)
case "${1:-}" in
  run)
    shift
    scenes=(); columns=()
    while [[ $# -gt 0 && "$1" != "--" ]]; do scenes+=("$1"); shift; done
    [[ "${1:-}" == "--" ]] && { shift; columns=("$@"); }
    [[ ${#scenes[@]} -gt 0 ]] || scenes=("${SCENES_ALL[@]}")
    [[ ${#columns[@]} -gt 0 ]] || columns=(colmap ours)
    for s in "${scenes[@]}"; do "$ROOT/scripts/benchmark/end_to_end.sh" run "$s" "${columns[@]}"; done ;;
  report)
    REPORT_SCENES="${REPORT_SCENES:-${SCENES_ALL[*]} mixed40}" "$ROOT/scripts/benchmark/end_to_end.sh" report ;;
  *) sed -n 2,12p "$0"; exit 2 ;;
esac
