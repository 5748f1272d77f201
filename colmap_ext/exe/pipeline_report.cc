#include "colmap_ext/exe/pipeline_report.h"


#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iomanip>
#include <sstream>

#include "colmap_ext/exe/report_html.h"
#include "colmap_ext/exe/report_sections.h"
#include "colmap_ext/global_sfm/first_order_mapper.h"
#include "colmap_ext/io/database.h"
#include "colmap_ext/io/model_io.h"
#include "colmap_ext/util/bitmap.h"
#include "colmap_ext/util/file.h"
#include "gs_trainer/train/metrics.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"

namespace fs = std::filesystem;

namespace salientgs {
namespace {

// Top view (x-z plane, COLMAP's y points down) of points and camera centres, as SVG.
std::string LayoutSvg(const Reconstruction& rec) {
  std::vector<Eigen::Vector2d> points, centers;
  for (const auto& [id, p] : rec.Points3D()) points.emplace_back(p.xyz.x(), p.xyz.z());
  for (const auto& [id, im] : rec.Images()) {
    const Eigen::Vector3d c = im.ProjectionCenter();
    centers.emplace_back(c.x(), c.z());
  }
  std::vector<Eigen::Vector2d> all = centers;
  // Robust extent: ignore the 2 % most distant points.
  std::vector<Eigen::Vector2d> sorted = points;
  if (!sorted.empty()) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : sorted) mean += p;
    mean /= sorted.size();
    std::sort(sorted.begin(), sorted.end(),
              [&](const auto& a, const auto& b) { return (a - mean).norm() < (b - mean).norm(); });
    sorted.resize(std::max<size_t>(1, sorted.size() * 98 / 100));
    all.insert(all.end(), sorted.begin(), sorted.end());
  }
  if (all.empty()) return "<p>(empty model)</p>";
  Eigen::Vector2d lo = all[0], hi = all[0];
  for (const auto& p : all) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double size = 480, span = std::max((hi - lo).maxCoeff(), 1e-9);
  auto map = [&](const Eigen::Vector2d& p) {
    return Eigen::Vector2d(10 + (p.x() - lo.x()) / span * size, 10 + (hi.y() - p.y()) / span * size);
  };
  std::ostringstream svg;
  svg << std::fixed << std::setprecision(1) << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"500\" height=\"500\">"
      << "<rect width=\"500\" height=\"500\" fill=\"#fafafa\" stroke=\"#ccc\"/>";
  const size_t stride = std::max<size_t>(1, points.size() / 5000);
  for (size_t i = 0; i < points.size(); i += stride) {
    const auto q = map(points[i]);
    if (q.x() < 0 || q.y() < 0 || q.x() > 500 || q.y() > 500) continue;
    svg << "<circle cx=\"" << q.x() << "\" cy=\"" << q.y() << "\" r=\"0.8\" fill=\"#555\"/>";
  }
  for (const auto& c : centers) {
    const auto q = map(c);
    svg << "<circle cx=\"" << q.x() << "\" cy=\"" << q.y() << "\" r=\"4\" fill=\"#d33\"/>";
  }
  svg << "</svg>";
  return svg.str();
}

}  // namespace

std::string SummarizeDatabaseFeatures(const std::string& database_path) {
  const Database db(database_path, /*create=*/false, DatabaseAccess::kReadOnly);
  const size_t n = db.NumImages();
  std::ostringstream ss;
  ss << n << " images, " << (n ? db.NumKeypoints() / n : 0) << " keypoints/image";
  return ss.str();
}

std::string SummarizeDatabasePairs(const std::string& database_path) {
  const Database db(database_path, /*create=*/false, DatabaseAccess::kReadOnly);
  const size_t n = db.NumImages();
  std::ostringstream ss;
  ss << db.NumVerifiedPairs() << " verified pairs of " << db.NumMatchedPairs() << " matched (exhaustive: "
     << n * (n - 1) / 2 << ")";
  return ss.str();
}

std::string SummarizeModel(const std::string& model_path) {
  const Reconstruction rec = ReadModel(model_path);
  std::ostringstream ss;
  ss << rec.NumImages() << " images registered, " << rec.NumPoints3D() << " points, "
     << std::setprecision(3) << rec.ComputeMeanReprojectionError() << " px mean reprojection error";
  return ss.str();
}

std::string SummarizeModels(const std::string& sparse_path, int num_images) {
  std::vector<size_t> sizes;
  for (int k = 0; ExistsDir(JoinPaths(sparse_path, std::to_string(k))); ++k)
    sizes.push_back(ReadModel(JoinPaths(sparse_path, std::to_string(k))).NumImages());
  if (sizes.empty()) return "no model was written";
  std::string summary = SummarizeModel(JoinPaths(sparse_path, "0"));
  const std::vector<std::string> suspect = ReadSuspectReasons(sparse_path);
  if (!suspect.empty()) {
    summary += "; SUSPECT MODEL (the poses may be wrong):";
    for (size_t k = 0; k < suspect.size(); ++k) summary += (k ? "; " : " ") + suspect[k];
  }
  if (sizes.size() == 1) return summary;
  size_t total = 0;
  std::ostringstream ss;
  ss << "the view graph fell into " << sizes.size() << " components, reconstructed as " << sparse_path << "/0.."
     << sizes.size() - 1 << " with";
  for (size_t k = 0; k < sizes.size(); ++k) {
    ss << (k ? ", " : " ") << sizes[k];
    total += sizes[k];
  }
  ss << " images (" << total << " of " << num_images << " registered in all); the largest, " << sparse_path
     << "/0, is the one trained: " << summary;
  return ss.str();
}

