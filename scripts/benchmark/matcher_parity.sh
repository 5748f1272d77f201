#!/usr/bin/env bash
# Matcher parity with the released reference: `colmap fv_mst_matcher` with chosen
# --FvMstMatching.extra_edges_per_image and --SiftMatching.guided_matching, then
# `colmap first_order_mapper`, on one SIFT database per scene (the feature_extractor call of
# end_to_end.sh, run once and shared by every configuration).
#
# Usage: scripts/benchmark/matcher_parity.sh run SCENE CONFIG...   SCENE: lego | mixed40
#          CONFIG: EXTRA:GUIDED, e.g. 0:0 (no extra edges, no guided matching) 3:1 (the reference's)
#        scripts/benchmark/matcher_parity.sh report                 markdown table of every run
# Environment: BUILD_DIR (our build, default build), OUT_DIR (default bench_out/matcher_parity),
#   LEGO_MAX_IMAGE_SIZE / MIXED_MAX_IMAGE_SIZE / MIXED_MAX_NUM_FEATURES as in end_to_end.sh.
# Per stage: wall and CPU seconds (user+sys with children); the report adds pairs matched / verified
# (>= 15 inliers), images registered and the pose accuracy against gt/ (`colmap evaluate_poses`;
# for mixed40 per Strecha sub-scene, in the model holding most of its photos).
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

run_config() {  # scene extra guided
  local ws="$OUT_DIR/$1/e$2_g$3"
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
fv_mst_real.scene_of = lambda name: name.split("__")[0] if "__" in name else "lego"
strecha = ("fountain-P11", "Herz-Jesus-P8", "entry-P10")
machine = subprocess.run("lscpu | sed -n 's/^Model name: *//p' | head -1", shell=True, capture_output=True,
                         text=True).stdout.strip() + ", %d cores" % os.cpu_count()
print("Machine:", machine)
print("| scene | extra edges / guided | pairs matched / verified | matcher wall / CPU s | mapper wall / CPU s "
      "| SfM wall / CPU s | load (1 min) | registered | AUC@1/3/5 deg | rot. err. (median deg) |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for scene in ("lego", "mixed40"):
    for ws in sorted(glob.glob(os.path.join(out_dir, scene, "e*_g*"))):
        m = re.match(r"e(\d+)_g(\d)$", os.path.basename(ws))
        if not m or not os.path.isfile(os.path.join(ws, "stages.txt")):
            continue
        st = {r[0]: r[1:] for r in (l.split() for l in open(os.path.join(ws, "stages.txt")))}
        if "mapper" not in st:
            continue
        db = fv_mst_real.db_stats(os.path.join(ws, "database.db"), 15)
        ms = read_models(os.path.join(ws, "sparse"))
        t = lambda k: "%.1f / %.1f" % (float(st[k][0]), float(st[k][1]))
        total = "%.1f / %.1f" % tuple(sum(float(st[k][i]) for k in ("matcher", "mapper")) for i in (0, 1))
        loads = [float(st[k][i]) for k in ("matcher", "mapper") for i in (2, 3)]
        if scene == "lego":
            ev = evaluate_poses(ours, ms[0][0], os.path.join(data, "nerf-synthetic-lego", "gt")) if ms else {}
            reg = "%d / %d" % (len(ms[0][1]) if ms else 0, db["images"])
            auc = "%.1f / %.1f / %.1f" % (ev["auc1"], ev["auc3"], ev["auc5"]) if ev else "-"
            rot = "%.3f" % ev["median_rotation_error_deg"] if ev else "-"
        else:
            regs, aucs, rots = [], [], []
            for s in strecha + ("sceaux-castle",):
                cnt = [(sum(fv_mst_real.scene_of(n) == s for n in names), p) for p, names in ms]
                c, p = max(cnt) if cnt else (0, None)
                regs.append("%s %d" % (s.split("-")[0], c))
                if s in strecha:
                    gt = prefixed_gt(os.path.join(data, s, "gt"), s + "__", os.path.join(out_dir, "mixed40", "gt_" + s))
                    ev = evaluate_poses(ours, p, gt) if p and c >= 3 else {}
                    aucs.append("%.1f/%.1f/%.1f" % (ev["auc1"], ev["auc3"], ev["auc5"]) if ev else "-")
                    rots.append("%.3f" % ev["median_rotation_error_deg"] if ev else "-")
            reg = "%d / %d in %d models (%s)" % (sum(len(n) for _, n in ms), db["images"], len(ms), ", ".join(regs))
            auc = "; ".join(aucs) + " (fountain; Herz-Jesus; entry)"
            rot = " / ".join(rots)
        print("| %s | %s / %s | %d / %d | %s | %s | **%s** | %.1f-%.1f | %s | %s | %s |" % (
            scene, m.group(1), "on" if m.group(2) == "1" else "off", db["pairs_tried"], db["pairs_verified"],
            t("matcher"), t("mapper"), total, min(loads), max(loads), reg, auc, rot))
EOF
}

case "${1:-}" in
  run)
    scene=$2; shift 2
    scene_setup "$scene"
    [[ -x "$OURS" ]] || { echo "build bin/colmap in $BUILD_DIR first" >&2; exit 2; }
    extract "$scene"
    for config in "$@"; do
      echo "$(date -u +%H:%M:%S) $scene extra:guided $config start (load $(load1))"
      run_config "$scene" "${config%%:*}" "${config##*:}"
      echo "$(date -u +%H:%M:%S) $scene $config done (load $(load1))"
    done ;;
  report) report ;;
  *) sed -n 2,14p "$0"; exit 2 ;;
esac
