#include "colmap_ext/global_sfm/first_order_mapper.h"

#include <omp.h>

#include <cstdlib>

#include "colmap_ext/global_sfm/pair_reductions.h"
#include "colmap_ext/util/logging.h"
#include "cuda/include/gs_cuda/device.h"
#include "colmap_ext/util/timer.h"

namespace salientgs {

bool FirstOrderMapperOptions::Check() const {
  if (!read.Check() || !intrinsics.Check() || !relative_pose.Check() || !rotation_averaging.Check() ||
      !tracks.Check() || !relative_translation.Check() || !translation_averaging.Check() ||
      !epipolar_adjustment.Check() || !triangulation.Check() || !bundle_adjustment.Check()) {
    return false;
  }
  CHECK_OPTION_GE(min_num_registered_images, 2);
  if (!CheckSfmDevice(device)) return false;
  CHECK_OPTION_IMPL(num_threads == -1 || num_threads >= 1, "num_threads", num_threads << " must be -1 or >= 1");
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
    LOG(INFO) << "Stage " << name_ << " done in " << seconds << " s";
  }

 private:
  std::string name_;
  FirstOrderMapperSummary* summary_;
  Timer timer_;
};

}  // namespace

Reconstruction RunFirstOrderMapping(const std::string& database_path, const FirstOrderMapperOptions& options,
                                    FirstOrderMapperSummary* summary) {
  THROW_CHECK_MSG(options.Check(), "invalid FirstOrderMapper options (see the log for the option)");
  FirstOrderMapperSummary local;
  FirstOrderMapperSummary& s = summary ? *summary : local;
  s = FirstOrderMapperSummary();
  if (options.num_threads > 0) omp_set_num_threads(options.num_threads);
  Timer total;
  std::string device = options.device;
  if (const char* env = std::getenv("SALIENTGS_SFM_DEVICE")) {
    device = env;
    THROW_CHECK_MSG(CheckSfmDevice(device), "SALIENTGS_SFM_DEVICE='" << device << "' is not one of auto, cpu, cuda");
  }
  const bool use_cuda = UseCudaForSfm(device);
  LOG(INFO) << "Per-pair reductions on " << (use_cuda ? "CUDA (" + cuda::DeviceDescription() + ")" : std::string("the CPU"))
            << " (device " << device << ")";
  RelativeTranslationOptions relative_translation = options.relative_translation;
  EpipolarAdjustmentOptions epipolar_adjustment = options.epipolar_adjustment;
  relative_translation.device = epipolar_adjustment.device = use_cuda ? "cuda" : "cpu";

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
  }
  {
    StageTimer t("distortion + F/H re-fit", &s);
    EstimateDistortionAndRefit(options.intrinsics, &graph);
  }
  {
    StageTimer t("focal length", &s);
    EstimateFocalLengths(options.intrinsics, &graph);
  }
  std::vector<std::vector<Eigen::Vector3d>> bearings;
  {
    StageTimer t("relative rotations", &s);
    bearings = ComputeBearings(graph);
    EstimateRelativePoses(options.relative_pose, bearings, &graph);
    int valid = 0;
    for (const ImagePair& pair : graph.pairs) valid += pair.valid_rotation ? 1 : 0;
    LOG(INFO) << valid << " of " << graph.pairs.size() << " pairs have a usable relative rotation";
    THROW_CHECK_MSG(valid > 0, "no image pair of " << database_path << " gives a usable relative pose (degenerate input)");
  }
  {
    StageTimer t("rotation averaging", &s);
    RotationAveragingSummary ra;
    THROW_CHECK_MSG(AverageRotations(options.rotation_averaging, &graph, &ra),
                    "rotation averaging left fewer than two connected images");
    LOG(INFO) << "Rotation averaging: inlier threshold " << ra.inlier_threshold << ", " << ra.num_pairs_used
              << " pairs, last angle gate " << ra.final_gate << " deg, " << ra.num_iterations << " iterations";
    if (ra.num_images_dropped > 0) {
      LOG(WARNING) << "The view graph is disconnected: reconstructing the largest component, " << ra.num_images_dropped
                   << " images left out";
    }
  }
  Tracks tracks;
  {
    StageTimer t("tracks", &s);
    TrackSummary ts;
    tracks = BuildTracks(options.tracks, &graph, &ts);
    LOG(INFO) << ts.num_tracks << " tracks with " << ts.num_observations << " observations; "
              << ts.num_refused_matches << " conflicting matches refused, " << ts.num_dropped_tracks
              << " conflicting tracks dropped";
  }
  {
    StageTimer t("relative translations", &s);
    RelativeTranslationSummary rt;
    EstimateRelativeTranslations(relative_translation, bearings, &graph, &rt);
    LOG(INFO) << rt.num_valid_pairs << " pairs with a valid translation";
    if (rt.num_images_dropped > 0) {
      LOG(WARNING) << rt.num_images_dropped << " images dropped for lack of valid translation pairs";
    }
  }
  {
    StageTimer t("translation averaging", &s);
    TranslationAveragingSummary ta;
    THROW_CHECK_MSG(AverageTranslations(options.translation_averaging, &graph, &ta),
                    "no image pair has a usable relative translation (pure rotation or too little parallax?)");
    LOG(INFO) << "Translation averaging: best of " << options.translation_averaging.num_random_starts
              << " starts = " << ta.best_start << ", " << ta.num_pairs_used << " pairs (" << ta.num_pairs_dropped
              << " dropped as inconsistent)";
    if (ta.num_images_dropped > 0) LOG(WARNING) << ta.num_images_dropped << " images dropped in translation averaging";
  }
  if (!options.skip_epipolar_adjustment) {
    StageTimer t("epipolar adjustment", &s);
    EpipolarAdjustmentSummary ea;
    RunEpipolarAdjustment(epipolar_adjustment, bearings, &graph, &ea);
    LOG(INFO) << "Epipolar adjustment: " << ea.num_pairs << " pairs, " << ea.num_active_matches
              << " active matches, cost " << ea.initial_cost << " -> " << ea.final_cost << ", " << ea.num_lm_iterations
              << " LM iterations (W builds " << ea.build_seconds << " s, solves " << ea.solve_seconds << " s)";
    for (size_t g = 0; g < graph.groups.size(); ++g) {
      LOG(INFO) << "Camera group " << g << ": focal length " << graph.groups[g].focal_length << " px";
    }
  }
  Reconstruction reconstruction;
  {
    StageTimer t("triangulation", &s);
    TriangulationSummary tri;
    reconstruction = BuildReconstruction(options.triangulation, graph, tracks, &tri);
    LOG(INFO) << tri.num_points << " points from " << tri.num_tracks << " tracks, " << tri.num_observations
              << " observations (" << tri.num_filtered_observations << " filtered), mean reprojection error "
              << tri.mean_reprojection_error << " px";
    s.num_tracks = tri.num_tracks;
    s.num_points = tri.num_points;
    s.mean_reprojection_error = tri.mean_reprojection_error;
  }
  if (!options.skip_bundle_adjustment) {
    StageTimer t("bundle adjustment", &s);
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
    s.num_points = ba.num_points;
    s.mean_reprojection_error = ba.final_mean_error;
  }
  s.num_registered_images = static_cast<int>(reconstruction.NumImages());
  s.total_seconds = total.ElapsedSeconds();
  THROW_CHECK_MSG(s.num_registered_images >= options.min_num_registered_images,
                  "only " << s.num_registered_images << " images could be registered");
  if (s.num_registered_images < s.num_images) {
    LOG(WARNING) << s.num_images - s.num_registered_images << " of " << s.num_images << " images are not registered";
  }
  LOG(INFO) << "Registered " << s.num_registered_images << " / " << s.num_images << " images, " << s.num_points
            << " points, in " << s.total_seconds << " s";
  return reconstruction;
}

}  // namespace salientgs
