// `colmap fv_mst_matcher`: a drop-in for exhaustive_matcher / vocab_tree_matcher
// (run after feature_extractor, before a mapper). Pairs come from Fisher-vector
// retrieval plus a maximum spanning tree (colmap_ext/retrieval); our matcher
// (or COLMAP's) matches them and COLMAP's matches_importer verifies them.
#include <iostream>

#include "colmap_ext/controllers/colmap_runner.h"
#include "colmap_ext/controllers/option_manager.h"
#include "colmap_ext/exe/commands.h"
#include "colmap_ext/retrieval/fv_mst_matching.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

namespace {

// The command's options and their registration, shared by the run and the check.
struct FvMstMatcherCommand {
  std::string database_path;
  FvMstMatchingOptions options;
  OptionManager om{"fv_mst_matcher"};
  FvMstMatcherCommand() {
    om.AddRequiredOption("database_path", &database_path, "COLMAP database with SIFT features");
    AddFvMstMatchingOptions(&om, &options);
    om.AddPassThroughSection("SiftMatching",
                             "COLMAP's matching + verification options, forwarded to matches_importer");
  }
  // Check() and the forwarded COLMAP options, before anything is read or written.
  bool Check() {
    if (!options.Check()) {
      std::cerr << "ERROR: invalid --FvMstMatching options (see above)" << std::endl;
      return false;
    }
    try {
      CheckColmapOptions("matches_importer", om.PassThroughArgs("SiftMatching"));
    } catch (const Error& e) {
      std::cerr << "ERROR: " << e.what() << std::endl;
      return false;
    }
    return true;
  }
};

}  // namespace

bool CheckFvMstMatcherOptions(const std::vector<std::string>& args) {
  FvMstMatcherCommand c;
  std::vector<std::string> a = {"--database_path", "(checked later)"};
  a.insert(a.end(), args.begin(), args.end());
  return c.om.Parse(a) && c.Check();
}

int RunFvMstMatcher(int argc, char** argv) {
  FvMstMatcherCommand c;
  if (!c.om.Parse(argc, argv)) return c.om.HelpRequested() ? 0 : 1;
  if (!c.Check()) return 1;
  const std::string& database_path = c.database_path;
  const FvMstMatchingOptions& options = c.options;
  OptionManager& om = c.om;
  try {
    const FvMstMatchingSummary summary =
        RunFvMstMatching(database_path, options, om.PassThroughArgs("SiftMatching"));
    std::cout << FormatFvMstSummary(summary) << std::flush;
    // The options the pairs came from, beside the pair list.
    om.WriteIni(JoinPaths(ParentPath(summary.pair_list_path), "fv_mst_matcher.ini"));
  } catch (const Error& e) {
    std::cerr << "ERROR: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}

}  // namespace salientgs
