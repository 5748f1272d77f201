#!/usr/bin/env bash
# Matcher parity with the released reference: `colmap fv_mst_matcher` with chosen
# --FvMstMatching.extra_edges_per_image and --SiftMatching.guided_matching, then
# `colmap first_order_mapper`, on one SIFT database per scene (the feature_extractor call of
# end_to_end.sh, run once and shared by every configuration).
#
# Usage: scripts/benchmark/matcher_parity.sh run SCENE CONFIG...   SCENE: lego | mixed40
#          CONFIG: EXTRA:GUIDED[:RUN], e.g. 0:0 (no extra edges, no guided matching) 3:1 (the
#          reference's); RUN (default 1) numbers repeats: COLMAP's RANSAC is not seeded, so the
#          verified inliers, and the poses, vary from run to run
#        scripts/benchmark/matcher_parity.sh report     markdown table: per configuration the mean
#          over its runs, [min-max] where they differ
# Environment: BUILD_DIR (our build, default build), OUT_DIR (default bench_out/matcher_parity),
#   LEGO_MAX_IMAGE_SIZE / MIXED_MAX_IMAGE_SIZE / MIXED_MAX_NUM_FEATURES as in end_to_end.sh.
# Per stage: wall and CPU seconds (user+sys with children); the report adds pairs matched / verified
# (>= 15 inliers), images registered and the pose accuracy against gt/ (`colmap evaluate_poses`;
# for mixed40 per Strecha sub-scene, fountain-P11; Herz-Jesus-P8; entry-P10, in the model holding
# most of its photos).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
export OUT_DIR="${OUT_DIR:-$ROOT/bench_out/matcher_parity}"
# scene_setup, one_size and timed from end_to_end.sh (the same SIFT options and folders).
source "$ROOT/scripts/benchmark/end_to_end.sh" __functions

extract() {  # the scene's SIFT database, once
  local db="$OUT_DIR/$1/features.db"
  [[ -f "$db" ]] && return 0
  mkdir -p "$OUT_DIR/$1"
  rm -f "$db.tmp"
  timed "$OUT_DIR/$1/stages.txt" feature_extractor "$OUT_DIR/$1/feature_extractor.log" "$REAL_COLMAP" \
    feature_extractor --database_path "$db.tmp" --image_path "$IMAGES" \
    --ImageReader.single_camera "$(one_size "$IMAGES")" --SiftExtraction.use_gpu 0 "${SIFT_ARGS[@]}"
  mv "$db.tmp" "$db"
}

run_config() {  # scene extra guided run
  local ws="$OUT_DIR/$1/e$2_g$3_r$4"
  rm -rf "$ws"; mkdir -p "$ws/sparse"
  cp "$OUT_DIR/$1/features.db" "$ws/database.db"
  timed "$ws/stages.txt" matcher "$ws/fv_mst_matcher.log" "$OURS" fv_mst_matcher --database_path "$ws/database.db" \
    --FvMstMatching.extra_edges_per_image "$2" --SiftMatching.guided_matching "$3" \
    --FvMstMatching.pair_list_path "$ws/pairs.txt"
  timed "$ws/stages.txt" mapper "$ws/first_order_mapper.log" "$OURS" first_order_mapper \
    --database_path "$ws/database.db" --image_path "$IMAGES" --output_path "$ws/sparse"
}

