#include "colmap_ext/global_sfm/relative_pose.h"

#include <algorithm>

#include "colmap_ext/global_sfm/geometry.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

bool RelativePoseOptions::Check() const {
  CHECK_OPTION_GT(max_epipolar_error, 0.0);
  CHECK_OPTION_GE(min_num_inliers, 5);
  CHECK_OPTION_GE(max_num_selection_matches, 10);
  CHECK_OPTION_GE(refine_num_iterations, 1);
  CHECK_OPTION_GE(refine_max_num_matches, 10);
  CHECK_OPTION_GT(refine_loss_scale, 0.0);
  CHECK_OPTION_GT(refine_max_error, refine_loss_scale);
  CHECK_OPTION_GE(replace_min_support_fraction, 0.0);
  CHECK_OPTION_LE(replace_min_support_fraction, 1.0);
  return true;
}

std::vector<std::vector<Eigen::Vector3d>> ComputeBearings(const ViewGraph& graph) {
  std::vector<std::vector<Eigen::Vector3d>> bearings(graph.images.size());
#pragma omp parallel for schedule(dynamic, 4)
  for (int i = 0; i < static_cast<int>(graph.images.size()); ++i) {
    const SfmImage& image = graph.images[i];
    const CameraGroup& group = graph.groups[image.group];
    bearings[i].resize(image.undistorted.size());
    for (size_t k = 0; k < image.undistorted.size(); ++k) bearings[i][k] = group.Bearing(image.undistorted[k]);
  }
  return bearings;
}

namespace {

// Error of a match under a candidate; negative when the match does not support it.
double SupportError(const RelativePoseCandidate& c, const Eigen::Vector3d& x1, const Eigen::Vector3d& x2) {
  const Eigen::Vector3d r1 = c.rotation * x1;
  if (c.translation.squaredNorm() == 0) {
    // Pure rotation: angular distance of the rotated ray.
    return r1.cross(x2).norm();
  }
  const double e = std::abs(x2.dot(c.translation.cross(r1)));
  return RaysCheiral(r1, x2, c.translation) ? e : -1.0 - e;
}

// Supporters of a candidate among all matches of a pair.
int CountSupport(const RelativePoseCandidate& c, const ImagePair& pair,
                 const std::vector<std::vector<Eigen::Vector3d>>& bearings, double max_error) {
  int support = 0;
  for (const Eigen::Vector2i& m : pair.matches) {
    const double e = SupportError(c, bearings[pair.image_idx1][m(0)], bearings[pair.image_idx2][m(1)]);
    support += (e >= 0 && e < max_error) ? 1 : 0;
  }
  return support;
}

// Sampson distance of a match under E on the normalised image plane, and its
// derivative with respect to E: the first-order distance of (a, b) to the
// nearest match that fits E exactly. Unlike the unit-sphere error x2 . (t x R x1),
// whose scale varies with each ray's angle to the translation, it weighs every
// match by its image-plane distance, which is what the keypoint noise is.
double SampsonDistance(const Eigen::Matrix3d& E, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                       Eigen::Matrix3d* d_dE) {
  const Eigen::Vector3d p = E * a;
  const Eigen::Vector3d q = E.transpose() * b;
  const double n = b.dot(p);
  const double s2 = p(0) * p(0) + p(1) * p(1) + q(0) * q(0) + q(1) * q(1);
  if (s2 <= 1e-30) {
    if (d_dE != nullptr) d_dE->setZero();
    return 0;
  }
  const double s = std::sqrt(s2);
  if (d_dE != nullptr) {
    Eigen::Matrix3d half_ds2 = Eigen::Matrix3d::Zero();  // d(s2)/dE / 2
    half_ds2.row(0) += p(0) * a.transpose();
    half_ds2.row(1) += p(1) * a.transpose();
    half_ds2.col(0) += q(0) * b;
    half_ds2.col(1) += q(1) * b;
    *d_dE = (b * a.transpose()) / s - (n / (s2 * s)) * half_ds2;
  }
  return n / s;
}

// Bearings on the normalised image plane (z = 1); bearings at or behind the
// image plane are dropped with their partner.
void ToImagePlane(const std::vector<Eigen::Vector3d>& x1, const std::vector<Eigen::Vector3d>& x2,
                  std::vector<Eigen::Vector3d>* a, std::vector<Eigen::Vector3d>* b) {
  a->clear();
  b->clear();
  for (size_t k = 0; k < x1.size(); ++k) {
    if (x1[k](2) < 1e-6 || x2[k](2) < 1e-6) continue;
    a->push_back(x1[k] / x1[k](2));
    b->push_back(x2[k] / x2[k](2));
  }
}

double CauchySampsonCost(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, const std::vector<Eigen::Vector3d>& a,
                         const std::vector<Eigen::Vector3d>& b, double scale) {
  const Eigen::Matrix3d E = Skew(t) * R;
  double cost = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    const double u = SampsonDistance(E, a[k], b[k], nullptr) / scale;
    cost += std::log1p(u * u);
  }
  return cost;
}

