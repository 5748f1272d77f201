#include "colmap_ext/global_sfm/rotation_averaging.h"

#include <random>

#include <gtest/gtest.h>

#include "colmap_ext/global_sfm/geometry.h"

namespace salientgs {
namespace {

// N images with random rotations, ~30 % of the pairs observed with noise,
// a fraction replaced by random rotations (outliers).
ViewGraph MakeRotationGraph(int n, double noise_deg, double outlier_fraction, std::vector<Eigen::Matrix3d>* truth) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0, 1);
  std::uniform_real_distribution<double> uniform(0, 1);
  ViewGraph graph;
  graph.groups.resize(1);
  truth->clear();
  for (int i = 0; i < n; ++i) {
    SfmImage image;
    image.image_id = i + 1;
    image.group = 0;
    image.registered = true;
    graph.images.push_back(image);
    truth->push_back(RotationExp(Eigen::Vector3d(normal(rng), normal(rng), normal(rng))));
  }
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (j != i + 1 && uniform(rng) > 0.3) continue;  // a chain keeps it connected
      ImagePair pair;
      pair.image_idx1 = i;
      pair.image_idx2 = j;
      pair.valid_rotation = true;
      pair.num_inliers = 200;
      const Eigen::Vector3d w = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)) * noise_deg * M_PI / 180.0;
      pair.rotation = RotationExp(w) * (*truth)[j] * (*truth)[i].transpose();
      if (uniform(rng) < outlier_fraction && j != i + 1) {
        pair.rotation = RotationExp(Eigen::Vector3d(normal(rng), normal(rng), normal(rng)));
      }
      graph.pairs.push_back(pair);
    }
  }
  return graph;
}

std::vector<double> AlignedErrorsDeg(const ViewGraph& graph, const std::vector<Eigen::Matrix3d>& truth) {
  // Global rotation gauge: align on image 0.
  const Eigen::Matrix3d G = graph.images[0].rotation.transpose() * truth[0];
  std::vector<double> errors;
  for (size_t i = 0; i < truth.size(); ++i) {
    errors.push_back(RotationAngle(graph.images[i].rotation * G * truth[i].transpose()) * 180.0 / M_PI);
  }
  std::sort(errors.begin(), errors.end());
  return errors;
}

TEST(RotationAveraging, ExactInputIsRecovered) {
  std::vector<Eigen::Matrix3d> truth;
  ViewGraph graph = MakeRotationGraph(60, 0.0, 0.0, &truth);
  ASSERT_TRUE(AverageRotations(RotationAveragingOptions(), &graph, nullptr));
  EXPECT_LT(AlignedErrorsDeg(graph, truth).back(), 1e-6);
}

TEST(RotationAveraging, NoiseAndOutliers) {
  std::vector<Eigen::Matrix3d> truth;
  ViewGraph graph = MakeRotationGraph(100, 0.5, 0.1, &truth);
  RotationAveragingSummary summary;
  ASSERT_TRUE(AverageRotations(RotationAveragingOptions(), &graph, &summary));
  const std::vector<double> errors = AlignedErrorsDeg(graph, truth);
  EXPECT_LT(errors[errors.size() / 2], 0.3);
  EXPECT_LT(errors.back(), 1.0);
  EXPECT_EQ(graph.NumRegistered(), 100);
}

// The dense and the sparse factorisation of the normal equations reach the
// same rotations (the graph is dense enough for the default to go dense).
TEST(RotationAveraging, DenseAndSparseSolvesAgree) {
  std::vector<Eigen::Matrix3d> truth;
  const ViewGraph input = MakeRotationGraph(100, 0.5, 0.1, &truth);
  RotationAveragingOptions options;
  ViewGraph dense = input, sparse = input;
  options.min_dense_coupling_fraction = 0;
  ASSERT_TRUE(AverageRotations(options, &dense, nullptr));
  options.min_dense_coupling_fraction = 1e9;
  ASSERT_TRUE(AverageRotations(options, &sparse, nullptr));
  double max_difference_deg = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    max_difference_deg = std::max(
        max_difference_deg,
        RotationAngle(dense.images[i].rotation * sparse.images[i].rotation.transpose()) * 180.0 / M_PI);
  }
  EXPECT_LT(max_difference_deg, 1e-6);
  EXPECT_LT(AlignedErrorsDeg(dense, truth)[truth.size() / 2], 0.3);
}

TEST(RotationAveraging, DisconnectedGraphKeepsLargestComponent) {
  std::vector<Eigen::Matrix3d> truth;
  ViewGraph graph = MakeRotationGraph(30, 0.0, 0.0, &truth);
  // Cut images 20..29 off.
  std::vector<ImagePair> kept;
  for (const ImagePair& pair : graph.pairs) {
    if ((pair.image_idx1 < 20) == (pair.image_idx2 < 20)) kept.push_back(pair);
  }
  graph.pairs = kept;
  RotationAveragingSummary summary;
  ASSERT_TRUE(AverageRotations(RotationAveragingOptions(), &graph, &summary));
  EXPECT_EQ(graph.NumRegistered(), 20);
  EXPECT_EQ(summary.num_images_dropped, 10);
}

}  // namespace
}  // namespace salientgs
