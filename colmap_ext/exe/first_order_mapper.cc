// `colmap first_order_mapper`: a drop-in for `colmap mapper` that runs the
// first-order global mapper (colmap_ext/global_sfm) on a COLMAP database and
// writes one model per view-graph component, output_path/{0,1,...}/{cameras,images,
// points3D}.bin, largest first.
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "colmap_ext/controllers/option_manager.h"
#include "colmap_ext/exe/commands.h"
#include "colmap_ext/exe/first_order_mapper_command.h"
#include "colmap_ext/global_sfm/first_order_mapper.h"
#include "colmap_ext/global_sfm/point_colors.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"

namespace salientgs {

namespace {

// Every FirstOrderMapper.* flag, bound to the option struct (defaults = the struct's).
void AddMapperOptions(OptionManager* om, FirstOrderMapperOptions* o, std::string* prune_thresholds) {
  const std::string s = "FirstOrderMapper.";
  om->AddDefaultOption(s + "num_threads", &o->num_threads, "CPU threads (-1 = all)");
  om->AddDefaultOption(s + "min_num_inliers", &o->read.min_num_inliers, "pairs with fewer verified inliers are dropped");
  om->AddDefaultOption(s + "use_homography_pairs", &o->read.use_homography_pairs, "use PLANAR/PANORAMIC pairs (configs 4-6)");
  om->AddDefaultOption(s + "group_by_folder", &o->read.group_by_folder, "images in different folders get separate intrinsics");
  om->AddDefaultOption(s + "estimate_distortion", &o->intrinsics.estimate_distortion, "division-model distortion search");
  om->AddDefaultOption(s + "min_alpha", &o->intrinsics.min_alpha, "distortion search range (normalised division model)");
  om->AddDefaultOption(s + "max_alpha", &o->intrinsics.max_alpha, "distortion search range");
  om->AddDefaultOption(s + "distortion_num_levels", &o->intrinsics.distortion_num_levels, "hierarchical search levels");
  om->AddDefaultOption(s + "distortion_num_samples", &o->intrinsics.distortion_num_samples, "candidates per level");
  om->AddDefaultOption(s + "distortion_min_gain", &o->intrinsics.distortion_min_gain,
                       "alpha must lower the epipolar residuals of alpha = 0 by this fraction");
  om->AddDefaultOption(s + "distortion_min_pair_fraction", &o->intrinsics.distortion_min_pair_fraction,
                       "alpha must lower the residuals of this fraction of the search pairs");
  om->AddDefaultOption(s + "distortion_bound_margin", &o->intrinsics.distortion_bound_margin,
                       "alpha this close to a bound (fraction of the range) is rejected");
  om->AddDefaultOption(s + "refine_distortion", &o->intrinsics.refine_distortion, "golden-section refinement of the distortion");
  om->AddDefaultOption(s + "distortion_irls_iterations", &o->intrinsics.distortion_irls_iterations, "robust F fits per candidate (0 = reference)");
  om->AddDefaultOption(s + "max_num_search_pairs", &o->intrinsics.max_num_search_pairs, "pairs per camera group in the distortion/focal searches");
  om->AddDefaultOption(s + "max_num_search_matches", &o->intrinsics.max_num_search_matches, "matches per pair in the distortion search");
  om->AddDefaultOption(s + "refit_num_iterations", &o->intrinsics.refit_num_iterations, "IRLS iterations of the F/H re-fit");
  om->AddDefaultOption(s + "refit_max_num_matches", &o->intrinsics.refit_max_num_matches, "matches per pair in the F/H re-fit (0 = all)");
  om->AddDefaultOption(s + "estimate_focal_length", &o->intrinsics.estimate_focal_length, "focal vote for cameras without a prior");
  om->AddDefaultOption(s + "use_prior_focal_length", &o->intrinsics.use_prior_focal_length, "trust prior_focal_length cameras");
  om->AddDefaultOption(s + "min_fov", &o->intrinsics.min_fov, "focal vote range, horizontal FOV in degrees");
  om->AddDefaultOption(s + "max_fov", &o->intrinsics.max_fov, "focal vote range, degrees");
  om->AddDefaultOption(s + "focal_num_samples", &o->intrinsics.focal_num_samples, "focal vote samples");
  om->AddDefaultOption(s + "focal_vote_std", &o->intrinsics.focal_vote_std, "vote temperature of the singular value ratio");
  om->AddDefaultOption(s + "refine_focal_vote", &o->intrinsics.refine_focal_vote, "golden-section refinement of the vote");
  om->AddDefaultOption(s + "pose_max_epipolar_error", &o->relative_pose.max_epipolar_error, "unit-sphere error of a decomposition supporter");
  om->AddDefaultOption(s + "pose_min_num_inliers", &o->relative_pose.min_num_inliers, "supporters for a usable relative rotation");
  om->AddDefaultOption(s + "pose_refine", &o->relative_pose.refine,
                       "refine each relative pose with the intrinsics (5 dof, Sampson distances) and keep it when it scores better");
  om->AddDefaultOption(s + "pose_refine_loss_scale", &o->relative_pose.refine_loss_scale,
                       "pixels: Cauchy scale on the Sampson distance of the refinement");
  om->AddDefaultOption(s + "pose_refine_max_error", &o->relative_pose.refine_max_error,
                       "pixels: matches farther count as outliers when refined poses are compared");
  om->AddDefaultOption(s + "pose_replace_min_support_fraction", &o->relative_pose.replace_min_support_fraction,
                       "below this supported fraction a pair also tries the other two-view model's poses");
  om->AddDefaultOption(s + "rotation_max_inlier_threshold", &o->rotation_averaging.max_inlier_threshold, "first inlier threshold of the rotation graph");
  om->AddDefaultOption(s + "rotation_min_inlier_threshold", &o->rotation_averaging.min_inlier_threshold, "last inlier threshold");
  om->AddDefaultOption(s + "rotation_max_angle_gate", &o->rotation_averaging.max_angle_gate, "degrees");
  om->AddDefaultOption(s + "rotation_min_angle_gate", &o->rotation_averaging.min_angle_gate, "degrees");
  om->AddDefaultOption(s + "rotation_angle_gate_step", &o->rotation_averaging.angle_gate_step, "degrees");
  om->AddDefaultOption(s + "rotation_max_num_pairs_per_image", &o->rotation_averaging.max_num_pairs_per_image, "pairs kept per image (0 = all)");
  om->AddDefaultOption(s + "rotation_loss_smoothing", &o->rotation_averaging.loss_smoothing, "degrees (L1 smoothing)");
  om->AddEnumOption(s + "track_conflict_policy", &o->tracks.conflict_policy,
                    "split: refuse conflicting matches; drop: the reference (drop the whole track)");
  om->AddDefaultOption(s + "min_track_size", &o->tracks.min_track_size, "observations per track");
  om->AddDefaultOption(s + "translation_max_epipolar_error", &o->relative_translation.max_epipolar_error, "inlier threshold of the relative translations");
  om->AddDefaultOption(s + "min_ray_angle", &o->relative_translation.min_ray_angle, "degrees of parallax for a voting match");
  om->AddDefaultOption(s + "translation_min_num_inliers", &o->relative_translation.min_num_inliers, "supporters of a valid pair");
  om->AddDefaultOption(s + "min_degree", &o->relative_translation.min_degree, "valid pairs per image");
  om->AddDefaultOption(s + "translation_num_random_starts", &o->translation_averaging.num_random_starts, "random starts of translation averaging");
  om->AddDefaultOption(s + "translation_max_num_pairs_per_image", &o->translation_averaging.max_num_pairs_per_image, "pairs kept per image (0 = all)");
  om->AddDefaultOption(s + "translation_loss_scale", &o->translation_averaging.loss_scale, "Huber scale");
  om->AddDefaultOption(s + "translation_max_angle_error", &o->translation_averaging.max_angle_error, "degrees; worse pairs are dropped");
  om->AddDefaultOption(s + "translation_max_num_images_direct_solver", &o->translation_averaging.max_num_images_direct_solver, "sparse Cholesky up to this many images, conjugate gradients beyond");
  om->AddDefaultOption(s + "position_from_points", &o->position_from_points,
                       "camera centres from the tracks' camera-to-point rays (global positioning) instead of the pairs' directions");
  om->AddDefaultOption(s + "position_from_points_when_suspect", &o->position_from_points_when_suspect,
                       "map a suspect model again with position_from_points and keep the less suspect one");
  om->AddDefaultOption(s + "rotation_gate_at_connected_inlier_threshold",
                       &o->rotation_averaging.gate_at_connected_inlier_threshold,
                       "the angle-gated rounds use the inlier threshold that connected the graph");
  om->AddDefaultOption(s + "positioning_num_rounds", &o->positioning_num_rounds,
                       "positioning + bundle adjustment rounds, each from the previous adjustment's rotations");
  om->AddDefaultOption(s + "positioning_min_track_size", &o->global_positioning.min_track_size, "views per track of the positioning");
  om->AddDefaultOption(s + "positioning_max_num_tracks_per_image", &o->global_positioning.max_num_tracks_per_image,
                       "longest tracks each image keeps for the positioning (0 = all)");
  om->AddDefaultOption(s + "positioning_loss_scale", &o->global_positioning.loss_scale, "Huber scale on the unit-ray residual");
  om->AddDefaultOption(s + "positioning_max_num_iterations", &o->global_positioning.max_num_iterations, "LM iterations");
  om->AddDefaultOption(s + "seed", &o->translation_averaging.seed, "random seed");
  om->AddDefaultOption(s + "skip_epipolar_adjustment", &o->skip_epipolar_adjustment, "stop after translation averaging");
  om->AddDefaultOption(s + "ea_num_irls_steps", &o->epipolar_adjustment.num_irls_steps, "W rebuilds per round");
  om->AddDefaultOption(s + "ea_prune_thresholds", prune_thresholds, "comma-separated pruning thresholds, one per round");
  om->AddDefaultOption(s + "ea_max_num_pairs_per_image", &o->epipolar_adjustment.max_num_pairs_per_image, "pairs kept per image (0 = all)");
  om->AddDefaultOption(s + "ea_final_round_least_squares", &o->epipolar_adjustment.final_round_least_squares, "last round with squared errors (0 = L1 as the reference)");
  om->AddDefaultOption(s + "ea_max_num_iterations", &o->epipolar_adjustment.max_num_iterations, "LM iterations per IRLS step");
  om->AddDefaultOption(s + "ea_max_num_images_direct_solver", &o->epipolar_adjustment.max_num_images_direct_solver, "above this many images the LM steps are solved by CGNR");
  om->AddDefaultOption(s + "refine_focal_length", &o->epipolar_adjustment.refine_focal_length, "refine focal lengths in epipolar adjustment");
  om->AddDefaultOption(s + "refine_prior_focal_length", &o->epipolar_adjustment.refine_prior_focal_length, "also for cameras with a prior");
  om->AddDefaultOption(s + "max_reprojection_error", &o->triangulation.max_reprojection_error, "pixels");
  om->AddDefaultOption(s + "min_triangulation_angle", &o->triangulation.min_triangulation_angle, "degrees");
  om->AddEnumOption(s + "camera_model", &o->triangulation.camera_model,
                    "model of the written cameras (auto: SIMPLE_RADIAL, SIMPLE_PINHOLE when distortion is negligible)");
  om->AddDefaultOption(s + "resection", &o->resection.enabled, "register left-over images by resection (P3P RANSAC) before BA");
  om->AddDefaultOption(s + "resection_min_num_inliers", &o->resection.min_num_inliers, "inliers of an accepted pose (COLMAP's abs_pose_min_num_inliers)");
  om->AddDefaultOption(s + "resection_min_inlier_ratio", &o->resection.min_inlier_ratio, "inlier ratio of an accepted pose");
  om->AddDefaultOption(s + "resection_max_error", &o->resection.max_error, "RANSAC threshold, pixels (COLMAP's abs_pose_max_error)");
  om->AddDefaultOption(s + "min_num_registered_images", &o->min_num_registered_images, "a model with fewer is discarded");
  om->AddDefaultOption(s + "max_num_intrinsics_passes", &o->max_num_intrinsics_passes,
                       "passes of the global stages: again with the bundle-adjusted focal when it moved");
  om->AddDefaultOption(s + "rerun_min_focal_change", &o->rerun_min_focal_change,
                       "a focal change by bundle adjustment above this fraction runs the global stages again");
  om->AddDefaultOption(s + "reresect_inconsistent_views", &o->reresect_inconsistent_views,
                       "after BA, resect views that agree with none of their pairs");
  om->AddDefaultOption(s + "strict", &o->strict, "a suspect model is an error (exit 1) instead of a warning");
  om->AddDefaultOption(s + "suspect_max_prior_focal_change", &o->suspect_max_prior_focal_change,
                       "suspect: focal this fraction from its prior");
  om->AddDefaultOption(s + "suspect_min_fov", &o->suspect_min_fov, "suspect: horizontal FOV below (deg)");
  om->AddDefaultOption(s + "suspect_max_fov", &o->suspect_max_fov, "suspect: horizontal FOV above (deg)");
  om->AddDefaultOption(s + "suspect_pair_rotation_error", &o->suspect_pair_rotation_error,
                       "a verified pair farther from the final poses (deg) disagrees");
  om->AddDefaultOption(s + "suspect_min_pair_inliers", &o->suspect_min_pair_inliers,
                       "only pairs with this many supporters enter the rotation consistency check");
  om->AddDefaultOption(s + "suspect_min_view_pairs", &o->suspect_min_view_pairs,
                       "suspect: a view with this many pairs, none agreeing with its pose");
  om->AddDefaultOption(s + "suspect_max_disagreeing_fraction", &o->suspect_max_disagreeing_fraction,
                       "suspect: more pairs of the largest model disagree");
  om->AddDefaultOption(s + "suspect_pair_direction_error", &o->suspect_pair_direction_error,
                       "a verified pair's translation direction farther from the final poses (deg) disagrees");
  om->AddDefaultOption(s + "suspect_max_disagreeing_direction_fraction", &o->suspect_max_disagreeing_direction_fraction,
                       "suspect (positions from pair directions): more pairs' directions disagree");
  om->AddDefaultOption(s + "suspect_min_registered_fraction", &o->suspect_min_registered_fraction,
                       "suspect: fewer images registered (in all, or in the largest model)");
  om->AddDefaultOption(s + "min_model_size", &o->min_model_size, "smaller view-graph components are not reconstructed (except the largest)");
  om->AddDefaultOption(s + "max_num_models", &o->max_num_models, "models written at most (largest components first)");
  om->AddEnumOption(s + "device", &o->device,
                    "per-pair reductions on CUDA or the CPU (auto: CUDA when built with it and a GPU answers)");
  om->AddDefaultOption(s + "skip_bundle_adjustment", &o->skip_bundle_adjustment, "stop after triangulation");
  BundleAdjustmentOptions* ba = &o->bundle_adjustment;
  om->AddDefaultOption(s + "ba_max_num_iterations", &ba->max_num_iterations, "LM iterations per bundle adjustment solve");
  om->AddEnumOption(s + "ba_loss", &ba->loss, "robust loss on the pixel residual");
  om->AddDefaultOption(s + "ba_loss_scale", &ba->loss_scale, "pixels");
  om->AddEnumOption(s + "ba_principal_point", &ba->principal_point,
                    "auto: freed only when the likelihood-ratio test asks for it; fixed: COLMAP's behaviour");
  om->AddDefaultOption(s + "ba_max_reprojection_error", &ba->max_reprojection_error, "pixels; 0 = no filtering, one solve");
  om->AddDefaultOption(s + "ba_refine_focal_length", &ba->refine_focal_length, "refine focal lengths in bundle adjustment");
  om->AddDefaultOption(s + "ba_refine_extra_params", &ba->refine_extra_params, "refine radial distortion in bundle adjustment");
  om->AddEnumOption(s + "ba_linear_solver", &ba->linear_solver,
                    "auto: dense_schur up to 150 images, iterative_schur beyond");
}

// The thresholds as --FirstOrderMapper.ea_prune_thresholds text: each in the fewest digits
// that read back as the same number ("0.01,0.005" for the defaults).
std::string JoinThresholds(const std::vector<double>& v) {
  std::ostringstream out;
  for (size_t k = 0; k < v.size(); ++k) {
    std::string text;
    for (int digits = 6; digits <= 17; ++digits) {
      std::ostringstream one;
      one.precision(digits);
      one << v[k];
      text = one.str();
      if (std::strtod(text.c_str(), nullptr) == v[k]) break;
    }
    out << (k ? "," : "") << text;
  }
  return out.str();
}

// --FirstOrderMapper.ea_prune_thresholds into the options; throws salientgs::Error for a malformed list.
void SetPruneThresholds(const std::string& text, FirstOrderMapperOptions* options) {
  std::vector<double>& thresholds = options->epipolar_adjustment.prune_thresholds;
  thresholds.clear();
  for (const std::string& field : Split(text, ",", /*skip_empty=*/true)) {
    try {
      thresholds.push_back(std::stod(Trim(field)));
    } catch (const std::exception&) {
      THROW_ERROR("--FirstOrderMapper.ea_prune_thresholds: '" << field << "' is not a number");
    }
  }
}

// The command line of `options`: its paths and its section. The option manager binds text, so
// --FirstOrderMapper.ea_prune_thresholds goes through `prune_thresholds` (SetPruneThresholds).
void RegisterCommandOptions(OptionManager* om, FirstOrderMapperCommandOptions* options,
                            std::string* prune_thresholds) {
  om->AddRequiredOption("database_path", &options->database_path,
                        "COLMAP 3.8 database with verified two-view geometries");
  om->AddDefaultOption("image_path", &options->image_path, "image folder (point colours); optional");
  om->AddRequiredOption("output_path", &options->output_path,
                        "sparse folder; models are written to output_path/0, /1, ... (largest first)");
  AddMapperOptions(om, &options->mapper, prune_thresholds);
}

// Check(); the messages name the option.
bool CheckMapperOptions(const FirstOrderMapperOptions& options) {
  if (!options.Check()) {
    std::cerr << "first_order_mapper: invalid options (see the message above)" << std::endl;
    return false;
  }
  return true;
}

// Every option of `options`, as the command's INI file.
void WriteCommandIni(const std::string& path, const FirstOrderMapperCommandOptions& options) {
  FirstOrderMapperCommandOptions values = options;
  std::string prune_thresholds = JoinThresholds(values.mapper.epipolar_adjustment.prune_thresholds);
  OptionManager om("first_order_mapper");
  RegisterCommandOptions(&om, &values, &prune_thresholds);
  om.WriteIni(path);
}

}  // namespace

bool ParseFirstOrderMapperSectionOptions(const std::vector<std::string>& section_args,
                                         FirstOrderMapperCommandOptions* options) {
  FirstOrderMapperCommandOptions parsed = *options;
  std::string prune_thresholds = JoinThresholds(parsed.mapper.epipolar_adjustment.prune_thresholds);
  OptionManager om("first_order_mapper");
  AddMapperOptions(&om, &parsed.mapper, &prune_thresholds);
  if (!om.Parse(section_args)) return false;
  try {
    SetPruneThresholds(prune_thresholds, &parsed.mapper);
    if (!CheckMapperOptions(parsed.mapper)) return false;
  } catch (const Error& e) {
    std::cerr << "first_order_mapper: " << e.what() << std::endl;
    return false;
  }
  *options = parsed;
  return true;
}

int RunFirstOrderMapperCommand(const FirstOrderMapperCommandOptions& command) {
  const std::string& output_path = command.output_path;
  try {
    if (!CheckMapperOptions(command.mapper)) return 1;
    RequireFile(command.database_path, "--database_path");
    FirstOrderMapperSummary summary;
    std::vector<Reconstruction> models = RunFirstOrderMappingComponents(command.database_path, command.mapper, &summary);
    if (!command.image_path.empty()) {
      for (Reconstruction& model : models) AssignPointColors(command.image_path, &model);
    }
    WriteFirstOrderModels(output_path, models);
    WriteSuspectReasons(output_path, summary.suspect_reasons);
    WriteCommandIni(JoinPaths(output_path, "first_order_mapper.ini"), command);  // the options this model came from
    std::ostringstream stages;
    for (const auto& [name, seconds] : summary.stage_seconds) stages << "\n  " << name << ": " << seconds << " s";
    LOG(INFO) << "first_order_mapper summary: " << summary.num_registered_images << " / " << summary.num_images
              << " images registered in " << models.size() << " model(s), " << summary.num_points
              << " points, mean reprojection error " << summary.mean_reprojection_error << " px, total "
              << summary.total_seconds << " s" << stages.str();
    for (size_t k = 0; k < models.size(); ++k) {
      const FirstOrderModelSummary& m = summary.models[k];
      std::cout << "Wrote " << JoinPaths(output_path, std::to_string(k)) << ": " << m.num_registered_images << " / "
                << summary.num_images << " images (component of " << m.num_component_images << "), "
                << m.num_points << " points" << std::endl;
    }
    if (!summary.replaced_model_suspect_reasons.empty()) {
      std::cout << "The camera centres come from the tracks' camera-to-point rays: the model from the pairs' "
                   "directions was suspect ("
                << summary.replaced_model_suspect_reasons.front() << ")" << std::endl;
    }
    for (const std::string& reason : summary.suspect_reasons) {
      std::cerr << "first_order_mapper: WARNING: suspect model: " << reason << std::endl;
    }
    if (!summary.suspect_reasons.empty()) {
      std::cerr << "first_order_mapper: the poses may be wrong although the reprojection error is low (reasons in "
                << JoinPaths(output_path, "suspect.txt") << "; --FirstOrderMapper.strict 1 makes this an error)"
                << std::endl;
    }
  } catch (const Error& e) {
    std::cerr << "first_order_mapper: " << e.what() << std::endl;
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "first_order_mapper: unexpected error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}

int RunFirstOrderMapper(int argc, char** argv) {
  FirstOrderMapperCommandOptions options;
  std::string prune_thresholds = JoinThresholds(options.mapper.epipolar_adjustment.prune_thresholds);
  OptionManager om("first_order_mapper");
  RegisterCommandOptions(&om, &options, &prune_thresholds);
  if (!om.Parse(argc, argv)) return om.HelpRequested() ? 0 : 1;
  try {
    SetPruneThresholds(prune_thresholds, &options.mapper);
  } catch (const Error& e) {
    std::cerr << "first_order_mapper: " << e.what() << std::endl;
    return 1;
  }
  return RunFirstOrderMapperCommand(options);
}

}  // namespace salientgs
