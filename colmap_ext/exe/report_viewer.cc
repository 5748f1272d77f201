#include "colmap_ext/exe/report_viewer.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numeric>
#include <set>
#include <sstream>

#include "colmap_ext/exe/report_html.h"
#include "colmap_ext/io/model_io.h"
#include "colmap_ext/util/bitmap.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/json.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/subprocess.h"
#include "gs_trainer/io/ply_io.h"
#include "gs_trainer/train/metrics.h"

namespace fs = std::filesystem;

namespace salientgs {
namespace {

constexpr int kPhotoWidth = 480;   // photos beside the viewer are shown at most this wide
constexpr double kShC0 = 0.28209479177387814;  // the DC band's constant

float Sigmoid(float x) { return 1.f / (1.f + std::exp(-x)); }

uint8_t UnitToByte(double v) { return static_cast<uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); }

void AppendFloat(std::string* out, float v) {
  char bytes[4];
  std::memcpy(bytes, &v, 4);  // the format is little-endian, as every platform we build for
  out->append(bytes, 4);
}

// Robust centre (per-axis median of the positions) and radius (80th percentile
// distance from it) of the Gaussians the viewer loads.
void SceneExtent(const std::vector<float>& means, const std::vector<size_t>& keep, double center[3],
                 double* radius) {
  std::vector<double> axis(keep.size());
  for (int c = 0; c < 3; ++c) {
    for (size_t i = 0; i < keep.size(); ++i) axis[i] = means[3 * keep[i] + c];
    std::nth_element(axis.begin(), axis.begin() + axis.size() / 2, axis.end());
    center[c] = axis.empty() ? 0 : axis[axis.size() / 2];
  }
  std::vector<double> dist(keep.size());
  for (size_t i = 0; i < keep.size(); ++i) {
    double d2 = 0;
    for (int c = 0; c < 3; ++c) d2 += std::pow(means[3 * keep[i] + c] - center[c], 2);
    dist[i] = std::sqrt(d2);
  }
  *radius = 1.0;
  if (dist.empty()) return;
  const size_t k = std::min(dist.size() - 1, dist.size() * 8 / 10);
  std::nth_element(dist.begin(), dist.begin() + k, dist.end());
  *radius = std::max(dist[k], 1e-6);
}

// The indices EncodeSplats keeps, ascending.
std::vector<size_t> SelectSplats(const GaussianParams& p, int max_splats) {
  std::vector<size_t> order(p.Size());
  std::iota(order.begin(), order.end(), 0);
  if (order.size() <= static_cast<size_t>(max_splats)) return order;
  std::vector<double> weight(p.Size());
  for (size_t i = 0; i < p.Size(); ++i) {
    float s[3] = {p.log_scales[3 * i], p.log_scales[3 * i + 1], p.log_scales[3 * i + 2]};
    std::sort(s, s + 3);
    weight[i] = Sigmoid(p.opacity_logits[i]) * std::exp(static_cast<double>(s[1]) + s[2]);
  }
  std::nth_element(order.begin(), order.begin() + max_splats, order.end(),
                   [&](size_t a, size_t b) { return weight[a] > weight[b]; });
  order.resize(max_splats);
  std::sort(order.begin(), order.end());
  return order;
}

std::string EncodeSelected(const GaussianParams& p, const std::vector<size_t>& keep) {
  std::string out;
  out.reserve(keep.size() * 32);
  const int K = p.K();
  for (size_t i : keep) {
    for (int c = 0; c < 3; ++c) AppendFloat(&out, p.means[3 * i + c]);
    for (int c = 0; c < 3; ++c) AppendFloat(&out, std::exp(p.log_scales[3 * i + c]));
    for (int c = 0; c < 3; ++c) out.push_back(static_cast<char>(UnitToByte(0.5 + kShC0 * p.sh[(i * K) * 3 + c])));
    out.push_back(static_cast<char>(UnitToByte(Sigmoid(p.opacity_logits[i]))));
    double q[4], norm = 0;
    for (int c = 0; c < 4; ++c) norm += std::pow(q[c] = p.quats[4 * i + c], 2);
    norm = std::sqrt(std::max(norm, 1e-30));
    for (int c = 0; c < 4; ++c) {
      out.push_back(static_cast<char>(std::clamp<long>(std::lround(q[c] / norm * 128 + 128), 0, 255)));
    }
  }
  return out;
}

std::set<std::string> HeldOutNames(const std::string& metrics_path) {
  std::set<std::string> names;
  if (!ExistsFile(metrics_path)) return names;
  const TrainingReport metrics = ReadMetricsJson(metrics_path);
  if (metrics.split != "test") return names;
  for (const ViewMetrics& v : metrics.views) names.insert(v.name);
  return names;
}

// A photo scaled down to at most kPhotoWidth pixels wide, as JPEG.
void WritePhoto(const std::string& source, const std::string& target) {
  Bitmap photo = ReadBitmap(source, 3);
  const int factor = (photo.width + kPhotoWidth - 1) / kPhotoWidth;
  if (factor > 1) photo = DownscaleBitmap(photo, factor);
  WriteBitmap(target, photo, 85);
}

}  // namespace

