#!/usr/bin/env bash
# End-to-end SfM benchmark (issue 7, SfM part; also issue 3's lego matching measurement):
#   colmap column: COLMAP 3.8 feature_extractor + exhaustive_matcher + mapper, then image_undistorter
#   ours column:   `colmap salientgs --skip_training 1` (feature_extractor + fv_mst_matcher +
#                  first_order_mapper), then the same image_undistorter
# on the same images with the same SIFT options, back to back on this machine.
#
# Usage: scripts/benchmark/end_to_end.sh run SCENE [COLUMN ...]   one scene, columns colmap ours (default both);
#          diagnostics after ours: ours_pairs_colmap_mapper, ours_gt_focal (see below)
#        scripts/benchmark/end_to_end.sh report                   results.tsv + markdown table from the runs
#                                                                 (REPORT_SCENES="a b ...": those scenes)
#   SCENE: fountain-P11 Herz-Jesus-P8 entry-P10 mixed40 lego chair-400 ship-400 lego-400 (orbit_benchmark.sh)
# Environment:
#   BUILD_DIR   our build (bin/colmap; default build)      OUT_DIR  default bench_out/end_to_end
#   LEGO_MAX_IMAGE_SIZE  SIFT resolution for lego (default 400: exhaustive matching of 100 views at the
#                        native 800 px does not fit the time box on 2 cores), both columns
#   MIXED_MAX_IMAGE_SIZE / MIXED_MAX_NUM_FEATURES  mixed40 SIFT (default 1024 / 4096, as in fv_mst_real.py)
# Per stage it records wall seconds, CPU seconds (user+sys, the number to compare on this shared machine)
# and the 1-minute load average before and after. The report adds pairs matched / verified (>= 15 inliers),
# images registered, points and pose accuracy against gt/ (`colmap evaluate_poses`, by image name);
# for mixed40 each Strecha sub-scene is scored against its own gt/ and registration is counted per sub-scene.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
# shellcheck source=common.sh
source "$ROOT/scripts/benchmark/common.sh"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
OUT_DIR="${OUT_DIR:-$ROOT/bench_out/end_to_end}"
SHARED_DATA="${SALIENTGS_SHARED_DATA:-$ROOT/../shared/data}"
REAL_COLMAP="${SALIENTGS_COLMAP_EXE:-/usr/bin/colmap}"
OURS="$BUILD_DIR/bin/colmap"
LEGO_MAX_IMAGE_SIZE="${LEGO_MAX_IMAGE_SIZE:-400}"
MIXED_MAX_IMAGE_SIZE="${MIXED_MAX_IMAGE_SIZE:-1024}"
MIXED_MAX_NUM_FEATURES="${MIXED_MAX_NUM_FEATURES:-4096}"
MIXED_SCENES=(fountain-P11 Herz-Jesus-P8 entry-P10 sceaux-castle)
export QT_QPA_PLATFORM=offscreen
[[ -x "$REAL_COLMAP" ]] || { echo "COLMAP not found at $REAL_COLMAP" >&2; exit 2; }

# The benchmark runs at niceness 5 (common.sh's timed).
export TIMED_NICE=5

