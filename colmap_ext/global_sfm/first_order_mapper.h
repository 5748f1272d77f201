// The first-order global mapper (paper section 3.2, FastMap-style): database ->
// intrinsics -> rotations -> tracks -> translations -> epipolar adjustment ->
// triangulation -> resection of the images left out -> bundle adjustment -> COLMAP reconstruction. Each stage is timed and logged.
// Stages 1-3 run on the whole view graph; stages 4-10 on each connected component
// of it (one model per component, as COLMAP's mapper writes one per sub-model).
#pragma once

#include <string>
#include <vector>

#include "colmap_ext/global_sfm/bundle_adjustment.h"
#include "colmap_ext/global_sfm/epipolar_adjustment.h"
#include "colmap_ext/global_sfm/global_positioning.h"
#include "colmap_ext/global_sfm/intrinsics.h"
#include "colmap_ext/global_sfm/relative_pose.h"
#include "colmap_ext/global_sfm/relative_translation.h"
#include "colmap_ext/global_sfm/resection.h"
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
  // Stage 7 from the camera-to-point rays of the tracks (global_positioning.h)
  // instead of the pairs' translation directions.
  bool position_from_points = false;
  GlobalPositioningOptions global_positioning;
  // A suspect model from the pairs' directions is mapped once more with
  // position_from_points (and the rotation averaging's gated rounds at the
  // inlier threshold that connected the graph); the less suspect model is kept.
  bool position_from_points_when_suspect = true;
  // Positioning + triangulation + bundle adjustment rounds, each from the
  // rotations the previous adjustment refined (position_from_points only).
  int positioning_num_rounds = 4;
  EpipolarAdjustmentOptions epipolar_adjustment;
  TriangulationOptions triangulation;
  // Images without a usable relative rotation to the model (or dropped by the
  // averaging stages) are registered by resection after triangulation. An image
  // outside every reconstructed component joins the one it has most matches with.
  ResectionOptions resection;
  BundleAdjustmentOptions bundle_adjustment;
  bool skip_epipolar_adjustment = false;
  bool skip_bundle_adjustment = false;
  // A model with fewer registered images is discarded (a failure when it is the only one).
  int min_num_registered_images = 2;
  // Components of the view graph (after the relative-pose filter) with fewer
  // images are not reconstructed, except the largest one. COLMAP's mapper uses
  // 10 for its sub-models (capped for small collections); 3 is the smallest component that survives
  // relative_translation.min_degree = 2, and small scenes of a mixed collection
  // (8 images) are real scenes.
  int min_model_size = 3;
  int max_num_models = 50;  // largest components first (COLMAP's Mapper.max_num_models)
  int num_threads = -1;  // -1 = all cores (OpenMP default)
  // Where the per-pair reductions of relative translations and epipolar
  // adjustment run: auto (CUDA when built with it and a GPU is present),
  // cpu or cuda; overrides the stages' own device fields.
  SfmDevice device = SfmDevice::kAuto;

  // Second pass (beyond the reference). The relative poses, and all that is
  // built on them, use the focal of the vote (or of the database); bundle
  // adjustment refines it, but cannot undo global stages that ran with a wrong
  // one (every pair's E is then a wrong essential matrix). When the final
  // bundle adjustment of the largest model moves a group's focal by more than
  // rerun_min_focal_change (a fraction), stages 2-10 run again with the
  // refined focal (and the same distortion), at most max_num_intrinsics_passes
  // passes in all; the last pass's models are returned.
  int max_num_intrinsics_passes = 3;
  double rerun_min_focal_change = 0.02;
  // After bundle adjustment, a view with at least suspect_min_view_pairs pairs
  // in the model none of which agrees with its pose (within
  // suspect_pair_rotation_error) is removed and resected (stage 9b against the
  // adjusted points), then the model is adjusted again; one that resection
  // cannot place stays out. A global stage can place a view wrongly when all
  // its pairs are weak, and resection does not depend on them.
  bool reresect_inconsistent_views = true;

  // Suspect-model checks, run on the returned models (see SuspectModelChecks).
  // strict: a suspect model is an error (RunFirstOrderMappingComponents throws
  // after logging the reasons) instead of a warning.
  bool strict = false;
  // The focal is suspect when it differs from the database value (with a
  // prior) by more than this fraction, or gives a horizontal FOV outside
  // [suspect_min_fov, suspect_max_fov] degrees.
  double suspect_max_prior_focal_change = 0.25;
  double suspect_min_fov = 15.0;
  double suspect_max_fov = 120.0;
  // Rotation consistency: a verified pair with at least
  // suspect_min_pair_inliers supporters disagrees with the final poses when
  // its relative rotation is more than suspect_pair_rotation_error degrees
  // from theirs; suspect when more than suspect_max_disagreeing_fraction of
  // those pairs inside the largest model disagree. Weaker pairs are left out:
  // their two-view rotations are noisy even under a correct model.
  double suspect_pair_rotation_error = 5.0;
  int suspect_min_pair_inliers = 64;
  double suspect_max_disagreeing_fraction = 0.2;
  // Direction consistency, for models positioned from the pairs' directions:
  // suspect when more than suspect_max_disagreeing_direction_fraction of the
  // pairs above (with a translation) have a translation direction more than
  // suspect_pair_direction_error degrees from the final poses. Where the pairs'
  // directions are this poorly determined (short baselines, narrow fields of
  // view, near-planar scenes), the positions averaged from them bend the model
  // in ways the rotation consistency does not see.
  double suspect_pair_direction_error = 5.0;
  double suspect_max_disagreeing_direction_fraction = 0.1;
  // A view with at least this many verified pairs in the largest model, none
  // of them within suspect_pair_rotation_error of the final poses, is named
  // as probably wrong.
  int suspect_min_view_pairs = 4;
  // Suspect when fewer than this fraction of the images is registered (all
  // models together), or the largest model holds less than this fraction of
  // the images its verified pairs connect (several scenes in one collection
  // are not suspect; one scene split by the mapper is).
  double suspect_min_registered_fraction = 0.9;

  bool Check() const;
};