std::string FindReportViewerScript() {
  if (const char* env = std::getenv("SALIENTGS_REPORT_VIEWER_JS")) return ExistsFile(env) ? env : "";
  const std::string exe = CurrentExecutablePath();
  if (exe.empty()) return "";
  const std::string path =
      (fs::path(exe).parent_path().parent_path() / "share" / "salientgs" / "report_viewer.js").string();
  return ExistsFile(path) ? path : "";
}

std::string EncodeSplats(const GaussianParams& params, int max_splats) {
  return EncodeSelected(params, SelectSplats(params, max_splats));
}

std::string SplatViewerSection(const ViewerInputs& in, const std::string& files_dir, const std::string& files_url) {
  if (!ExistsFile(in.ply_path) || !ExistsDir(in.model_path)) return "";
  const std::string script = FindReportViewerScript();
  if (script.empty()) {
    std::cerr << "WARNING: the report's splat viewer is not built (run scripts/install_deps.sh, then build again)"
              << std::endl;
    return "<section id=\"viewer\"><h2>Trained scene</h2><p>The splat viewer is not built: run "
           "<code>scripts/install_deps.sh</code> (it installs the viewer's npm packages), build again and rerun. "
           "The scene is in " + HtmlEscape(in.ply_path) + ".</p></section>";
  }
  const GaussianParams params = ReadGaussianPly(in.ply_path);
  const std::vector<size_t> keep = SelectSplats(params, in.max_splats);
  const Reconstruction model = ReadModel(in.model_path);
  const std::set<std::string> held_out = HeldOutNames(in.metrics_path);

  CreateDirIfNotExists(JoinPaths(files_dir, "photos"));
  fs::copy_file(script, JoinPaths(files_dir, "report_viewer.js"), fs::copy_options::overwrite_existing);

  Json scene;
  scene["num_splats"] = keep.size();
  scene["total_splats"] = params.Size();
  double center[3], radius;
  SceneExtent(params.means, keep, center, &radius);
  scene["center"] = {center[0], center[1], center[2]};
  scene["radius"] = radius;
  std::vector<const Image*> images;
  for (const auto& [id, im] : model.Images()) images.push_back(&im);
  std::sort(images.begin(), images.end(), [](const Image* a, const Image* b) { return a->name < b->name; });
  std::ostringstream buttons;
  Json cameras = Json::array();
  for (const Image* im : images) {
    const std::string source = JoinPaths(in.photo_path, im->name);
    if (!ExistsFile(source)) continue;
    const std::string photo = "photos/" + std::to_string(cameras.size()) + ".jpg";
    WritePhoto(source, JoinPaths(files_dir, photo));
    const Camera& camera = model.GetCamera(im->camera_id);
    const Eigen::Matrix3d R = im->cam_from_world.rotation.toRotationMatrix();
    const Eigen::Vector3d& t = im->cam_from_world.translation;
    const bool is_held_out = held_out.count(im->name) > 0;
    Json c;
    c["name"] = im->name;
    c["held_out"] = is_held_out;
    c["R"] = {R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)};
    c["t"] = {t.x(), t.y(), t.z()};
    c["fx"] = camera.FocalLengthX();
    c["fy"] = camera.FocalLengthY();
    c["width"] = camera.width;
    c["height"] = camera.height;
    c["photo"] = files_url + "/" + photo;
    buttons << "<button data-camera=\"" << cameras.size() << "\"" << (is_held_out ? " class=\"held-out\"" : "")
            << ">" << HtmlEscape(im->name) << "</button>";
    cameras.push_back(std::move(c));
  }
  scene["cameras"] = std::move(cameras);
  scene["splats"] = Base64(EncodeSelected(params, keep));
  const std::string scene_path = JoinPaths(files_dir, "scene.js");
  WriteFileAtomically(scene_path, [&](const std::string& tmp) {
    std::ofstream f(tmp);
    f << "// Generated by colmap salientgs: the scene of report.html's splat viewer.\nwindow.SALIENTGS_SCENE = "
      << scene.dump() << ";\n";
    if (!f) THROW_ERROR("Cannot write " << scene_path);
  });

  std::ostringstream html;
  html << "<section id=\"viewer\"><h2>Trained scene</h2><p>" << keep.size() << " of " << params.Size()
       << " Gaussians";
  if (keep.size() < params.Size()) {
    html << " (those with the largest opacity &times; cross-section; <code>--viewer_max_splats</code> sets the cap,"
            " the full scene is " << HtmlEscape(in.ply_path) << ")";
  }
  html << ", colours without view dependence. Drag to orbit, right-drag to pan, scroll to zoom; a camera's button "
          "puts the view at its pose, with its photo beside it (held-out views in italics).</p>"
       << "<div class=\"row\"><div id=\"splat-viewer\"></div><figure><img id=\"viewer-photo\" alt=\"photo\">"
       << "<figcaption id=\"viewer-caption\"></figcaption></figure></div><div id=\"camera-buttons\">" << buttons.str()
       << "</div><script src=\"" << files_url << "/scene.js\"></script><script src=\"" << files_url
       << "/report_viewer.js\"></script><script>try{SalientViewer.start(document.getElementById('splat-viewer'),"
          "document.getElementById('camera-buttons'),document.getElementById('viewer-photo'),"
          "document.getElementById('viewer-caption'));}catch(e){document.getElementById('splat-viewer').textContent="
          "'The viewer could not start (it needs WebGL 2): '+e.message;console.error(e);}</script></section>";
  return html.str();
}

}  // namespace salientgs
