#include "colmap_ext/global_sfm/pair_reductions.h"

#include <sys/mman.h>

#include <cstdint>

#include <Eigen/Eigenvalues>

#include "colmap_ext/util/logging.h"
#include "cuda/include/gs_cuda/device.h"
#include "cuda/include/gs_cuda/sfm.h"
#include "cuda/include/gs_cuda/sfm_math.h"

namespace salientgs {

using namespace sfm_math;  // NOLINT: the per-match terms

bool UseCudaForSfm(SfmDevice device) {
  if (device == SfmDevice::kCpu) return false;
  const bool available = cuda::BuiltWithCuda() && cuda::DeviceAvailable();
  if (device == SfmDevice::kCuda && !available) {
    THROW_ERROR("first-order mapper device 'cuda': no usable GPU (" << cuda::DeviceDescription() << ")");
  }
  return available;
}

namespace {

// Reserves a large array on transparent huge pages where the kernel allows them
// (madvise mode): the reductions read the bearings at random, and with 4 KiB
// pages the TLB misses of a 20 MB array cost more than the arithmetic.
template <typename T>
void ReserveOnHugePages(size_t n, std::vector<T>* v) {
  v->reserve(n);
  constexpr uintptr_t kHugePage = uintptr_t{1} << 21;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(v->data()) + kHugePage - 1) & ~(kHugePage - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(v->data() + n)) & ~(kHugePage - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

}  // namespace

PairMatchSet GatherPairMatches(const std::vector<std::vector<Eigen::Vector3d>>& bearings, const ViewGraph& graph,
                               const std::vector<int>& pairs) {
  PairMatchSet set;
  std::vector<int> image_offset(bearings.size() + 1, 0);
  for (size_t i = 0; i < bearings.size(); ++i) image_offset[i + 1] = image_offset[i] + static_cast<int>(bearings[i].size());
  ReserveOnHugePages(3 * static_cast<size_t>(image_offset.back()), &set.bearings);
  set.bearings.resize(3 * static_cast<size_t>(image_offset.back()));
  for (size_t i = 0; i < bearings.size(); ++i) {
    for (size_t k = 0; k < bearings[i].size(); ++k) {
      for (int c = 0; c < 3; ++c) set.bearings[3 * (image_offset[i] + k) + c] = bearings[i][k](c);
    }
  }
  set.offsets.reserve(pairs.size() + 1);
  for (const int p : pairs) set.offsets.push_back(set.offsets.back() + static_cast<int64_t>(graph.pairs[p].matches.size()));
  ReserveOnHugePages(2 * set.NumMatches(), &set.matches);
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

namespace {

// A pair's matches address keypoints of its second image at random: the loads
// of the bearings miss the cache and dominated the reductions. Fetching a few
// matches ahead overlaps those misses.
constexpr int64_t kPrefetchDistance = 16;
inline void PrefetchMatch(const PairMatchSet& set, int64_t k, int64_t end) {
  if (k + kPrefetchDistance < end) {
    __builtin_prefetch(&set.bearings[3 * set.matches[2 * (k + kPrefetchDistance)]]);
    __builtin_prefetch(&set.bearings[3 * set.matches[2 * (k + kPrefetchDistance) + 1]]);
  }
}

}  // namespace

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
      PrefetchMatch(set_, k, set_.offsets[p + 1]);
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
      PrefetchMatch(set_, k, set_.offsets[p + 1]);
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

namespace {

// The unit smallest eigenvector of a translation form (the IRLS direction).
void SmallestEigenvector3(const double* lower, double* t) {
  const Eigen::Vector3d v =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(FormToMatrix<3>(lower)).eigenvectors().col(0).normalized();
  for (int c = 0; c < 3; ++c) t[c] = v(c);
}

}  // namespace

void PairReducer::EstimateTranslations(const std::vector<double>& R, const std::vector<uint8_t>& fit,
                                       int num_irls_iterations, double min_sin, double irls_epsilon, double max_error,
                                       std::vector<uint8_t>* active, std::vector<double>* t,
                                       std::vector<int>* support) const {
  const int num_pairs = set_.NumPairs();
  THROW_CHECK_EQ(R.size(), 9 * static_cast<size_t>(num_pairs));
  THROW_CHECK_EQ(fit.size(), set_.NumMatches());
  THROW_CHECK_EQ(active->size(), set_.NumMatches());
  t->assign(3 * static_cast<size_t>(num_pairs), 0.0);
  if (device_) {
    std::vector<double> forms;
    for (int it = 0; it <= num_irls_iterations; ++it) {
      TranslationForms(R, *t, fit, min_sin, /*unweighted=*/it == 0, irls_epsilon, &forms);
      for (int p = 0; p < num_pairs; ++p) {
        SmallestEigenvector3(&forms[static_cast<size_t>(kNumTranslationFormEntries) * p], &(*t)[3 * p]);
      }
    }
    std::vector<int> positive, negative;
    TranslationSigns(R, *t, *active, min_sin, max_error, &positive, &negative);
    for (int p = 0; p < num_pairs; ++p) {
      if (negative[p] > positive[p]) {
        for (int c = 0; c < 3; ++c) (*t)[3 * p + c] = -(*t)[3 * p + c];
      }
    }
    TranslationSupport(R, *t, min_sin, max_error, active, support);
    return;
  }
  support->assign(num_pairs, 0);
  // Same terms, order and arithmetic as the separate reductions.
#pragma omp parallel
  {
    // Per active match of the pair: r1, m, x2 and |m| < min_sin; m of the voting fit matches.
    std::vector<double> r1s, ms, x2s, fit_ms;
    std::vector<uint8_t> small;
#pragma omp for schedule(dynamic, 8)
    for (int p = 0; p < num_pairs; ++p) {
      const double* Rp = &R[9 * p];
      double* tp = &(*t)[3 * p];
      const int64_t begin = set_.offsets[p], end = set_.offsets[p + 1];
      const size_t capacity = static_cast<size_t>(end - begin);
      if (small.size() < capacity) {
        r1s.resize(3 * capacity);
        ms.resize(3 * capacity);
        x2s.resize(3 * capacity);
        fit_ms.resize(3 * capacity);
        small.resize(capacity);
      }
      size_t num = 0, num_fit = 0;
      for (int64_t k = begin; k < end; ++k) {
        PrefetchMatch(set_, k, end);
        if (!(*active)[k]) continue;
        const double* x2 = &set_.bearings[3 * set_.matches[2 * k + 1]];
        double* m = &ms[3 * num];
        TranslationRow(Rp, &set_.bearings[3 * set_.matches[2 * k]], x2, &r1s[3 * num], m);
        std::copy(x2, x2 + 3, &x2s[3 * num]);
        small[num] = std::sqrt(Dot3(m, m)) < min_sin;
        if (fit[k] && !small[num]) {
          std::copy(m, m + 3, &fit_ms[3 * num_fit]);
          ++num_fit;
        }
        ++num;
      }
      for (int it = 0; it <= num_irls_iterations; ++it) {
        double A[kNumTranslationFormEntries] = {0};
        for (size_t k = 0; k < num_fit; ++k) {
          const double* m = &fit_ms[3 * k];
          const double w = it == 0 ? 1.0 : IrlsWeight(Dot3(tp, m), irls_epsilon);
          for (int i = 0; i < 3; ++i) {
            for (int j = 0; j <= i; ++j) A[LowerIndex(i, j)] += w * m[i] * m[j];
          }
        }
        SmallestEigenvector3(A, tp);
      }
      // Sign: cheirality majority of the low-error voting matches.
      const double tn[3] = {-tp[0], -tp[1], -tp[2]};
      int pos = 0, neg = 0;
      for (size_t k = 0; k < num; ++k) {
        if (small[k] || std::abs(Dot3(tp, &ms[3 * k])) >= max_error) continue;
        pos += RaysCheiral(&r1s[3 * k], &x2s[3 * k], tp) ? 1 : 0;
        neg += RaysCheiral(&r1s[3 * k], &x2s[3 * k], tn) ? 1 : 0;
      }
      if (neg > pos) {
        for (int c = 0; c < 3; ++c) tp[c] = -tp[c];
      }
      int count = 0;
      size_t a = 0;
      for (int64_t k = set_.offsets[p]; k < set_.offsets[p + 1]; ++k) {
        if (!(*active)[k]) continue;
        const double* m = &ms[3 * a];
        const bool low = std::abs(Dot3(tp, m)) < max_error;
        const bool cheiral = RaysCheiral(&r1s[3 * a], &x2s[3 * a], tp);
        (*active)[k] = low && (cheiral || small[a]);
        count += (low && !small[a] && cheiral) ? 1 : 0;
        ++a;
      }
      (*support)[p] = count;
    }
  }
}

}  // namespace salientgs
