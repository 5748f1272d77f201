#include "colmap_ext/matching/sift_matcher.h"

#include <algorithm>
#include <cmath>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define SALIENTGS_HAS_X86 1
#endif

#include "colmap_ext/util/logging.h"

namespace salientgs {
namespace {

constexpr int kDims = MatchingDescriptors::kDims;
constexpr int kRowBlock = MatchingDescriptors::kRowBlock;
constexpr int kLanes = 8;
static_assert(MatchingDescriptors::kRowPadding % kLanes == 0, "tiles are whole vectors");
// Columns (rows of descriptors2) per tile of dot products of one row block:
// the tile (4 x 256 int32) stays in L1 while the scans read it.
constexpr int kTile = 256;

// Best and second-best dot product seen so far, the best one's index; fed in
// increasing index order, so ties keep the first index, as COLMAP's scan does.
struct TopTwo {
  int best = 0;
  int second = 0;
  int index = -1;
  void Add(int dot, int i) {
    if (dot > best) {
      second = best;
      best = dot;
      index = i;
    } else if (dot > second) {
      second = dot;
    }
  }
};

// The scans of every column (descriptor of image 2), structure of arrays.
struct ColumnScans {
  explicit ColumnScans(int n) : best(n, 0), second(n, 0), index(n, -1) {}
  std::vector<int32_t> best, second, index;
  TopTwo Get(int j) const { return {best[j], second[j], index[j]}; }
};

// One row block (rows i .. i + 3 of descriptors1) against every column: the
// rows' scans come back in `rows`, the columns' scans advance by these rows.
using RowBlockFn = void (*)(const MatchingDescriptors& d1, int i, const MatchingDescriptors& d2, TopTwo* rows,
                            ColumnScans* columns);

void RowBlockPortable(const MatchingDescriptors& d1, int i, const MatchingDescriptors& d2, TopTwo* rows,
                      ColumnScans* columns) {
  for (int r = 0; r < kRowBlock; ++r) rows[r] = TopTwo();
  const int16_t* a = d1.Row(i);
  for (int j = 0; j < d2.NumPaddedRows(); ++j) {
    const int16_t* b = d2.Row(j);
    TopTwo column = columns->Get(j);
    for (int r = 0; r < kRowBlock; ++r) {
      int32_t dot = 0;
      for (int k = 0; k < kDims; ++k) dot += int32_t(a[r * kDims + k]) * int32_t(b[k]);
      rows[r].Add(dot, j);
      column.Add(dot, i + r);
    }
    columns->best[j] = column.best;
    columns->second[j] = column.second;
    columns->index[j] = column.index;
  }
}

#ifdef SALIENTGS_HAS_X86
// Dots of the 4 rows a[0..3] with rows b[0] and b[1] as (r, c) = (0,0) (0,1)
// (1,0) (1,1) in lo and (2,0) .. (3,1) in hi. 8 accumulators of 8 int32 lanes,
// 16 multiply-adds per instruction: products of values <= 255 and their sums
// over 128 dimensions fit int32, so the dots are exact.
__attribute__((target("avx2"))) inline void DotBlockAvx2(const int16_t* a, const int16_t* b, __m128i* lo,
                                                          __m128i* hi) {
  __m256i acc[kRowBlock][2];
  for (int r = 0; r < kRowBlock; ++r) acc[r][0] = acc[r][1] = _mm256_setzero_si256();
  for (int k = 0; k < kDims; k += 16) {
    const __m256i b0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + k));
    const __m256i b1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + kDims + k));
    for (int r = 0; r < kRowBlock; ++r) {
      const __m256i x = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a + r * kDims + k));
      acc[r][0] = _mm256_add_epi32(acc[r][0], _mm256_madd_epi16(x, b0));
      acc[r][1] = _mm256_add_epi32(acc[r][1], _mm256_madd_epi16(x, b1));
    }
  }
  // Horizontal sums of the 8 accumulators at once.
  const __m256i s0 = _mm256_hadd_epi32(acc[0][0], acc[0][1]);
  const __m256i s1 = _mm256_hadd_epi32(acc[1][0], acc[1][1]);
  const __m256i s2 = _mm256_hadd_epi32(acc[2][0], acc[2][1]);
  const __m256i s3 = _mm256_hadd_epi32(acc[3][0], acc[3][1]);
  const __m256i t0 = _mm256_hadd_epi32(s0, s1);
  const __m256i t1 = _mm256_hadd_epi32(s2, s3);
  *lo = _mm_add_epi32(_mm256_castsi256_si128(t0), _mm256_extracti128_si256(t0, 1));
  *hi = _mm_add_epi32(_mm256_castsi256_si128(t1), _mm256_extracti128_si256(t1, 1));
}

