#include "cuda/include/gs_cuda/device.h"

#include "cuda/include/gs_cuda/cuda_check.h"

namespace salientgs {
namespace cuda {
namespace {

__global__ void SaxpyKernel(int n, float a, const float* __restrict__ x /*[n]*/, float* __restrict__ y /*[n]*/) {
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i < n) y[i] = a * x[i] + y[i];
}

}  // namespace

bool BuiltWithCuda() { return true; }

bool DeviceAvailable() {
  int count = 0;
  if (cudaGetDeviceCount(&count) != cudaSuccess) {
    cudaGetLastError();  // clear the sticky "no device" error
    return false;
  }
  return count > 0;
}

std::string DeviceDescription() {
  int count = 0;
  const cudaError_t err = cudaGetDeviceCount(&count);
  if (err != cudaSuccess) {
    cudaGetLastError();
    return std::string("no CUDA device: ") + cudaGetErrorString(err);
  }
  if (count == 0) return "no CUDA device";
  cudaDeviceProp prop;
  CUDA_CHECK(cudaGetDeviceProperties(&prop, 0));
  std::ostringstream ss;
  ss << prop.name << " (sm_" << prop.major << prop.minor << ", "
     << prop.totalGlobalMem / (1024.0 * 1024.0 * 1024.0) << " GiB)";
  return ss.str();
}

void Saxpy(float a, const std::vector<float>& x, std::vector<float>* y) {
  THROW_CHECK_EQ(x.size(), y->size());
  if (!DeviceAvailable()) THROW_ERROR("Saxpy: " << DeviceDescription());
  const int n = static_cast<int>(x.size());
  if (n == 0) return;
  float* d_x = nullptr;
  float* d_y = nullptr;
  CUDA_CHECK(cudaMalloc(&d_x, n * sizeof(float)));
  CUDA_CHECK(cudaMalloc(&d_y, n * sizeof(float)));
  CUDA_CHECK(cudaMemcpy(d_x, x.data(), n * sizeof(float), cudaMemcpyHostToDevice));
  CUDA_CHECK(cudaMemcpy(d_y, y->data(), n * sizeof(float), cudaMemcpyHostToDevice));
  constexpr int kBlock = 256;
  SaxpyKernel<<<(n + kBlock - 1) / kBlock, kBlock>>>(n, a, d_x, d_y);
  CUDA_CHECK_LAUNCH();
  CUDA_CHECK(cudaMemcpy(y->data(), d_y, n * sizeof(float), cudaMemcpyDeviceToHost));
  CUDA_CHECK(cudaFree(d_x));
  CUDA_CHECK(cudaFree(d_y));
}

}  // namespace cuda
}  // namespace salientgs
