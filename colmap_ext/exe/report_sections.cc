#include "colmap_ext/exe/report_sections.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <functional>
#include <iostream>
#include <sstream>

#include <Eigen/Eigenvalues>
#include "colmap_ext/exe/pipeline_stages.h"
#include "colmap_ext/exe/report_html.h"
#include "colmap_ext/exe/report_viewer.h"
#include "colmap_ext/io/database.h"
#include "colmap_ext/global_sfm/pose_evaluation.h"
#include "colmap_ext/io/model_io.h"
#include "colmap_ext/util/bitmap.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"
#include "gs_trainer/train/metrics.h"

namespace salientgs {

namespace {

std::string Fixed(double v, int digits) {
  if (!std::isfinite(v)) return "&ndash;";
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

// A cell that a sortable table orders by its number.
std::string NumberCell(double v, int digits) {
  std::ostringstream s;
  s << "<td data-value=\"" << (std::isfinite(v) ? v : -1e300) << "\">" << Fixed(v, digits) << "</td>";
  return s.str();
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double RotationDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b) * 180.0 / M_PI;
}

Eigen::Vector3d ViewingDirection(const Rigid3d& cam_from_world) {
  return cam_from_world.rotation.conjugate() * Eigen::Vector3d::UnitZ();
}

// Per-view errors of `model` against `gt` after a similarity alignment of the
// camera centres (images matched by name; NaN where an image is missing).
struct AlignedErrors {
  bool aligned = false;
  std::map<std::string, double> rotation_deg, center;
};

AlignedErrors ErrorsAgainst(const Reconstruction& model, const Reconstruction& gt) {
  AlignedErrors out;
  std::vector<Eigen::Vector3d> src, dst;
  std::vector<std::pair<const Image*, const Image*>> pairs;
  for (const auto& [id, im] : model.Images()) {
    const Image* g = gt.FindImageWithName(im.name);
    if (!g) continue;
    src.push_back(im.ProjectionCenter());
    dst.push_back(g->ProjectionCenter());
    pairs.emplace_back(&im, g);
  }
  double scale = 1;
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  if (src.size() < 3 || !EstimateSim3(src, dst, &scale, &R, &t)) return out;
  out.aligned = true;
  const Eigen::Quaterniond world_rotation(R);
  for (size_t i = 0; i < pairs.size(); ++i) {
    const auto [im, g] = pairs[i];
    // The model's camera in the ground truth's world: cam_from_gt = cam_from_model * model_from_gt.
    const Eigen::Quaterniond cam_from_gt = im->cam_from_world.rotation * world_rotation.conjugate();
    out.rotation_deg[im->name] = RotationDeg(cam_from_gt, g->cam_from_world.rotation);
    out.center[im->name] = (scale * R * src[i] + t - dst[i]).norm();
  }
  return out;
}

// Top view of camera centres and viewing directions in the plane of the SfM
// centres' two main axes. Centre changes are usually far below the scene's size,
// so they are drawn magnified (the factor is printed).
std::string PoseChangeSvg(const std::vector<Rigid3d>& before, const std::vector<Rigid3d>& after,
                          const std::vector<std::string>& names) {
  const size_t n = before.size();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : before) mean += p.Center();
  mean /= std::max<size_t>(1, n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : before) cov += (p.Center() - mean) * (p.Center() - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  // Eigenvalues ascend: the last two columns span the plane the cameras spread over.
  const Eigen::Vector3d u = eig.eigenvectors().col(2), v = eig.eigenvectors().col(1);
  auto project = [&](const Eigen::Vector3d& x) { return Eigen::Vector2d((x - mean).dot(u), (x - mean).dot(v)); };
  double span = 1e-12;
  std::vector<double> moves;
  for (size_t i = 0; i < n; ++i) {
    span = std::max(span, project(before[i].Center()).cwiseAbs().maxCoeff());
    moves.push_back((after[i].Center() - before[i].Center()).norm());
  }
  const double median_move = Median(moves);
  const double magnify = median_move > 0 ? std::clamp(0.05 * span / median_move, 1.0, 1e6) : 1.0;
  const double size = 460, scale = 0.8 * size / 2 / span, arrow = 0.12 * span;
  auto map = [&](const Eigen::Vector2d& p) { return Eigen::Vector2d(size / 2 + p.x() * scale, size / 2 - p.y() * scale); };
  std::ostringstream svg;
  svg << std::fixed << std::setprecision(1) << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << size
      << "\" height=\"" << size + 34 << "\"><rect width=\"" << size << "\" height=\"" << size
      << "\" fill=\"#fafafa\" stroke=\"#ccc\"/>";
  auto camera = [&](const Eigen::Vector3d& center, const Eigen::Vector3d& dir, const char* color,
                    const std::string& title) {
    const Eigen::Vector2d a = map(project(center));
    const Eigen::Vector2d b = map(project(center + arrow * dir));
    svg << "<g><title>" << HtmlEscape(title) << "</title><line x1=\"" << a.x() << "\" y1=\"" << a.y() << "\" x2=\""
        << b.x() << "\" y2=\"" << b.y() << "\" stroke=\"" << color << "\" stroke-width=\"1.5\"/><circle cx=\""
        << a.x() << "\" cy=\"" << a.y() << "\" r=\"3.5\" fill=\"" << color << "\"/></g>";
  };
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d c0 = before[i].Center();
    const Eigen::Vector3d c1 = c0 + magnify * (after[i].Center() - c0);
    const Eigen::Vector2d a = map(project(c0)), b = map(project(c1));
    svg << "<line x1=\"" << a.x() << "\" y1=\"" << a.y() << "\" x2=\"" << b.x() << "\" y2=\"" << b.y()
        << "\" stroke=\"#d33\" stroke-width=\"1\"/>";
    camera(c0, ViewingDirection(before[i]), "#888", names[i] + " (SfM)");
    camera(c1, ViewingDirection(after[i]), "#36c", names[i] + " (refined)");
  }
  svg << "<text x=\"6\" y=\"" << size + 14 << "\" font-size=\"11\">grey: SfM, blue: refined, red: centre change"
      << " magnified x" << std::setprecision(magnify < 10 ? 1 : 0) << magnify << "</text><text x=\"6\" y=\"" << size + 28
      << "\" font-size=\"11\">(the plane of the cameras' two main axes; lines point along the viewing direction)</text>";
  svg << "</svg>";
  return svg.str();
}

}  // namespace

