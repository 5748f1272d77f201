// Stage 9: output cameras (division model -> COLMAP 3.8 model), track
// triangulation and the COLMAP reconstruction (first_order_sfm.md section 10).
// Beyond the reference (section 13 items 9, 10): rays come from the written
// camera model (distortion included), points are refined on the reprojection
// error, observations behind a camera or beyond max_reprojection_error are
// removed one at a time (worst first) and the point re-solved, and images.bin
// lists every keypoint with its point3D id.
#pragma once

#include <string>
#include <vector>

#include "colmap_ext/global_sfm/tracks.h"
#include "colmap_ext/global_sfm/view_graph.h"
#include "colmap_ext/io/camera.h"
#include "colmap_ext/io/reconstruction.h"
#include "colmap_ext/util/enum_names.h"

namespace salientgs {

// The COLMAP model of the written cameras (TriangulationOptions::camera_model).
enum class OutputCameraModel { kAuto, kSimplePinhole, kSimpleRadial, kRadial };
inline const auto& EnumNames(OutputCameraModel) {
  static constexpr EnumName<OutputCameraModel> kNames[] = {{OutputCameraModel::kAuto, "auto"},
                                                           {OutputCameraModel::kSimplePinhole, "SIMPLE_PINHOLE"},
                                                           {OutputCameraModel::kSimpleRadial, "SIMPLE_RADIAL"},
                                                           {OutputCameraModel::kRadial, "RADIAL"}};
  return kNames;
}

struct TriangulationOptions {
  double max_reprojection_error = 4.0;  // pixels
  double min_triangulation_angle = 2.0;  // degrees, largest ray angle of a track
  int num_refinement_iterations = 5;     // Gauss-Newton steps per point
  // auto: SIMPLE_RADIAL, or SIMPLE_PINHOLE when the distortion moves the
  // image corners by less than negligible_distortion px; or that model.
  OutputCameraModel camera_model = OutputCameraModel::kAuto;
  double negligible_distortion = 0.1;

  bool Check() const;
};

// The COLMAP camera that best matches a group's focal and division distortion.
Camera GroupToCamera(const CameraGroup& group, const TriangulationOptions& options);

struct TriangulationSummary {
  size_t num_tracks = 0;
  size_t num_points = 0;
  size_t num_observations = 0;
  size_t num_filtered_observations = 0;
  double mean_reprojection_error = 0;
};

// The model image of a view-graph image: its pose (rotation, center), the given
// camera, every keypoint as a point2D (no 3D points yet).
Image ModelImage(const SfmImage& image, camera_t camera_id);

// Builds the model of the registered images with triangulated tracks.
Reconstruction BuildReconstruction(const TriangulationOptions& options, const ViewGraph& graph, const Tracks& tracks,
                                   TriangulationSummary* summary);

}  // namespace salientgs
