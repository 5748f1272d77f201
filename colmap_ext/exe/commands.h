// Our subcommands of the `colmap` front-end. Each lives in its own file,
// parses its options with OptionManager and returns the process exit code.
#pragma once

namespace salientgs {

int RunFvMstMatcher(int argc, char** argv);      // fv_mst_matcher.cc
int RunFirstOrderMapper(int argc, char** argv);  // first_order_mapper.cc
int RunGsTrain(int argc, char** argv);           // gs_train.cc
int RunSalientGs(int argc, char** argv);         // salientgs.cc
int RunSynthesizeScene(int argc, char** argv);   // synthesize_scene.cc
int RunEvaluatePoses(int argc, char** argv);     // evaluate_poses.cc

// The typed entry points of fv_mst_matcher, first_order_mapper and gs_train (what their
// mains run once argv is parsed, and what salientgs runs) are in <command>_command.h.

}  // namespace salientgs
