#include "colmap_ext/synthetic/procedural_texture.h"

#include <algorithm>
#include <cmath>

#include "colmap_ext/util/logging.h"

namespace salientgs {
namespace {

// Low-bias 32-bit integer finaliser (Wellons' "lowbias32").
uint32_t Mix(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

double ToUnit(uint32_t h) { return (h >> 8) * (1.0 / 16777216.0); }  // [0, 1)

uint32_t CellHash(int64_t ix, int64_t iy, uint32_t seed) {
  return HashCombine(HashCombine(seed, static_cast<uint32_t>(ix)), static_cast<uint32_t>(iy));
}

double Quintic(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }

// 1 inside distance `radius`, 0 outside, linear ramp of `softness` across the edge.
double Coverage(double distance, double radius, double softness) {
  return std::clamp((radius - distance) / softness + 0.5, 0.0, 1.0);
}

// A saturated random colour from a hash.
Eigen::Vector3d RandomColor(uint32_t h) {
  Eigen::Vector3d c(ToUnit(Mix(h + 1)), ToUnit(Mix(h + 2)), ToUnit(Mix(h + 3)));
  // Spread the channels apart so that colours are vivid, not greyish.
  const double mean = c.mean();
  c = (c.array() - mean) * 1.8 + mean;
  return c.cwiseMax(0.0).cwiseMin(1.0);
}

double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-18), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

}  // namespace

uint32_t HashCombine(uint32_t h, uint32_t value) { return Mix(h ^ Mix(value + 0x9e3779b9U)); }

double ValueNoise(double x, double y, uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const int64_t ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy);
  const double tx = Quintic(x - fx), ty = Quintic(y - fy);
  auto v = [&](int64_t a, int64_t b) { return 2.0 * ToUnit(CellHash(a, b, seed)) - 1.0; };
  const double top = v(ix, iy) + tx * (v(ix + 1, iy) - v(ix, iy));
  const double bottom = v(ix, iy + 1) + tx * (v(ix + 1, iy + 1) - v(ix, iy + 1));
  return top + ty * (bottom - top);
}

bool ProceduralTextureOptions::Check() const {
  CHECK_OPTION_GT(base_frequency, 0.0);
  CHECK_OPTION_GE(num_octaves, 1);
  CHECK_OPTION_GT(octave_gain, 0.0);
  CHECK_OPTION_LE(octave_gain, 1.0);
  CHECK_OPTION_GT(contrast, 0.0);
  CHECK_OPTION_GT(blob_cell_size, 0.0);
  CHECK_OPTION_GT(blob_min_radius, 0.0);
  CHECK_OPTION_GE(blob_max_radius, blob_min_radius);
  CHECK_OPTION_LE(blob_max_radius, blob_cell_size);
  CHECK_OPTION_GT(stroke_cell_size, 0.0);
  CHECK_OPTION_GE(strokes_per_cell, 0);
  CHECK_OPTION_GT(stroke_min_width, 0.0);
  CHECK_OPTION_GE(stroke_max_width, stroke_min_width);
  CHECK_OPTION_LE(1.6 * stroke_max_length, stroke_cell_size);
  CHECK_OPTION_GT(edge_softness, 0.0);
  return true;
}