// The choice among refined poses: the Cauchy cost of the Sampson distances,
// capped at that of max_error, with every match whose rays do not meet in
// front of both cameras at the cap. Counting supporters within a threshold
// instead cannot tell apart poses that fit every match within it, which a
// short baseline and a narrow field of view make common.
double PoseScore(const RelativePoseCandidate& c, const std::vector<Eigen::Vector3d>& x1,
                 const std::vector<Eigen::Vector3d>& x2, double scale, double max_error) {
  const double cap = std::log1p((max_error / scale) * (max_error / scale));
  if (c.translation.squaredNorm() == 0) return cap * static_cast<double>(x1.size());
  const Eigen::Matrix3d E = Skew(c.translation) * c.rotation;
  double score = 0;
  for (size_t k = 0; k < x1.size(); ++k) {
    if (x1[k](2) < 1e-6 || x2[k](2) < 1e-6 || !RaysCheiral(c.rotation * x1[k], x2[k], c.translation)) {
      score += cap;
      continue;
    }
    const double u = SampsonDistance(E, x1[k] / x1[k](2), x2[k] / x2[k](2), nullptr) / scale;
    score += std::min(cap, std::log1p(u * u));
  }
  return score;
}

}  // namespace

RelativePoseCandidate RefineRelativePose(const RelativePoseCandidate& start, const std::vector<Eigen::Vector3d>& x1,
                                         const std::vector<Eigen::Vector3d>& x2, double loss_scale,
                                         int num_iterations) {
  if (start.translation.squaredNorm() == 0 || x1.size() < 5) return start;
  std::vector<Eigen::Vector3d> a, b;
  ToImagePlane(x1, x2, &a, &b);
  if (a.size() < 5) return start;
  Eigen::Matrix3d R = start.rotation;
  Eigen::Vector3d t = start.translation.normalized();
  double cost = CauchySampsonCost(R, t, a, b, loss_scale);
  double lambda = 1e-4;
  for (int it = 0; it < num_iterations; ++it) {
    // Tangent basis of the unit sphere at t.
    const Eigen::Vector3d b1 = t.unitOrthogonal();
    const Eigen::Vector3d b2 = t.cross(b1);
    const Eigen::Matrix3d E = Skew(t) * R;
    // dE / d(parameter): rotation R <- Exp(w) R, translation t <- normalise(t + b1 d1 + b2 d2).
    std::array<Eigen::Matrix3d, 5> dE;
    for (int k = 0; k < 3; ++k) dE[k] = Skew(t) * Skew(Eigen::Vector3d::Unit(k)) * R;
    dE[3] = Skew(b1) * R;
    dE[4] = Skew(b2) * R;
    Eigen::Matrix<double, 5, 5> H = Eigen::Matrix<double, 5, 5>::Zero();
    Eigen::Matrix<double, 5, 1> g = Eigen::Matrix<double, 5, 1>::Zero();
    Eigen::Matrix3d d_dE;
    for (size_t k = 0; k < a.size(); ++k) {
      const double r = SampsonDistance(E, a[k], b[k], &d_dE);
      Eigen::Matrix<double, 5, 1> J;
      for (int j = 0; j < 5; ++j) J(j) = d_dE.cwiseProduct(dE[j]).sum();
      const double u = r / loss_scale;
      const double w = 1.0 / (1.0 + u * u);  // IRLS weight of the Cauchy loss
      H.noalias() += w * J * J.transpose();
      g.noalias() += w * r * J;
    }
    bool improved = false;
    bool converged = false;
    for (int attempt = 0; attempt < 6 && !improved; ++attempt) {
      Eigen::Matrix<double, 5, 5> A = H;
      A.diagonal() += lambda * (H.diagonal().array() + 1e-12).matrix();
      const Eigen::Matrix<double, 5, 1> delta = A.ldlt().solve(-g);
      if (!delta.allFinite()) break;
      const Eigen::Matrix3d R_new = RotationExp(delta.head<3>()) * R;
      const Eigen::Vector3d t_new = (t + delta(3) * b1 + delta(4) * b2).normalized();
      const double cost_new = CauchySampsonCost(R_new, t_new, a, b, loss_scale);
      if (cost_new < cost) {
        improved = true;
        converged = cost - cost_new < 1e-10 * cost || delta.norm() < 1e-10;
        R = R_new;
        t = t_new;
        cost = cost_new;
        lambda = std::max(1e-8, 0.1 * lambda);
      } else {
        lambda *= 10;
      }
    }
    if (!improved || converged) break;
  }
  return {ProjectToRotation(R), t};
}

