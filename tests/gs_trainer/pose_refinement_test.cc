// Joint pose refinement: the se(3) tangent gradient and the BA term
// against finite differences, the per-view Adam (fixed view, state round
// trip), and pose recovery while training: poses of the ray-cast synthetic
// scene perturbed by ~1 deg / 2 % of the scene scale must come back at least
// 3x closer to the truth, with camera 0 untouched; the same for the focal
// length and principal point with --GsTrain.intrinsics_opt.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include "colmap_ext/synthetic/synthetic_scene.h"
#include "colmap_ext/util/logging.h"
#include "gs_trainer/pose/intrinsics_refiner.h"
#include "gs_trainer/pose/pose_refiner.h"
#include "gs_trainer/pose/se3.h"
#include "gs_trainer/render/cpu/reprojection.h"
#include "gs_trainer/train/trainer.h"
#include "tests/gs_trainer/synthetic_views.h"

namespace salientgs {
namespace {

Rigid3d RandomPose(std::mt19937* rng) {
  std::normal_distribution<double> g(0, 1);
  Eigen::Quaterniond q(g(*rng), g(*rng), g(*rng), g(*rng));
  return Rigid3d(q.normalized(), Eigen::Vector3d(g(*rng), g(*rng), g(*rng)));
}

// L(W) = <C, W> + 0.5 |W|^2 on the 3x4 view matrix: a smooth test function with known dL/dW.
double TestLoss(const Rigid3d& pose, const Eigen::Matrix<double, 3, 4>& C) {
  const Eigen::Matrix<double, 3, 4> W = pose.ToMatrix();
  return (C.cwiseProduct(W)).sum() + 0.5 * W.squaredNorm() + std::pow(W(2, 3), 3);
}

// Central differences of loss(exp(xi^) pose) in each tangent direction.
template <typename Loss>
Vector6d TangentFiniteDifferences(const Loss& loss, const Rigid3d& pose, double h = 1e-6) {
  Vector6d d;
  for (int k = 0; k < 6; ++k) {
    Vector6d xi = Vector6d::Zero();
    xi(k) = h;
    const double plus = loss(ExpSe3(xi) * pose);
    xi(k) = -h;
    d(k) = (plus - loss(ExpSe3(xi) * pose)) / (2 * h);
  }
  return d;
}

TEST(Se3, TangentGradientMatchesFiniteDifferences) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    const Rigid3d pose = RandomPose(&rng);
    const Eigen::Matrix<double, 3, 4> C = Eigen::Matrix<double, 3, 4>::Random();
    const Eigen::Matrix<double, 3, 4> W = pose.ToMatrix();
    std::array<float, 16> v_viewmat{};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) v_viewmat[r * 4 + c] = static_cast<float>(C(r, c) + W(r, c) + (r == 2 && c == 3 ? 3 * W(2, 3) * W(2, 3) : 0));
    const Vector6d g = ViewMatrixGradientToTangent(v_viewmat, pose);
    const Vector6d fd = TangentFiniteDifferences([&](const Rigid3d& p) { return TestLoss(p, C); }, pose);
    for (int k = 0; k < 6; ++k)
      EXPECT_NEAR(g(k), fd(k), 1e-4 * std::max(1.0, std::abs(g(k)))) << "component " << k;
  }
}

TEST(Se3, ExpIsARigidMotionWithTheGivenTangent) {
  Vector6d xi;
  xi << 0.1, -0.2, 0.3, 0.02, -0.01, 0.03;
  const Rigid3d T = ExpSe3(xi);
  EXPECT_NEAR(Eigen::AngleAxisd(T.rotation).angle(), xi.tail<3>().norm(), 1e-12);
  EXPECT_TRUE(ExpSe3(Vector6d::Zero()).ToMatrix().isApprox(Rigid3d().ToMatrix()));
  // First order: exp(h xi) x ~ x + h (rho + omega x x).
  const Eigen::Vector3d x(0.5, -1, 2);
  const double h = 1e-5;
  const Eigen::Vector3d moved = ExpSe3(h * xi) * x;
  EXPECT_TRUE(((moved - x) / h).isApprox(xi.head<3>() + xi.tail<3>().cross(x), 1e-4));
}

