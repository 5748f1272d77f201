#include "colmap_ext/global_sfm/intrinsics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/SVD>

#include "colmap_ext/global_sfm/geometry.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

bool IntrinsicsOptions::Check() const {
  CHECK_OPTION_LT(min_alpha, max_alpha);
  CHECK_OPTION_GE(distortion_num_levels, 1);
  CHECK_OPTION_GE(distortion_num_samples, 3);
  CHECK_OPTION_GE(distortion_irls_iterations, 0);
  CHECK_OPTION_GE(max_num_search_pairs, 1);
  CHECK_OPTION_GE(max_num_search_matches, 8);
  CHECK_OPTION_GE(distortion_min_gain, 0.0);
  CHECK_OPTION_LT(distortion_min_gain, 1.0);
  CHECK_OPTION_GE(distortion_min_pair_fraction, 0.0);
  CHECK_OPTION_LE(distortion_min_pair_fraction, 1.0);
  CHECK_OPTION_GE(distortion_bound_margin, 0.0);
  CHECK_OPTION_LT(distortion_bound_margin, 0.5);
  CHECK_OPTION_GE(refit_num_iterations, 0);
  CHECK_OPTION_GE(refit_max_num_matches, 0);
  CHECK_OPTION_GT(min_fov, 0.0);
  CHECK_OPTION_LT(max_fov, 180.0);
  CHECK_OPTION_LT(min_fov, max_fov);
  CHECK_OPTION_GE(focal_num_samples, 2);
  CHECK_OPTION_GT(focal_vote_std, 0.0);
  CHECK_OPTION_GT(focal_min_pair_rise, 0.0);
  CHECK_OPTION_GE(focal_min_informative_fraction, 0.0);
  CHECK_OPTION_LE(focal_min_informative_fraction, 1.0);
  return true;
}

double PairInformation(const ViewGraph& graph, const ImagePair& pair) {
  const size_t n = pair.matches.size();
  if (n < 8) return 0.0;
  // Parallax: the median transfer error of a homography fitted to at most 100
  // evenly strided matches (what a rotation about the centre cannot explain).
  const size_t step = std::max<size_t>(1, n / 100);
  std::vector<Eigen::Vector2d> x1, x2;
  const std::vector<Eigen::Vector2d>& k1 = graph.images[pair.image_idx1].keypoints;
  const std::vector<Eigen::Vector2d>& k2 = graph.images[pair.image_idx2].keypoints;
  for (size_t m = 0; m < n; m += step) {
    x1.push_back(k1[pair.matches[m](0)]);
    x2.push_back(k2[pair.matches[m](1)]);
  }
  const Eigen::Matrix3d H = FitHomographyIrls(x1, x2, Eigen::Matrix3d::Zero(), 2);
  std::vector<double> transfer(x1.size());
  for (size_t m = 0; m < x1.size(); ++m) transfer[m] = ((H * x1[m].homogeneous()).hnormalized() - x2[m]).norm();
  std::nth_element(transfer.begin(), transfer.begin() + transfer.size() / 2, transfer.end());
  const double parallax = transfer[transfer.size() / 2];
  return std::isfinite(parallax) ? std::sqrt(static_cast<double>(n)) * parallax : 0.0;
}

std::vector<int> PairsForGroup(const ViewGraph& graph, int group, const std::vector<char>& done,
                               bool epipolar_only, int max_num_pairs, PairRanking ranking) {
  std::vector<int> pairs;
  for (int p = 0; p < static_cast<int>(graph.pairs.size()); ++p) {
    const ImagePair& pair = graph.pairs[p];
    if (epipolar_only && pair.type != PairType::kEpipolar) continue;
    const int g1 = graph.images[pair.image_idx1].group;
    const int g2 = graph.images[pair.image_idx2].group;
    if ((g1 == group && (g2 == group || done[g2])) || (g2 == group && done[g1])) pairs.push_back(p);
  }
  if (static_cast<int>(pairs.size()) > max_num_pairs && ranking == PairRanking::kMostMatches) {
    std::stable_sort(pairs.begin(), pairs.end(), [&](int a, int b) {
      return graph.pairs[a].matches.size() > graph.pairs[b].matches.size();
    });
    pairs.resize(max_num_pairs);
  } else if (static_cast<int>(pairs.size()) > max_num_pairs) {
    // Scoring every pair of a large graph costs more than the searches: score
    // an evenly strided sample of 4x the pairs needed.
    if (pairs.size() > 4 * static_cast<size_t>(max_num_pairs)) {
      std::vector<int> sample;
      const double stride = static_cast<double>(pairs.size()) / (4.0 * max_num_pairs);
      for (int k = 0; k < 4 * max_num_pairs; ++k) sample.push_back(pairs[static_cast<size_t>(k * stride)]);
      pairs.swap(sample);
    }
    std::vector<double> score(graph.pairs.size(), 0.0);
#pragma omp parallel for schedule(dynamic, 16)
    for (int q = 0; q < static_cast<int>(pairs.size()); ++q) score[pairs[q]] = PairInformation(graph, graph.pairs[pairs[q]]);
    std::stable_sort(pairs.begin(), pairs.end(), [&](int a, int b) { return score[a] > score[b]; });
    pairs.resize(max_num_pairs);
  }
  return pairs;
}

