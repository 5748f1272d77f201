#include "gs_trainer/scene/gaussian_init.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>
#include <random>

#include "colmap_ext/util/logging.h"
#include "gs_trainer/render/cpu/sh.h"

namespace salientgs {
namespace {

// A static 3D kd-tree over point indices (median splits on the widest axis).
class KdTree {
 public:
  explicit KdTree(const std::vector<Eigen::Vector3d>& points) : points_(points), order_(points.size()) {
    std::iota(order_.begin(), order_.end(), 0);
    if (!points.empty()) Build(0, 0, static_cast<int64_t>(points.size()));
  }

  // Squared distances to the k nearest points other than `self`.
  void Nearest(int64_t self, int k, std::vector<double>* dist2) const {
    std::priority_queue<double> heap;  // max-heap of the best k
    Search(0, 0, static_cast<int64_t>(order_.size()), points_[self], self, k, &heap);
    dist2->clear();
    while (!heap.empty()) {
      dist2->push_back(heap.top());
      heap.pop();
    }
  }

 private:
  static constexpr int64_t kLeaf = 8;
  struct Node { int axis; double split; };

  // Node ids are implicit (root 0, children 2n+1 and 2n+2), splits are medians.
  void Build(size_t node, int64_t lo, int64_t hi) {
    if (hi - lo <= kLeaf) return;
    Eigen::Vector3d mn = points_[order_[lo]], mx = mn;
    for (int64_t i = lo; i < hi; ++i) {
      mn = mn.cwiseMin(points_[order_[i]]);
      mx = mx.cwiseMax(points_[order_[i]]);
    }
    int axis;
    (mx - mn).maxCoeff(&axis);
    const int64_t mid = (lo + hi) / 2;
    std::nth_element(order_.begin() + lo, order_.begin() + mid, order_.begin() + hi,
                     [&](int64_t a, int64_t b) { return points_[a](axis) < points_[b](axis); });
    if (nodes_.size() <= node) nodes_.resize(2 * node + 1);
    nodes_[node] = Node{axis, points_[order_[mid]](axis)};
    Build(2 * node + 1, lo, mid);
    Build(2 * node + 2, mid, hi);
  }

  void Search(size_t node_id, int64_t lo, int64_t hi, const Eigen::Vector3d& q, int64_t self, int k,
              std::priority_queue<double>* heap) const {
    if (hi - lo <= kLeaf) {
      for (int64_t i = lo; i < hi; ++i) {
        if (order_[i] == self) continue;
        const double d2 = (points_[order_[i]] - q).squaredNorm();
        if (static_cast<int>(heap->size()) < k) {
          heap->push(d2);
        } else if (d2 < heap->top()) {
          heap->pop();
          heap->push(d2);
        }
      }
      return;
    }
    const Node& node = nodes_[node_id];
    const int64_t mid = (lo + hi) / 2;
    const double diff = q(node.axis) - node.split;
    const bool left_first = diff < 0;
    const size_t left = 2 * node_id + 1, right = 2 * node_id + 2;
    if (left_first) Search(left, lo, mid, q, self, k, heap); else Search(right, mid, hi, q, self, k, heap);
    if (static_cast<int>(heap->size()) < k || diff * diff < heap->top()) {
      if (left_first) Search(right, mid, hi, q, self, k, heap); else Search(left, lo, mid, q, self, k, heap);
    }
  }

