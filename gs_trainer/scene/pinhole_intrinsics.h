// The pinhole intrinsics of a render camera, in pixels of the training
// resolution: u = fx*x/z + cx, v = fy*y/z + cy. A plain value of the scene
// layer, so the scene can convert cameras without knowing who refines them
// (pose/intrinsics_refiner.h does).
#pragma once

namespace salientgs {

struct PinholeIntrinsics {
  double fx = 1, fy = 1, cx = 0, cy = 0;
};

}  // namespace salientgs
