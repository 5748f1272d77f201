#include "colmap_ext/controllers/option_manager.h"

#include <fstream>

#include <gtest/gtest.h>

#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

enum class ToyIndex { kFlat, kHnsw, kIvfPq };
inline const auto& EnumNames(ToyIndex) {
  static constexpr EnumName<ToyIndex> kNames[] = {
      {ToyIndex::kFlat, "flat"}, {ToyIndex::kHnsw, "hnsw"}, {ToyIndex::kIvfPq, "ivf_pq"}};
  return kNames;
}

struct ToyOptions {
  std::string database_path;
  int num_neighbors = 20;
  double ratio = 0.8;
  bool pairs_only = false;
  ToyIndex index = ToyIndex::kFlat;
};

void Register(OptionManager* m, ToyOptions* o) {
  m->AddRequiredOption("database_path", &o->database_path, "COLMAP database");
  m->AddDefaultOption("Toy.num_neighbors", &o->num_neighbors, "neighbours per image");
  m->AddDefaultOption("Toy.ratio", &o->ratio, "a ratio");
  m->AddDefaultOption("Toy.pairs_only", &o->pairs_only, "only write pairs");
  m->AddEnumOption("Toy.index", &o->index, "index type");
  m->AddPassThroughSection("SiftMatching", "forwarded to COLMAP");
}

// Parses an INI file of the given text, which must be refused; returns what the parser printed.
std::string ParseRefusedIni(const std::string& ini, const std::string& text) {
  std::ofstream(ini) << text;
  ToyOptions o;
  OptionManager m("toy");
  Register(&m, &o);
  ::testing::internal::CaptureStderr();
  EXPECT_FALSE(m.Parse({"--project_path", ini}));
  return ::testing::internal::GetCapturedStderr();
}

TEST(OptionManager, ParsesColmapStyleFlags) {
  ToyOptions o;
  OptionManager m("toy");
  Register(&m, &o);
  ASSERT_TRUE(m.Parse({"--database_path", "db.db", "--Toy.num_neighbors", "5", "--Toy.ratio=0.5",
                       "--Toy.pairs_only", "1", "--Toy.index", "hnsw", "--SiftMatching.max_ratio", "0.7"}));
  EXPECT_EQ(o.database_path, "db.db");
  EXPECT_EQ(o.num_neighbors, 5);
  EXPECT_DOUBLE_EQ(o.ratio, 0.5);
  EXPECT_TRUE(o.pairs_only);
  EXPECT_EQ(o.index, ToyIndex::kHnsw);
  EXPECT_TRUE(m.IsSet("Toy.num_neighbors"));
  EXPECT_EQ(m.PassThroughArgs("SiftMatching"),
            (std::vector<std::string>{"--SiftMatching.max_ratio", "0.7"}));
}

TEST(OptionManager, RejectsBadInput) {
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"--Toy.num_neighbors", "5"},                              // required missing
           {"--database_path", "d", "--Toy.num_neighbors", "five"},  // not an int
           {"--database_path", "d", "--Toy.unknown", "1"},           // unknown
           {"--database_path", "d", "--Toy.index", "ivf"},           // bad choice
           {"--database_path", "d", "--Toy.pairs_only", "maybe"},    // bad bool
           {"--database_path"},                                      // missing value
           {"stray"}}) {
    ToyOptions o;
    OptionManager m("toy");
    Register(&m, &o);
    EXPECT_FALSE(m.Parse(args)) << args.back();
    EXPECT_FALSE(m.HelpRequested());
  }
}

TEST(OptionManager, HelpListsEveryOptionWithDefault) {
  ToyOptions o;
  OptionManager m("toy");
  Register(&m, &o);
  const std::string help = m.HelpText();
  EXPECT_NE(help.find("--Toy.num_neighbors arg [20]"), std::string::npos) << help;
  EXPECT_NE(help.find("--Toy.ratio arg [0.80000000000000004]"), std::string::npos) << help;
  EXPECT_NE(help.find("--database_path arg (required)"), std::string::npos);
  EXPECT_NE(help.find("--SiftMatching.*"), std::string::npos);
  EXPECT_FALSE(m.Parse({"-h"}));
  EXPECT_TRUE(m.HelpRequested());
}

