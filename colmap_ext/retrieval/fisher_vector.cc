#include "colmap_ext/retrieval/fisher_vector.h"

extern "C" {
#include <vl/fisher.h>
}

#include <omp.h>

#include <atomic>

#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/progress.h"

namespace salientgs {

Eigen::VectorXf EncodeFisherVector(const GaussianMixture& gmm, const DescriptorMatrix& descriptors) {
  THROW_CHECK_GE(gmm.NumComponents(), 1);
  Eigen::VectorXf fv = Eigen::VectorXf::Zero(FisherVectorDims(gmm));
  if (descriptors.rows() == 0) return fv;
  THROW_CHECK_EQ(descriptors.cols(), gmm.Dims());
  vl_fisher_encode(fv.data(), VL_TYPE_FLOAT, gmm.Means().data(), gmm.Dims(), gmm.NumComponents(),
                   gmm.Variances().data(), gmm.Priors().data(), descriptors.data(),
                   static_cast<vl_size>(descriptors.rows()), VL_FISHER_FLAG_IMPROVED);
  return fv;
}

FisherVectors EncodeFisherVectors(const GaussianMixture& gmm, int num_images,
                                  const std::function<DescriptorMatrix(int)>& descriptors_of,
                                  int num_threads) {
  const int n = num_images;
  FisherVectors out(n, FisherVectorDims(gmm));
  ProgressBar progress("Fisher vectors", n, "images");
  std::atomic<int> done{0};
  const int threads = num_threads > 0 ? num_threads : omp_get_max_threads();
  bool failed = false;
  std::string failure;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int i = 0; i < n; ++i) {
    try {
      out.row(i) = EncodeFisherVector(gmm, descriptors_of(i)).transpose();
    } catch (const std::exception& e) {
#pragma omp critical
      {
        failed = true;
        failure = e.what();
      }
    }
    const int finished = ++done;
    if (omp_get_thread_num() == 0) progress.Update(finished);
  }
  if (failed) THROW_ERROR("Fisher-vector encoding failed: " << failure);
  progress.Finish();
  return out;
}

}  // namespace salientgs
