#include "colmap_ext/global_sfm/first_order_mapper.h"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>

#include "colmap_ext/global_sfm/geometry.h"
#include "colmap_ext/global_sfm/global_positioning.h"
#include "colmap_ext/global_sfm/graph_utils.h"
#include "colmap_ext/global_sfm/pair_reductions.h"
#include "colmap_ext/io/model_io.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/omp_threads.h"
#include "colmap_ext/util/timer.h"
#include "cuda/include/gs_cuda/device.h"

namespace salientgs {

bool FirstOrderMapperOptions::Check() const {
  if (!read.Check() || !intrinsics.Check() || !relative_pose.Check() || !rotation_averaging.Check() ||
      !tracks.Check() || !relative_translation.Check() || !translation_averaging.Check() || !global_positioning.Check() ||
      !epipolar_adjustment.Check() || !triangulation.Check() || !resection.Check() || !bundle_adjustment.Check()) {
    return false;
  }
  CHECK_OPTION_GE(min_num_registered_images, 2);
  CHECK_OPTION_GE(min_model_size, 2);
  CHECK_OPTION_GE(max_num_models, 1);
  CHECK_OPTION_ENUM(device);
  CHECK_OPTION_IMPL(num_threads == -1 || num_threads >= 1, "num_threads", num_threads << " must be -1 or >= 1");
  CHECK_OPTION_GE(max_num_intrinsics_passes, 1);
  CHECK_OPTION_GE(positioning_num_rounds, 1);
  CHECK_OPTION_GT(rerun_min_focal_change, 0.0);
  CHECK_OPTION_GT(suspect_max_prior_focal_change, 0.0);
  CHECK_OPTION_GT(suspect_min_fov, 0.0);
  CHECK_OPTION_LT(suspect_min_fov, suspect_max_fov);
  CHECK_OPTION_LT(suspect_max_fov, 180.0);
  CHECK_OPTION_GT(suspect_pair_rotation_error, 0.0);
  CHECK_OPTION_GE(suspect_min_pair_inliers, 0);
  CHECK_OPTION_GE(suspect_min_view_pairs, 1);
  CHECK_OPTION_GE(suspect_max_disagreeing_fraction, 0.0);
  CHECK_OPTION_LE(suspect_max_disagreeing_fraction, 1.0);
  CHECK_OPTION_GT(suspect_pair_direction_error, 0.0);
  CHECK_OPTION_GE(suspect_max_disagreeing_direction_fraction, 0.0);
  CHECK_OPTION_LE(suspect_max_disagreeing_direction_fraction, 1.0);
  CHECK_OPTION_GE(suspect_min_registered_fraction, 0.0);
  CHECK_OPTION_LE(suspect_min_registered_fraction, 1.0);
  return true;
}

namespace {

class StageTimer {
 public:
  StageTimer(const std::string& name, FirstOrderMapperSummary* summary) : name_(name), summary_(summary) {
    LOG(INFO) << "Stage " << name << " ...";
  }
  ~StageTimer() {
    const double seconds = timer_.ElapsedSeconds();
    summary_->stage_seconds.emplace_back(name_, seconds);
    // The process CPU time too: on a shared machine the wall time says little.
    LOG(INFO) << "Stage " << name_ << " done in " << seconds << " s (" << CpuSeconds() - cpu_start_ << " s CPU)";
  }

