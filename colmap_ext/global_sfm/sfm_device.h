// Where the per-pair reductions of relative translations and epipolar
// adjustment run (colmap_ext_global_sfm_reductions, pair_reductions.h):
// auto (CUDA when built with it and a GPU is present), cpu or cuda.
#pragma once

#include "colmap_ext/util/enum_names.h"

namespace salientgs {

enum class SfmDevice { kAuto, kCpu, kCuda };
inline const auto& EnumNames(SfmDevice) {
  static constexpr EnumName<SfmDevice> kNames[] = {
      {SfmDevice::kAuto, "auto"}, {SfmDevice::kCpu, "cpu"}, {SfmDevice::kCuda, "cuda"}};
  return kNames;
}

}  // namespace salientgs