namespace {

// Golden-section search for the minimum of a unimodal f on [a, b]: num_steps
// interval reductions, one evaluation each (the surviving inner point keeps
// its value); returns the final interval's midpoint.
template <typename F>
double GoldenSectionMinimize(const F& f, double a, double b, int num_steps) {
  const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - ratio * (b - a), d = a + ratio * (b - a);
  double fc = f(c), fd = f(d);
  for (int step = 0; step < num_steps; ++step) {
    const bool last = step + 1 == num_steps;
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - ratio * (b - a);
      if (!last) fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + ratio * (b - a);
      if (!last) fd = f(d);
    }
  }
  return 0.5 * (a + b);
}

// The next group: most usable epipolar pairs given the groups already done.
int NextGroup(const ViewGraph& graph, const std::vector<char>& done) {
  int best = -1;
  size_t best_count = 0;
  for (int g = 0; g < static_cast<int>(graph.groups.size()); ++g) {
    if (done[g]) continue;
    const size_t count = PairsForGroup(graph, g, done, true, 1 << 30, PairRanking::kMostMatches).size();
    if (best < 0 || count > best_count) {
      best = g;
      best_count = count;
    }
  }
  return best;
}

// Evenly strided subset of a pair's matches.
std::vector<int> StridedMatches(size_t num_matches, int max_num) {
  std::vector<int> idxs;
  const double stride = std::max(1.0, static_cast<double>(num_matches) / max_num);
  for (double k = 0; k < num_matches; k += stride) idxs.push_back(static_cast<int>(k));
  return idxs;
}

Eigen::Vector3d DivisionUndistortNormalized(const CameraGroup& group, double alpha, const Eigen::Vector2d& xy) {
  const Eigen::Vector2d p = (xy - Eigen::Vector2d(group.cx, group.cy)) * group.norm_scale;
  return (p / (1.0 + alpha * p.squaredNorm())).homogeneous();
}

// Sum of unit-sphere epipolar errors after an (IRLS) F fit per pair, all in
// each group's normalised division space.
std::vector<double> DistortionPairScores(const ViewGraph& graph, const std::vector<int>& pairs, int group,
                                         double alpha, const IntrinsicsOptions& options) {
  std::vector<double> scores(pairs.size(), 0.0);
#pragma omp parallel for schedule(dynamic, 8)
  for (int q = 0; q < static_cast<int>(pairs.size()); ++q) {
    const ImagePair& pair = graph.pairs[pairs[q]];
    const SfmImage& image1 = graph.images[pair.image_idx1];
    const SfmImage& image2 = graph.images[pair.image_idx2];
    const CameraGroup& g1 = graph.groups[image1.group];
    const CameraGroup& g2 = graph.groups[image2.group];
    const double a1 = image1.group == group ? alpha : g1.alpha;
    const double a2 = image2.group == group ? alpha : g2.alpha;
    const std::vector<int> idxs = StridedMatches(pair.matches.size(), options.max_num_search_matches);
    EpipolarRows rows(idxs.size(), 9);
    Eigen::VectorXd norms(idxs.size());
    for (size_t k = 0; k < idxs.size(); ++k) {
      const Eigen::Vector2i& m = pair.matches[idxs[k]];
      const Eigen::Vector3d x1 = DivisionUndistortNormalized(g1, a1, image1.keypoints[m(0)]);
      const Eigen::Vector3d x2 = DivisionUndistortNormalized(g2, a2, image2.keypoints[m(1)]);
      rows.row(k) = EpipolarRow(x1, x2).transpose();
      norms(k) = x1.norm() * x2.norm();
    }
    Eigen::Matrix<double, 9, 1> f = Eigen::Matrix<double, 9, 1>::Zero();
    Eigen::VectorXd scales;  // sqrt of the IRLS weights 1 / (|e| + 1e-4)
    for (int it = 0; it <= options.distortion_irls_iterations; ++it) {
      if (it > 0) {
        scales = ((rows * f).cwiseAbs().cwiseQuotient(norms).array() + 1e-4).inverse().sqrt().matrix();
      }
      f = SmallestEigenvector9(rows, scales, it > 0 ? &f : nullptr);
    }
    scores[q] = (rows * f).cwiseAbs().cwiseQuotient(norms).sum();
  }
  return scores;
}

