#include "colmap_ext/retrieval/fv_retrieval.h"

#include <algorithm>
#include <numeric>

#include "colmap_ext/retrieval/descriptor_sampling.h"
#include "colmap_ext/retrieval/fisher_vector.h"
#include "colmap_ext/retrieval/gmm.h"
#include "colmap_ext/retrieval/pca.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"
#include "colmap_ext/util/timer.h"

namespace salientgs {

RetrievalResult RetrieveImagePairs(const std::vector<FeatureDescriptors>& descriptors,
                                   const std::vector<std::string>& names,
                                   const FvMstMatchingOptions& options) {
  THROW_CHECK_MSG(options.Check(), "invalid FvMstMatching options (see the log above)");
  THROW_CHECK_EQ(descriptors.size(), names.size());
  RetrievalResult result;
  Timer timer;

  // 1. Keep images that have descriptors; sample each (seeded by input index).
  std::vector<int> kept;  // input index of each retained image
  std::vector<FeatureDescriptors> samples;
  for (size_t i = 0; i < descriptors.size(); ++i) {
    if (descriptors[i].rows() == 0) {
      LOG(WARNING) << "Image " << names[i] << " has no SIFT descriptors; it is skipped (no pairs). "
                   << "Re-run feature_extractor on it if it should be matched.";
      result.skipped_images.push_back(static_cast<int>(i));
      continue;
    }
    THROW_CHECK_MSG(descriptors[i].cols() == 128,
                    "image " << names[i] << " has " << descriptors[i].cols()
                             << "-dimensional descriptors; SIFT (128) is expected");
    kept.push_back(static_cast<int>(i));
    samples.push_back(SampleImageDescriptors(descriptors[i], options.descriptors_per_image,
                                             options.seed, i));
  }
  if (kept.size() < 2) {
    THROW_ERROR("Only " << kept.size() << " image(s) have SIFT descriptors; at least 2 are needed. "
                        << "Run `colmap feature_extractor` on the database first.");
  }
  const int n = static_cast<int>(kept.size());
  const DescriptorMatrix training =
      SampleTrainingDescriptors(samples, options.max_training_descriptors, options.seed);
  result.num_training_descriptors = static_cast<int>(training.rows());
  result.timings.sampling_s = timer.ElapsedSeconds();
  LOG(INFO) << "Sampled " << training.rows() << " training descriptors from " << n << " images in "
            << FormatDuration(result.timings.sampling_s);

  // 2. PCA (optional).
  timer.Restart();
  PcaProjection pca;
  const int pca_dims = std::min<int>(options.pca_dims, static_cast<int>(training.rows()) - 1);
  if (options.pca_dims > 0 && pca_dims >= 1 && pca_dims < 128) {
    pca.Fit(training, pca_dims);
  } else {
    pca.SetIdentity(128);
  }
  const DescriptorMatrix projected = pca.Project(training);
  result.descriptor_dims = pca.OutputDims();
  result.pca_explained_variance = pca.ExplainedVariance();
  result.timings.pca_s = timer.ElapsedSeconds();

  // 3. GMM vocabulary.
  timer.Restart();
  GmmTrainingOptions gmm_options;
  gmm_options.num_components = std::min<int>(options.num_components, static_cast<int>(projected.rows()));
  if (gmm_options.num_components < options.num_components) {
    LOG(WARNING) << "Only " << projected.rows() << " descriptors: the GMM gets "
                 << gmm_options.num_components << " components instead of " << options.num_components;
  }
  gmm_options.max_iterations = options.gmm_max_iterations;
  gmm_options.seed = static_cast<uint64_t>(options.seed);
  GaussianMixture gmm;
  gmm.Train(projected, gmm_options);
  result.timings.gmm_s = timer.ElapsedSeconds();
  LOG(INFO) << "GMM: " << gmm.NumComponents() << " components x " << gmm.Dims() << " dims trained in "
            << FormatDuration(result.timings.gmm_s);

  // 4. Fisher vectors.
  timer.Restart();
  const FisherVectors vectors = EncodeFisherVectors(
      gmm, n,
      [&](int r) {
        std::vector<int> all(samples[r].rows());
        std::iota(all.begin(), all.end(), 0);
        return pca.Project(ToUnitRootSift(samples[r], all));
      },
      options.num_threads);
  result.fisher_vector_dims = static_cast<int>(vectors.cols());
  result.timings.encoding_s = timer.ElapsedSeconds();
  LOG(INFO) << "Encoded " << n << " Fisher vectors (" << vectors.cols() << " dims) in "
            << FormatDuration(result.timings.encoding_s);

  // 5-6. k-NN, graph, spanning tree, sequential pairs (timed apart inside).
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return names[kept[a]] < names[kept[b]]; });
  PairSelectionOptions selection;
  selection.knn.num_neighbors = options.num_neighbors;
  selection.knn.exact_search_max_images = options.exact_search_max_images;
  selection.knn.hnsw_ef_search = options.hnsw_ef_search;
  selection.knn.num_threads = options.num_threads;
  selection.extra_edges_per_image = options.extra_edges_per_image;
  selection.sequential_overlap = options.sequential_overlap;
  timer.Restart();
  std::vector<SelectedPair> pairs = SelectImagePairs(vectors, order, selection, &result.stats,
                                                     &result.timings.knn_s);
  result.timings.graph_s = timer.ElapsedSeconds() - result.timings.knn_s;
  for (SelectedPair& p : pairs) {
    p.image1 = kept[p.image1];
    p.image2 = kept[p.image2];
    if (p.image1 > p.image2) std::swap(p.image1, p.image2);
  }
  std::sort(pairs.begin(), pairs.end(), [](const SelectedPair& a, const SelectedPair& b) {
    return std::make_pair(a.image1, a.image2) < std::make_pair(b.image1, b.image2);
  });
  result.pairs = std::move(pairs);
  LOG(INFO) << "Selected " << result.stats.num_pairs << " pairs (" << result.stats.num_knn_pairs
            << " k-NN, " << result.stats.num_tree_only_pairs << " spanning-tree only, "
            << result.stats.num_extra_pairs << " extra edges, " << result.stats.num_sequential_only_pairs
            << " sequential only); k-NN graph components: "
            << result.stats.components_before << ", after: " << result.stats.components_after;
  return result;
}

}  // namespace salientgs