  const std::vector<Eigen::Vector3d>& points_;
  std::vector<int64_t> order_;
  std::vector<Node> nodes_;
};


// n points uniform in the cube `center +- half`; with visible_fraction > 0 only
// points in front of and inside the image of at least that fraction of (up to
// 16 evenly picked) training views are kept (rejection sampling), so the cloud
// fills the region the cameras look at instead of empty space around them.
void RandomPointsSeenByCameras(const TrainingScene& scene, int64_t n, double half, double visible_fraction,
                               std::mt19937_64* rng, std::vector<Eigen::Vector3d>* points) {
  std::vector<const RenderCamera*> cams;
  const size_t stride = std::max<size_t>(1, scene.train.size() / 16);
  for (size_t i = 0; i < scene.train.size() && cams.size() < 16; i += stride) cams.push_back(&scene.train[i].camera);
  const int needed = static_cast<int>(std::ceil(visible_fraction * cams.size()));
  auto seen_enough = [&](const Eigen::Vector3d& x) {
    int seen = 0;
    for (const RenderCamera* c : cams) {
      const auto& m = c->cam_from_world;
      const double z = m[8] * x(0) + m[9] * x(1) + m[10] * x(2) + m[11];
      if (z <= c->near_plane) continue;
      const double u = c->fx * (m[0] * x(0) + m[1] * x(1) + m[2] * x(2) + m[3]) / z + c->cx;
      const double v = c->fy * (m[4] * x(0) + m[5] * x(1) + m[6] * x(2) + m[7]) / z + c->cy;
      if (u >= 0 && u < c->width && v >= 0 && v < c->height && ++seen >= needed) return true;
    }
    return needed <= 0;
  };
  std::uniform_real_distribution<double> u(-1, 1);
  const int64_t max_draws = 1000 * n;
  int64_t draws = 0;
  while (static_cast<int64_t>(points->size()) < n && draws < max_draws) {
    const Eigen::Vector3d x = scene.center + half * Eigen::Vector3d(u(*rng), u(*rng), u(*rng));
    ++draws;
    if (seen_enough(x)) points->push_back(x);
  }
  if (static_cast<int64_t>(points->size()) < n) {
    LOG(WARNING) << "Only " << points->size() << " of " << draws
                 << " random points are seen by enough views; filling the rest without the visibility test";
    while (static_cast<int64_t>(points->size()) < n)
      points->push_back(scene.center + half * Eigen::Vector3d(u(*rng), u(*rng), u(*rng)));
  }
}

}  // namespace

std::vector<double> MeanSquaredKnnDistances(const std::vector<Eigen::Vector3d>& points, int k) {
  std::vector<double> out(points.size(), 1e-7);
  if (points.size() < 2) return out;
  const KdTree tree(points);
#pragma omp parallel
  {
    std::vector<double> d2;
#pragma omp for schedule(static)
    for (int64_t i = 0; i < static_cast<int64_t>(points.size()); ++i) {
      tree.Nearest(i, k, &d2);
      double sum = 0;
      for (double d : d2) sum += d;
      out[i] = std::max(1e-7, sum / std::max<size_t>(1, d2.size()));
    }
  }
  return out;
}

GaussianParams GaussiansFromPoints(const std::vector<Eigen::Vector3d>& points,
                                   const std::vector<Eigen::Vector3f>& colors,
                                   const GaussianInitOptions& options) {
  THROW_CHECK_EQ(points.size(), colors.size());
  const std::vector<double> d2 = MeanSquaredKnnDistances(points, 3);
  GaussianParams p;
  p.sh_degree = options.sh_degree;
  p.Resize(points.size());
  const int K = p.K();
  const float opacity_logit = static_cast<float>(std::log(options.init_opacity / (1 - options.init_opacity)));
  for (size_t i = 0; i < points.size(); ++i) {
    const float log_scale = static_cast<float>(std::log(options.init_scale * std::sqrt(d2[i])));
    for (int a = 0; a < 3; ++a) {
      p.means[i * 3 + a] = static_cast<float>(points[i](a));
      p.log_scales[i * 3 + a] = log_scale;
      p.sh[(i * K) * 3 + a] = static_cast<float>((colors[i](a) - 0.5) / cpu::kShC0);
    }
    p.quats[i * 4] = 1.f;
    p.opacity_logits[i] = opacity_logit;
  }
  return p;
}

GaussianParams InitializeGaussians(const TrainingScene& scene, const GaussianInitOptions& options) {
  std::mt19937_64 rng(options.seed);
  std::vector<Eigen::Vector3d> points = scene.points;
  std::vector<Eigen::Vector3f> colors = scene.colors;
  if (points.empty()) {
    const int64_t n = std::min<int64_t>(options.random_count, options.max_count);
    const double half = options.random_extent * scene.extent;
    LOG(WARNING) << "The model has no 3D points: initialising " << n
                 << " random Gaussians in a cube of half-size " << half << " around the cameras"
                 << (options.random_visible_fraction > 0 ? ", kept where enough training views see them" : "")
                 << " (run a mapper that triangulates for better results)";
    RandomPointsSeenByCameras(scene, n, half, options.random_visible_fraction, &rng, &points);
    std::uniform_real_distribution<double> c(0, 1);
    for (size_t i = 0; i < points.size(); ++i) colors.push_back(Eigen::Vector3f(c(rng), c(rng), c(rng)));
  } else if (static_cast<int64_t>(points.size()) > options.max_count) {
    LOG(INFO) << "Subsampling " << points.size() << " points to the cap of " << options.max_count;
    std::vector<size_t> idx(points.size());
    std::iota(idx.begin(), idx.end(), 0);
    std::shuffle(idx.begin(), idx.end(), rng);
    idx.resize(options.max_count);
    std::sort(idx.begin(), idx.end());
    std::vector<Eigen::Vector3d> p2;
    std::vector<Eigen::Vector3f> c2;
    for (size_t i : idx) {
      p2.push_back(points[i]);
      c2.push_back(colors[i]);
    }
    points.swap(p2);
    colors.swap(c2);
  }
  return GaussiansFromPoints(points, colors, options);
}

}  // namespace salientgs
