#include "colmap_ext/exe/pipeline_stages.h"


#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "colmap_ext/controllers/colmap_runner.h"
#include "colmap_ext/exe/pipeline_photos.h"
#include "colmap_ext/exe/pipeline_report.h"
#include "colmap_ext/global_sfm/first_order_mapper.h"
#include "colmap_ext/io/database.h"
#include "colmap_ext/io/model_io.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"
#include "colmap_ext/util/timer.h"

namespace fs = std::filesystem;

namespace salientgs {

const std::vector<std::string> PipelineOptions::kForwardedSections = {
    "ImageReader", "SiftExtraction", "SiftMatching", "FvMstMatching", "FirstOrderMapper", "GsTrain"};

bool PipelineOptions::Check() const {
  CHECK_OPTION_IMPL(!image_path.empty(), "--image_path", "no folder given");
  CHECK_OPTION_IMPL(ExistsDir(image_path), "--image_path", image_path << " is not a folder");
  CHECK_OPTION_IMPL(!workspace_path.empty(), "--workspace_path", "no folder given");
  CHECK_OPTION_IMPL(!ListInputPhotos(image_path, workspace_path).empty(), "--image_path",
                    image_path << " holds no image files (jpg, png, tif, bmp, ...)");
  CHECK_OPTION_IMPL(single_camera >= -1 && single_camera <= 1, "--single_camera", "must be -1, 0 or 1");
  return report.Check();
}

std::vector<std::string> PipelineOptions::Forwarded(const std::vector<std::string>& sections) const {
  std::vector<std::string> args;
  for (const auto& s : sections) {
    auto it = forwarded.find(s);
    if (it != forwarded.end()) args.insert(args.end(), it->second.begin(), it->second.end());
  }
  return args;
}

namespace {

bool ModelIsPinhole(const std::string& model_path) {
  const Reconstruction rec = ReadModel(model_path);
  for (const auto& [id, camera] : rec.Cameras()) {
    if (!camera.IsPinhole()) return false;
  }
  return true;
}

// Stage fingerprint: its arguments plus the upstream stage's stamp, so a rerun
// upstream (or changed options) invalidates everything downstream.
std::string Fingerprint(const std::vector<std::string>& args, const std::string& upstream_stamp) {
  std::ostringstream ss;
  for (const auto& a : args) ss << a << '\x1f';
  ss << '\x1e' << upstream_stamp;
  return std::to_string(std::hash<std::string>{}(ss.str()));
}

std::string StampPath(const std::string& workspace, const std::string& stage) {
  return JoinPaths(JoinPaths(workspace, ".salientgs"), stage + ".stamp");
}

std::string ReadStamp(const std::string& path) {
  if (!ExistsFile(path)) return "";
  return Trim(ReadTextFile(path));
}

void WriteStamp(const std::string& path, const std::string& fingerprint) {
  CreateDirIfNotExists(ParentPath(path));
  WriteFileAtomically(path, [&](const std::string& tmp) {
    std::ofstream f(tmp);
    // The completion time makes every finished run distinct for downstream stages.
    f << fingerprint << " " << std::chrono::system_clock::now().time_since_epoch().count() << "\n";
  });
}

// The exit code of one of our commands, run in-process through its typed entry point
// (which printed why it failed).
void RequireSuccess(const std::string& name, int rc) {
  if (rc != 0) THROW_ERROR("colmap " << name << " failed (exit code " << rc << "); see the messages above");
}

// A database file with SQLite's companions (-wal, -shm, -journal).
void RemoveDatabaseFiles(const std::string& path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(path + suffix, ec);
}

// Temporary siblings that an interrupted run left in the workspace (ours: "." + name + ".tmp.").
void RemoveStaleTemporaries(const std::string& ws) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(ws, ec)) {
    const std::string name = entry.path().filename().string();
    for (const char* ours : {".database.db.tmp.", ".undistorted.tmp.", ".report.html.tmp."}) {
      if (name.rfind(ours, 0) == 0) {
        fs::remove_all(entry.path(), ec);
        break;
      }
    }
  }
}

struct Stage {
  std::string name;
  std::vector<std::string> args;                  // what defines its result (its fingerprint)
  std::function<bool()> outputs_exist;
  std::function<void()> run;
  std::function<std::string()> summarize;
};

}  // namespace

