// Development driver (not a test): runs the final bundle adjustment on a saved
// pre-BA model (`first_order_mapper --FirstOrderMapper.skip_bundle_adjustment 1`)
// and prints its summary and, with a ground truth, the pose accuracy.
//   bundle_adjustment_driver MODEL_DIR [GT_DIR|-] [option=value ...]
// Options: max_num_iterations, principal_point, linear_solver, preconditioner,
// function_tolerance, num_threads, num_refinement_rounds, max_num_observations,
// max_num_observations_per_image.
#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <string>

#include "colmap_ext/global_sfm/bundle_adjustment.h"
#include "colmap_ext/global_sfm/pose_evaluation.h"
#include "colmap_ext/io/model_io.h"
#include "colmap_ext/util/timer.h"

int main(int argc, char** argv) {
  using namespace salientgs;
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MODEL_DIR [GT_DIR|-] [option=value ...]\n", argv[0]);
    return 2;
  }
  Reconstruction model = ReadModel(argv[1]);
  const std::string gt_dir = argc > 2 ? argv[2] : "-";
  BundleAdjustmentOptions options;
  for (int k = 3; k < argc; ++k) {
    const std::string arg = argv[k];
    const size_t eq = arg.find('=');
    const std::string key = arg.substr(0, eq), value = eq == std::string::npos ? "" : arg.substr(eq + 1);
    bool ok = true;
    if (key == "max_num_iterations") options.max_num_iterations = std::atoi(value.c_str());
    else if (key == "principal_point") ok = EnumFromName(value, &options.principal_point);
    else if (key == "linear_solver") ok = EnumFromName(value, &options.linear_solver);
    else if (key == "function_tolerance") options.function_tolerance = std::atof(value.c_str());
    else if (key == "preconditioner") ok = EnumFromName(value, &options.preconditioner);
    else if (key == "num_threads") options.num_threads = std::atoi(value.c_str());
    else if (key == "num_refinement_rounds") options.num_refinement_rounds = std::atoi(value.c_str());
    else if (key == "max_num_observations") options.max_num_observations = std::strtoull(value.c_str(), nullptr, 10);
    else if (key == "max_num_observations_per_image") {
      options.max_num_observations_per_image = std::strtoull(value.c_str(), nullptr, 10);
    }
    else {
      std::fprintf(stderr, "unknown option %s\n", key.c_str());
      return 2;
    }
    if (!ok) {
      std::fprintf(stderr, "%s: '%s' is not a valid value\n", key.c_str(), value.c_str());
      return 2;
    }
  }
  double sum_t = 0, sum_t2 = 0;
  for (const auto& [id, point] : model.Points3D()) {
    sum_t += point.track.size();
    sum_t2 += static_cast<double>(point.track.size()) * point.track.size();
  }
  std::printf("%zu images, %zu points, %.0f observations, mean track %.2f, observation-weighted mean track %.2f\n",
              model.NumImages(), model.NumPoints3D(), sum_t, sum_t / std::max<size_t>(1, model.NumPoints3D()),
              sum_t2 / std::max(1.0, sum_t));
  BundleAdjustmentSummary s;
  Timer timer;
  const std::clock_t cpu_start = std::clock();  // all threads: steadier than wall time on a shared machine
  RunBundleAdjustment(options, &model, &s);
  const double cpu = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  std::printf("BA %.3f s (cpu %.3f s): %d solves, %d iterations, error %.5f -> %.5f px, pp %s (statistic %.3g), %zu points (%zu in solve), %zu obs, %zu filtered\n",
              timer.ElapsedSeconds(), cpu, s.num_solves, s.num_iterations, s.initial_mean_error, s.final_mean_error,
              s.principal_point_refined ? "free" : "fixed", s.principal_point_statistic, s.num_points,
              s.num_points_in_solve, s.num_observations, s.num_filtered_observations);
  for (const auto& [id, camera] : model.Cameras()) {
    if (id > 3) break;
    std::printf("camera %u:", static_cast<unsigned>(id));
    for (const double p : camera.params) std::printf(" %.6g", p);
    std::printf("\n");
  }
  if (gt_dir != "-") {
    const PoseEvaluation e = EvaluatePoses(model, ReadModel(gt_dir));
    std::printf("rot err median %.5f deg, max %.4f; AUC@1/3/5 %.2f %.2f %.2f; registered %d/%d\n", e.median_rotation_error,
                e.max_rotation_error, e.auc1, e.auc3, e.auc5, e.num_registered, e.num_gt_images);
  }
  return 0;
}
