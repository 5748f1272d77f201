// Built when CUDA is off: the same API, every call reports that there is no device
// (the mapper never constructs it then: UseCudaForSfm is false).
#include "cuda/include/gs_cuda/sfm.h"

#include "colmap_ext/util/logging.h"

namespace salientgs {
namespace cuda {

struct SfmPairReducer::Impl {};

namespace {
[[noreturn]] void NoCuda() {
  THROW_ERROR("SfmPairReducer: this build has no CUDA support (configure with -DSALIENTGS_CUDA=ON)");
}
}  // namespace

SfmPairReducer::SfmPairReducer(const double*, size_t, const int*, const int64_t*, int) { NoCuda(); }
SfmPairReducer::~SfmPairReducer() = default;
int SfmPairReducer::NumPairs() const { NoCuda(); }
size_t SfmPairReducer::NumMatches() const { NoCuda(); }
void SfmPairReducer::EpipolarForms(const double*, const uint8_t*, bool, double, double*, int64_t*) { NoCuda(); }
void SfmPairReducer::EpipolarPrune(const double*, const uint8_t*, double, uint8_t*) { NoCuda(); }
void SfmPairReducer::TranslationForms(const double*, const double*, const uint8_t*, double, bool, double, double*) { NoCuda(); }
void SfmPairReducer::TranslationSigns(const double*, const double*, const uint8_t*, double, double, int*, int*) { NoCuda(); }
void SfmPairReducer::TranslationSupport(const double*, const double*, double, double, uint8_t*, int*) { NoCuda(); }

}  // namespace cuda
}  // namespace salientgs
