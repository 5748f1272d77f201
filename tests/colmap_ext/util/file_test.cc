#include "colmap_ext/util/file.h"

#include <fstream>

#include <gtest/gtest.h>

#include "colmap_ext/util/logging.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

std::string Slurp(const std::string& path) { return ReadTextFile(path); }

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
}

TEST(WriteFileAtomically, ReplacesOnlyOnSuccess) {
  testing::TempDir dir;
  const std::string path = dir.File("out.txt");
  WriteText(path, "old");
  EXPECT_THROW(WriteFileAtomically(path,
                                   [](const std::string& tmp) {
                                     WriteText(tmp, "half");
                                     THROW_ERROR("disk full");
                                   }),
               Error);
  EXPECT_EQ(Slurp(path), "old");
  EXPECT_EQ(ListFileNames(dir.path()).size(), 1u) << "the temporary file must be removed";
  WriteFileAtomically(path, [](const std::string& tmp) { WriteText(tmp, "new"); });
  EXPECT_EQ(Slurp(path), "new");
}

TEST(WriteFileAtomically, MissingFolderIsAClearError) {
  try {
    WriteFileAtomically("/nonexistent_salientgs/x.txt", [](const std::string&) {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_salientgs"), std::string::npos);
  }
}

TEST(WriteDirAtomically, KeepsOldFolderWhenWriteFails) {
  testing::TempDir dir;
  const std::string out = dir.File("model");
  CreateDirIfNotExists(out);
  WriteText(JoinPaths(out, "a.txt"), "old");
  EXPECT_THROW(WriteDirAtomically(out,
                                  [](const std::string& tmp) {
                                    WriteText(JoinPaths(tmp, "a.txt"), "new");
                                    THROW_ERROR("failed half-way");
                                  }),
               Error);
  EXPECT_EQ(Slurp(JoinPaths(out, "a.txt")), "old");
  EXPECT_EQ(ListFileNames(dir.path()).size(), 0u);
  WriteDirAtomically(out, [](const std::string& tmp) { WriteText(JoinPaths(tmp, "b.txt"), "new"); });
  EXPECT_FALSE(ExistsFile(JoinPaths(out, "a.txt")));
  EXPECT_EQ(Slurp(JoinPaths(out, "b.txt")), "new");
}

TEST(RequireFile, NamesWhatIsMissing) {
  try {
    RequireFile("/nonexistent_salientgs.db", "Database");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Database /nonexistent_salientgs.db"), std::string::npos);
  }
}

}  // namespace
}  // namespace salientgs
