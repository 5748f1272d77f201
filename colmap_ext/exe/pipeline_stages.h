// The stages of `colmap salientgs` and the bookkeeping that makes it resumable.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "colmap_ext/exe/report_options.h"

namespace salientgs {

struct PipelineOptions {
  std::string image_path;
  std::string workspace_path;
  // Redo every stage even when its outputs are current.
  bool overwrite = false;
  // -1: one shared camera when all images have the same size; 0/1 force it.
  int single_camera = -1;
  // GPU SIFT in COLMAP (Debian's build needs a display for it).
  bool use_gpu = false;
  // Stop after the SfM stages.
  bool skip_training = false;
  // report.html's ground truth, comparison and viewer.
  ReportOptions report;

  // Pass-through sections and the stage each goes to.
  static const std::vector<std::string> kForwardedSections;
  std::map<std::string, std::vector<std::string>> forwarded;  // section -> ["--S.k", "v", ...]

  bool Check() const;
  // The forwarded arguments of these sections, concatenated.
  std::vector<std::string> Forwarded(const std::vector<std::string>& sections) const;
};

// What one stage did, for the closing table and the report.
struct StageRecord {
  std::string name;
  bool skipped = false;
  double seconds = 0;
  std::string summary;  // e.g. "10 images, 8123 keypoints/image"
};

// Runs the stages (feature_extractor, fv_mst_matcher, first_order_mapper,
// image_undistorter when the cameras have distortion, gs_train); prints progress and a closing table. Returns false
// (after printing which stage failed and why) when a stage fails; finished
// stages are kept.
bool RunPipeline(const PipelineOptions& options);

}  // namespace salientgs
