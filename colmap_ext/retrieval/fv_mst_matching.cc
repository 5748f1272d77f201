#include "colmap_ext/retrieval/fv_mst_matching.h"

#include <set>
#include <sstream>
#include <unordered_map>

#include "colmap_ext/controllers/colmap_runner.h"
#include "colmap_ext/io/database.h"
#include "colmap_ext/matching/pair_matching.h"
#include "colmap_ext/matching/sift_matching_options.h"
#include "colmap_ext/retrieval/collection_reader.h"
#include "colmap_ext/retrieval/knn_index.h"
#include "colmap_ext/retrieval/pair_list.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"
#include "colmap_ext/util/timer.h"

namespace salientgs {

std::string FvMstPairListPath(const std::string& database_path, const FvMstMatchingOptions& options) {
  if (!options.pair_list_path.empty()) return options.pair_list_path;
  return JoinPaths(ParentPath(database_path), "fv_mst_pairs.txt");
}

FvMstMatchingSummary RunFvMstMatching(const std::string& database_path, const FvMstMatchingOptions& options,
                                      const std::vector<std::string>& sift_matching_args) {
  if (!options.Check()) THROW_ERROR("Invalid --FvMstMatching options (see the messages above)");
  RequireFile(database_path, "--database_path");
  FvMstMatchingSummary summary;
  const SiftMatchingOptions sift_matching = ReadSiftMatchingOptions(sift_matching_args);
  summary.min_num_inliers = sift_matching.min_num_inliers;
  summary.guided_matching = sift_matching.guided_matching;
  summary.pair_list_path = FvMstPairListPath(database_path, options);
  if (!ExistsDir(ParentPath(summary.pair_list_path))) {
    THROW_ERROR("Cannot write the pair list " << summary.pair_list_path << ": its folder does not exist");
  }

  // 1. Descriptors (the database is closed again before COLMAP opens it).
  Timer timer;
  ImageCollection collection;
  {
    Database database(database_path, /*create=*/false);
    collection = ReadImageCollection(database, options);
  }
  summary.read_s = timer.ElapsedSeconds();
  summary.num_images = static_cast<int>(collection.NumImages());
  summary.num_all_pairs = int64_t(summary.num_images) * (summary.num_images - 1) / 2;
  LOG(INFO) << "Read descriptors of " << summary.num_images << " images in " << FormatDuration(summary.read_s);

  // 2-5. Retrieval and pair selection.
  const RetrievalResult retrieval = RetrieveImagePairs(collection.descriptors, collection.names, options);
  summary.num_images_without_features = static_cast<int>(retrieval.skipped_images.size());
  summary.selection = retrieval.stats;
  summary.retrieval = retrieval.timings;
  summary.num_pairs = static_cast<int64_t>(retrieval.pairs.size());
  KnnSearchOptions knn;
  knn.exact_search_max_images = options.exact_search_max_images;
  summary.index_name = KnnIndexName(retrieval.stats.num_images, knn);

  // 6. Pair list, then COLMAP.
  timer.Restart();
  std::vector<ImageNamePair> names;
  names.reserve(retrieval.pairs.size());
  for (const auto& p : retrieval.pairs) names.emplace_back(collection.names[p.image1], collection.names[p.image2]);
  WritePairList(summary.pair_list_path, names);
  summary.write_s = timer.ElapsedSeconds();
  LOG(INFO) << "Wrote " << names.size() << " pairs to " << summary.pair_list_path;
  if (options.pairs_only) return summary;

  // With raw matches in the database, matches_importer only verifies them (and,
  // with guided matching, re-matches each verified pair under its geometry).
  const bool ours = options.descriptor_matcher == DescriptorMatcher::kSalientgs;
  if (ours) {
    std::vector<std::pair<image_t, image_t>> id_pairs;
    id_pairs.reserve(retrieval.pairs.size());
    for (const auto& p : retrieval.pairs) {
      id_pairs.emplace_back(collection.image_ids[p.image1], collection.image_ids[p.image2]);
    }
    Database database(database_path, /*create=*/false);
    const PairMatchingSummary matching = MatchImagePairs(&database, id_pairs, sift_matching);
    summary.matching_s = matching.read_s + matching.match_s + matching.write_s;
    summary.descriptor_matcher = matching.used_avx2 ? "salientgs (AVX2)" : "salientgs";
    LOG(INFO) << "Matched " << matching.num_pairs_matched << " pairs (" << matching.num_matches << " matches, "
              << matching.num_pairs_skipped << " pairs already matched) in " << FormatDuration(summary.matching_s);
  } else {
    summary.descriptor_matcher = "colmap";
  }
  timer.Restart();
  std::vector<std::string> args = {"--database_path", database_path, "--match_list_path",
                                   summary.pair_list_path, "--match_type", "pairs"};
  args.insert(args.end(), sift_matching_args.begin(), sift_matching_args.end());
  RunColmapCommand("matches_importer", args);
  (ours ? summary.verification_s : summary.matching_s) = timer.ElapsedSeconds();
  summary.matched = true;

  // 7. Verified pairs among the selected ones.
  std::unordered_map<image_pair_t, int> inliers;
  {
    Database database(database_path, /*create=*/false);
    for (const auto& [pair_id, count] : database.ReadTwoViewGeometryNumInliers()) inliers[pair_id] = count;
  }
  for (const auto& p : retrieval.pairs) {
    const image_pair_t id =
        Database::ImagePairToPairId(collection.image_ids[p.image1], collection.image_ids[p.image2]);
    const auto it = inliers.find(id);
    if (it != inliers.end() && it->second >= summary.min_num_inliers) ++summary.num_verified_pairs;
  }
  return summary;
}

std::string FormatFvMstSummary(const FvMstMatchingSummary& s) {
  std::ostringstream out;
  const double share = s.num_all_pairs > 0 ? 100.0 * s.num_pairs / s.num_all_pairs : 0.0;
  out << "fv_mst_matcher summary\n"
      << "  images:               " << s.num_images << " (" << s.num_images_without_features
      << " without features, skipped)\n"
      << "  pairs selected:       " << s.num_pairs << " of " << s.num_all_pairs << " (" << share << " %)\n"
      << "    k-NN pairs:         " << s.selection.num_knn_pairs << " (" << s.index_name << ")\n"
      << "    spanning-tree only: " << s.selection.num_tree_only_pairs << " (tree edges "
      << s.selection.num_tree_edges << ")\n"
      << "    extra edges:        " << s.selection.num_extra_pairs << "\n"
      << "    sequential only:    " << s.selection.num_sequential_only_pairs << "\n"
      << "  components:           " << s.selection.components_before << " in the k-NN graph, "
      << s.selection.components_after << " after the spanning tree\n"
      << "  time read:            " << FormatDuration(s.read_s) << "\n"
      << "  time sampling:        " << FormatDuration(s.retrieval.sampling_s) << "\n"
      << "  time PCA:             " << FormatDuration(s.retrieval.pca_s) << "\n"
      << "  time GMM:             " << FormatDuration(s.retrieval.gmm_s) << "\n"
      << "  time Fisher vectors:  " << FormatDuration(s.retrieval.encoding_s) << "\n"
      << "  time k-NN:            " << FormatDuration(s.retrieval.knn_s) << "\n"
      << "  time graph + MST:     " << FormatDuration(s.retrieval.graph_s) << "\n"
      << "  time retrieval total: " << FormatDuration(s.retrieval.Total()) << " ("
      << s.retrieval.Total() << " s)\n"
      << "  time pair list:       " << FormatDuration(s.write_s) << "\n";
  if (s.matched) {
    if (s.descriptor_matcher == "colmap") {
      out << "  time COLMAP matching: " << FormatDuration(s.matching_s) << " (and verification)\n";
    } else {
      out << "  time matching:        " << FormatDuration(s.matching_s) << " (" << s.descriptor_matcher << ")\n"
          << "  time COLMAP verification: " << FormatDuration(s.verification_s) << "\n";
    }
    out << "  guided matching:      " << (s.guided_matching ? "on" : "off") << " (COLMAP's verification)\n"
        << "  verified pairs:       " << s.num_verified_pairs << " of " << s.num_pairs << " with >= "
        << s.min_num_inliers << " inliers\n";
  } else {
    out << "  matching:             skipped (pairs_only); pair list at " << s.pair_list_path << "\n";
  }
  return out.str();
}

}  // namespace salientgs
