// `colmap gs_train --image_path images --input_path sparse/0 --output_path gs [--GsTrain.*]`
#include <iostream>

#include "colmap_ext/controllers/option_manager.h"
#include "colmap_ext/exe/commands.h"
#include "colmap_ext/exe/gs_train_option_registration.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "gs_trainer/train/gs_train.h"

namespace salientgs {

namespace {

// The command's options and their registration, shared by the run and the check.
struct GsTrainCommand {
  std::string image_path, input_path, output_path;
  GsTrainOptions options;
  OptionManager om{"gs_train"};
  GsTrainCommand() {
    om.AddRequiredOption("image_path", &image_path, "folder of the (undistorted) images");
    om.AddRequiredOption("input_path", &input_path, "COLMAP sparse model folder (bin or txt)");
    om.AddRequiredOption("output_path", &output_path, "output folder (point_cloud.ply, checkpoint, metrics.json)");
    RegisterGsTrainOptions(&om, &options);
  }
};

}  // namespace

bool CheckGsTrainOptions(const std::vector<std::string>& args) {
  GsTrainCommand c;
  std::vector<std::string> a = {"--image_path", "-", "--input_path", "-", "--output_path", "-"};
  a.insert(a.end(), args.begin(), args.end());
  if (!c.om.Parse(a)) return false;
  if (!c.options.Check()) {
    std::cerr << "colmap gs_train: invalid options (see above)" << std::endl;
    return false;
  }
  return true;
}

int RunGsTrain(int argc, char** argv) {
  GsTrainCommand c;
  const std::string &image_path = c.image_path, &input_path = c.input_path, &output_path = c.output_path;
  const GsTrainOptions& options = c.options;
  OptionManager& om = c.om;
  if (!om.Parse(argc, argv)) return om.HelpRequested() ? 0 : 1;
  if (!options.Check()) {
    std::cerr << "colmap gs_train: invalid options (see above)" << std::endl;
    return 1;
  }
  try {
    RunGsTrainImpl(image_path, input_path, output_path, options,
                   [&](const std::string& dir) { om.WriteIni(JoinPaths(dir, "gs_train.ini")); });
  } catch (const std::exception& e) {
    std::cerr << "colmap gs_train: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}

}  // namespace salientgs
