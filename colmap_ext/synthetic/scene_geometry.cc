#include "colmap_ext/synthetic/scene_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "colmap_ext/util/logging.h"

namespace salientgs {
namespace {

// Narrows [*t_near, *t_far] to the part of the ray o + t d inside the box [lower, upper] (slab
// test, with inverse_direction = 1 / d); false when nothing is left. An infinite inverse is a ray
// parallel to that axis's slab: inside it, no constraint; outside, a miss.
bool ClipRayToBox(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper, const Eigen::Vector3d& o,
                  const Eigen::Vector3d& inverse_direction, double* t_near, double* t_far) {
  for (int k = 0; k < 3; ++k) {
    if (std::isinf(inverse_direction(k))) {
      if (o(k) < lower(k) || o(k) > upper(k)) return false;
      continue;
    }
    double t0 = (lower(k) - o(k)) * inverse_direction(k), t1 = (upper(k) - o(k)) * inverse_direction(k);
    if (t0 > t1) std::swap(t0, t1);
    *t_near = std::max(*t_near, t0);
    *t_far = std::min(*t_far, t1);
  }
  return *t_near <= *t_far;
}

}  // namespace

void SceneGeometry::AddRectangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& edge_u,
                                 const Eigen::Vector3d& edge_v, uint32_t texture_seed) {
  const Eigen::Vector3d n = edge_u.cross(edge_v);
  THROW_CHECK_MSG(n.norm() > 1e-12, "degenerate rectangle");
  grid_.reset();
  unbounded_rectangles_.push_back(rectangles_.size());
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
  BoundedObject object;
  object.rectangle_begin = rectangles_.size();
  // Outward normals: edge_u x edge_v points away from the centre.
  AddRectangle(c + ez - ex - ey, 2 * ex, 2 * ey, HashCombine(texture_seed, 0));   // top
  AddRectangle(c + ex - ey - ez, 2 * ey, 2 * ez, HashCombine(texture_seed, 1));   // +x
  AddRectangle(c - ex + ey - ez, -2 * ey, 2 * ez, HashCombine(texture_seed, 2));  // -x
  AddRectangle(c + ey + ex - ez, -2 * ex, 2 * ez, HashCombine(texture_seed, 3));  // +y
  AddRectangle(c - ey - ex - ez, 2 * ex, 2 * ez, HashCombine(texture_seed, 4));   // -y
  object.rectangle_end = rectangles_.size();
  unbounded_rectangles_.resize(unbounded_rectangles_.size() - 5);
  // Padded so that rounding never lets the bounds cut a face lying on them.
  const Eigen::Vector3d reach = ex.cwiseAbs() + ey.cwiseAbs() + ez + Eigen::Vector3d::Constant(1e-9);
  object.lower = c - reach;
  object.upper = c + reach;
  objects_.push_back(object);
}

