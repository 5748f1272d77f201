// The sections of report.html that answer "is this good?": what joint training
// did to the poses (and their error against a ground truth), the held-out
// views' numbers, the training curves, and a comparison with another model.
// Each returns an HTML <section> (empty when its inputs are absent).
#pragma once

#include <sstream>
#include <string>
#include <vector>

#include "colmap_ext/exe/report_options.h"

namespace salientgs {

struct PipelineOptions;
struct StageRecord;

// Camera centres and viewing directions of the SfM model and of the refined one
// (gs/sparse/0), per-view rotation and centre changes; with a ground truth, the
// errors of both after a similarity alignment.
std::string PoseChangeSection(const std::string& sfm_model, const std::string& refined_model,
                              const std::string& gt_path);

// Held-out PSNR/SSIM per view from gs/metrics.json (before and after the held-out
// pose fit), sortable; the worst view's render | photo | error map, whose PNGs
// are written into `files_dir` and linked as `files_url`/NAME.
std::string PerViewSection(const std::string& gs_path, const std::string& files_dir, const std::string& files_url);

// Curves of gs/training_log.csv and gs/eval_log.csv.
std::string TrainingCurvesSection(const std::string& gs_path);

// Our SfM model beside `options.compare_model`: registered images (of
// `num_images`), points, reprojection error, AUC against the ground truth,
// time (`our_seconds` < 0: not run this time).
std::string ComparisonSection(const std::string& our_model, int num_images, double our_seconds,
                              const ReportOptions& options);

// The sections above and the splat viewer, in the report's order, appended to
// `html`; their files go to <workspace>/report_files (replaced atomically).
void AppendAnalysisSections(const PipelineOptions& options, const std::vector<StageRecord>& records,
                            std::ostringstream* html);
// The style rules these sections use.
extern const char kAnalysisCss[];

}  // namespace salientgs