bool RunPipeline(const PipelineOptions& options) {
  const std::string ws = options.workspace_path;
  const std::string database = JoinPaths(ws, "database.db");
  const std::string sparse = JoinPaths(ws, "sparse");
  const std::string model = JoinPaths(sparse, "0");
  const std::string gs = JoinPaths(ws, "gs");

  RemoveStaleTemporaries(ws);
  // The photos: listed by us, so COLMAP never reads what we wrote (a workspace inside --image_path).
  const std::vector<std::string> photos = ListInputPhotos(options.image_path, ws);
  if (WorkspaceInsideImages(options.image_path, ws)) {
    std::cout << "   the workspace lies inside --image_path: its output folders are not taken as photos" << std::endl;
  }
  const std::string image_list = JoinPaths(JoinPaths(ws, ".salientgs"), "image_list.txt");

  std::vector<Stage> stages;
  {
    std::vector<std::string> args = {"--image_path", options.image_path, "--image_list_path", image_list,
                                     "--SiftExtraction.use_gpu", options.use_gpu ? "1" : "0"};
    if (options.single_camera >= 0) {
      args.insert(args.end(), {"--ImageReader.single_camera", std::to_string(options.single_camera)});
    } else {
      args.insert(args.end(),
                  {"--ImageReader.single_camera", PhotosShareOneSize(options.image_path, photos) ? "1" : "0"});
    }
    const auto forwarded = options.Forwarded({"ImageReader", "SiftExtraction"});
    args.insert(args.end(), forwarded.begin(), forwarded.end());
    args.push_back("#images=" + PhotoListFingerprint(options.image_path, photos));
    stages.push_back({"feature_extractor", args,
                      [=] { return ExistsFile(database); },
                      [=] {
                        CreateDirIfNotExists(ParentPath(image_list));
                        WriteFileAtomically(image_list, [&](const std::string& tmp) {
                          std::ofstream f(tmp);
                          for (const std::string& name : photos) f << name << "\n";
                          if (!f) THROW_ERROR("Cannot write " << image_list);
                        });
                        // Extract into a temporary database, then move it into place.
                        const std::string tmp = TemporarySiblingPath(database);
                        std::vector<std::string> colmap_args = {"--database_path", tmp};
                        colmap_args.insert(colmap_args.end(), args.begin(), args.end() - 1);
                        ColmapRunOptions run_options;
                        run_options.log_path = JoinPaths(ws, "feature_extractor.log");
                        run_options.use_gpu = options.use_gpu;
                        try {
                          RunColmapCommand("feature_extractor", colmap_args, run_options);
                        } catch (...) {
                          RemoveDatabaseFiles(tmp);
                          throw;
                        }
                        fs::rename(tmp, database);
                      },
                      [=] {
                        std::string summary = SummarizeDatabaseFeatures(database);
                        const std::vector<std::string> skipped = PhotosMissingFromDatabase(database, photos);
                        if (!skipped.empty()) {
                          summary += "; COLMAP could not read " + std::to_string(skipped.size()) + " of " +
                                     std::to_string(photos.size()) + " image files:";
                          for (size_t k = 0; k < skipped.size() && k < 10; ++k) summary += " " + skipped[k];
                          if (skipped.size() > 10) summary += " ...";
                        }
                        return summary;
                      }});
  }
  {
    std::vector<std::string> args = options.Forwarded({"FvMstMatching", "SiftMatching"});
    stages.push_back({"fv_mst_matcher", args, [=] { return ExistsFile(database); },
                      [=] {
                        // Match on a copy so a failure leaves the extracted database intact.
                        const std::string tmp = TemporarySiblingPath(database);
                        fs::copy_file(database, tmp, fs::copy_options::overwrite_existing);
                        FvMstMatcherCommandOptions matcher = options.fv_mst_matcher;
                        matcher.database_path = tmp;
                        try {
                          RequireSuccess("fv_mst_matcher", RunFvMstMatcherCommand(matcher));
                        } catch (...) {
                          RemoveDatabaseFiles(tmp);
                          throw;
                        }
                        fs::rename(tmp, database);
                      },
                      [=] { return SummarizeDatabasePairs(database); }});
  }
  {
    std::vector<std::string> args = options.Forwarded({"FirstOrderMapper"});
    stages.push_back({"first_order_mapper", args, [=] { return ExistsDir(model); },
                      [=] {
                        FirstOrderMapperCommandOptions mapper = options.first_order_mapper;
                        mapper.database_path = database;
                        mapper.image_path = options.image_path;
                        mapper.output_path = sparse;
                        CreateDirIfNotExists(sparse);
                        RequireSuccess("first_order_mapper", RunFirstOrderMapperCommand(mapper));
                      },
                      [=] { return SummarizeModels(sparse, static_cast<int>(photos.size())); }});
  }
  if (!options.skip_training) {
    // gs_train renders pinhole cameras: undistort first when the mapper estimated distortion.
    const std::string undistorted = JoinPaths(ws, "undistorted");
    auto needs_undistortion = [=] { return !ModelIsPinhole(model); };
    stages.push_back({"image_undistorter", {},
                      [=] { return !needs_undistortion() || ExistsDir(JoinPaths(undistorted, "sparse")); },
                      [=] {
                        std::error_code ec;
                        fs::remove_all(undistorted, ec);
                        if (!needs_undistortion()) return;
                        WriteDirAtomically(undistorted, [&](const std::string& tmp) {
                          ColmapRunOptions run_options;
                          run_options.log_path = JoinPaths(ws, "image_undistorter.log");
                          RunColmapCommand("image_undistorter",
                                           {"--image_path", options.image_path, "--input_path", model,
                                            "--output_path", tmp, "--output_type", "COLMAP"},
                                           run_options);
                        });
                      },
                      [=] {
                        return needs_undistortion() ? "cameras undistorted to PINHOLE into " + undistorted
                                                    : std::string("cameras are already pinhole: nothing to do");
                      }});
    std::vector<std::string> args = options.Forwarded({"GsTrain"});
    stages.push_back({"gs_train", args, [=] { return ExistsFile(JoinPaths(gs, "metrics.json")); },
                      [=] {
                        const bool undistort = needs_undistortion();
                        GsTrainCommandOptions train = options.gs_train;
                        train.image_path = undistort ? JoinPaths(undistorted, "images") : options.image_path;
                        train.input_path = undistort ? JoinPaths(undistorted, "sparse") : model;
                        train.output_path = gs;
                        RequireSuccess("gs_train", RunGsTrainCommand(train));
                      },
                      [=] { return SummarizeTraining(gs); }});
  }

  std::vector<StageRecord> records;
  std::string upstream;
  Timer total;
  for (size_t i = 0; i < stages.size(); ++i) {
    const Stage& stage = stages[i];
    const std::string stamp_path = StampPath(ws, stage.name);
    const std::string fingerprint = Fingerprint(stage.args, upstream);
    const std::string stamp = ReadStamp(stamp_path);
    StageRecord record;
    record.name = stage.name;
    std::cout << "\n== salientgs [" << i + 1 << "/" << stages.size() << "] " << stage.name << std::endl;
    if (!options.overwrite && stage.outputs_exist() && !stamp.empty() &&
        Split(stamp, " ")[0] == fingerprint) {
      record.skipped = true;
      std::cout << "   outputs are current (same inputs and options): skipped; --overwrite 1 redoes it"
                << std::endl;
    } else {
      Timer timer;
      try {
        std::error_code ec;
        fs::remove(stamp_path, ec);  // a half-finished stage is never taken as done
        stage.run();
      } catch (const Error& e) {
        std::cerr << "ERROR: stage " << stage.name << " failed: " << e.what() << "\n"
                  << "Finished stages are kept in " << ws << "; fix the problem and rerun the same command."
                  << std::endl;
        return false;
      }
      record.seconds = timer.ElapsedSeconds();
      WriteStamp(stamp_path, fingerprint);
    }
    upstream = ReadStamp(stamp_path);
    try {
      record.summary = stage.summarize();
    } catch (const Error& e) {
      record.summary = std::string("(cannot summarise: ") + e.what() + ")";
    }
    std::cout << "   " << record.summary << std::endl;
    records.push_back(record);
  }

  std::cout << "\n== salientgs summary (" << ws << ")\n";
  std::cout << std::left << std::setw(20) << "stage" << std::setw(12) << "time" << "result\n";
  for (const auto& r : records) {
    std::cout << std::left << std::setw(20) << r.name << std::setw(12)
              << (r.skipped ? "skipped" : FormatDuration(r.seconds)) << r.summary << "\n";
  }
  std::cout << std::left << std::setw(20) << "total" << FormatDuration(total.ElapsedSeconds()) << std::endl;
  for (const std::string& reason : ReadSuspectReasons(JoinPaths(ws, "sparse"))) {
    std::cout << "WARNING: suspect SfM model: " << reason << std::endl;
  }
  WritePipelineReport(options, records);
  return true;
}

}  // namespace salientgs