void SceneGeometry::AddCylinder(const Eigen::Vector2d& center, double radius, double height,
                                uint32_t texture_seed) {
  THROW_CHECK_GT(radius, 0);
  THROW_CHECK_GT(height, 0);
  grid_.reset();
  BoundedObject object;
  object.cylinder = static_cast<int>(cylinders_.size());
  const double pad = 1e-9;
  object.lower = Eigen::Vector3d(center.x() - radius - pad, center.y() - radius - pad, -pad);
  object.upper = Eigen::Vector3d(center.x() + radius + pad, center.y() + radius + pad, height + pad);
  objects_.push_back(object);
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
  auto intersect_rectangle = [&](const Rectangle& r) {
    const double denom = r.normal.dot(d);
    if (std::abs(denom) < 1e-15) return;
    const double t = r.normal.dot(r.origin - o) / denom;
    if (t <= min_t || (best && t >= best->t)) return;
    const Eigen::Vector3d q = o + t * d - r.origin;
    const double a = q.dot(r.edge_u) / (r.length_u * r.length_u);
    const double b = q.dot(r.edge_v) / (r.length_v * r.length_v);
    if (a < 0 || a > 1 || b < 0 || b > 1) return;
    consider(t, r.normal, Eigen::Vector2d(a * r.length_u, b * r.length_v), r.texture_seed);
  };
  auto intersect_cylinder = [&](const Cylinder& c) {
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
  };
  const Eigen::Vector3d inverse_direction = d.cwiseInverse();
  auto intersect_object = [&](const BoundedObject& object) {
    double entry = 0, exit = std::numeric_limits<double>::infinity();
    if (!ClipRayToBox(object.lower, object.upper, o, inverse_direction, &entry, &exit)) return;
    if (best && entry >= best->t) return;
    for (size_t k = object.rectangle_begin; k < object.rectangle_end; ++k) intersect_rectangle(rectangles_[k]);
    if (object.cylinder >= 0) intersect_cylinder(cylinders_[object.cylinder]);
  };
  for (const size_t k : unbounded_rectangles_) intersect_rectangle(rectangles_[k]);
  if (!grid_) {
    for (const BoundedObject& object : objects_) intersect_object(object);
    return best;
  }
  // Walk the grid cells the ray crosses inside the objects' height range and the grid's extent,
  // front to back (Amanatides-Woo); a hit is inside its object's bounds, hence in a cell the
  // object is filed in that the ray crosses at that distance, so the walk stops at the first
  // cell that ends behind the nearest hit so far.
  const ObjectGrid& g = *grid_;
  const double inf = std::numeric_limits<double>::infinity();
  double t_begin = std::max(min_t, 0.0), t_end = best ? best->t : inf;
  const Eigen::Vector3d lower(g.origin.x(), g.origin.y(), g.z_lower);
  const Eigen::Vector3d upper(g.origin.x() + g.num_x * g.cell_size, g.origin.y() + g.num_y * g.cell_size, g.z_upper);
  if (!ClipRayToBox(lower, upper, o, inverse_direction, &t_begin, &t_end)) return best;
  const Eigen::Vector3d start = o + t_begin * d;
  int ix = std::clamp(static_cast<int>(std::floor((start.x() - g.origin.x()) / g.cell_size)), 0, g.num_x - 1);
  int iy = std::clamp(static_cast<int>(std::floor((start.y() - g.origin.y()) / g.cell_size)), 0, g.num_y - 1);
  // Where the ray first leaves cell `cell` along axis k, and the distance between crossings
  // (infinite for a ray parallel to that axis's cell walls).
  auto first_crossing = [&](int k, int cell) {
    if (std::isinf(inverse_direction(k))) return inf;
    const double boundary = g.origin(k) + (d(k) > 0 ? cell + 1 : cell) * g.cell_size;
    return (boundary - o(k)) * inverse_direction(k);
  };
  double next_x = first_crossing(0, ix), next_y = first_crossing(1, iy);
  const double step_x = g.cell_size * std::abs(inverse_direction.x());
  const double step_y = g.cell_size * std::abs(inverse_direction.y());
  while (true) {
    for (const int object : g.cells[static_cast<size_t>(iy) * g.num_x + ix]) intersect_object(objects_[object]);
    const double cell_exit = std::min(next_x, next_y);
    if ((best && best->t <= cell_exit) || cell_exit > t_end) break;
    if (next_x < next_y) {
      ix += d.x() > 0 ? 1 : -1;
      next_x += step_x;
    } else {
      iy += d.y() > 0 ? 1 : -1;
      next_y += step_y;
    }
    if (ix < 0 || iy < 0 || ix >= g.num_x || iy >= g.num_y) break;
  }
  return best;
}

void SceneGeometry::BuildObjectGrid(double cell_size) {
  THROW_CHECK_GT(cell_size, 0);
  grid_.reset();
  if (objects_.empty()) return;
  ObjectGrid g;
  Eigen::Vector3d lower = objects_[0].lower, upper = objects_[0].upper;
  for (const BoundedObject& object : objects_) {
    lower = lower.cwiseMin(object.lower);
    upper = upper.cwiseMax(object.upper);
  }
  g.cell_size = cell_size;
  g.origin = lower.head<2>();
  g.z_lower = lower.z();
  g.z_upper = upper.z();
  g.num_x = std::max(1, static_cast<int>(std::ceil((upper.x() - lower.x()) / cell_size)));
  g.num_y = std::max(1, static_cast<int>(std::ceil((upper.y() - lower.y()) / cell_size)));
  g.cells.resize(static_cast<size_t>(g.num_x) * g.num_y);
  auto cell_of = [&](double value, double origin, int count) {
    return std::clamp(static_cast<int>(std::floor((value - origin) / cell_size)), 0, count - 1);
  };
  for (size_t i = 0; i < objects_.size(); ++i) {
    const BoundedObject& object = objects_[i];
    for (int y = cell_of(object.lower.y(), g.origin.y(), g.num_y); y <= cell_of(object.upper.y(), g.origin.y(), g.num_y); ++y) {
      for (int x = cell_of(object.lower.x(), g.origin.x(), g.num_x); x <= cell_of(object.upper.x(), g.origin.x(), g.num_x); ++x) {
        g.cells[static_cast<size_t>(y) * g.num_x + x].push_back(static_cast<int>(i));
      }
    }
  }
  grid_ = std::move(g);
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
