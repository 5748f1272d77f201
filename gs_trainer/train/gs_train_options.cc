#include "gs_trainer/train/gs_train_options.h"

#include <cstdlib>
#include <sstream>

#include "colmap_ext/controllers/option_manager.h"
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

ImportanceAttribution GsTrainOptions::ImportanceAttributionType() const {
  return importance_attribution == "blend_weight" ? ImportanceAttribution::kBlendWeight : ImportanceAttribution::kHits;
}

ReprojectionLossType GsTrainOptions::BaRobustType() const {
  return ba_robust == "l2" ? ReprojectionLossType::kL2 : ReprojectionLossType::kHuber;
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
  CHECK_OPTION(device, device == "auto" || device == "cpu" || device == "cuda");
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
  CHECK_OPTION(importance_attribution, importance_attribution == "hits" || importance_attribution == "blend_weight");
  CHECK_OPTION_GE(importance_interval, 1);
  CHECK_OPTION_GE(pose_warmup, 0);
  CHECK_OPTION_GE(importance_views, 1);
  CHECK_OPTION_GT(tau_imp, 0.0);
  CHECK_OPTION_GE(lambda_mix, 0.0);
  CHECK_OPTION_LE(lambda_mix, 1.0);
  CHECK_OPTION_GE(tau_red, 0.0);
  CHECK_OPTION_LE(tau_red, 1.0);
  CHECK_OPTION_GE(ba_lambda, 0.0);
  CHECK_OPTION(ba_robust, ba_robust == "l2" || ba_robust == "huber");
  CHECK_OPTION_GT(ba_huber_delta, 0.0);
  CHECK_OPTION(ba_points, ba_points == "fixed" || ba_points == "free");
  CHECK_OPTION_GE(ba_points_lr, 0.0);
  CHECK_OPTION(pose_optimizer, pose_optimizer == "shared" || pose_optimizer == "per_view");
  CHECK_OPTION(pose_gauge, pose_gauge == "first_image" || pose_gauge == "first_train");
  CHECK_OPTION(test_pose_fit, test_pose_fit == "during" || test_pose_fit == "after");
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

void GsTrainOptions::Register(OptionManager* om) {
  om->AddDefaultOption("GsTrain.downscale", &downscale, "image downscale factor (1, 2, 4, 8)");
  om->AddDefaultOption("GsTrain.eval", &eval, "hold out every test_every-th image (sorted by name)");
  om->AddDefaultOption("GsTrain.test_every", &test_every, "hold-out stride for --GsTrain.eval");
  om->AddDefaultOption("GsTrain.background", &background, "background: black, white or r,g,b in [0,1]");
  om->AddDefaultOption("GsTrain.iterations", &iterations, "training iterations");
  om->AddDefaultOption("GsTrain.sh_degree", &sh_degree, "maximum spherical-harmonics degree (0-3)");
  om->AddDefaultOption("GsTrain.sh_degree_interval", &sh_degree_interval, "iterations per added SH band");
  om->AddChoiceOption("GsTrain.device", &device, {"auto", "cpu", "cuda"}, "compute backend");
  om->AddDefaultOption("GsTrain.seed", &seed, "random seed (image order, sampling, noise)");
  om->AddDefaultOption("GsTrain.init_opacity", &init_opacity, "initial opacity of every Gaussian");
  om->AddDefaultOption("GsTrain.init_scale", &init_scale, "initial scale factor on the 3-NN RMS distance");
  om->AddDefaultOption("GsTrain.random_init_count", &random_init_count, "Gaussians of the random init (no 3D points)");
  om->AddDefaultOption("GsTrain.random_init_extent", &random_init_extent, "random init cube half-size, in scene extents");
  om->AddDefaultOption("GsTrain.random_init_visible_fraction", &random_init_visible_fraction,
                       "random init keeps points seen by this fraction of views (0: plain cube)");
  om->AddDefaultOption("GsTrain.means_lr", &means_lr, "initial means learning rate (times scene extent)");
  om->AddDefaultOption("GsTrain.means_lr_final", &means_lr_final, "final means learning rate (times scene extent)");
  om->AddDefaultOption("GsTrain.sh_dc_lr", &sh_dc_lr, "learning rate of the SH DC band");
  om->AddDefaultOption("GsTrain.sh_rest_lr", &sh_rest_lr, "learning rate of SH bands 1-3");
  om->AddDefaultOption("GsTrain.opacity_lr", &opacity_lr, "learning rate of the opacity logits");
  om->AddDefaultOption("GsTrain.scales_lr", &scales_lr, "learning rate of the log-scales");
  om->AddDefaultOption("GsTrain.quats_lr", &quats_lr, "learning rate of the quaternions");
  om->AddDefaultOption("GsTrain.adam_eps", &adam_eps, "Adam epsilon");
  om->AddDefaultOption("GsTrain.ssim_lambda", &ssim_lambda, "weight of (1 - SSIM) in the loss");
  om->AddDefaultOption("GsTrain.opacity_reg", &opacity_reg, "opacity L1 regulariser weight");
  om->AddDefaultOption("GsTrain.scale_reg", &scale_reg, "scale L1 regulariser weight");
  om->AddDefaultOption("GsTrain.cap_max", &cap_max, "maximum number of Gaussians");
  om->AddDefaultOption("GsTrain.refine_start", &refine_start, "first MCMC refine iteration (exclusive)");
  om->AddDefaultOption("GsTrain.refine_stop", &refine_stop, "last MCMC refine iteration (exclusive)");
  om->AddDefaultOption("GsTrain.refine_every", &refine_every, "iterations between MCMC refine events");
  om->AddDefaultOption("GsTrain.min_opacity", &min_opacity, "opacity at or below which a Gaussian is relocated");
  om->AddDefaultOption("GsTrain.growth_rate", &growth_rate, "births per refine event (fraction of the count)");
  om->AddDefaultOption("GsTrain.noise_lr", &noise_lr, "SGLD noise scale (times the means learning rate)");
  om->AddDefaultOption("GsTrain.importance_guidance", &importance_guidance,
                       "importance-guided MCMC birth/relocation (paper section 3.3)");
  om->AddDefaultOption("GsTrain.guided_birth", &guided_birth, "draw birth parents from the importance weights");
  om->AddDefaultOption("GsTrain.guided_relocation", &guided_relocation,
                       "importance-weighted relocation targets; relocate redundancy > tau_red");
  om->AddDefaultOption("GsTrain.footprint_normalization", &footprint_normalization,
                       "normalise per-Gaussian error sums by the projected footprint");
  om->AddChoiceOption("GsTrain.importance_attribution", &importance_attribution, {"hits", "blend_weight"},
                      "a pixel's weight to every Gaussian it composites (hits) or scaled by T*alpha (blend_weight)");
  om->AddDefaultOption("GsTrain.importance_interval", &importance_interval, "iterations between importance passes");
  om->AddDefaultOption("GsTrain.pose_warmup", &pose_warmup, "iteration of the first importance pass");
  om->AddDefaultOption("GsTrain.importance_views", &importance_views, "training views rendered per importance pass");
  om->AddDefaultOption("GsTrain.tau_imp", &tau_imp, "softplus knee of the importance weight (0-100 scale)");
  om->AddDefaultOption("GsTrain.lambda_mix", &lambda_mix, "opacity-independent share of the sampling weight");
  om->AddDefaultOption("GsTrain.tau_red", &tau_red, "redundancy above which a Gaussian is relocated");
  om->AddDefaultOption("GsTrain.pose_opt", &pose_opt, "refine the training poses jointly (see pose_gauge)");
  om->AddChoiceOption("GsTrain.pose_optimizer", &pose_optimizer, {"shared", "per_view"},
                      "one dense Adam over all poses (shared) or one Adam per view");
  om->AddChoiceOption("GsTrain.pose_gauge", &pose_gauge, {"first_image", "first_train"},
                      "the fixed pose: the first image by name, or the first training view");
  om->AddDefaultOption("GsTrain.pose_lr", &pose_lr, "pose Adam lr: radians / times the scene extent");
  om->AddDefaultOption("GsTrain.pose_lr_final", &pose_lr_final, "pose lr at the last iteration");
  om->AddDefaultOption("GsTrain.pose_opt_start", &pose_opt_start, "first iteration with pose updates");
  om->AddDefaultOption("GsTrain.ba_loss", &ba_loss, "add the reprojection BA loss of the SfM tracks to pose refinement");
  om->AddDefaultOption("GsTrain.ba_lambda", &ba_lambda, "weight of the BA loss (mean penalty of the residuals, px)");
  om->AddChoiceOption("GsTrain.ba_robust", &ba_robust, {"huber", "l2"},
                      "BA penalty: per-coordinate Huber (huber) or Euclidean distance (l2)");
  om->AddDefaultOption("GsTrain.ba_huber_delta", &ba_huber_delta, "Huber width of the BA penalty (pixels)");
  om->AddChoiceOption("GsTrain.ba_points", &ba_points, {"free", "fixed"},
                      "BA track points refined by their own Adam (free) or held at SfM's (fixed)");
  om->AddDefaultOption("GsTrain.ba_points_lr", &ba_points_lr, "track points' Adam lr (times the scene extent)");
  om->AddDefaultOption("GsTrain.intrinsics_opt", &intrinsics_opt,
                       "refine each camera's focal length and principal point with the poses");
  om->AddDefaultOption("GsTrain.focal_lr", &focal_lr, "Adam lr of the log focal length");
  om->AddDefaultOption("GsTrain.principal_point_lr", &principal_point_lr,
                       "Adam lr of the principal point (pixels at the training resolution)");
  om->AddChoiceOption("GsTrain.test_pose_fit", &test_pose_fit, {"during", "after"},
                      "fit held-out poses on frozen Gaussians during training (each epoch) or after it");
  om->AddDefaultOption("GsTrain.test_pose_steps", &test_pose_steps,
                       "steps per view of the held-out pose fit after training (0: off)");
  om->AddDefaultOption("GsTrain.test_pose_lr", &test_pose_lr, "lr of the held-out pose fit");
  om->AddDefaultOption("GsTrain.checkpoint_every", &checkpoint_every, "iterations between checkpoints (0: end only)");
  om->AddDefaultOption("GsTrain.resume", &resume, "resume from <output_path>/checkpoint");
  om->AddDefaultOption("GsTrain.save_renders", &save_renders, "write held-out renders beside ground truth");
  om->AddDefaultOption("GsTrain.log_every", &log_every, "iterations between progress lines / NaN checks");
  om->AddDefaultOption("GsTrain.eval_every", &eval_every,
                       "iterations between held-out PSNR evaluations written to eval_log.csv (0: none)");
}

}  // namespace salientgs
