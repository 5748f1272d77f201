#include "colmap_ext/exe/report_options.h"

#include "colmap_ext/controllers/option_manager.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

bool ReportOptions::Check() const {
  CHECK_OPTION_IMPL(gt_path.empty() || ExistsDir(gt_path), "--gt_path", gt_path << " is not a model folder");
  CHECK_OPTION_IMPL(compare_model.empty() || ExistsDir(compare_model), "--compare_model",
                    compare_model << " is not a model folder");
  CHECK_OPTION_IMPL(viewer_max_splats >= 1, "--viewer_max_splats", viewer_max_splats << " must be >= 1");
  return true;
}

void ReportOptions::Register(OptionManager* om) {
  om->AddDefaultOption("gt_path", &gt_path,
                       "ground-truth model of the same images (by name): pose errors and AUC in the report");
  om->AddDefaultOption("compare_model", &compare_model,
                       "another model of the same images (e.g. COLMAP's mapper), compared in the report");
  om->AddDefaultOption("compare_seconds", &compare_seconds, "the time that model took, when known (-1: unknown)");
  om->AddDefaultOption("viewer_max_splats", &viewer_max_splats,
                       "the report's splat viewer loads at most this many Gaussians (the most opaque and largest)");
}

}  // namespace salientgs