TEST(OptionManager, IniRoundTripAndCommandLineOverrides) {
  testing::TempDir dir;
  const std::string ini = dir.File("project.ini");
  {
    ToyOptions o;
    OptionManager m("toy");
    Register(&m, &o);
    ASSERT_TRUE(m.Parse({"--database_path", "a.db", "--Toy.num_neighbors", "7",
                         "--SiftMatching.max_error", "2"}));
    m.WriteIni(ini);
  }
  const std::string text = ReadTextFile(ini);
  EXPECT_NE(text.find("[Toy]\nnum_neighbors=7\n"), std::string::npos) << text;
  EXPECT_NE(text.find("[SiftMatching]\nmax_error=2\n"), std::string::npos) << text;
  ToyOptions o;
  OptionManager m("toy");
  Register(&m, &o);
  ASSERT_TRUE(m.Parse({"--project_path", ini, "--Toy.ratio", "0.25"}));
  EXPECT_EQ(o.database_path, "a.db");
  EXPECT_EQ(o.num_neighbors, 7);
  EXPECT_DOUBLE_EQ(o.ratio, 0.25);
  EXPECT_EQ(m.PassThroughValues("SiftMatching").at("max_error"), "2");
}

// Typed options back to an INI: what a parse of the same command line writes.
TEST(OptionManager, SetPassThroughArgsWritesTheSameIniAsAParse) {
  testing::TempDir dir;
  const std::vector<std::string> sift = {"--SiftMatching.max_error", "2", "--SiftMatching.max_ratio", "0.7"};
  ToyOptions parsed;
  OptionManager m("toy");
  Register(&m, &parsed);
  std::vector<std::string> args = {"--database_path", "a.db", "--Toy.num_neighbors", "7"};
  args.insert(args.end(), sift.begin(), sift.end());
  ASSERT_TRUE(m.Parse(args));
  m.WriteIni(dir.File("parsed.ini"));

  ToyOptions typed;
  typed.database_path = "a.db";
  typed.num_neighbors = 7;
  OptionManager t("toy");
  Register(&t, &typed);
  t.SetPassThroughArgs("SiftMatching", sift);
  EXPECT_EQ(t.PassThroughArgs("SiftMatching"), sift);
  t.WriteIni(dir.File("typed.ini"));
  EXPECT_EQ(ReadTextFile(dir.File("typed.ini")), ReadTextFile(dir.File("parsed.ini")));

  EXPECT_THROW(t.SetPassThroughArgs("SiftMatching", {"--Toy.num_neighbors", "3"}), Error);
  EXPECT_THROW(t.SetPassThroughArgs("SiftMatching", {"--SiftMatching.max_error"}), Error);
  EXPECT_THROW(t.SetPassThroughArgs("SiftExtraction", {"--SiftExtraction.num_threads", "1"}), Error);
  EXPECT_EQ(typed.num_neighbors, 7);
}

TEST(OptionManager, EnumOptionParsesEveryName) {
  for (const EnumName<ToyIndex>& e : EnumNames(ToyIndex{})) {
    for (const bool joined : {false, true}) {
      ToyOptions o;
      OptionManager m("toy");
      Register(&m, &o);
      const std::vector<std::string> args =
          joined ? std::vector<std::string>{"--database_path", "d", std::string("--Toy.index=") + e.name}
                 : std::vector<std::string>{"--database_path", "d", "--Toy.index", e.name};
      ASSERT_TRUE(m.Parse(args)) << e.name;
      EXPECT_EQ(o.index, e.value) << e.name;
      EXPECT_TRUE(m.IsSet("Toy.index"));
    }
  }
  // The name helpers agree with the table.
  EXPECT_STREQ(EnumToName(ToyIndex::kIvfPq), "ivf_pq");
  EXPECT_EQ(EnumNameList<ToyIndex>(), "flat | hnsw | ivf_pq");
  EXPECT_TRUE(IsNamedEnum(ToyIndex::kHnsw));
  EXPECT_FALSE(IsNamedEnum(static_cast<ToyIndex>(3)));
  EXPECT_STREQ(EnumToName(static_cast<ToyIndex>(3)), "");
}

