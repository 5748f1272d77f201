#include "colmap_ext/util/subprocess.h"

#include <gtest/gtest.h>

#include "colmap_ext/util/logging.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

TEST(RunSubprocess, CapturesOutputAndExitCode) {
  testing::TempDir dir;
  SubprocessOptions options;
  options.log_path = dir.File("log.txt");
  const auto result = RunSubprocess({"sh", "-c", "echo out; echo err >&2; exit 3"}, options);
  EXPECT_EQ(result.exit_code, 3);
  const std::string tail = result.Tail();
  EXPECT_NE(tail.find("out"), std::string::npos);
  EXPECT_NE(tail.find("err"), std::string::npos);
}

TEST(RunSubprocess, ReportsSignals) {
  const auto result = RunSubprocess({"sh", "-c", "kill -ABRT $$"});
  EXPECT_EQ(result.exit_code, 128 + 6);
}

TEST(RunSubprocess, MissingProgramThrows) {
  EXPECT_THROW(RunSubprocess({"/nonexistent/program_salientgs"}), Error);
}

TEST(RunSubprocess, TailKeepsLastLines) {
  testing::TempDir dir;
  SubprocessOptions options;
  options.log_path = dir.File("log.txt");
  const auto result = RunSubprocess({"sh", "-c", "for i in 1 2 3 4 5; do echo line$i; done"}, options);
  EXPECT_EQ(result.Tail(2), "line4\nline5\n");
}

}  // namespace
}  // namespace salientgs