// What stages 2a-2c did with one camera group (intrinsics as the global stages used them).
struct CameraGroupSummary {
  camera_t camera_id = 0;
  int num_images = 0;
  double db_focal_length = 0;
  bool has_prior_focal_length = false;
  double initial_focal_length = 0;  // what the relative poses used
  FocalEstimate focal;
  double alpha = 0;
  bool distortion_rejected = false;  // in the first pass
  double final_focal_length = 0;     // after BA of the largest model (0: not in it)
};

struct FirstOrderModelSummary {
  int num_component_images = 0;  // images of its view-graph component
  int num_registered_images = 0;
  int num_resected_images = 0;  // of the registered ones
  std::vector<image_t> resected_image_ids;  // sorted: poses from 2D-3D matches, not from the pairs
  size_t num_tracks = 0;
  size_t num_points = 0;
  double mean_reprojection_error = 0;
  double seconds = 0;  // stages 4-10
  bool positioned_from_points = false;
  // Verified pairs with a translation and suspect_min_pair_inliers supporters
  // inside the model, and of them those whose direction is more than
  // suspect_pair_direction_error off the final poses.
  int num_checked_directions = 0;
  int num_disagreeing_directions = 0;
};

struct FirstOrderMapperSummary {
  // Stages 1-3 once, then stages 4-10 once per reconstructed component.
  std::vector<std::pair<std::string, double>> stage_seconds;
  int num_images = 0;
  int num_pairs = 0;
  int num_components = 0;                 // of >= 2 images
  int num_images_in_small_components = 0;  // below min_model_size, or connected to no image
  std::vector<FirstOrderModelSummary> models;  // same order as the models
  // Totals over the models; the error is the mean over all their observations.
  int num_registered_images = 0;
  int num_resected_images = 0;
  size_t num_tracks = 0;
  size_t num_points = 0;
  double mean_reprojection_error = 0;
  double total_seconds = 0;
  std::vector<CameraGroupSummary> camera_groups;  // of the last pass
  int num_intrinsics_passes = 0;
  // Not empty when the models come from the mapping with position_from_points that followed
  // a suspect one: that model's reasons (position_from_points_when_suspect).
  std::vector<std::string> replaced_model_suspect_reasons;
  // Largest model: verified pairs with both images in it, and of them those
  // whose relative rotation is more than suspect_pair_rotation_error off the final poses.
  int num_checked_pairs = 0;
  int num_disagreeing_pairs = 0;
  // Images (ids) of each connected component of the verified pairs as read,
  // before any pair is dropped: the scenes of the collection.
  std::vector<std::vector<image_t>> verified_components;
  // One line per reason the model is suspect (empty: none); also logged as warnings.
  std::vector<std::string> suspect_reasons;
};

// One model per connected component (see min_model_size, max_num_models),
// sorted by registered images, largest first. A component that fails is logged
// and skipped; throws salientgs::Error when the input is unusable or no model
// could be built.
std::vector<Reconstruction> RunFirstOrderMappingComponents(const std::string& database_path,
                                                           const FirstOrderMapperOptions& options,
                                                           FirstOrderMapperSummary* summary = nullptr);

// The largest model only (max_num_models = 1: other components are not reconstructed).
Reconstruction RunFirstOrderMapping(const std::string& database_path, const FirstOrderMapperOptions& options,
                                    FirstOrderMapperSummary* summary = nullptr);

// Writes models[k] to output_path/k, each atomically, then removes model
// folders output_path/k (k >= models.size()) that an earlier run left.
void WriteFirstOrderModels(const std::string& output_path, const std::vector<Reconstruction>& models);

// output_path/suspect.txt: one reason per line why the written models are
// suspect (FirstOrderMapperSummary::suspect_reasons); no file when there is
// none (an earlier run's file is removed). Read by salientgs for its summary
// and report.
void WriteSuspectReasons(const std::string& output_path, const std::vector<std::string>& reasons);
std::vector<std::string> ReadSuspectReasons(const std::string& output_path);

}  // namespace salientgs
