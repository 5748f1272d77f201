#!/usr/bin/env bash
# Descriptor matching, ours against COLMAP's, on the same database and the same pairs:
# `colmap fv_mst_matcher` twice on copies of DATABASE with its matches removed, once with
# --FvMstMatching.descriptor_matcher salientgs (our matcher, then COLMAP's verification only) and
# once with colmap (COLMAP 3.8's matches_importer matches and verifies). Prints per matcher the
# wall and CPU seconds of the command, the matching / verification split from its summary, the
# raw matches and verified pairs, and the agreement of the two raw-match sets.
# Usage: scripts/benchmark/sift_matching.sh DATABASE [OUT_DIR]   (BUILD_DIR: our build, default build)
#   e.g. DATABASE = bench_out/end_to_end/mixed40/ours/database.db (SIFT of end_to_end.sh run mixed40 ours)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
OURS="$BUILD_DIR/bin/colmap"
src="$1"
out="${2:-$ROOT/bench_out/sift_matching}"
[[ -f "$src" ]] || { echo "no database $src" >&2; exit 2; }
[[ -x "$OURS" ]] || { echo "build bin/colmap in $BUILD_DIR first" >&2; exit 2; }
mkdir -p "$out"
echo "# $(date -u +%FT%TZ) $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores, load $(cut -d' ' -f1 /proc/loadavg)"
printf "matcher\twall_s\tcpu_s\tmatching_s\tverification_s\traw_matches\tverified_pairs\tload_after\n"
for matcher in salientgs colmap; do
  db="$out/$matcher.db"
  cp "$src" "$db"
  python3 -c "import sqlite3,sys; c=sqlite3.connect(sys.argv[1]); c.execute('DELETE FROM matches'); c.execute('DELETE FROM two_view_geometries'); c.commit(); c.execute('VACUUM')" "$db"
  t0=$EPOCHREALTIME
  /usr/bin/time -o "$out/$matcher.cpu" -f "%U %S" "$OURS" fv_mst_matcher --database_path "$db" \
    --FvMstMatching.descriptor_matcher "$matcher" --FvMstMatching.pair_list_path "$out/pairs_$matcher.txt" \
    > "$out/$matcher.log" 2>&1
  wall=$(python3 -c "print(round($EPOCHREALTIME - $t0, 1))")
  cpu=$(awk '{ printf "%.1f", $1 + $2 }' "$out/$matcher.cpu")
  matching=$(sed -n 's/.*time \(COLMAP \)\{0,1\}matching: *\([0-9hms.]*\).*/\2/p' "$out/$matcher.log")
  verification=$(sed -n 's/.*time COLMAP verification: *\([0-9hms.]*\).*/\1/p' "$out/$matcher.log")
  counts=$(python3 -c "
import sqlite3, sys
c = sqlite3.connect(sys.argv[1])
print(c.execute('SELECT COALESCE(SUM(rows), 0) FROM matches').fetchone()[0],
      c.execute('SELECT COUNT(*) FROM two_view_geometries WHERE rows >= 15').fetchone()[0])" "$db")
  printf "%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n" "$matcher" "$wall" "$cpu" "$matching" "${verification:--}" \
    $counts "$(cut -d' ' -f1 /proc/loadavg)"
done
cmp -s "$out/pairs_salientgs.txt" "$out/pairs_colmap.txt" || echo "WARNING: the two runs selected different pairs"
python3 - "$out/salientgs.db" "$out/colmap.db" <<'PY'
import sqlite3, sys, struct
def raw(path):
    c = sqlite3.connect(path)
    out = {}
    for pair_id, rows, data in c.execute("SELECT pair_id, rows, data FROM matches"):
        v = struct.unpack("<%dI" % (2 * rows), data or b"")
        out[pair_id] = set(zip(v[0::2], v[1::2]))
    return out
ours, colmap = raw(sys.argv[1]), raw(sys.argv[2])
shared = sum(len(ours[p] & colmap.get(p, set())) for p in ours)
n_ours, n_colmap = sum(map(len, ours.values())), sum(map(len, colmap.values()))
print(f"raw matches shared: {shared} of ours {n_ours} / COLMAP's {n_colmap} "
      f"({100 * shared / max(1, max(n_ours, n_colmap)):.1f} % of the larger)")
PY
