// `colmap evaluate_poses --model_path M --gt_path G`: pose accuracy of model M
// against a ground-truth model G (images matched by name), printed as JSON:
// Sim3 alignment of the centres, rotation errors, relative-pose AUC@1/3/5 deg.
#include <iostream>

#include "colmap_ext/controllers/option_manager.h"
#include "colmap_ext/exe/commands.h"
#include "colmap_ext/global_sfm/pose_evaluation.h"
#include "colmap_ext/io/model_io.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

int RunEvaluatePoses(int argc, char** argv) {
  std::string model_path, gt_path;
  OptionManager options("evaluate_poses");
  options.AddRequiredOption("model_path", &model_path, "the reconstruction to evaluate (a sparse model folder)");
  options.AddRequiredOption("gt_path", &gt_path, "the ground-truth sparse model folder (bin or txt)");
  if (!options.Parse(argc, argv)) return options.HelpRequested() ? 0 : 1;
  const Reconstruction model = ReadModel(model_path);
  const Reconstruction gt = ReadModel(gt_path);
  const PoseEvaluation evaluation = EvaluatePoses(model, gt);
  // Fewer than two common images leave nothing to align or compare: an error, not a table of infs.
  if (evaluation.num_registered < 2) {
    THROW_ERROR("evaluate_poses: " << model_path << " and " << gt_path << " have " << evaluation.num_registered
                                   << " image name(s) in common; at least 2 are needed");
  }
  std::cout << evaluation.ToJson() << std::endl;
  return 0;
}

}  // namespace salientgs
