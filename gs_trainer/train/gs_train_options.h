// Options of the trainer: a plain struct that knows nothing of the command
// line. colmap_ext/exe/gs_train_option_registration.h binds every field to the
// flag --GsTrain.<field> of `colmap gs_train`. Defaults are the 3DGS-MCMC /
// gsplat values of ../shared/design/gaussian_splatting.md.
#pragma once

#include <array>
#include <string>

#include "colmap_ext/util/enum_names.h"
#include "gs_trainer/render/backend.h"

namespace salientgs {

// The choices among the options below: each enum with its one name table (the
// names of --GsTrain.<option> and of INI files). Render's enums are named here,
// where they become options (render knows nothing of the command line).
inline const auto& EnumNames(BackendDevice) {
  static constexpr EnumName<BackendDevice> kNames[] = {
      {BackendDevice::kAuto, "auto"}, {BackendDevice::kCpu, "cpu"}, {BackendDevice::kCuda, "cuda"}};
  return kNames;
}
inline const auto& EnumNames(ImportanceAttribution) {
  static constexpr EnumName<ImportanceAttribution> kNames[] = {{ImportanceAttribution::kHits, "hits"},
                                                               {ImportanceAttribution::kBlendWeight, "blend_weight"}};
  return kNames;
}
inline const auto& EnumNames(ReprojectionLossType) {
  static constexpr EnumName<ReprojectionLossType> kNames[] = {{ReprojectionLossType::kHuber, "huber"},
                                                              {ReprojectionLossType::kL2, "l2"}};
  return kNames;
}
// How the poses are optimised: one dense Adam over all of them, or one Adam per view.
enum class PoseOptimizerKind { kShared, kPerView };
inline const auto& EnumNames(PoseOptimizerKind) {
  static constexpr EnumName<PoseOptimizerKind> kNames[] = {{PoseOptimizerKind::kShared, "shared"},
                                                           {PoseOptimizerKind::kPerView, "per_view"}};
  return kNames;
}
// The pose that never moves: the first image by name, or the first training view.
enum class PoseGauge { kFirstImage, kFirstTrain };
inline const auto& EnumNames(PoseGauge) {
  static constexpr EnumName<PoseGauge> kNames[] = {{PoseGauge::kFirstImage, "first_image"},
                                                   {PoseGauge::kFirstTrain, "first_train"}};
  return kNames;
}
// The BA term's track points: refined by their own Adam, or SfM's, fixed.
enum class TrackPointMode { kFree, kFixed };
inline const auto& EnumNames(TrackPointMode) {
  static constexpr EnumName<TrackPointMode> kNames[] = {{TrackPointMode::kFree, "free"},
                                                        {TrackPointMode::kFixed, "fixed"}};
  return kNames;
}
// When the held-out poses are fitted: during training (each epoch) or after it.
enum class HeldOutPoseFit { kDuring, kAfter };
inline const auto& EnumNames(HeldOutPoseFit) {
  static constexpr EnumName<HeldOutPoseFit> kNames[] = {{HeldOutPoseFit::kDuring, "during"},
                                                        {HeldOutPoseFit::kAfter, "after"}};
  return kNames;
}

struct GsTrainOptions {
  // --- Input -------------------------------------------------------------
  int downscale = 1;              // image downscale factor: 1, 2, 4 or 8
  bool eval = false;              // hold out every test_every-th image (by sorted name)
  int test_every = 8;
  std::string background = "black";  // "black", "white" or "r,g,b" in [0,1]; alpha is composited on it

  // --- Schedule ----------------------------------------------------------
  int iterations = 30000;
  int sh_degree = 3;              // max SH degree
  int sh_degree_interval = 1000;  // one more band every this many iterations
  BackendDevice device = BackendDevice::kAuto;  // auto, cpu, cuda
  int seed = 0;

  // --- Initialisation (MCMC) ---------------------------------------------
  double init_opacity = 0.5;
  double init_scale = 0.1;        // times the RMS distance to the 3 nearest points
  int random_init_count = 100000; // points for random init when the model has no 3D points
  double random_init_extent = 3.0;// random init cube half-size in scene extents
  double random_init_visible_fraction = 0.5;  // keep random points seen by this fraction of views (0: plain cube)

  // --- Optimiser (learning rates per parameter group) --------------------
  double means_lr = 1.6e-4;       // times the scene extent, decays log-linearly to means_lr_final
  double means_lr_final = 1.6e-6;
  double sh_dc_lr = 2.5e-3;
  double sh_rest_lr = 1.25e-4;
  double opacity_lr = 0.05;
  double scales_lr = 5e-3;
  double quats_lr = 1e-3;
  double adam_eps = 1e-15;

