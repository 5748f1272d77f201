#include "colmap_ext/exe/gs_train_option_registration.h"

#include "colmap_ext/controllers/option_manager.h"
#include "gs_trainer/train/gs_train_options.h"

namespace salientgs {

void RegisterGsTrainOptions(OptionManager* om, GsTrainOptions* o) {
  om->AddDefaultOption("GsTrain.downscale", &o->downscale, "image downscale factor (1, 2, 4, 8)");
  om->AddDefaultOption("GsTrain.eval", &o->eval, "hold out every test_every-th image (sorted by name)");
  om->AddDefaultOption("GsTrain.test_every", &o->test_every, "hold-out stride for --GsTrain.eval");
  om->AddDefaultOption("GsTrain.background", &o->background, "background: black, white or r,g,b in [0,1]");
  om->AddDefaultOption("GsTrain.iterations", &o->iterations, "training iterations");
  om->AddDefaultOption("GsTrain.sh_degree", &o->sh_degree, "maximum spherical-harmonics degree (0-3)");
  om->AddDefaultOption("GsTrain.sh_degree_interval", &o->sh_degree_interval, "iterations per added SH band");
  om->AddEnumOption("GsTrain.device", &o->device, "compute backend");
  om->AddDefaultOption("GsTrain.seed", &o->seed, "random seed (image order, sampling, noise)");
  om->AddDefaultOption("GsTrain.init_opacity", &o->init_opacity, "initial opacity of every Gaussian");
  om->AddDefaultOption("GsTrain.init_scale", &o->init_scale, "initial scale factor on the 3-NN RMS distance");
  om->AddDefaultOption("GsTrain.random_init_count", &o->random_init_count,
                       "Gaussians of the random init (no 3D points)");
  om->AddDefaultOption("GsTrain.random_init_extent", &o->random_init_extent,
                       "random init cube half-size, in scene extents");
  om->AddDefaultOption("GsTrain.random_init_visible_fraction", &o->random_init_visible_fraction,
                       "random init keeps points seen by this fraction of views (0: plain cube)");
  om->AddDefaultOption("GsTrain.means_lr", &o->means_lr, "initial means learning rate (times scene extent)");
  om->AddDefaultOption("GsTrain.means_lr_final", &o->means_lr_final, "final means learning rate (times scene extent)");
  om->AddDefaultOption("GsTrain.sh_dc_lr", &o->sh_dc_lr, "learning rate of the SH DC band");
  om->AddDefaultOption("GsTrain.sh_rest_lr", &o->sh_rest_lr, "learning rate of SH bands 1-3");
  om->AddDefaultOption("GsTrain.opacity_lr", &o->opacity_lr, "learning rate of the opacity logits");
  om->AddDefaultOption("GsTrain.scales_lr", &o->scales_lr, "learning rate of the log-scales");
  om->AddDefaultOption("GsTrain.quats_lr", &o->quats_lr, "learning rate of the quaternions");
  om->AddDefaultOption("GsTrain.adam_eps", &o->adam_eps, "Adam epsilon");
  om->AddDefaultOption("GsTrain.ssim_lambda", &o->ssim_lambda, "weight of (1 - SSIM) in the loss");
  om->AddDefaultOption("GsTrain.opacity_reg", &o->opacity_reg, "opacity L1 regulariser weight");
  om->AddDefaultOption("GsTrain.scale_reg", &o->scale_reg, "scale L1 regulariser weight");
  om->AddDefaultOption("GsTrain.cap_max", &o->cap_max, "maximum number of Gaussians");
  om->AddDefaultOption("GsTrain.refine_start", &o->refine_start, "first MCMC refine iteration (exclusive)");
  om->AddDefaultOption("GsTrain.refine_stop", &o->refine_stop, "last MCMC refine iteration (exclusive)");
  om->AddDefaultOption("GsTrain.refine_every", &o->refine_every, "iterations between MCMC refine events");
  om->AddDefaultOption("GsTrain.min_opacity", &o->min_opacity, "opacity at or below which a Gaussian is relocated");
  om->AddDefaultOption("GsTrain.growth_rate", &o->growth_rate, "births per refine event (fraction of the count)");
  om->AddDefaultOption("GsTrain.noise_lr", &o->noise_lr, "SGLD noise scale (times the means learning rate)");
  om->AddDefaultOption("GsTrain.importance_guidance", &o->importance_guidance,
                       "importance-guided MCMC birth/relocation (paper section 3.3)");
  om->AddDefaultOption("GsTrain.guided_birth", &o->guided_birth, "draw birth parents from the importance weights");
  om->AddDefaultOption("GsTrain.guided_relocation", &o->guided_relocation,
                       "importance-weighted relocation targets; relocate redundancy > tau_red");
  om->AddDefaultOption("GsTrain.footprint_normalization", &o->footprint_normalization,
                       "normalise per-Gaussian error sums by the projected footprint");
  om->AddEnumOption("GsTrain.importance_attribution", &o->importance_attribution,
                    "a pixel's weight to every Gaussian it composites (hits) or scaled by T*alpha (blend_weight)");
  om->AddDefaultOption("GsTrain.importance_interval", &o->importance_interval, "iterations between importance passes");
  om->AddDefaultOption("GsTrain.pose_warmup", &o->pose_warmup, "iteration of the first importance pass");
  om->AddDefaultOption("GsTrain.importance_views", &o->importance_views, "training views rendered per importance pass");
  om->AddDefaultOption("GsTrain.tau_imp", &o->tau_imp, "softplus knee of the importance weight (0-100 scale)");
  om->AddDefaultOption("GsTrain.lambda_mix", &o->lambda_mix, "opacity-independent share of the sampling weight");
  om->AddDefaultOption("GsTrain.tau_red", &o->tau_red, "redundancy above which a Gaussian is relocated");
  om->AddDefaultOption("GsTrain.pose_opt", &o->pose_opt, "refine the training poses jointly (see pose_gauge)");
  om->AddEnumOption("GsTrain.pose_optimizer", &o->pose_optimizer,
                    "one dense Adam over all poses (shared) or one Adam per view");
  om->AddEnumOption("GsTrain.pose_gauge", &o->pose_gauge,
                    "the fixed pose: the first image by name, or the first training view");
  om->AddDefaultOption("GsTrain.pose_lr", &o->pose_lr, "pose Adam lr: radians / times the scene extent");
  om->AddDefaultOption("GsTrain.pose_lr_final", &o->pose_lr_final, "pose lr at the last iteration");
  om->AddDefaultOption("GsTrain.pose_opt_start", &o->pose_opt_start, "first iteration with pose updates");
  om->AddDefaultOption("GsTrain.ba_loss", &o->ba_loss,
                       "add the reprojection BA loss of the SfM tracks to pose refinement");
  om->AddDefaultOption("GsTrain.ba_lambda", &o->ba_lambda, "weight of the BA loss (mean penalty of the residuals, px)");
  om->AddEnumOption("GsTrain.ba_robust", &o->ba_robust,
                    "BA penalty: per-coordinate Huber (huber) or Euclidean distance (l2)");
  om->AddDefaultOption("GsTrain.ba_huber_delta", &o->ba_huber_delta, "Huber width of the BA penalty (pixels)");
  om->AddEnumOption("GsTrain.ba_points", &o->ba_points,
                    "BA track points refined by their own Adam (free) or held at SfM's (fixed)");
  om->AddDefaultOption("GsTrain.ba_points_lr", &o->ba_points_lr, "track points' Adam lr (times the scene extent)");
  om->AddDefaultOption("GsTrain.intrinsics_opt", &o->intrinsics_opt,
                       "refine each camera's focal length and principal point with the poses");
  om->AddDefaultOption("GsTrain.focal_lr", &o->focal_lr, "Adam lr of the log focal length");
  om->AddDefaultOption("GsTrain.principal_point_lr", &o->principal_point_lr,
                       "Adam lr of the principal point (pixels at the training resolution)");
  om->AddEnumOption("GsTrain.test_pose_fit", &o->test_pose_fit,
                    "fit held-out poses on frozen Gaussians during training (each epoch) or after it");
  om->AddDefaultOption("GsTrain.test_pose_steps", &o->test_pose_steps,
                       "steps per view of the held-out pose fit after training (0: off)");
  om->AddDefaultOption("GsTrain.test_pose_lr", &o->test_pose_lr, "lr of the held-out pose fit");
  om->AddDefaultOption("GsTrain.checkpoint_every", &o->checkpoint_every,
                       "iterations between checkpoints (0: end only)");
  om->AddDefaultOption("GsTrain.resume", &o->resume, "resume from <output_path>/checkpoint");
  om->AddDefaultOption("GsTrain.save_renders", &o->save_renders, "write held-out renders beside ground truth");
  om->AddDefaultOption("GsTrain.log_every", &o->log_every, "iterations between progress lines / NaN checks");
  om->AddDefaultOption("GsTrain.eval_every", &o->eval_every,
                       "iterations between held-out PSNR evaluations written to eval_log.csv (0: none)");
}

}  // namespace salientgs
