// The stages of `colmap salientgs` and the bookkeeping that makes it resumable.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "colmap_ext/exe/first_order_mapper_command.h"
#include "colmap_ext/exe/fv_mst_matcher_command.h"
#include "colmap_ext/exe/gs_train_command.h"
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

  // The stages' sections, taken by salientgs as given: ImageReader and SiftExtraction
  // go to COLMAP's feature_extractor; the others are parsed into the typed options below.
  static const std::vector<std::string> kForwardedSections;
  std::map<std::string, std::vector<std::string>> forwarded;  // section -> ["--S.k", "v", ...]

  // Our stages' options, parsed from `forwarded` once (salientgs.cc) and passed to their
  // typed entry points; the paths are filled in by the pipeline. Their stage fingerprints
  // are still made of `forwarded`, so a workspace stays current across versions.
  FvMstMatcherCommandOptions fv_mst_matcher;          // FvMstMatching, SiftMatching
  FirstOrderMapperCommandOptions first_order_mapper;  // FirstOrderMapper
  GsTrainCommandOptions gs_train;                     // GsTrain (unparsed with --skip_training 1)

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
