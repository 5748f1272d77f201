#include "colmap_ext/retrieval/knn_index.h"

#include <faiss/IndexFlat.h>
#include <faiss/IndexHNSW.h>
#include <faiss/impl/FaissException.h>

#include <algorithm>
#include <memory>

#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/omp_threads.h"
#include "colmap_ext/util/progress.h"

namespace salientgs {
namespace {

bool UseExact(int num_rows, const KnnSearchOptions& options) {
  return num_rows <= options.exact_search_max_images;
}

}  // namespace

std::string KnnIndexName(int num_rows, const KnnSearchOptions& options) {
  return UseExact(num_rows, options) ? "IndexFlatIP" : "IndexHNSWFlat";
}

KnnSearchResult FindNearestNeighbors(const FisherVectors& vectors, const KnnSearchOptions& options) {
  THROW_CHECK_GE(options.num_neighbors, 1);
  const int n = static_cast<int>(vectors.rows());
  const int dims = static_cast<int>(vectors.cols());
  KnnSearchResult result;
  result.exact = UseExact(n, options);
  result.neighbors.resize(n);
  if (n <= 1) return result;
  const int k = std::min(options.num_neighbors, n - 1);
  // One more than k: each row normally finds itself first.
  const int query_k = k + 1;

  std::unique_ptr<faiss::Index> index;
  ScopedOmpThreads threads(options.num_threads);
  try {
    if (result.exact) {
      index = std::make_unique<faiss::IndexFlatIP>(dims);
      index->add(n, vectors.data());
    } else {
      auto hnsw = std::make_unique<faiss::IndexHNSWFlat>(dims, options.hnsw_m, faiss::METRIC_INNER_PRODUCT);
      hnsw->hnsw.efConstruction = options.hnsw_ef_construction;
      hnsw->hnsw.efSearch = std::max(options.hnsw_ef_search, query_k);
      {
        ScopedOmpThreads single(1);
        // Added in chunks only to show progress; insertion order is unchanged.
        ProgressBar progress("HNSW index", n, "images");
        const int chunk = 256;
        for (int start = 0; start < n; start += chunk) {
          const int count = std::min(chunk, n - start);
          hnsw->add(count, vectors.data() + int64_t(start) * dims);
          progress.Update(start + count);
        }
        progress.Finish();
      }
      index = std::move(hnsw);
    }
    std::vector<float> distances(int64_t(n) * query_k);
    std::vector<faiss::Index::idx_t> labels(int64_t(n) * query_k);
    index->search(n, vectors.data(), query_k, distances.data(), labels.data());

    for (int i = 0; i < n; ++i) {
      std::vector<Neighbor>& list = result.neighbors[i];
      for (int j = 0; j < query_k; ++j) {
        const faiss::Index::idx_t label = labels[int64_t(i) * query_k + j];
        if (label < 0 || label == i) continue;
        list.push_back({static_cast<int>(label), distances[int64_t(i) * query_k + j]});
      }
      std::sort(list.begin(), list.end(), [](const Neighbor& a, const Neighbor& b) {
        return a.similarity != b.similarity ? a.similarity > b.similarity : a.index < b.index;
      });
      if (static_cast<int>(list.size()) > k) list.resize(k);
    }
  } catch (const faiss::FaissException& e) {
    THROW_ERROR("FAISS " << KnnIndexName(n, options) << " search failed: " << e.what());
  }
  return result;
}

}  // namespace salientgs
