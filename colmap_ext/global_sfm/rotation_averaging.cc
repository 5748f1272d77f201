#include "colmap_ext/global_sfm/rotation_averaging.h"

#include <algorithm>
#include <cmath>
#include <queue>

#include <Eigen/Cholesky>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include "colmap_ext/global_sfm/geometry.h"
#include "colmap_ext/global_sfm/graph_utils.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

bool RotationAveragingOptions::Check() const {
  CHECK_OPTION_GE(min_inlier_threshold, 5);
  CHECK_OPTION_GE(max_inlier_threshold, min_inlier_threshold);
  CHECK_OPTION_GT(min_angle_gate, 0.0);
  CHECK_OPTION_GE(max_angle_gate, min_angle_gate);
  CHECK_OPTION_GT(angle_gate_step, 0.0);
  CHECK_OPTION_GT(loss_smoothing, 0.0);
  CHECK_OPTION_GE(max_num_iterations, 1);
  CHECK_OPTION_GT(convergence_threshold, 0.0);
  CHECK_OPTION_GE(gate_convergence_threshold, convergence_threshold);
  CHECK_OPTION_GE(max_num_pairs_per_image, 0);
  CHECK_OPTION_GE(min_dense_coupling_fraction, 0.0);
  return true;
}

namespace {

constexpr double kDegToRad = M_PI / 180.0;

std::vector<std::pair<int, int>> EdgesOf(const ViewGraph& graph, const std::vector<int>& pairs) {
  std::vector<std::pair<int, int>> edges;
  for (int p : pairs) edges.emplace_back(graph.pairs[p].image_idx1, graph.pairs[p].image_idx2);
  return edges;
}

std::vector<int> Strongest(const ViewGraph& graph, const std::vector<int>& pairs, int k) {
  std::vector<size_t> scores;
  for (int p : pairs) scores.push_back(graph.pairs[p].num_inliers);
  return SelectStrongestPairsPerImage(graph, pairs, scores, k);
}

// Maximum spanning tree (by inliers) from the component's best-connected image.
void InitializeFromSpanningTree(const std::vector<int>& pairs, const std::vector<char>& active,
                                ViewGraph* graph) {
  std::vector<int> order = pairs;
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return graph->pairs[a].num_inliers > graph->pairs[b].num_inliers; });
  const int n = static_cast<int>(graph->images.size());
  UnionFind uf(n);
  std::vector<std::vector<int>> tree(n);
  for (int p : order) {
    const ImagePair& pair = graph->pairs[p];
    if (uf.Union(pair.image_idx1, pair.image_idx2)) {
      tree[pair.image_idx1].push_back(p);
      tree[pair.image_idx2].push_back(p);
    }
  }
  int root = -1;
  for (int i = 0; i < n; ++i) {
    if (active[i] && (root < 0 || tree[i].size() > tree[root].size())) root = i;
  }
  std::vector<char> seen(n, 0);
  std::queue<int> queue;
  graph->images[root].rotation.setIdentity();
  seen[root] = 1;
  queue.push(root);
  while (!queue.empty()) {
    const int i = queue.front();
    queue.pop();
    for (int p : tree[i]) {
      const ImagePair& pair = graph->pairs[p];
      const int other = pair.image_idx1 == i ? pair.image_idx2 : pair.image_idx1;
      if (seen[other]) continue;
      seen[other] = 1;
      // R_2 = R_12 R_1.
      graph->images[other].rotation = pair.image_idx1 == i ? Eigen::Matrix3d(pair.rotation * graph->images[i].rotation)
                                                           : Eigen::Matrix3d(pair.rotation.transpose() * graph->images[i].rotation);
      queue.push(other);
    }
  }
}

// Residual rotation angle of a pair under the current global rotations.
double PairAngle(const ViewGraph& graph, const ImagePair& pair) {
  const Eigen::Matrix3d Q = graph.images[pair.image_idx2].rotation * graph.images[pair.image_idx1].rotation.transpose();
  return RotationAngle(pair.rotation * Q.transpose());
}