// The BA term with each penalty: pose, intrinsics and track-point gradients against finite differences.
class ReprojectionLossTest : public ::testing::TestWithParam<ReprojectionLossType> {};

TEST_P(ReprojectionLossTest, GradientsMatchFiniteDifferencesAndZeroAtTruth) {
  const ReprojectionLossType type = GetParam();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  const Rigid3d truth(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, 0).normalized())),
                      Eigen::Vector3d(0.1, -0.2, 4));
  RenderCamera cam;
  cam.fx = 300; cam.fy = 310; cam.cx = 160; cam.cy = 120; cam.width = 320; cam.height = 240;
  std::vector<ReprojectionObservation> obs;
  std::vector<double> points;
  for (int j = 0; j < 50; ++j) {
    const Eigen::Vector3d X(u(rng), u(rng), u(rng));
    const Eigen::Vector3d p = truth * X;
    ReprojectionObservation o;
    o.x = static_cast<float>(cam.fx * p.x() / p.z() + cam.cx);
    o.y = static_cast<float>(cam.fy * p.y() / p.z() + cam.cy);
    o.point = j;
    obs.push_back(o);
    points.insert(points.end(), {X.x(), X.y(), X.z()});
  }
  points.insert(points.end(), {0.0, 0.0, 1.0});  // a point no observation refers to
  // `intrinsics`: offsets added to (fx, fy, cx, cy).
  auto loss_at = [&](const Rigid3d& pose, std::array<double, 16>* grad, const std::array<double, 4>& intrinsics = {},
                     std::array<double, 4>* intrinsics_grad = nullptr, const std::vector<double>* at_points = nullptr,
                     std::vector<double>* points_grad = nullptr) {
    const Eigen::Matrix<double, 3, 4> m = pose.ToMatrix();
    cpu::CameraT<double> ct = cpu::CameraT<double>::From(WithPose(cam, pose));
    ct.R = m.leftCols<3>();  // full double precision for the finite differences
    ct.t = m.col(3);
    ct.fx += intrinsics[0];
    ct.fy += intrinsics[1];
    ct.cx += intrinsics[2];
    ct.cy += intrinsics[3];
    cpu::CameraGrad<double> g;
    if (points_grad) points_grad->assign(points.size(), 0.0);
    const cpu::ReprojectionResult r = cpu::ReprojectionLoss<double>(ct, obs, at_points ? *at_points : points, 1.0, type,
                                                                    1.0, &g, points_grad);
    if (grad) *grad = g.viewmat;
    if (intrinsics_grad) *intrinsics_grad = g.intrinsics;
    return r.mean_penalty;
  };
  // Float observations (+ the 1e-2 px smoothing of l2).
  EXPECT_LT(loss_at(truth, nullptr), type == ReprojectionLossType::kL2 ? 0.02 : 1e-6);
  Vector6d off;
  off << 0.02, -0.01, 0.03, 0.01, 0.005, -0.008;
  const Rigid3d pose = ExpSe3(off) * truth;
  std::array<double, 16> g;
  const double l0 = loss_at(pose, &g);
  EXPECT_GT(l0, 1.0);
  std::array<float, 16> gf;
  for (int i = 0; i < 16; ++i) gf[i] = static_cast<float>(g[i]);
  const Vector6d tangent = ViewMatrixGradientToTangent(gf, pose);
  const Vector6d fd = TangentFiniteDifferences([&](const Rigid3d& p) { return loss_at(p, nullptr); }, pose);
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(tangent(k), fd(k), 1e-3 * std::max(1.0, std::abs(tangent(k)))) << k;

  // Intrinsics, at an offset from the truth (fx, fy, cx, cy).
  const std::array<double, 4> offset = {3.0, -2.0, 1.5, -0.5};
  std::array<double, 4> gk;
  loss_at(truth, nullptr, offset, &gk);
  for (int k = 0; k < 4; ++k) {
    const double h = 1e-5;
    std::array<double, 4> plus = offset, minus = offset;
    plus[k] += h;
    minus[k] -= h;
    const double fd_k = (loss_at(truth, nullptr, plus) - loss_at(truth, nullptr, minus)) / (2 * h);
    EXPECT_GT(std::abs(fd_k), 1e-4) << "intrinsic " << k << ": the check would be vacuous";
    EXPECT_NEAR(gk[k], fd_k, 1e-4 * std::max(1.0, std::abs(fd_k))) << "intrinsic " << k;
  }

  // Track points, at the perturbed pose (residuals of a few px: both Huber regimes).
  std::vector<double> gp;
  loss_at(pose, nullptr, {}, nullptr, nullptr, &gp);
  int checked = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double h = 1e-6;
    std::vector<double> plus = points, minus = points;
    plus[i] += h;
    minus[i] -= h;
    const double fd_i = (loss_at(pose, nullptr, {}, nullptr, &plus) - loss_at(pose, nullptr, {}, nullptr, &minus)) / (2 * h);
    EXPECT_NEAR(gp[i], fd_i, 1e-4 * std::max(1.0, std::abs(fd_i))) << "point coordinate " << i;
    checked += std::abs(fd_i) > 1e-3 ? 1 : 0;
  }
  EXPECT_GT(checked, 100) << "the point check would be vacuous";
  for (int c = 0; c < 3; ++c) EXPECT_EQ(gp[3 * 50 + c], 0.0);  // the unobserved point
}

