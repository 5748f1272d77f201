// The `colmap` front-end: SalientGS commands run in-process, every other
// command is handed to the real COLMAP 3.8 with its arguments untouched.
#include <string>

#include <glog/logging.h>

#include "colmap_ext/exe/command_registry.h"

int main(int argc, char** argv) {
  const std::string command = argc > 1 ? argv[1] : "help";
  if (command == "help" || command == "-h" || command == "--help") {
    return salientgs::PrintHelp(argc > 0 ? argv[0] : "colmap");
  }
  const salientgs::Command* ours = salientgs::FindCommand(command);
  if (ours == nullptr) return salientgs::ForwardToColmap(argc, argv);

  FLAGS_logtostderr = true;
  FLAGS_colorlogtostderr = true;
  google::InitGoogleLogging(argv[0]);
  return salientgs::RunCommand(*ours, argc - 1, argv + 1);
}
