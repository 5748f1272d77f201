// Our subcommands of the `colmap` front-end. Each lives in its own file,
// parses its options with OptionManager and returns the process exit code.
#pragma once

#include <string>
#include <vector>

namespace salientgs {

int RunFvMstMatcher(int argc, char** argv);      // fv_mst_matcher.cc
int RunFirstOrderMapper(int argc, char** argv);  // first_order_mapper.cc
int RunGsTrain(int argc, char** argv);           // gs_train.cc
int RunSalientGs(int argc, char** argv);         // salientgs.cc
int RunSynthesizeScene(int argc, char** argv);   // synthesize_scene.cc
int RunEvaluatePoses(int argc, char** argv);     // evaluate_poses.cc

// Whether a stage's forwarded options (["--Section.option", "value", ...]) parse and pass
// Check() for that command, without running it; errors are printed naming the option.
// salientgs checks every stage this way before the first one runs.
bool CheckFvMstMatcherOptions(const std::vector<std::string>& args);
bool CheckFirstOrderMapperOptions(const std::vector<std::string>& args);
bool CheckGsTrainOptions(const std::vector<std::string>& args);

}  // namespace salientgs
