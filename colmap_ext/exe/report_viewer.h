// The interactive splat viewer of report.html: Spark (@sparkjsdev/spark) on
// three.js, bundled into one classic script at build time from the npm packages
// that scripts/install_deps.sh installs (colmap_ext/exe/report_viewer/). A page
// opened as file:// may neither import ES modules nor fetch() local files, so
// the scene is handed over as a generated classic script as well.
#pragma once

#include <string>

#include "gs_trainer/render/backend.h"

namespace salientgs {

// The bundled viewer: $SALIENTGS_REPORT_VIEWER_JS when set, else
// <executable>/../share/salientgs/report_viewer.js (build and install trees). Empty when absent.
std::string FindReportViewerScript();

// The `max_splats` Gaussians that draw the most (opacity times the area of the
// ellipsoid's cross-section), in their original order, as the 32-byte records of
// the .splat format (position, scales, RGBA with the DC colour and the opacity,
// rotation as bytes) that the viewer loads.
std::string EncodeSplats(const GaussianParams& params, int max_splats);

struct ViewerInputs {
  std::string ply_path;      // gs/point_cloud.ply
  std::string model_path;    // the poses the Gaussians were trained with (gs/sparse/0)
  std::string photo_path;    // the folder of the images gs_train read
  std::string metrics_path;  // gs/metrics.json: which views were held out
  int max_splats = 200000;
};

// Writes the viewer's files into `files_dir` (report_viewer.js, scene.js, photos/)
// and returns the report's section, which links them as `files_url`/NAME.
// Without the bundled viewer, the section says how to get it.
std::string SplatViewerSection(const ViewerInputs& inputs, const std::string& files_dir, const std::string& files_url);

}  // namespace salientgs
