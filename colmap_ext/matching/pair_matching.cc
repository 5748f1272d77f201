#include "colmap_ext/matching/pair_matching.h"

#include <list>
#include <memory>
#include <unordered_map>

#include <omp.h>

#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/timer.h"

namespace salientgs {
namespace {

// Pairs matched between database writes: enough to keep both cores busy,
// few enough that a batch's matches are small.
constexpr size_t kPairsPerBatch = 64;
// Prepared descriptors kept in memory (least recently used evicted):
// 8192 SIFT features are 2 MiB as int16, so this holds ~500 such images.
constexpr size_t kDescriptorCacheBytes = size_t(1) << 30;

class DescriptorCache {
 public:
  explicit DescriptorCache(const Database& database) : database_(database) {}

  std::shared_ptr<const MatchingDescriptors> Get(image_t image_id) {
    const auto it = entries_.find(image_id);
    if (it != entries_.end()) {
      recency_.splice(recency_.begin(), recency_, it->second.position);
      return it->second.descriptors;
    }
    if (!database_.ExistsImage(image_id)) THROW_ERROR("Image id " << image_id << " is not in " << database_.Path());
    auto descriptors = std::make_shared<const MatchingDescriptors>(
        database_.ExistsDescriptors(image_id) ? MatchingDescriptors(database_.ReadDescriptors(image_id))
                                              : MatchingDescriptors());
    bytes_ += descriptors->NumBytes();
    recency_.push_front(image_id);
    entries_[image_id] = {descriptors, recency_.begin()};
    while (bytes_ > kDescriptorCacheBytes && recency_.size() > 1) {
      const image_t oldest = recency_.back();
      bytes_ -= entries_[oldest].descriptors->NumBytes();
      entries_.erase(oldest);
      recency_.pop_back();
    }
    return descriptors;
  }

 private:
  struct Entry {
    std::shared_ptr<const MatchingDescriptors> descriptors;
    std::list<image_t>::iterator position;
  };
  const Database& database_;
  std::unordered_map<image_t, Entry> entries_;
  std::list<image_t> recency_;  // most recent first
  size_t bytes_ = 0;
};

}  // namespace

PairMatchingSummary MatchImagePairs(Database* database, const std::vector<std::pair<image_t, image_t>>& pairs,
                                    const SiftMatchingOptions& options, MatchingKernel kernel) {
  THROW_CHECK_MSG(options.Check(), "invalid --SiftMatching options");
  PairMatchingSummary summary;
  summary.used_avx2 = kernel == MatchingKernel::kAuto && MatchingKernelUsesAvx2();
  const int num_threads = options.num_threads > 0 ? options.num_threads : omp_get_max_threads();

  std::vector<std::pair<image_t, image_t>> todo;
  for (const auto& [id1, id2] : pairs) {
    if (id1 == id2) THROW_ERROR("Cannot match image " << id1 << " with itself");
    if (database->ExistsMatches(id1, id2)) {
      ++summary.num_pairs_skipped;
    } else {
      todo.emplace_back(id1, id2);
    }
  }

  DescriptorCache cache(*database);
  for (size_t begin = 0; begin < todo.size(); begin += kPairsPerBatch) {
    const size_t end = std::min(todo.size(), begin + kPairsPerBatch);
    Timer timer;
    std::vector<std::shared_ptr<const MatchingDescriptors>> first(end - begin), second(end - begin);
    for (size_t p = begin; p < end; ++p) {
      first[p - begin] = cache.Get(todo[p].first);
      second[p - begin] = cache.Get(todo[p].second);
    }
    summary.read_s += timer.ElapsedSeconds();

    timer.Restart();
    std::vector<FeatureMatches> matches(end - begin);
    const int batch_size = static_cast<int>(end - begin);
#pragma omp parallel for schedule(dynamic, 1) num_threads(num_threads)
    for (int p = 0; p < batch_size; ++p) matches[p] = MatchSiftDescriptors(*first[p], *second[p], options, kernel);
    summary.match_s += timer.ElapsedSeconds();

    timer.Restart();
    DatabaseTransaction transaction(database);
    for (size_t p = begin; p < end; ++p) {
      database->WriteMatches(todo[p].first, todo[p].second, matches[p - begin]);
      summary.num_matches += matches[p - begin].size();
    }
    transaction.Commit();
    summary.write_s += timer.ElapsedSeconds();
    summary.num_pairs_matched += batch_size;
  }
  return summary;
}

}  // namespace salientgs
