// Shared state of the real-COLMAP integration tests: a small synthetic scene
// rendered once, then COLMAP 3.8's feature_extractor + exhaustive_matcher +
// mapper run once on it (CPU, through RunColmapCommand). Every test of the
// suite reads the results with OUR readers and checks them against COLMAP's
// own printouts and against the generator's ground truth.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "colmap_ext/synthetic/synthetic_scene.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace testing {

struct ColmapPipelineRun {
  TempDir dir;
  SyntheticSceneOptions options;
  SyntheticScene scene;
  std::string image_path, database_path, sparse_path;
  std::string extractor_log, matcher_log, mapper_log;
  // From the feature_extractor log: image name -> "Features:" count, and the
  // number of distinct camera ids it printed.
  std::map<std::string, size_t> extracted_features;
  size_t extracted_cameras = 0;
  double seconds_render = 0, seconds_extract = 0, seconds_match = 0, seconds_map = 0;
};

// Runs the pipeline on first use; nullptr (with `why`) when COLMAP is absent.
// Throws when a COLMAP step fails (the test then fails, it does not skip).
const ColmapPipelineRun* GetColmapPipelineRun(std::string* why);

// Runs `colmap model_analyzer --path model_dir` and returns its "Key: value"
// lines (e.g. "Registered images" -> "10", "Mean reprojection error" -> "0.35px").
std::map<std::string, std::string> RunModelAnalyzer(const std::string& model_dir, const std::string& log_path);

// "Key: value" lines of a COLMAP log (glog prefixes removed).
std::map<std::string, std::string> ParseKeyValueLines(const std::string& text);

}  // namespace testing
}  // namespace salientgs