TEST(OptionManager, EnumOptionRejectsOtherNamesNamingOptionAndChoices) {
  // Names are exact: no other spelling, case or the enumerator's C++ name.
  for (const std::string bad : {"ivf", "HNSW", "kHnsw", "", "flat "}) {
    ToyOptions o;
    OptionManager m("toy");
    Register(&m, &o);
    ::testing::internal::CaptureStderr();
    EXPECT_FALSE(m.Parse({"--database_path", "d", "--Toy.index", bad})) << bad;
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_FALSE(m.HelpRequested());
    EXPECT_NE(err.find("--Toy.index"), std::string::npos) << err;
    EXPECT_NE(err.find("'" + bad + "' is not one of flat | hnsw | ivf_pq"), std::string::npos) << err;
    EXPECT_EQ(o.index, ToyIndex::kFlat);  // left at its default
  }
  // In an INI file too, with the file and line.
  testing::TempDir dir;
  const std::string ini = dir.File("bad_choice.ini");
  const std::string err = ParseRefusedIni(ini, "database_path=x\n[Toy]\nindex=annoy\n");
  EXPECT_NE(err.find("--Toy.index (" + ini + ":3): 'annoy' is not one of flat | hnsw | ivf_pq"), std::string::npos)
      << err;
}

TEST(OptionManager, EnumOptionHelpListsNamesAndDefault) {
  ToyOptions o;
  o.index = ToyIndex::kHnsw;  // the field's value is the default
  OptionManager m("toy");
  Register(&m, &o);
  const std::string help = m.HelpText();
  EXPECT_NE(help.find("--Toy.index arg [hnsw]\n      index type {flat | hnsw | ivf_pq}\n"), std::string::npos)
      << help;
}

TEST(OptionManager, EnumOptionWithoutANamedDefaultIsRefused) {
  ToyOptions o;
  o.index = static_cast<ToyIndex>(3);
  OptionManager m("toy");
  EXPECT_THROW(m.AddEnumOption("Toy.index", &o.index, "index type"), Error);
}

TEST(OptionManager, EnumOptionRoundTripsThroughIni) {
  for (const EnumName<ToyIndex>& e : EnumNames(ToyIndex{})) {
    testing::TempDir dir;
    const std::string ini = dir.File("project.ini");
    {
      ToyOptions o;
      OptionManager m("toy");
      Register(&m, &o);
      ASSERT_TRUE(m.Parse({"--database_path", "a.db", "--Toy.index", e.name}));
      m.WriteIni(ini);
    }
    const std::string text = ReadTextFile(ini);
    EXPECT_NE(text.find(std::string("\nindex=") + e.name + "\n"), std::string::npos) << text;
    ToyOptions o;
    o.index = e.value == ToyIndex::kFlat ? ToyIndex::kHnsw : ToyIndex::kFlat;  // a different default
    OptionManager m("toy");
    Register(&m, &o);
    ASSERT_TRUE(m.Parse({"--project_path", ini})) << text;
    EXPECT_EQ(o.index, e.value) << e.name;
    EXPECT_TRUE(m.IsSet("Toy.index"));
    // And the command line still overrides the file.
    ToyOptions p;
    OptionManager n("toy");
    Register(&n, &p);
    ASSERT_TRUE(n.Parse({"--project_path", ini, "--Toy.index", "ivf_pq"}));
    EXPECT_EQ(p.index, ToyIndex::kIvfPq);
  }
}

TEST(OptionManager, BadIniNamesFileAndLine) {
  testing::TempDir dir;
  const std::string ini = dir.File("bad.ini");
  const std::string err = ParseRefusedIni(ini, "database_path=x\n[Toy]\nnum_neighbors=abc\n");
  EXPECT_NE(err.find(ini + ":3"), std::string::npos) << err;
  ToyOptions o;
  OptionManager m("toy");
  Register(&m, &o);
  EXPECT_FALSE(m.Parse({"--project_path", dir.File("missing.ini")}));
}

}  // namespace
}  // namespace salientgs