std::string PoseChangeSection(const std::string& sfm_model, const std::string& refined_model,
                              const std::string& gt_path) {
  if (!ExistsDir(sfm_model) || !ExistsDir(refined_model)) return "";
  const Reconstruction sfm = ReadModel(sfm_model), refined = ReadModel(refined_model);
  std::vector<std::string> names;
  for (const auto& [id, im] : sfm.Images()) {
    if (refined.FindImageWithName(im.name)) names.push_back(im.name);
  }
  std::sort(names.begin(), names.end());
  if (names.empty()) return "";
  std::vector<Rigid3d> before, after;
  for (const auto& name : names) {
    before.push_back(sfm.FindImageWithName(name)->cam_from_world);
    after.push_back(refined.FindImageWithName(name)->cam_from_world);
  }
  // Scene scale: the median distance of the SfM centres from their centroid.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : before) centroid += p.Center();
  centroid /= before.size();
  std::vector<double> radii;
  for (const auto& p : before) radii.push_back((p.Center() - centroid).norm());
  const double radius = std::max(Median(radii), 1e-12);

  AlignedErrors gt_sfm, gt_refined;
  std::string gt_summary;
  if (!gt_path.empty()) {
    const Reconstruction gt = ReadModel(gt_path);
    gt_sfm = ErrorsAgainst(sfm, gt);
    gt_refined = ErrorsAgainst(refined, gt);
    const PoseEvaluation e0 = EvaluatePoses(sfm, gt), e1 = EvaluatePoses(refined, gt);
    std::ostringstream s;
    s << "<p>Against the ground truth " << HtmlEscape(gt_path) << " (" << e0.num_gt_images
      << " images; similarity-aligned centres): median rotation error " << Fixed(e0.median_rotation_error, 3)
      << "&deg; (SfM) &rarr; " << Fixed(e1.median_rotation_error, 3) << "&deg; (refined), median centre error "
      << Fixed(100 * e0.median_relative_center_error, 3) << " % &rarr; "
      << Fixed(100 * e1.median_relative_center_error, 3) << " % of the scene radius, AUC@1/3/5&deg; "
      << Fixed(e0.auc1, 1) << " / " << Fixed(e0.auc3, 1) << " / " << Fixed(e0.auc5, 1) << " &rarr; "
      << Fixed(e1.auc1, 1) << " / " << Fixed(e1.auc3, 1) << " / " << Fixed(e1.auc5, 1) << ".</p>";
    gt_summary = s.str();
  }

  std::ostringstream html;
  html << "<section id=\"pose-change\"><h2>Poses: SfM vs refined by joint training</h2>" << gt_summary
       << "<div class=\"row\">" << PoseChangeSvg(before, after, names)
       << "<table class=\"sortable\"><thead><tr><th>image</th><th>rotation change (&deg;)</th>"
       << "<th>centre change (% of scene radius)</th>";
  if (gt_sfm.aligned) html << "<th>rotation error SfM (&deg;)</th><th>rotation error refined (&deg;)</th>";
  html << "</tr></thead><tbody>";
  auto lookup = [](const std::map<std::string, double>& m, const std::string& k) {
    const auto it = m.find(k);
    return it == m.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
  };
  for (size_t i = 0; i < names.size(); ++i) {
    html << "<tr><td>" << HtmlEscape(names[i]) << "</td>"
         << NumberCell(RotationDeg(before[i].rotation, after[i].rotation), 4)
         << NumberCell(100 * (after[i].Center() - before[i].Center()).norm() / radius, 4);
    if (gt_sfm.aligned) {
      html << NumberCell(lookup(gt_sfm.rotation_deg, names[i]), 4)
           << NumberCell(lookup(gt_refined.rotation_deg, names[i]), 4);
    }
    html << "</tr>";
  }
  html << "</tbody></table></div></section>";
  return html.str();
}

