// Matches the SIFT descriptors of listed image pairs straight from a COLMAP
// database into its `matches` table (raw matches, COLMAP's blob layout), so
// that `colmap matches_importer --match_type pairs` on the same pair list only
// runs its geometric verification: COLMAP verifies, and skips its matcher,
// for every pair whose raw matches already exist.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "colmap_ext/io/database.h"
#include "colmap_ext/matching/sift_matcher.h"

namespace salientgs {

struct PairMatchingSummary {
  int64_t num_pairs_matched = 0;
  int64_t num_pairs_skipped = 0;  // raw matches already in the database (kept)
  size_t num_matches = 0;
  bool used_avx2 = false;
  double read_s = 0;   // descriptors
  double match_s = 0;  // wall time of the matching itself
  double write_s = 0;
};

// Pairs are (first, second) image ids: descriptors of `first` are matched
// against those of `second`, as COLMAP's matcher orders a pair of its list.
// Images without descriptors give empty match rows (as in COLMAP). Throws
// salientgs::Error on an unknown image id or a database error; matches are
// committed in batches, so an error keeps the batches written before it.
PairMatchingSummary MatchImagePairs(Database* database, const std::vector<std::pair<image_t, image_t>>& pairs,
                                    const SiftMatchingOptions& options,
                                    MatchingKernel kernel = MatchingKernel::kAuto);

}  // namespace salientgs
