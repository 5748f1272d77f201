# Shell helpers shared by the SfM benchmarks (sourced, not run).

load1() { cut -d' ' -f1 /proc/loadavg; }

# timed STAGES_FILE STAGE LOG cmd...: runs cmd (output to LOG, at niceness TIMED_NICE, default 0)
# and appends "STAGE wall cpu load_before load_after start_epoch peak_kib": wall seconds, user+sys
# CPU seconds of the command and its children, the 1-minute load before and after, the start, and
# the peak resident memory of its largest process. Returns the command's exit code.
timed() {
  local stages=$1 stage=$2 log=$3; shift 3
  local l0 t0 rc=0; l0=$(load1); t0=$EPOCHREALTIME
  nice -n "${TIMED_NICE:-0}" /usr/bin/time -o "$log.time" -f "%U %S %M" "$@" >"$log" 2>&1 || rc=$?
  local wall; wall=$(awk -v a="$t0" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.2f", b - a }')
  local usage; usage=$(tail -1 "$log.time" | awk '{ printf "%.2f %d", $1 + $2, $3 }')
  echo "$stage $wall ${usage% *} $l0 $(load1) $t0 ${usage#* }" >>"$stages"
  if ((rc != 0)); then echo "$stage failed (exit $rc), see $log" >&2; return "$rc"; fi
}

# largest_model DIR: the sub-model of DIR (COLMAP's mapper output: 0/, 1/, ...) with the most
# registered images, since COLMAP may split a scene; empty when DIR holds none.
largest_model() {
  local best="" n=0 m k
  for m in "$1"/*/; do
    [[ -f "$m/images.bin" ]] || continue
    k=$(python3 -c "import struct;print(struct.unpack('<Q',open('$m/images.bin','rb').read(8))[0])")
    if ((k > n)); then n=$k; best=${m%/}; fi
  done
  echo "$best"
}
