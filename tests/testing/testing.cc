#include "tests/testing/testing.h"

#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>

#include "colmap_ext/controllers/colmap_runner.h"

namespace fs = std::filesystem;

namespace salientgs {
namespace testing {

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  const fs::path base = fs::temp_directory_path();
  for (int attempt = 0;; ++attempt) {
    const fs::path p = base / ("salientgs_test_" + std::to_string(getpid()) + "_" +
                               std::to_string(counter++) + "_" + std::to_string(attempt));
    std::error_code ec;
    if (fs::create_directory(p, ec)) {
      path_ = p.string();
      return;
    }
  }
}

TempDir::~TempDir() {
  if (std::getenv("SALIENTGS_KEEP_TEST_DIRS")) return;
  std::error_code ec;
  fs::remove_all(path_, ec);
}

std::string TempDir::File(const std::string& name) const { return (fs::path(path_) / name).string(); }

std::string SharedDataDir() {
  std::error_code ec;
  if (const char* env = std::getenv("SALIENTGS_SHARED_DATA"); env && *env) {
    return fs::is_directory(env, ec) ? std::string(env) : "";
  }
  const char* src = std::getenv("SALIENTGS_SOURCE_DIR");
  const fs::path dir = fs::path(src ? src : SALIENTGS_SOURCE_DIR_DEFAULT) / ".." / "shared" / "data";
  return fs::is_directory(dir, ec) ? fs::canonical(dir, ec).string() : "";
}

std::string RealColmapExecutable() {
  try {
    return FindRealColmapExecutable();
  } catch (...) {
    return "";
  }
}

std::string FrontEndExecutable() {
  const char* bin = std::getenv("SALIENTGS_BINARY_DIR");
  return (fs::path(bin ? bin : SALIENTGS_BINARY_DIR_DEFAULT) / "bin" / "colmap").string();
}

}  // namespace testing
}  // namespace salientgs
