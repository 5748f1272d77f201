// libFuzzer target: a gs_train checkpoint from arbitrary bytes must parse or throw salientgs::Error,
// never crash or allocate without bound, and what parses has consistent shapes.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "colmap_ext/util/logging.h"
#include "gs_trainer/io/checkpoint.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const salientgs::TrainingCheckpoint c = salientgs::ParseCheckpoint(bytes, "fuzz checkpoint");
    c.params.CheckShapes();
    if (c.optimizer.m.Size() != c.params.Size()) std::abort();
  } catch (const salientgs::Error&) {
  }
  return 0;
}
