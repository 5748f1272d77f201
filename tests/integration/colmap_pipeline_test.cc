// Real-binary integration: COLMAP 3.8 runs on our rendered synthetic scene;
// our database and model readers/writers and our camera model must agree with
// COLMAP byte for byte / to the printed digit, and COLMAP's poses must agree
// with the generator's ground truth after a similarity alignment.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <set>

#include "colmap_ext/io/database.h"
#include "colmap_ext/io/model_io.h"
#include "colmap_ext/matching/sift_matcher.h"
#include "colmap_ext/retrieval/fv_mst_matching.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/controllers/colmap_runner.h"
#include "colmap_ext/synthetic/synthetic_database.h"
#include "tests/integration/colmap_pipeline_fixture.h"
#include "tests/integration/pose_alignment.h"

namespace salientgs {
namespace testing {
namespace {

#define GET_RUN_OR_SKIP(run)                            \
  std::string skip_reason;                              \
  const ColmapPipelineRun* run = nullptr;               \
  ASSERT_NO_THROW(run = GetColmapPipelineRun(&skip_reason)); \
  if (run == nullptr) GTEST_SKIP() << skip_reason

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Mean reprojection error of one point's track under our camera model.
double TrackError(const Reconstruction& model, const Point3D& point) {
  double sum = 0;
  for (const TrackElement& e : point.track) {
    const Image& image = model.GetImage(e.image_id);
    const auto xy = model.GetCamera(image.camera_id).ProjectPoint(image.cam_from_world * point.xyz);
    sum += xy ? (*xy - image.points2D[e.point2D_idx].xy).norm() : 1e9;
  }
  return sum / point.track.size();
}

TEST(ColmapPipeline, DatabaseCountsMatchTheExtractorAndGeometriesHold) {
  GET_RUN_OR_SKIP(run);
  Database database(run->database_path, /*create=*/false);
  EXPECT_EQ(database.NumCameras(), 1u);
  EXPECT_EQ(run->extracted_cameras, 1u);
  EXPECT_EQ(database.NumImages(), static_cast<size_t>(run->options.num_views));
  ASSERT_EQ(run->extracted_features.size(), static_cast<size_t>(run->options.num_views));
  size_t total = 0;
  std::map<image_t, size_t> num_keypoints;
  for (const Image& image : database.ReadAllImages()) {
    const size_t k = database.ReadKeypoints(image.image_id).size();
    ASSERT_TRUE(run->extracted_features.count(image.name)) << image.name;
    EXPECT_EQ(k, run->extracted_features.at(image.name)) << image.name;
    EXPECT_EQ(static_cast<size_t>(database.ReadDescriptors(image.image_id).rows()), k);
    EXPECT_GT(k, 300u) << "too few SIFT features on " << image.name << ": the texture is too poor";
    num_keypoints[image.image_id] = k;
    total += k;
  }
  EXPECT_EQ(database.NumKeypoints(), total);
  EXPECT_EQ(database.NumDescriptors(), total);
  const Camera camera = database.ReadCamera(1);
  EXPECT_EQ(camera.model_id, CameraModelId::kSimpleRadial);
  EXPECT_TRUE(camera.has_prior_focal_length);

  // Every verified pair: valid inlier indices; x2^T F x1 ~ 0 (distance to the epipolar line),
  // or x2 ~ H x1 for the planar configurations.
  size_t verified = 0;
  std::map<int, int> configs;
  double worst_f_median = 0;
  std::vector<double> epipolar_medians, transposed_medians;
  for (const auto& [pair_id, geometry] : database.ReadTwoViewGeometries()) {
    if (geometry.inlier_matches.empty()) continue;
    ++verified;
    const auto [id1, id2] = Database::PairIdToImagePair(pair_id);
    const FeatureKeypoints kp1 = database.ReadKeypoints(id1), kp2 = database.ReadKeypoints(id2);
    std::vector<double> f_distances, h_distances, e_distances;
    const Eigen::Matrix3d K_inv = camera.CalibrationMatrix().inverse();
    for (const FeatureMatch& m : geometry.inlier_matches) {
      ASSERT_LT(m.point2D_idx1, num_keypoints[id1]);
      ASSERT_LT(m.point2D_idx2, num_keypoints[id2]);
      const Eigen::Vector3d x1(kp1[m.point2D_idx1].x, kp1[m.point2D_idx1].y, 1);
      const Eigen::Vector3d x2(kp2[m.point2D_idx2].x, kp2[m.point2D_idx2].y, 1);
      const Eigen::Vector3d line = geometry.F * x1;
      f_distances.push_back(std::abs(x2.dot(line)) / line.head<2>().norm());
      h_distances.push_back(((geometry.H * x1).hnormalized() - x2.hnormalized()).norm());
      // E in normalised coordinates (the database camera has k = 0 and the true focal).
      const Eigen::Vector3d n1 = K_inv * x1, n2 = K_inv * x2, e_line = geometry.E * n1;
      e_distances.push_back(std::abs(n2.dot(e_line)) / e_line.head<2>().norm() * camera.FocalLengthX());
    }
    const double f_median = Median(f_distances), h_median = Median(h_distances);
    switch (geometry.config) {
      // COLMAP estimates F separately (7/8-point RANSAC, 4 px Sampson threshold) and keeps the
      // inliers of E when it has more: on this near-planar scene F can be loose (median up to
      // ~4 px seen), E is tighter (~1 px, once 2.3 px between runs: extraction order varies). The
      // bound is COLMAP's own 4 px verification threshold; a transposed or swapped reading gives
      // tens of pixels.
      case TwoViewGeometryConfig::kCalibrated:
        EXPECT_LT(Median(e_distances), 4.0) << "pair " << id1 << "-" << id2;
        EXPECT_LT(f_median, 8.0) << "pair " << id1 << "-" << id2;  // F is not what chose these inliers
        break;
      case TwoViewGeometryConfig::kUncalibrated:
        EXPECT_LT(f_median, 4.0) << "pair " << id1 << "-" << id2;
        break;
      case TwoViewGeometryConfig::kPlanar:
      case TwoViewGeometryConfig::kPanoramic:
      case TwoViewGeometryConfig::kPlanarOrPanoramic:
        // The stored inliers may be the homography's (COLMAP keeps the model with most
        // inliers), and F from a near-planar set is ill-conditioned: one of them must hold.
        EXPECT_LT(std::min(f_median, h_median), 4.0) << "pair " << id1 << "-" << id2;
        break;
      default:
        ADD_FAILURE() << "pair " << id1 << "-" << id2 << " has inliers with config "
                      << static_cast<int>(geometry.config);
    }
    ++configs[static_cast<int>(geometry.config)];
    worst_f_median = std::max(worst_f_median, f_median);
    // The check discriminates: the transposed F does not fit (not per pair: for some
    // motions F is nearly skew-symmetric, then F^T fits as well; over all pairs).
    if (geometry.config == TwoViewGeometryConfig::kCalibrated ||
        geometry.config == TwoViewGeometryConfig::kUncalibrated) {
      std::vector<double> transposed;
      for (const FeatureMatch& m : geometry.inlier_matches) {
        const Eigen::Vector3d x1(kp1[m.point2D_idx1].x, kp1[m.point2D_idx1].y, 1);
        const Eigen::Vector3d x2(kp2[m.point2D_idx2].x, kp2[m.point2D_idx2].y, 1);
        const Eigen::Vector3d line = geometry.F.transpose() * x1;
        transposed.push_back(std::abs(x2.dot(line)) / line.head<2>().norm());
      }
      epipolar_medians.push_back(f_median);
      transposed_medians.push_back(Median(transposed));
    }
  }
  ASSERT_FALSE(epipolar_medians.empty());
  EXPECT_GT(Median(transposed_medians), 3 * Median(epipolar_medians) + 1.0);
  std::cout << "[ verified pairs ] " << verified << " pairs, worst median F distance " << worst_f_median
            << " px; by config:";
  for (const auto& [config, count] : configs) std::cout << " " << config << ": " << count;
  std::cout << std::endl;
  EXPECT_GE(verified, static_cast<size_t>(run->options.num_views));
}

// fv_mst_matcher's own descriptor matcher finds the exact two nearest
// neighbours (COLMAP's brute-force criteria); COLMAP 3.8's CPU matcher finds
// them approximately (FLANN kd-trees), so on real SIFT the two must agree on
// nearly every match, and ours must not find fewer.
TEST(ColmapPipeline, OurDescriptorMatcherAgreesWithColmapsRawMatches) {
  GET_RUN_OR_SKIP(run);
  Database database(run->database_path, /*create=*/false);
  const auto all = database.ReadAllMatches();
  ASSERT_EQ(all.size(), static_cast<size_t>(run->options.num_views * (run->options.num_views - 1) / 2));
  size_t num_ours = 0, num_colmap = 0, num_shared = 0;
  for (const auto& [pair_id, colmap_matches] : all) {
    const auto [id1, id2] = Database::PairIdToImagePair(pair_id);
    const FeatureMatches ours = MatchSiftDescriptors(MatchingDescriptors(database.ReadDescriptors(id1)),
                                                     MatchingDescriptors(database.ReadDescriptors(id2)),
                                                     SiftMatchingOptions());
    // As sets: the cross-checked set does not depend on the direction COLMAP
    // matched the pair in, its order does.
    std::set<std::pair<point2D_t, point2D_t>> colmap_set;
    for (const FeatureMatch& m : colmap_matches) colmap_set.emplace(m.point2D_idx1, m.point2D_idx2);
    for (const FeatureMatch& m : ours) num_shared += colmap_set.count({m.point2D_idx1, m.point2D_idx2});
    num_ours += ours.size();
    num_colmap += colmap_matches.size();
  }
  std::cout << "raw matches: ours " << num_ours << ", COLMAP " << num_colmap << ", shared " << num_shared << std::endl;
  EXPECT_GT(num_colmap, 1000u);
  EXPECT_GE(num_ours, num_colmap * 98 / 100);
  EXPECT_GE(num_shared, std::max(num_ours, num_colmap) * 93 / 100);  // measured: 95.6 %
}

// fv_mst_matcher's default path with guided matching: our descriptor matcher
// writes the raw matches and COLMAP's verification re-matches every verified
// pair under its geometry. Plain verification keeps a subset of the raw
// matches; the guided one must find inliers our raw matches lack.
TEST(ColmapPipeline, GuidedMatchingReMatchesOurRawMatchesInColmapsVerification) {
  GET_RUN_OR_SKIP(run);
  FvMstMatchingOptions options;
  options.num_neighbors = run->options.num_views;  // every pair
  std::map<bool, std::pair<size_t, size_t>> inliers;  // guided -> (all, not among the raw matches)
  for (const bool guided : {false, true}) {
    const std::string db = run->dir.File(guided ? "fv_mst_guided.db" : "fv_mst_plain.db");
    std::filesystem::copy_file(run->database_path, db, std::filesystem::copy_options::overwrite_existing);
    {
      Database database(db, /*create=*/false);
      database.ClearMatches();
      database.ClearTwoViewGeometries();
    }
    options.pair_list_path = run->dir.File(guided ? "pairs_guided.txt" : "pairs_plain.txt");
    const FvMstMatchingSummary summary = RunFvMstMatching(
        db, options, {"--SiftMatching.num_threads", "2", "--SiftMatching.guided_matching", guided ? "1" : "0"});
    EXPECT_EQ(summary.descriptor_matcher.rfind("salientgs", 0), 0u) << summary.descriptor_matcher;
    EXPECT_EQ(summary.guided_matching, guided);
    EXPECT_EQ(summary.num_pairs, run->options.num_views * (run->options.num_views - 1) / 2);
    Database database(db, /*create=*/false);
    for (const auto& [pair_id, geometry] : database.ReadTwoViewGeometries()) {
      const auto [id1, id2] = Database::PairIdToImagePair(pair_id);
      std::set<std::pair<point2D_t, point2D_t>> raw;
      for (const FeatureMatch& m : database.ReadMatches(id1, id2)) raw.emplace(m.point2D_idx1, m.point2D_idx2);
      for (const FeatureMatch& m : geometry.inlier_matches) {
        ++inliers[guided].first;
        inliers[guided].second += raw.count({m.point2D_idx1, m.point2D_idx2}) == 0;
      }
    }
  }
  std::cout << "inliers: plain " << inliers[false].first << ", guided " << inliers[true].first << " ("
            << inliers[true].second << " not among our raw matches)" << std::endl;
  EXPECT_GT(inliers[false].first, 1000u);
  EXPECT_EQ(inliers[false].second, 0u);
  EXPECT_GT(inliers[true].second, 0u);
  EXPECT_GT(inliers[true].first, inliers[false].first);
}

TEST(ColmapPipeline, AllImagesRegisteredAndOurReprojectionErrorsMatchColmap) {
  GET_RUN_OR_SKIP(run);
  const std::string model_dir = JoinPaths(run->sparse_path, "0");
  ASSERT_TRUE(ExistsDir(model_dir));
  EXPECT_FALSE(ExistsDir(JoinPaths(run->sparse_path, "1"))) << "COLMAP split the scene into several models";
  const Reconstruction model = ReadModel(model_dir);
  ASSERT_NO_THROW(model.Verify());
  EXPECT_EQ(model.NumImages(), static_cast<size_t>(run->options.num_views));
  EXPECT_GT(model.NumPoints3D(), 500u);

  // Our per-point errors equal COLMAP's stored `error` fields; each observation is within
  // the mapper's filter (4 px) and nearly all are sub-pixel.
  double sum_point_errors = 0, max_field_diff = 0;
  size_t observations = 0, subpixel = 0;
  for (const auto& [id, point] : model.Points3D()) {
    const double ours = TrackError(model, point);
    sum_point_errors += ours;
    max_field_diff = std::max(max_field_diff, std::abs(ours - point.error));
    for (const TrackElement& e : point.track) {
      const Image& image = model.GetImage(e.image_id);
      const auto xy = model.GetCamera(image.camera_id).ProjectPoint(image.cam_from_world * point.xyz);
      ASSERT_TRUE(xy.has_value());
      const double d = (*xy - image.points2D[e.point2D_idx].xy).norm();
      EXPECT_LT(d, 4.0 + 1e-6);
      subpixel += d < 1.0;
      ++observations;
    }
  }
  const double our_mean_of_points = sum_point_errors / model.NumPoints3D();
  EXPECT_LT(max_field_diff, 1e-3);
  EXPECT_GT(static_cast<double>(subpixel) / observations, 0.95);
  EXPECT_LT(model.ComputeMeanReprojectionError(), 1.0);
  EXPECT_EQ(model.ComputeNumObservations(), observations);

  std::cout << "[ reprojection ] " << model.NumPoints3D() << " points, " << observations << " observations, "
            << "mean over points " << our_mean_of_points << " px, max |ours - error field| " << max_field_diff
            << " px, sub-pixel fraction " << static_cast<double>(subpixel) / observations << std::endl;
  const auto analyzer = RunModelAnalyzer(model_dir, run->dir.File("model_analyzer_colmap.log"));
  ASSERT_TRUE(analyzer.count("Mean reprojection error"));
  EXPECT_NEAR(std::stod(analyzer.at("Mean reprojection error")), our_mean_of_points, 1e-5);
  EXPECT_EQ(std::stoul(analyzer.at("Registered images")), model.NumImages());
  EXPECT_EQ(std::stoul(analyzer.at("Points")), model.NumPoints3D());
  EXPECT_EQ(std::stoul(analyzer.at("Observations")), observations);
}

TEST(ColmapPipeline, OurWriterReproducesColmapsBinaryFilesByteForByte) {
  GET_RUN_OR_SKIP(run);
  const std::string model_dir = JoinPaths(run->sparse_path, "0");
  const Reconstruction model = ReadModelBinary(model_dir);
  const std::string out = run->dir.File("rewritten_bin");
  WriteModel(out, model, ModelFormat::kBinary);
  for (const std::string name : {"cameras.bin", "images.bin", "points3D.bin"}) {
    const std::string a = ReadBytes(JoinPaths(model_dir, name)), b = ReadBytes(JoinPaths(out, name));
    EXPECT_GT(a.size(), 0u) << name;
    EXPECT_TRUE(a == b) << name << " differs (" << a.size() << " vs " << b.size() << " bytes)";
  }
}

TEST(ColmapPipeline, ColmapReadsModelsWrittenByOurWriter) {
  GET_RUN_OR_SKIP(run);
  const Reconstruction model = ReadModel(JoinPaths(run->sparse_path, "0"));
  for (const ModelFormat format : {ModelFormat::kText, ModelFormat::kBinary}) {
    const std::string out = run->dir.File(format == ModelFormat::kText ? "ours_txt" : "ours_bin");
    WriteModelAtomically(out, model, format);
    const auto analyzer = RunModelAnalyzer(out, out + "_analyzer.log");
    ASSERT_TRUE(analyzer.count("Points")) << "model_analyzer did not print counts for " << out;
    EXPECT_EQ(std::stoul(analyzer.at("Cameras")), model.NumCameras());
    EXPECT_EQ(std::stoul(analyzer.at("Images")), model.NumImages());
    EXPECT_EQ(std::stoul(analyzer.at("Registered images")), model.NumImages());
    EXPECT_EQ(std::stoul(analyzer.at("Points")), model.NumPoints3D());
    EXPECT_EQ(std::stoul(analyzer.at("Observations")), model.ComputeNumObservations());
  }
  // The generator's ground truth (text) is a valid COLMAP model too.
  const auto gt = RunModelAnalyzer(run->dir.File("gt"), run->dir.File("gt_analyzer.log"));
  ASSERT_TRUE(gt.count("Points"));
  EXPECT_EQ(std::stoul(gt.at("Registered images")), run->scene.ground_truth.NumImages());
  EXPECT_EQ(std::stoul(gt.at("Points")), run->scene.ground_truth.NumPoints3D());
}

TEST(ColmapPipeline, MapperPosesMatchTheGroundTruthAfterSim3Alignment) {
  GET_RUN_OR_SKIP(run);
  const Reconstruction model = ReadModel(JoinPaths(run->sparse_path, "0"));
  const Reconstruction& gt = run->scene.ground_truth;
  const PoseComparison c = ComparePosesAfterSim3(model, gt);
  EXPECT_EQ(c.num_images, gt.NumImages());
  EXPECT_LT(c.max_rotation_error_deg, 0.5);
  EXPECT_LT(c.max_center_error, 0.01 * run->options.ring_radius);  // 1 % of the ring radius
  // The refined focal length stays near the truth (the prior), distortion near zero.
  const Camera& camera = model.GetCamera(model.Images().begin()->second.camera_id);
  EXPECT_NEAR(camera.FocalLengthX() / gt.GetCamera(1).FocalLengthX(), 1.0, 0.01);
  EXPECT_LT(std::abs(camera.params[3]), 0.02);
  std::cout << "[ pose vs GT ] " << c.num_images << " images, max rotation error " << c.max_rotation_error_deg
            << " deg, max centre error " << c.max_center_error << " (ring radius " << run->options.ring_radius
            << "), focal " << camera.FocalLengthX() << " vs " << gt.GetCamera(1).FocalLengthX() << std::endl;
}

// The database-level generator's output is a valid COLMAP database with correct
// conventions: COLMAP's own mapper registers everything at the true poses.
TEST(ColmapMapperOnSyntheticDatabase, RegistersAllImagesAtTheTruePoses) {
  SKIP_WITHOUT_COLMAP();
  TempDir dir;
  SyntheticDatabaseOptions options;
  options.num_images = 24;
  options.num_points = 3000;
  options.keep_probability = 0.3;
  options.prior_focal_length = true;  // CALIBRATED pairs; COLMAP still refines f and k
  const SyntheticDatabase scene = SynthesizeDatabaseFiles(options, dir.File("database.db"), "");
  CreateDirIfNotExists(dir.File("sparse"));
  ColmapRunOptions run;
  run.log_path = dir.File("mapper.log");
  RunColmapCommand("mapper",
                   {"--database_path", dir.File("database.db"), "--image_path", dir.path(), "--output_path",
                    dir.File("sparse"), "--Mapper.num_threads", "2"},
                   run);
  const Reconstruction model = ReadModel(dir.File("sparse/0"));
  EXPECT_EQ(model.NumImages(), 24u);
  const PoseComparison c = ComparePosesAfterSim3(model, scene.ground_truth);
  EXPECT_EQ(c.num_images, 24u);
  EXPECT_LT(c.max_rotation_error_deg, 0.2);
  EXPECT_LT(c.max_center_error, 0.01 * options.ring_radius);
  const Camera& camera = model.GetCamera(1);
  EXPECT_NEAR(camera.params[0], options.focal_length, 0.01 * options.focal_length);
  EXPECT_NEAR(camera.params[3], options.k1, 0.01);  // the database starts at k = 0
  std::cout << "[ synthetic database ] COLMAP mapper: " << model.NumImages() << " images, max rotation error "
            << c.max_rotation_error_deg << " deg, max centre error " << c.max_center_error << ", f "
            << camera.params[0] << ", k " << camera.params[3] << std::endl;
}

}  // namespace
}  // namespace testing
}  // namespace salientgs