scene_setup() {  # sets IMAGES GT SIFT_ARGS for $1
  SIFT_ARGS=()
  case "$1" in
    fountain-P11|Herz-Jesus-P8|entry-P10) IMAGES="$SHARED_DATA/$1/images"; GT="$SHARED_DATA/$1/gt" ;;
    lego) IMAGES="$SHARED_DATA/nerf-synthetic-lego/images"; GT="$SHARED_DATA/nerf-synthetic-lego/gt"
          SIFT_ARGS=(--SiftExtraction.max_image_size "$LEGO_MAX_IMAGE_SIZE") ;;
    chair-400|ship-400) IMAGES="$SHARED_DATA/nerf-synthetic-$1/images"; GT="$SHARED_DATA/nerf-synthetic-$1/gt" ;;
    lego-400)
      # lego's photos downscaled to 400x400 (ImageMagick Lanczos, as shared/data's README prepares its
      # 400 px scenes) with gt/ scaled to match, in the git-ignored output folder.
      IMAGES="$OUT_DIR/data/lego-400/images"; GT="$OUT_DIR/data/lego-400/gt"
      if [[ ! -f "$GT/cameras.txt" ]]; then
        local f src="$SHARED_DATA/nerf-synthetic-lego"
        mkdir -p "$IMAGES" "$GT"
        for f in "$src/images/"*; do
          "${CONVERT:-$(command -v convert-im6.q16 || command -v convert)}" "$f" -filter Lanczos -resize 400x400! -strip -quality 95 "$IMAGES/$(basename "$f")"
        done
        cp "$src/gt/images.txt" "$GT/"; : > "$GT/points3D.txt"
        awk '/^#/ { print; next } NF { printf "%s %s 400 400 %.10f %.10f %.10f %.10f\n", $1, $2, $5 / 2, $6 / 2, $7 / 2, $8 / 2 }' \
          "$src/gt/cameras.txt" > "$GT/cameras.txt"
      fi ;;
    mixed40)
      # One flat, unordered folder of the four scenes' photos (symbolic links named SCENE__NAME: salientgs
      # reads the photos of one folder, not of sub-folders).
      IMAGES="$OUT_DIR/mixed40/images"; GT=""
      if [[ ! -d "$IMAGES" ]]; then
        local s f
        mkdir -p "$IMAGES"
        for s in "${MIXED_SCENES[@]}"; do
          for f in "$SHARED_DATA/$s/images/"*; do ln -s "$f" "$IMAGES/${s}__$(basename "$f")"; done
        done
      fi
      SIFT_ARGS=(--SiftExtraction.max_image_size "$MIXED_MAX_IMAGE_SIZE"
                 --SiftExtraction.max_num_features "$MIXED_MAX_NUM_FEATURES") ;;
    *) echo "unknown scene $1" >&2; exit 2 ;;
  esac
}

# 1 when every photo has the same size (as `colmap salientgs --single_camera -1` decides)
one_size() { find -L "$1" -type f | xargs identify -format "%w %h\n" 2>/dev/null | sort -u | wc -l | grep -qx 1 && echo 1 || echo 0; }


undistort() {  # ws model: image_undistorter to PINHOLE into ws/undistorted
  local ws=$1 model=$2
  rm -rf "$ws/undistorted"
  timed "$ws/stages.txt" image_undistorter "$ws/image_undistorter.log" "$REAL_COLMAP" image_undistorter \
    --image_path "$IMAGES" --input_path "$model" --output_path "$ws/undistorted" --output_type COLMAP
}

run_colmap() {
  local ws="$OUT_DIR/$1/colmap"
  rm -rf "$ws"; mkdir -p "$ws/sparse"
  timed "$ws/stages.txt" feature_extractor "$ws/feature_extractor.log" "$REAL_COLMAP" feature_extractor \
    --database_path "$ws/database.db" --image_path "$IMAGES" --ImageReader.single_camera "$(one_size "$IMAGES")" \
    --SiftExtraction.use_gpu 0 "${SIFT_ARGS[@]}"
  timed "$ws/stages.txt" matcher "$ws/exhaustive_matcher.log" "$REAL_COLMAP" exhaustive_matcher \
    --database_path "$ws/database.db" --SiftMatching.use_gpu 0
  # min_model_size 5: Herz-Jesus-P8 has 8 photos, below COLMAP's default of 10.
  timed "$ws/stages.txt" mapper "$ws/mapper.log" "$REAL_COLMAP" mapper --database_path "$ws/database.db" \
    --image_path "$IMAGES" --output_path "$ws/sparse" --Mapper.min_model_size 5
  undistort "$ws" "$(largest_model "$ws/sparse")"
}

run_ours() {
  local ws="$OUT_DIR/$1/ours"
  [[ -x "$OURS" ]] || { echo "build bin/colmap in $BUILD_DIR first" >&2; exit 2; }
  rm -rf "$ws"; mkdir -p "$ws"
  E2E_CHILD_LOG="$ws/children.txt" E2E_REAL_COLMAP="$REAL_COLMAP" \
  SALIENTGS_COLMAP_EXE="$ROOT/scripts/benchmark/end_to_end_colmap_timer.sh" \
    timed "$ws/stages.txt" salientgs "$ws/salientgs.log" "$OURS" salientgs --image_path "$IMAGES" \
      --workspace_path "$ws" --skip_training 1 "${SIFT_ARGS[@]}"
  # `salientgs --skip_training 1` stops before its own undistortion stage; undistort as for COLMAP.
  undistort "$ws" "$ws/sparse/0"
}

