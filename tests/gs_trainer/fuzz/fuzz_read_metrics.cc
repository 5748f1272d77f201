// libFuzzer target: metrics.json's reader (the report's) on arbitrary text must return a report or
// throw salientgs::Error, never crash or throw anything else (e.g. a JSON type error).
#include <cstddef>
#include <cstdint>
#include <string>

#include "colmap_ext/util/logging.h"
#include "gs_trainer/train/metrics.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const salientgs::TrainingReport r = salientgs::ParseMetricsJson(text, "metrics.json");
    (void)r.MeanPsnr();
    (void)r.MeanPsnrPoseFit();
  } catch (const salientgs::Error&) {
  }
  return 0;
}
