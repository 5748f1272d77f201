// The descriptor-matching options of COLMAP 3.8's SiftMatching section that
// our matcher honours, read from the --SiftMatching.* arguments a command
// forwards to COLMAP (so one flag means the same thing on either matcher).
#pragma once

#include <string>
#include <vector>

namespace salientgs {

struct SiftMatchingOptions {
  // Ratio test on the angular distances: best < max_ratio * second best.
  double max_ratio = 0.8;
  // Largest angular distance (radians between unit descriptors) of a match.
  double max_distance = 0.7;
  // Keep a match only when it is also the best in the other direction.
  bool cross_check = true;
  // COLMAP's verification re-matches each verified pair under its geometry
  // (also when the raw matches are ours); our matcher only reports it.
  bool guided_matching = false;
  // Verified pairs need this many inliers (COLMAP's verification).
  int min_num_inliers = 15;
  // -1 = all cores.
  int num_threads = -1;

  bool Check() const;
};

// The options above from ["--SiftMatching.key", "value", ...] (COLMAP's
// defaults for keys not given); other SiftMatching keys are COLMAP's business
// and ignored here. Throws salientgs::Error naming the option on a bad value.
SiftMatchingOptions ReadSiftMatchingOptions(const std::vector<std::string>& sift_matching_args);

}  // namespace salientgs
