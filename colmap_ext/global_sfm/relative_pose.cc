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

// Robust cost sum rho(r) of the Cauchy loss at scale s.
double CauchyCost(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, const std::vector<Eigen::Vector3d>& x1,
                  const std::vector<Eigen::Vector3d>& x2, double s) {
  double cost = 0;
  for (size_t k = 0; k < x1.size(); ++k) {
    const double r = x2[k].dot(t.cross(R * x1[k])) / s;
    cost += std::log1p(r * r);
  }
  return cost;
}

}  // namespace

RelativePoseCandidate RefineRelativePose(const RelativePoseCandidate& start, const std::vector<Eigen::Vector3d>& x1,
                                         const std::vector<Eigen::Vector3d>& x2, double loss_scale,
                                         int num_iterations) {
  if (start.translation.squaredNorm() == 0 || x1.size() < 5) return start;
  Eigen::Matrix3d R = start.rotation;
  Eigen::Vector3d t = start.translation.normalized();
  double cost = CauchyCost(R, t, x1, x2, loss_scale);
  double lambda = 1e-4;
  for (int it = 0; it < num_iterations; ++it) {
    // Tangent basis of the unit sphere at t.
    Eigen::Vector3d b1 = t.unitOrthogonal();
    const Eigen::Vector3d b2 = t.cross(b1);
    Eigen::Matrix<double, 5, 5> H = Eigen::Matrix<double, 5, 5>::Zero();
    Eigen::Matrix<double, 5, 1> g = Eigen::Matrix<double, 5, 1>::Zero();
    for (size_t k = 0; k < x1.size(); ++k) {
      const Eigen::Vector3d y = R * x1[k];
      const double r = x2[k].dot(t.cross(y));
      // Rotation update R <- Exp(w) R, translation t <- normalise(t + b1 d1 + b2 d2).
      Eigen::Matrix<double, 5, 1> J;
      J.head<3>() = t.dot(y) * x2[k] - x2[k].dot(y) * t;
      const Eigen::Vector3d dt = y.cross(x2[k]);
      J(3) = b1.dot(dt);
      J(4) = b2.dot(dt);
      const double u = r / loss_scale;
      const double w = 1.0 / (1.0 + u * u);  // IRLS weight of the Cauchy loss
      H.noalias() += w * J * J.transpose();
      g.noalias() += w * r * J;
    }
    bool improved = false;
    for (int attempt = 0; attempt < 6 && !improved; ++attempt) {
      Eigen::Matrix<double, 5, 5> A = H;
      A.diagonal() += lambda * (H.diagonal().array() + 1e-12).matrix();
      const Eigen::Matrix<double, 5, 1> delta = A.ldlt().solve(-g);
      if (!delta.allFinite()) break;
      const Eigen::Matrix3d R_new = RotationExp(delta.head<3>()) * R;
      const Eigen::Vector3d t_new = (t + delta(3) * b1 + delta(4) * b2).normalized();
      const double cost_new = CauchyCost(R_new, t_new, x1, x2, loss_scale);
      if (cost_new < cost) {
        improved = true;
        const bool converged = cost - cost_new < 1e-9 * cost;
        R = R_new;
        t = t_new;
        cost = cost_new;
        lambda = std::max(1e-8, 0.1 * lambda);
        if (converged) it = num_iterations;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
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
      const double max_error = options.max_epipolar_error;
      std::vector<Eigen::Vector3d> x1, x2;
      const size_t step = std::max<size_t>(1, pair.matches.size() / options.refine_max_num_matches);
      for (size_t k = 0; k < pair.matches.size(); k += step) {
        x1.push_back(bearings[i1][pair.matches[k](0)]);
        x2.push_back(bearings[i2][pair.matches[k](1)]);
      }
      const auto refine = [&](const RelativePoseCandidate& c) {
        return RefineRelativePose(c, x1, x2, options.refine_loss_scale, options.refine_num_iterations);
      };
      int support = CountSupport(chosen, pair, bearings, max_error);
      const RelativePoseCandidate refined = refine(chosen);
      const int refined_support = CountSupport(refined, pair, bearings, max_error);
      if (refined_support >= support) {
        num_refined += refined_support > support ? 1 : 0;
        chosen = refined;
        support = refined_support;
      }
      if (support < options.replace_min_support_fraction * static_cast<double>(pair.matches.size())) {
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
          const int s = CountSupport(c, pair, bearings, max_error);
          if (s > support) {
            support = s;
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