double DistortionScore(const ViewGraph& graph, const std::vector<int>& pairs, int group, double alpha,
                       const IntrinsicsOptions& options) {
  const std::vector<double> scores = DistortionPairScores(graph, pairs, group, alpha, options);
  return std::accumulate(scores.begin(), scores.end(), 0.0);
}

double SearchAlpha(const ViewGraph& graph, const std::vector<int>& pairs, int group,
                   const IntrinsicsOptions& options) {
  double lo = options.min_alpha, hi = options.max_alpha, best_alpha = 0;
  const int n = options.distortion_num_samples;
  for (int level = 0; level < options.distortion_num_levels; ++level) {
    std::vector<double> candidates(n), scores(n);
    for (int k = 0; k < n; ++k) candidates[k] = lo + (hi - lo) * k / (n - 1);
    for (int k = 0; k < n; ++k) scores[k] = DistortionScore(graph, pairs, group, candidates[k], options);
    const int best = static_cast<int>(std::min_element(scores.begin(), scores.end()) - scores.begin());
    best_alpha = candidates[best];
    lo = candidates[std::max(0, best - 1)];
    hi = candidates[std::min(n - 1, best + 1)];
  }
  if (options.refine_distortion) {
    best_alpha = GoldenSectionMinimize(
        [&](double alpha) { return DistortionScore(graph, pairs, group, alpha, options); }, lo, hi, 12);
  }
  return best_alpha;
}

void RefitTwoViewMatrices(const IntrinsicsOptions& options, ViewGraph* graph) {
#pragma omp parallel for schedule(dynamic, 4)
  for (int p = 0; p < static_cast<int>(graph->pairs.size()); ++p) {
    ImagePair& pair = graph->pairs[p];
    const SfmImage& image1 = graph->images[pair.image_idx1];
    const SfmImage& image2 = graph->images[pair.image_idx2];
    const std::vector<int> idxs = StridedMatches(
        pair.matches.size(), options.refit_max_num_matches > 0 ? options.refit_max_num_matches : 1 << 30);
    std::vector<Eigen::Vector2d> points1(idxs.size()), points2(idxs.size());
    for (size_t k = 0; k < idxs.size(); ++k) {
      points1[k] = image1.undistorted[pair.matches[idxs[k]](0)];
      points2[k] = image2.undistorted[pair.matches[idxs[k]](1)];
    }
    pair.matrix = pair.type == PairType::kEpipolar
                      ? FitFundamentalMatrixIrls(points1, points2, pair.matrix, options.refit_num_iterations)
                      : FitHomographyIrls(points1, points2, pair.matrix, options.refit_num_iterations);
  }
}

// sigma1 / sigma2 of K2^T F K1 (1 for an essential matrix).
double SingularValueRatio(const ViewGraph& graph, int p, int group, double focal, const std::vector<double>& focals) {
  const ImagePair& pair = graph.pairs[p];
  const auto K = [&](int g) {
    const CameraGroup& cg = graph.groups[g];
    const double f = g == group ? focal : focals[g];
    Eigen::Matrix3d k;
    k << f, 0, cg.cx, 0, f, cg.cy, 0, 0, 1;
    return k;
  };
  const Eigen::Matrix3d E =
      K(graph.images[pair.image_idx2].group).transpose() * pair.matrix * K(graph.images[pair.image_idx1].group);
  const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3d>(E).singularValues();
  return sv(0) / (sv(1) + 1e-12);
}

// Soft vote of how essential K2^T F K1 looks, summed over the pairs.
double FocalVote(const ViewGraph& graph, const std::vector<int>& pairs, int group, double focal,
                 const std::vector<double>& focals, double vote_std) {
  double vote = 0;
  for (int p : pairs) vote += std::exp(-(SingularValueRatio(graph, p, group, focal, focals) - 1.0) / vote_std);
  return vote;
}

