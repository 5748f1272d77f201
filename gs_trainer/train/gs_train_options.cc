#include "gs_trainer/train/gs_train_options.h"

#include <cstdlib>
#include <sstream>

#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"

namespace salientgs {
namespace {

bool ParseBackground(const std::string& text, std::array<float, 3>* rgb) {
  if (text == "black") {
    *rgb = {0.f, 0.f, 0.f};
    return true;
  }
  if (text == "white") {
    *rgb = {1.f, 1.f, 1.f};
    return true;
  }
  std::stringstream ss(text);
  std::string item;
  int n = 0;
  while (std::getline(ss, item, ',')) {
    if (n >= 3) return false;
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !(v >= 0 && v <= 1)) return false;
    (*rgb)[n++] = static_cast<float>(v);
  }
  return n == 3;
}

}  // namespace

std::array<float, 3> GsTrainOptions::BackgroundColor() const {
  std::array<float, 3> rgb = {0, 0, 0};
  THROW_CHECK_MSG(ParseBackground(background, &rgb),
                  "--GsTrain.background must be black, white or r,g,b in [0,1], got '" << background << "'");
  return rgb;
}

bool GsTrainOptions::Check() const {
  CHECK_OPTION(downscale, downscale == 1 || downscale == 2 || downscale == 4 || downscale == 8);
  CHECK_OPTION_GE(test_every, 2);
  std::array<float, 3> rgb;
  CHECK_OPTION(background, ParseBackground(background, &rgb));
  CHECK_OPTION_GE(iterations, 1);
  CHECK_OPTION_GE(sh_degree, 0);
  CHECK_OPTION_LE(sh_degree, 3);
  CHECK_OPTION_GE(sh_degree_interval, 1);
  CHECK_OPTION_ENUM(device);
  CHECK_OPTION_GT(init_opacity, 0.0);
  CHECK_OPTION_LT(init_opacity, 1.0);
  CHECK_OPTION_GT(init_scale, 0.0);
  CHECK_OPTION_GE(random_init_count, 1);
  CHECK_OPTION_GT(random_init_extent, 0.0);
  CHECK_OPTION_GE(random_init_visible_fraction, 0.0);
  CHECK_OPTION_LE(random_init_visible_fraction, 1.0);
  CHECK_OPTION_GT(means_lr, 0.0);
  CHECK_OPTION_GT(means_lr_final, 0.0);
  CHECK_OPTION_GE(sh_dc_lr, 0.0);
  CHECK_OPTION_GE(sh_rest_lr, 0.0);
  CHECK_OPTION_GE(opacity_lr, 0.0);
  CHECK_OPTION_GE(scales_lr, 0.0);
  CHECK_OPTION_GE(quats_lr, 0.0);
  CHECK_OPTION_GT(adam_eps, 0.0);
  CHECK_OPTION_GE(ssim_lambda, 0.0);
  CHECK_OPTION_LE(ssim_lambda, 1.0);
  CHECK_OPTION_GE(opacity_reg, 0.0);
  CHECK_OPTION_GE(scale_reg, 0.0);
  CHECK_OPTION_GE(cap_max, 1);
  CHECK_OPTION_GE(refine_start, 0);
  CHECK_OPTION_GE(refine_stop, refine_start);
  CHECK_OPTION_GE(refine_every, 1);
  CHECK_OPTION_GT(min_opacity, 0.0);
  CHECK_OPTION_LT(min_opacity, 1.0);
  CHECK_OPTION_GE(growth_rate, 0.0);
  CHECK_OPTION_GE(noise_lr, 0.0);
  CHECK_OPTION_ENUM(importance_attribution);
  CHECK_OPTION_GE(importance_interval, 1);
  CHECK_OPTION_GE(pose_warmup, 0);
  CHECK_OPTION_GE(importance_views, 1);
  CHECK_OPTION_GT(tau_imp, 0.0);
  CHECK_OPTION_GE(lambda_mix, 0.0);
  CHECK_OPTION_LE(lambda_mix, 1.0);
  CHECK_OPTION_GE(tau_red, 0.0);
  CHECK_OPTION_LE(tau_red, 1.0);
  CHECK_OPTION_GE(ba_lambda, 0.0);
  CHECK_OPTION_ENUM(ba_robust);
  CHECK_OPTION_GT(ba_huber_delta, 0.0);
  CHECK_OPTION_ENUM(ba_points);
  CHECK_OPTION_GE(ba_points_lr, 0.0);
  CHECK_OPTION_ENUM(pose_optimizer);
  CHECK_OPTION_ENUM(pose_gauge);
  CHECK_OPTION_ENUM(test_pose_fit);
  CHECK_OPTION_GE(pose_lr, 0.0);
  CHECK_OPTION_GE(pose_lr_final, 0.0);
  CHECK_OPTION_LE(pose_lr_final, pose_lr);
  CHECK_OPTION_GE(pose_opt_start, 0);
  CHECK_OPTION_GE(focal_lr, 0.0);
  CHECK_OPTION_GE(principal_point_lr, 0.0);
  CHECK_OPTION_GE(test_pose_steps, 0);
  CHECK_OPTION_GE(test_pose_lr, 0.0);
  CHECK_OPTION_GE(checkpoint_every, 0);
  CHECK_OPTION_GE(log_every, 1);
  CHECK_OPTION_GE(eval_every, 0);
  return true;
}

}  // namespace salientgs
