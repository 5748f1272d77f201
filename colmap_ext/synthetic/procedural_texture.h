// Procedural, multi-scale, non-repetitive surface texture for rendered
// synthetic scenes. SIFT needs blob- and corner-like structure at several
// scales without repeats (repeats create ambiguous matches), so the albedo is
// the sum of three layers, all driven by integer-lattice hashes (never periodic):
//   1. a high-contrast luminance value-noise fBm (5 octaves) with a slowly
//      varying colour tint,
//   2. randomly coloured discs of random radius ("blobs", one per cell at most),
//   3. dark or bright line strokes of random direction, length and width
//      ("text-like" marks that give corners).
// Coordinates are surface units (world units along the surface), so the
// texture has the same physical scale on every surface.
#pragma once

#include <cstdint>

#include <Eigen/Core>

namespace salientgs {

struct ProceduralTextureOptions {
  double base_frequency = 1.5;   // cycles per unit of the coarsest noise octave
  int num_octaves = 5;
  double octave_gain = 0.7;      // amplitude ratio of successive octaves
  double contrast = 1.6;         // luminance = 0.5 + contrast * normalised fBm (clamped)
  double blob_cell_size = 0.3;   // at most one disc per cell
  double blob_probability = 0.4;
  double blob_min_radius = 0.04;
  double blob_max_radius = 0.13;
  double stroke_cell_size = 0.45;
  int strokes_per_cell = 2;
  double stroke_min_width = 0.012;
  double stroke_max_width = 0.03;
  double stroke_max_length = 0.25;  // first segment; the glyph reaches 1.6x this
  double edge_softness = 0.006;  // anti-aliasing width of disc / stroke edges

  bool Check() const;
};

// Albedo in [0, 1]^3 at surface coordinates `st` of the surface with `seed`.
Eigen::Vector3d ProceduralAlbedo(const Eigen::Vector2d& st, uint32_t seed,
                                 const ProceduralTextureOptions& options = {});

// Integer hash helpers (exposed for tests).
uint32_t HashCombine(uint32_t h, uint32_t value);
// Value noise in [-1, 1], C2-smooth, at lattice spacing 1.
double ValueNoise(double x, double y, uint32_t seed);

}  // namespace salientgs
