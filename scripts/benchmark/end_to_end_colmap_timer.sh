#!/usr/bin/env bash
# Stand-in for the real COLMAP under `colmap salientgs` (SALIENTGS_COLMAP_EXE points here), used by
# end_to_end.sh to split the pipeline's CPU time by stage: for every COLMAP child it appends to
# $E2E_CHILD_LOG one line
#   COMMAND START_EPOCH END_EPOCH WALL_S CHILD_CPU_S PARENT_SELF_CPU_AT_START PARENT_SELF_CPU_AT_END
# where the parent's own CPU (user+sys of the salientgs process, children excluded) is read from
# /proc/$PPID/stat, so the in-process stages (retrieval, first_order_mapper) can be timed between children.
set -uo pipefail
real="${E2E_REAL_COLMAP:-/usr/bin/colmap}"
log="${E2E_CHILD_LOG:?set E2E_CHILD_LOG}"
tick=$(getconf CLK_TCK)
parent_cpu() {  # fields 14 and 15 of /proc/PID/stat, after the ")" that ends the command name
  local rest; rest=$(sed 's/^.*) //' "/proc/$PPID/stat")
  awk -v t="$tick" '{ printf "%.2f", ($12 + $13) / t }' <<< "$rest"
}
p0=$(parent_cpu); t0=$EPOCHREALTIME
tmp=$(mktemp)
/usr/bin/time -o "$tmp" -f "%e %U %S" "$real" "$@"
rc=$?
t1=$EPOCHREALTIME; p1=$(parent_cpu)
read -r wall user sys < <(tail -1 "$tmp")
rm -f "$tmp"
awk -v c="$1" -v a="$t0" -v b="$t1" -v w="$wall" -v u="$user" -v s="$sys" -v p="$p0" -v q="$p1" \
  'BEGIN { printf "%s %.3f %.3f %s %.2f %s %s\n", c, a, b, w, u + s, p, q }' >> "$log"
exit $rc
