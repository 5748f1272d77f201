#include "colmap_ext/exe/command_registry.h"

#include <exception>
#include <iostream>

#include "colmap_ext/controllers/colmap_runner.h"
#include "colmap_ext/exe/commands.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/subprocess.h"

namespace salientgs {

const std::vector<Command>& OurCommands() {
  static const std::vector<Command> commands = {
      {"fv_mst_matcher", &RunFvMstMatcher,
       "Fisher-vector retrieval + maximum spanning tree pair selection, verified by COLMAP"},
      {"first_order_mapper", &RunFirstOrderMapper,
       "First-order global SfM (FastMap-style), a drop-in for `colmap mapper`"},
      {"gs_train", &RunGsTrain,
       "3D Gaussian Splatting with MCMC allocation and joint pose refinement"},
      {"salientgs", &RunSalientGs,
       "The whole pipeline: feature_extractor, fv_mst_matcher, first_order_mapper, gs_train"},
      {"synthesize_scene", &RunSynthesizeScene,
       "Render a synthetic textured scene with ground-truth cameras (tests, demo)"},
      {"evaluate_poses", &RunEvaluatePoses,
       "Pose accuracy of a model against ground truth (Sim3 alignment, rotation errors, AUC)"},
  };
  return commands;
}

const Command* FindCommand(const std::string& name) {
  for (const auto& c : OurCommands()) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

int RunCommand(const Command& command, int argc, char** argv) {
  try {
    return command.run(argc, argv);
  } catch (const Error& e) {
    std::cerr << "ERROR (colmap " << command.name << "): " << e.what() << std::endl;
    if (InterruptSignal() != 0) return 128 + InterruptSignal();  // as a shell reports a signal
  } catch (const std::bad_alloc&) {
    std::cerr << "ERROR (colmap " << command.name << "): out of memory" << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "ERROR (colmap " << command.name << "): " << e.what() << std::endl;
  }
  return 1;
}

int PrintHelp(const std::string& program_name) {
  std::cout << "SalientGS: COLMAP 3.8 with fast retrieval, first-order global SfM and Gaussian splatting.\n\n"
            << "Usage: " << program_name << " [command] [options]\n\n"
            << "SalientGS commands (run `colmap <command> -h` for their options):\n";
  for (const auto& c : OurCommands()) {
    std::cout << "  " << c.name << std::string(c.name.size() < 20 ? 20 - c.name.size() : 1, ' ') << c.summary
              << "\n";
  }
  std::cout << "\nEvery other command is COLMAP's own, run by the real COLMAP";
  std::string real;
  try {
    real = FindRealColmapExecutable();
  } catch (const Error& e) {
    std::cout << ".\n\nERROR: " << e.what() << std::endl;
    return 1;
  }
  std::cout << " (" << real << "):\n\n" << std::flush;
  // COLMAP prints its own list; forward its exit code.
  return RunSubprocess({real, "help"}).exit_code;
}

int ForwardToColmap(int argc, char** argv) {
  try {
    const std::string real = FindRealColmapExecutable();
    std::vector<std::string> args = {real};
    for (int i = 1; i < argc; ++i) args.emplace_back(argv[i]);
    ExecProgram(args);
  } catch (const Error& e) {
    std::cerr << "ERROR: " << e.what() << std::endl;
  }
  return 1;
}

}  // namespace salientgs
