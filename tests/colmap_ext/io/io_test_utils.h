// Small synthetic COLMAP models and databases for the io tests.
#pragma once

#include <string>

#include "colmap_ext/io/database.h"
#include "colmap_ext/io/reconstruction.h"

namespace salientgs {
namespace testing {

struct SyntheticModelOptions {
  int num_cameras = 2;
  int num_images = 4;
  int num_points = 30;
  // Extra 2D points per image that observe no 3D point.
  int num_untriangulated = 3;
  // Use all eleven camera models in turn instead of SIMPLE_RADIAL/PINHOLE.
  bool all_camera_models = false;
  unsigned seed = 1;
};

// Cameras on a circle looking at the origin, points near the origin, 2D
// points = exact projections (+ a small offset), consistent tracks; ids are
// deliberately not in ascending insertion order to exercise order keeping.
Reconstruction MakeSyntheticReconstruction(const SyntheticModelOptions& options = {});

// Field-by-field equality (exact doubles), with a gtest failure naming the
// field; with ignore_order the record order may differ (COLMAP's writers use
// hash-map order).
void ExpectReconstructionsEqual(const Reconstruction& a, const Reconstruction& b,
                                bool ignore_order = false);

// The lines of a text file, sorted (to compare COLMAP's hash-ordered output).
std::vector<std::string> SortedLines(const std::string& text);

std::string ReadBytes(const std::string& path);
void WriteBytes(const std::string& path, const std::string& bytes);

// Runs the real COLMAP headless and returns its combined output; throws on failure.
std::string RunColmapForTest(const std::string& command, const std::vector<std::string>& args);

}  // namespace testing
}  // namespace salientgs