 private:
  static double CpuSeconds() {
    rusage usage;
    getrusage(RUSAGE_SELF, &usage);
    return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec + 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  }
  double cpu_start_ = CpuSeconds();
  std::string name_;
  FirstOrderMapperSummary* summary_;
  Timer timer_;
};

}  // namespace

namespace {

// A verified pair's relative rotation (stage 3), for the consistency checks of the final poses.
struct PairRotation {
  image_t image_id1, image_id2;
  Eigen::Matrix3d rotation;  // cam2_from_cam1
  int num_inliers;
};

std::vector<PairRotation> UsablePairRotations(const ViewGraph& graph) {
  std::vector<PairRotation> rotations;
  for (const ImagePair& pair : graph.pairs) {
    if (!pair.valid_rotation) continue;
    rotations.push_back({graph.images[pair.image_idx1].image_id, graph.images[pair.image_idx2].image_id,
                         pair.rotation, pair.num_inliers});
  }
  return rotations;
}

double PairRotationError(const PairRotation& pair, const Reconstruction& model) {
  const Eigen::Matrix3d R1 = model.GetImage(pair.image_id1).cam_from_world.rotation.toRotationMatrix();
  const Eigen::Matrix3d R2 = model.GetImage(pair.image_id2).cam_from_world.rotation.toRotationMatrix();
  return RotationAngle(pair.rotation.transpose() * R2 * R1.transpose()) * 180.0 / M_PI;
}

// The images of the model with at least min_pairs pairs in it that lie outside
// the largest set of images joined by pairs agreeing (within max_error_deg)
// with the model's poses: a view, or a group of views agreeing only among
// themselves, placed apart from the rest. Pairs with fewer than min_inliers
// supporters are left out: from a few dozen matches a narrow view's relative
// rotation is often several degrees off, and they would set correct views
// apart. Sorted ids.
std::vector<image_t> ViewsOutsideAgreeingCore(const std::vector<PairRotation>& pairs, const Reconstruction& model,
                                              double max_error_deg, int min_pairs, int min_inliers) {
  const std::vector<image_t>& ids = model.ImageIds();
  std::map<image_t, int> index;
  for (size_t i = 0; i < ids.size(); ++i) index[ids[i]] = static_cast<int>(i);
  std::vector<std::pair<int, int>> agreeing;
  std::vector<int> num_pairs(ids.size(), 0);
  for (const PairRotation& pair : pairs) {
    if (pair.num_inliers < min_inliers) continue;
    const auto i1 = index.find(pair.image_id1), i2 = index.find(pair.image_id2);
    if (i1 == index.end() || i2 == index.end()) continue;
    ++num_pairs[i1->second];
    ++num_pairs[i2->second];
    if (PairRotationError(pair, model) <= max_error_deg) agreeing.emplace_back(i1->second, i2->second);
  }
  std::vector<char> core;
  LargestComponent(static_cast<int>(ids.size()), agreeing, std::vector<char>(ids.size(), 1), &core);
  std::vector<image_t> outside;
  for (size_t i = 0; i < ids.size(); ++i) {
    if (!core[i] && num_pairs[i] >= min_pairs) outside.push_back(ids[i]);
  }
  std::sort(outside.begin(), outside.end());
  return outside;
}

// The direction consistency of the model's strong pairs (FirstOrderModelSummary).
void CountDisagreeingDirections(const ViewGraph& graph, const Reconstruction& model,
                                const FirstOrderMapperOptions& options, FirstOrderModelSummary* m) {
  const double max_cos = std::cos(options.suspect_pair_direction_error * M_PI / 180.0);
  m->num_checked_directions = m->num_disagreeing_directions = 0;
  for (const ImagePair& pair : graph.pairs) {
    if (!pair.valid_translation || pair.num_inliers < options.suspect_min_pair_inliers) continue;
    const image_t id1 = graph.images[pair.image_idx1].image_id, id2 = graph.images[pair.image_idx2].image_id;
    if (!model.ExistsImage(id1) || !model.ExistsImage(id2)) continue;
    const Rigid3d& pose2 = model.GetImage(id2).cam_from_world;
    // Centre 1 seen from camera 2, as the pair's translation.
    const Eigen::Vector3d t = pose2.rotation * (model.GetImage(id1).ProjectionCenter() - pose2.Center());
    if (t.norm() <= 0) continue;
    ++m->num_checked_directions;
    m->num_disagreeing_directions += t.normalized().dot(pair.translation.normalized()) < max_cos ? 1 : 0;
  }
}

// Resection of the graph's unregistered images, adding the ids it registers to `resected_ids`
// (kept sorted).
void ResectAndRecord(const ResectionOptions& options, ViewGraph* graph, Reconstruction* reconstruction,
                     ResectionSummary* summary, std::vector<image_t>* resected_ids) {
  std::vector<char> was_registered;
  for (const SfmImage& image : graph->images) was_registered.push_back(image.registered);
  RegisterLeftOverImages(options, graph, reconstruction, summary);
  for (size_t i = 0; i < graph->images.size(); ++i) {
    if (graph->images[i].registered && !was_registered[i]) resected_ids->push_back(graph->images[i].image_id);
  }
  std::sort(resected_ids->begin(), resected_ids->end());
}

// Stages 4-10 on one component's subgraph. Throws salientgs::Error when it fails.
Reconstruction ReconstructComponent(const FirstOrderMapperOptions& options,
                                    const RelativeTranslationOptions& relative_translation,
                                    const EpipolarAdjustmentOptions& epipolar_adjustment,
                                    const std::vector<std::vector<Eigen::Vector3d>>& bearings, ViewGraph* graph_ptr,
                                    FirstOrderMapperSummary* s, FirstOrderModelSummary* m) {
  ViewGraph& graph = *graph_ptr;
  {
    StageTimer t("rotation averaging", s);
    RotationAveragingSummary ra;
    THROW_CHECK_MSG(AverageRotations(options.rotation_averaging, &graph, &ra),
                    "rotation averaging left fewer than two connected images");
    LOG(INFO) << "Rotation averaging: inlier threshold " << ra.inlier_threshold << ", " << ra.num_pairs_used
              << " pairs, last angle gate " << ra.final_gate << " deg, " << ra.num_iterations << " iterations (" << ra.num_final_iterations << " in the final solve)";
    if (ra.num_images_dropped > 0) {
      LOG(WARNING) << ra.num_images_dropped << " images of the component left out by rotation averaging";
    }
  }
  Tracks tracks;
  {
    StageTimer t("tracks", s);
    TrackSummary ts;
    tracks = BuildTracks(options.tracks, &graph, &ts);
    LOG(INFO) << ts.num_tracks << " tracks with " << ts.num_observations << " observations; "
              << ts.num_refused_matches << " conflicting matches refused, " << ts.num_dropped_tracks
              << " conflicting tracks dropped";
  }
  RelativeTranslationSummary rt;
  {
    StageTimer t("relative translations", s);
    EstimateRelativeTranslations(relative_translation, bearings, &graph, &rt);
    LOG(INFO) << rt.num_valid_pairs << " pairs with a valid translation (" << rt.num_fallback_pairs
              << " estimated for images with few valid pairs among their strongest)";
    if (rt.num_images_dropped > 0) {
      LOG(WARNING) << rt.num_images_dropped << " images dropped for lack of valid translation pairs";
    }
  }
  const auto position_from_points = [&](const char* stage, bool start_from_current_centers) {
    StageTimer t(stage, s);
    GlobalPositioningSummary gp;
    THROW_CHECK_MSG(PositionFromPoints(options.global_positioning, tracks, bearings, &graph, &gp,
                                       start_from_current_centers),
                    "global positioning: fewer than two images observe a track of "
                        << options.global_positioning.min_track_size << " views");
    LOG(INFO) << "Global positioning: " << gp.num_images << " images, " << gp.num_tracks << " tracks, "
              << gp.num_observations << " rays, cost " << gp.initial_cost << " -> " << gp.final_cost << ", "
              << gp.num_iterations << " LM iterations";
    if (gp.num_images_dropped > 0) LOG(WARNING) << gp.num_images_dropped << " images observe no track of the solve";
  };
  if (options.position_from_points) {
    position_from_points("global positioning", false);
  } else {
    StageTimer t("translation averaging", s);
    TranslationAveragingSummary ta;
    if (!AverageTranslations(options.translation_averaging, &graph, &ta)) {
      if (rt.num_supported_pairs > 0) {
        THROW_ERROR(rt.num_supported_pairs << " image pair(s) have a usable relative translation, but every image "
                    "in them belongs to fewer than " << relative_translation.min_degree << ": translation averaging "
                    "from directions alone cannot place an image seen in one pair only (a two-view scene, or "
                    "the ends of a chain); add views that overlap at least two others");
      }
      THROW_ERROR("no image pair has a usable relative translation: no pair has " << relative_translation.min_num_inliers
                  << " matches with at least " << relative_translation.min_ray_angle
                  << " deg of parallax (pure rotation, or views too close together?)");
    }
    LOG(INFO) << "Translation averaging: best of " << options.translation_averaging.num_random_starts
              << " starts = " << ta.best_start << ", " << ta.num_pairs_used << " pairs (" << ta.num_pairs_dropped
              << " dropped as inconsistent), " << ta.num_iterations << " LM iterations";
    if (ta.num_images_dropped > 0) LOG(WARNING) << ta.num_images_dropped << " images dropped in translation averaging";
  }
  if (!options.skip_epipolar_adjustment) {
    StageTimer t("epipolar adjustment", s);
    EpipolarAdjustmentSummary ea;
    RunEpipolarAdjustment(epipolar_adjustment, bearings, &graph, &ea);
    LOG(INFO) << "Epipolar adjustment: " << ea.num_pairs << " pairs, " << ea.num_active_matches
              << " active matches, cost " << ea.initial_cost << " -> " << ea.final_cost << ", " << ea.num_lm_iterations
              << " LM iterations (" << (ea.used_direct_solver ? "sparse Cholesky" : "CGNR") << ", coupling "
              << ea.coupling << "; W builds " << ea.build_seconds << " s, solves " << ea.solve_seconds << " s)";
    for (size_t g = 0; g < graph.groups.size(); ++g) {
      LOG(INFO) << "Camera group " << g << ": focal length " << graph.groups[g].focal_length << " px";
    }
  }
  // Stages 8-10: points from the poses, resection of the images left out, bundle adjustment.
  const auto triangulate_and_adjust = [&]() {
    Reconstruction reconstruction;
    {
      StageTimer t("triangulation", s);
      TriangulationSummary tri;
      reconstruction = BuildReconstruction(options.triangulation, graph, tracks, &tri);
      LOG(INFO) << tri.num_points << " points from " << tri.num_tracks << " tracks, " << tri.num_observations
                << " observations (" << tri.num_filtered_observations << " filtered), mean reprojection error "
                << tri.mean_reprojection_error << " px";
      m->num_tracks = tri.num_tracks;
      m->num_points = tri.num_points;
      m->mean_reprojection_error = tri.mean_reprojection_error;
    }
    if (options.resection.enabled) {
      StageTimer t("resection", s);
      ResectionSummary rs;
      ResectAndRecord(options.resection, &graph, &reconstruction, &rs, &m->resected_image_ids);
      if (rs.num_candidates > 0) {
        LOG(INFO) << "Resection: " << rs.num_registered << " of " << rs.num_candidates
                  << " left-over images registered, " << rs.num_observations_added << " observations added";
      }
      m->num_resected_images = rs.num_registered;
      if (rs.num_registered > 0) m->mean_reprojection_error = reconstruction.ComputeMeanReprojectionError();
    }
    if (!options.skip_bundle_adjustment) {
      StageTimer t("bundle adjustment", s);
      BundleAdjustmentSummary ba;
      RunBundleAdjustment(options.bundle_adjustment, &reconstruction, &ba);
      LOG(INFO) << "Bundle adjustment: mean reprojection error " << ba.initial_mean_error << " -> " << ba.final_mean_error
                << " px, " << ba.num_solves << " solves, " << ba.num_iterations << " iterations, "
                << ba.num_points_in_solve << " of " << ba.num_points << " points in the joint solve, "
                << ba.num_filtered_observations << " observations filtered, " << ba.num_deleted_points
                << " points deleted";
      for (const auto& [id, camera] : reconstruction.Cameras()) {
        LOG(INFO) << "Camera " << id << " (" << camera.ModelName() << "): focal length " << camera.params[0] << " px";
      }
      m->num_points = ba.num_points;
      m->mean_reprojection_error = ba.final_mean_error;
    }
    return reconstruction;
  };
  Reconstruction reconstruction = triangulate_and_adjust();
  // Rounds of positioning with the rotations bundle adjustment refined: rotation averaging
  // from poorly determined pairs (short baselines, narrow fields of view) leaves rotations
  // degrees off, which bends the positions; the adjustment corrects most of the rotations but
  // cannot move a misplaced group of views back.
  for (int round = 1; options.position_from_points && !options.skip_bundle_adjustment &&
                      round < options.positioning_num_rounds; ++round) {
    for (SfmImage& image : graph.images) {
      image.registered = reconstruction.ExistsImage(image.image_id);
      if (!image.registered) continue;
      const Rigid3d& pose = reconstruction.GetImage(image.image_id).cam_from_world;
      image.rotation = pose.rotation.toRotationMatrix();
      image.center = pose.Center();
    }
    position_from_points("global positioning with the adjusted rotations", true);
    const int num_resected = m->num_resected_images;
    reconstruction = triangulate_and_adjust();
    m->num_resected_images += num_resected;
  }
  if (!options.skip_bundle_adjustment && options.resection.enabled && options.reresect_inconsistent_views) {
    const std::vector<image_t> wrong_ids =
        ViewsOutsideAgreeingCore(UsablePairRotations(graph), reconstruction, options.suspect_pair_rotation_error,
                                 options.suspect_min_view_pairs, options.suspect_min_pair_inliers);
    // Resection needs the rest of the model: a core smaller than the views apart says nothing.
    std::vector<int> wrong;
    if (2 * wrong_ids.size() < reconstruction.NumImages()) {
      for (int i = 0; i < static_cast<int>(graph.images.size()); ++i) {
        if (std::binary_search(wrong_ids.begin(), wrong_ids.end(), graph.images[i].image_id)) wrong.push_back(i);
      }
    }
    if (!wrong.empty()) {
      StageTimer t("re-resection", s);
      for (int i : wrong) {
        LOG(WARNING) << "View " << graph.images[i].name << " is placed apart from the views its verified pairs "
                     << "agree with after bundle adjustment: removed and resected";
        reconstruction.DeleteImage(graph.images[i].image_id);
        graph.images[i].registered = false;
      }
      ResectionSummary rs;
      ResectAndRecord(options.resection, &graph, &reconstruction, &rs, &m->resected_image_ids);
      LOG(INFO) << "Re-resection: " << rs.num_registered << " of " << wrong.size() << " views registered again";
      BundleAdjustmentSummary ba;
      RunBundleAdjustment(options.bundle_adjustment, &reconstruction, &ba);
      m->num_points = ba.num_points;
      m->mean_reprojection_error = ba.final_mean_error;
      m->num_resected_images += rs.num_registered;
    }
  }
  m->num_registered_images = static_cast<int>(reconstruction.NumImages());
  m->positioned_from_points = options.position_from_points;
  CountDisagreeingDirections(graph, reconstruction, options, m);
  THROW_CHECK_MSG(m->num_registered_images >= options.min_num_registered_images,
                  "only " << m->num_registered_images << " images could be registered");
  return reconstruction;
}

// Adds each image of no component (keypoints, but no usable relative rotation
// to a component) to the component it has most verified matches with, when
// they are at least min_num_matches (resection needs that many 2D-3D
// correspondences). Returns their image ids, sorted.
std::vector<image_t> AttachLeftOverImages(const ViewGraph& graph, int min_num_matches,
                                          std::vector<std::vector<int>>* components) {
  const int n = static_cast<int>(graph.images.size());
  std::vector<int> component_of(n, -1);
  for (size_t k = 0; k < components->size(); ++k) {
    for (int i : (*components)[k]) component_of[i] = static_cast<int>(k);
  }
  std::vector<std::map<int, size_t>> matches_to(n);  // left-over image -> component -> matches
  for (const ImagePair& pair : graph.pairs) {
    const int c1 = component_of[pair.image_idx1], c2 = component_of[pair.image_idx2];
    if (c1 < 0 && c2 >= 0 && graph.images[pair.image_idx1].registered) matches_to[pair.image_idx1][c2] += pair.matches.size();
    if (c2 < 0 && c1 >= 0 && graph.images[pair.image_idx2].registered) matches_to[pair.image_idx2][c1] += pair.matches.size();
  }
  std::vector<image_t> attached;
  for (int i = 0; i < n; ++i) {
    if (matches_to[i].empty()) continue;
    const auto best = std::max_element(matches_to[i].begin(), matches_to[i].end(),
                                       [](const auto& a, const auto& b) { return a.second < b.second; });
    if (best->second < static_cast<size_t>(min_num_matches)) continue;
    std::vector<int>& component = (*components)[best->first];
    component.insert(std::upper_bound(component.begin(), component.end(), i), i);
    attached.push_back(graph.images[i].image_id);
  }
  std::sort(attached.begin(), attached.end());
  if (!attached.empty()) {
    LOG(INFO) << attached.size() << " images outside the components join one for resection";
  }
  return attached;
}

}  // namespace

namespace {

// Whether the focal vote of a group was refused because too few of its pairs
// constrain the focal. Cameras aimed at one centre from about one distance
// (orbits, turntables) make it so; there a free principal point is just as
// poorly determined (shifting it and turning every camera about the object
// nearly cancel), and the bundle adjustment's test frees it by chance.
bool FocalDegenerate(const FirstOrderMapperOptions& options, const std::vector<CameraGroupSummary>& groups) {
  for (const CameraGroupSummary& c : groups) {
    if (c.focal.source == FocalEstimate::Source::kDatabase && c.focal.num_pairs > 0 &&
        c.focal.num_informative_pairs <
            options.intrinsics.focal_min_informative_fraction * static_cast<double>(c.focal.num_pairs)) {
      return true;
    }
  }
  return false;
}

// Stages 1-10 once with the given intrinsics options.
std::vector<Reconstruction> MapOnePass(const std::string& database_path, FirstOrderMapperOptions options,
                                       FirstOrderMapperSummary& s, std::vector<PairRotation>* pair_rotations) {
  Timer total;
  const SfmDevice device = options.device;
  const bool use_cuda = UseCudaForSfm(device);
  LOG(INFO) << "Per-pair reductions on " << (use_cuda ? "CUDA (" + cuda::DeviceDescription() + ")" : std::string("the CPU"))
            << " (device " << EnumToName(device) << ")";
  RelativeTranslationOptions relative_translation = options.relative_translation;
  EpipolarAdjustmentOptions epipolar_adjustment = options.epipolar_adjustment;
  relative_translation.device = epipolar_adjustment.device = use_cuda ? SfmDevice::kCuda : SfmDevice::kCpu;

  ViewGraph graph;
  {
    StageTimer t("read database", &s);
    ViewGraphReadSummary read;
    graph = ReadViewGraph(database_path, options.read, &read);
    LOG(INFO) << read.num_images << " images (" << read.num_images_without_keypoints << " without keypoints), "
              << graph.groups.size() << " camera groups, " << read.num_pairs_epipolar << " epipolar + "
              << read.num_pairs_homography << " homography pairs with " << read.num_matches << " matches ("
              << read.num_pairs_skipped_config << " skipped for their config, " << read.num_pairs_skipped_inliers
              << " with < " << options.read.min_num_inliers << " inliers)";
    s.num_images = read.num_images;
    s.num_pairs = static_cast<int>(graph.pairs.size());
    THROW_CHECK_MSG(read.num_images >= 2, "the database " << database_path << " has fewer than two images");
    THROW_CHECK_MSG(!graph.pairs.empty(), "the database " << database_path
                                                          << " has no usable verified image pairs (run a matcher first)");
    std::vector<int> all_pairs(graph.pairs.size());
    std::iota(all_pairs.begin(), all_pairs.end(), 0);
    s.verified_components.clear();
    for (const std::vector<int>& component : ImageComponents(graph, all_pairs)) {
      s.verified_components.emplace_back();
      for (int i : component) s.verified_components.back().push_back(graph.images[i].image_id);
    }
  }
  {
    StageTimer t("distortion + F/H re-fit", &s);
    EstimateDistortionAndRefit(options.intrinsics, &graph);
  }
  {
    StageTimer t("focal length", &s);
    const std::vector<FocalEstimate> focal = EstimateFocalLengths(options.intrinsics, &graph);
    s.camera_groups.clear();
    for (size_t g = 0; g < graph.groups.size(); ++g) {
      const CameraGroup& group = graph.groups[g];
      CameraGroupSummary c;
      c.camera_id = group.camera_id;
      c.num_images = static_cast<int>(group.image_idxs.size());
      c.db_focal_length = group.db_focal_length;
      c.has_prior_focal_length = group.has_prior_focal_length;
      c.initial_focal_length = group.focal_length;
      c.focal = focal[g];
      c.alpha = group.alpha;
      c.distortion_rejected = group.distortion_rejected;
      s.camera_groups.push_back(c);
    }
    if (FocalDegenerate(options, s.camera_groups) &&
        options.bundle_adjustment.principal_point == PrincipalPointMode::kAuto) {
      LOG(INFO) << "Bundle adjustment keeps the principal point fixed: the capture is near the two-view focal "
                   "degeneracy (cameras aimed at one centre), where a free principal point trades against the "
                   "rotations";
      options.bundle_adjustment.principal_point = PrincipalPointMode::kFixed;
    }
  }
  std::vector<std::vector<Eigen::Vector3d>> bearings;
  {
    StageTimer t("relative rotations", &s);
    bearings = ComputeBearings(graph);
    RelativePoseSummary rp;
    EstimateRelativePoses(options.relative_pose, bearings, &graph, &rp);
    const int valid = rp.num_valid;
    *pair_rotations = UsablePairRotations(graph);
    LOG(INFO) << valid << " of " << graph.pairs.size() << " pairs have a usable relative rotation ("
              << rp.num_refined << " gained supporters in the calibrated refinement, " << rp.num_replaced
              << " replaced by a better supported start)";
    THROW_CHECK_MSG(valid > 0, "no image pair of " << database_path << " gives a usable relative pose (degenerate input)");
  }
  // Components as rotation averaging sees them at its last inlier threshold
  // (same pair filter and per-image selection), so each one is connected there.
  std::vector<std::vector<int>> components;
  {
    std::vector<int> pairs;
    std::vector<size_t> scores;
    for (int p = 0; p < static_cast<int>(graph.pairs.size()); ++p) {
      const ImagePair& pair = graph.pairs[p];
      if (pair.valid_rotation && pair.num_inliers >= options.rotation_averaging.min_inlier_threshold) {
        pairs.push_back(p);
        scores.push_back(pair.num_inliers);
      }
    }
    pairs = SelectStrongestPairsPerImage(graph, pairs, scores, options.rotation_averaging.max_num_pairs_per_image);
    components = ImageComponents(graph, pairs);
  }
  std::ostringstream sizes;
  int num_kept = 0;
  for (size_t k = 0; k < components.size(); ++k) {
    const int size = static_cast<int>(components[k].size());
    if (size < 2) continue;
    ++s.num_components;
    sizes << (s.num_components > 1 ? ", " : "") << size;
    if (k == 0 || size >= options.min_model_size) ++num_kept;
  }
  THROW_CHECK_MSG(s.num_components > 0, "rotation averaging left fewer than two connected images");
  components.resize(num_kept);  // sorted by size: the kept ones come first
  s.num_images_in_small_components = graph.NumRegistered();
  for (const std::vector<int>& component : components) {
    s.num_images_in_small_components -= static_cast<int>(component.size());
  }
  const std::vector<image_t> attached =
      options.resection.enabled ? AttachLeftOverImages(graph, options.resection.min_num_inliers, &components)
                                : std::vector<image_t>();
  if (s.num_components > 1 || s.num_images_in_small_components > 0) {
    LOG(WARNING) << "The view graph has " << s.num_components << " components of >= 2 images (" << sizes.str()
                 << "): reconstructing the " << num_kept << " with >= " << options.min_model_size
                 << " images (the largest always), at most " << options.max_num_models << " models; "
                 << s.num_images_in_small_components << " images in smaller components or unconnected";
  }
  std::vector<std::vector<std::vector<Eigen::Vector3d>>> sub_bearings(components.size());
  for (size_t k = 0; k < components.size(); ++k) {
    for (int i : components[k]) sub_bearings[k].push_back(std::move(bearings[i]));
  }
  bearings.clear();
  std::vector<ViewGraph> subgraphs = SplitViewGraph(std::move(graph), components);
  // The attached images wait for resection: the global stages skip them.
  for (ViewGraph& sub : subgraphs) {
    for (SfmImage& image : sub.images) {
      if (std::binary_search(attached.begin(), attached.end(), image.image_id)) image.registered = false;
    }
  }

  std::vector<std::pair<Reconstruction, FirstOrderModelSummary>> models;
  std::string first_error;
  for (size_t k = 0; k < subgraphs.size() && static_cast<int>(models.size()) < options.max_num_models; ++k) {
    LOG(INFO) << "Component " << k + 1 << " of " << subgraphs.size() << ": " << subgraphs[k].images.size()
              << " images";
    FirstOrderModelSummary m;
    m.num_component_images = static_cast<int>(subgraphs[k].images.size());
    Timer timer;
    try {
      Reconstruction model = ReconstructComponent(options, relative_translation, epipolar_adjustment, sub_bearings[k],
                                                  &subgraphs[k], &s, &m);
      m.seconds = timer.ElapsedSeconds();
      LOG(INFO) << "Component " << k + 1 << ": registered " << m.num_registered_images << " / "
                << m.num_component_images << " images, " << m.num_points << " points, in " << m.seconds << " s";
      models.emplace_back(std::move(model), m);
    } catch (const Error& e) {
      if (subgraphs.size() == 1) throw;  // the message of the only component, unchanged
      LOG(WARNING) << "Component " << k + 1 << " (" << m.num_component_images << " images) failed: " << e.what();
      if (first_error.empty()) first_error = e.what();
    }
    // Free the component's memory as it is done.
    subgraphs[k] = ViewGraph();
    sub_bearings[k].clear();
  }
  THROW_CHECK_MSG(!models.empty(), "no component could be reconstructed; the largest: " << first_error);
  std::stable_sort(models.begin(), models.end(), [](const auto& a, const auto& b) {
    return a.second.num_registered_images > b.second.num_registered_images;
  });
  std::vector<Reconstruction> reconstructions;
  double error_sum = 0;
  size_t num_observations = 0;
  for (auto& [model, m] : models) {
    s.models.push_back(m);
    s.num_registered_images += m.num_registered_images;
    s.num_resected_images += m.num_resected_images;
    s.num_tracks += m.num_tracks;
    s.num_points += m.num_points;
    const size_t obs = model.ComputeNumObservations();
    error_sum += m.mean_reprojection_error * obs;
    num_observations += obs;
    reconstructions.push_back(std::move(model));
  }
  s.mean_reprojection_error = num_observations > 0 ? error_sum / num_observations : 0.0;
  s.total_seconds = total.ElapsedSeconds();
  for (CameraGroupSummary& c : s.camera_groups) {
    const auto camera = reconstructions.front().Cameras().find(c.camera_id);
    c.final_focal_length = camera != reconstructions.front().Cameras().end() ? camera->second.params[0] : 0.0;
  }
  if (s.num_registered_images < s.num_images) {
    LOG(WARNING) << s.num_images - s.num_registered_images << " of " << s.num_images << " images are not registered";
  }
  LOG(INFO) << "Registered " << s.num_registered_images << " / " << s.num_images << " images ("
            << s.num_resected_images << " by resection) in "
            << reconstructions.size() << " model(s), " << s.num_points << " points, in " << s.total_seconds << " s";
  return reconstructions;
}

double FovDegrees(double width, double focal) { return 2.0 * std::atan(0.5 * width / focal) * 180.0 / M_PI; }

// Fills s->suspect_reasons (and the pair counts) for the returned models.
void CheckSuspectModel(const FirstOrderMapperOptions& options, const std::vector<Reconstruction>& models,
                       const std::vector<PairRotation>& pair_rotations, FirstOrderMapperSummary* s) {
  std::vector<std::string>& reasons = s->suspect_reasons;
  reasons.clear();
  const Reconstruction& model = models.front();
  for (const CameraGroupSummary& c : s->camera_groups) {
    const auto it = model.Cameras().find(c.camera_id);
    if (it == model.Cameras().end()) continue;
    const Camera& camera = it->second;
    const double focal = camera.params[0];
    const double fov = FovDegrees(static_cast<double>(camera.width), focal);
    std::ostringstream ss;
    ss.precision(4);
    if (fov < options.suspect_min_fov || fov > options.suspect_max_fov) {
      ss << "camera " << c.camera_id << ": focal length " << focal << " px gives an implausible horizontal FOV of "
         << fov << " deg (plausible: " << options.suspect_min_fov << "-" << options.suspect_max_fov << ")";
    } else if (c.has_prior_focal_length &&
               std::abs(focal / c.db_focal_length - 1.0) > options.suspect_max_prior_focal_change) {
      ss << "camera " << c.camera_id << ": focal length " << focal << " px is "
         << 100.0 * std::abs(focal / c.db_focal_length - 1.0) << " % from its prior " << c.db_focal_length << " px";
    } else if (std::abs(focal / c.initial_focal_length - 1.0) > options.rerun_min_focal_change &&
               s->num_intrinsics_passes >= options.max_num_intrinsics_passes &&
               options.max_num_intrinsics_passes > 1) {
      ss << "camera " << c.camera_id << ": the focal length did not settle (" << c.initial_focal_length << " px in the "
         << "global stages of the last pass, " << focal << " px after its bundle adjustment)";
    }
    const double margin = options.intrinsics.distortion_bound_margin *
                          (options.intrinsics.max_alpha - options.intrinsics.min_alpha);
    if (c.alpha != 0 && (c.alpha < options.intrinsics.min_alpha + margin ||
                         c.alpha > options.intrinsics.max_alpha - margin)) {
      if (!ss.str().empty()) ss << "; ";
      ss << "camera " << c.camera_id << ": division distortion alpha " << c.alpha << " at a bound of the search range";
    }
    if (!ss.str().empty()) reasons.push_back(ss.str());
  }
  // Rotation consistency of the verified pairs inside the largest model.
  s->num_checked_pairs = s->num_disagreeing_pairs = 0;
  for (const PairRotation& pair : pair_rotations) {
    if (!model.ExistsImage(pair.image_id1) || !model.ExistsImage(pair.image_id2)) continue;
    const bool agrees = PairRotationError(pair, model) <= options.suspect_pair_rotation_error;
    if (pair.num_inliers < options.suspect_min_pair_inliers) continue;
    ++s->num_checked_pairs;
    s->num_disagreeing_pairs += agrees ? 0 : 1;
  }
  LOG(INFO) << "Rotation consistency: " << s->num_disagreeing_pairs << " of " << s->num_checked_pairs
            << " verified pairs (>= " << options.suspect_min_pair_inliers << " supporters) more than "
            << options.suspect_pair_rotation_error << " deg from the final poses; "
            << s->models.front().num_disagreeing_directions << " of " << s->models.front().num_checked_directions
            << " translation directions more than " << options.suspect_pair_direction_error << " deg";
  if (s->num_checked_pairs > 0 &&
      s->num_disagreeing_pairs > options.suspect_max_disagreeing_fraction * s->num_checked_pairs) {
    std::ostringstream ss;
    ss << s->num_disagreeing_pairs << " of " << s->num_checked_pairs
       << " verified pairs of the largest model (with >= " << options.suspect_min_pair_inliers
       << " supporters) have a relative rotation more than "
       << options.suspect_pair_rotation_error << " deg from the final poses";
    reasons.push_back(ss.str());
  }
  const FirstOrderModelSummary& largest_summary = s->models.front();
  if (!largest_summary.positioned_from_points && largest_summary.num_checked_directions > 0 &&
      largest_summary.num_disagreeing_directions >
          options.suspect_max_disagreeing_direction_fraction * largest_summary.num_checked_directions) {
    std::ostringstream ss;
    ss << largest_summary.num_disagreeing_directions << " of " << largest_summary.num_checked_directions
       << " verified pairs of the largest model (with >= " << options.suspect_min_pair_inliers
       << " supporters) have a translation direction more than " << options.suspect_pair_direction_error
       << " deg from the final poses: the positions averaged from the pairs' directions are unreliable here";
    reasons.push_back(ss.str());
  }
  // A view that agrees with none of its (several) pairs is placed wrongly, however
  // consistent the rest of the model: its pairs see it from elsewhere.
  // Resected views are left out: their poses come from 2D-3D matches, usually because their pairs were too weak.
  std::vector<image_t> apart;
  const std::vector<image_t>& resected = s->models.front().resected_image_ids;
  for (const image_t id : ViewsOutsideAgreeingCore(pair_rotations, model, options.suspect_pair_rotation_error,
                                                   options.suspect_min_view_pairs, options.suspect_min_pair_inliers)) {
    if (!std::binary_search(resected.begin(), resected.end(), id)) apart.push_back(id);
  }
  if (!apart.empty()) {
    std::ostringstream ss;
    ss << apart.size() << " view(s) of the largest model lie apart from the views whose verified pairs agree with "
       << "the poses (within " << options.suspect_pair_rotation_error << " deg), their poses are probably wrong:";
    for (size_t k = 0; k < apart.size() && k < 20; ++k) ss << (k ? ", " : " ") << model.GetImage(apart[k]).name;
    if (apart.size() > 20) ss << ", ...";
    reasons.push_back(ss.str());
  }
  const int largest = static_cast<int>(model.NumImages());
  // The scene of the largest model: the verified-pair component holding most of its images.
  size_t scene_size = 0, best_overlap = 0;
  for (const std::vector<image_t>& component : s->verified_components) {
    size_t overlap = 0;
    for (const image_t id : component) overlap += model.ExistsImage(id) ? 1 : 0;
    if (overlap > best_overlap) {
      best_overlap = overlap;
      scene_size = component.size();
    }
  }
  const double min_fraction = options.suspect_min_registered_fraction;
  if (s->num_registered_images < min_fraction * s->num_images || largest < min_fraction * scene_size) {
    std::ostringstream ss;
    ss << "few views registered: " << s->num_registered_images << " of " << s->num_images << " in "
       << models.size() << " model(s), " << largest << " in the largest, of the " << scene_size
       << " its verified pairs connect";
    reasons.push_back(ss.str());
  }
}

}  // namespace

// Whether model a is less suspect than model b: fewer suspect reasons, then more
// registered views, then a smaller share of strong verified pairs disagreeing with the poses.
bool LessSuspect(const FirstOrderMapperSummary& a, const FirstOrderMapperSummary& b) {
  if (a.suspect_reasons.size() != b.suspect_reasons.size()) return a.suspect_reasons.size() < b.suspect_reasons.size();
  if (a.num_registered_images != b.num_registered_images) return a.num_registered_images > b.num_registered_images;
  const auto fraction = [](const FirstOrderMapperSummary& x) {
    return x.num_checked_pairs > 0 ? static_cast<double>(x.num_disagreeing_pairs) / x.num_checked_pairs : 0.0;
  };
  return fraction(a) < fraction(b);
}

// Stages 1-10, again with the refined focal lengths while bundle adjustment moves them materially
// (at most max_num_intrinsics_passes); `s` describes the last pass, its stage_seconds all of them.
std::vector<Reconstruction> MapWithIntrinsicsPasses(const std::string& database_path,
                                                    const FirstOrderMapperOptions& options, FirstOrderMapperSummary& s,
                                                    std::vector<PairRotation>* pair_rotations_out) {
  FirstOrderMapperOptions pass_options = options;
  std::vector<Reconstruction> models;
  std::vector<PairRotation>& pair_rotations = *pair_rotations_out;
  std::vector<std::pair<std::string, double>> stage_seconds;
  std::vector<char> distortion_rejected;
  for (int pass = 1;; ++pass) {
    if (pass > 1) LOG(INFO) << "Intrinsics pass " << pass << " of at most " << options.max_num_intrinsics_passes;
    FirstOrderMapperSummary pass_summary;
    std::vector<PairRotation> pass_rotations;
    try {
      models = MapOnePass(database_path, pass_options, pass_summary, &pass_rotations);
    } catch (const Error& e) {
      if (pass == 1) throw;
      // The previous pass's models stand.
      LOG(WARNING) << "Intrinsics pass " << pass << " failed (" << e.what() << "): keeping the models of pass "
                   << pass - 1;
      break;
    }
    pair_rotations = std::move(pass_rotations);
    for (const auto& stage : pass_summary.stage_seconds) {
      stage_seconds.emplace_back(pass > 1 ? "pass " + std::to_string(pass) + ": " + stage.first : stage.first,
                                 stage.second);
    }
    if (pass == 1) {
      for (const CameraGroupSummary& c : pass_summary.camera_groups) distortion_rejected.push_back(c.distortion_rejected);
      // Later passes fix the focal, so the degeneracy is known from this one only.
      if (FocalDegenerate(options, pass_summary.camera_groups) &&
          options.bundle_adjustment.principal_point == PrincipalPointMode::kAuto) {
        pass_options.bundle_adjustment.principal_point = PrincipalPointMode::kFixed;
      }
    }
    s = std::move(pass_summary);
    s.num_intrinsics_passes = pass;
    if (pass >= options.max_num_intrinsics_passes) break;
    // Groups whose focal the final bundle adjustment moved materially get it for the next pass.
    bool rerun = false;
    const size_t num_groups = s.camera_groups.size();
    pass_options.intrinsics.fixed_group_focal_lengths.assign(num_groups, 0.0);
    pass_options.intrinsics.fixed_group_alphas.assign(num_groups, std::numeric_limits<double>::quiet_NaN());
    for (size_t g = 0; g < num_groups; ++g) {
      const CameraGroupSummary& c = s.camera_groups[g];
      pass_options.intrinsics.fixed_group_alphas[g] = c.alpha;  // the distortion search is not repeated
      if (c.final_focal_length <= 0) continue;
      pass_options.intrinsics.fixed_group_focal_lengths[g] = c.final_focal_length;
      const double change = c.final_focal_length / c.initial_focal_length - 1.0;
      if (std::abs(change) > options.rerun_min_focal_change) {
        LOG(WARNING) << "Camera " << c.camera_id << ": bundle adjustment moved the focal length from "
                     << c.initial_focal_length << " to " << c.final_focal_length << " px (" << 100.0 * change
                     << " %); the global stages ran with a wrong one: running them again with the refined focal";
        rerun = true;
      }
    }
    if (!rerun) break;
  }
  for (size_t g = 0; g < s.camera_groups.size() && g < distortion_rejected.size(); ++g) {
    s.camera_groups[g].distortion_rejected = distortion_rejected[g];
  }
  s.stage_seconds = std::move(stage_seconds);
  return models;
}

std::vector<Reconstruction> RunFirstOrderMappingComponents(const std::string& database_path,
                                                           const FirstOrderMapperOptions& options,
                                                           FirstOrderMapperSummary* summary) {
  THROW_CHECK_MSG(options.Check(), "invalid FirstOrderMapper options (see the log for the option)");
  FirstOrderMapperSummary local;
  FirstOrderMapperSummary& s = summary ? *summary : local;
  s = FirstOrderMapperSummary();
  const ScopedOmpThreads threads(options.num_threads);
  Timer total;
  std::vector<PairRotation> pair_rotations;
  std::vector<Reconstruction> models = MapWithIntrinsicsPasses(database_path, options, s, &pair_rotations);
  CheckSuspectModel(options, models, pair_rotations, &s);
  if (!s.suspect_reasons.empty() && options.position_from_points_when_suspect && !options.position_from_points) {
    // The pairs' directions may have placed the views wrongly: map once more with the
    // positions from the tracks' rays, and keep what is less suspect.
    LOG(WARNING) << "The model is suspect (" << s.suspect_reasons.front() << "): mapping again with the camera "
                 << "centres from the tracks' camera-to-point rays";
    FirstOrderMapperOptions points_options = options;
    points_options.position_from_points = true;
    points_options.rotation_averaging.gate_at_connected_inlier_threshold = true;
    FirstOrderMapperSummary points_summary;
    std::vector<PairRotation> points_rotations;
    try {
      std::vector<Reconstruction> points_models =
          MapWithIntrinsicsPasses(database_path, points_options, points_summary, &points_rotations);
      CheckSuspectModel(options, points_models, points_rotations, &points_summary);
      const bool better = LessSuspect(points_summary, s);
      LOG(INFO) << "Positions from points: " << points_summary.num_registered_images << " images registered, "
                << points_summary.suspect_reasons.size() << " suspect reason(s), " << points_summary.num_disagreeing_pairs
                << " of " << points_summary.num_checked_pairs << " pairs disagree (from pair directions: "
                << s.num_registered_images << ", " << s.suspect_reasons.size() << ", " << s.num_disagreeing_pairs
                << " of " << s.num_checked_pairs << "): keeping the model " << (better ? "from points" : "from pair directions");
      std::vector<std::pair<std::string, double>> stage_seconds = std::move(s.stage_seconds);
      for (const auto& stage : points_summary.stage_seconds) stage_seconds.emplace_back("from points: " + stage.first, stage.second);
      if (better) {
        std::vector<std::string> replaced_reasons = std::move(s.suspect_reasons);
        s = std::move(points_summary);
        s.replaced_model_suspect_reasons = std::move(replaced_reasons);
        models = std::move(points_models);
      }
      s.stage_seconds = std::move(stage_seconds);
    } catch (const Error& e) {
      LOG(WARNING) << "Mapping with positions from points failed (" << e.what() << "): keeping the first model";
    }
  }
  s.total_seconds = total.ElapsedSeconds();
  if (!s.suspect_reasons.empty()) {
    std::ostringstream all;
    for (const std::string& reason : s.suspect_reasons) {
      LOG(WARNING) << "Suspect model: " << reason;
      all << "\n  " << reason;
    }
    if (options.strict) {
      THROW_ERROR("the model is suspect (--FirstOrderMapper.strict 1 makes that an error):" << all.str());
    }
  }
  return models;
}

Reconstruction RunFirstOrderMapping(const std::string& database_path, const FirstOrderMapperOptions& options,
                                    FirstOrderMapperSummary* summary) {
  FirstOrderMapperOptions largest_only = options;
  largest_only.max_num_models = 1;
  return std::move(RunFirstOrderMappingComponents(database_path, largest_only, summary).front());
}

void WriteFirstOrderModels(const std::string& output_path, const std::vector<Reconstruction>& models) {
  CreateDirIfNotExists(output_path);
  for (size_t k = 0; k < models.size(); ++k) WriteModelAtomically(JoinPaths(output_path, std::to_string(k)), models[k]);
  // A stale output_path/k of an earlier run with more models would read as a model of this one.
  for (size_t k = models.size();; ++k) {
    const std::string dir = JoinPaths(output_path, std::to_string(k));
    if (!ExistsFile(JoinPaths(dir, "cameras.bin")) && !ExistsFile(JoinPaths(dir, "cameras.txt"))) break;
    // Only the model files: anything else a user keeps there stays (and so does the folder then).
    LOG(INFO) << "Removing the model of an earlier run in " << dir;
    std::error_code ec;
    for (const char* name : {"cameras", "images", "points3D"}) {
      for (const char* ext : {".bin", ".txt"}) {
        std::filesystem::remove(JoinPaths(dir, std::string(name) + ext), ec);
        if (ec) THROW_ERROR("cannot remove the stale model file " << JoinPaths(dir, std::string(name) + ext) << ": "
                                                                   << ec.message());
      }
    }
    if (std::filesystem::is_empty(dir, ec)) std::filesystem::remove(dir, ec);
  }
}

namespace {
const char kSuspectFile[] = "suspect.txt";
}  // namespace

void WriteSuspectReasons(const std::string& output_path, const std::vector<std::string>& reasons) {
  const std::string path = JoinPaths(output_path, kSuspectFile);
  if (reasons.empty()) {
    std::error_code ec;
    std::filesystem::remove(path, ec);
    return;
  }
  std::ostringstream text;
  for (const std::string& reason : reasons) text << reason << "\n";
  WriteFileAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp);
    out << text.str();
    THROW_CHECK_MSG(out.good(), "cannot write " << tmp);
  });
}

std::vector<std::string> ReadSuspectReasons(const std::string& output_path) {
  const std::string path = JoinPaths(output_path, kSuspectFile);
  std::vector<std::string> reasons;
  if (!ExistsFile(path)) return reasons;
  std::istringstream text(ReadTextFile(path));
  for (std::string line; std::getline(text, line);) {
    if (!line.empty()) reasons.push_back(line);
  }
  return reasons;
}

}  // namespace salientgs
