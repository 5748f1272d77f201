// `colmap fv_mst_matcher`: a drop-in for exhaustive_matcher / vocab_tree_matcher
// (run after feature_extractor, before a mapper). Pairs come from Fisher-vector
// retrieval plus a maximum spanning tree (colmap_ext/retrieval); our matcher
// (or COLMAP's) matches them and COLMAP's matches_importer verifies them.
#include <iostream>

#include "colmap_ext/controllers/option_manager.h"
#include "colmap_ext/exe/commands.h"
#include "colmap_ext/retrieval/fv_mst_matching.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

int RunFvMstMatcher(int argc, char** argv) {
  std::string database_path;
  FvMstMatchingOptions options;
  OptionManager om("fv_mst_matcher");
  om.AddRequiredOption("database_path", &database_path, "COLMAP database with SIFT features");
  AddFvMstMatchingOptions(&om, &options);
  om.AddPassThroughSection("SiftMatching",
                           "COLMAP's matching + verification options, forwarded to matches_importer");
  if (!om.Parse(argc, argv)) return om.HelpRequested() ? 0 : 1;
  if (!options.Check()) {
    std::cerr << "ERROR: invalid --FvMstMatching options (see above)" << std::endl;
    return 1;
  }
  try {
    const FvMstMatchingSummary summary =
        RunFvMstMatching(database_path, options, om.PassThroughArgs("SiftMatching"));
    std::cout << FormatFvMstSummary(summary) << std::flush;
  } catch (const Error& e) {
    std::cerr << "ERROR: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}

}  // namespace salientgs