// One step of eight scans at once: v joins (best, second, index) where it is
// larger than best (strictly: the first index wins ties), else may become second.
__attribute__((target("avx2"))) inline void AddToScans(__m256i v, __m256i at, __m256i* best, __m256i* second,
                                                        __m256i* index) {
  const __m256i larger = _mm256_cmpgt_epi32(v, *best);
  *second = _mm256_blendv_epi8(_mm256_max_epi32(*second, v), *best, larger);
  *best = _mm256_max_epi32(*best, v);
  *index = _mm256_blendv_epi8(*index, at, larger);
}

// Rows keep 8 lane-wise scans each (lane l sees the columns = l mod 8 in
// order), merged at the end; columns are updated 8 at a time, rows in order.
__attribute__((target("avx2"))) void RowBlockAvx2(const MatchingDescriptors& d1, int i, const MatchingDescriptors& d2,
                                                  TopTwo* rows, ColumnScans* columns) {
  __m256i row_best[kRowBlock], row_second[kRowBlock], row_index[kRowBlock];
  for (int r = 0; r < kRowBlock; ++r) {
    row_best[r] = row_second[r] = _mm256_setzero_si256();
    row_index[r] = _mm256_set1_epi32(-1);
  }
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  alignas(32) int32_t tile[kRowBlock][kTile];
  const int16_t* a = d1.Row(i);
  for (int j0 = 0; j0 < d2.NumPaddedRows(); j0 += kTile) {
    const int width = std::min(kTile, d2.NumPaddedRows() - j0);
    for (int c = 0; c < width; c += 2) {
      __m128i lo, hi;
      DotBlockAvx2(a, d2.Row(j0 + c), &lo, &hi);
      _mm_storel_epi64(reinterpret_cast<__m128i*>(&tile[0][c]), lo);
      _mm_storeh_pd(reinterpret_cast<double*>(&tile[1][c]), _mm_castsi128_pd(lo));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(&tile[2][c]), hi);
      _mm_storeh_pd(reinterpret_cast<double*>(&tile[3][c]), _mm_castsi128_pd(hi));
    }
    for (int c = 0; c < width; c += kLanes) {
      const int j = j0 + c;
      __m256i* column_best = reinterpret_cast<__m256i*>(&columns->best[j]);
      __m256i* column_second = reinterpret_cast<__m256i*>(&columns->second[j]);
      __m256i* column_index = reinterpret_cast<__m256i*>(&columns->index[j]);
      __m256i cb = _mm256_loadu_si256(column_best), cs = _mm256_loadu_si256(column_second),
              ci = _mm256_loadu_si256(column_index);
      const __m256i at_columns = _mm256_add_epi32(_mm256_set1_epi32(j), lane);
      for (int r = 0; r < kRowBlock; ++r) {
        const __m256i v = _mm256_load_si256(reinterpret_cast<const __m256i*>(&tile[r][c]));
        AddToScans(v, at_columns, &row_best[r], &row_second[r], &row_index[r]);
        AddToScans(v, _mm256_set1_epi32(i + r), &cb, &cs, &ci);
      }
      _mm256_storeu_si256(column_best, cb);
      _mm256_storeu_si256(column_second, cs);
      _mm256_storeu_si256(column_index, ci);
    }
  }
  // A row's scan is the top two of its lanes' values (as a multiset), the
  // best one's first index.
  for (int r = 0; r < kRowBlock; ++r) {
    alignas(32) int32_t best[kLanes], second[kLanes], index[kLanes];
    _mm256_store_si256(reinterpret_cast<__m256i*>(best), row_best[r]);
    _mm256_store_si256(reinterpret_cast<__m256i*>(second), row_second[r]);
    _mm256_store_si256(reinterpret_cast<__m256i*>(index), row_index[r]);
    TopTwo merged;
    for (int l = 0; l < kLanes; ++l) {
      if (best[l] > merged.best || (best[l] == merged.best && best[l] > 0 && index[l] < merged.index)) {
        merged.best = best[l];
        merged.index = index[l];
      }
    }
    bool skipped_best = false;
    for (int l = 0; l < kLanes; ++l) {
      merged.second = std::max(merged.second, second[l]);
      if (best[l] == merged.best && !skipped_best) {
        skipped_best = true;  // one instance of the maximum is the best itself
      } else {
        merged.second = std::max(merged.second, best[l]);
      }
    }
    rows[r] = merged;
  }
}
#endif

