// Options of report.html's analysis sections and viewer (flags of `colmap salientgs`).
#pragma once

#include <string>

namespace salientgs {

class OptionManager;

struct ReportOptions {
  // A ground-truth model of the same images (matched by name): pose errors and AUC.
  std::string gt_path;
  // Another model of the same images (e.g. COLMAP's mapper): a comparison column.
  std::string compare_model;
  // Seconds that model took, when known (< 0: unknown).
  double compare_seconds = -1;
  // The viewer loads at most this many Gaussians (the full PLY stays the product).
  int viewer_max_splats = 200000;

  bool Check() const;
  // Registers --gt_path, --compare_model, --compare_seconds, --viewer_max_splats.
  void Register(OptionManager* options);
};

}  // namespace salientgs