std::string SummarizeTraining(const std::string& gs_path) {
  const TrainingReport metrics = ReadMetricsJson(JoinPaths(gs_path, "metrics.json"));
  std::ostringstream ss;
  const bool held_out = metrics.split == "test";
  ss << std::setprecision(4) << metrics.num_gaussians << " Gaussians, " << (held_out ? "held-out" : "training-view")
     << " PSNR " << metrics.MeanPsnr() << " dB, SSIM " << metrics.MeanSsim() << ", " << metrics.iterations_per_second
     << " it/s";
  const double fitted = metrics.MeanPsnrPoseFit();
  if (std::isfinite(fitted)) ss << ", PSNR after the held-out pose fit " << fitted << " dB";
  return ss.str();
}

void WritePipelineReport(const PipelineOptions& options, const std::vector<StageRecord>& records) {
  const std::string ws = options.workspace_path;
  std::ostringstream html;
  html << "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>SalientGS report</title><style>"
          "body{font-family:sans-serif;margin:2em;color:#222}table{border-collapse:collapse}"
          "td,th{border:1px solid #ccc;padding:4px 8px;text-align:left}img{max-width:360px;margin:4px}"
          ".pair{display:inline-block;margin:6px;vertical-align:top}" << kAnalysisCss << "</style></head><body>"
       << "<h1>SalientGS report</h1><p>Images: " << HtmlEscape(options.image_path)
       << "<br>Workspace: " << HtmlEscape(ws) << "</p><h2>Stages</h2><table id=\"stages\"><tr><th>stage</th>"
       << "<th>time</th><th>result</th></tr>";
  for (const auto& r : records) {
    html << "<tr><td>" << r.name << "</td><td>" << (r.skipped ? "skipped (current)" : FormatDuration(r.seconds))
         << "</td><td>" << HtmlEscape(r.summary) << "</td></tr>";
  }
  html << "</table>";
  const std::vector<std::string> suspect = ReadSuspectReasons(JoinPaths(ws, "sparse"));
  if (!suspect.empty()) {
    // Above everything built on the model: a low reprojection error does not mean right poses.
    html << "<div id=\"suspect\" style=\"border:2px solid #c00;background:#fee;padding:4px 12px;margin:1em 0\">"
         << "<h2>Suspect SfM model</h2><p>first_order_mapper flagged the model: its poses, and the splat "
         << "trained on them, may be wrong although the reprojection error is low.</p><ul>";
    for (const std::string& reason : suspect) html << "<li>" << HtmlEscape(reason) << "</li>";
    html << "</ul></div>";
  }
  const std::string model = JoinPaths(JoinPaths(ws, "sparse"), "0");
  if (ExistsDir(model)) {
    try {
      html << "<h2>Cameras (red) and points, top view</h2>" << LayoutSvg(ReadModel(model));
    } catch (const Error& e) {
      html << "<p>Model unreadable: " << HtmlEscape(e.what()) << "</p>";
    }
  }
  const std::string gs = JoinPaths(ws, "gs");
  AppendAnalysisSections(options, records, &html);
  // gs_train writes each held-out view as one PNG: render (left) | ground truth (right).
  const std::string renders = JoinPaths(gs, "renders");
  if (ExistsDir(renders)) {
    html << "<h2>Held-out views: render (left) | ground-truth photo (right)</h2>";
    for (const auto& name : ListFileNames(renders)) {
      if (!EndsWith(ToLower(name), ".png")) continue;
      html << "<div class=\"pair\">" << InlineImage(JoinPaths(renders, name), name) << "<br>"
           << HtmlEscape(name) << "</div>";
    }
  }
  // Lets a browser test read whether every inline image decoded.
  html << "<script>window.addEventListener('load',function(){var ok=0,bad=0;"
          "document.querySelectorAll('img').forEach(function(i){(i.complete&&i.naturalWidth>0)?ok++:bad++;});"
          "document.body.setAttribute('data-images-ok',ok);document.body.setAttribute('data-images-broken',bad);"
          "});</script>";
  html << SortableTablesScript() << "</body></html>\n";
  const std::string path = JoinPaths(ws, "report.html");
  WriteFileAtomically(path, [&](const std::string& tmp) {
    std::ofstream f(tmp);
    f << html.str();
    if (!f) THROW_ERROR("Cannot write " << path);
  });
  std::cout << "report: " << path << std::endl;
}

}  // namespace salientgs