// Whether a pair's ratio curve (over increasing FOV samples) has a minimum
// bracketed by rises of at least min_rise: a minimum on the range's edge or in a
// flat curve says nothing about the focal.
bool IsFocalInformative(const std::vector<double>& ratios, double min_rise) {
  const size_t best = std::min_element(ratios.begin(), ratios.end()) - ratios.begin();
  const double left = *std::max_element(ratios.begin(), ratios.begin() + best + 1);
  const double right = *std::max_element(ratios.begin() + best, ratios.end());
  return std::min(left, right) - ratios[best] >= min_rise;
}

}  // namespace

void EstimateDistortionAndRefit(const IntrinsicsOptions& options, ViewGraph* graph) {
  THROW_CHECK_MSG(options.Check(), "invalid FirstOrderMapper intrinsics options");
  std::vector<char> done(graph->groups.size(), 0);
  if (options.estimate_distortion) {
    for (size_t round = 0; round < graph->groups.size(); ++round) {
      const int g = NextGroup(*graph, done);
      CameraGroup& group = graph->groups[g];
      if (g < static_cast<int>(options.fixed_group_alphas.size()) && std::isfinite(options.fixed_group_alphas[g])) {
        group.alpha = options.fixed_group_alphas[g];
        done[g] = 1;
        continue;
      }
      const std::vector<int> pairs =
          PairsForGroup(*graph, g, done, true, options.max_num_search_pairs, PairRanking::kMostParallax);
      if (group.estimate_distortion && !pairs.empty()) {
        const double alpha = SearchAlpha(*graph, pairs, g, options);
        const std::vector<double> scores = DistortionPairScores(*graph, pairs, g, alpha, options);
        const std::vector<double> scores_zero = DistortionPairScores(*graph, pairs, g, 0.0, options);
        const double score = std::accumulate(scores.begin(), scores.end(), 0.0);
        const double score_zero = std::accumulate(scores_zero.begin(), scores_zero.end(), 0.0);
        int num_better = 0;
        for (size_t q = 0; q < scores.size(); ++q) num_better += scores[q] < scores_zero[q] ? 1 : 0;
        const double better_fraction = scores.empty() ? 0.0 : num_better / static_cast<double>(scores.size());
        const double gain = score_zero > 0 ? 1.0 - score / score_zero : 0.0;
        const double margin = options.distortion_bound_margin * (options.max_alpha - options.min_alpha);
        const bool at_bound = alpha < options.min_alpha + margin || alpha > options.max_alpha - margin;
        LOG(INFO) << "Camera group " << g << " (camera " << group.camera_id << ", " << group.image_idxs.size()
                  << " images): division distortion alpha = " << alpha << " from " << pairs.size()
                  << " pairs, lowering the epipolar residuals of alpha = 0 by " << 100.0 * gain << " % ("
                  << num_better << " pairs lower)";
        const bool supported = gain >= options.distortion_min_gain &&
                               better_fraction >= options.distortion_min_pair_fraction;
        if (at_bound || !supported) {
          group.alpha = 0;
          group.distortion_rejected = true;
          LOG(WARNING) << "Camera group " << g << ": distortion alpha = " << alpha << " rejected ("
                       << (at_bound ? "at a bound of the search range [" + std::to_string(options.min_alpha) + ", " +
                                          std::to_string(options.max_alpha) + "]"
                                    : "it lowers the residuals by " + std::to_string(100.0 * gain) + " % in all, in " +
                                          std::to_string(num_better) + " of " + std::to_string(scores.size()) +
                                          " pairs (needed: " + std::to_string(100.0 * options.distortion_min_gain) +
                                          " %, " + std::to_string(100.0 * options.distortion_min_pair_fraction) +
                                          " % of the pairs)")
                       << ", the data do not support it): assuming no distortion";
        } else {
          group.alpha = alpha;
        }
      } else if (group.estimate_distortion) {
        LOG(WARNING) << "Camera group " << g << " (camera " << group.camera_id
                     << ") has no epipolar pair for the distortion search: assuming no distortion";
      }
      done[g] = 1;
    }
  }
  graph->UndistortKeypoints();
  RefitTwoViewMatrices(options, graph);
}

