// `colmap gs_train` without the command line: read the model and images,
// train, write <output_path>/{point_cloud.ply, checkpoint, renders/, metrics.json}.
#pragma once

#include <string>

#include "gs_trainer/train/gs_train_options.h"
#include "gs_trainer/train/metrics.h"

namespace salientgs {

// Throws salientgs::Error (with a message naming the file/option) on bad input;
// outputs of an earlier run stay intact until the new ones are complete.
TrainingReport RunGsTrainImpl(const std::string& image_path, const std::string& input_path,
                              const std::string& output_path, const GsTrainOptions& options);

}  // namespace salientgs
