#!/usr/bin/env bash
# Packs binaries for the GPU machine: each binary plus every shared library ldd resolves for it
# that the target image does not provide (everything except the C runtime, libstdc++/libgcc and
# the NVIDIA driver), plus optional data folders, into one git-ignored folder that the device
# tool carries. The GPU machine has no COLMAP, OpenCV or Ceres, so the closure must be complete.
#
# Usage: scripts/make_device_bundle.sh -o .device_bundle [-d DATA_DIR[:NAME]]... BINARY...
#   Inside the bundle: bin/<binary>, lib/*.so*, data/<NAME>/..., env.sh (sets LD_LIBRARY_PATH).
#   Fails when the bundle exceeds $BUNDLE_LIMIT_MIB (default 60, the tool's limit is 64 MiB).
set -euo pipefail

out=""
data=()
while getopts "o:d:h" opt; do
  case "$opt" in
    o) out="$OPTARG" ;;
    d) data+=("$OPTARG") ;;
    h | *) sed -n '2,9p' "$0"; exit 1 ;;
  esac
done
shift $((OPTIND - 1))
if [[ -z "$out" || $# -eq 0 ]]; then
  echo "make_device_bundle.sh: need -o OUT_DIR and at least one binary (-h for help)" >&2
  exit 1
fi
limit_mib="${BUNDLE_LIMIT_MIB:-60}"

# Libraries the target image provides (glibc and the compiler runtime: newer there, backward
# compatible) or must provide itself (the driver: it has to match the kernel module).
is_system_lib() {
  case "$(basename "$1")" in
    linux-vdso.so* | ld-linux*.so* | libc.so* | libm.so* | libpthread.so* | libdl.so* | librt.so* | \
      libstdc++.so* | libgcc_s.so* | libcuda.so* | libnvidia-*.so*) return 0 ;;
    *) return 1 ;;
  esac
}

rm -rf "$out"
mkdir -p "$out/bin" "$out/lib" "$out/data"
for bin in "$@"; do
  [[ -x "$bin" ]] || { echo "make_device_bundle.sh: not an executable: $bin" >&2; exit 1; }
  cp -L "$bin" "$out/bin/"
  [[ -e "$bin.salientgs" ]] && cp "$bin.salientgs" "$out/bin/"  # the front-end's marker file
  # ldd prints "name => /path (addr)"; a missing library is an error, not a silent skip.
  if ldd "$bin" | grep -q "not found"; then
    echo "make_device_bundle.sh: unresolved libraries for $bin:" >&2
    ldd "$bin" | grep "not found" >&2
    exit 1
  fi
  while read -r lib; do
    [[ -n "$lib" ]] || continue
    is_system_lib "$lib" && continue
    cp -Ln "$lib" "$out/lib/" 2>/dev/null || true
  done < <(ldd "$bin" | awk '/=>/ {print $3}')
done
for spec in "${data[@]}"; do
  src="${spec%%:*}"
  name="${spec#*:}"
  [[ "$name" == "$spec" ]] && name="$(basename "$src")"
  [[ -d "$src" ]] || { echo "make_device_bundle.sh: not a folder: $src" >&2; exit 1; }
  cp -rL "$src" "$out/data/$name"
done
cat > "$out/env.sh" <<'ENV'
# source this on the GPU machine: the bundled libraries come first.
bundle_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
export LD_LIBRARY_PATH="$bundle_dir/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export PATH="$bundle_dir/bin:$PATH"
ENV

size_mib=$(( $(du -sb "$out" | cut -f1) / 1048576 ))
echo "bundle $out: $(ls "$out/bin" | wc -l) binaries, $(ls "$out/lib" | wc -l) libraries, ${size_mib} MiB"
if (( size_mib > limit_mib )); then
  echo "make_device_bundle.sh: bundle is ${size_mib} MiB, over the ${limit_mib} MiB limit" >&2
  exit 1
fi
