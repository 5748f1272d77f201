#include "gs_trainer/strategy/importance_pass.h"

#include <algorithm>
#include <numeric>

#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/timer.h"

namespace salientgs {

std::vector<int> SampleImportanceViews(int num_train, int num_views, std::mt19937_64* rng) {
  THROW_CHECK_GE(num_train, 1);
  std::vector<int> all(num_train);
  std::iota(all.begin(), all.end(), 0);
  if (num_views >= num_train) return all;
  // Partial Fisher-Yates: the first num_views entries are a uniform sample.
  for (int i = 0; i < num_views; ++i) {
    std::uniform_int_distribution<int> pick(i, num_train - 1);
    std::swap(all[i], all[pick(*rng)]);
  }
  all.resize(num_views);
  std::sort(all.begin(), all.end());
  return all;
}

ImportanceScores RunImportancePass(Backend* backend, const std::vector<ImportanceView>& views, int sh_degree,
                                   const std::array<float, 3>& background, const ImportanceOptions& options) {
  THROW_CHECK_MSG(!views.empty(), "an importance pass needs at least one view");
  Timer timer;
  std::vector<ViewAccumulation> acc(views.size());
  RenderOutput render;
  for (size_t k = 0; k < views.size(); ++k) {
    const ImportanceView& v = views[k];
    THROW_CHECK(v.rgb != nullptr);
    backend->Render(v.camera, sh_degree, background, &render);
    const std::vector<float> m = NormalizeErrorMap(ErrorMap(render.rgb, *v.rgb), options);
    const PixelWeightMaps maps = ComputePixelWeightMaps(m, options);
    backend->AccumulateImportance(v.camera, sh_degree, background, maps.phi_hi.data(), maps.phi_lo.data(),
                                  options.attribution, &acc[k]);
  }
  ImportanceScores scores = ComputeImportanceScores(acc, options);
  VLOG(1) << "importance pass over " << views.size() << " views, " << scores.importance.size() << " Gaussians in "
          << timer.ElapsedSeconds() << " s";
  return scores;
}

}  // namespace salientgs
