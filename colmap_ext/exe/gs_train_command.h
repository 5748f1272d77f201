// `colmap gs_train` as a typed call: everything the command takes, as one
// struct, and the entry point that both its main (gs_train.cc, once argv is
// parsed) and the salientgs pipeline (pipeline_stages.cc) run in-process.
#pragma once

#include <string>
#include <vector>

#include "gs_trainer/train/gs_train_options.h"

namespace salientgs {

struct GsTrainCommandOptions {
  std::string image_path;   // --image_path: the (undistorted) images
  std::string input_path;   // --input_path: a COLMAP sparse model
  std::string output_path;  // --output_path
  GsTrainOptions train;     // --GsTrain.*
};

// Parses the command's --GsTrain.* options (no paths), as salientgs forwards them, into
// `options` and checks them as the command does; errors are printed naming the option,
// and `options` is left as it was.
bool ParseGsTrainSectionOptions(const std::vector<std::string>& section_args, GsTrainCommandOptions* options);

// The command after its parse: checks `options`, trains (gs_trainer/train/gs_train.h,
// RunGsTrainImpl) and writes gs_train.ini (every option it ran with) into the output.
// Errors are printed ("colmap gs_train: ..."); returns the command's exit code.
int RunGsTrainCommand(const GsTrainCommandOptions& options);

}  // namespace salientgs