namespace {

// Writes render, photo and a colour-coded absolute error (|render - photo| averaged over
// the channels; full scale at a quarter of the range) of a renders/ side-by-side PNG.
void WriteWorstViewImages(const std::string& side_path, const std::string& files_dir) {
  const Bitmap side = ReadBitmap(side_path, 3);
  const int w = side.width / 2, h = side.height;
  Bitmap render{w, h, 3, {}}, photo{w, h, 3, {}}, error{w, h, 3, {}};
  for (Bitmap* b : {&render, &photo, &error}) b->data.resize(static_cast<size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      double e = 0;
      for (int c = 0; c < 3; ++c) {
        render.At(x, y, c) = side.At(x, y, c);
        photo.At(x, y, c) = side.At(x + w, y, c);
        e += std::abs(int(side.At(x, y, c)) - int(side.At(x + w, y, c))) / 255.0;
      }
      const double v = std::min(1.0, e / 3 / 0.25);  // "hot": black, red, yellow, white
      error.At(x, y, 0) = static_cast<uint8_t>(255 * std::clamp(3 * v, 0.0, 1.0));
      error.At(x, y, 1) = static_cast<uint8_t>(255 * std::clamp(3 * v - 1, 0.0, 1.0));
      error.At(x, y, 2) = static_cast<uint8_t>(255 * std::clamp(3 * v - 2, 0.0, 1.0));
    }
  }
  WriteBitmap(JoinPaths(files_dir, "worst_view_render.png"), render);
  WriteBitmap(JoinPaths(files_dir, "worst_view_photo.png"), photo);
  WriteBitmap(JoinPaths(files_dir, "worst_view_error.png"), error);
}


}  // namespace

std::string PerViewSection(const std::string& gs_path, const std::string& files_dir, const std::string& files_url) {
  const std::string metrics_path = JoinPaths(gs_path, "metrics.json");
  if (!ExistsFile(metrics_path)) return "";
  const TrainingReport metrics = ReadMetricsJson(metrics_path);
  if (metrics.views.empty()) return "";
  const bool held_out = metrics.split == "test";
  std::ostringstream html;
  html << "<section id=\"per-view\"><h2>" << (held_out ? "Held-out views" : "Training views (nothing held out)")
       << ": PSNR and SSIM per view</h2><p>At the SfM pose, and after the held-out pose fit (the view's pose "
       << "fitted to its photo with the Gaussians frozen). Click a column to sort.</p>"
       << "<table class=\"sortable\"><thead><tr><th>image</th><th>PSNR (dB)</th><th>SSIM</th>"
       << "<th>PSNR after fit</th><th>SSIM after fit</th><th>fit rotation (&deg;)</th><th>fit centre change</th>"
       << "</tr></thead><tbody>";
  const ViewMetrics* worst = nullptr;
  double worst_psnr = std::numeric_limits<double>::infinity();
  for (const ViewMetrics& v : metrics.views) {
    const double score = std::isfinite(v.psnr_pose_fit) ? v.psnr_pose_fit : v.psnr;  // renders show the fitted pose
    if (score < worst_psnr) worst_psnr = score, worst = &v;
    html << "<tr><td>" << HtmlEscape(v.name) << "</td>" << NumberCell(v.psnr, 2) << NumberCell(v.ssim, 4)
         << NumberCell(v.psnr_pose_fit, 2) << NumberCell(v.ssim_pose_fit, 4) << NumberCell(v.pose_fit_rotation_deg, 4)
         << NumberCell(v.pose_fit_center_change, 5) << "</tr>";
  }
  html << "</tbody><tfoot><tr><th>mean</th><td>" << Fixed(metrics.MeanPsnr(), 2) << "</td><td>"
       << Fixed(metrics.MeanSsim(), 4) << "</td><td>" << Fixed(metrics.MeanPsnrPoseFit(), 2) << "</td><td>"
       << Fixed(metrics.MeanSsimPoseFit(), 4) << "</td><td></td><td></td></tr></tfoot></table>";
  const std::string worst_name = worst ? worst->name : "";
  const std::string side = JoinPaths(JoinPaths(gs_path, "renders"), RenderFileName(worst_name));
  if (held_out && ExistsFile(side)) {
    WriteWorstViewImages(side, files_dir);
    html << "<h3>Worst view: " << HtmlEscape(worst_name) << " (" << Fixed(worst_psnr, 2) << " dB)</h3>"
         << "<div class=\"row\"><figure><img src=\"" << files_url << "/worst_view_render.png\" alt=\"render\">"
         << "<figcaption>render</figcaption></figure><figure><img src=\"" << files_url
         << "/worst_view_photo.png\" alt=\"photo\"><figcaption>photo</figcaption></figure><figure><img src=\""
         << files_url << "/worst_view_error.png\" alt=\"error\"><figcaption>|render &minus; photo| (white: "
         << "&ge; 25 % of the range)</figcaption></figure></div>";
  }
  html << "</section>";
  return html.str();
}

