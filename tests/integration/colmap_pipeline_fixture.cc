#include "tests/integration/colmap_pipeline_fixture.h"

#include <glog/logging.h>

#include <set>
#include <sstream>

#include "colmap_ext/controllers/colmap_runner.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"
#include "colmap_ext/util/timer.h"

namespace salientgs {
namespace testing {
namespace {

// Small and fast: ~10 views of 400x300, CPU SIFT on 2 threads.
SyntheticSceneOptions PipelineSceneOptions() {
  SyntheticSceneOptions options;
  options.num_views = 10;
  options.width = 400;
  options.height = 300;
  options.num_points = 2000;
  return options;
}

void RunStep(const std::string& command, const std::vector<std::string>& args, const std::string& log_path,
             double* seconds) {
  Timer timer;
  ColmapRunOptions run;
  run.log_path = log_path;
  RunColmapCommand(command, args, run);
  *seconds = timer.ElapsedSeconds();
}

std::unique_ptr<ColmapPipelineRun> RunPipeline() {
  auto run = std::make_unique<ColmapPipelineRun>();
  run->options = PipelineSceneOptions();
  run->image_path = run->dir.File("images");
  run->database_path = run->dir.File("database.db");
  run->sparse_path = run->dir.File("sparse");
  run->extractor_log = run->dir.File("feature_extractor.log");
  run->matcher_log = run->dir.File("exhaustive_matcher.log");
  run->mapper_log = run->dir.File("mapper.log");

  Timer timer;
  run->scene = SynthesizeScene(run->options);
  WriteSyntheticScene(run->scene, run->dir.path(), run->options);
  run->seconds_render = timer.ElapsedSeconds();

  // One SIMPLE_RADIAL camera with the true focal as prior (k starts at 0),
  // so every verified pair can be CALIBRATED and the mapper refines f and k.
  const Camera& gt_camera = run->scene.ground_truth.GetCamera(1);
  std::ostringstream params;
  params.precision(17);
  params << gt_camera.FocalLengthX() << "," << gt_camera.PrincipalPointX() << "," << gt_camera.PrincipalPointY()
         << ",0";
  RunStep("feature_extractor",
          {"--database_path", run->database_path, "--image_path", run->image_path, "--ImageReader.single_camera",
           "1", "--ImageReader.camera_model", "SIMPLE_RADIAL", "--ImageReader.camera_params", params.str(),
           "--SiftExtraction.num_threads", "2", "--SiftExtraction.max_image_size", "640"},
          run->extractor_log, &run->seconds_extract);
  RunStep("exhaustive_matcher",
          {"--database_path", run->database_path, "--SiftMatching.num_threads", "2"}, run->matcher_log,
          &run->seconds_match);
  CreateDirIfNotExists(run->sparse_path);
  RunStep("mapper",
          {"--database_path", run->database_path, "--image_path", run->image_path, "--output_path",
           run->sparse_path, "--Mapper.num_threads", "2"},
          run->mapper_log, &run->seconds_map);

  // "Name: view_000.png" ... "Camera: #1 - SIMPLE_RADIAL" ... "Features: 1371" per image.
  std::string name;
  std::set<std::string> cameras;
  for (const std::string& raw : Split(ReadTextFile(run->extractor_log), "\n")) {
    const std::string line = Trim(raw);
    if (StartsWith(line, "Name:")) name = Trim(line.substr(5));
    if (StartsWith(line, "Camera:")) cameras.insert(Trim(Split(line.substr(7), "-")[0]));
    if (StartsWith(line, "Features:") && !name.empty()) {
      run->extracted_features[name] = std::stoul(Trim(line.substr(9)));
    }
  }
  run->extracted_cameras = cameras.size();
  LOG(INFO) << "COLMAP pipeline on the synthetic scene: render " << FormatDuration(run->seconds_render)
            << ", feature_extractor " << FormatDuration(run->seconds_extract) << ", exhaustive_matcher "
            << FormatDuration(run->seconds_match) << ", mapper " << FormatDuration(run->seconds_map);
  return run;
}

}  // namespace

const ColmapPipelineRun* GetColmapPipelineRun(std::string* why) {
  if (RealColmapExecutable().empty()) {
    *why = "the real COLMAP binary is absent (apt-get install colmap)";
    return nullptr;
  }
  // Built once per test binary; a failure is remembered and re-thrown.
  static std::unique_ptr<ColmapPipelineRun> run;
  static std::string failure;
  if (!run && failure.empty()) {
    try {
      run = RunPipeline();
    } catch (const std::exception& e) {
      failure = e.what();
    }
  }
  if (!failure.empty()) THROW_ERROR("The COLMAP pipeline failed: " << failure);
  return run.get();
}

std::map<std::string, std::string> ParseKeyValueLines(const std::string& text) {
  std::map<std::string, std::string> values;
  for (std::string line : Split(text, "\n")) {
    // glog lines look like "I20261213 22:16:17.846810 27631 file.cc:195] Key: value".
    const size_t bracket = line.find("] ");
    if (bracket != std::string::npos && !line.empty() && (line[0] == 'I' || line[0] == 'W')) {
      line = line.substr(bracket + 2);
    }
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    values[Trim(line.substr(0, colon))] = Trim(line.substr(colon + 1));
  }
  return values;
}

std::map<std::string, std::string> RunModelAnalyzer(const std::string& model_dir, const std::string& log_path) {
  ColmapRunOptions run;
  run.log_path = log_path;
  RunColmapCommand("model_analyzer", {"--path", model_dir}, run);
  return ParseKeyValueLines(ReadTextFile(log_path));
}

}  // namespace testing
}  // namespace salientgs
