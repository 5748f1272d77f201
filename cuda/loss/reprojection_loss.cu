// SPDX-License-Identifier: BSD-3-Clause
// BA term of joint pose refinement: the mean penalty of one view's SfM observations through its
// current camera, and its gradient w.r.t. the view matrix, the intrinsics and (free track points)
// the points, added to the photometric camera gradient. One thread per observation; the CPU twin
// (the specification, with the formulas) is gs_trainer/render/cpu/reprojection.h.
#include "cuda/include/gs_cuda/cuda_check.h"
#include "cuda/common/warp_reduce.cuh"
#include "cuda/include/gs_cuda/loss.h"
#include "cuda/loss/block_reduce.cuh"

namespace salientgs {
namespace cuda {
namespace {

constexpr int kThreads = 256;

__device__ __forceinline__ float HuberSlope(float s, float delta) {
  return fabsf(s) <= delta ? s : copysignf(delta, s);
}

__device__ __forceinline__ float Huber(float s, float delta) {
  const float a = fabsf(s);
  return a <= delta ? 0.5f * s * s : delta * (a - 0.5f * delta);
}

__global__ void __launch_bounds__(kThreads)
    ReprojectionLossKernel(int count, RasterCamera cam, ReprojectionTerm term,
                           const ReprojectionObservation* __restrict__ obs, const float* __restrict__ points,
                           double* __restrict__ sums, float* __restrict__ v_camera, float* __restrict__ v_points) {
  const int j = blockIdx.x * blockDim.x + threadIdx.x;
  float distance = 0.f, penalty = 0.f;
  float v_view[12] = {0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f};
  float v_k[4] = {0.f, 0.f, 0.f, 0.f};  // fx, fy, cx, cy
  if (j < count) {
    const ReprojectionObservation o = obs[j];
    const float X = points[3 * o.point], Y = points[3 * o.point + 1], Z = points[3 * o.point + 2];
    const float* m = cam.viewmat;
    const float px = m[0] * X + m[1] * Y + m[2] * Z + m[3];
    const float py = m[4] * X + m[5] * Y + m[6] * Z + m[7];
    const float pz = m[8] * X + m[9] * Y + m[10] * Z + m[11];
    if (pz > cam.near_plane) {
      const float iz = 1.f / pz;
      const float ru = cam.fx * px * iz + cam.cx - o.x;
      const float rv = cam.fy * py * iz + cam.cy - o.y;
      distance = sqrtf(ru * ru + rv * rv);
      float du, dv;
      if (term.penalty == kReprojectionHuber) {
        penalty = Huber(ru, term.huber_delta) + Huber(rv, term.huber_delta);
        du = HuberSlope(ru, term.huber_delta);
        dv = HuberSlope(rv, term.huber_delta);
      } else {
        penalty = sqrtf(ru * ru + rv * rv + term.epsilon * term.epsilon);
        du = ru / penalty;
        dv = rv / penalty;
      }
      const float scale = term.weight / static_cast<float>(count);
      const float gu = scale * du, gv = scale * dv;
      const float gp[3] = {gu * cam.fx * iz, gv * cam.fy * iz, -(gu * cam.fx * px + gv * cam.fy * py) * iz * iz};
      const float xh[4] = {X, Y, Z, 1.f};
#pragma unroll
      for (int r = 0; r < 3; ++r)
#pragma unroll
        for (int c = 0; c < 4; ++c) v_view[r * 4 + c] = gp[r] * xh[c];
      v_k[0] = gu * px * iz;
      v_k[1] = gv * py * iz;
      v_k[2] = gu;
      v_k[3] = gv;
      if (v_points != nullptr) {
        // dL/dX = R^T dL/dp (atomics: a model may list one point twice in a view).
#pragma unroll
        for (int c = 0; c < 3; ++c)
          atomicAdd(v_points + 3 * o.point + c, m[c] * gp[0] + m[4 + c] * gp[1] + m[8 + c] * gp[2]);
      }
    }
  }
  WarpSumAtomicAdd<12>(v_view, v_camera);
  WarpSumAtomicAdd<4>(v_k, v_camera + kViewMatrixGradientSize);
  BlockSumAtomicAdd(distance, sums);
  BlockSumAtomicAdd(penalty, sums + 1);
}

}  // namespace

void ReprojectionLoss(const ReprojectionObservation* observations, int count, const float* points,
                      const RasterCamera& camera, const ReprojectionTerm& term, double* sums, float* v_camera,
                      float* v_points, cudaStream_t stream) {
  if (count <= 0) return;
  ReprojectionLossKernel<<<CeilDiv(count, kThreads), kThreads, 0, stream>>>(count, camera, term, observations, points,
                                                                             sums, v_camera, v_points);
  CUDA_CHECK_LAUNCH();
}

}  // namespace cuda
}  // namespace salientgs
