// `colmap fv_mst_matcher` as a typed call: everything the command takes, as one
// struct, and the entry point that both its main (fv_mst_matcher.cc, once argv
// is parsed) and the salientgs pipeline (pipeline_stages.cc) run in-process.
#pragma once

#include <string>
#include <vector>

#include "colmap_ext/retrieval/fv_mst_options.h"

namespace salientgs {

struct FvMstMatcherCommandOptions {
  std::string database_path;  // --database_path: a COLMAP database with SIFT features
  FvMstMatchingOptions fv_mst;  // --FvMstMatching.*
  // --SiftMatching.* as ["--SiftMatching.key", "value", ...]: COLMAP's options, forwarded
  // to its matches_importer (and read by our matcher), so they stay text.
  std::vector<std::string> sift_matching;
};

// Parses the command's --FvMstMatching.* and --SiftMatching.* options (no paths), as
// salientgs forwards them, into `options` and checks them as the command does (Check(),
// COLMAP's -h listing); errors are printed naming the option, and `options` is left
// as it was. salientgs parses every stage's options this way before the first runs.
bool ParseFvMstMatcherSectionOptions(const std::vector<std::string>& section_args,
                                     FvMstMatcherCommandOptions* options);

// The command after its parse: checks `options`, selects and matches the pairs, prints
// the summary and writes fv_mst_matcher.ini (every option it ran with) beside the pair
// list. Errors are printed ("ERROR: ..."); returns the command's exit code.
int RunFvMstMatcherCommand(const FvMstMatcherCommandOptions& options);

}  // namespace salientgs
