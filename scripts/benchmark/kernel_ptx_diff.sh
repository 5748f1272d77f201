#!/usr/bin/env bash
# Compares the PTX of one CUDA source at an older commit and in the working tree, registers and
# labels renamed, and prints ptxas's register and shared-memory use of each: a refactor of a kernel
# that leaves its PTX unchanged leaves its speed unchanged, which a CPU-only machine can show.
# Usage: scripts/benchmark/kernel_ptx_diff.sh BUILD_DIR (a CUDA build, sm_90) OLD_COMMIT cuda/raster/X.cu...
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="$(cd "$1" && pwd)"
old="$2"
shift 2
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
normalise() {
  grep -E "^\s+[a-z@]" "$1" | grep -vE "^\s+(\.loc|\.file|//)" |
    sed -E 's/%[a-z]+[0-9]+/%R/g; s/\$L__BB[0-9_]+/L/g; s/_Z[A-Za-z0-9_]+/SYM/g'
}
# The build's own compile command of SRC (compile_commands.json, either generator), made to write
# PTX of FILE to OUT instead; printed NUL-separated, with the folder to run it in first.
ptx_command() {
  python3 - "$build/compile_commands.json" "$root/$1" "$2" "$3" <<'PY'
import json, shlex, sys
db, src, file, out = sys.argv[1:]
entry = next(e for e in json.load(open(db)) if e["file"] == src)
args = entry["arguments"] if "arguments" in entry else shlex.split(entry["command"])
cmd, skip = [], False
for a in args:
    if skip:
        skip = False
    elif a in ("-o", "-c"):
        skip = a == "-o"
    elif a == src:
        cmd.append(file)
    elif not a.startswith("--generate-code") and not a.startswith("-gencode"):
        cmd.append(a)
cmd += ["-arch=sm_90", "-ptx", "-o", out]
sys.stdout.write("\0".join([entry["directory"]] + cmd))
PY
}
for src in "$@"; do
  name="$(basename "$src" .cu)"
  git -C "$root" show "$old:$src" >"$work/old_$name.cu"
  for version in old new; do
    file="$root/$src"
    # The old source compiles against today's headers (what it includes from the tree as it is).
    [[ "$version" == old ]] && file="$work/old_$name.cu"
    mapfile -d '' cmd < <(ptx_command "$src" "$file" "$work/$version.ptx")
    (cd "${cmd[0]}" && "${cmd[@]:1}")
    ptxas="$(dirname "${cmd[1]}")/ptxas"  # beside the build's nvcc
    normalise "$work/$version.ptx" >"$work/$version.norm"
    echo "$name ($version): $(wc -l <"$work/$version.norm") PTX instructions," \
      "$("$ptxas" -arch=sm_90 -v "$work/$version.ptx" -o /dev/null 2>&1 | grep -oE 'Used [0-9]+ registers.*' | head -1)"
  done
  echo "$name: $(diff "$work/old.norm" "$work/new.norm" | grep -c '^[<>]' || true) lines differ"
done
