// `colmap gs_train`: not built yet (issue 5).
#include <iostream>

#include "colmap_ext/exe/commands.h"

namespace salientgs {

int RunGsTrain(int argc, char** argv) {
  std::cerr << "colmap gs_train: this command is registered but not built yet (issue 5)." << std::endl;
  return 2;
}

}  // namespace salientgs
