// first_order_evaluate --model_path M --gt_path G: prints the pose accuracy of
// model M against the ground-truth model G (images matched by name) as JSON.
#include <iostream>

#include "colmap_ext/controllers/option_manager.h"
#include "colmap_ext/global_sfm/pose_evaluation.h"
#include "colmap_ext/io/model_io.h"
#include "colmap_ext/util/logging.h"

int main(int argc, char** argv) {
  std::string model_path, gt_path;
  salientgs::OptionManager options("first_order_evaluate");
  options.AddRequiredOption("model_path", &model_path, "the reconstruction to evaluate (a sparse model folder)");
  options.AddRequiredOption("gt_path", &gt_path, "the ground-truth sparse model folder (bin or txt)");
  if (!options.Parse(argc, argv)) return options.HelpRequested() ? 0 : 2;
  try {
    const salientgs::Reconstruction model = salientgs::ReadModel(model_path);
    const salientgs::Reconstruction gt = salientgs::ReadModel(gt_path);
    std::cout << salientgs::EvaluatePoses(model, gt).ToJson() << std::endl;
  } catch (const salientgs::Error& e) {
    std::cerr << "first_order_evaluate: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