INSTANTIATE_TEST_SUITE_P(Penalties, ReprojectionLossTest,
                         ::testing::Values(ReprojectionLossType::kL2, ReprojectionLossType::kHuber));

TEST(ReprojectionLoss, HuberIsQuadraticInsideAndLinearOutsideItsWidth) {
  for (const double r : {0.3, -0.9}) EXPECT_DOUBLE_EQ(cpu::ReprojectionPenalty<double>(ReprojectionLossType::kHuber, 1.0, r, 0.0), 0.5 * r * r);
  EXPECT_DOUBLE_EQ(cpu::ReprojectionPenalty<double>(ReprojectionLossType::kHuber, 1.0, 3.0, -2.0), (3.0 - 0.5) + (2.0 - 0.5));
  EXPECT_DOUBLE_EQ(cpu::ReprojectionPenalty<double>(ReprojectionLossType::kHuber, 2.0, 3.0, 0.0), 2.0 * (3.0 - 1.0));
  EXPECT_NEAR(cpu::ReprojectionPenalty<double>(ReprojectionLossType::kL2, 1.0, 3.0, 4.0), 5.0, 1e-4);
}

TEST(PoseRefiner, FixedViewNeverMovesAndStateRoundTrips) {
  std::mt19937 rng(7);
  std::vector<Rigid3d> poses = {RandomPose(&rng), RandomPose(&rng), RandomPose(&rng)};
  PoseRefinerOptions o;
  o.fixed_view = 0;
  PoseRefiner refiner(poses, o);
  // A linear loss L(W) = <C, W>: one step must lower it, and move by about the lr (Adam's first step).
  std::array<float, 16> g{};
  Eigen::Matrix<double, 3, 4> C = Eigen::Matrix<double, 3, 4>::Random();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) g[r * 4 + c] = static_cast<float>(C(r, c));
  EXPECT_TRUE(refiner.Step(0, g, 1.0).empty());
  EXPECT_EQ(refiner.Step(1, g, 1.0), std::vector<int>{1});
  EXPECT_TRUE(refiner.Pose(0).ToMatrix() == poses[0].ToMatrix());
  EXPECT_LT(C.cwiseProduct(refiner.Pose(1).ToMatrix()).sum(), C.cwiseProduct(poses[1].ToMatrix()).sum());
  EXPECT_NEAR(refiner.RotationChangeDeg(1), std::sqrt(3.0) * o.rotation_lr * 180 / M_PI, 1e-6);
  EXPECT_FALSE(refiner.Moved(2));
  EXPECT_TRUE(refiner.Moved(1));
  const std::vector<double> state = refiner.State();
  PoseRefiner other(poses, o);
  other.RestoreState(state);
  EXPECT_TRUE(other.Pose(1).ToMatrix().isApprox(refiner.Pose(1).ToMatrix(), 1e-15));
  refiner.Step(1, g, 0.5);
  other.Step(1, g, 0.5);
  EXPECT_EQ(other.State(), refiner.State());
  PoseRefiner fewer({poses[0]}, o);
  EXPECT_THROW(fewer.RestoreState(state), Error);
}

