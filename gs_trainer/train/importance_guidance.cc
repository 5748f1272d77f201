#include "gs_trainer/train/importance_guidance.h"

#include <algorithm>
#include <random>

#include "colmap_ext/util/logging.h"
#include "gs_trainer/strategy/importance_pass.h"

namespace salientgs {

std::unique_ptr<ImportanceSampler> MakeGuidedSampler(const GsTrainOptions& options, const TrainingScene* scene,
                                                     const std::vector<RenderCamera>* cameras) {
  if (!options.importance_guidance) return nullptr;
  THROW_CHECK_MSG(options.Check(), "invalid --GsTrain options (see the log above)");
  THROW_CHECK(scene != nullptr && !scene->train.empty());
  THROW_CHECK(cameras == nullptr || cameras->size() == scene->train.size());
  ImportanceSamplerOptions sampler_options;
  sampler_options.tau_imp = options.tau_imp;
  sampler_options.lambda_mix = options.lambda_mix;
  sampler_options.tau_red = options.tau_red;
  sampler_options.guided_birth = options.guided_birth;
  sampler_options.guided_relocation = options.guided_relocation;
  // Its own generator (seeded from --GsTrain.seed) so view sampling does not
  // perturb the trainer's image order or the MCMC draws.
  sampler_options.seed = static_cast<uint64_t>(options.seed) ^ 0x696d70ull;
  auto sampler = std::make_unique<ImportanceSampler>(sampler_options);
  ImportanceOptions score_options;
  score_options.footprint_normalization = options.footprint_normalization;
  score_options.attribution = options.importance_attribution;
  const std::array<float, 3> background = options.BackgroundColor();
  const int max_sh = options.sh_degree, sh_interval = options.sh_degree_interval, k = options.importance_views;
  sampler->SetRefresh(options.pose_warmup, options.importance_interval,
                      [=](int iteration, Backend* backend, std::mt19937_64* rng) {
                        std::vector<ImportanceView> views;
                        for (int i : SampleImportanceViews(static_cast<int>(scene->train.size()), k, rng))
                          views.push_back({cameras ? (*cameras)[i] : scene->train[i].camera, &scene->train[i].rgb});
                        const int sh_degree = std::min(iteration / sh_interval, max_sh);  // as the loop's
                        return RunImportancePass(backend, views, sh_degree, background, score_options);
                      });
  return sampler;
}

}  // namespace salientgs
