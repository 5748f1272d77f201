#include "colmap_ext/global_sfm/pair_reductions.h"

#include "colmap_ext/util/logging.h"
#include "cuda/include/gs_cuda/device.h"
#include "cuda/include/gs_cuda/sfm.h"
#include "cuda/include/gs_cuda/sfm_math.h"

namespace salientgs {

using namespace sfm_math;  // NOLINT: the per-match terms

bool CheckSfmDevice(const std::string& device) {
  CHECK_OPTION_IMPL(device == "auto" || device == "cpu" || device == "cuda", "device",
                    "'" << device << "' is not one of auto, cpu, cuda");
  return true;
}

bool UseCudaForSfm(const std::string& device) {
  if (device == "cpu") return false;
  const bool available = cuda::BuiltWithCuda() && cuda::DeviceAvailable();
  if (device == "cuda" && !available) {
    THROW_ERROR("first-order mapper device 'cuda': no usable GPU (" << cuda::DeviceDescription() << ")");
  }
  return available;
}

PairMatchSet GatherPairMatches(const std::vector<std::vector<Eigen::Vector3d>>& bearings, const ViewGraph& graph,
                               const std::vector<int>& pairs) {
  PairMatchSet set;
  std::vector<int> image_offset(bearings.size() + 1, 0);
  for (size_t i = 0; i < bearings.size(); ++i) image_offset[i + 1] = image_offset[i] + static_cast<int>(bearings[i].size());
  set.bearings.resize(3 * static_cast<size_t>(image_offset.back()));
  for (size_t i = 0; i < bearings.size(); ++i) {
    for (size_t k = 0; k < bearings[i].size(); ++k) {
      for (int c = 0; c < 3; ++c) set.bearings[3 * (image_offset[i] + k) + c] = bearings[i][k](c);
    }
  }
  set.offsets.reserve(pairs.size() + 1);
  for (const int p : pairs) set.offsets.push_back(set.offsets.back() + static_cast<int64_t>(graph.pairs[p].matches.size()));
  set.matches.resize(2 * set.NumMatches());
  for (size_t q = 0; q < pairs.size(); ++q) {
    const ImagePair& pair = graph.pairs[pairs[q]];
    int* out = set.matches.data() + 2 * set.offsets[q];
    for (const Eigen::Vector2i& m : pair.matches) {
      *out++ = image_offset[pair.image_idx1] + m(0);
      *out++ = image_offset[pair.image_idx2] + m(1);
    }
  }
  return set;
}

PairReducer::PairReducer(const PairMatchSet& set, bool use_cuda) : set_(set) {
  if (use_cuda) {
    device_ = std::make_unique<cuda::SfmPairReducer>(set.bearings.data(), set.bearings.size() / 3, set.matches.data(),
                                                     set.offsets.data(), set.NumPairs());
  }
}

PairReducer::~PairReducer() = default;

void PairReducer::EpipolarForms(const std::vector<double>& f, const std::vector<uint8_t>& active, bool least_squares,
                                double epsilon, std::vector<double>* forms, std::vector<int64_t>* counts) const {
  const int num_pairs = set_.NumPairs();
  THROW_CHECK_EQ(f.size(), 9 * static_cast<size_t>(num_pairs));
  THROW_CHECK_EQ(active.size(), set_.NumMatches());
  forms->assign(kNumEpipolarFormEntries * static_cast<size_t>(num_pairs), 0.0);
  counts->assign(num_pairs, 0);
  if (device_) {
    device_->EpipolarForms(f.data(), active.data(), least_squares, epsilon, forms->data(), counts->data());
    return;
  }
#pragma omp parallel for schedule(dynamic, 8)
  for (int p = 0; p < num_pairs; ++p) {
    double W[kNumEpipolarFormEntries] = {0};
    int64_t count = 0;
    for (int64_t k = set_.offsets[p]; k < set_.offsets[p + 1]; ++k) {
      if (!active[k]) continue;
      double a[9];
      EpipolarRow(&set_.bearings[3 * set_.matches[2 * k]], &set_.bearings[3 * set_.matches[2 * k + 1]], a);
      const double w = least_squares ? 1.0 : IrlsWeight(Dot9(a, &f[9 * p]), epsilon);
      for (int i = 0; i < 9; ++i) {
        const double wa = w * a[i];
        for (int j = 0; j <= i; ++j) W[LowerIndex(i, j)] += wa * a[j];
      }
      ++count;
    }
    std::copy(W, W + kNumEpipolarFormEntries, forms->data() + kNumEpipolarFormEntries * static_cast<size_t>(p));
    (*counts)[p] = count;
  }
}

void PairReducer::EpipolarPrune(const std::vector<double>& f, const std::vector<uint8_t>& original, double threshold,
                                std::vector<uint8_t>* active) const {
  const int num_pairs = set_.NumPairs();
  THROW_CHECK_EQ(original.size(), set_.NumMatches());
  active->resize(original.size());
  if (device_) {
    device_->EpipolarPrune(f.data(), original.data(), threshold, active->data());
    return;
  }
#pragma omp parallel for schedule(dynamic, 8)
  for (int p = 0; p < num_pairs; ++p) {
    for (int64_t k = set_.offsets[p]; k < set_.offsets[p + 1]; ++k) {
      double a[9];
      EpipolarRow(&set_.bearings[3 * set_.matches[2 * k]], &set_.bearings[3 * set_.matches[2 * k + 1]], a);
      (*active)[k] = original[k] && std::abs(Dot9(a, &f[9 * p])) < threshold;
    }
  }
}

void PairReducer::TranslationForms(const std::vector<double>& R, const std::vector<double>& t,
                                   const std::vector<uint8_t>& fit, double min_sin, bool unweighted, double epsilon,
                                   std::vector<double>* forms) const {
  const int num_pairs = set_.NumPairs();
  THROW_CHECK_EQ(R.size(), 9 * static_cast<size_t>(num_pairs));
  THROW_CHECK_EQ(t.size(), 3 * static_cast<size_t>(num_pairs));
  THROW_CHECK_EQ(fit.size(), set_.NumMatches());
  forms->assign(kNumTranslationFormEntries * static_cast<size_t>(num_pairs), 0.0);
  if (device_) {
    device_->TranslationForms(R.data(), t.data(), fit.data(), min_sin, unweighted, epsilon, forms->data());
    return;
  }
#pragma omp parallel for schedule(dynamic, 8)
  for (int p = 0; p < num_pairs; ++p) {
    double A[kNumTranslationFormEntries] = {0};
    for (int64_t k = set_.offsets[p]; k < set_.offsets[p + 1]; ++k) {
      if (!fit[k]) continue;
      double r1[3], m[3];
      TranslationRow(&R[9 * p], &set_.bearings[3 * set_.matches[2 * k]], &set_.bearings[3 * set_.matches[2 * k + 1]], r1, m);
      // Low-parallax matches carry no direction information.
      if (std::sqrt(Dot3(m, m)) < min_sin) continue;
      const double w = unweighted ? 1.0 : IrlsWeight(Dot3(&t[3 * p], m), epsilon);
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j <= i; ++j) A[LowerIndex(i, j)] += w * m[i] * m[j];
      }
    }
    std::copy(A, A + kNumTranslationFormEntries, forms->data() + kNumTranslationFormEntries * static_cast<size_t>(p));
  }
}