  // --- Loss --------------------------------------------------------------
  double ssim_lambda = 0.2;
  double opacity_reg = 0.01;
  double scale_reg = 0.01;

  // --- MCMC population management ----------------------------------------
  int cap_max = 1500000;
  int refine_start = 500;
  int refine_stop = 25000;
  int refine_every = 100;
  double min_opacity = 0.005;     // "dead" threshold on sigmoid opacity
  double growth_rate = 0.05;      // births per refine event, as a fraction of the count
  double noise_lr = 5e5;          // SGLD noise scale (times the current means lr)

  // --- Importance-guided MCMC (paper section 3.3; docs/paper_parity.md) -------
  // Master switch (CPU and CUDA backends); the three ablation switches act under it.
  bool importance_guidance = true;
  bool guided_birth = true;            // birth parents drawn from the importance weights
  bool guided_relocation = true;       // importance-weighted targets + redundancy > tau_red is dead
  bool footprint_normalization = true; // divide per-Gaussian sums by the projected footprint
  // hits: a pixel's full weight to each Gaussian it composites; blend_weight: scaled by that Gaussian's T * alpha
  ImportanceAttribution importance_attribution = ImportanceAttribution::kHits;
  int importance_interval = 500;       // iterations between importance passes
  int pose_warmup = 3000;              // first importance pass (the paper's pose warm-up)
  int importance_views = 10;           // K training views rendered per pass
  double tau_imp = 5.0;                // softplus knee on the 0-100 importance scale
  double lambda_mix = 0.05;            // opacity-independent share of the sampling weight
  double tau_red = 0.9;                // redundancy above which a Gaussian is relocated

  // --- Joint pose refinement (paper section 3.4; docs/paper_parity.md) -------
  bool pose_opt = true;            // refine the training poses jointly (see pose_gauge)
  PoseOptimizerKind pose_optimizer = PoseOptimizerKind::kShared;  // shared: one dense Adam over all poses;
                                                                  // per_view: one Adam per view
  // The pose that never moves: first_image, the first image by name (a held-out view when it is held
  // out), or first_train (the first training view).
  PoseGauge pose_gauge = PoseGauge::kFirstImage;
  double pose_lr = 1e-4;           // Adam lr: radians (rotation), times the scene extent (translation)
  double pose_lr_final = 1e-6;     // decays log-linearly to this at the last iteration
  int pose_opt_start = 0;          // first iteration with pose updates
  bool ba_loss = true;             // + ba_lambda * mean penalty of the SfM tracks' reprojection residuals
  double ba_lambda = 0.01;
  // huber: per-coordinate Huber of width ba_huber_delta; l2: Euclidean distance
  ReprojectionLossType ba_robust = ReprojectionLossType::kHuber;
  double ba_huber_delta = 1.0;     // pixels at the training resolution
  TrackPointMode ba_points = TrackPointMode::kFree;  // free: track points refined by their own Adam; fixed: SfM's
  double ba_points_lr = 1e-4;      // their Adam lr, times the scene extent, decaying 100x over the run
  // Focal length (one scale for fx, fy) and principal point of every COLMAP camera, refined
  // with the poses (same start and decay; the views of one camera share them; BA term included).
  bool intrinsics_opt = false;
  double focal_lr = 2e-5;          // Adam lr of the log focal length
  double principal_point_lr = 5e-3;// Adam lr of the principal point, pixels at the training resolution
  // Held-out views: their poses fitted to their photos on frozen Gaussians, during training
  // (one step per held-out view after every epoch, photometric + BA term) or after it
  // (test_pose_steps steps per view, photometric only).
  HeldOutPoseFit test_pose_fit = HeldOutPoseFit::kDuring;
  int test_pose_steps = 200;       // steps per view of the fit after training (0: no fit)
  double test_pose_lr = 1e-4;      // its lr, decaying 100x over its updates

  // --- Output ------------------------------------------------------------
  int checkpoint_every = 5000;    // iterations between checkpoints (0: only at the end)
  bool resume = false;            // continue from <output_path>/checkpoint
  bool save_renders = true;       // held-out renders beside ground truth as PNG
  int log_every = 100;            // progress / NaN-guard interval
  int eval_every = 0;             // iterations between held-out PSNR evaluations (eval_log.csv; 0: none)

  bool Check() const;
  // The background colour parsed from `background` (Check() validates it).
  std::array<float, 3> BackgroundColor() const;
};

}  // namespace salientgs