Eigen::Vector3d ProceduralAlbedo(const Eigen::Vector2d& st, uint32_t seed,
                                 const ProceduralTextureOptions& options) {
  // 1. Base: a high-contrast luminance fBm (SIFT works on grey levels, so the
  // structure must be in the luminance) tinted by a low-frequency colour noise.
  double sum = 0, amplitude = 1, total = 0, frequency = options.base_frequency;
  for (int o = 0; o < options.num_octaves; ++o) {
    sum += amplitude * ValueNoise(st.x() * frequency, st.y() * frequency, HashCombine(seed, 100 + o));
    total += amplitude;
    amplitude *= options.octave_gain;
    frequency *= 2.0;
  }
  // fBm sums have a narrow distribution: stretch it to use the whole range.
  const double luminance = std::clamp(0.5 + options.contrast * sum / total, 0.03, 0.97);
  Eigen::Vector3d tint;
  for (int c = 0; c < 3; ++c) {
    tint(c) = 0.75 + 0.25 * ValueNoise(st.x() * 0.5 * options.base_frequency, st.y() * 0.5 * options.base_frequency,
                                       HashCombine(seed, 150 + c));
  }
  Eigen::Vector3d color = (luminance * tint).cwiseMin(1.0);

  // 2. Discs: the disc of a cell may reach into the neighbours, so look at 3x3 cells.
  const uint32_t blob_seed = HashCombine(seed, 200);
  const Eigen::Vector2d bc = st / options.blob_cell_size;
  const int64_t bx = static_cast<int64_t>(std::floor(bc.x())), by = static_cast<int64_t>(std::floor(bc.y()));
  for (int64_t cy = by - 1; cy <= by + 1; ++cy) {
    for (int64_t cx = bx - 1; cx <= bx + 1; ++cx) {
      const uint32_t h = CellHash(cx, cy, blob_seed);
      if (ToUnit(h) >= options.blob_probability) continue;
      const Eigen::Vector2d center =
          options.blob_cell_size * Eigen::Vector2d(cx + ToUnit(Mix(h ^ 11)), cy + ToUnit(Mix(h ^ 12)));
      const double radius = options.blob_min_radius +
                            (options.blob_max_radius - options.blob_min_radius) * ToUnit(Mix(h ^ 13));
      const double alpha = Coverage((st - center).norm(), radius, options.edge_softness);
      if (alpha > 0) color = (1 - alpha) * color + alpha * RandomColor(Mix(h ^ 14));
    }
  }

  // 3. Strokes, drawn on top.
  const uint32_t stroke_seed = HashCombine(seed, 300);
  const Eigen::Vector2d sc = st / options.stroke_cell_size;
  const int64_t sx = static_cast<int64_t>(std::floor(sc.x())), sy = static_cast<int64_t>(std::floor(sc.y()));
  for (int64_t cy = sy - 1; cy <= sy + 1; ++cy) {
    for (int64_t cx = sx - 1; cx <= sx + 1; ++cx) {
      const uint32_t cell = CellHash(cx, cy, stroke_seed);
      for (int k = 0; k < options.strokes_per_cell; ++k) {
        const uint32_t h = HashCombine(cell, k);
        const Eigen::Vector2d a =
            options.stroke_cell_size * Eigen::Vector2d(cx + ToUnit(Mix(h ^ 21)), cy + ToUnit(Mix(h ^ 22)));
        const double angle = 2 * M_PI * ToUnit(Mix(h ^ 23));
        const double length = options.stroke_max_length * (0.25 + 0.75 * ToUnit(Mix(h ^ 24)));
        // A two-segment glyph: the bend gives a corner with a unique angle.
        const Eigen::Vector2d b = a + length * Eigen::Vector2d(std::cos(angle), std::sin(angle));
        const double bend = angle + M_PI * (0.3 + 1.4 * ToUnit(Mix(h ^ 27)));
        const Eigen::Vector2d c = b + 0.6 * length * Eigen::Vector2d(std::cos(bend), std::sin(bend));
        const double width =
            options.stroke_min_width + (options.stroke_max_width - options.stroke_min_width) * ToUnit(Mix(h ^ 25));
        const double distance = std::min(DistanceToSegment(st, a, b), DistanceToSegment(st, b, c));
        const double alpha = Coverage(distance, 0.5 * width, options.edge_softness);
        if (alpha <= 0) continue;
        const Eigen::Vector3d ink = ToUnit(Mix(h ^ 26)) < 0.7 ? Eigen::Vector3d(0.05, 0.05, 0.07)
                                                               : Eigen::Vector3d(0.97, 0.96, 0.92);
        color = (1 - alpha) * color + alpha * ink;
      }
    }
  }
  return color;
}

}  // namespace salientgs