report() {
  python3 - "$OUT_DIR" "$OURS" "$SHARED_DATA" "$ROOT" <<'EOF'
import glob, os, re, subprocess, sys
out_dir, ours, data, root = sys.argv[1:]
sys.path.insert(0, os.path.join(root, "scripts", "benchmark"))
import fv_mst_real
from fv_mst_real import evaluate_poses, prefixed_gt, read_models
scene_of = fv_mst_real.scene_of = lambda name: name.split("__")[0] if "__" in name else "lego"
strecha = ("fountain-P11", "Herz-Jesus-P8", "entry-P10")
machine = subprocess.run("lscpu | sed -n 's/^Model name: *//p' | head -1", shell=True, capture_output=True,
                         text=True).stdout.strip() + ", %d cores" % os.cpu_count()

def measure(scene, ws):
    """One run's numbers (pose accuracy per Strecha sub-scene for mixed40)."""
    st = {r[0]: [float(x) for x in r[1:5]] for r in (l.split() for l in open(os.path.join(ws, "stages.txt")))}
    db = fv_mst_real.db_stats(os.path.join(ws, "database.db"), 15)
    ms = read_models(os.path.join(ws, "sparse"))
    v = {"pairs": db["pairs_tried"], "verified": db["pairs_verified"], "images": db["images"],
         "models": len(ms), "registered": sum(len(n) for _, n in ms),
         "loads": [st[k][i] for k in ("matcher", "mapper") for i in (2, 3)]}
    for k in ("matcher", "mapper"):
        v[k + "_wall"], v[k + "_cpu"] = st[k][0], st[k][1]
    v["sfm_wall"], v["sfm_cpu"] = v["matcher_wall"] + v["mapper_wall"], v["matcher_cpu"] + v["mapper_cpu"]
    evals = []
    if scene == "lego":
        evals.append(("", ms[0][0] if ms else None, os.path.join(data, "nerf-synthetic-lego", "gt")))
        v["registered_largest"] = len(ms[0][1]) if ms else 0
    else:
        for s in strecha + ("sceaux-castle",):
            cnt = [(sum(scene_of(n) == s for n in names), p) for p, names in ms]
            c, p = max(cnt) if cnt else (0, None)
            v["registered_" + s] = c
            if s in strecha:
                evals.append((s, p if c >= 3 else None, prefixed_gt(
                    os.path.join(data, s, "gt"), s + "__", os.path.join(out_dir, "mixed40", "gt_" + s))))
    for s, model, gt in evals:
        ev = evaluate_poses(ours, model, gt) if model else {}
        for k in ("auc1", "auc3", "auc5", "median_rotation_error_deg"):
            v[k + s] = ev.get(k, float("nan"))
    return v

def cell(runs, key, fmt, spread=True):
    """Mean over the runs, with [min-max] where they differ (if `spread`)."""
    xs = [r[key] for r in runs]
    mean, lo, hi = fmt % (sum(xs) / len(xs)), fmt % min(xs), fmt % max(xs)
    return mean if lo == hi or not spread else "%s [%s-%s]" % (mean, lo, hi)

def aucs(runs, suffix=""):
    """AUC@1 with its spread, AUC@3 and @5 as means."""
    return " / ".join(cell(runs, k + suffix, "%.1f", k == "auc1") for k in ("auc1", "auc3", "auc5"))

print("Machine:", machine)
print("| scene | extra edges / guided | runs | pairs matched / verified | matcher CPU s (wall) | mapper CPU s (wall) "
      "| SfM CPU s (wall) | load (1 min) | registered | AUC@1 / @3 / @5 deg | rot. err. (median deg) |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
lego_label = "lego %s px" % os.environ.get("LEGO_MAX_IMAGE_SIZE", "400")
for scene in ("lego", "mixed40"):
    configs = {}
    for ws in sorted(glob.glob(os.path.join(out_dir, scene, "e*_g*_r*"))):
        m = re.match(r"e(\d+)_g(\d)_r(\d+)$", os.path.basename(ws))
        stages = os.path.join(ws, "stages.txt")
        if m and os.path.isfile(stages) and any(l.startswith("mapper ") for l in open(stages)):
            configs.setdefault((int(m.group(1)), int(m.group(2))), []).append(measure(scene, ws))
    for (extra, guided), runs in sorted(configs.items()):
        t = lambda k: "%s (%s)" % (cell(runs, k + "_cpu", "%.1f"), cell(runs, k + "_wall", "%.0f", False))
        loads = [x for r in runs for x in r["loads"]]
        if scene == "lego":
            reg = "%s / %d" % (cell(runs, "registered_largest", "%d"), runs[0]["images"])
            auc = aucs(runs)
            rot = cell(runs, "median_rotation_error_deg", "%.3f", False)
        else:
            # registered: all models, then the most of each sub-scene in one model
            reg = "%s / %d in %s models (%s)" % (
                cell(runs, "registered", "%d"), runs[0]["images"], cell(runs, "models", "%d"),
                " + ".join(cell(runs, "registered_" + s, "%d") for s in strecha + ("sceaux-castle",)))
            auc = "; ".join(aucs(runs, s) for s in strecha)
            rot = " / ".join(cell(runs, "median_rotation_error_deg" + s, "%.3f", False) for s in strecha)
        print("| %s | %d / %s | %d | %s / %s | %s | %s | **%s** | %.1f-%.1f | %s | %s | %s |" % (
            lego_label if scene == "lego" else scene, extra, "on" if guided else "off", len(runs), cell(runs, "pairs", "%d"),
            cell(runs, "verified", "%d"), t("matcher"), t("mapper"), t("sfm"), min(loads), max(loads), reg, auc, rot))
EOF
}

case "${1:-}" in
  run)
    scene=$2; shift 2
    scene_setup "$scene"
    [[ -x "$OURS" ]] || { echo "build bin/colmap in $BUILD_DIR first" >&2; exit 2; }
    extract "$scene"
    for config in "$@"; do
      IFS=: read -r extra guided run <<< "$config"
      echo "$(date -u +%H:%M:%S) $scene extra:guided:run $config start (load $(load1))"
      run_config "$scene" "$extra" "$guided" "${run:-1}"
      echo "$(date -u +%H:%M:%S) $scene $config done (load $(load1))"
    done ;;
  report) report ;;
  *) sed -n 2,14p "$0"; exit 2 ;;
esac
