#include "colmap_ext/retrieval/pair_list.h"

#include <gtest/gtest.h>

#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

TEST(PairList, WritesOneSpaceSeparatedPairPerLine) {
  testing::TempDir dir;
  const std::string path = dir.File("pairs.txt");
  WritePairList(path, {{"a/0000.jpg", "b/0001.jpg"}, {"x.png", "y.png"}});
  EXPECT_EQ(ReadTextFile(path), "a/0000.jpg b/0001.jpg\nx.png y.png\n");
  const auto pairs = ReadPairList(path);
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[1].second, "y.png");
  EXPECT_EQ(ListFileNames(dir.path()), (std::vector<std::string>{"pairs.txt"}));  // no temp left
}

TEST(PairList, RejectsInexpressibleNamesAndUnwritablePaths) {
  testing::TempDir dir;
  EXPECT_THROW(WritePairList(dir.File("p.txt"), {{"my photo.jpg", "b.jpg"}}), Error);
  EXPECT_THROW(WritePairList(dir.File("p.txt"), {{"a.jpg", ""}}), Error);
  EXPECT_FALSE(ExistsFile(dir.File("p.txt")));
  EXPECT_THROW(WritePairList(dir.File("missing/p.txt"), {{"a", "b"}}), Error);
}

TEST(PairList, ReadSkipsCommentsAndBlankLines) {
  testing::TempDir dir;
  const std::string path = dir.File("p.txt");
  WriteFileAtomically(path, [](const std::string& tmp) {
    FILE* f = fopen(tmp.c_str(), "w");
    fputs("# header\n\n  a b extra\nc d\n", f);
    fclose(f);
  });
  const auto pairs = ReadPairList(path);
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0], ImageNamePair("a", "b"));
}

}  // namespace
}  // namespace salientgs
