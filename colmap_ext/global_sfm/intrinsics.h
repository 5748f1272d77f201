// Stage 2: division distortion (hierarchical interval search), re-fitting of
// F / H on the undistorted keypoints, and the focal length vote by singular
// value ratios (first_order_sfm.md section 3).
#pragma once

#include "colmap_ext/global_sfm/view_graph.h"

namespace salientgs {

struct IntrinsicsOptions {
  // Division-model search per camera group (skipped for PINHOLE DB cameras).
  bool estimate_distortion = true;
  double min_alpha = -0.5;
  double max_alpha = 0.2;
  int distortion_num_levels = 3;
  int distortion_num_samples = 10;
  // IRLS steps of each candidate's F fit. The reference fits plain least
  // squares (0), which gross outliers break (section 13 item 2).
  int distortion_irls_iterations = 1;
  // Golden-section refinement of alpha around the last level's best sample
  // (beyond the reference, whose grid never contains 0: undistorted images got
  // a spurious alpha of one grid step).
  bool refine_distortion = true;
  // The searches use at most this many pairs per group (see PairRanking) and
  // matches per pair (evenly strided): results barely move, the cost is bounded.
  int max_num_search_pairs = 200;
  int max_num_search_matches = 200;
  // Support test of the searched alpha (beyond the reference). The score is
  // a sum of residuals after a free F fit per pair, which an extra parameter
  // always lowers a little; on near-degenerate pairs (compact objects seen from
  // afar) alpha trades against the unconstrained F and the minimum runs to a
  // bound of the search range. Alpha is kept only when it lowers the score at
  // alpha = 0 by at least distortion_min_gain (a fraction), lowers it in at
  // least distortion_min_pair_fraction of the pairs (a sign test: a real
  // distortion bends every pair's matches the same way, a spurious one helps
  // some degenerate pairs at the others' cost) and lies farther than
  // distortion_bound_margin (a fraction of the range) from both bounds;
  // otherwise the group is taken as undistorted.
  double distortion_min_gain = 0.02;
  double distortion_min_pair_fraction = 0.9;
  double distortion_bound_margin = 0.02;

  // IRLS iterations of the F and H re-fits, on at most refit_max_num_matches
  // evenly strided inliers per pair (0 = all). A third iteration costs time
  // and hardly changes the final poses; fewer matches start to lose a little
  // accuracy.
  int refit_num_iterations = 2;
  int refit_max_num_matches = 500;

  // Focal vote for groups without a trusted prior (or all groups when
  // use_prior_focal_length = false).
  bool estimate_focal_length = true;
  bool use_prior_focal_length = true;
  double min_fov = 20.0;  // degrees, horizontal
  double max_fov = 160.0;
  int focal_num_samples = 100;
  double focal_vote_std = 0.01;
  // Golden-section refinement of the vote between the neighbours of the best
  // sample (beyond the reference, which leaves it to epipolar adjustment).
  bool refine_focal_vote = true;
  // Degeneracy gate (beyond the reference). A pair votes only if its
  // singular-value ratio curve over the FOV samples rises by at least
  // focal_min_pair_rise on both sides of its minimum: pairs near the two-view
  // focal degeneracy (optical axes meeting at a point equidistant from both
  // centres, as in object-centred captures, or parallel axes) fit every focal
  // and their noise drags the vote to wide FOVs. With fewer than
  // focal_min_informative_fraction of the pairs informative the group keeps
  // its DB focal, left to the epipolar adjustment and bundle adjustment (and
  // to the mapper's second pass with the refined focal). Half: in orbit
  // captures a minority of pairs passes the gate by noise and votes for a wide
  // FOV together, while in generic captures nearly every pair is informative.
  double focal_min_pair_rise = 0.01;
  double focal_min_informative_fraction = 0.5;

  // Library only: per camera group (index into ViewGraph::groups), a focal
  // length (> 0) and a division alpha (finite) that replace the vote and the
  // search, e.g. the intrinsics a first bundle adjustment refined. Empty or
  // 0 / NaN entries: estimated as usual.
  std::vector<double> fixed_group_focal_lengths;
  std::vector<double> fixed_group_alphas;

  bool Check() const;
};

// Estimates each group's alpha, undistorts every keypoint, re-fits F / H.
void EstimateDistortionAndRefit(const IntrinsicsOptions& options, ViewGraph* graph);
// How each group's focal length was set.
struct FocalEstimate {
  enum class Source { kVote, kDatabase, kPrior, kFixed };
  Source source = Source::kDatabase;
  int num_pairs = 0;              // pairs of the vote
  int num_informative_pairs = 0;  // of them, past the degeneracy gate
};
// Sets each group's focal_length (vote, prior, database value or fixed).
std::vector<FocalEstimate> EstimateFocalLengths(const IntrinsicsOptions& options, ViewGraph* graph);

// How much a pair can say about distortion and focal length: sqrt(matches)
// times its parallax, the median transfer error (pixels) of a homography fit.
// Two-view focal and distortion estimates degrade as the pair approaches a
// homography (short baseline), while their noise falls with the number of
// matches. Ranking by matches alone picks only nearest neighbours on a local
// view graph (little parallax), and plain displacement is dominated by rotation.
double PairInformation(const ViewGraph& graph, const ImagePair& pair);

// Which pairs a search uses when there are more than it takes. The distortion
// search takes the most parallax; the focal vote the most matches (on
// object-centred views the pairs of most parallax can pass the degeneracy
// gate and still vote for a badly wrong focal).
enum class PairRanking { kMostMatches, kMostParallax };

// Exposed for tests: the greedy group order and pair selection.
std::vector<int> PairsForGroup(const ViewGraph& graph, int group, const std::vector<char>& done,
                               bool epipolar_only, int max_num_pairs, PairRanking ranking);

}  // namespace salientgs
