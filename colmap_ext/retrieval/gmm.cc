#include "colmap_ext/retrieval/gmm.h"

extern "C" {
#include <vl/generic.h>
#include <vl/gmm.h>
#include <vl/kmeans.h>
#include <vl/random.h>
}

#include <memory>

#include "colmap_ext/util/logging.h"

namespace salientgs {

void GaussianMixture::Train(const DescriptorMatrix& samples, const GmmTrainingOptions& options) {
  THROW_CHECK_GE(options.num_components, 1);
  THROW_CHECK_GE(options.max_iterations, 1);
  THROW_CHECK_MSG(samples.rows() >= options.num_components,
                  "a GMM with " << options.num_components << " components needs at least as many "
                                << "descriptors, got " << samples.rows());
  const vl_size dims = static_cast<vl_size>(samples.cols());
  const vl_size num_data = static_cast<vl_size>(samples.rows());
  const vl_size m = static_cast<vl_size>(options.num_components);

  const vl_size saved_threads = vl_get_max_threads();
  vl_set_num_threads(1);
  vl_rand_seed(vl_get_rand(), static_cast<vl_uint64>(options.seed));

  std::unique_ptr<VlKMeans, void (*)(VlKMeans*)> kmeans(vl_kmeans_new(VL_TYPE_FLOAT, VlDistanceL2),
                                                        vl_kmeans_delete);
  std::unique_ptr<VlGMM, void (*)(VlGMM*)> gmm(vl_gmm_new(VL_TYPE_FLOAT, dims, m), vl_gmm_delete);
  if (!kmeans || !gmm) {
    vl_set_num_threads(saved_threads);
    THROW_ERROR("VLFeat could not allocate the GMM (" << m << " components, " << dims << " dims)");
  }
  vl_kmeans_set_algorithm(kmeans.get(), VlKMeansLloyd);
  vl_kmeans_set_initialization(kmeans.get(), VlKMeansPlusPlus);
  vl_kmeans_set_max_num_iterations(kmeans.get(), 10);
  vl_kmeans_set_num_repetitions(kmeans.get(), 1);
  vl_gmm_set_initialization(gmm.get(), VlGMMKMeans);
  vl_gmm_set_kmeans_init_object(gmm.get(), kmeans.get());
  vl_gmm_set_max_num_iterations(gmm.get(), static_cast<vl_size>(options.max_iterations));
  vl_gmm_set_num_repetitions(gmm.get(), 1);
  vl_gmm_set_verbosity(gmm.get(), 0);
  // Variances below this (unit-norm descriptors: per-dimension values ~1e-2)
  // would make a component a spike on a few repeated descriptors.
  vl_gmm_set_covariance_lower_bound(gmm.get(), 1e-6);

  log_likelihood_ = vl_gmm_cluster(gmm.get(), samples.data(), num_data);
  vl_set_num_threads(saved_threads);

  num_components_ = options.num_components;
  dims_ = static_cast<int>(dims);
  const float* means = static_cast<const float*>(vl_gmm_get_means(gmm.get()));
  const float* variances = static_cast<const float*>(vl_gmm_get_covariances(gmm.get()));
  const float* priors = static_cast<const float*>(vl_gmm_get_priors(gmm.get()));
  means_.assign(means, means + m * dims);
  variances_.assign(variances, variances + m * dims);
  priors_.assign(priors, priors + m);
}

void GaussianMixture::SetParameters(int num_components, int dims, std::vector<float> means,
                                    std::vector<float> variances, std::vector<float> priors) {
  THROW_CHECK_GE(num_components, 1);
  THROW_CHECK_GE(dims, 1);
  THROW_CHECK_EQ(means.size(), size_t(num_components) * dims);
  THROW_CHECK_EQ(variances.size(), size_t(num_components) * dims);
  THROW_CHECK_EQ(priors.size(), size_t(num_components));
  num_components_ = num_components;
  dims_ = dims;
  means_ = std::move(means);
  variances_ = std::move(variances);
  priors_ = std::move(priors);
}

}  // namespace salientgs