void EstimateRelativePoses(const RelativePoseOptions& options,
                           const std::vector<std::vector<Eigen::Vector3d>>& bearings, ViewGraph* graph,
                           RelativePoseSummary* summary) {
  THROW_CHECK_MSG(options.Check(), "invalid FirstOrderMapper relative pose options");
  int num_refined = 0, num_replaced = 0, num_valid = 0;
#pragma omp parallel for schedule(dynamic, 4) reduction(+ : num_refined, num_replaced, num_valid)
  for (int p = 0; p < static_cast<int>(graph->pairs.size()); ++p) {
    ImagePair& pair = graph->pairs[p];
    const int i1 = pair.image_idx1, i2 = pair.image_idx2;
    const CameraGroup& g1 = graph->groups[graph->images[i1].group];
    const CameraGroup& g2 = graph->groups[graph->images[i2].group];
    Eigen::Matrix3d K1, K2;
    K1 << g1.focal_length, 0, g1.cx, 0, g1.focal_length, g1.cy, 0, 0, 1;
    K2 << g2.focal_length, 0, g2.cx, 0, g2.focal_length, g2.cy, 0, 0, 1;
    std::vector<RelativePoseCandidate> candidates;
    if (pair.type == PairType::kEpipolar) {
      const auto four = DecomposeEssentialMatrix(K2.transpose() * pair.matrix * K1);
      candidates.assign(four.begin(), four.end());
    } else {
      candidates = DecomposeHomographyMatrix(K2.inverse() * pair.matrix * K1);
    }
    int best = -1, best_support = -1;
    // The candidate is chosen on an evenly strided subset (the four candidates
    // differ grossly), its support is then counted on all matches.
    const size_t stride = (pair.matches.size() + options.max_num_selection_matches - 1) / options.max_num_selection_matches;
    for (size_t c = 0; c < candidates.size(); ++c) {
      int support = 0;
      for (size_t k = 0; k < pair.matches.size(); k += stride) {
        const Eigen::Vector2i& m = pair.matches[k];
        const double e = SupportError(candidates[c], bearings[i1][m(0)], bearings[i2][m(1)]);
        support += (e >= 0 && e < options.max_epipolar_error) ? 1 : 0;
      }
      if (support > best_support) {
        best = static_cast<int>(c);
        best_support = support;
      }
    }
    pair.match_errors.assign(pair.matches.size(), 1.0f);
    pair.match_active.assign(pair.matches.size(), 1);
    if (best < 0) {
      pair.valid_rotation = false;
      pair.num_inliers = 0;
      continue;
    }
    RelativePoseCandidate chosen = candidates[best];
    if (options.refine) {
      // Sampson distances in pixels: the normalised plane scaled by the pair's mean focal length.
      const double focal = std::sqrt(g1.focal_length * g2.focal_length);
      const double scale = options.refine_loss_scale / focal;
      const double max_error = options.refine_max_error / focal;
      std::vector<Eigen::Vector3d> x1, x2;
      const size_t step = std::max<size_t>(1, pair.matches.size() / options.refine_max_num_matches);
      for (size_t k = 0; k < pair.matches.size(); k += step) {
        x1.push_back(bearings[i1][pair.matches[k](0)]);
        x2.push_back(bearings[i2][pair.matches[k](1)]);
      }
      const auto refine = [&](const RelativePoseCandidate& c) {
        return RefineRelativePose(c, x1, x2, scale, options.refine_num_iterations);
      };
      double score = PoseScore(chosen, x1, x2, scale, max_error);
      const RelativePoseCandidate refined = refine(chosen);
      const double refined_score = PoseScore(refined, x1, x2, scale, max_error);
      if (refined_score <= score) {
        num_refined += refined_score < score ? 1 : 0;
        chosen = refined;
        score = refined_score;
      }
      if (CountSupport(chosen, pair, bearings, options.max_epipolar_error) <
          options.replace_min_support_fraction * static_cast<double>(pair.matches.size())) {
        // Starts from the other decompositions and from the other two-view model.
        std::vector<Eigen::Vector2d> p1, p2;
        for (size_t k = 0; k < pair.matches.size(); k += step) {
          p1.push_back(graph->images[i1].undistorted[pair.matches[k](0)]);
          p2.push_back(graph->images[i2].undistorted[pair.matches[k](1)]);
        }
        std::vector<RelativePoseCandidate> starts;
        for (size_t c = 0; c < candidates.size(); ++c) {
          if (static_cast<int>(c) != best) starts.push_back(candidates[c]);
        }
        if (p1.size() >= 8) {
          if (pair.type == PairType::kEpipolar) {
            const auto others = DecomposeHomographyMatrix(
                K2.inverse() * FitHomographyIrls(p1, p2, Eigen::Matrix3d::Zero(), 3) * K1);
            starts.insert(starts.end(), others.begin(), others.end());
          } else {
            const auto others = DecomposeEssentialMatrix(
                K2.transpose() * FitFundamentalMatrixIrls(p1, p2, Eigen::Matrix3d::Zero(), 3) * K1);
            starts.insert(starts.end(), others.begin(), others.end());
          }
        }
        bool replaced = false;
        for (const RelativePoseCandidate& start : starts) {
          if (!start.rotation.allFinite() || !start.translation.allFinite()) continue;
          const RelativePoseCandidate c = refine(start);
          const double s = PoseScore(c, x1, x2, scale, max_error);
          if (s < score) {
            score = s;
            chosen = c;
            replaced = true;
          }
        }
        num_replaced += replaced ? 1 : 0;
      }
    }
    pair.rotation = chosen.rotation;
    pair.translation = chosen.translation;
    pair.num_inliers = 0;
    for (size_t k = 0; k < pair.matches.size(); ++k) {
      // The keypoints are addressed at random: fetch ahead to overlap the cache misses.
      if (k + 16 < pair.matches.size()) {
        __builtin_prefetch(bearings[i1][pair.matches[k + 16](0)].data());
        __builtin_prefetch(bearings[i2][pair.matches[k + 16](1)].data());
      }
      const double e = SupportError(chosen, bearings[i1][pair.matches[k](0)], bearings[i2][pair.matches[k](1)]);
      pair.match_errors[k] = static_cast<float>(std::abs(e));
      pair.num_inliers += (e >= 0 && e < options.max_epipolar_error) ? 1 : 0;
    }
    pair.valid_rotation = pair.num_inliers >= options.min_num_inliers;
    num_valid += pair.valid_rotation ? 1 : 0;
  }
  if (summary != nullptr) {
    summary->num_pairs = static_cast<int>(graph->pairs.size());
    summary->num_valid = num_valid;
    summary->num_refined = num_refined;
    summary->num_replaced = num_replaced;
  }
}

}  // namespace salientgs
