// The first-order global mapper (paper section 3.2, FastMap-style): database ->
// intrinsics -> rotations -> tracks -> translations -> epipolar adjustment ->
// triangulation -> bundle adjustment -> COLMAP reconstruction. Each stage is timed and logged.
#pragma once

#include <string>
#include <vector>

#include "colmap_ext/global_sfm/bundle_adjustment.h"
#include "colmap_ext/global_sfm/epipolar_adjustment.h"
#include "colmap_ext/global_sfm/intrinsics.h"
#include "colmap_ext/global_sfm/relative_pose.h"
#include "colmap_ext/global_sfm/relative_translation.h"
#include "colmap_ext/global_sfm/rotation_averaging.h"
#include "colmap_ext/global_sfm/tracks.h"
#include "colmap_ext/global_sfm/translation_averaging.h"
#include "colmap_ext/global_sfm/triangulation.h"
#include "colmap_ext/global_sfm/view_graph_io.h"
#include "colmap_ext/io/reconstruction.h"

namespace salientgs {

struct FirstOrderMapperOptions {
  ViewGraphReadOptions read;
  IntrinsicsOptions intrinsics;
  RelativePoseOptions relative_pose;
  RotationAveragingOptions rotation_averaging;
  TrackOptions tracks;
  RelativeTranslationOptions relative_translation;
  TranslationAveragingOptions translation_averaging;
  EpipolarAdjustmentOptions epipolar_adjustment;
  TriangulationOptions triangulation;
  BundleAdjustmentOptions bundle_adjustment;
  bool skip_epipolar_adjustment = false;
  bool skip_bundle_adjustment = false;
  // Fewer registered images than this is a failure (nothing is written).
  int min_num_registered_images = 2;
  int num_threads = -1;  // -1 = all cores (OpenMP default)
  // Where the per-pair reductions of relative translations and epipolar
  // adjustment run: "auto" (CUDA when built with it and a GPU is present),
  // "cpu" or "cuda"; overrides the stages' own device fields. The environment
  // variable SALIENTGS_SFM_DEVICE (same values) overrides this, for benchmarks.
  std::string device = "auto";

  bool Check() const;
};

struct FirstOrderMapperSummary {
  std::vector<std::pair<std::string, double>> stage_seconds;
  int num_images = 0;
  int num_registered_images = 0;
  int num_pairs = 0;
  size_t num_tracks = 0;
  size_t num_points = 0;
  double mean_reprojection_error = 0;
  double total_seconds = 0;
};

// Throws salientgs::Error when the input is unusable or nothing can be reconstructed.
Reconstruction RunFirstOrderMapping(const std::string& database_path, const FirstOrderMapperOptions& options,
                                    FirstOrderMapperSummary* summary = nullptr);

}  // namespace salientgs