void PairReducer::TranslationSigns(const std::vector<double>& R, const std::vector<double>& t,
                                   const std::vector<uint8_t>& active, double min_sin, double max_error,
                                   std::vector<int>* positive, std::vector<int>* negative) const {
  const int num_pairs = set_.NumPairs();
  positive->assign(num_pairs, 0);
  negative->assign(num_pairs, 0);
  if (device_) {
    device_->TranslationSigns(R.data(), t.data(), active.data(), min_sin, max_error, positive->data(), negative->data());
    return;
  }
#pragma omp parallel for schedule(dynamic, 8)
  for (int p = 0; p < num_pairs; ++p) {
    const double* tp = &t[3 * p];
    const double tn[3] = {-tp[0], -tp[1], -tp[2]};
    int pos = 0, neg = 0;
    for (int64_t k = set_.offsets[p]; k < set_.offsets[p + 1]; ++k) {
      if (!active[k]) continue;
      const double* x2 = &set_.bearings[3 * set_.matches[2 * k + 1]];
      double r1[3], m[3];
      TranslationRow(&R[9 * p], &set_.bearings[3 * set_.matches[2 * k]], x2, r1, m);
      if (std::sqrt(Dot3(m, m)) < min_sin || std::abs(Dot3(tp, m)) >= max_error) continue;
      pos += RaysCheiral(r1, x2, tp) ? 1 : 0;
      neg += RaysCheiral(r1, x2, tn) ? 1 : 0;
    }
    (*positive)[p] = pos;
    (*negative)[p] = neg;
  }
}

void PairReducer::TranslationSupport(const std::vector<double>& R, const std::vector<double>& t, double min_sin,
                                     double max_error, std::vector<uint8_t>* active, std::vector<int>* support) const {
  const int num_pairs = set_.NumPairs();
  THROW_CHECK_EQ(active->size(), set_.NumMatches());
  support->assign(num_pairs, 0);
  if (device_) {
    device_->TranslationSupport(R.data(), t.data(), min_sin, max_error, active->data(), support->data());
    return;
  }
#pragma omp parallel for schedule(dynamic, 8)
  for (int p = 0; p < num_pairs; ++p) {
    int count = 0;
    for (int64_t k = set_.offsets[p]; k < set_.offsets[p + 1]; ++k) {
      if (!(*active)[k]) continue;
      const double* x2 = &set_.bearings[3 * set_.matches[2 * k + 1]];
      double r1[3], m[3];
      TranslationRow(&R[9 * p], &set_.bearings[3 * set_.matches[2 * k]], x2, r1, m);
      const bool low = std::abs(Dot3(&t[3 * p], m)) < max_error;
      const bool small = std::sqrt(Dot3(m, m)) < min_sin;
      const bool cheiral = RaysCheiral(r1, x2, &t[3 * p]);
      (*active)[k] = low && (cheiral || small);
      count += (low && !small && cheiral) ? 1 : 0;
    }
    (*support)[p] = count;
  }
}

}  // namespace salientgs
