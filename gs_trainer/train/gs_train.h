// `colmap gs_train` without the command line: read the model and images,
// train, write <output_path>/{point_cloud.ply, checkpoint, renders/, sparse/0,
// metrics.json, training_log.csv}.
//
// Nothing in <output_path> changes until a run has finished: after every input
// was read and checked, training runs in the sibling <output_path>.partial
// (its checkpoints too), which replaces <output_path> once all outputs are
// written. An interrupted run leaves only that sibling; --GsTrain.resume 1
// continues it (or, without one, a finished run's final checkpoint), after
// checking that the checkpoint belongs to this model, split and image size.
#pragma once

#include <functional>
#include <string>

#include "gs_trainer/train/gs_train_options.h"
#include "gs_trainer/train/metrics.h"

namespace salientgs {

// The working folder of a run into `output_path`.
std::string GsTrainWorkPath(const std::string& output_path);

// Throws salientgs::Error (with a message naming the file/option) on bad input.
// `write_settings(dir)`, when set, is called with the working folder once the
// inputs are checked (the command writes its gs_train.ini there).
TrainingReport RunGsTrainImpl(const std::string& image_path, const std::string& input_path,
                              const std::string& output_path, const GsTrainOptions& options,
                              const std::function<void(const std::string& dir)>& write_settings = nullptr);

}  // namespace salientgs
