#include "colmap_ext/synthetic/scene_geometry.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "colmap_ext/util/logging.h"

namespace salientgs {

void SceneGeometry::AddRectangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& edge_u,
                                 const Eigen::Vector3d& edge_v, uint32_t texture_seed) {
  const Eigen::Vector3d n = edge_u.cross(edge_v);
  THROW_CHECK_MSG(n.norm() > 1e-12, "degenerate rectangle");
  rectangles_.push_back({origin, edge_u, edge_v, n.normalized(), edge_u.norm(), edge_v.norm(), texture_seed});
}

void SceneGeometry::AddGroundPlane(double half_extent, uint32_t texture_seed) {
  THROW_CHECK_GT(half_extent, 0);
  AddRectangle(Eigen::Vector3d(-half_extent, -half_extent, 0), Eigen::Vector3d(2 * half_extent, 0, 0),
               Eigen::Vector3d(0, 2 * half_extent, 0), texture_seed);
}

void SceneGeometry::AddBox(const Eigen::Vector2d& center, const Eigen::Vector3d& h, double yaw,
                           uint32_t texture_seed) {
  THROW_CHECK_MSG((h.array() > 0).all(), "box half sizes must be positive");
  const Eigen::Vector3d ex = Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0) * h.x();
  const Eigen::Vector3d ey = Eigen::Vector3d(-std::sin(yaw), std::cos(yaw), 0) * h.y();
  const Eigen::Vector3d ez(0, 0, h.z());
  const Eigen::Vector3d c(center.x(), center.y(), h.z());
  // Outward normals: edge_u x edge_v points away from the centre.
  AddRectangle(c + ez - ex - ey, 2 * ex, 2 * ey, HashCombine(texture_seed, 0));   // top
  AddRectangle(c + ex - ey - ez, 2 * ey, 2 * ez, HashCombine(texture_seed, 1));   // +x
  AddRectangle(c - ex + ey - ez, -2 * ey, 2 * ez, HashCombine(texture_seed, 2));  // -x
  AddRectangle(c + ey + ex - ez, -2 * ex, 2 * ez, HashCombine(texture_seed, 3));  // +y
  AddRectangle(c - ey - ex - ez, 2 * ex, 2 * ez, HashCombine(texture_seed, 4));   // -y
}

void SceneGeometry::AddCylinder(const Eigen::Vector2d& center, double radius, double height,
                                uint32_t texture_seed) {
  THROW_CHECK_GT(radius, 0);
  THROW_CHECK_GT(height, 0);
  cylinders_.push_back({center, radius, height, texture_seed});
}

std::optional<SurfaceHit> SceneGeometry::Intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                                   double min_t) const {
  std::optional<SurfaceHit> best;
  auto consider = [&](double t, const Eigen::Vector3d& normal, const Eigen::Vector2d& st, uint32_t seed) {
    if (t <= min_t || (best && t >= best->t)) return;
    SurfaceHit hit;
    hit.t = t;
    hit.point = o + t * d;
    hit.normal = normal.dot(d) > 0 ? -normal : normal;
    hit.st = st;
    hit.texture_seed = seed;
    best = hit;
  };
  for (const Rectangle& r : rectangles_) {
    const double denom = r.normal.dot(d);
    if (std::abs(denom) < 1e-15) continue;
    const double t = r.normal.dot(r.origin - o) / denom;
    if (t <= min_t || (best && t >= best->t)) continue;
    const Eigen::Vector3d q = o + t * d - r.origin;
    const double a = q.dot(r.edge_u) / (r.length_u * r.length_u);
    const double b = q.dot(r.edge_v) / (r.length_v * r.length_v);
    if (a < 0 || a > 1 || b < 0 || b > 1) continue;
    consider(t, r.normal, Eigen::Vector2d(a * r.length_u, b * r.length_v), r.texture_seed);
  }
  for (const Cylinder& c : cylinders_) {
    // Side: |(o + t d)_xy - c|^2 = r^2 with 0 <= z <= height.
    const Eigen::Vector2d oc = o.head<2>() - c.center, dxy = d.head<2>();
    const double A = dxy.squaredNorm(), B = 2 * oc.dot(dxy), C = oc.squaredNorm() - c.radius * c.radius;
    const double disc = B * B - 4 * A * C;
    if (A > 1e-18 && disc >= 0) {
      const double sq = std::sqrt(disc);
      for (const double t : {(-B - sq) / (2 * A), (-B + sq) / (2 * A)}) {
        const Eigen::Vector3d p = o + t * d;
        if (p.z() < 0 || p.z() > c.height) continue;
        const Eigen::Vector2d radial = (p.head<2>() - c.center) / c.radius;
        const double angle = std::atan2(radial.y(), radial.x());
        consider(t, Eigen::Vector3d(radial.x(), radial.y(), 0),
                 Eigen::Vector2d(angle * c.radius, p.z()), c.texture_seed);
      }
    }
    // Top cap.
    if (std::abs(d.z()) > 1e-15) {
      const double t = (c.height - o.z()) / d.z();
      const Eigen::Vector3d p = o + t * d;
      const Eigen::Vector2d rel = p.head<2>() - c.center;
      if (rel.squaredNorm() <= c.radius * c.radius) {
        consider(t, Eigen::Vector3d(0, 0, 1), rel, HashCombine(c.texture_seed, 1));
      }
    }
  }
  return best;
}

