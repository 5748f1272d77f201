#include "gs_trainer/train/metrics.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "colmap_ext/util/file.h"
#include "colmap_ext/util/json.h"
#include "colmap_ext/util/logging.h"
#include "gs_trainer/render/cpu/ssim.h"

namespace salientgs {
namespace {

std::vector<double> Clamped(const std::vector<float>& v) {
  std::vector<double> out(v.size());
  for (size_t i = 0; i < v.size(); ++i) out[i] = std::min(1.0, std::max(0.0, static_cast<double>(v[i])));
  return out;
}

}  // namespace

double ComputePsnr(const std::vector<float>& render, const std::vector<float>& target) {
  THROW_CHECK_EQ(render.size(), target.size());
  const std::vector<double> r = Clamped(render), t = Clamped(target);
  double mse = 0;
  for (size_t i = 0; i < r.size(); ++i) mse += (r[i] - t[i]) * (r[i] - t[i]);
  mse /= std::max<size_t>(1, r.size());
  return 10.0 * std::log10(1.0 / std::max(mse, 1e-20));
}

std::string RenderFileName(const std::string& image_name) {
  std::string stem = image_name;
  const size_t dot = stem.find_last_of('.');
  if (dot != std::string::npos && dot > 0) stem = stem.substr(0, dot);
  std::replace(stem.begin(), stem.end(), '/', '_');
  return stem + ".png";
}

double ComputeSsim(const std::vector<float>& render, const std::vector<float>& target, int width, int height) {
  const std::vector<double> r = Clamped(render), t = Clamped(target);
  return cpu::Ssim<double>(r.data(), t.data(), width, height, nullptr);
}

double TrainingReport::MeanPsnr() const {
  double s = 0;
  for (const auto& v : views) s += v.psnr;
  return views.empty() ? 0 : s / views.size();
}

double TrainingReport::MeanSsim() const {
  double s = 0;
  for (const auto& v : views) s += v.ssim;
  return views.empty() ? 0 : s / views.size();
}

namespace {
double MeanOf(const std::vector<ViewMetrics>& views, double ViewMetrics::*field) {
  if (views.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0;
  for (const auto& v : views) s += v.*field;
  return s / views.size();
}
}  // namespace

double TrainingReport::MeanPsnrPoseFit() const { return MeanOf(views, &ViewMetrics::psnr_pose_fit); }
double TrainingReport::MeanSsimPoseFit() const { return MeanOf(views, &ViewMetrics::ssim_pose_fit); }

void WriteMetricsJson(const std::string& path, const TrainingReport& r) {
  Json js;
  js["device"] = r.device;
  js["split"] = r.split;
  js["iterations"] = r.iterations;
  js["num_gaussians"] = r.num_gaussians;
  js["train_seconds"] = JsonNumber(r.train_seconds);
  js["iterations_per_second"] = JsonNumber(r.iterations_per_second);
  js["peak_gpu_memory_bytes"] = r.peak_gpu_memory_bytes;
  js["mean_psnr"] = JsonNumber(r.MeanPsnr());
  js["mean_ssim"] = JsonNumber(r.MeanSsim());
  js["mean_psnr_pose_fit"] = JsonNumber(r.MeanPsnrPoseFit());
  js["mean_ssim_pose_fit"] = JsonNumber(r.MeanSsimPoseFit());
  const PoseRefinementSummary& p = r.poses;
  js["pose_refinement"] = {{"enabled", p.enabled},
                           {"num_views", p.num_views},
                           {"median_rotation_change_deg", JsonNumber(p.median_rotation_change_deg)},
                           {"max_rotation_change_deg", JsonNumber(p.max_rotation_change_deg)},
                           {"median_center_change", JsonNumber(p.median_center_change)},
                           {"max_center_change", JsonNumber(p.max_center_change)},
                           {"final_reprojection_error_px", JsonNumber(p.final_reprojection_error)},
                           {"median_track_point_change", JsonNumber(p.median_track_point_change)},
                           {"max_track_point_change", JsonNumber(p.max_track_point_change)}};
  Json cameras = Json::array();
  for (const IntrinsicsChange& k : r.intrinsics) {
    cameras.push_back({{"camera_id", k.camera_id},
                       {"fx", {JsonNumber(k.fx_before), JsonNumber(k.fx_after)}},
                       {"fy", {JsonNumber(k.fy_before), JsonNumber(k.fy_after)}},
                       {"cx", {JsonNumber(k.cx_before), JsonNumber(k.cx_after)}},
                       {"cy", {JsonNumber(k.cy_before), JsonNumber(k.cy_after)}}});
  }
  js["intrinsics_refinement"] = {{"enabled", !r.intrinsics.empty()}, {"cameras", cameras}};
  Json views = Json::array();
  for (const ViewMetrics& v : r.views) {
    views.push_back({{"name", v.name},
                     {"psnr", JsonNumber(v.psnr)},
                     {"ssim", JsonNumber(v.ssim)},
                     {"psnr_pose_fit", JsonNumber(v.psnr_pose_fit)},
                     {"ssim_pose_fit", JsonNumber(v.ssim_pose_fit)},
                     {"pose_fit_rotation_deg", JsonNumber(v.pose_fit_rotation_deg)},
                     {"pose_fit_center_change", JsonNumber(v.pose_fit_center_change)}});
  }
  js["views"] = views;
  WriteJsonFile(path, js);
}

TrainingReport ParseMetricsJson(const std::string& text, const std::string& source) {
  Json js;
  try {
    js = Json::parse(text);
  } catch (const Json::exception& e) {
    THROW_ERROR(source << " is not valid JSON: " << e.what());
  }
  if (!js.is_object()) THROW_ERROR(source << " is not a metrics object");
  auto number = [](const Json& o, const char* key, double fallback) {
    const double v = JsonNumberOr(o, key);
    return std::isnan(v) ? fallback : v;
  };
  auto text_of = [](const Json& o, const char* key) {
    const auto it = o.find(key);
    return it != o.end() && it->is_string() ? it->get<std::string>() : std::string();
  };
  auto count = [&](const Json& o, const char* key) {
    const double v = number(o, key, 0);
    return std::isfinite(v) && std::abs(v) < 9e15 ? static_cast<int64_t>(v) : int64_t(0);
  };
  TrainingReport r;
  r.device = text_of(js, "device");
  r.split = text_of(js, "split");
  r.iterations = static_cast<int>(std::max<int64_t>(0, std::min<int64_t>(count(js, "iterations"), 1 << 30)));
  r.num_gaussians = count(js, "num_gaussians");
  r.train_seconds = number(js, "train_seconds", 0);
  r.iterations_per_second = number(js, "iterations_per_second", 0);
  r.peak_gpu_memory_bytes = count(js, "peak_gpu_memory_bytes");
  const auto views = js.find("views");
  if (views != js.end() && views->is_array()) {
    for (const Json& v : *views) {
      if (!v.is_object()) continue;
      ViewMetrics m;
      m.name = text_of(v, "name");
      m.psnr = number(v, "psnr", 0);
      m.ssim = number(v, "ssim", 0);
      m.psnr_pose_fit = JsonNumberOr(v, "psnr_pose_fit");
      m.ssim_pose_fit = JsonNumberOr(v, "ssim_pose_fit");
      m.pose_fit_rotation_deg = number(v, "pose_fit_rotation_deg", 0);
      m.pose_fit_center_change = number(v, "pose_fit_center_change", 0);
      r.views.push_back(m);
    }
  }
  const auto poses = js.find("pose_refinement");
  if (poses != js.end() && poses->is_object()) {
    const auto enabled = poses->find("enabled");
    r.poses.enabled = enabled != poses->end() && enabled->is_boolean() && enabled->get<bool>();
    r.poses.num_views = static_cast<int>(std::max<int64_t>(0, std::min<int64_t>(count(*poses, "num_views"), 1 << 30)));
    r.poses.median_rotation_change_deg = number(*poses, "median_rotation_change_deg", 0);
    r.poses.max_rotation_change_deg = number(*poses, "max_rotation_change_deg", 0);
    r.poses.median_center_change = number(*poses, "median_center_change", 0);
    r.poses.max_center_change = number(*poses, "max_center_change", 0);
    r.poses.final_reprojection_error = number(*poses, "final_reprojection_error_px", 0);
    r.poses.median_track_point_change = number(*poses, "median_track_point_change", 0);
    r.poses.max_track_point_change = number(*poses, "max_track_point_change", 0);
  }
  return r;
}

TrainingReport ReadMetricsJson(const std::string& path) {
  if (!ExistsFile(path)) THROW_ERROR(path << " does not exist");
  return ParseMetricsJson(ReadTextFile(path), path);
}

void WriteTrainingLogCsv(const std::string& path, const std::vector<TrainingLogRow>& rows) {
  WriteFileAtomically(path, [&](const std::string& tmp) {
    std::ofstream f(tmp);
    f << "iteration,loss,l1,ssim,num_gaussians,seconds,reprojection_error,imp_iteration,imp_mean,imp_p50,imp_p90,"
         "imp_p99,imp_max,imp_above_tau,red_above_tau,ess_birth,ess_relocation,ess_opacity,tv_birth\n";
    f.precision(7);
    for (const auto& r : rows) {
      f << r.iteration << "," << r.loss << "," << r.l1 << "," << r.ssim << "," << r.num_gaussians << "," << r.seconds
        << "," << r.reprojection_error;
      const ImportanceDiagnostics& d = r.importance;
      if (d.iteration >= 0) {
        f << "," << d.iteration << "," << d.importance_mean << "," << d.importance_p50 << "," << d.importance_p90 << ","
          << d.importance_p99 << "," << d.importance_max << "," << d.fraction_above_tau_imp << ","
          << d.fraction_redundant << "," << d.ess_birth << "," << d.ess_relocation << "," << d.ess_opacity << ","
          << d.tv_birth;
      } else {
        f << ",,,,,,,,,,,,";
      }
      f << "\n";
    }
    if (!f) THROW_ERROR("Cannot write " << path);
  });
}

void WriteEvalLogCsv(const std::string& path, const std::vector<HeldOutEvalRow>& rows) {
  WriteFileAtomically(path, [&](const std::string& tmp) {
    std::ofstream f(tmp);
    f << "iteration,num_gaussians,seconds,mean_psnr\n";
    f.precision(7);
    for (const auto& r : rows) f << r.iteration << "," << r.num_gaussians << "," << r.seconds << "," << r.mean_psnr << "\n";
    if (!f) THROW_ERROR("Cannot write " << path);
  });
}

}  // namespace salientgs