# Diagnostics on ours' matched database (run after `ours`; not in the SfM table's columns):
# ours_pairs_colmap_mapper: COLMAP's mapper on the fv_mst_matcher pairs (which images it registers);
# ours_gt_focal (GT scenes): first_order_mapper with the GT focal length as a trusted prior.
run_ours_pairs_colmap_mapper() {
  local ws="$OUT_DIR/$1/ours_pairs_colmap_mapper"
  rm -rf "$ws"; mkdir -p "$ws/sparse"
  cp "$OUT_DIR/$1/ours/database.db" "$ws/database.db"
  timed "$ws/stages.txt" mapper "$ws/mapper.log" "$REAL_COLMAP" mapper --database_path "$ws/database.db" \
    --image_path "$IMAGES" --output_path "$ws/sparse" --Mapper.min_model_size 5
}
run_ours_gt_focal() {
  local ws="$OUT_DIR/$1/ours_gt_focal"
  [[ -n "$GT" ]] || { echo "$1 has no gt/" >&2; return 2; }
  rm -rf "$ws"; mkdir -p "$ws/sparse"
  cp "$OUT_DIR/$1/ours/database.db" "$ws/database.db"
  python3 - "$ws/database.db" "$GT/cameras.txt" <<'PY'
import sqlite3, struct, sys
f = [float(l.split()[4]) for l in open(sys.argv[2]) if l.strip() and not l.startswith("#")][0]
db = sqlite3.connect(sys.argv[1])
for cam, params in db.execute("SELECT camera_id, params FROM cameras").fetchall():
    p = list(struct.unpack("<%dd" % (len(params) // 8), params))
    p[0] = f  # SIMPLE_RADIAL / SIMPLE_PINHOLE / RADIAL: f first
    db.execute("UPDATE cameras SET params = ?, prior_focal_length = 1 WHERE camera_id = ?",
               (struct.pack("<%dd" % len(p), *p), cam))
db.commit()
PY
  timed "$ws/stages.txt" mapper "$ws/first_order_mapper.log" "$OURS" first_order_mapper \
    --database_path "$ws/database.db" --image_path "$IMAGES" --output_path "$ws/sparse"
  undistort "$ws" "$ws/sparse/0"
}

# Splits the salientgs run into its stages: COLMAP children (from the timer's log) plus the process's own
# CPU between them; writes "STAGE wall cpu load0 load1" lines like timed() does.
split_ours() {
  python3 - "$1" <<'EOF'
import sys
ws = sys.argv[1]
st = [l.split() for l in open(ws + "/stages.txt")]
total = next(r for r in st if r[0] == "salientgs")
wall, cpu, l0, l1 = float(total[1]), float(total[2]), total[3], total[4]
kids = [l.split() for l in open(ws + "/children.txt")]
stage_of = lambda c: "feature_extractor" if c == "feature_extractor" else (
    "matcher" if c == "matches_importer" or c.endswith("_matcher") else "other")
child_cpu, ends = {}, {}
for k in kids:
    s = stage_of(k[0])
    child_cpu[s] = child_cpu.get(s, 0.0) + float(k[4])
    ends[s] = (float(k[2]), float(k[6]))  # end time, the parent's own CPU then
self_total = cpu - sum(child_cpu.values())
start = float(total[5]); t_end = start + wall
fe_end, fe_self = ends["feature_extractor"]
m_end, m_self = ends.get("matcher", ends["feature_extractor"])
# Stage boundaries are the ends of the COLMAP children: extraction, then retrieval + matches_importer,
# then the in-process first_order_mapper.
rows = [("feature_extractor", fe_end - start, child_cpu["feature_extractor"] + fe_self),
        ("matcher", m_end - fe_end, child_cpu.get("matcher", 0.0) + m_self - fe_self),
        ("mapper", t_end - m_end, self_total - m_self + child_cpu.get("other", 0.0))]
for name, w, c in rows:
    print("%s %.2f %.2f %s %s" % (name, w, c, l0, l1))
EOF
}

report() {
  local results="$OUT_DIR/results.tsv"
  python3 - "$OUT_DIR" "$OURS" "$SHARED_DATA" "$results" "$ROOT" "${REPORT_SCENES:-}" <<'EOF'
import json, os, subprocess, sys, tempfile
out_dir, ours, data, results, root = sys.argv[1:6]
sys.path.insert(0, os.path.join(root, "scripts", "benchmark"))
import fv_mst_real
from fv_mst_real import db_stats, read_registered_names
scene_of = lambda name: name.split("__")[0] if "__" in name else "lego"
fv_mst_real.scene_of = scene_of  # db_stats counts cross-scene pairs by the same names
machine = subprocess.run("lscpu | sed -n 's/^Model name: *//p' | head -1", shell=True, capture_output=True,
                         text=True).stdout.strip() + ", %d cores" % os.cpu_count()
gts = {"fountain-P11": "fountain-P11", "Herz-Jesus-P8": "Herz-Jesus-P8", "entry-P10": "entry-P10",
       "lego": "nerf-synthetic-lego", "chair-400": "nerf-synthetic-chair-400", "ship-400": "nerf-synthetic-ship-400",
       "lego-400": os.path.join(os.path.abspath(out_dir), "data", "lego-400")}
def gt_focal(gt):  # the first camera's mean focal of a text model (PINHOLE fx fy or SIMPLE_* f)
    for line in open(os.path.join(gt, "cameras.txt")):
        if line.strip() and not line.startswith("#"):
            p = line.split()
            return (float(p[4]) + float(p[5])) / 2 if p[1] == "PINHOLE" else float(p[4])
def focal_error(ev, gt):  # percent, of the model camera used by most images (the first listed)
    f = list(ev.get("focal_lengths", {}).values())
    return "%.2f" % (100.0 * abs(f[0] / gt_focal(gt) - 1.0)) if f else ""
def stages(ws, column):
    path = os.path.join(ws, "stages.txt")
    if column == "ours":
        rows = subprocess.run(["bash", "-c", 'source "$0" __functions; split_ours "$1"',
                               os.path.join(root, "scripts", "benchmark", "end_to_end.sh"), ws],
                              capture_output=True, text=True, check=True).stdout.split("\n")
        rows = [r.split() for r in rows if r] + [l.split() for l in open(path) if l.startswith("image_undistorter")]
    else:
        rows = [l.split() for l in open(path)]
    return {r[0]: (float(r[1]), float(r[2]), r[3], r[4]) for r in rows}
models = fv_mst_real.read_models
def points(model):
    import struct
    return struct.unpack("<Q", open(os.path.join(model, "points3D.bin"), "rb").read(8))[0]
evaluate = lambda model, gt: fv_mst_real.evaluate_poses(ours, model, gt)
prefixed_gt = lambda scene: fv_mst_real.prefixed_gt(os.path.join(data, scene, "gt"), scene + "__",
                                                    os.path.join(out_dir, "mixed40", "gt_" + scene))
cols = ["scene", "column", "stage", "wall_s", "cpu_s", "load1_before", "load1_after", "images", "pairs_matched",
        "pairs_verified", "models", "registered", "points", "median_rot_deg", "median_rel_center", "auc1", "auc3",
        "auc5", "registered_per_subscene", "machine", "focal_error_pct"]
rows = []
scenes = sys.argv[6].split() if len(sys.argv) > 6 and sys.argv[6] else (
    "fountain-P11", "Herz-Jesus-P8", "entry-P10", "mixed40", "lego")
for scene in scenes:
    for column in ("colmap", "ours"):
        ws = os.path.join(out_dir, scene, column)
        if not os.path.isfile(os.path.join(ws, "stages.txt")):
            continue
        try:
            st = stages(ws, column)
        except Exception as e:
            print("skipping %s/%s: %s" % (scene, column, e), file=sys.stderr); continue
        db = db_stats(os.path.join(ws, "database.db"), 15)
        ms = models(os.path.join(ws, "sparse"))
        best = ms[0][0] if ms else None
        gt_dir = os.path.join(data, gts[scene], "gt") if scene in gts else ""
        ev = evaluate(best, gt_dir) if best and gt_dir else {}
        per = ""
        if scene == "mixed40":
            parts = []
            for s in ("fountain-P11", "Herz-Jesus-P8", "entry-P10", "sceaux-castle"):
                # the model holding most of the sub-scene's photos, and its pose error for that sub-scene
                cnt = [(sum(scene_of(n) == s for n in names), p) for p, names in ms]
                c, p = max(cnt) if cnt else (0, None)
                e = evaluate(p, prefixed_gt(s)) if p and s != "sceaux-castle" and c >= 3 else {}
                parts.append("%s:%d%s" % (s, c, "(rot %.3g deg, ctr %.3g)" % (e["median_rotation_error_deg"],
                             e["median_relative_center_error"]) if "median_rotation_error_deg" in e else ""))
            per = "; ".join(parts) + "; %d in all models" % sum(len(n) for _, n in ms)
        sfm = [0.0, 0.0]
        for name in ("feature_extractor", "matcher", "mapper", "image_undistorter"):
            if name not in st: continue
            w, c, l0, l1 = st[name]
            if name != "image_undistorter":
                sfm[0] += w; sfm[1] += c
            rows.append([scene, column, name, "%.1f" % w, "%.1f" % c, l0, l1] + [""] * 12 + [machine, ""])
        f = lambda k: ("%.4g" % ev[k]) if k in ev else ""
        rows.append([scene, column, "sfm_total", "%.1f" % sfm[0], "%.1f" % sfm[1], "", "", str(db["images"]),
                     str(db["pairs_tried"]), str(db["pairs_verified"]), str(len(ms)), str(len(ms[0][1]) if ms else 0),
                     str(points(best) if best else 0), f("median_rotation_error_deg"),
                     f("median_relative_center_error"), f("auc1"), f("auc3"), f("auc5"), per, machine,
                     focal_error(ev, gt_dir) if ev else ""])
with open(results, "w") as o:
    o.write("\t".join(cols) + "\n")
    for r in rows:
        o.write("\t".join(r) + "\n")
print(open(results).read())
# The markdown table for docs/benchmarks.md: wall / CPU seconds per stage, then the SfM result.
md = ["| scene | column | SIFT | matching | mapper | SfM total | load (1 min) | pairs matched / verified | "
      "registered | points | rot. err. (median deg) | centre err. (median, rel.) | AUC@1/3/5 deg | focal err. (%) |",
      "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
by = {}
for r in rows:
    by.setdefault((r[0], r[1]), {})[r[2]] = r
for (scene, column), st in by.items():
    ws = lambda k: "%s / %s" % (st[k][3], st[k][4]) if k in st else "-"
    loads = [float(x) for k in ("feature_extractor", "matcher", "mapper") if k in st for x in st[k][5:7]]
    t = st["sfm_total"]
    reg = "%s / %s" % (t[11], t[7]) + (" (largest of %s models)" % t[10] if t[10] not in ("0", "1") else "")
    if t[18]:
        reg += "; " + t[18]
    auc = "/".join(t[15:18]) if t[15] else "-"
    md.append("| %s | %s | %s | %s | %s | **%s** | %.1f-%.1f | %s / %s | %s | %s | %s | %s | %s | %s |" % (
        scene, "COLMAP" if column == "colmap" else "salientgs", ws("feature_extractor"), ws("matcher"),
        ws("mapper"), ws("sfm_total"), min(loads), max(loads), t[8], t[9], reg, t[12], t[13] or "-",
        t[14] or "-", auc, t[20] or "-"))
open(os.path.join(out_dir, "table.md"), "w").write("\n".join(md) + "\n")
print("\n".join(md))
EOF
}

main() {
  case "${1:-}" in
    run)
      local scene=$2; shift 2; local columns=("$@") c; [[ ${#columns[@]} -gt 0 ]] || columns=(colmap ours)
      scene_setup "$scene"
      for c in "${columns[@]}"; do
        echo "$(date -u +%H:%M:%S) $scene $c start (load $(load1))"
        "run_$c" "$scene"
        echo "$(date -u +%H:%M:%S) $scene $c done (load $(load1))"
      done ;;
    report) report ;;
    *) sed -n 2,21p "$0"; exit 2 ;;
  esac
}
# (sourced with __functions by report() for split_ours; one line, so an edit of this file during a
# long run cannot make bash read past it into the edited text)
[[ "${1:-}" == __functions ]] && return 0 2>/dev/null; main "$@"; exit $?
