# Shell helpers shared by the SfM benchmarks (sourced, not run).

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
