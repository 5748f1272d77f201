// A database-level synthetic scene: COLMAP 3.8 databases with known ground
// truth, for the mapper's tests and benchmarks (no images, no SIFT).
//
// This is the C++ port of /work/shared/design/synth_colmap_db.py (the recipe
// behind "scene A/B" of first_order_sfm.md §12.3). With the default options and
// the same seed semantics it builds the same kind of scene: a wavy ring of
// cameras (radius 5) looking at points uniform in a cube (half-size 1.5), one
// SIMPLE_RADIAL camera 1000x750, f = 900, Brown k1 = -0.05, 0.5 px noise, each
// in-view observation kept with p = 0.15, every pair with >= 30 common points
// stored as verified two-view geometry with the true pinhole F, the database
// focal 1.2 * max(w, h) without prior. The random streams differ (std::mt19937_64,
// per-image / per-pair sub-streams so that the result does not depend on the
// number of threads), so the numbers are statistically, not bitwise, the same.
// Differences from the python, on purpose:
//  - config follows COLMAP's rule by default: CALIBRATED when the focal is a
//    prior (then E is the true essential matrix), else UNCALIBRATED with E = 0
//    (the python writes config 3 with E = I); H is written as zeros;
//  - besides the python's epipolar-consistent wrong matches there are plain
//    random wrong matches, and every injected outlier is flagged in memory;
//  - optional k-nearest-camera pair selection (for N = 1000 without 500k pairs),
//    optional SIFT-like descriptors (one random RootSIFT-like vector per 3D
//    point plus noise) and raw `matches` rows;
//  - the ground truth is a COLMAP model (true cameras, poses, every observation
//    as a track) instead of a .npz.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "colmap_ext/io/camera.h"
#include "colmap_ext/io/features.h"
#include "colmap_ext/io/reconstruction.h"
#include "colmap_ext/util/enum_names.h"

namespace salientgs {

// Which config the verified pairs get.
enum class SyntheticPairConfig {
  kAuto,          // COLMAP's rule: CALIBRATED iff both cameras have a prior focal
  kCalibrated,    // always 2 (E filled)
  kUncalibrated,  // always 3 (E zero)
};
inline const auto& EnumNames(SyntheticPairConfig) {
  static constexpr EnumName<SyntheticPairConfig> kNames[] = {{SyntheticPairConfig::kAuto, "AUTO"},
                                                             {SyntheticPairConfig::kCalibrated, "CALIBRATED"},
                                                             {SyntheticPairConfig::kUncalibrated, "UNCALIBRATED"}};
  return kNames;
}

struct SyntheticDatabaseOptions {
  int num_images = 80;
  int num_points = 6000;
  // Probability that an in-view observation is kept (python KEEP).
  double keep_probability = 0.15;
  // Standard deviation of the Gaussian keypoint noise in pixels (python NOISE).
  double pixel_noise = 0.5;

  int width = 1000;
  int height = 750;
  double focal_length = 900.0;  // true focal of camera 1
  double k1 = -0.05;            // true SIMPLE_RADIAL k of camera 1 (python K1)
  // Two cameras (python MULTI=1): odd images use camera 2, names a/ and b/.
  bool multi_camera = false;
  double second_focal_length = 700.0;
  double second_k1 = -0.08;

  // Write the true focal as a trusted prior (prior_focal_length = 1); otherwise
  // the database holds COLMAP's guess 1.2 * max(w, h) with prior 0.
  bool prior_focal_length = false;
  SyntheticPairConfig pair_config = SyntheticPairConfig::kAuto;

  // Fraction of inlier matches whose second keypoint is re-pointed to another
  // keypoint within `epipolar_outlier_max_distance` px of the true epipolar
  // line (python OUTLIERS): wrong but consistent with F.
  double epipolar_outlier_fraction = 0.0;
  double epipolar_outlier_max_distance = 4.0;
  // Fraction of inlier matches re-pointed to a uniformly random keypoint.
  double random_outlier_fraction = 0.0;

  // Pairs with fewer common points are not stored (python: 30).
  int min_num_matches = 30;
  // 0 = every pair with enough common points (as the python); k > 0 = only
  // pairs where one image is among the other's k nearest camera centres.
  int max_num_neighbors = 0;

  // Scene shape (python constants).
  double ring_radius = 5.0;
  double ring_height_amplitude = 1.5;  // z = amplitude * sin(3 * angle) + noise
  double ring_height_noise = 0.2;
  double target_noise = 0.3;  // look-at target ~ N(0, target_noise^2 I)
  double point_box_half_size = 1.5;

  // Also write descriptors (128 uint8 per keypoint) / raw `matches` rows.
  bool write_descriptors = false;
  bool write_raw_matches = false;
  // Fill the two-view geometries' qvec/tvec with the true relative pose
  // (COLMAP does this only with --SiftMatching.compute_relative_pose 1).
  bool write_relative_pose = false;

  int seed = 0;

  bool Check() const;
};

struct SyntheticVerifiedPair {
  image_t image_id1 = 0;  // image_id1 < image_id2
  image_t image_id2 = 0;
  TwoViewGeometry geometry;
  // Per inlier match: 1 when it is an injected wrong match.
  std::vector<char> is_outlier;
};

struct SyntheticDatabase {
  // What the database holds: cameras as COLMAP would have created them
  // (guessed or prior focal, k = 0), images (name, camera), keypoints.
  std::vector<Camera> cameras;
  std::vector<Image> images;                   // image_id = index + 1
  std::vector<FeatureKeypoints> keypoints;     // per image, same order
  std::vector<FeatureDescriptors> descriptors; // empty unless write_descriptors
  std::vector<SyntheticVerifiedPair> pairs;    // sorted by (image_id1, image_id2)
  bool write_raw_matches = false;

  // The truth: true cameras (focal, k1), poses, and every point seen by >= 2
  // images with its full track (keypoint indices as in the database).
  Reconstruction ground_truth;

  size_t NumMatches() const;
  size_t NumOutliers() const;
  double MeanKeypointsPerImage() const;
};

// Builds the scene in memory. Throws salientgs::Error when the options are invalid.
SyntheticDatabase SynthesizeDatabase(const SyntheticDatabaseOptions& options);

// Writes a COLMAP 3.8 database at `database_path` (replaced atomically if it exists).
void WriteSyntheticDatabase(const SyntheticDatabase& scene, const std::string& database_path);

// Convenience: synthesize, write the database and the ground-truth model
// (binary) into `gt_model_dir` (empty = no model). Returns the scene.
SyntheticDatabase SynthesizeDatabaseFiles(const SyntheticDatabaseOptions& options,
                                          const std::string& database_path,
                                          const std::string& gt_model_dir);

}  // namespace salientgs