std::string TrainingCurvesSection(const std::string& gs_path) {
  const CsvColumns log = ReadCsvColumns(JoinPaths(gs_path, "training_log.csv"));
  const CsvColumns eval = ReadCsvColumns(JoinPaths(gs_path, "eval_log.csv"));
  if (log.empty() && eval.empty()) return "";
  auto s = [&](const std::string& y, const std::string& label) { return CsvSeries(log, "iteration", y, label); };
  std::vector<std::string> plots = {
      LinePlotSvg("held-out PSNR (dB)", "iteration", {CsvSeries(eval, "iteration", "mean_psnr", "PSNR")}),
      LinePlotSvg("Gaussians", "iteration", {s("num_gaussians", "count")}),
      LinePlotSvg("loss", "iteration", {s("loss", "loss"), s("l1", "L1")}),
      LinePlotSvg("training-view SSIM", "iteration", {s("ssim", "SSIM")}),
  };
  const PlotSeries reprojection = s("reprojection_error", "px");
  if (std::any_of(reprojection.xy.begin(), reprojection.xy.end(), [](const auto& p) { return p.second > 0; }))
    plots.push_back(LinePlotSvg("BA reprojection error (px)", "iteration", {reprojection}));
  // The importance passes' diagnostics (columns stay empty before the first pass).
  plots.push_back(LinePlotSvg("importance score (0-100)", "iteration",
                              {s("imp_mean", "mean"), s("imp_p50", "p50"), s("imp_p90", "p90"), s("imp_p99", "p99")}));
  plots.push_back(LinePlotSvg("fractions", "iteration",
                              {s("imp_above_tau", "importance > tau_imp"), s("red_above_tau", "redundancy > tau_red"),
                               s("tv_birth", "TV(birth, vanilla)")}));
  plots.push_back(LinePlotSvg("effective sample size", "iteration",
                              {s("ess_birth", "birth"), s("ess_relocation", "relocation"), s("ess_opacity", "opacity")}));
  std::ostringstream html;
  html << "<section id=\"curves\"><h2>Training curves</h2><div class=\"row\">";
  for (const auto& p : plots) html << p;
  html << "</div>";
  if (eval.empty()) {
    html << "<p>No held-out PSNR curve: train with <code>--GsTrain.eval 1 --GsTrain.eval_every N</code>.</p>";
  }
  html << "</section>";
  return html.str();
}