RowBlockFn SelectKernel(MatchingKernel kernel) {
#ifdef SALIENTGS_HAS_X86
  if (kernel == MatchingKernel::kAuto && MatchingKernelUsesAvx2()) return &RowBlockAvx2;
#endif
  return &RowBlockPortable;
}

// COLMAP's FindBestMatchesOneWay on one scan's result: index or -1.
std::vector<int> BestMatchesOneWay(const std::vector<TopTwo>& scans, int num_rows, const SiftMatchingOptions& options) {
  // Unit SIFT descriptors are stored scaled to length 512. Float arithmetic as COLMAP's.
  const float kDistNorm = 1.0f / (512.0f * 512.0f);
  const float max_ratio = static_cast<float>(options.max_ratio);
  const float max_distance = static_cast<float>(options.max_distance);
  std::vector<int> matches(num_rows, -1);
  for (int i = 0; i < num_rows; ++i) {
    const TopTwo& s = scans[i];
    if (s.index == -1) continue;
    const float best = std::acos(std::min(kDistNorm * s.best, 1.0f));
    if (best > max_distance) continue;
    const float second = std::acos(std::min(kDistNorm * s.second, 1.0f));
    if (best >= max_ratio * second) continue;  // >=: best == second fails
    matches[i] = s.index;
  }
  return matches;
}

}  // namespace

MatchingDescriptors::MatchingDescriptors(const FeatureDescriptors& descriptors) {
  if (descriptors.rows() > 0 && descriptors.cols() != kDims) {
    THROW_ERROR("SIFT descriptors must have " << kDims << " dimensions, got " << descriptors.cols());
  }
  num_rows_ = static_cast<int>(descriptors.rows());
  num_padded_rows_ = (num_rows_ + kRowPadding - 1) / kRowPadding * kRowPadding;
  values_.assign(static_cast<size_t>(num_padded_rows_) * kDims, 0);
  for (int i = 0; i < num_rows_; ++i) {
    int16_t* row = values_.data() + static_cast<size_t>(i) * kDims;
    for (int k = 0; k < kDims; ++k) row[k] = descriptors(i, k);
  }
}

bool MatchingKernelUsesAvx2() {
#ifdef SALIENTGS_HAS_X86
  static const bool has_avx2 = __builtin_cpu_supports("avx2");
  return has_avx2;
#else
  return false;
#endif
}

FeatureMatches MatchSiftDescriptors(const MatchingDescriptors& descriptors1, const MatchingDescriptors& descriptors2,
                                    const SiftMatchingOptions& options, MatchingKernel kernel) {
  const int n1 = descriptors1.NumRows(), n2 = descriptors2.NumRows();
  FeatureMatches matches;
  if (n1 == 0 || n2 == 0) return matches;
  const RowBlockFn row_block = SelectKernel(kernel);
  // Zero padding rows give dot 0, which never changes a scan: no edge cases.
  std::vector<TopTwo> rows(descriptors1.NumPaddedRows());
  ColumnScans columns(descriptors2.NumPaddedRows());
  for (int i = 0; i < descriptors1.NumPaddedRows(); i += kRowBlock) {
    row_block(descriptors1, i, descriptors2, &rows[i], &columns);
  }
  std::vector<TopTwo> column_scans(n2);
  for (int j = 0; j < n2; ++j) column_scans[j] = columns.Get(j);
  const std::vector<int> matches12 = BestMatchesOneWay(rows, n1, options);
  std::vector<int> matches21;
  if (options.cross_check) matches21 = BestMatchesOneWay(column_scans, n2, options);
  for (int i = 0; i < n1; ++i) {
    const int j = matches12[i];
    if (j == -1 || (options.cross_check && matches21[j] != i)) continue;
    FeatureMatch m;
    m.point2D_idx1 = static_cast<point2D_t>(i);
    m.point2D_idx2 = static_cast<point2D_t>(j);
    matches.push_back(m);
  }
  return matches;
}

}  // namespace salientgs
