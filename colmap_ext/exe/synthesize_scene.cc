// `colmap synthesize_scene`: synthetic scenes with known ground truth.
//   --scene_type image (default): renders DIR/images/view_*.png|jpg and writes
//     the ground truth DIR/gt/{cameras,images,points3D}.txt (--SyntheticScene.*).
//   --scene_type database: writes a COLMAP 3.8 database DIR/database.db with
//     keypoints and verified pairs, and the ground truth DIR/gt/*.bin
//     (--SyntheticDatabase.*), for mapper tests and benchmarks.
// The options used are saved as DIR/project.ini.
#include <iostream>

#include "colmap_ext/controllers/option_manager.h"
#include "colmap_ext/exe/commands.h"
#include "colmap_ext/synthetic/synthetic_database.h"
#include "colmap_ext/synthetic/synthetic_scene.h"
#include "colmap_ext/util/enum_names.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"
#include "colmap_ext/util/timer.h"

namespace salientgs {
namespace {

// What the command writes (--scene_type).
enum class SyntheticSceneType { kImage, kDatabase };
inline const auto& EnumNames(SyntheticSceneType) {
  static constexpr EnumName<SyntheticSceneType> kNames[] = {{SyntheticSceneType::kImage, "image"},
                                                            {SyntheticSceneType::kDatabase, "database"}};
  return kNames;
}

void AddSceneOptions(OptionManager* m, SyntheticSceneOptions* o) {
  const std::string s = "SyntheticScene.";
  m->AddEnumOption(s + "camera_path", &o->camera_path,
                   "ring: an orbit around the objects; grid: a survey over a field that grows with num_views");
  m->AddDefaultOption(s + "num_views", &o->num_views, "number of rendered views");
  m->AddDefaultOption(s + "width", &o->width, "image width in pixels");
  m->AddDefaultOption(s + "height", &o->height, "image height in pixels");
  m->AddDefaultOption(s + "horizontal_fov_degrees", &o->horizontal_fov_degrees, "horizontal field of view");
  m->AddDefaultOption(s + "arc_degrees", &o->arc_degrees, "arc spanned by the cameras (360 = full ring)");
  m->AddDefaultOption(s + "ring_radius", &o->ring_radius, "distance of the cameras from the scene axis");
  m->AddDefaultOption(s + "camera_height", &o->camera_height, "camera height above the ground");
  m->AddDefaultOption(s + "height_variation", &o->height_variation, "amplitude of the height wave along the ring");
  m->AddDefaultOption(s + "look_at_height", &o->look_at_height, "height of the point the cameras look at");
  m->AddDefaultOption(s + "look_at_jitter", &o->look_at_jitter, "random offset of each camera's look-at point");
  m->AddDefaultOption(s + "grid_spacing", &o->grid_spacing, "grid path: distance between neighbouring cameras");
  m->AddDefaultOption(s + "grid_pitch_degrees", &o->grid_pitch_degrees, "grid path: camera pitch below the horizon");
  m->AddDefaultOption(s + "grid_angle_jitter_degrees", &o->grid_angle_jitter_degrees,
                      "grid path: random heading and pitch offset of each camera");
  m->AddDefaultOption(s + "grid_object_density", &o->grid_object_density,
                      "grid path: boxes and cylinders per square unit of the field");
  m->AddDefaultOption(s + "grid_margin", &o->grid_margin, "grid path: field beyond the camera grid");
  m->AddDefaultOption(s + "ground_half_extent", &o->ground_half_extent, "ring path: half side of the square ground plane");
  m->AddDefaultOption(s + "num_boxes", &o->num_boxes, "ring path: number of textured boxes");
  m->AddDefaultOption(s + "num_cylinders", &o->num_cylinders, "ring path: number of textured cylinders");
  m->AddDefaultOption(s + "object_area_radius", &o->object_area_radius, "ring path: objects stand within this radius");
  m->AddDefaultOption(s + "num_points", &o->num_points, "surface points drawn for the ground-truth points3D");
  m->AddDefaultOption(s + "samples_per_axis", &o->render.samples_per_axis,
                      "anti-aliasing: samples_per_axis^2 rays per pixel");
  m->AddEnumOption(s + "image_format", &o->image_format, "image file format");
  m->AddDefaultOption(s + "jpeg_quality", &o->jpeg_quality, "JPEG quality (1-100)");
  m->AddDefaultOption(s + "seed", &o->seed, "random seed (layout, poses, points)");
}

void AddDatabaseOptions(OptionManager* m, SyntheticDatabaseOptions* o) {
  const std::string s = "SyntheticDatabase.";
  m->AddDefaultOption(s + "num_images", &o->num_images, "number of images");
  m->AddDefaultOption(s + "num_points", &o->num_points, "number of 3D points (uniform in a cube)");
  m->AddDefaultOption(s + "keep_probability", &o->keep_probability, "probability an in-view observation is kept");
  m->AddDefaultOption(s + "pixel_noise", &o->pixel_noise, "keypoint noise standard deviation in pixels");
  m->AddDefaultOption(s + "width", &o->width, "image width in pixels");
  m->AddDefaultOption(s + "height", &o->height, "image height in pixels");
  m->AddDefaultOption(s + "focal_length", &o->focal_length, "true focal length of camera 1 (pixels)");
  m->AddDefaultOption(s + "k1", &o->k1, "true SIMPLE_RADIAL distortion of camera 1");
  m->AddDefaultOption(s + "multi_camera", &o->multi_camera, "odd images use a second camera (folders a/, b/)");
  m->AddDefaultOption(s + "second_focal_length", &o->second_focal_length, "true focal length of camera 2");
  m->AddDefaultOption(s + "second_k1", &o->second_k1, "true distortion of camera 2");
  m->AddDefaultOption(s + "prior_focal_length", &o->prior_focal_length,
                      "store the true focal as a prior (else 1.2 * max(w, h), no prior)");
  m->AddEnumOption(s + "pair_config", &o->pair_config,
                   "two_view_geometries.config (AUTO: CALIBRATED iff prior focal, as COLMAP)");
  m->AddDefaultOption(s + "epipolar_outlier_fraction", &o->epipolar_outlier_fraction,
                      "fraction of matches re-pointed to a wrong keypoint near the epipolar line");
  m->AddDefaultOption(s + "epipolar_outlier_max_distance", &o->epipolar_outlier_max_distance,
                      "epipolar distance bound of those wrong matches (pixels)");
  m->AddDefaultOption(s + "random_outlier_fraction", &o->random_outlier_fraction,
                      "fraction of matches re-pointed to a random keypoint");
  m->AddDefaultOption(s + "min_num_matches", &o->min_num_matches, "pairs with fewer common points are not stored");
  m->AddDefaultOption(s + "max_num_neighbors", &o->max_num_neighbors,
                      "0 = all pairs, k = only pairs among each image's k nearest cameras");
  m->AddDefaultOption(s + "write_descriptors", &o->write_descriptors, "write SIFT-like descriptors");
  m->AddDefaultOption(s + "write_raw_matches", &o->write_raw_matches, "also write the raw matches table");
  m->AddDefaultOption(s + "write_relative_pose", &o->write_relative_pose, "fill qvec/tvec of the pairs");
  m->AddDefaultOption(s + "seed", &o->seed, "random seed");
}

}  // namespace

int RunSynthesizeScene(int argc, char** argv) {
  std::string output_path;
  SyntheticSceneType scene_type = SyntheticSceneType::kImage;
  SyntheticSceneOptions scene_options;
  SyntheticDatabaseOptions database_options;
  OptionManager options("synthesize_scene");
  options.AddRequiredOption("output_path", &output_path, "output folder (images/ and gt/, or database.db and gt/)");
  options.AddEnumOption("scene_type", &scene_type,
                        "image: rendered views; database: a COLMAP database with verified pairs");
  AddSceneOptions(&options, &scene_options);
  AddDatabaseOptions(&options, &database_options);
  if (!options.Parse(argc, argv)) return options.HelpRequested() ? 0 : 1;

  const bool image_scene = scene_type == SyntheticSceneType::kImage;
  if (image_scene ? !scene_options.Check() : !database_options.Check()) {
    std::cerr << "ERROR (colmap synthesize_scene): invalid options (see the message above)" << std::endl;
    return 1;
  }
  Timer timer;
  CreateDirIfNotExists(output_path);
  if (image_scene) {
    const SyntheticScene scene = SynthesizeScene(scene_options);
    WriteSyntheticScene(scene, output_path, scene_options);
    std::cout << "Synthetic scene: " << scene.views.size() << " views " << scene_options.width << "x"
              << scene_options.height << ", " << scene.ground_truth.NumPoints3D()
              << " ground-truth points; images in " << JoinPaths(output_path, "images") << ", ground truth in "
              << JoinPaths(output_path, "gt") << " (" << FormatDuration(timer.ElapsedSeconds()) << ")" << std::endl;
  } else {
    const SyntheticDatabase scene = SynthesizeDatabaseFiles(
        database_options, JoinPaths(output_path, "database.db"), JoinPaths(output_path, "gt"));
    std::cout << "Synthetic database: " << scene.images.size() << " images, " << scene.pairs.size()
              << " verified pairs, " << scene.NumMatches() << " matches (" << scene.NumOutliers()
              << " injected outliers), " << scene.ground_truth.NumPoints3D() << " ground-truth points; "
              << JoinPaths(output_path, "database.db") << ", ground truth in " << JoinPaths(output_path, "gt")
              << " (" << FormatDuration(timer.ElapsedSeconds()) << ")" << std::endl;
  }
  options.WriteIni(JoinPaths(output_path, "project.ini"));
  return 0;
}

}  // namespace salientgs