std::string ComparisonSection(const std::string& our_model, int num_images, double our_seconds,
                              const ReportOptions& options) {
  if (options.compare_model.empty() || !ExistsDir(our_model)) return "";
  const Reconstruction ours = ReadModel(our_model), theirs = ReadModel(options.compare_model);
  PoseEvaluation e_ours, e_theirs;
  const bool with_gt = !options.gt_path.empty();
  if (with_gt) {
    const Reconstruction gt = ReadModel(options.gt_path);
    e_ours = EvaluatePoses(ours, gt);
    e_theirs = EvaluatePoses(theirs, gt);
  }
  auto column = [&](const Reconstruction& rec, const PoseEvaluation& e, double seconds) {
    std::ostringstream s;
    s << "<td>" << rec.NumImages() << " of " << num_images << "</td><td>" << rec.NumPoints3D() << "</td><td>"
      << Fixed(rec.ComputeMeanReprojectionError(), 3) << "</td>";
    if (with_gt) {
      s << "<td>" << Fixed(e.auc1, 1) << " / " << Fixed(e.auc3, 1) << " / " << Fixed(e.auc5, 1) << "</td><td>"
        << Fixed(e.median_rotation_error, 3) << "</td>";
    }
    s << "<td>" << (seconds >= 0 ? FormatDuration(seconds) : std::string("unknown")) << "</td>";
    return s.str();
  };
  std::ostringstream html;
  html << "<section id=\"comparison\"><h2>Comparison</h2><table><thead><tr><th>model</th><th>registered images</th>"
       << "<th>points</th><th>mean reprojection error (px)</th>";
  if (with_gt) html << "<th>AUC@1/3/5&deg; (%)</th><th>median rotation error (&deg;)</th>";
  html << "<th>time</th></tr></thead><tbody><tr><td>SalientGS SfM (" << HtmlEscape(our_model) << ")</td>"
       << column(ours, e_ours, our_seconds) << "</tr><tr><td>" << HtmlEscape(options.compare_model) << "</td>"
       << column(theirs, e_theirs, options.compare_seconds) << "</tr></tbody></table>";
  if (our_seconds < 0) html << "<p>Our SfM stages were current and skipped this run: their time is not known.</p>";
  html << "</section>";
  return html.str();
}

const char kAnalysisCss[] =
    ".row{display:flex;flex-wrap:wrap;gap:12px;align-items:flex-start}figure{margin:0}"
    "#splat-viewer{width:640px;min-height:120px;background:#000}#viewer-photo{max-width:480px}"
    "#camera-buttons button{margin:2px}#camera-buttons button.held-out{font-style:italic}"
    "#camera-buttons button.active{background:#36c;color:#fff}svg.plot{margin:4px}"
    "table.sortable th{background:#f3f3f3}";

void AppendAnalysisSections(const PipelineOptions& options, const std::vector<StageRecord>& records,
                            std::ostringstream* html) {
  const std::string ws = options.workspace_path;
  const std::string sfm_model = JoinPaths(JoinPaths(ws, "sparse"), "0");
  const std::string gs = JoinPaths(ws, "gs");
  const std::string refined_model = JoinPaths(JoinPaths(gs, "sparse"), "0");
  // gs_train read the undistorted images when the mapper's cameras had distortion.
  const std::string undistorted = JoinPaths(JoinPaths(ws, "undistorted"), "images");
  const std::string files_url = "report_files";
  auto guarded = [&](const char* what, const std::function<std::string()>& section) {
    try {
      return section();
    } catch (const Error& e) {
      std::cerr << "WARNING: report: no " << what << " section: " << e.what() << std::endl;
      return "<p>No " + std::string(what) + " section: " + HtmlEscape(e.what()) + "</p>";
    }
  };
  WriteDirAtomically(JoinPaths(ws, files_url), [&](const std::string& files_dir) {
    ViewerInputs viewer;
    viewer.ply_path = JoinPaths(gs, "point_cloud.ply");
    viewer.model_path = refined_model;
    viewer.photo_path = ExistsDir(undistorted) ? undistorted : options.image_path;
    viewer.metrics_path = JoinPaths(gs, "metrics.json");
    viewer.max_splats = options.report.viewer_max_splats;
    *html << guarded("viewer", [&] { return SplatViewerSection(viewer, files_dir, files_url); });
    *html << guarded("pose change", [&] { return PoseChangeSection(sfm_model, refined_model, options.report.gt_path); });
    *html << guarded("per-view", [&] { return PerViewSection(gs, files_dir, files_url); });
  });
  *html << guarded("training curves", [&] { return TrainingCurvesSection(gs); });
  *html << guarded("comparison", [&] {
    // Our SfM time: its stages' times when all of them ran this time.
    double seconds = 0;
    for (const StageRecord& r : records) {
      if (r.name != "feature_extractor" && r.name != "fv_mst_matcher" && r.name != "first_order_mapper") continue;
      seconds = r.skipped || seconds < 0 ? -1 : seconds + r.seconds;
    }
    const std::string database = JoinPaths(ws, "database.db");
    const int num_images = ExistsFile(database) ? static_cast<int>(Database(database, false).NumImages()) : 0;
    return ComparisonSection(sfm_model, num_images, seconds, options.report);
  });
}

}  // namespace salientgs
