#!/usr/bin/env bash
# GPU half of the end-to-end benchmark: packs, per scene and column of end_to_end.sh, the undistorted
# PINHOLE model that `colmap gs_train` needs, downscaled so the whole folder stays small:
#   BUNDLE/<scene>/<colmap|ours>/{images/, sparse/{cameras,images,points3D}.bin} and BUNDLE/MANIFEST.txt
# Images are resized to WIDTH px wide (JPEG q95, ImageMagick Lanczos as the shared data was prepared);
# cameras get width/height, fx, cx scaled by the x factor and fy, cy by the y factor, and the 2D
# observations in images.bin likewise (COLMAP's corner-origin pixels scale exactly). points3D are kept
# (the trainer initialises from them). Both columns keep the photos' names.
# Usage: scripts/benchmark/end_to_end_bundle.sh [SCENE:WIDTH ...]
#        (default fountain-P11:768 Herz-Jesus-P8:768 entry-P10:768 lego:400)
# Environment: OUT_DIR (end_to_end.sh's, default bench_out/end_to_end), BUNDLE (default .device_bundle_e2e),
#   COLUMNS (default "colmap ours"; ours_first_order = our mapper without its final BA, made by
#   first_order_column.sh; ours_gt_focal = our poses from a mapper run given the GT focal length,
#   a diagnostic made by hand: see docs/benchmarks.md "End to end")
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
OUT_DIR="${OUT_DIR:-$ROOT/bench_out/end_to_end}"
BUNDLE="${BUNDLE:-$ROOT/.device_bundle_e2e}"
REAL_COLMAP="${SALIENTGS_COLMAP_EXE:-/usr/bin/colmap}"
CONVERT=/usr/bin/convert
SPECS=("$@")
[[ ${#SPECS[@]} -gt 0 ]] || SPECS=(fountain-P11:768 Herz-Jesus-P8:768 entry-P10:768 lego:400)
mkdir -p "$BUNDLE"
manifest="$BUNDLE/MANIFEST.txt"
for spec in "${SPECS[@]}"; do
  scene=${spec%%:*}; width=${spec#*:}
  for column in ${COLUMNS:-colmap ours}; do
    src="$OUT_DIR/$scene/$column/undistorted"
    [[ -d "$src/sparse" ]] || { echo "skipping $scene/$column: no $src/sparse" >&2; continue; }
    dst="$BUNDLE/$scene/$column"
    rm -rf "$dst"; mkdir -p "$dst/images" "$dst/sparse"
    tmp=$(mktemp -d)
    "$REAL_COLMAP" model_converter --input_path "$src/sparse" --output_path "$tmp" --output_type TXT > /dev/null
    # Per-camera size after resizing (the undistorter may give each camera its own size).
    python3 - "$tmp" "$width" <<'EOF'
import sys
d, width = sys.argv[1], int(sys.argv[2])
cams, scale, out = {}, {}, []
for l in open(d + "/cameras.txt"):
    if l.startswith("#") or not l.strip():
        out.append(l); continue
    p = l.split()
    # The undistorter writes PINHOLE, or SIMPLE_PINHOLE (f, cx, cy) for a SIMPLE_* input camera.
    assert p[1] in ("PINHOLE", "SIMPLE_PINHOLE"), "expected the undistorter's pinhole cameras, got " + p[1]
    w, h = int(p[2]), int(p[3])
    W, H = width, max(1, round(h * width / w))
    sx, sy = W / w, H / h
    if p[1] == "PINHOLE":
        fx, fy, cx, cy = map(float, p[4:8])
    else:
        fx, cx, cy = map(float, p[4:7])
        fy = fx
    scale[p[0]] = (sx, sy)
    out.append("%s PINHOLE %d %d %.10g %.10g %.10g %.10g\n" % (p[0], W, H, fx * sx, fy * sy, cx * sx, cy * sy))
open(d + "/cameras.txt", "w").writelines(out)
# Keep only the 2D observations of 3D points (the rest is most of the file and unused by the trainer),
# re-indexed so the tracks in points3D.txt still point at them.
out, k, cam, img, index = [], 0, None, None, {}
for l in open(d + "/images.txt"):
    if l.startswith("#"):
        out.append(l); continue
    if k % 2 == 0:
        img, cam = l.split()[0], l.split()[8]
        out.append(l)
    else:
        sx, sy = scale[cam]
        p, q = l.split(), []
        for i in range(0, len(p), 3):
            if p[i + 2] == "-1":
                continue
            index[(img, str(i // 3))] = str(len(q) // 3)
            q += ["%.4f" % (float(p[i]) * sx), "%.4f" % (float(p[i + 1]) * sy), p[i + 2]]
        out.append(" ".join(q) + "\n")
    k += 1
open(d + "/images.txt", "w").writelines(out)
out = []
for l in open(d + "/points3D.txt"):
    if l.startswith("#") or not l.strip():
        out.append(l); continue
    p = l.split()
    track = [x for j in range(8, len(p), 2) for x in (p[j], index[(p[j], p[j + 1])])]
    out.append(" ".join(p[:8] + track) + "\n")
open(d + "/points3D.txt", "w").writelines(out)
# the resize jobs: image name and target size
with open(d + "/resize.txt", "w") as f:
    k = 0
    for l in open(d + "/images.txt"):
        if l.startswith("#"): continue
        if k % 2 == 0:
            p = l.split()
            c = [c for c in open(d + "/cameras.txt") if c.split()[:1] == [p[8]]][0].split()
            f.write("%s %s %s\n" % (" ".join(p[9:]), c[2], c[3]))
        k += 1
EOF
    while read -r name w h; do
      mkdir -p "$(dirname "$dst/images/$name")"
      nice -n 5 "$CONVERT" "$src/images/$name" -filter Lanczos -resize "${w}x${h}!" -strip -quality 95 "$dst/images/$name"
    done < "$tmp/resize.txt"
    rm "$tmp/resize.txt"
    "$REAL_COLMAP" model_converter --input_path "$tmp" --output_path "$dst/sparse" --output_type BIN > /dev/null
    rm -rf "$tmp"
  done
done
# Manifest over everything in the bundle.
{
  echo "# End-to-end SfM models for gs_train (written by scripts/benchmark/end_to_end_bundle.sh, $(date -u +%FT%TZ))"
  echo "# scene/column: which SfM made the poses and points; images in the folder; camera(s) after resizing"
  for d in "$BUNDLE"/*/*/; do
    d=${d%/}; rel=${d#"$BUNDLE"/}
    [[ -d "$d/sparse" ]] || continue
    case "${rel#*/}" in
      colmap) what="COLMAP 3.8 feature_extractor + exhaustive_matcher + mapper (largest model), image_undistorter" ;;
      ours)   what="colmap salientgs --skip_training 1 (fv_mst_matcher + first_order_mapper), image_undistorter" ;;
      ours_first_order) what="first_order_mapper --FirstOrderMapper.skip_bundle_adjustment 1 on ours' database (first_order_column.sh), image_undistorter" ;;
      ours_gt_focal) what="DIAGNOSTIC: salientgs's matched database with the GT focal length set as a trusted prior, first_order_mapper, image_undistorter" ;;
    esac
    n=$(find "$d/images" -type f | wc -l)
    tmp=$(mktemp -d)
    "$REAL_COLMAP" model_converter --input_path "$d/sparse" --output_path "$tmp" --output_type TXT > /dev/null
    cams=$(grep -v '^#' "$tmp/cameras.txt" | awk '{ printf "%s %sx%s f=%.1f,%.1f c=%.1f,%.1f; ", $2, $3, $4, $5, $6, $7, $8 }')
    pts=$(grep -vc '^#' "$tmp/points3D.txt" || true)
    rm -rf "$tmp"
    echo "$rel: $what; $n images; $pts points3D; cameras: $cams"
  done
  echo "total size: $(du -sh "$BUNDLE" | cut -f1)"
} > "$manifest"
cat "$manifest"
