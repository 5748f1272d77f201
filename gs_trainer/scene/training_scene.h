// The training data of gs_train: undistorted (pinhole) views with their images
// as float RGB, the train/test split, the sparse points and the scene extent.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "colmap_ext/io/reconstruction.h"
#include "colmap_ext/util/bitmap.h"
#include "gs_trainer/render/backend.h"
#include "gs_trainer/scene/pinhole_intrinsics.h"

namespace salientgs {

struct TrainingView {
  image_t image_id = 0;
  camera_t camera_id = 0;  // its COLMAP camera (views of one camera share refined intrinsics)
  std::string name;
  RenderCamera camera;
  std::vector<float> rgb;  // [H*W*3] in [0,1], alpha composited on the background
  // Its keypoints with a triangulated point (pixels at the training resolution;
  // point = index into TrainingScene::points).
  std::vector<ReprojectionObservation> observations;
};

struct TrainingScene {
  std::vector<TrainingView> train;  // sorted by name
  std::vector<TrainingView> test;   // every test_every-th image by name (eval only)
  std::vector<Eigen::Vector3d> points;  // points3D (finite ones)
  std::vector<point3D_t> point_ids;     // their ids in the input model
  std::vector<Eigen::Vector3f> colors;  // their colours in [0,1]
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // mean training camera centre
  double extent = 1.0;  // 1.1 x max distance of a training camera centre from `center`
};

struct SceneLoadOptions {
  int downscale = 1;
  bool eval = false;
  int test_every = 8;
  std::array<float, 3> background = {0, 0, 0};
};

// `camera` with its pose replaced by `cam_from_world` (float 3x4).
RenderCamera WithPose(RenderCamera camera, const Rigid3d& cam_from_world);
// `camera` with its intrinsics replaced (pixels of the render camera).
RenderCamera WithIntrinsics(RenderCamera camera, const PinholeIntrinsics& intrinsics);
PinholeIntrinsics IntrinsicsOf(const RenderCamera& camera);
// The pose of a render camera (inverse of WithPose up to float rounding).
Rigid3d PoseOf(const RenderCamera& camera);
// The render camera of a COLMAP camera + pose at a downscale factor. Throws
// for non-pinhole models, telling the user to undistort first.
RenderCamera MakeRenderCamera(const Camera& camera, const Rigid3d& cam_from_world, int downscale);
// One view from an already-loaded image (checked against the camera size).
TrainingView MakeTrainingView(const Camera& camera, const Image& image, const Bitmap& bitmap,
                              const SceneLoadOptions& options);
// Sorts `views` by name, splits them, copies the points, computes the extent.
TrainingScene AssembleTrainingScene(const Reconstruction& reconstruction, std::vector<TrainingView> views,
                                    const SceneLoadOptions& options);
// What a checkpoint must have been written for: the views (names, split, sizes,
// input intrinsics and poses) and the point count, as one printable hash.
std::string SceneFingerprint(const TrainingScene& scene);

// Reads every registered image of `reconstruction` from `image_path`.
TrainingScene LoadTrainingScene(const Reconstruction& reconstruction, const std::string& image_path,
                                const SceneLoadOptions& options);

}  // namespace salientgs
