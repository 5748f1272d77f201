// SPDX-License-Identifier: BSD-3-Clause
// BA term of joint pose refinement (issue 6): mean reprojection distance of one view's fixed SfM
// observations through its current camera, and its gradient w.r.t. the view matrix and the
// intrinsics, added to the photometric camera gradient. One thread per observation; the CPU twin (the
// specification, with the formulas) is gs_trainer/render/cpu/reprojection.h.
#include "cuda/common/cuda_check.cuh"
#include "cuda/common/warp_reduce.cuh"
#include "cuda/include/gs_cuda/loss.h"
#include "cuda/loss/block_reduce.cuh"

namespace salientgs {
namespace cuda {
namespace {

constexpr int kThreads = 256;

__global__ void __launch_bounds__(kThreads)
    ReprojectionLossKernel(int count, RasterCamera cam, float weight, float eps2,
                           const float* __restrict__ obs,  // [M, 5]: x, y, X, Y, Z
                           double* __restrict__ sum_distance, float* __restrict__ v_camera) {
  const int j = blockIdx.x * blockDim.x + threadIdx.x;
  float d = 0.f;
  float v_view[12] = {0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f};
  float v_k[4] = {0.f, 0.f, 0.f, 0.f};  // fx, fy, cx, cy
  if (j < count) {
    const float* o = obs + 5 * j;
    const float* m = cam.viewmat;
    const float px = m[0] * o[2] + m[1] * o[3] + m[2] * o[4] + m[3];
    const float py = m[4] * o[2] + m[5] * o[3] + m[6] * o[4] + m[7];
    const float pz = m[8] * o[2] + m[9] * o[3] + m[10] * o[4] + m[11];
    if (pz > cam.near_plane) {
      const float iz = 1.f / pz;
      const float ru = cam.fx * px * iz + cam.cx - o[0];
      const float rv = cam.fy * py * iz + cam.cy - o[1];
      d = sqrtf(ru * ru + rv * rv + eps2);
      const float scale = weight / (static_cast<float>(count) * d);
      const float gu = scale * ru, gv = scale * rv;
      const float gp[3] = {gu * cam.fx * iz, gv * cam.fy * iz, -(gu * cam.fx * px + gv * cam.fy * py) * iz * iz};
      const float xh[4] = {o[2], o[3], o[4], 1.f};
#pragma unroll
      for (int r = 0; r < 3; ++r)
#pragma unroll
        for (int c = 0; c < 4; ++c) v_view[r * 4 + c] = gp[r] * xh[c];
      v_k[0] = gu * px * iz;
      v_k[1] = gv * py * iz;
      v_k[2] = gu;
      v_k[3] = gv;
    }
  }
  WarpSumAtomicAdd<12>(v_view, v_camera);
  WarpSumAtomicAdd<4>(v_k, v_camera + kViewMatrixGradientSize);
  BlockSumAtomicAdd(d, sum_distance);
}

}  // namespace

void ReprojectionLoss(const float* observations, int count, const RasterCamera& camera, float weight, float epsilon,
                      double* sum_distance, float* v_camera, cudaStream_t stream) {
  if (count <= 0) return;
  ReprojectionLossKernel<<<CeilDiv(count, kThreads), kThreads, 0, stream>>>(
      count, camera, weight, epsilon * epsilon, observations, sum_distance, v_camera);
  CUDA_CHECK_LAUNCH();
}

}  // namespace cuda
}  // namespace salientgs
