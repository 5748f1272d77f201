// libFuzzer target: ParseCamerasBinary must accept or throw salientgs::Error, never crash.
#include <cstddef>
#include <cstdint>
#include <string>

#include "colmap_ext/io/model_io.h"
#include "colmap_ext/util/logging.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  salientgs::Reconstruction reconstruction;
  try {
    salientgs::ParseCamerasBinary(bytes, "fuzz.bin", &reconstruction);
    // What was accepted must be usable: verification only throws.
    reconstruction.Verify();
  } catch (const salientgs::Error&) {
  }
  return 0;
}