std::vector<FocalEstimate> EstimateFocalLengths(const IntrinsicsOptions& options, ViewGraph* graph) {
  THROW_CHECK_MSG(options.Check(), "invalid FirstOrderMapper intrinsics options");
  std::vector<char> done(graph->groups.size(), 0);
  std::vector<double> focals(graph->groups.size());
  std::vector<FocalEstimate> estimates(graph->groups.size());
  for (size_t g = 0; g < graph->groups.size(); ++g) {
    CameraGroup& group = graph->groups[g];
    const bool use_prior = group.has_prior_focal_length && options.use_prior_focal_length;
    if (g < options.fixed_group_focal_lengths.size() && options.fixed_group_focal_lengths[g] > 0) {
      group.focal_length = options.fixed_group_focal_lengths[g];
      estimates[g].source = FocalEstimate::Source::kFixed;
      done[g] = 1;
    } else if (use_prior || !options.estimate_focal_length) {
      group.focal_length = group.db_focal_length;
      estimates[g].source = use_prior ? FocalEstimate::Source::kPrior : FocalEstimate::Source::kDatabase;
      done[g] = 1;
    }
    focals[g] = group.focal_length;
  }
  for (size_t round = 0; round < graph->groups.size(); ++round) {
    const int g = NextGroup(*graph, done);
    if (g < 0) break;
    CameraGroup& group = graph->groups[g];
    const std::vector<int> pairs =
        PairsForGroup(*graph, g, done, true, options.max_num_search_pairs, PairRanking::kMostMatches);
    done[g] = 1;
    estimates[g].num_pairs = static_cast<int>(pairs.size());
    if (pairs.empty()) {
      LOG(WARNING) << "Camera group " << g << " (camera " << group.camera_id
                   << ") has no epipolar pair for the focal vote: keeping the database focal "
                   << group.db_focal_length;
      continue;
    }
    const auto focal_of_fov = [&](double fov_deg) { return group.cx / std::tan(0.5 * fov_deg * M_PI / 180.0); };
    const int n = options.focal_num_samples;
    std::vector<double> fovs(n);
    for (int k = 0; k < n; ++k) fovs[k] = options.min_fov + (options.max_fov - options.min_fov) * k / (n - 1);
    std::vector<std::vector<double>> ratios(pairs.size(), std::vector<double>(n));
#pragma omp parallel for schedule(dynamic, 1)
    for (int k = 0; k < n; ++k) {
      const double focal = focal_of_fov(fovs[k]);
      for (size_t q = 0; q < pairs.size(); ++q) ratios[q][k] = SingularValueRatio(*graph, pairs[q], g, focal, focals);
    }
    std::vector<int> informative;  // indices into pairs
    for (size_t q = 0; q < pairs.size(); ++q) {
      if (IsFocalInformative(ratios[q], options.focal_min_pair_rise)) informative.push_back(static_cast<int>(q));
    }
    estimates[g].num_informative_pairs = static_cast<int>(informative.size());
    if (informative.empty() ||
        informative.size() < options.focal_min_informative_fraction * static_cast<double>(pairs.size())) {
      group.focal_length = group.db_focal_length;
      focals[g] = group.focal_length;
      LOG(WARNING) << "Camera group " << g << " (camera " << group.camera_id << "): only " << informative.size()
                   << " of " << pairs.size()
                   << " pairs constrain the focal (near-degenerate two-view geometry, e.g. cameras aimed at one "
                      "centre): keeping the database focal "
                   << group.db_focal_length << " px for the epipolar and bundle adjustments to refine";
      continue;
    }
    std::vector<double> votes(n, 0.0);
    for (int k = 0; k < n; ++k) {
      for (int q : informative) votes[k] += std::exp(-(ratios[q][k] - 1.0) / options.focal_vote_std);
    }
    std::vector<int> voting_pairs;
    for (int q : informative) voting_pairs.push_back(pairs[q]);
    const int best = static_cast<int>(std::max_element(votes.begin(), votes.end()) - votes.begin());
    double fov = fovs[best];
    if (options.refine_focal_vote) {
      // The vote's maximum between the neighbouring samples.
      fov = GoldenSectionMinimize(
          [&](double fov_deg) {
            return -FocalVote(*graph, voting_pairs, g, focal_of_fov(fov_deg), focals, options.focal_vote_std);
          },
          fovs[std::max(0, best - 1)], fovs[std::min(n - 1, best + 1)], 30);
    }
    group.focal_length = focal_of_fov(fov);
    focals[g] = group.focal_length;
    estimates[g].source = FocalEstimate::Source::kVote;
    if (best == 0 || best == n - 1) {
      LOG(WARNING) << "Camera group " << g << ": the focal vote ended on the edge of the FOV range ("
                   << fovs[best] << " deg); the focal length is probably wrong";
    }
    LOG(INFO) << "Camera group " << g << " (camera " << group.camera_id << "): focal length "
              << group.focal_length << " px (FOV " << fov << " deg) from " << informative.size() << " of "
              << pairs.size() << " pairs";
  }
  return estimates;
}

}  // namespace salientgs