TEST(PoseRefiner, SharedOptimiserKeepsMovingEveryViewWithItsMomentum) {
  std::mt19937 rng(8);
  const std::vector<Rigid3d> poses = {RandomPose(&rng), RandomPose(&rng), RandomPose(&rng)};
  std::array<float, 16> g{};
  Eigen::Matrix<double, 3, 4> C = Eigen::Matrix<double, 3, 4>::Random();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) g[r * 4 + c] = static_cast<float>(C(r, c));
  PoseRefinerOptions o;
  o.fixed_view = 0;
  o.shared = true;
  PoseRefiner shared(poses, o);
  o.shared = false;
  PoseRefiner per_view(poses, o);
  // View 1 gets a gradient, then view 2 does: the shared optimiser moves view 1 again, by
  // lr * m_hat / sqrt(v_hat) of its decayed moments (t = 2: 0.09 g / 0.19 over sqrt(0.000999 g^2 / 0.001999)),
  // and never the fixed view 0.
  EXPECT_EQ(shared.Step(1, g, 1.0), std::vector<int>{1});
  const double first = shared.RotationChangeDeg(1);
  EXPECT_EQ(shared.Step(2, g, 1.0), (std::vector<int>{1, 2}));
  const double factor = (0.09 / 0.19) / std::sqrt(0.000999 / (1 - 0.999 * 0.999));
  EXPECT_NEAR(shared.RotationChangeDeg(1), first * (1 + factor), 1e-6 * first);
  EXPECT_TRUE(shared.Pose(0).ToMatrix() == poses[0].ToMatrix());
  EXPECT_EQ(per_view.Step(1, g, 1.0), std::vector<int>{1});
  EXPECT_EQ(per_view.Step(2, g, 1.0), std::vector<int>{2});
  EXPECT_NEAR(per_view.RotationChangeDeg(1), first, 1e-12);
  // The state round trip carries the shared moments.
  PoseRefinerOptions so = o;
  so.shared = true;
  PoseRefiner other(poses, so);
  other.RestoreState(shared.State());
  shared.Step(1, g, 0.5);
  other.Step(1, g, 0.5);
  EXPECT_EQ(other.State(), shared.State());
}

// --- Pose recovery on the ray-cast scene -----------------------------------------------------

struct PoseErrors {
  double median_rotation_deg = 0, median_center = 0;
};

PoseErrors Errors(const std::vector<Rigid3d>& poses, const std::vector<Rigid3d>& truth) {
  std::vector<double> rot, center;
  for (size_t i = 1; i < poses.size(); ++i) {  // view 0 is the fixed gauge
    rot.push_back(Eigen::AngleAxisd(poses[i].rotation * truth[i].rotation.conjugate()).angle() * 180 / M_PI);
    center.push_back((poses[i].Center() - truth[i].Center()).norm());
  }
  std::nth_element(rot.begin(), rot.begin() + rot.size() / 2, rot.end());
  std::nth_element(center.begin(), center.begin() + center.size() / 2, center.end());
  return {rot[rot.size() / 2], center[center.size() / 2]};
}

// The ray-cast scene both recovery tests train on, and their short schedule.
SyntheticScene RecoveryScene() {
  SyntheticSceneOptions so;
  so.num_views = 12;
  so.width = 96;
  so.height = 72;
  so.num_points = 1500;
  so.ring_radius = 3.0;
  so.camera_height = 5.0;
  so.height_variation = 0.2;
  so.seed = 4;
  return SynthesizeScene(so);
}

// The pose protocols under test: this project's first one and the released reference's.
struct RecoveryCase {
  bool ba_loss;
  bool released;  // shared optimiser, free track points, Huber; else per-view, fixed points, l2
  std::string Name() const {
    return std::string(ba_loss ? "WithBa" : "PhotometricOnly") + (released ? "Released" : "PerView");
  }
};

