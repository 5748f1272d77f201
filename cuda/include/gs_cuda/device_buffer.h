// SPDX-License-Identifier: BSD-3-Clause
// DeviceBuffer<T>: RAII owner of a plain cudaMalloc'ed array (movable, not copyable).
// Compiles without nvcc; every CUDA failure throws salientgs::Error (CUDA_CHECK).
#pragma once

#include <cuda_runtime_api.h>

#include <cstddef>
#include <utility>
#include <vector>

#include "cuda/include/gs_cuda/cuda_check.h"

namespace salientgs {
namespace cuda {

template <typename T>
class DeviceBuffer {
 public:
  DeviceBuffer() = default;
  explicit DeviceBuffer(size_t size) { Resize(size); }
  ~DeviceBuffer() { Release(); }
  DeviceBuffer(const DeviceBuffer&) = delete;
  DeviceBuffer& operator=(const DeviceBuffer&) = delete;
  DeviceBuffer(DeviceBuffer&& other) noexcept { Swap(other); }
  DeviceBuffer& operator=(DeviceBuffer&& other) noexcept {
    if (this != &other) {
      Release();
      Swap(other);
    }
    return *this;
  }

  // Sets the logical size. Reallocates (content lost) only when the capacity is too small,
  // so per-iteration scratch buffers stop allocating once they reached their peak size.
  void Resize(size_t size) {
    if (size > capacity_) {
      Release();
      if (size > 0) CUDA_CHECK(cudaMalloc(reinterpret_cast<void**>(&data_), size * sizeof(T)));
      capacity_ = size;
    }
    size_ = size;
  }
  void Release() {
    if (data_ != nullptr) cudaFree(data_);  // never throw from a destructor path
    data_ = nullptr;
    size_ = capacity_ = 0;
  }

  void ZeroAsync(cudaStream_t stream) {
    if (size_ > 0) CUDA_CHECK(cudaMemsetAsync(data_, 0, size_ * sizeof(T), stream));
  }
  // Copies host data in (resizing to its length); synchronous with respect to the host buffer.
  void CopyFromHost(const T* host, size_t size, cudaStream_t stream) {
    Resize(size);
    if (size > 0) {
      CUDA_CHECK(cudaMemcpyAsync(data_, host, size * sizeof(T), cudaMemcpyHostToDevice, stream));
      CUDA_CHECK(cudaStreamSynchronize(stream));
    }
  }
  void CopyFromHost(const std::vector<T>& host, cudaStream_t stream) { CopyFromHost(host.data(), host.size(), stream); }
  void CopyToHost(T* host, size_t size, cudaStream_t stream) const {
    THROW_CHECK_LE(size, size_);
    if (size > 0) {
      CUDA_CHECK(cudaMemcpyAsync(host, data_, size * sizeof(T), cudaMemcpyDeviceToHost, stream));
      CUDA_CHECK(cudaStreamSynchronize(stream));
    }
  }
  std::vector<T> ToHost(cudaStream_t stream) const {
    std::vector<T> host(size_);
    CopyToHost(host.data(), size_, stream);
    return host;
  }

  T* data() { return data_; }
  const T* data() const { return data_; }
  size_t size() const { return size_; }
  size_t capacity() const { return capacity_; }
  bool empty() const { return size_ == 0; }

 private:
  void Swap(DeviceBuffer& other) noexcept {
    std::swap(data_, other.data_);
    std::swap(size_, other.size_);
    std::swap(capacity_, other.capacity_);
  }

  T* data_ = nullptr;
  size_t size_ = 0;
  size_t capacity_ = 0;
};

}  // namespace cuda
}  // namespace salientgs
