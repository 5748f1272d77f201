// `colmap fv_mst_matcher`: a drop-in for exhaustive_matcher / vocab_tree_matcher
// (run after feature_extractor, before a mapper). Pairs come from Fisher-vector
// retrieval plus a maximum spanning tree (colmap_ext/retrieval); our matcher
// (or COLMAP's) matches them and COLMAP's matches_importer verifies them.
#include <iostream>

#include "colmap_ext/controllers/colmap_runner.h"
#include "colmap_ext/controllers/option_manager.h"
#include "colmap_ext/exe/commands.h"
#include "colmap_ext/exe/fv_mst_matcher_command.h"
#include "colmap_ext/exe/fv_mst_matching_option_registration.h"
#include "colmap_ext/retrieval/fv_mst_matching.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"

namespace salientgs {

namespace {

const char kSiftMatchingHelp[] = "COLMAP's matching + verification options, forwarded to matches_importer";

// The command line of `options`: its path and its sections.
void RegisterCommandOptions(OptionManager* om, FvMstMatcherCommandOptions* options) {
  om->AddRequiredOption("database_path", &options->database_path, "COLMAP database with SIFT features");
  RegisterFvMstMatchingOptions(om, &options->fv_mst);
  om->AddPassThroughSection("SiftMatching", kSiftMatchingHelp);
}

// Check() and the forwarded COLMAP options, before anything is read or written.
bool CheckCommandOptions(const FvMstMatcherCommandOptions& options) {
  if (!options.fv_mst.Check()) {
    std::cerr << "ERROR: invalid --FvMstMatching options (see above)" << std::endl;
    return false;
  }
  try {
    CheckColmapOptions("matches_importer", options.sift_matching);
  } catch (const Error& e) {
    std::cerr << "ERROR: " << e.what() << std::endl;
    return false;
  }
  return true;
}

// Every option of `options`, as the command's INI file.
void WriteCommandIni(const std::string& path, const FvMstMatcherCommandOptions& options) {
  FvMstMatcherCommandOptions values = options;
  OptionManager om("fv_mst_matcher");
  RegisterCommandOptions(&om, &values);
  om.SetPassThroughArgs("SiftMatching", values.sift_matching);
  om.WriteIni(path);
}

}  // namespace

bool ParseFvMstMatcherSectionOptions(const std::vector<std::string>& section_args,
                                     FvMstMatcherCommandOptions* options) {
  FvMstMatcherCommandOptions parsed = *options;
  OptionManager om("fv_mst_matcher");
  RegisterFvMstMatchingOptions(&om, &parsed.fv_mst);
  om.AddPassThroughSection("SiftMatching", kSiftMatchingHelp);
  if (!om.Parse(section_args)) return false;
  parsed.sift_matching = om.PassThroughArgs("SiftMatching");
  if (!CheckCommandOptions(parsed)) return false;
  *options = parsed;
  return true;
}

int RunFvMstMatcherCommand(const FvMstMatcherCommandOptions& options) {
  if (!CheckCommandOptions(options)) return 1;
  try {
    const FvMstMatchingSummary summary = RunFvMstMatching(options.database_path, options.fv_mst, options.sift_matching);
    std::cout << FormatFvMstSummary(summary) << std::flush;
    // The options the pairs came from, beside the pair list.
    WriteCommandIni(JoinPaths(ParentPath(summary.pair_list_path), "fv_mst_matcher.ini"), options);
  } catch (const Error& e) {
    std::cerr << "ERROR: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}

int RunFvMstMatcher(int argc, char** argv) {
  FvMstMatcherCommandOptions options;
  OptionManager om("fv_mst_matcher");
  RegisterCommandOptions(&om, &options);
  if (!om.Parse(argc, argv)) return om.HelpRequested() ? 0 : 1;
  options.sift_matching = om.PassThroughArgs("SiftMatching");
  return RunFvMstMatcherCommand(options);
}

}  // namespace salientgs