GsTrainOptions RecoveryOptions(const RecoveryCase& c) {
  GsTrainOptions options;
  options.device = BackendDevice::kCpu;
  options.iterations = 600;
  options.cap_max = 4000;
  options.refine_start = 50;
  options.refine_every = 50;
  options.refine_stop = 500;
  options.sh_degree = 1;
  options.sh_degree_interval = 200;
  options.log_every = 100;
  options.checkpoint_every = 0;
  options.importance_guidance = false;  // not under test here
  // A short run (50 steps per view) from a large error: a large pose lr from iteration 0.
  options.pose_opt_start = 0;
  options.pose_lr = 1e-2;
  options.pose_lr_final = 1e-3;
  options.ba_loss = c.ba_loss;
  options.pose_optimizer = c.released ? PoseOptimizerKind::kShared : PoseOptimizerKind::kPerView;
  // A shared optimiser keeps moving each view with its momentum between that view's gradients
  // (about 1 / (1 - beta1) = 10 steps' worth per gradient): a proportionally smaller lr.
  if (c.released) {
    options.pose_lr /= 5;
    options.pose_lr_final /= 5;
  }
  options.ba_points = c.released ? TrackPointMode::kFree : TrackPointMode::kFixed;
  options.ba_robust = c.released ? ReprojectionLossType::kHuber : ReprojectionLossType::kL2;
  return options;
}

class PoseRecovery : public ::testing::TestWithParam<RecoveryCase> {};

