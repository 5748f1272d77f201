// Shared test infrastructure: temporary folders, the shared data folder,
// the real COLMAP binary, our front-end binary.
#pragma once

#include <string>

namespace salientgs {
namespace testing {

// A fresh empty folder under the system temp dir, removed by the destructor.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const;

 private:
  std::string path_;
};

// ../shared/data beside the source tree (or $SALIENTGS_SHARED_DATA); empty when absent.
std::string SharedDataDir();
// The real COLMAP executable, empty when absent.
std::string RealColmapExecutable();
// build/bin/colmap (our front-end).
std::string FrontEndExecutable();

}  // namespace testing
}  // namespace salientgs

// Skip a test with a reason when shared data / COLMAP are missing.
#define SKIP_WITHOUT_SHARED_DATA()                                                    \
  if (::salientgs::testing::SharedDataDir().empty())                                  \
  GTEST_SKIP() << "../shared/data is absent (set SALIENTGS_SHARED_DATA to run this test)"
#define SKIP_WITHOUT_COLMAP()                                       \
  if (::salientgs::testing::RealColmapExecutable().empty())         \
  GTEST_SKIP() << "the real COLMAP binary is absent (apt-get install colmap)"
