#include "colmap_ext/controllers/colmap_runner.h"

#include <cstdlib>

#include <gtest/gtest.h>

#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

TEST(ColmapRunner, RunsRealColmap) {
  SKIP_WITHOUT_COLMAP();
  testing::TempDir dir;
  const std::string db = dir.File("database.db");
  RunColmapCommand("database_creator", {"--database_path", db});
  EXPECT_TRUE(ExistsFile(db));
}

TEST(ColmapRunner, FailureCarriesColmapsLastLines) {
  SKIP_WITHOUT_COLMAP();
  testing::TempDir dir;
  try {
    RunColmapCommand("model_analyzer", {"--path", dir.File("missing_model")}, {dir.File("log.txt")});
    FAIL() << "COLMAP should fail on a missing model";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("model_analyzer failed with exit code"), std::string::npos) << what;
    EXPECT_NE(what.find("do not exist"), std::string::npos) << what;
  }
}

TEST(ColmapRunner, EnvironmentOverrideIsHonouredAndChecked) {
  const char* old = std::getenv("SALIENTGS_COLMAP_EXE");
  const std::string saved = old ? old : "";
  setenv("SALIENTGS_COLMAP_EXE", "/nonexistent/colmap", 1);
  EXPECT_THROW(FindRealColmapExecutable(), Error);
  setenv("SALIENTGS_COLMAP_EXE", "/bin/true", 1);
  EXPECT_EQ(FindRealColmapExecutable(), "/bin/true");
  if (old) {
    setenv("SALIENTGS_COLMAP_EXE", saved.c_str(), 1);
  } else {
    unsetenv("SALIENTGS_COLMAP_EXE");
  }
}

}  // namespace
}  // namespace salientgs
