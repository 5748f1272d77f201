// `colmap gs_train --image_path images --input_path sparse/0 --output_path gs [--GsTrain.*]`
#include <iostream>

#include "colmap_ext/controllers/option_manager.h"
#include "colmap_ext/exe/commands.h"
#include "colmap_ext/exe/gs_train_command.h"
#include "colmap_ext/exe/gs_train_option_registration.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "gs_trainer/train/gs_train.h"

namespace salientgs {

namespace {

// The command line of `options`: its paths and its section.
void RegisterCommandOptions(OptionManager* om, GsTrainCommandOptions* options) {
  om->AddRequiredOption("image_path", &options->image_path, "folder of the (undistorted) images");
  om->AddRequiredOption("input_path", &options->input_path, "COLMAP sparse model folder (bin or txt)");
  om->AddRequiredOption("output_path", &options->output_path,
                        "output folder (point_cloud.ply, checkpoint, metrics.json)");
  RegisterGsTrainOptions(om, &options->train);
}

// Check(); the messages name the option.
bool CheckTrainOptions(const GsTrainOptions& options) {
  if (!options.Check()) {
    std::cerr << "colmap gs_train: invalid options (see above)" << std::endl;
    return false;
  }
  return true;
}

// Every option of `options`, as the command's INI file.
void WriteCommandIni(const std::string& path, const GsTrainCommandOptions& options) {
  GsTrainCommandOptions values = options;
  OptionManager om("gs_train");
  RegisterCommandOptions(&om, &values);
  om.WriteIni(path);
}

}  // namespace

bool ParseGsTrainSectionOptions(const std::vector<std::string>& section_args, GsTrainCommandOptions* options) {
  GsTrainCommandOptions parsed = *options;
  OptionManager om("gs_train");
  RegisterGsTrainOptions(&om, &parsed.train);
  if (!om.Parse(section_args) || !CheckTrainOptions(parsed.train)) return false;
  *options = parsed;
  return true;
}

int RunGsTrainCommand(const GsTrainCommandOptions& options) {
  if (!CheckTrainOptions(options.train)) return 1;
  try {
    RunGsTrainImpl(options.image_path, options.input_path, options.output_path, options.train,
                   [&](const std::string& dir) { WriteCommandIni(JoinPaths(dir, "gs_train.ini"), options); });
  } catch (const std::exception& e) {
    std::cerr << "colmap gs_train: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}

int RunGsTrain(int argc, char** argv) {
  GsTrainCommandOptions options;
  OptionManager om("gs_train");
  RegisterCommandOptions(&om, &options);
  if (!om.Parse(argc, argv)) return om.HelpRequested() ? 0 : 1;
  return RunGsTrainCommand(options);
}

}  // namespace salientgs