// IRLS Gauss-Newton: w_j - Q w_i = log(R_12 Q^T) per pair, with Q = R_2 R_1^T.
int RefineRotations(const RotationAveragingOptions& options, double convergence_threshold,
                    const std::vector<int>& pairs, const std::vector<char>& active, ViewGraph* graph) {
  const int n = static_cast<int>(graph->images.size());
  std::vector<int> var(n, -1);
  int num_vars = 0, gauge = -1;
  for (int i = 0; i < n; ++i) {
    if (!active[i]) continue;
    if (gauge < 0) {
      gauge = i;  // fixed: rotations are defined up to a global rotation
      continue;
    }
    var[i] = num_vars++;
  }
  if (num_vars == 0) return 0;
  const double delta = options.loss_smoothing * kDegToRad;
  std::vector<std::pair<int, int>> edges;
  for (int p : pairs) {
    const int vi = var[graph->pairs[p].image_idx1], vj = var[graph->pairs[p].image_idx2];
    if (vi >= 0 && vj >= 0) edges.emplace_back(vi, vj);
  }
  const double coupling = CholeskyCoupling(num_vars, edges);
  const bool dense = coupling > options.min_dense_coupling_fraction * num_vars;
  // The sparsity pattern is the same every iteration: order and analyse it once.
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  int it = 0;
  for (; it < options.max_num_iterations; ++it) {
    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(pairs.size() * 24 + 3 * num_vars);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(3 * num_vars);
    for (int v = 0; v < 3 * num_vars; ++v) triplets.emplace_back(v, v, 1e-12);
    for (int p : pairs) {
      const ImagePair& pair = graph->pairs[p];
      const int i = pair.image_idx1, j = pair.image_idx2;
      const Eigen::Matrix3d Q = graph->images[j].rotation * graph->images[i].rotation.transpose();
      const Eigen::Vector3d r = RotationLog(pair.rotation * Q.transpose());
      const double w = 1.0 / std::sqrt(r.squaredNorm() + delta * delta);
      const int vi = var[i], vj = var[j];
      for (int a = 0; a < 3; ++a) {
        if (vi >= 0) triplets.emplace_back(3 * vi + a, 3 * vi + a, w);
        if (vj >= 0) triplets.emplace_back(3 * vj + a, 3 * vj + a, w);
        for (int c = 0; c < 3; ++c) {
          if (vi >= 0 && vj >= 0) {
            triplets.emplace_back(3 * vi + a, 3 * vj + c, -w * Q(c, a));  // -Q^T
            triplets.emplace_back(3 * vj + a, 3 * vi + c, -w * Q(a, c));  // -Q
          }
        }
      }
      if (vi >= 0) b.segment<3>(3 * vi) += -w * Q.transpose() * r;
      if (vj >= 0) b.segment<3>(3 * vj) += w * r;
    }
    Eigen::SparseMatrix<double> H(3 * num_vars, 3 * num_vars);
    H.setFromTriplets(triplets.begin(), triplets.end());
    Eigen::VectorXd x;
    if (dense) {
      const Eigen::LLT<Eigen::MatrixXd> llt{Eigen::MatrixXd(H)};
      THROW_CHECK_MSG(llt.info() == Eigen::Success, "rotation averaging: the normal equations are singular");
      x = llt.solve(b);
    } else {
      if (it == 0) solver.analyzePattern(H);
      solver.factorize(H);
      THROW_CHECK_MSG(solver.info() == Eigen::Success, "rotation averaging: the normal equations are singular");
      x = solver.solve(b);
    }
    double max_step = 0;
    for (int i = 0; i < n; ++i) {
      if (var[i] < 0) continue;
      const Eigen::Vector3d w = x.segment<3>(3 * var[i]);
      max_step = std::max(max_step, w.norm());
      graph->images[i].rotation = ProjectToRotation(RotationExp(w) * graph->images[i].rotation);
    }
    if (max_step < convergence_threshold) break;
  }
  return it + 1;
}

}  // namespace

bool AverageRotations(const RotationAveragingOptions& options, ViewGraph* graph,
                      RotationAveragingSummary* summary) {
  THROW_CHECK_MSG(options.Check(), "invalid FirstOrderMapper rotation averaging options");
  RotationAveragingSummary local;
  RotationAveragingSummary& s = summary ? *summary : local;
  s = RotationAveragingSummary();
  const int n = static_cast<int>(graph->images.size());
  std::vector<char> active(n);
  for (int i = 0; i < n; ++i) active[i] = graph->images[i].registered;
  const int num_registered = graph->NumRegistered();

  // Inlier threshold: halve until one component holds every usable image.
  std::vector<int> pairs;
  std::vector<char> component;
  for (int thr = options.max_inlier_threshold;; thr = std::max(options.min_inlier_threshold, thr / 2)) {
    pairs.clear();
    for (int p = 0; p < static_cast<int>(graph->pairs.size()); ++p) {
      const ImagePair& pair = graph->pairs[p];
      if (pair.valid_rotation && pair.num_inliers >= thr && active[pair.image_idx1] && active[pair.image_idx2]) {
        pairs.push_back(p);
      }
    }
    pairs = Strongest(*graph, pairs, options.max_num_pairs_per_image);
    const int size = LargestComponent(n, EdgesOf(*graph, pairs), active, &component);
    s.inlier_threshold = thr;
    if (size == num_registered || thr == options.min_inlier_threshold) break;
  }
  for (int i = 0; i < n; ++i) {
    if (graph->images[i].registered && !component[i]) {
      graph->images[i].registered = false;
      ++s.num_images_dropped;
    }
  }
  active = component;
  const int num_active = graph->NumRegistered();
  if (num_active < 2) return false;
  std::vector<int> used;
  for (int p : pairs) {
    if (component[graph->pairs[p].image_idx1] && component[graph->pairs[p].image_idx2]) used.push_back(p);
  }
  InitializeFromSpanningTree(used, active, graph);
  s.num_iterations += RefineRotations(options, options.gate_convergence_threshold, used, active, graph);

  // Angle gating: re-select the pairs near the solution while the graph stays connected.
  const int gate_min_inliers =
      options.gate_at_connected_inlier_threshold ? s.inlier_threshold : options.min_inlier_threshold;
  for (double gate = options.max_angle_gate; gate >= options.min_angle_gate - 1e-9; gate -= options.angle_gate_step) {
    std::vector<int> gated;
    for (int p = 0; p < static_cast<int>(graph->pairs.size()); ++p) {
      const ImagePair& pair = graph->pairs[p];
      if (!pair.valid_rotation || !active[pair.image_idx1] || !active[pair.image_idx2]) continue;
      if (pair.num_inliers < gate_min_inliers) continue;
      if (PairAngle(*graph, pair) <= gate * kDegToRad) gated.push_back(p);
    }
    gated = Strongest(*graph, gated, options.max_num_pairs_per_image);
    std::vector<char> gated_component;
    if (LargestComponent(n, EdgesOf(*graph, gated), active, &gated_component) < num_active) break;
    used = gated;
    s.final_gate = gate;
    s.num_iterations += RefineRotations(options, options.gate_convergence_threshold, used, active, graph);
  }
  s.num_final_iterations = RefineRotations(options, options.convergence_threshold, used, active, graph);
  s.num_iterations += s.num_final_iterations;
  s.num_pairs_used = static_cast<int>(used.size());
  return true;
}

}  // namespace salientgs