double SceneGeometry::TotalArea() const {
  double area = 0;
  for (const Rectangle& r : rectangles_) area += r.length_u * r.length_v;
  for (const Cylinder& c : cylinders_) area += 2 * M_PI * c.radius * c.height + M_PI * c.radius * c.radius;
  return area;
}

std::vector<SurfaceSample> SceneGeometry::SampleSurface(int num_samples, std::mt19937_64* rng) const {
  // Pieces: rectangles, then per cylinder its side and its cap.
  std::vector<double> areas;
  for (const Rectangle& r : rectangles_) areas.push_back(r.length_u * r.length_v);
  for (const Cylinder& c : cylinders_) {
    areas.push_back(2 * M_PI * c.radius * c.height);
    areas.push_back(M_PI * c.radius * c.radius);
  }
  THROW_CHECK_MSG(!areas.empty(), "the scene has no surfaces to sample");
  std::discrete_distribution<size_t> piece(areas.begin(), areas.end());
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<SurfaceSample> samples(num_samples);
  for (SurfaceSample& s : samples) {
    const size_t k = piece(*rng);
    if (k < rectangles_.size()) {
      const Rectangle& r = rectangles_[k];
      const double a = u(*rng), b = u(*rng);
      s.point = r.origin + a * r.edge_u + b * r.edge_v;
      s.normal = r.normal;
      s.st = Eigen::Vector2d(a * r.length_u, b * r.length_v);
      s.texture_seed = r.texture_seed;
      continue;
    }
    const size_t m = k - rectangles_.size();
    const Cylinder& c = cylinders_[m / 2];
    if (m % 2 == 0) {
      const double angle = M_PI * (2 * u(*rng) - 1), z = c.height * u(*rng);
      const Eigen::Vector2d radial(std::cos(angle), std::sin(angle));
      s.point = Eigen::Vector3d(c.center.x() + c.radius * radial.x(), c.center.y() + c.radius * radial.y(), z);
      s.normal = Eigen::Vector3d(radial.x(), radial.y(), 0);
      s.st = Eigen::Vector2d(angle * c.radius, z);
      s.texture_seed = c.texture_seed;
    } else {
      const double angle = 2 * M_PI * u(*rng), rho = c.radius * std::sqrt(u(*rng));
      const Eigen::Vector2d rel(rho * std::cos(angle), rho * std::sin(angle));
      s.point = Eigen::Vector3d(c.center.x() + rel.x(), c.center.y() + rel.y(), c.height);
      s.normal = Eigen::Vector3d(0, 0, 1);
      s.st = rel;
      s.texture_seed = HashCombine(c.texture_seed, 1);
    }
  }
  return samples;
}

Eigen::Vector3d ShadeSurface(const Eigen::Vector3d& albedo, const Eigen::Vector3d& normal) {
  static const Eigen::Vector3d kLight = Eigen::Vector3d(0.4, 0.3, 1.0).normalized();
  // Two-sided: a face lit from behind still gets the ambient term only.
  const double lambert = std::max(0.0, normal.dot(kLight));
  return (albedo * (0.45 + 0.55 * lambert)).cwiseMin(1.0);
}

Eigen::Vector3d SkyColor(const Eigen::Vector3d& direction) {
  const double up = std::clamp(direction.normalized().z(), -1.0, 1.0);
  const double w = 0.5 * (up + 1);
  return (1 - w) * Eigen::Vector3d(0.80, 0.84, 0.90) + w * Eigen::Vector3d(0.45, 0.60, 0.85);
}

}  // namespace salientgs
