#include "colmap_ext/matching/sift_matching_options.h"

#include "colmap_ext/controllers/option_manager.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

bool SiftMatchingOptions::Check() const {
  CHECK_OPTION_GT(max_ratio, 0.0);
  CHECK_OPTION_GT(max_distance, 0.0);
  CHECK_OPTION_GE(min_num_inliers, 0);
  return true;
}

SiftMatchingOptions ReadSiftMatchingOptions(const std::vector<std::string>& sift_matching_args) {
  SiftMatchingOptions o;
  // The product's option parser, with the keys we read registered and the rest
  // of the section passed through untouched.
  OptionManager om("SiftMatching");
  om.AddDefaultOption("SiftMatching.max_ratio", &o.max_ratio, "ratio test");
  om.AddDefaultOption("SiftMatching.max_distance", &o.max_distance, "largest descriptor distance");
  om.AddDefaultOption("SiftMatching.cross_check", &o.cross_check, "mutual best matches only");
  om.AddDefaultOption("SiftMatching.guided_matching", &o.guided_matching, "COLMAP's guided matching");
  om.AddDefaultOption("SiftMatching.min_num_inliers", &o.min_num_inliers, "inliers of a verified pair");
  om.AddDefaultOption("SiftMatching.num_threads", &o.num_threads, "threads");
  om.AddPassThroughSection("SiftMatching", "COLMAP's other matching options");
  if (!om.Parse(sift_matching_args)) THROW_ERROR("Invalid --SiftMatching options (see the message above)");
  if (!o.Check()) THROW_ERROR("Invalid --SiftMatching options (see the messages above)");
  return o;
}

}  // namespace salientgs
