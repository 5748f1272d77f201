// The body of `colmap fv_mst_matcher`: read SIFT from the database, select
// pairs by Fisher-vector retrieval + maximum spanning tree, write the pair
// list, match those pairs (our matcher, colmap_ext/matching, or COLMAP's), let
// COLMAP's `matches_importer --match_type pairs` verify them, then count the
// verified ones.
#pragma once

#include <string>
#include <vector>

#include "colmap_ext/retrieval/fv_mst_options.h"
#include "colmap_ext/retrieval/fv_retrieval.h"

namespace salientgs {

struct FvMstMatchingSummary {
  int num_images = 0;
  int num_images_without_features = 0;
  int64_t num_pairs = 0;       // selected
  int64_t num_all_pairs = 0;   // N (N - 1) / 2 over all images
  PairSelectionStats selection;
  RetrievalTimings retrieval;
  std::string index_name;
  double read_s = 0;       // descriptors from the database
  double write_s = 0;      // pair list
  // Descriptor matching: ours, or COLMAP's matches_importer (then its verification
  // too, verification_s = 0); 0 with pairs_only.
  double matching_s = 0;
  double verification_s = 0;  // COLMAP matches_importer on our raw matches
  std::string descriptor_matcher;  // who matched: "salientgs" (+ " (AVX2)") or "colmap"
  bool guided_matching = false;    // COLMAP's verification re-matched the verified pairs
  bool matched = false;
  int min_num_inliers = 15;
  int64_t num_verified_pairs = 0;  // selected pairs with >= min_num_inliers inliers
  std::string pair_list_path;
};

// The pair list path used for `database_path` (the option, else
// "<database folder>/fv_mst_pairs.txt").
std::string FvMstPairListPath(const std::string& database_path, const FvMstMatchingOptions& options);

// `sift_matching_args`: ["--SiftMatching.key", "value", ...] forwarded to COLMAP
// (guided_matching acts in COLMAP's verification, whoever matched).
// Throws salientgs::Error on bad input or a COLMAP failure. The database gains
// rows only: raw matches (ours, in batched transactions, or COLMAP's) and
// COLMAP's verified geometries.
FvMstMatchingSummary RunFvMstMatching(const std::string& database_path, const FvMstMatchingOptions& options,
                                      const std::vector<std::string>& sift_matching_args);

// Multi-line human-readable summary (times per step, counts).
std::string FormatFvMstSummary(const FvMstMatchingSummary& summary);

}  // namespace salientgs
