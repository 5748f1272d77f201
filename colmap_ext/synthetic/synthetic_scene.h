// An image-level synthetic scene: textured geometry (a ground plane, boxes,
// a cylinder) rendered by ray casting from PINHOLE cameras on a ring around
// the objects or on a grid over a field of them, with the
// ground truth as a COLMAP model: the camera, every pose (cam_from_world) and a
// sample of surface points with their colours and visibility tracks.
//
// Used by the integration test (COLMAP must register every view), by the
// Gaussian trainer's tests (tiny in-memory scenes, e.g. 64x48) and by the demo
// (`colmap synthesize_scene --output_path DIR`).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "colmap_ext/io/reconstruction.h"
#include "colmap_ext/synthetic/ray_renderer.h"
#include "colmap_ext/synthetic/scene_geometry.h"
#include "colmap_ext/util/enum_names.h"

namespace salientgs {

// Where the cameras are. kRing: an object-centric orbit. kGrid: a survey over a field of objects
// that grows with the number of views, each view overlapping only its neighbourhood (the scaling
// benchmark: a scene where retrieval must find the few pairs that overlap).
enum class SyntheticCameraPath { kRing, kGrid };
inline const auto& EnumNames(SyntheticCameraPath) {
  static constexpr EnumName<SyntheticCameraPath> kNames[] = {{SyntheticCameraPath::kRing, "ring"},
                                                             {SyntheticCameraPath::kGrid, "grid"}};
  return kNames;
}

// The image files' format; its name is also their extension.
enum class SyntheticImageFormat { kPng, kJpg };
inline const auto& EnumNames(SyntheticImageFormat) {
  static constexpr EnumName<SyntheticImageFormat> kNames[] = {{SyntheticImageFormat::kPng, "png"},
                                                              {SyntheticImageFormat::kJpg, "jpg"}};
  return kNames;
}

struct SyntheticSceneOptions {
  int num_views = 12;
  int width = 640;
  int height = 480;
  // fx = fy = (width / 2) / tan(fov / 2); principal point at the image centre.
  double horizontal_fov_degrees = 60.0;

  // Cameras on an arc of `arc_degrees` (360 = full ring) around the scene
  // centre, at `ring_radius` and `camera_height` (+- height_variation, a
  // smooth wave along the ring), all looking at (0, 0, look_at_height) plus a
  // random offset of up to `look_at_jitter`.
  double arc_degrees = 360.0;
  // Close enough that the objects fill much of the view (with 5.0 the flat
  // ground dominated and COLMAP labelled 59 of 63 pairs PLANAR_OR_PANORAMIC;
  // with 3.6: 29 of 63), high enough (~42 degrees elevation) that the ground
  // is not seen at a grazing angle (SIFT fails when strong foreshortening
  // changes direction between views).
  double ring_radius = 3.6;
  double camera_height = 3.3;
  double height_variation = 0.4;
  double look_at_height = 0.5;
  double look_at_jitter = 0.15;

  SyntheticCameraPath camera_path = SyntheticCameraPath::kRing;
  // Grid path: ceil(sqrt(num_views)) columns, `grid_spacing` apart, visited row by row in a
  // serpentine order (consecutive views are neighbours), at camera_height (+- height_variation,
  // a smooth wave over the field). Every camera faces +y, pitched `grid_pitch_degrees` below the
  // horizon, its heading and pitch jittered by up to `grid_angle_jitter_degrees`. Boxes and
  // cylinders (3:1) stand on the field at `grid_object_density` per square unit, over the grid
  // plus `grid_margin` on every side, which the ground covers too; num_boxes, num_cylinders,
  // object_area_radius and ground_half_extent are the ring path's.
  double grid_spacing = 0.8;
  double grid_pitch_degrees = 45.0;
  double grid_angle_jitter_degrees = 8.0;
  double grid_object_density = 0.3;
  double grid_margin = 4.0;

  // Geometry: a square ground plane, boxes and cylinders on it, placed
  // randomly (without overlaps) within `object_area_radius` of the centre.
  double ground_half_extent = 4.5;
  int num_boxes = 5;
  int num_cylinders = 2;
  double object_area_radius = 2.2;

  // Surface points drawn for the ground truth; those seen by >= 2 views are kept.
  int num_points = 5000;

  RenderOptions render;
  // Image files: png or jpg.
  SyntheticImageFormat image_format = SyntheticImageFormat::kPng;
  int jpeg_quality = 95;

  int seed = 0;

  bool Check() const;
};

struct SyntheticView {
  std::string name;  // e.g. "view_000.png"
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // row-major, width * height * 3
};

struct SyntheticScene {
  SceneGeometry geometry;
  std::vector<SyntheticView> views;  // view i is image_id i + 1 in ground_truth
  // One PINHOLE camera (id 1), every view registered, points with tracks;
  // the images' points2D are the exact projections of the visible points.
  Reconstruction ground_truth;
};

// The geometry and camera poses only (no rendering): cheap, for tests.
SyntheticScene SynthesizeSceneLayout(const SyntheticSceneOptions& options);
// Layout plus rendered views. Throws salientgs::Error on invalid options.
SyntheticScene SynthesizeScene(const SyntheticSceneOptions& options);

// Writes output_dir/images/<view names> and output_dir/gt/{cameras,images,points3D}.txt,
// each folder atomically (an earlier one is replaced only after success).
void WriteSyntheticScene(const SyntheticScene& scene, const std::string& output_dir,
                         const SyntheticSceneOptions& options);

// One image file by extension (.png / .jpg / .jpeg); throws on failure.
void WriteRgbImage(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb,
                   int jpeg_quality = 95);

}  // namespace salientgs
