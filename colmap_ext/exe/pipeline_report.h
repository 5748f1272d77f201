// One-line summaries of each stage's outputs and the HTML report of
// `colmap salientgs` (no network: images inline or in report_files/, plots as
// SVG, the splat viewer as classic scripts; see report_sections.h).
#pragma once

#include <string>
#include <vector>

#include "colmap_ext/exe/pipeline_stages.h"

namespace salientgs {

std::string SummarizeDatabaseFeatures(const std::string& database_path);
std::string SummarizeDatabasePairs(const std::string& database_path);
std::string SummarizeModel(const std::string& model_path);
// Every model of a sparse folder (0, 1, ...: one per view-graph component, largest first) and how
// many of `num_images` they register.
std::string SummarizeModels(const std::string& sparse_path, int num_images);
std::string SummarizeTraining(const std::string& gs_path);

// Writes <workspace>/report.html and <workspace>/report_files/ (atomically).
void WritePipelineReport(const PipelineOptions& options, const std::vector<StageRecord>& records);

}  // namespace salientgs