TEST_P(PoseRecovery, JointTrainingUndoesPosePerturbations) {
  const bool ba_loss = GetParam().ba_loss;
  const SyntheticScene synth = RecoveryScene();

  // Perturb every pose but the first by 1 deg about a random axis and 2 % of the scene scale.
  Reconstruction perturbed = synth.ground_truth;
  std::vector<Rigid3d> truth;
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0, 1);
  double scale = 0;
  for (size_t i = 0; i < synth.views.size(); ++i)
    scale = std::max(scale, synth.ground_truth.GetImage(static_cast<image_t>(i + 1)).ProjectionCenter().norm());
  for (size_t i = 0; i < synth.views.size(); ++i) {
    Image& image = perturbed.GetImage(static_cast<image_t>(i + 1));
    truth.push_back(image.cam_from_world);
    if (i == 0) continue;
    const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const Eigen::Vector3d shift = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized() * 0.02 * scale;
    const Eigen::Vector3d center = image.ProjectionCenter() + shift;
    image.cam_from_world.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 180, axis)) * image.cam_from_world.rotation;
    image.cam_from_world.translation = -(image.cam_from_world.rotation * center);
  }
  SceneLoadOptions load;
  const std::vector<TrainingView> views = testing::SyntheticTrainingViews(synth, perturbed, load);
  const TrainingScene scene = AssembleTrainingScene(perturbed, views, load);
  ASSERT_EQ(scene.train[0].name, synth.views[0].name);  // view 0 (by name) is the gauge
  ASSERT_GT(scene.train[1].observations.size(), 100u);

  const GsTrainOptions options = RecoveryOptions(GetParam());
  GsTrainer trainer(options, &scene, CreateBackend(BackendDevice::kCpu));
  trainer.Initialize();
  std::vector<Rigid3d> before;
  for (size_t i = 0; i < scene.train.size(); ++i) before.push_back(trainer.TrainingPose(static_cast<int>(i)));
  trainer.TrainUntil(options.iterations);
  std::vector<Rigid3d> after;
  for (size_t i = 0; i < scene.train.size(); ++i) after.push_back(trainer.TrainingPose(static_cast<int>(i)));

  const PoseErrors e0 = Errors(before, truth), e1 = Errors(after, truth);
  std::cout << GetParam().Name() << ": median rotation error "
            << e0.median_rotation_deg << " -> " << e1.median_rotation_deg << " deg, centre " << e0.median_center
            << " -> " << e1.median_center << " (scene scale " << scale << ")" << std::endl;
  EXPECT_NEAR(e0.median_rotation_deg, 1.0, 0.01);
  // 3x for the BA term on fixed points; free track points can follow the perturbed cameras part
  // of the way, so the released protocol is held to 2.5x (rotation / centre, measured here:
  // per view 5.7x / 6.0x with BA, 4.5x / 3.1x without; released 3.8x / 2.6x with, 3.2x / 2.3x without).
  const double factor = ba_loss ? (GetParam().released ? 2.5 : 3.0) : 2.0;
  EXPECT_LT(e1.median_rotation_deg, e0.median_rotation_deg / factor);
  EXPECT_LT(e1.median_center, e0.median_center / factor);
  // Camera 0 is the gauge: bit-identical.
  EXPECT_TRUE(trainer.training_cameras()[0].cam_from_world == scene.train[0].camera.cam_from_world);
  // Free track points move with the BA term; fixed ones (or no BA term) never do.
  const std::vector<Eigen::Vector3d> points = trainer.TrackPoints();
  ASSERT_EQ(points.size(), scene.points.size());
  int moved = 0;
  for (size_t i = 0; i < points.size(); ++i) moved += points[i] != scene.points[i];
  if (ba_loss && GetParam().released) {
    EXPECT_GT(moved, static_cast<int>(points.size() / 2));
  } else {
    EXPECT_EQ(moved, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Protocols, PoseRecovery,
                         ::testing::Values(RecoveryCase{true, false}, RecoveryCase{false, false}, RecoveryCase{true, true},
                                           RecoveryCase{false, true}),
                         [](const ::testing::TestParamInfo<RecoveryCase>& p) { return p.param.Name(); });

TEST(IntrinsicsRefiner, ViewsOfOneCameraShareItsStepsAndStateRoundTrips) {
  // Views 0 and 2 use camera 0, view 1 camera 1.
  IntrinsicsRefinerOptions o;
  o.focal_lr = 1e-3;
  o.principal_point_lr = 0.1;
  const PinholeIntrinsics k0{100, 110, 50, 40}, k1{200, 200, 64, 48};
  IntrinsicsRefiner refiner({0, 1, 0}, {k0, k1}, o);
  EXPECT_EQ(refiner.CameraOfView(2), 0);
  EXPECT_FALSE(refiner.Step(0, {1, 1, 1, 1}, 0.0));  // lr scale 0: no step
  // L = fx + fy + cx - cy: the first Adam step moves every parameter by its lr against the gradient.
  ASSERT_TRUE(refiner.Step(2, {1, 1, 1, -1}, 1.0));
  const PinholeIntrinsics a = refiner.Intrinsics(0);
  EXPECT_NEAR(a.fx, k0.fx * std::exp(-1e-3), 1e-9);
  EXPECT_NEAR(a.fy, k0.fy * std::exp(-1e-3), 1e-9);  // one focal scale: the aspect ratio is kept
  EXPECT_NEAR(a.cx, k0.cx - 0.1, 1e-9);
  EXPECT_NEAR(a.cy, k0.cy + 0.1, 1e-9);
  const PinholeIntrinsics b = refiner.Intrinsics(1);  // the other camera is untouched
  EXPECT_EQ(b.fx, k1.fx);
  EXPECT_EQ(b.cx, k1.cx);
  EXPECT_FALSE(refiner.Step(1, {std::nanf(""), 0, 0, 0}, 1.0));  // a non-finite gradient is skipped
  EXPECT_EQ(refiner.Intrinsics(1).fx, k1.fx);

  IntrinsicsRefiner other({0, 1, 0}, {k0, k1}, o);
  other.RestoreState(refiner.State());
  EXPECT_EQ(other.State(), refiner.State());
  EXPECT_EQ(other.Intrinsics(0).cx, a.cx);
  IntrinsicsRefiner fewer({0}, {k0}, o);
  EXPECT_THROW(fewer.RestoreState(refiner.State()), Error);
  EXPECT_THROW(IntrinsicsRefiner({0, 2}, {k0, k1}, o), Error);  // a view of a missing camera
}

// The first-order failure mode: the principal point held at the image centre and the focal
// length off, poses right. Joint training with --GsTrain.intrinsics_opt must bring both back.
class IntrinsicsRecovery : public ::testing::TestWithParam<bool> {};

TEST_P(IntrinsicsRecovery, JointTrainingUndoesIntrinsicsErrors) {
  const bool ba_loss = GetParam();
  const SyntheticScene synth = RecoveryScene();
  Reconstruction perturbed = synth.ground_truth;
  ASSERT_EQ(perturbed.NumCameras(), 1u);
  Camera& camera = perturbed.GetCamera(perturbed.Cameras().begin()->first);
  const Camera truth = camera;
  ASSERT_TRUE(camera.IsPinhole());
  const Eigen::Vector3d true_k(truth.MeanFocalLength(), truth.PrincipalPointX(), truth.PrincipalPointY());
  // 3 % focal, (2, -1.5) px principal point at 96x72 (f = 83 px: ~1.4 deg of view direction).
  camera.params = camera.model_id == CameraModelId::kSimplePinhole
                      ? std::vector<double>{true_k(0) * 1.03, true_k(1) + 2.0, true_k(2) - 1.5}
                      : std::vector<double>{true_k(0) * 1.03, true_k(0) * 1.03, true_k(1) + 2.0, true_k(2) - 1.5};
  SceneLoadOptions load;
  load.eval = true;  // held-out views share the camera: they must see its refined intrinsics
  const std::vector<TrainingView> views = testing::SyntheticTrainingViews(synth, perturbed, load);
  const TrainingScene scene = AssembleTrainingScene(perturbed, views, load);
  ASSERT_FALSE(scene.test.empty());

  GsTrainOptions options = RecoveryOptions({ba_loss, /*released=*/false});
  options.pose_gauge = PoseGauge::kFirstTrain;  // the measured setting: the first training view fixed
  options.test_pose_fit = HeldOutPoseFit::kAfter;
  options.intrinsics_opt = true;
  options.focal_lr = 1e-3;
  options.principal_point_lr = 0.05;
  GsTrainer trainer(options, &scene, CreateBackend(BackendDevice::kCpu));
  trainer.Initialize();
  trainer.TrainUntil(options.iterations);
  ASSERT_NE(trainer.intrinsics_refiner(), nullptr);
  ASSERT_EQ(trainer.intrinsics_refiner()->NumCameras(), 1);
  const PinholeIntrinsics k = trainer.intrinsics_refiner()->Intrinsics(0);
  const double focal_error0 = 0.03, focal_error1 = std::abs(0.5 * (k.fx + k.fy) / true_k(0) - 1);
  const double pp_error0 = std::hypot(2.0, 1.5), pp_error1 = std::hypot(k.cx - true_k(1), k.cy - true_k(2));
  std::vector<Rigid3d> poses, truth_poses;
  for (size_t i = 0; i < scene.train.size(); ++i) {
    poses.push_back(trainer.TrainingPose(static_cast<int>(i)));
    truth_poses.push_back(synth.ground_truth.GetImage(scene.train[i].image_id).cam_from_world);
  }
  const PoseErrors pose_errors = Errors(poses, truth_poses);
  std::cout << (ba_loss ? "photometric + BA" : "photometric only") << ": focal error " << focal_error0 << " -> "
            << focal_error1 << ", principal point error " << pp_error0 << " -> " << pp_error1
            << " px, median rotation error 0 -> " << pose_errors.median_rotation_deg << " deg" << std::endl;
  // 3x with the BA term (measured: 6.7x focal, 36x principal point); photometric only has the
  // focal length / depth ambiguity of a short run to fight (measured: 2.4x, 14x).
  const double factor = ba_loss ? 3.0 : 2.0;
  EXPECT_LT(focal_error1, focal_error0 / factor);
  EXPECT_LT(pp_error1, pp_error0 / factor);
  // Every training view sees the refined intrinsics.
  for (const RenderCamera& c : trainer.training_cameras()) EXPECT_EQ(c.cx, static_cast<float>(k.cx));
  // Held-out views are rendered with the refined intrinsics: better than with the input's.
  const std::vector<ViewMetrics> held_out = trainer.Evaluate(scene.test, "");
  RenderOutput input_render;
  trainer.backend()->Render(scene.test[0].camera, options.sh_degree, options.BackgroundColor(), &input_render);
  const double input_psnr = ComputePsnr(input_render.rgb, scene.test[0].rgb);
  std::cout << "held-out PSNR with the input intrinsics " << input_psnr << " dB, refined " << held_out[0].psnr
            << " dB" << std::endl;
  EXPECT_GT(held_out[0].psnr, input_psnr + 1.0);
}

INSTANTIATE_TEST_SUITE_P(Losses, IntrinsicsRecovery, ::testing::Values(true, false),
                         [](const ::testing::TestParamInfo<bool>& p) { return p.param ? "WithBa" : "PhotometricOnly"; });

}  // namespace
}  // namespace salientgs
